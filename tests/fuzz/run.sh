#!/usr/bin/env bash
# Runs every libFuzzer target of the fuzz preset (build/fuzz) one after another on its seed
# corpus (tests/fuzz/corpus/<target>) and its regression inputs (tests/fuzz/regressions/
# <target>), for a fixed time each, one process, one job. New inputs go to a scratch corpus
# (the committed corpora are only read). Exits non-zero on the first crash, leak, timeout,
# out-of-memory or UBSan report; the input that caused it is saved under the artifact
# folder (default build/fuzz/artifacts) and its path printed.
#
#   tests/fuzz/run.sh [--seconds S] [--only T1,T2] [--work DIR] [-- extra libFuzzer flags]
set -euo pipefail
cd "$(dirname "$0")/../.."

seconds=8
only=""
work="build/fuzz/work"
artifacts="build/fuzz/artifacts"
targets=(scene tf paraview raw nrrd tf_image sweep)
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --only) only="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --) shift; break ;;
    *) echo "run.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
if [ -n "$only" ]; then IFS=, read -r -a targets <<< "$only"; fi

mkdir -p "$artifacts"
# Leaks are findings too (detect_leaks); UBSan reports abort (-fno-sanitize-recover).
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:allocator_may_return_null=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
status=0
for t in "${targets[@]}"; do
  exe="build/fuzz/tests/fuzz/fuzz_$t"
  if [ ! -x "$exe" ]; then echo "run.sh: $exe missing (cmake --preset fuzz && cmake --build --preset fuzz)" >&2; exit 2; fi
  mkdir -p "$work/$t" "tests/fuzz/regressions/$t"
  log="$work/$t.log"
  echo "== fuzz_$t: ${seconds}s"
  if "$exe" -max_total_time="$seconds" -print_final_stats=1 -timeout=20 -rss_limit_mb=2560 -malloc_limit_mb=2048 \
       -dict=tests/fuzz/peakcast.dict -artifact_prefix="$artifacts/$t-" "$@" \
       "$work/$t" "tests/fuzz/corpus/$t" "tests/fuzz/regressions/$t" > "$log" 2>&1; then
    grep -E "^(stat::number_of_executed_units|stat::new_units_added|#[0-9]+ *DONE)" "$log" || true
  else
    status=1
    echo "fuzz_$t FAILED: log $log" >&2
    grep -E "ERROR|SUMMARY|runtime error|Test unit written" "$log" | head -20 >&2 || true
    # keep going: every target gets its run, CI fails at the end
  fi
done
exit $status
