#!/bin/bash
# One shard of a kdrrf benchmark suite per task of a Slurm job array: task K runs
# `kdrrf bench run --shard K/N` into KDRRF_OUT/shard-K.jsonl. submit.sh submits it; by hand:
#   KDRRF_OUT=$PWD/out/sim KDRRF_SUITE=sim sbatch --array=1-16 scripts/slurm/kdrrf-array.sbatch
# Settings come from the environment, which sbatch passes on (submit.sh exports them):
#   KDRRF_OUT         output folder (required), on a file system every node sees
#   KDRRF_SUITE       sim, real, ablation or quick (default: sim)
#   KDRRF_SHARDS      N, the number of shards (default: the array's size, if the array is 1-N;
#                     required when resubmitting some tasks only, e.g. --array=3)
#   KDRRF_BENCH_ARGS  more `bench run` arguments, split at spaces (the same for every shard)
#   KDRRF             the kdrrf binary (default: build/kdrrf in the folder sbatch ran in)
# A resubmitted task appends to its own shard file: `bench run` skips the trials already in it.
#SBATCH --job-name=kdrrf-shard
#SBATCH --cpus-per-task=1
#SBATCH --output=kdrrf-shard-%A_%a.log
set -euo pipefail

fail() { echo "kdrrf-array: $*" >&2; exit 2; }

[ -n "${SLURM_ARRAY_TASK_ID:-}" ] || fail "not a job array task (submit with sbatch --array=1-N, or scripts/slurm/submit.sh)"
out=${KDRRF_OUT:?kdrrf-array: set KDRRF_OUT to the output folder}
suite=${KDRRF_SUITE:-sim}
kdrrf=${KDRRF:-${SLURM_SUBMIT_DIR:-$PWD}/build/kdrrf}
k=$SLURM_ARRAY_TASK_ID

# N is the whole array's size, not this submission's: a resubmitted --array=3 must still run 3/16.
if [ -n "${KDRRF_SHARDS:-}" ]; then
  n=$KDRRF_SHARDS
elif [ "${SLURM_ARRAY_TASK_MIN:-}" = 1 ] && [ "${SLURM_ARRAY_TASK_COUNT:-}" = "${SLURM_ARRAY_TASK_MAX:-}" ]; then
  n=$SLURM_ARRAY_TASK_MAX
else
  fail "set KDRRF_SHARDS to the total number of shards (this array is not 1-N: tasks ${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?})"
fi
[[ $n =~ ^[1-9][0-9]*$ ]] || fail "KDRRF_SHARDS='$n' is not a positive integer"
[ "$k" -ge 1 ] && [ "$k" -le "$n" ] || fail "array task $k is outside shards 1-$n"
[ -x "$kdrrf" ] || fail "KDRRF='$kdrrf' is not an executable file"
mkdir -p "$out" || fail "cannot create the output folder $out"

read -r -a extra <<<"${KDRRF_BENCH_ARGS:-}"
threads=${SLURM_CPUS_PER_TASK:-1}
file=$out/shard-$k.jsonl
echo "kdrrf-array: shard $k/$n of suite $suite on $(hostname -s), $threads thread(s), job ${SLURM_ARRAY_JOB_ID:-?}_$k -> $file"
echo "kdrrf-array: $kdrrf bench run --suite $suite --shard $k/$n --jobs 1 --threads $threads -o $file ${extra[*]}"

# One trial at a time with all the task's CPUs as planner threads: the results do not depend on
# the thread count, and one trial per task keeps the planning budget's wall clock uncontended.
status=0
"$kdrrf" bench run --suite "$suite" --shard "$k/$n" --jobs 1 --threads "$threads" -o "$file" "${extra[@]}" || status=$?
if [ "$status" -ne 0 ]; then
  echo "kdrrf-array: shard $k/$n failed: kdrrf bench run exited with $status" >&2
  echo "kdrrf-array: after fixing the cause, resubmit it alone: scripts/slurm/submit.sh --out $out --only $k" >&2
  exit "$status"
fi
echo "kdrrf-array: shard $k/$n done"
