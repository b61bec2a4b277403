#!/usr/bin/env bash
# Regenerates eval/conformance/reference/: every scene of suite.json rendered by peakcast in
# double precision, plus reference/MANIFEST.json, which records this exact command, the peakcast
# version and, per scene, the scene hash and the SHA-256 of its RGBA pixels (as float32). Run from anywhere after
# building (cmake --preset release && cmake --build --preset release); PEAKCAST overrides the
# binary. Commit the result together with the change that made it necessary.
set -euo pipefail
cd "$(dirname "$0")/../.."
peakcast=${PEAKCAST:-build/release/src/peakcast}
if [ ! -x "$peakcast" ]; then
  echo "regenerate.sh: $peakcast not found; build first (cmake --build --preset release) or set PEAKCAST" >&2
  exit 2
fi
rm -f eval/conformance/reference/*.exr
exec "$peakcast" conformance render eval/conformance/reference --suite eval/conformance --precision double -q
