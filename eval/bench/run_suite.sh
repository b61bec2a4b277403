#!/usr/bin/env bash
# Runs the whole benchmark suite once, writes Google Benchmark's JSON and prints the ratios
# (README.md). Usage: eval/bench/run_suite.sh [OUT.json] [extra peakcast_bench flags...]
# PEAKCAST_BENCH names the binary (default build/release/eval/bench/peakcast_bench).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin=${PEAKCAST_BENCH:-build/release/eval/bench/peakcast_bench}
out=${1:-bench.json}
shift || true
"$bin" --benchmark_out="$out" --benchmark_out_format=json "$@"
python3 "$here/ratios.py" "$out"
