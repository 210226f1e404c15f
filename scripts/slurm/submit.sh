#!/usr/bin/env bash
# Submits a kdrrf benchmark suite to Slurm: a job array of N shards (kdrrf-array.sbatch) and a merge
# job that runs once every task has succeeded (kdrrf-merge.sbatch: OUT/merged.jsonl, OUT/report.md).
#
#   scripts/slurm/submit.sh --suite sim --shards 64 --out results/cluster/sim [options] [-- bench args]
#   scripts/slurm/submit.sh --out results/cluster/sim --only 3,17    # resubmit shards 3 and 17
#   scripts/slurm/submit.sh --out results/cluster/sim --merge-only   # just the merge job again
#
# Options:
#   --suite S            sim, real, ablation or quick (first submission into OUT)
#   --shards N           number of shards (first submission into OUT)
#   --out DIR            output folder, seen by every node: shard-K.jsonl, logs/, merged.jsonl, report.md
#   --only LIST          submit these shards only (sbatch --array syntax: 3 or 3,17 or 5-8)
#   --merge-only         submit no shards, only a merge job
#   --cpus-per-task C    CPUs per shard, used as planner threads (default 1; results do not change)
#   --time T             time limit of each shard task (sbatch --time), e.g. 04:00:00
#   --sbatch-arg ARG     passed to both sbatch calls, e.g. --sbatch-arg=--partition=cpu (repeatable)
#   -- ARGS              more `bench run` arguments for every shard (no spaces inside an argument)
# The first submission writes OUT/submit.conf (suite, shards, bench arguments); later ones into the
# same folder take them from there and refuse others, so that every shard slices the same trial list.
# The binary is KDRRF (default: build/kdrrf of this repository); job ids go to OUT/jobs.tsv.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
die() { echo "submit.sh: $*" >&2; exit 2; }
usage() { sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d; s/^# \{0,1\}//'; }

suite="" shards="" out="" only="" merge_only=0 cpus=1 time_limit="" sbatch_args=() bench_given=0 bench=()
while [ $# -gt 0 ]; do
  case $1 in
    --suite) suite=${2:?--suite needs a value}; shift 2 ;;
    --suite=*) suite=${1#*=}; shift ;;
    --shards) shards=${2:?--shards needs a value}; shift 2 ;;
    --shards=*) shards=${1#*=}; shift ;;
    --out) out=${2:?--out needs a value}; shift 2 ;;
    --out=*) out=${1#*=}; shift ;;
    --only) only=${2:?--only needs a value}; shift 2 ;;
    --only=*) only=${1#*=}; shift ;;
    --merge-only) merge_only=1; shift ;;
    --cpus-per-task) cpus=${2:?--cpus-per-task needs a value}; shift 2 ;;
    --cpus-per-task=*) cpus=${1#*=}; shift ;;
    --time) time_limit=${2:?--time needs a value}; shift 2 ;;
    --time=*) time_limit=${1#*=}; shift ;;
    --sbatch-arg) sbatch_args+=("${2:?--sbatch-arg needs a value}"); shift 2 ;;
    --sbatch-arg=*) sbatch_args+=("${1#*=}"); shift ;;
    -h | --help) usage; exit 0 ;;
    --) shift; bench_given=1; bench=("$@"); break ;;
    *) die "unknown argument '$1' (bench run arguments go after --; see --help)" ;;
  esac
done
[ -n "$out" ] || die "give --out DIR (see --help)"
[[ $cpus =~ ^[1-9][0-9]*$ ]] || die "--cpus-per-task '$cpus' is not a positive integer"
for a in "${bench[@]}"; do
  [[ $a =~ [[:space:]] ]] && die "bench argument '$a' holds a space; the shards get them split at spaces"
done
command -v sbatch >/dev/null || die "sbatch not found: run this on a Slurm login node"

# The binary and the folder as absolute paths: the jobs run elsewhere, maybe in another folder.
KDRRF=${KDRRF:-$repo/build/kdrrf}
if [[ $KDRRF != */* ]]; then KDRRF=$(command -v "$KDRRF") || die "KDRRF: no $KDRRF on PATH"; fi
[[ $KDRRF == /* ]] || KDRRF=$PWD/$KDRRF
[ -x "$KDRRF" ] || die "KDRRF='$KDRRF' is not an executable file (build kdrrf, or point KDRRF at it)"
mkdir -p "$out/logs" || die "cannot create $out/logs"
out=$(cd "$out" && pwd)

# Settings of the folder: written once, then every submission must agree with them.
conf=$out/submit.conf
if [ -f "$conf" ]; then
  # shellcheck source=scripts/slurm/submit-conf.sh
  source "$here/submit-conf.sh"
  read_submit_conf "$conf"
  saved_suite=$conf_suite saved_shards=$conf_shards saved_bench=$conf_bench_args
  [ -z "$suite" ] || [ "$suite" = "$saved_suite" ] ||
    die "$out was started with --suite $saved_suite, not $suite (use another --out for another run)"
  [ -z "$shards" ] || [ "$shards" = "$saved_shards" ] ||
    die "$out was started with --shards $saved_shards, not $shards (use another --out for another run)"
  [ $bench_given = 0 ] || [ "${bench[*]}" = "$saved_bench" ] ||
    die "$out was started with bench arguments '$saved_bench', not '${bench[*]}'"
  suite=$saved_suite shards=$saved_shards
  read -r -a bench <<<"$saved_bench"
else
  [ -n "$suite" ] && [ -n "$shards" ] || die "the first submission into $out needs --suite and --shards"
  [ -z "$only" ] && [ $merge_only = 0 ] || die "$out has no submit.conf: submit all shards first"
fi
[[ $shards =~ ^[1-9][0-9]*$ ]] || die "--shards '$shards' is not a positive integer"

# The bench arguments are checked here by a dry run, not after a wait in the queue.
check=$("$KDRRF" bench run --suite "$suite" --shard "1/$shards" "${bench[@]}" -o "$out/shard-1.jsonl" --dry-run 2>&1) ||
  die "kdrrf rejects these settings: $check"
total=$(sed -n 's/^suite [^:]*: \([0-9][0-9]*\) trials.*/\1/p' <<<"$check")
[ -n "$total" ] || die "unexpected output of bench run --dry-run: $check"
[ "$shards" -le "$total" ] || die "--shards $shards is more than the suite's $total trials"
if [ ! -f "$conf" ]; then
  printf '# scripts/slurm/submit.sh: every submission into this folder uses these\nsuite=%s\nshards=%s\nbench_args=%s\n' \
    "$suite" "$shards" "${bench[*]}" >"$conf"
fi

# The shards to submit, as a list of numbers (for the checks) and in sbatch --array syntax.
array=${only:-1-$shards}
wanted=()
IFS=',' read -r -a parts <<<"$array"
for part in "${parts[@]}"; do
  [[ $part =~ ^([0-9]+)(-([0-9]+))?$ ]] || die "--only '$only': expected shard numbers like 3 or 3,17 or 5-8"
  first=${BASH_REMATCH[1]} last=${BASH_REMATCH[3]:-${BASH_REMATCH[1]}}
  [ "$first" -ge 1 ] && [ "$last" -le "$shards" ] && [ "$first" -le "$last" ] ||
    die "--only '$only': shards are 1-$shards"
  for ((k = first; k <= last; k++)); do wanted+=("$k"); done
done

# Earlier arrays of this folder still in the queue: a shard may not run twice at once (the second
# would find its file locked and fail), and the merge must also wait for the others to end.
jobs_file=$out/jobs.tsv
after_any=""
if [ -f "$jobs_file" ]; then
  while IFS=$'\t' read -r kind id _; do
    [ "$kind" = array ] || continue
    queued=$(squeue -h -r -j "$id" -o '%K' 2>/dev/null || true)
    [ -n "$queued" ] || continue
    after_any+=",afterany:$id"
    if [ $merge_only = 0 ]; then
      for k in "${wanted[@]}"; do
        grep -qx "$k" <<<"$queued" && die "shard $k is still queued or running as job ${id}_$k: wait for it or scancel ${id}_$k"
      done
    fi
  done <"$jobs_file"
fi

# sbatch passes this environment to the jobs (--export=ALL): no comma-splitting of the values.
export KDRRF KDRRF_OUT=$out KDRRF_SUITE=$suite KDRRF_SHARDS=$shards KDRRF_BENCH_ARGS="${bench[*]}"
submit() { # prints the job id of: sbatch ARGS...
  local id
  id=$(sbatch --parsable --export=ALL "$@") || die "sbatch failed: sbatch $*"
  echo "${id%%;*}"
}
stamp=$(date -u +%Y-%m-%dT%H:%M:%SZ)
dependency=${after_any#,}
if [ $merge_only = 0 ]; then
  opts=(--job-name="kdrrf-$suite" --array="$array" --cpus-per-task="$cpus" --output="$out/logs/shard-%A_%a.log")
  [ -z "$time_limit" ] || opts+=(--time="$time_limit")
  array_id=$(submit "${opts[@]}" "${sbatch_args[@]}" "$here/kdrrf-array.sbatch")
  printf 'array\t%s\t%s\t%s\n' "$array_id" "$array" "$stamp" >>"$jobs_file"
  echo "array job $array_id: suite $suite, shards $array of $shards, $cpus CPU(s) each, logs $out/logs/shard-${array_id}_K.log"
  dependency="afterok:$array_id$after_any"
fi
merge_opts=(--job-name="kdrrf-$suite-merge" --cpus-per-task=1 --output="$out/logs/merge-%j.log")
# A merge whose shards failed can never run: Slurm cancels it instead of leaving it pending.
[ -z "$dependency" ] || merge_opts+=(--dependency="$dependency" --kill-on-invalid-dep=yes)
merge_id=$(submit "${merge_opts[@]}" "${sbatch_args[@]}" "$here/kdrrf-merge.sbatch")
printf 'merge\t%s\t%s\t%s\n' "$merge_id" "${dependency:--}" "$stamp" >>"$jobs_file"
echo "merge job $merge_id: ${dependency:+runs on --dependency=$dependency, }writes $out/merged.jsonl and $out/report.md"
echo "check with: scripts/slurm/status.sh $out"
