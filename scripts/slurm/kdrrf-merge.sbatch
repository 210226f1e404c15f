#!/bin/bash
# Joins the shard files of kdrrf-array.sbatch into KDRRF_OUT/merged.jsonl and writes the tables to
# KDRRF_OUT/report.md. submit.sh runs it after the array (--dependency=afterok). Same environment
# as kdrrf-array.sbatch (KDRRF_OUT, KDRRF_SUITE, KDRRF_SHARDS required here, KDRRF_BENCH_ARGS, KDRRF).
#SBATCH --job-name=kdrrf-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=kdrrf-merge-%j.log
set -euo pipefail

fail() { echo "kdrrf-merge: $*" >&2; exit 2; }

out=${KDRRF_OUT:?kdrrf-merge: set KDRRF_OUT to the output folder}
suite=${KDRRF_SUITE:-sim}
n=${KDRRF_SHARDS:?kdrrf-merge: set KDRRF_SHARDS to the number of shards}
kdrrf=${KDRRF:-${SLURM_SUBMIT_DIR:-$PWD}/build/kdrrf}
[[ $n =~ ^[1-9][0-9]*$ ]] || fail "KDRRF_SHARDS='$n' is not a positive integer"
[ -x "$kdrrf" ] || fail "KDRRF='$kdrrf' is not an executable file"
read -r -a extra <<<"${KDRRF_BENCH_ARGS:-}"

# Every shard file must be there and hold all of its trials: afterok only says the tasks exited 0,
# not that their files landed in this folder (a node-local output path, a file removed since).
files=() problems=()
for ((k = 1; k <= n; k++)); do
  file=$out/shard-$k.jsonl
  if [ ! -f "$file" ]; then
    problems+=("shard $k/$n: $file is missing")
    continue
  fi
  # The dry run counts the shard's trials that the file does not hold yet, with the run's options.
  line=$("$kdrrf" bench run --suite "$suite" --shard "$k/$n" "${extra[@]}" -o "$file" --dry-run 2>&1) ||
    fail "shard $k/$n: cannot check $file: $line"
  todo=$(sed -n 's/.*, \([0-9][0-9]*\) to run,.*/\1/p' <<<"$line")
  [ -n "$todo" ] || fail "shard $k/$n: unexpected output of bench run --dry-run: $line"
  if [ "$todo" -ne 0 ]; then
    problems+=("shard $k/$n: $file lacks $todo of its trials (the task failed or was stopped)")
  fi
  files+=("$file")
done
if [ ${#problems[@]} -gt 0 ]; then
  printf 'kdrrf-merge: not merging:\n' >&2
  printf '  %s\n' "${problems[@]}" >&2
  echo "kdrrf-merge: see scripts/slurm/status.sh $out; resubmit a shard K with scripts/slurm/submit.sh --out $out --only K" >&2
  exit 1
fi

"$kdrrf" bench merge -o "$out/merged.jsonl" "${files[@]}" || fail "bench merge of $n shard files failed"
"$kdrrf" bench report "$out/merged.jsonl" -o "$out/report.md" || fail "bench report of $out/merged.jsonl failed"
echo "kdrrf-merge: $(wc -l <"$out/merged.jsonl") trials from $n shards -> $out/merged.jsonl, tables -> $out/report.md"
