#!/usr/bin/env bash
# Installs every Debian 12 package peakcast builds, tests and runs with. Idempotent: when all
# are present it changes nothing and does not touch the network.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libembree-dev libopenimageio-dev openimageio-tools libopenexr-dev libglm-dev libvtk9-dev
  libtbb-dev libhwy-dev libbenchmark-dev nlohmann-json3-dev libcli11-dev libgtest-dev libosmesa6-dev libegl-dev
  # Sweep plots (eval/plot_sweep.py).
  python3 python3-matplotlib
  # The labels of sweep mosaics (OpenImageIO draws them with DejaVu Sans).
  fonts-dejavu-core
  # An X server for VTK's render windows (eval/peers runs under xvfb-run).
  xvfb xauth
  # Real data sets (data_gen/real/): data-only packages, no dependencies.
  mricron-data ferret-datasets
  # The asan / fuzz preset (tests/fuzz): clang and its runtimes (libFuzzer, ASan, UBSan), and
  # llvm-symbolizer (llvm-14, only a recommendation of clang-14) for readable sanitizer reports.
  clang-14 libclang-rt-14-dev llvm-14
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
else
  echo "install-deps: installing ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# mayavi2's example data file, without installing mayavi2 (apt-get download + dpkg -x into
# data_gen/real/cache/; nothing happens once it is there).
bash "$(dirname "$0")/../data_gen/real/fetch.sh" --sources
