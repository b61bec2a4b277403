#!/bin/bash
# peakcast — one sweep as a Slurm job array: task I of N runs shard I/N of SPEC into
# OUT/shards/I-of-N, every task sharing the truth cache OUT/gt_cache (each truth is computed
# once, under a lock file; docs/sweeps.md "Sharded sweeps"). Submit the array and a merge that
# runs only when every task succeeded:
#
#   N=8 SPEC=eval/sweeps/paper.json OUT=/scratch/$USER/paper
#   jid=$(sbatch --parsable --array=1-$N --export=ALL,N=$N,SPEC=$SPEC,OUT=$OUT eval/cluster/sweep_array.sbatch)
#   sbatch --dependency=afterok:${jid%%;*} --export=ALL,N=$N,SPEC=$SPEC,OUT=$OUT,MODE=merge \
#          eval/cluster/sweep_array.sbatch
#
# A task that dies (time limit, node failure) keeps its finished rows: resubmit just that task
# (sbatch --array=I ...), then the merge. Environment: N (shards, = the array size), SPEC, OUT,
# PEAKCAST (default: peakcast on the PATH), MODE (shard, the default, or merge). The spec's
# "threads": 0 means every core of the node (std::thread::hardware_concurrency ignores the task's
# CPU set): set it to --cpus-per-task below, or run whole nodes (#SBATCH --exclusive).
#SBATCH --job-name=peakcast-sweep
#SBATCH --cpus-per-task=16
#SBATCH --time=24:00:00
#SBATCH --output=peakcast-sweep-%A_%a.out
set -euo pipefail

: "${N:?set N, the number of shards (the array is 1-N)}"
: "${SPEC:?set SPEC, the sweep spec}"
: "${OUT:?set OUT, the output directory}"
PEAKCAST=${PEAKCAST:-peakcast}
MODE=${MODE:-shard}

if [[ "$MODE" == merge ]]; then
  shards=()
  for ((i = 1; i <= N; i++)); do shards+=("$OUT/shards/$i-of-$N"); done
  exec "$PEAKCAST" sweep merge "${shards[@]}" -o "$OUT"
fi

: "${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array=1-$N}"
I=$SLURM_ARRAY_TASK_ID
if ((I < 1 || I > N)); then
  echo "sweep_array.sbatch: task $I is outside 1-$N (the array must be --array=1-$N)" >&2
  exit 2
fi
exec "$PEAKCAST" sweep "$SPEC" -o "$OUT/shards/$I-of-$N" --shard "$I/$N" --gt-cache "$OUT/gt_cache" --progress
