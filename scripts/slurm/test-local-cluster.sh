#!/usr/bin/env bash
# Tests scripts/slurm/ on a one-node Slurm cluster that it starts on this machine and stops again:
# the quick suite in 4 shards through submit.sh, one shard cancelled mid-run and resubmitted, a
# failing shard that keeps the merge from running, a merge that finds a shard file missing; the
# merged results must hold every trial of the quick suite once, with the same decisions as the
# suite run directly here. Installs nothing: the Slurm and MUNGE packages come from
# scripts/install-deps.sh. Takes KDRRF (default build/kdrrf); keeps its folder when
# KDRRF_SLURM_TEST_KEEP=1 or when it fails.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
KDRRF=${KDRRF:-$repo/build/kdrrf}
[[ $KDRRF == /* ]] || KDRRF=$PWD/$KDRRF
export KDRRF
timeout_s=${KDRRF_SLURM_TEST_TIMEOUT:-600}
# Three times the quick suite's 20 s budgets: its slowest goal trial plans about 19 s, and a trial
# that ends at the goal replays exactly only if the budget does not cut it short on a busy machine.
bench_args=(--budget-scale 3)
shards=4

started=$SECONDS
say() { printf '[%4ds] %s\n' $((SECONDS - started)) "$*"; }
die() { echo "test-local-cluster: FAILED: $*" >&2; exit 1; }

[ -x "$KDRRF" ] || die "KDRRF='$KDRRF' is not an executable file (build kdrrf first, or set KDRRF)"
missing=()
for c in munged mungekey slurmctld slurmd sbatch squeue sinfo scontrol scancel python3; do
  command -v "$c" >/dev/null || missing+=("$c")
done
[ ${#missing[@]} -eq 0 ] || die "missing commands: ${missing[*]} (install the packages with scripts/install-deps.sh)"

# As root the daemons run as root, as on a real node. Otherwise slurmctld and slurmd run as this
# user, which lets slurmd start jobs of this user only: enough here.
user=$(id -un)
# munged refuses group- or world-writable folders, which another umask would make.
umask 022

tmp=$(mktemp -d "${TMPDIR:-/tmp}/kdrrf-slurm-test.XXXXXX")
# munged wants its socket's folders searchable by everyone, and its key folder private.
chmod 755 "$tmp"
mkdir -p "$tmp/run" "$tmp/log" "$tmp/state" "$tmp/spool" "$tmp/munge"
chmod 700 "$tmp/munge"
out=$tmp/out
export SLURM_CONF=$tmp/slurm.conf
munged_pid="" slurmctld_pid="" slurmd_pid=""

alive() { [ -n "$1" ] && kill -0 "$1" 2>/dev/null; }
stop() { # stop: PID NAME: TERM, then KILL after 10 s
  alive "$1" || return 0
  kill "$1" 2>/dev/null || true
  for _ in $(seq 50); do alive "$1" || break; sleep 0.2; done
  if alive "$1"; then
    echo "test-local-cluster: $2 (pid $1) ignored TERM, killing it" >&2
    kill -9 "$1" 2>/dev/null || true
  fi
  wait "$1" 2>/dev/null || true
}
cleanup() {
  local status=$?
  set +e
  # Jobs first: their slurmstepd processes would outlive slurmd.
  if alive "$slurmctld_pid"; then
    job_ids=$(squeue -h -o %A 2>/dev/null | sort -u)
    [ -z "$job_ids" ] || scancel $job_ids 2>/dev/null
    for _ in $(seq 100); do [ -z "$(squeue -h 2>/dev/null)" ] && break; sleep 0.2; done
  fi
  if alive "$slurmd_pid"; then
    # Processes of jobs that did not end on scancel, as this node's slurmd lists them.
    pids=$(scontrol listpids 2>/dev/null | awk 'NR > 1 && $1 ~ /^[0-9]+$/ { print $1 }')
    [ -z "$pids" ] || kill -9 $pids 2>/dev/null
  fi
  stop "$slurmd_pid" slurmd
  stop "$slurmctld_pid" slurmctld
  stop "$munged_pid" munged
  if [ $status -ne 0 ]; then
    for f in "$tmp"/log/slurmctld.log "$tmp"/log/slurmd.log "$tmp"/log/munged.log "$out"/logs/*.log; do
      [ -f "$f" ] && { echo "--- last lines of $f"; tail -n 15 "$f"; }
    done >&2
    echo "test-local-cluster: FAILED after $((SECONDS - started)) s; everything is in $tmp" >&2
  elif [ "${KDRRF_SLURM_TEST_KEEP:-0}" = 1 ]; then
    echo "test-local-cluster: kept $tmp"
  else
    rm -rf "$tmp"
  fi
  exit $status
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

wait_until() { # wait_until SECONDS WHAT COMMAND...: polls COMMAND until it succeeds
  local limit=$1 what=$2 deadline=$((SECONDS + $1))
  shift 2
  until "$@"; do
    if [ $SECONDS -ge $deadline ]; then
      squeue 2>&1 | sed 's/^/  squeue: /' >&2 || true
      die "timed out after ${limit} s waiting for $what"
    fi
    sleep 0.5
  done
}
job_field() { # job_field JOB FIELD: a field of scontrol show job (JOB may be ARRAYID_K)
  scontrol -o show job "$1" 2>/dev/null | grep -o " $2=[^ ]*" | head -n1 | cut -d= -f2 || true
}
finished() { # a job or array task in a final state
  case $(job_field "$1" JobState) in
    COMPLETED | FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY | BOOT_FAIL | DEADLINE | PREEMPTED) return 0 ;;
    *) return 1 ;;
  esac
}
none_queued() { [ -z "$(squeue -h -r -j "$1" 2>/dev/null)" ]; }
expect_state() { # expect_state JOB STATE
  local state
  state=$(job_field "$1" JobState)
  [ "$state" = "$2" ] || die "job $1 is $state, expected $2 (reason $(job_field "$1" Reason), exit $(job_field "$1" ExitCode))"
}
last_job() { awk -F'\t' -v kind="$1" '$1 == kind { id = $2 } END { print id }' "$out/jobs.tsv"; }
lines() { if [ -f "$1" ]; then wc -l <"$1"; else echo 0; fi; }

# The same decisions: every trial of the direct run once in the merged file, with the same outcome,
# actions and every other field that is not a time, a host or how the run was split up.
compare() { # compare DIRECT MERGED
  python3 - "$1" "$2" <<'EOF'
import json, sys
from collections import Counter

def read(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]

direct, merged = read(sys.argv[1]), read(sys.argv[2])
provenance = {"phases_s", "finished_at", "host", "cpu", "jobs", "threads", "shard"}
def compared(field, line):
    if field in provenance or field.endswith("_time_s"):
        return False
    # Work done until the budget ran out is a time measurement too.
    return not (field == "rollouts" and line.get("outcome") == "budget")

problems = []
counts = Counter(line["key"] for line in merged)
problems += [f"{key}: {n} lines in the merged file" for key, n in counts.items() if n != 1]
want = {line["key"]: line for line in direct}
got = {line["key"]: line for line in merged}
problems += [f"{key}: missing from the merged file" for key in sorted(want.keys() - got.keys())]
problems += [f"{key}: in the merged file, not in the suite" for key in sorted(got.keys() - want.keys())]
for key in sorted(want.keys() & got.keys()):
    a, b = want[key], got[key]
    fields = sorted(f for f in set(a) | set(b) if compared(f, a) or compared(f, b))
    differ = [f for f in fields if a.get(f) != b.get(f)]
    if differ:
        problems.append(f"{key}: direct {a['outcome']}/{a['num_actions']} actions, merged "
                        f"{b['outcome']}/{b['num_actions']} actions; fields that differ: {', '.join(differ)}")
if problems:
    print("\n".join(problems))
    sys.exit(1)
print(f"{len(got)} trials, each once, the same decisions as the direct run")
EOF
}

# --- The suite run directly, two trials at a time: the reference, and its key list.
say "direct run: $KDRRF bench run --suite quick --jobs 2 ${bench_args[*]}"
t0=$SECONDS
"$KDRRF" bench run --suite quick --jobs 2 "${bench_args[@]}" -o "$tmp/direct.jsonl" >"$tmp/direct.log" 2>&1 ||
  { tail -n 20 "$tmp/direct.log" >&2; die "the direct run of the quick suite failed"; }
total=$(lines "$tmp/direct.jsonl")
suite_size=$("$KDRRF" bench run --suite quick "${bench_args[@]}" -o "$tmp/direct.jsonl" --dry-run |
  sed -n 's/^suite quick: \([0-9][0-9]*\) trials, \([0-9][0-9]*\) already in.*/\1 \2/p')
[ "$suite_size" = "$total $total" ] || die "the direct run wrote $total lines; bench run --dry-run says: $suite_size (trials, done)"
say "direct run: $total trials in $((SECONDS - t0)) s"

# --- A one-node cluster: MUNGE with its own key and socket, slurmctld and slurmd, all in $tmp.
host=$(hostname -s)
cpus=$(nproc)
# RealMemory a little below the total: a node reporting less than its RealMemory is drained.
memory=$(awk '/^MemTotal:/ { print int($2 / 1024 * 0.9) }' /proc/meminfo)
port_free() { ! (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }
port=$((20000 + RANDOM % 20000))
until port_free $port && port_free $((port + 1)); do port=$((port + 2)); done
cat >"$SLURM_CONF" <<EOF
# One-node test cluster of scripts/slurm/test-local-cluster.sh
ClusterName=kdrrf-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/run/munge.socket
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/run/slurmctld.pid
SlurmdPidFile=$tmp/run/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
# CPUs are what a job takes: two 1-CPU tasks run at once on a 2-core machine.
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
# No cgroups: processes are tracked through /proc, no task containment.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
# No slurmdbd, so no sacct: scontrol keeps finished jobs for MinJobAge s, jobcomp writes a record each.
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$tmp/log/jobcomp.txt
MinJobAge=3600
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
KillWait=5
InactiveLimit=0
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
mungekey --create --keyfile="$tmp/munge/munge.key" >/dev/null
munged --foreground --key-file="$tmp/munge/munge.key" --socket="$tmp/run/munge.socket" \
  --pid-file="$tmp/run/munged.pid" --log-file="$tmp/log/munged.log" --seed-file="$tmp/munge/munged.seed" \
  >"$tmp/log/munged.out" 2>&1 &
munged_pid=$!
wait_until 30 "munged's socket" test -S "$tmp/run/munge.socket"
slurmctld -D -f "$SLURM_CONF" >"$tmp/log/slurmctld.out" 2>&1 &
slurmctld_pid=$!
slurmd -D -f "$SLURM_CONF" -N "$host" >"$tmp/log/slurmd.out" 2>&1 &
slurmd_pid=$!
node_idle() {
  alive "$slurmctld_pid" || die "slurmctld exited: $(tail -n 5 "$tmp/log/slurmctld.out")"
  alive "$slurmd_pid" || die "slurmd exited: $(tail -n 5 "$tmp/log/slurmd.out")"
  [ "$(sinfo -h -N -n "$host" -o %t 2>/dev/null)" = idle ]
}
wait_until 60 "node $host to be idle in sinfo" node_idle
say "cluster: node $host idle, $cpus CPUs, ${memory} MiB, ports $port-$((port + 1)), $SLURM_CONF"

# --- All shards; shard 1 cancelled after its first trial, while it runs its second.
t0=$SECONDS
"$here/submit.sh" --suite quick --shards $shards --out "$out" -- "${bench_args[@]}" | sed 's/^/  submit.sh: /'
array1=$(last_job array) merge1=$(last_job merge)
[ -n "$array1" ] && [ -n "$merge1" ] || die "submit.sh recorded no job ids in $out/jobs.tsv"
k=1
mid_run() { [ "$(job_field "${array1}_$k" JobState)" = RUNNING ] && [ "$(lines "$out/shard-$k.jsonl")" -ge 1 ]; }
wait_until "$timeout_s" "shard $k to finish its first trial" mid_run
[ "$(lines "$out/shard-$k.jsonl")" -lt $((total / shards)) ] || die "shard $k finished before it could be cancelled"
scancel "${array1}_$k"
wait_until 60 "task ${array1}_$k to end after scancel" finished "${array1}_$k"
expect_state "${array1}_$k" CANCELLED
kept=$(lines "$out/shard-$k.jsonl")
cp "$out/shard-$k.jsonl" "$tmp/shard-$k.cancelled"
say "cancelled task ${array1}_$k with $kept of its $((total / shards)) trials in its file"
wait_until "$timeout_s" "the other tasks of array $array1" none_queued "$array1"
wait_until 60 "merge job $merge1 to be dropped" finished "$merge1"
expect_state "$merge1" CANCELLED
[ "$(job_field "$merge1" Reason)" = DependencyNeverSatisfied ] || die "merge job $merge1: reason $(job_field "$merge1" Reason)"
[ ! -e "$out/merged.jsonl" ] && [ ! -e "$out/logs/merge-$merge1.log" ] || die "merge job $merge1 ran after a cancelled shard"
for j in $(seq 1 $shards); do [ $j = $k ] || expect_state "${array1}_$j" COMPLETED; done
status=0
"$here/status.sh" "$out" >"$tmp/status-cancelled.txt" || status=$?
sed 's/^/  status.sh: /' "$tmp/status-cancelled.txt"
[ $status -ne 0 ] && grep -q "^$k/$shards .*CANCELLED" "$tmp/status-cancelled.txt" &&
  grep -q -- "--only $k\$" "$tmp/status-cancelled.txt" || die "status.sh did not report shard $k as cancelled"
say "array $array1: merge job $merge1 did not run (afterok), status.sh names shard $k ($((SECONDS - t0)) s)"

# --- Shard 1 resubmitted alone: it appends to its file, and a new merge job runs.
t0=$SECONDS
"$here/submit.sh" --out "$out" --only $k | sed 's/^/  submit.sh: /'
array2=$(last_job array) merge2=$(last_job merge)
[ "$array2" != "$array1" ] || die "submit.sh --only $k submitted no array job"
wait_until "$timeout_s" "merge job $merge2" finished "$merge2"
expect_state "${array2}_$k" COMPLETED
expect_state "$merge2" COMPLETED
cmp -s -n "$(stat -c %s "$tmp/shard-$k.cancelled")" "$tmp/shard-$k.cancelled" "$out/shard-$k.jsonl" ||
  die "the resubmitted shard $k rewrote the lines it had"
grep -q "shard $k/$shards: $((total / shards))), $kept already in" "$out/logs/shard-${array2}_$k.log" ||
  die "the resubmitted shard $k did not resume from its $kept trials (log $out/logs/shard-${array2}_$k.log)"
[ -s "$out/report.md" ] || die "the merge job wrote no $out/report.md"
result=$(compare "$tmp/direct.jsonl" "$out/merged.jsonl") || die "merged results against the direct run:
$result"
"$here/status.sh" "$out" >"$tmp/status-done.txt" || { cat "$tmp/status-done.txt"; die "status.sh: not complete"; }
say "resubmitted shard $k (array $array2, merge $merge2): $result ($((SECONDS - t0)) s)"

# --- Faults: a binary that cannot run is refused at submission; one that crashes on the node
# fails its task, and the merge must not run; a merge that finds a shard file missing fails.
t0=$SECONDS
merged_sum=$(sha256sum <"$out/merged.jsonl")
jobs_before=$(lines "$out/jobs.tsv")
if KDRRF=/bin/false "$here/submit.sh" --out "$out" --only 3 >"$tmp/submit-false.txt" 2>&1; then
  die "submit.sh accepted KDRRF=/bin/false"
fi
grep -q "kdrrf rejects these settings" "$tmp/submit-false.txt" && [ "$(lines "$out/jobs.tsv")" = "$jobs_before" ] ||
  die "submit.sh with KDRRF=/bin/false: $(cat "$tmp/submit-false.txt")"
cat >"$tmp/crashing-kdrrf" <<EOF
#!/bin/bash
# Answers submit.sh's dry run, then fails as a binary that crashes on a node would.
for a in "\$@"; do [ "\$a" = --dry-run ] && exec "$KDRRF" "\$@"; done
echo "crashing-kdrrf: simulated crash" >&2
exit 3
EOF
chmod +x "$tmp/crashing-kdrrf"
KDRRF=$tmp/crashing-kdrrf "$here/submit.sh" --out "$out" --only 3 | sed 's/^/  submit.sh: /'
array3=$(last_job array) merge3=$(last_job merge)
wait_until 120 "merge job $merge3 to be dropped" finished "$merge3"
expect_state "${array3}_3" FAILED
expect_state "$merge3" CANCELLED
grep -q "shard 3/$shards failed: kdrrf bench run exited with 3" "$out/logs/shard-${array3}_3.log" ||
  die "the failed task's log does not say which shard failed"
status=0
"$here/status.sh" "$out" >"$tmp/status-failed.txt" || status=$?
sed 's/^/  status.sh: /' "$tmp/status-failed.txt"
[ $status -ne 0 ] && grep -q "^3/$shards .*FAILED exit 3:0" "$tmp/status-failed.txt" &&
  grep -q -- "--only 3\$" "$tmp/status-failed.txt" || die "status.sh did not report shard 3 as failed"
[ "$(sha256sum <"$out/merged.jsonl")" = "$merged_sum" ] || die "merged.jsonl changed after a failed shard"
say "crashing shard 3 (array $array3): exit 3, merge job $merge3 did not run, status.sh names shard 3"

mv "$out/shard-4.jsonl" "$tmp/shard-4.jsonl"
head -n -1 "$out/shard-2.jsonl" >"$tmp/shard-2.short" && cp "$out/shard-2.jsonl" "$tmp/shard-2.jsonl"
cp "$tmp/shard-2.short" "$out/shard-2.jsonl"
"$here/submit.sh" --out "$out" --merge-only | sed 's/^/  submit.sh: /'
merge4=$(last_job merge)
wait_until 120 "merge job $merge4" finished "$merge4"
expect_state "$merge4" FAILED
log=$out/logs/merge-$merge4.log
grep -q "shard 4/$shards: $out/shard-4.jsonl is missing" "$log" && grep -q "shard 2/$shards: .* lacks 1 of its trials" "$log" ||
  die "merge job $merge4 did not name the missing and the short shard: $(cat "$log")"
[ "$(sha256sum <"$out/merged.jsonl")" = "$merged_sum" ] || die "merged.jsonl changed after a failed merge"
mv "$tmp/shard-4.jsonl" "$out/shard-4.jsonl" && cp "$tmp/shard-2.jsonl" "$out/shard-2.jsonl"
say "merge-only job $merge4 with shard 4 missing and shard 2 short: failed, naming both ($((SECONDS - t0)) s)"

say "test-local-cluster: passed in $((SECONDS - started)) s"
