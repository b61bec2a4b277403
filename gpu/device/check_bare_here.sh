#!/usr/bin/env bash
# gpu/device/check_bare_here.sh — runs run_on_node.sh here as if on a bare node: in a private
# mount namespace (root and util-linux's unshare) where the headers and CMake package configs of
# every -dev package the bundle must do without are hidden behind empty folders — VTK,
# OpenImageIO, OpenEXR/Imath, Embree, TBB, Highway, zlib, CLI11, GoogleTest, Google Benchmark,
# and the system's glm, nlohmann-json, EGL, GL and KHR headers (the bundle takes its own from
# gpu/device/vendor). Libraries stay (CMake itself links some); run_on_node.sh checks with ldd
# that the bundle links none of them. Arguments go to run_on_node.sh; the default build folder
# here is build/bundle_bare, so the ordinary build/bundle is left alone.
#
#   gpu/device/check_bare_here.sh --quick --tag mesa_llvmpipe
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
if [ "$(id -u)" -ne 0 ] || ! command -v unshare >/dev/null; then
  echo "check_bare_here: needs root and unshare (util-linux) for a private mount namespace" >&2
  exit 2
fi
hidden=(tbb oneapi hwy OpenImageIO OpenEXR Imath vtk-9.1 embree3 CLI gtest gmock benchmark glm nlohmann EGL GL GLES GLES2 GLES3 KHR)
export PEAKCAST_BARE_HIDDEN="${hidden[*]}"
exec unshare -m --propagation private bash -c '
  set -e
  for d in $PEAKCAST_BARE_HIDDEN; do [ -d /usr/include/$d ] && mount -t tmpfs -o size=1m none /usr/include/$d; done
  [ -f /usr/include/zlib.h ] && mount --bind /dev/null /usr/include/zlib.h
  for d in /usr/lib/x86_64-linux-gnu/cmake /usr/share/cmake /usr/local/lib/cmake; do
    [ -d $d ] && mount -t tmpfs -o size=1m none $d
  done
  echo "check_bare_here: hidden /usr/include/{${PEAKCAST_BARE_HIDDEN// /,}}, /usr/include/zlib.h and the CMake package configs"
  exec "$0" --build-dir build/bundle_bare "$@"
' "$root/gpu/device/run_on_node.sh" "$@"
