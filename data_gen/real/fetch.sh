#!/usr/bin/env bash
# Real data sets from Debian 12 packages → peakcast volumes (data_gen/real/README.md).
#
#   bash data_gen/real/fetch.sh [--sources] [--peakcast BIN]
#
# 1. Sources. mricron-data and ferret-datasets are data-only packages without dependencies:
#    they are installed with apt-get when missing (as root or through sudo; without either,
#    they are downloaded and unpacked into the cache instead). mayavi2 is never installed
#    (it pulls a Python GUI stack): its .deb is fetched with `apt-get download`, unpacked with
#    `dpkg -x`, and only the data file and the copyright file are kept, in cache/mayavi2/.
#    Idempotent: nothing touches the network once every source is present.
# 2. Unless --sources: converts each with `peakcast convert` into out/ (raw float32 + JSON
#    sidecar with a provenance block) and writes out/SHA256SUMS.
#
# Environment: PEAKCAST_REAL_CACHE overrides the cache directory (default data_gen/real/cache).
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
cache="${PEAKCAST_REAL_CACHE:-$here/cache}"
out="$here/out"
peakcast="${PEAKCAST:-$root/build/release/src/peakcast}"
sources_only=0
while [ $# -gt 0 ]; do
  case "$1" in
    --sources) sources_only=1 ;;
    --peakcast) peakcast="$2"; shift ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) echo "fetch.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done

CH2=usr/share/mricron/templates/ch2.nii.gz
LEVITUS=usr/share/ferret-vis/data/levitus_climatology.cdf
FIRE=usr/share/doc/mayavi2/examples/mayavi/data/fire_ug.vtu

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
can_root() { [ -z "$SUDO" ] || sudo -n true 2>/dev/null; }
export DEBIAN_FRONTEND=noninteractive

# apt-get download needs package lists; a fresh image may have none.
apt_download() {
  apt-get download "$@" 2>/dev/null && return 0
  if can_root; then $SUDO apt-get update -q && apt-get download "$@" && return 0; fi
  echo "fetch.sh: apt-get download $* failed (no package lists, and apt-get update needs root)" >&2
  return 1
}

# Unpacks package $1 into cache/$1 (for packages that are neither installed nor installable).
unpack_into_cache() {
  local pkg="$1" tmp
  tmp="$(mktemp -d)"
  chmod 755 "$tmp"  # so that apt-get download can drop to its _apt user
  (cd "$tmp" && apt_download "$pkg")
  dpkg -x "$tmp"/"$pkg"_*.deb "$cache/$pkg"
  dpkg-deb -f "$tmp"/"$pkg"_*.deb Version > "$cache/$pkg/VERSION"
  rm -rf "$tmp"
}

installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }

ensure_data_package() {
  local pkg="$1" file="$2"
  if installed "$pkg" && [ -f "/$file" ]; then return 0; fi
  if [ -f "$cache/$pkg/$file" ]; then return 0; fi
  if can_root; then
    echo "fetch.sh: installing $pkg"
    $SUDO apt-get install -y -q --no-install-recommends "$pkg" 2>/dev/null ||
      { $SUDO apt-get update -q && $SUDO apt-get install -y -q --no-install-recommends "$pkg"; }
  else
    echo "fetch.sh: unpacking $pkg into $cache/$pkg (not root: not installing)"
    mkdir -p "$cache/$pkg"
    unpack_into_cache "$pkg"
  fi
}

# mayavi2: only the data file and the copyright file, from the .deb.
ensure_mayavi2() {
  local dst="$cache/mayavi2" tmp
  if [ -f "$dst/$FIRE" ] && [ -f "$dst/VERSION" ]; then return 0; fi
  echo "fetch.sh: apt-get download mayavi2 (data file only; mayavi2 is not installed)"
  tmp="$(mktemp -d)"
  chmod 755 "$tmp"  # so that apt-get download can drop to its _apt user
  (cd "$tmp" && apt_download mayavi2)
  dpkg -x "$tmp"/mayavi2_*.deb "$tmp/x"
  mkdir -p "$dst/$(dirname "$FIRE")"
  cp "$tmp/x/$FIRE" "$dst/$FIRE"
  cp "$tmp/x/usr/share/doc/mayavi2/copyright" "$dst/copyright"
  dpkg-deb -f "$tmp"/mayavi2_*.deb Version > "$dst/VERSION"
  rm -rf "$tmp"
}

mkdir -p "$cache"
ensure_data_package mricron-data "$CH2"
ensure_data_package ferret-datasets "$LEVITUS"
ensure_mayavi2
echo "fetch.sh: sources present"
[ "$sources_only" -eq 1 ] && exit 0

# Where a package's file is: installed, else the cache.
locate() { if [ -f "/$2" ]; then echo "/$2"; else echo "$cache/$1/$2"; fi; }
version() {
  if installed "$1"; then dpkg-query -W -f='${Version}' "$1"; else cat "$cache/$1/VERSION"; fi
}
copyright_file() {
  if [ -f "/usr/share/doc/$1/copyright" ]; then echo "/usr/share/doc/$1/copyright"
  elif [ -f "$cache/$1/copyright" ]; then echo "$cache/$1/copyright"
  else echo "$cache/$1/usr/share/doc/$1/copyright"; fi
}
# The licence as the copyright file states it: that of "Files: *" (DEP-5), else the first
# "License:" line.
licence() {
  local f
  f="$(copyright_file "$1")"
  awk '/^Files: \*[[:space:]]*$/ {star=1; next} star && /^License:/ {sub(/^License:[[:space:]]*/, ""); print; found=1; exit}
       /^License:/ && first == "" {first=$0; sub(/^License:[[:space:]]*/, "", first)}
       END {if (!found) print first}' "$f"
}

if [ ! -x "$peakcast" ]; then
  echo "fetch.sh: no peakcast binary at $peakcast (build it, or pass --peakcast BIN)" >&2
  exit 1
fi
mkdir -p "$out"

convert() {  # convert PKG FILE OUT-STEM ARGS...
  local pkg="$1" file="$2" stem="$3"
  shift 3
  "$peakcast" convert "$(locate "$pkg" "$file")" -o "$out/$stem.json" --source-name "/$file" \
    --package "$pkg" --package-version "$(version "$pkg")" --licence "$(licence "$pkg")" "$@"
}

convert mricron-data "$CH2" ch2 --expect-dims 181,217,181
convert ferret-datasets "$LEVITUS" levitus --fields TEMP,SALT --expect-dims 360,180,20 --flip-z
convert mayavi2 "$FIRE" fire --fields t,mfrac --vorticity-of uvw --resample-dims 121,51,49

(cd "$out" && sha256sum ch2.json ch2.*.raw levitus.json levitus.*.raw fire.json fire.*.raw > SHA256SUMS)
echo "fetch.sh: wrote $out (checksums in $out/SHA256SUMS)"
