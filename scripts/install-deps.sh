#!/usr/bin/env bash
# Installs every Debian 12 package peakcast builds, tests and runs with. Idempotent: when all
# are present it changes nothing and does not touch the network.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config ccache
  libembree-dev libopenimageio-dev openimageio-tools libopenexr-dev libglm-dev libvtk9-dev
  libtbb-dev libhwy-dev libbenchmark-dev nlohmann-json3-dev libcli11-dev libgtest-dev libosmesa6-dev libegl-dev
  # zlib: the length of a gzip NRRD payload, checked before VTK reads it (a truncated file).
  zlib1g-dev
  # MPI (#22): sharded sweeps under mpirun and distributed rendering (src/dist).
  openmpi-bin libopenmpi-dev
  # Sweep plots (eval/plot_sweep.py).
  python3 python3-matplotlib
  # Perceptual error (eval/flip/): a venv for the PyPI package flip-evaluator, below.
  python3-venv python3-numpy
  # The Python package (python/, docs/python.md): pybind11, the interpreter's headers, pytest.
  pybind11-dev python3-dev python3-pytest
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

# FLIP (eval/flip/flip_metric.py): NVIDIA's flip-evaluator from PyPI, in a venv that also sees
# Debian's numpy. Debian's own interpreter, named in full (another python3 may come first on
# PATH); nothing happens once the venv imports the package.
flip_venv=/opt/peakcast/venv
if "$flip_venv/bin/python3" -c 'import flip_evaluator' 2>/dev/null; then
  echo "install-deps: flip-evaluator present in $flip_venv"
else
  echo "install-deps: installing flip-evaluator 1.7 into $flip_venv"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO mkdir -p "$(dirname "$flip_venv")"
  $SUDO /usr/bin/python3 -m venv --system-site-packages "$flip_venv"
  $SUDO "$flip_venv/bin/pip" install --quiet --disable-pip-version-check 'flip-evaluator==1.7'
fi

# mayavi2's example data file, without installing mayavi2 (apt-get download + dpkg -x into
# data_gen/real/cache/; nothing happens once it is there).
bash "$(dirname "$0")/../data_gen/real/fetch.sh" --sources
