#!/usr/bin/env bash
# gpu/device/run_on_node.sh — on a GPU node (a C++20 compiler, CMake, ninja or make, the GPU
# driver's libEGL; no -dev packages, no network), from a copy of the repository that carries
# gpu/device/vendor (prepare.sh): builds peakcast_gpu_bundle against the vendored headers,
# checks that nothing of VTK, OpenImageIO, OpenEXR, Embree, TBB, Highway, zlib or CLI11 went
# into it, renders the conformance suite on the GPU (the texture unit's filtering, then
# --exact-trilinear) and judges every scene against the committed references with its
# tolerance, and times the paper scenes' figure frames at 512x512 and 1024x768 (median of
# --repeats after a warm-up). Writes, in --results (default eval/results/gpu):
#
#   [TAG_]conformance.csv                  one row per scene (hardware trilinear filtering)
#   [TAG_]conformance_exact_trilinear.csv  the same with texelFetch in the CPU's lerp order
#   [TAG_]timings.csv                      scene, frame, mode, size, median/min seconds, fps, ...
#   [TAG_]system.txt                       GPU, driver, GL strings, compiler, build checks
#   [TAG_]run.log                          everything printed
#
# usage: gpu/device/run_on_node.sh [--quick] [--gl-platform P] [--jobs N] [--repeats N]
#            [--results DIR] [--tag TAG] [--copy-to DIR] [--skip-timings] [--allow-software]
#            [--vendor DIR] [--build-dir DIR]
#   --quick           the paper scenes' small twins (eval/scenes/*_small.json) at 128x128 and
#                     128x96, one repeat: for a software renderer (llvmpipe); conformance is
#                     the full suite either way
#   --gl-platform P   egl-device, egl-surfaceless, osmesa or auto (default: the first of
#                     egl-device, egl-surfaceless, osmesa that gives a context)
#   --jobs N          build jobs (default: every core)
#   --repeats N       timed renders per frame and size after the warm-up (default 5; --quick 1)
#   --results DIR     where the files above go (default eval/results/gpu)
#   --tag TAG         prefix of their names, e.g. mesa_llvmpipe
#   --copy-to DIR     at the end, also copy the files and a tar of the conformance images
#                     (PFM) there, whatever the outcome
#   --skip-timings    conformance only
#   --allow-software  time the full scenes even when GL_RENDERER is a software rasteriser
#                     (otherwise they are skipped there: llvmpipe takes hours)
#   --vendor DIR      the prepared folder (default gpu/device/vendor)
#   --build-dir DIR   (default build/bundle)
# Exit codes: 0 every scene passes and every step ran, 1 a scene fails or a step failed,
# 2 bad usage or nothing prepared.
set -uo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$root"
quick=0 platform="" jobs="" repeats="" results=eval/results/gpu tag="" copy_to="" skip_timings=0 allow_software=0
vendor=gpu/device/vendor build=build/bundle
while [ $# -gt 0 ]; do
  case $1 in
    --quick) quick=1; shift ;;
    --gl-platform) platform=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --repeats) repeats=$2; shift 2 ;;
    --results) results=$2; shift 2 ;;
    --tag) tag=$2_; shift 2 ;;
    --copy-to) copy_to=$2; shift 2 ;;
    --skip-timings) skip_timings=1; shift ;;
    --allow-software) allow_software=1; shift ;;
    --vendor) vendor=$2; shift 2 ;;
    --build-dir) build=$2; shift 2 ;;
    -h|--help) sed -n '2,40p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "run_on_node: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done
[ -n "$jobs" ] || jobs=$(nproc 2>/dev/null || echo 4)
[ -n "$repeats" ] || repeats=$([ $quick -eq 1 ] && echo 1 || echo 5)
vendor=$(realpath -m "$vendor")
build=$(realpath -m "$build")
mkdir -p "$results"
results=$(realpath "$results")
log=$results/${tag}run.log
system=$results/${tag}system.txt
: >"$log"
say() { echo "run_on_node: $*" | tee -a "$log"; }
# Runs a step with its output in the log; a time limit where `timeout` exists.
step() {
  local limit=$1
  shift
  if command -v timeout >/dev/null; then timeout "$limit" "$@" 2>&1 | tee -a "$log"; else "$@" 2>&1 | tee -a "$log"; fi
  return "${PIPESTATUS[0]}"
}
status=0
t_start=$(date +%s)

finish() {
  say "done in $(($(date +%s) - t_start)) s, exit $status"
  if [ -n "$copy_to" ]; then
    mkdir -p "$copy_to"
    for f in "$results/${tag}"conformance.csv "$results/${tag}"conformance_exact_trilinear.csv \
             "$results/${tag}"timings.csv "$system" "$log"; do
      [ -f "$f" ] && cp "$f" "$copy_to/"
    done
    [ -d "$build/conformance" ] && tar -C "$build" -cf "$copy_to/${tag}conformance_images.tar" conformance
  fi
  exit $status
}

if [ ! -d "$vendor/conformance/scenes" ] || [ ! -d "$vendor/conformance/references" ]; then
  say "$vendor/conformance is missing: run gpu/device/prepare.sh where the full build is, and carry gpu/device/vendor"
  status=2
  finish
fi
for tool in cmake; do
  command -v $tool >/dev/null || { say "$tool not found"; status=2; finish; }
done
generator="Unix Makefiles"
command -v ninja >/dev/null && generator=Ninja

# ---- the GL loader: the node's libEGL.so.1, else the carried GLVND loader ---------------
if ! ldconfig -p 2>/dev/null | grep -q 'libEGL\.so\.1 ' && ls "$vendor"/runtime/*.deb >/dev/null 2>&1; then
  say "no libEGL.so.1 on this machine: using the carried GLVND loader ($vendor/runtime)"
  for deb in "$vendor"/runtime/*.deb; do dpkg -x "$deb" "$vendor/runtime/root"; done
  export LD_LIBRARY_PATH=$vendor/runtime/root/usr/lib/x86_64-linux-gnu${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
fi
# GLVND finds NVIDIA's EGL driver through its vendor JSON; some containers keep it aside.
if [ -z "${__EGL_VENDOR_LIBRARY_FILENAMES:-}" ] && ! ls /usr/share/glvnd/egl_vendor.d/*.json /etc/glvnd/egl_vendor.d/*.json >/dev/null 2>&1; then
  for j in /usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json /usr/local/share/glvnd/egl_vendor.d/10_nvidia.json; do
    [ -f "$j" ] && { export __EGL_VENDOR_LIBRARY_FILENAMES=$j; say "EGL vendor file $j"; break; }
  done
fi

# ---- build ------------------------------------------------------------------------------
say "configuring ($generator, $jobs jobs) in $build"
t0=$(date +%s)
if ! step 120 cmake -S gpu/device -B "$build" -G "$generator" -DCMAKE_BUILD_TYPE=Release -DPEAKCAST_BUNDLE_VENDOR="$vendor" >/dev/null; then
  say "configuration failed"; status=1; finish
fi
if ! step 400 cmake --build "$build" -j "$jobs" >/dev/null; then
  say "build failed (the log: $log)"; status=1; finish
fi
build_seconds=$(($(date +%s) - t0))
bundle=$build/peakcast_gpu_bundle
say "built $bundle in $build_seconds s"

# Nothing of the heavy libraries in the binary or among the headers compiled.
forbidden='tbb|hwy|OpenImageIO|OpenEXR|Imath|vtk|embree|libz\.so|CLI11'
linked=$(ldd "$bundle" 2>/dev/null | awk '{print $1}' | tr '\n' ' ')
link_check=ok
if echo "$linked" | grep -Eiq "$forbidden"; then link_check="FAILED: $linked"; status=1; fi
header_check="not checked (no ninja)"
if [ "$generator" = Ninja ]; then
  # The heavy libraries' headers anywhere, and the system's copies of the vendored ones.
  system_copies='^ +/usr/(local/)?include/(glm|nlohmann|EGL|KHR|GL)/'
  [ -d "$vendor/usr/include" ] || system_copies='^$'
  bad=$(ninja -C "$build" -t deps 2>/dev/null | grep -E '^ +/' | grep -v "$root/gpu/device/tbb_lite/" \
        | grep -E "/(tbb|oneapi|hwy|OpenImageIO|OpenEXR|Imath|vtk-[0-9.]+|embree[0-9]*|CLI)/|/zlib\.h|$system_copies" \
        | sort -u | head -5)
  if [ -n "$bad" ]; then header_check="FAILED: $(echo "$bad" | tr '\n' ' ')"; status=1; else header_check=ok; fi
fi
say "linked: $linked"
say "link check: $link_check; header check: $header_check"

# ---- the context: EGL device first, then surfaceless, then OSMesa -----------------------
if [ -z "$platform" ]; then
  for p in egl-device egl-surfaceless osmesa; do
    if "$bundle" info --gl-platform $p >>"$log" 2>&1; then platform=$p; break; fi
  done
  if [ -z "$platform" ]; then
    say "no GL 4.5 context on any platform:"; "$bundle" info 2>&1 | tee -a "$log"; status=1; finish
  fi
fi
gl_line=$("$bundle" info --gl-platform "$platform" 2>&1 | head -1)
say "$gl_line"
software=0
echo "$gl_line" | grep -Eiq 'llvmpipe|softpipe|swrast|lavapipe' && software=1

{
  echo "date $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "gl $gl_line"
  if command -v nvidia-smi >/dev/null; then
    echo "nvidia-smi $(nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv,noheader 2>/dev/null | head -1)"
  fi
  echo "cpu $(grep -m1 'model name' /proc/cpuinfo 2>/dev/null | cut -d: -f2- | sed 's/^ //') ($(nproc) threads)"
  echo "kernel $(uname -srm)"
  echo "compiler $(${CXX:-c++} --version 2>/dev/null | head -1)"
  echo "cmake $(cmake --version | head -1) ($generator)"
  echo "source $(git describe --always --dirty --abbrev=40 2>/dev/null || echo "no git; prepared from $(head -1 "$vendor/PREPARED.txt" 2>/dev/null)")"
  echo "vendor $(grep -v '^#' "$vendor/PACKAGES.txt" 2>/dev/null | tr '\n' ';')"
  echo "build ${build_seconds} s, $jobs jobs"
  echo "link check $link_check"
  echo "header check $header_check"
  echo "linked $linked"
} >"$system"

# ---- conformance ------------------------------------------------------------------------
conf_args=(conformance --suite eval/conformance --scenes "$vendor/conformance/scenes"
           --references "$vendor/conformance/references" --gl-platform "$platform")
say "conformance (hardware trilinear)"
rm -rf "$build/conformance"
if ! step 300 "$bundle" "${conf_args[@]}" -o "$build/conformance/default" --csv "$results/${tag}conformance.csv"; then
  say "conformance: some scene fails or does not render"; status=1
fi
say "conformance (--exact-trilinear)"
if ! step 300 "$bundle" "${conf_args[@]}" --exact-trilinear -o "$build/conformance/exact_trilinear" \
     --csv "$results/${tag}conformance_exact_trilinear.csv"; then
  say "conformance --exact-trilinear: some scene fails or does not render"; status=1
fi

# ---- timings ----------------------------------------------------------------------------
paper=(cosmo_pair vortex_jet ftle_pair ct_phantom_u8 combustion4_blocks)
if [ $skip_timings -eq 1 ]; then
  say "timings skipped (--skip-timings)"
elif [ $software -eq 1 ] && [ $quick -eq 0 ] && [ $allow_software -eq 0 ]; then
  say "timings skipped: $platform renders in software (use --quick, or --allow-software)"
else
  scenes=() sizes=()
  if [ $quick -eq 1 ]; then
    for s in "${paper[@]}"; do scenes+=("eval/scenes/${s}_small.json"); done
    sizes=(--size 128x128 --size 128x96)
  else
    for s in "${paper[@]}"; do scenes+=("eval/scenes/${s}.json"); done
    sizes=(--size 512x512 --size 1024x768)
  fi
  say "timings: ${#scenes[@]} scenes, every figure frame, ${sizes[*]}, $repeats repeats"
  if ! step 480 "$bundle" time "${scenes[@]}" "${sizes[@]}" --repeats "$repeats" --gl-platform "$platform" \
       --csv "$results/${tag}timings.csv"; then
    say "timings: some frame failed"; status=1
  fi
fi
finish
