#!/usr/bin/env bash
# gpu/device/prepare.sh — run where the full build is: gathers, into an ignored folder
# (gpu/device/vendor by default), everything a bare GPU node needs to build and check the
# GLSL bundle (gpu/device/README.md):
#
#   vendor/usr/include        glm, nlohmann-json, EGL + KHR, GL/glcorearb.h (header-only Debian
#                             packages, `apt-get download` + `dpkg -x`; --offline: copied from the
#                             installed packages), with vendor/licenses/ and vendor/PACKAGES.txt
#   vendor/runtime/*.deb      libegl1 + libglvnd0 (the GLVND loader), unpacked by run_on_node.sh
#                             only where the node has no libEGL.so.1
#   vendor/conformance/       the suite's scenes with their volumes as raw + JSON (`peakcast
#                             conformance export`) and the references as PFM (peakcast_pfm_convert)
#
# then prints what travels (the working tree plus the vendor folder) against the 64 MiB limit.
# The paper scenes travel as scene files only: the node generates their volumes (data_gen).
#
# usage: gpu/device/prepare.sh [--build DIR] [--vendor DIR] [--offline]
#   --build DIR    the full build tree holding src/peakcast and gpu/peakcast_pfm_convert
#                  (default build/release; build them with cmake --build --preset release)
#   --vendor DIR   where to write (default gpu/device/vendor)
#   --offline      no apt-get download: copy the headers from the installed packages and
#                  leave out vendor/runtime
# Exit codes: 0 ready, 1 a step failed or the carry is over 64 MiB, 2 bad usage.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=$root/build/release
vendor=$root/gpu/device/vendor
offline=0
while [ $# -gt 0 ]; do
  case $1 in
    --build) build=$(realpath -m "$2"); shift 2 ;;
    --vendor) vendor=$(realpath -m "$2"); shift 2 ;;
    --offline) offline=1; shift ;;
    -h|--help) sed -n '2,25p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "prepare: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done

header_packages=(libglm-dev nlohmann-json3-dev libegl-dev libgl-dev)
runtime_packages=(libegl1 libglvnd0)
# What the bundle includes of them (gpu/device/CMakeLists.txt); the rest of the packages stays.
keep_headers=(usr/include/glm usr/include/nlohmann usr/include/EGL usr/include/KHR usr/include/GL/glcorearb.h)

peakcast=$build/src/peakcast
convert=$build/gpu/peakcast_pfm_convert
for tool in "$peakcast" "$convert"; do
  if [ ! -x "$tool" ]; then
    echo "prepare: $tool is missing; build the full tree first: cmake --preset release && cmake --build --preset release" >&2
    exit 1
  fi
done

if [ -d "$vendor" ] && [ -n "$(ls -A "$vendor")" ] && [ ! -f "$vendor/PACKAGES.txt" ]; then
  echo "prepare: $vendor exists and is not a vendor folder (no PACKAGES.txt); not replacing it" >&2
  exit 1
fi
rm -rf "$vendor"
mkdir -p "$vendor/debs" "$vendor/unpacked" "$vendor/licenses"
echo "# Packages in this vendor folder (gpu/device/prepare.sh, $(date -u +%Y-%m-%dT%H:%M:%SZ))" >"$vendor/PACKAGES.txt"

# ---- headers ---------------------------------------------------------------------------
fetched=0
if [ $offline -eq 0 ] && (cd "$vendor/debs" && apt-get download "${header_packages[@]}" >/dev/null 2>&1); then
  fetched=1
  for deb in "$vendor"/debs/*.deb; do
    dpkg -x "$deb" "$vendor/unpacked"
    echo "$(dpkg-deb -f "$deb" Package) $(dpkg-deb -f "$deb" Version) (apt-get download)" >>"$vendor/PACKAGES.txt"
  done
else
  [ $offline -eq 0 ] && echo "prepare: apt-get download failed; copying the headers from the installed packages"
  for p in "${header_packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      echo "prepare: $p is neither downloadable nor installed (apt-get install $p)" >&2
      exit 1
    fi
    dpkg -L "$p" | while read -r f; do
      case $f in /usr/include/*|/usr/share/doc/*/copyright) [ -f "$f" ] && cp --parents "$f" "$vendor/unpacked" ;; esac
    done
    echo "$p $(dpkg-query -W -f='${Version}' "$p") (installed copy)" >>"$vendor/PACKAGES.txt"
  done
fi
for h in "${keep_headers[@]}"; do
  if [ ! -e "$vendor/unpacked/$h" ]; then
    echo "prepare: $h is not in ${header_packages[*]}" >&2
    exit 1
  fi
  mkdir -p "$vendor/$(dirname "$h")"
  cp -a "$vendor/unpacked/$h" "$vendor/$(dirname "$h")/"
done
for c in "$vendor"/unpacked/usr/share/doc/*/copyright; do
  cp "$c" "$vendor/licenses/$(basename "$(dirname "$c")").copyright"
done
rm -rf "$vendor/unpacked" "$vendor/debs"

# ---- the GL loader, for a node without one ----------------------------------------------
if [ $offline -eq 0 ] && [ $fetched -eq 1 ]; then
  mkdir -p "$vendor/runtime"
  if (cd "$vendor/runtime" && apt-get download "${runtime_packages[@]}" >/dev/null 2>&1); then
    for deb in "$vendor"/runtime/*.deb; do
      echo "$(dpkg-deb -f "$deb" Package) $(dpkg-deb -f "$deb" Version) (runtime, apt-get download)" >>"$vendor/PACKAGES.txt"
    done
  else
    echo "prepare: apt-get download ${runtime_packages[*]} failed; the node must have libEGL.so.1"
    rm -rf "$vendor/runtime"
  fi
fi

# ---- the conformance suite as files -----------------------------------------------------
"$peakcast" conformance export "$vendor/conformance/scenes" --suite "$root/eval/conformance" -q
"$convert" to-pfm "$vendor/conformance/references" "$root"/eval/conformance/reference/*.exr
cp "$root/eval/conformance/reference/MANIFEST.json" "$vendor/conformance/references/"
n_scenes=$(ls "$vendor"/conformance/scenes/*.volume.json | wc -l)
n_refs=$(ls "$vendor"/conformance/references/*.alpha.pfm | wc -l)
commit=$(git -C "$root" describe --always --dirty --abbrev=40 2>/dev/null || echo unknown)
{
  echo "commit $commit"
  echo "made by $("$peakcast" --version 2>/dev/null | head -1) ($build)"
  echo "conformance scenes $n_scenes, references $n_refs"
} >"$vendor/PREPARED.txt"

# ---- what travels -----------------------------------------------------------------------
tree_bytes=$(cd "$root" && git ls-files -z -c -o --exclude-standard | xargs -0 -r stat -c %s 2>/dev/null | awk '{s += $1} END {print s + 0}')
vendor_bytes=$(du -sb "$vendor" | cut -f1)
total=$((tree_bytes + vendor_bytes))
mib() { awk -v b="$1" 'BEGIN {printf "%.1f MiB", b / 1048576}'; }
echo "prepare: $vendor ($(mib "$vendor_bytes")): $(grep -vc '^#' "$vendor/PACKAGES.txt") packages, $n_scenes scenes, $n_refs references"
echo "prepare: carry = working tree $(mib "$tree_bytes") + vendor $(mib "$vendor_bytes") = $(mib "$total") (limit 64 MiB)"
if [ "$total" -ge $((64 * 1048576)) ]; then
  echo "prepare: over the 64 MiB a node's copy may hold" >&2
  exit 1
fi
