#!/usr/bin/env bash
# Shows how far a run of submit.sh is: per shard the trials its file holds and the state of its
# latest Slurm task, the merge job, and which shards to resubmit (and the command to do it).
#   scripts/slurm/status.sh OUT
# States come from sacct where Slurm keeps accounting, else from scontrol (which forgets finished
# jobs after MinJobAge). Exits 0 when every shard file is complete and no latest task failed.
set -euo pipefail

die() { echo "status.sh: $*" >&2; exit 2; }
[ $# -eq 1 ] || die "usage: status.sh OUT (the --out folder of submit.sh)"
out=$(cd "$1" 2>/dev/null && pwd) || die "no folder $1"
conf=$out/submit.conf jobs_file=$out/jobs.tsv
[ -f "$conf" ] || die "$out has no submit.conf: not a folder of scripts/slurm/submit.sh"
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck source=scripts/slurm/submit-conf.sh
source "$here/submit-conf.sh"
read_submit_conf "$conf"
suite=$conf_suite shards=$conf_shards bench_args=$conf_bench_args
KDRRF=${KDRRF:-$here/../../build/kdrrf}
[ -x "$KDRRF" ] || die "KDRRF='$KDRRF' is not an executable file"
read -r -a bench <<<"$bench_args"

# Array task lists in sbatch syntax (3-5,7 or 1-16%4) as one number a line.
expand() {
  local part parts
  IFS=',' read -r -a parts <<<"${1%%\%*}"
  for part in "${parts[@]}"; do
    if [[ $part =~ ^([0-9]+)-([0-9]+)$ ]]; then seq "${BASH_REMATCH[1]}" "${BASH_REMATCH[2]}"; else echo "$part"; fi
  done
}

# "state exit reason" of each task of job $1, as lines "task state exit reason" (task - for a
# job that is not an array).
job_states() {
  local id=$1 lines line jobid task state code reason
  if lines=$(sacct -n -X -P -j "$id" --format=JobID,State,ExitCode,Reason 2>/dev/null) && [ -n "$lines" ]; then
    while IFS='|' read -r jobid state code reason; do
      state=${state%% *}
      if [[ $jobid == *_* ]]; then
        task=${jobid#*_} task=${task#[} task=${task%]}
        expand "$task" | while read -r k; do echo "$k $state $code ${reason:-None}"; done
      else
        echo "- $state $code ${reason:-None}"
      fi
    done <<<"$lines"
    return
  fi
  lines=$(scontrol -o show job "$id" 2>/dev/null) || return 0
  while read -r line; do
    task=$(grep -o ' ArrayTaskId=[^ ]*' <<<"$line" | cut -d= -f2 || true)
    state=$(grep -o ' JobState=[^ ]*' <<<"$line" | cut -d= -f2)
    code=$(grep -o ' ExitCode=[^ ]*' <<<"$line" | cut -d= -f2)
    reason=$(grep -o ' Reason=[^ ]*' <<<"$line" | cut -d= -f2)
    if [ -n "$task" ]; then
      expand "$task" | while read -r k; do echo "$k $state $code $reason"; done
    else
      echo "- $state $code $reason"
    fi
  done <<<"$lines"
}

# The latest array job that ran each shard, and the latest merge job.
declare -A job_of state_of
merge_id=""
if [ -f "$jobs_file" ]; then
  while IFS=$'\t' read -r kind id list _; do
    case $kind in
      array) for k in $(expand "$list"); do job_of[$k]=$id; done ;;
      merge) merge_id=$id ;;
    esac
  done <"$jobs_file"
fi
for id in $(printf '%s\n' "${job_of[@]}" | sort -u); do
  while read -r task state code reason; do
    [ -n "$task" ] && [ "$task" != - ] && state_of[$id.$task]="$state exit $code"
  done < <(job_states "$id")
done

echo "suite $suite, $shards shards${bench_args:+, bench arguments: $bench_args}, in $out"
printf '%-8s %-16s %s\n' shard trials "latest task"
resubmit=() complete=1
for ((k = 1; k <= shards; k++)); do
  file=$out/shard-$k.jsonl
  id=${job_of[$k]:-}
  slurm="never submitted"
  [ -z "$id" ] || slurm="${state_of[$id.$k]:-unknown to Slurm now} (job ${id}_$k)"
  line=$("$KDRRF" bench run --suite "$suite" --shard "$k/$shards" "${bench[@]}" -o "$file" --dry-run 2>&1) ||
    die "cannot check $file: $line"
  mine=$(sed -n 's/.*(shard [0-9]*\/[0-9]*: \([0-9][0-9]*\)).*/\1/p' <<<"$line")
  [ -n "$mine" ] || mine=$(sed -n 's/^suite [^:]*: \([0-9][0-9]*\) trials.*/\1/p' <<<"$line")
  todo=$(sed -n 's/.*, \([0-9][0-9]*\) to run,.*/\1/p' <<<"$line")
  [ -n "$todo" ] && [ -n "$mine" ] || die "unexpected output of bench run --dry-run: $line"
  if [ -f "$file" ]; then trials="$((mine - todo))/$mine done"; else trials="no file"; fi
  printf '%-8s %-16s %s\n' "$k/$shards" "$trials" "$slurm"
  [ "$todo" -eq 0 ] || complete=0
  case $slurm in
    PENDING* | RUNNING* | REQUEUED* | CONFIGURING* | COMPLETING* | RESIZING* | SUSPENDED*) ;;
    FAILED* | CANCELLED* | TIMEOUT* | NODE_FAIL* | OUT_OF_MEMORY* | PREEMPTED* | BOOT_FAIL* | DEADLINE*) resubmit+=("$k") ;;
    *) [ "$todo" -eq 0 ] || resubmit+=("$k") ;;
  esac
done

if [ -n "$merge_id" ]; then
  merge=$(job_states "$merge_id" | head -n1)
  read -r _ m_state m_code m_reason <<<"${merge:-- unknown - -}"
  echo "merge job $merge_id: $m_state${m_code:+ exit $m_code}${m_reason:+ ($m_reason)}, log $out/logs/merge-$merge_id.log"
fi
if [ -f "$out/merged.jsonl" ]; then
  echo "merged: $(wc -l <"$out/merged.jsonl") trials in $out/merged.jsonl, tables in $out/report.md"
else
  echo "merged: not yet ($out/merged.jsonl does not exist)"
fi
if [ ${#resubmit[@]} -gt 0 ]; then
  list=$(IFS=,; echo "${resubmit[*]}")
  echo "failed or stopped: shard(s) $list; the logs are $out/logs/shard-<job>_K.log"
  echo "resubmit them (they resume): scripts/slurm/submit.sh --out $out --only $list"
fi
[ $complete = 1 ] && [ ${#resubmit[@]} -eq 0 ]
