#!/usr/bin/env bash
# The final tables, every cell from one build: Table I (sim), Table II's emulation (real), the
# ablation, the full-physics executor's cells, the contact-aware cells and the camera cells.
# docs/results.md and the README's Table I are generated from the newest folder it wrote
# (scripts/results-page.sh).
#
#   bash scripts/final-tables.sh [BINARY] [RESULTS_DIR]
#   bash scripts/final-tables.sh --manifest [BINARY] RESULTS_DIR
#
# BINARY defaults to build/kdrrf, RESULTS_DIR to results/final-<commit>, the build's commit in 7 hex
# digits (results/final-7f749c9 for commit 7f749c999c). Every results file is resumed: run the
# script again (after a stop, or on another machine with the same commit built) and it runs only
# the trials that are missing. Each results line carries the commit that was built (kdrrf_commit);
# the script refuses to mix builds: every line in RESULTS_DIR must name one clean commit, by
# default this tree's HEAD. To go on with a build of an older commit (a worktree of it, built),
# name that commit: KDRRF_COMMIT=0adbd87676 bash scripts/final-tables.sh path/to/kdrrf-0adbd87
# (RESULTS_DIR then defaults to results/final-0adbd87). Keep the machine otherwise idle: planning
# time is wall time. Each trial's run file (with its trajectory) goes to RESULTS_DIR/runs, which is
# not committed.
#
# Planning time is wall time, and a virtual machine's speed can change under a run (another tenant
# of its host). Before every cell the script runs a speed probe, 10 trials of Table I's sorting
# with kdrrf-guided run as the cells run, and compares it trial by trial (`kdrrf bench compare`)
# with the set's first probe, RESULTS_DIR/speed/reference.jsonl, and logs it in speed/probes.tsv.
# Where the median time ratio over the trials that took the same decisions is outside
# 1 +- KDRRF_SPEED_TOLERANCE (0.15; two probes minutes apart differ by up to 0.1), the lines
# finished since the last probe that passed are moved to RESULTS_DIR/speed/set-aside.jsonl (the
# next run makes them again) and the script waits KDRRF_SPEED_WAIT seconds (600) and probes again,
# at most KDRRF_SPEED_TRIES times (6), then stops. KDRRF_SPEED_CHECK=0 turns the probe off.
#
# When the last cell is done the script writes RESULTS_DIR/MANIFEST.md: the command and its cells,
# the build, the machine, the dates and the trials of every file and cell, read from the lines
# (through `kdrrf bench report`). A folder of results/ with a MANIFEST.md is a published set.
# --manifest writes the manifest of a finished folder again without running a trial; its commit is
# KDRRF_COMMIT if set, else the one its lines name.
set -euo pipefail
cd "$(dirname "$0")/.."
manifest_only=false
if [[ "${1:-}" == --manifest ]]; then
  manifest_only=true
  shift
  [[ -n "${2:-}" ]] || { echo "final-tables: --manifest needs RESULTS_DIR" >&2; exit 2; }
fi
bin=${1:-build/kdrrf}

commits() { cat "$1"/*.jsonl 2>/dev/null | grep -o '"kdrrf_commit":"[^"]*"' | sort -u | cut -d'"' -f4 || true; }
if [[ -n "${KDRRF_COMMIT:-}" ]]; then
  head=$KDRRF_COMMIT
elif $manifest_only; then
  head=$(commits "$2" | tr '\n' ' ' | sed 's/ $//')
  if [[ -z "$head" || "$head" == *" "* ]]; then
    echo "final-tables: $2 holds results of build(s) '${head}'; expected one" >&2
    exit 1
  fi
else
  if [[ -n "$(git status --porcelain --untracked-files=no)" ]]; then
    echo "final-tables: the tree has changes; commit them and build first" >&2
    exit 1
  fi
  head=$(git describe --always --dirty --abbrev=10)  # as cmake/git_commit.cmake names the build
fi
if [[ "$head" == *-dirty || "$head" == unknown ]]; then
  echo "final-tables: build $head is not of a clean commit" >&2
  exit 1
fi
short=$(git rev-parse --short=7 "$head^{commit}" 2>/dev/null || echo "${head:0:7}")
out=${2:-results/final-$short}
check() {
  local seen
  seen=$(commits "$out" | tr '\n' ' ')
  if [[ -n "$seen" && "$seen" != "$head " ]]; then
    echo "final-tables: $out holds results of build(s) $seen; expected $head only" >&2
    exit 1
  fi
}
check

# The cells, in the order they run: results-file stem, then `kdrrf bench run` options. Table I first
# at the paper's 100 trials a cell (the headline; seeds 1-100 in blocks of 20, so that a run stopped
# part way leaves every cell with the same seeds), then its kdrrf cell on the full-physics executor,
# then Table II on both executors (every preset of a table in one cell, so that the machine's speed
# weighs on its rows alike), the contact-aware option on both executors, the camera
# cells (the slowest: every observation is rendered) and the ablation. The squeeze bound's cells
# are not here: their figures are the option's measurement (results/experiments/squeeze/).
cells=(
  "sim --suite sim --trials 20 --seeds 1"
  "sim --suite sim --trials 20 --seeds 21"
  "sim --suite sim --trials 20 --seeds 41"
  "sim --suite sim --trials 20 --seeds 61"
  "sim --suite sim --trials 20 --seeds 81"
  "sim-full --suite sim --trials 20 --executor full --planners kdrrf"
  "real-full --suite real --executor full --planners kdrrf,dhrrt,kdrrf-guided"
  "real --suite real"
  "contact-full --suite real --executor full --planners kdrrf --param contact_penalty=0.01"
  "contact --suite real --planners kdrrf --param contact_penalty=0.01"
  "real-camera --suite real --perception camera --planners kdrrf,dhrrt"
  "ablation --suite ablation"
)
# The files in the order of the tables, each with what it is and where the docs show it.
files=(sim sim-full real real-full contact contact-full real-camera ablation)
declare -A what=(
  [sim]="Table I: the simulation suite (the paper's Table I set-up), every preset"
  [sim-full]="Table I's kdrrf on the full-physics executor"
  [real]="Table II's emulation: the real-robot emulation suite (the paper's Table II set-up), every preset"
  [real-full]="Table II's emulation on the full-physics executor: kdrrf, dhrrt, kdrrf-guided"
  [contact]="contact-aware edges (contact_penalty=0.01): kdrrf on Table II's emulation"
  [contact-full]="contact-aware edges (contact_penalty=0.01): kdrrf on Table II's emulation, full-physics executor"
  [real-camera]="Table II's emulation with camera perception: kdrrf, dhrrt"
  [ablation]="the ablation: kdrrf-guided with one ingredient off per row, on the sim suite's scenes"
)
declare -A shown=(
  [sim]="README.md's Table I (kdrrf, kdrrf-guided, dhrrt); docs/results.md"
)

probe_cell=(--suite sim --tasks sorting --planners kdrrf-guided --trials 10)
tolerance=${KDRRF_SPEED_TOLERANCE:-0.15}
last_pass=""  # finished_at (UTC) up to which this run's lines were made at the reference speed

# Moves the lines finished after $1 out of the cells' files, into speed/set-aside.jsonl.
set_aside() {
  local f kept moved n
  for f in "$out"/*.jsonl; do
    kept=$(mktemp) moved=$(mktemp)
    awk -v after="$1" -v kept="$kept" -v moved="$moved" '{
      t = ""
      if (match($0, /"finished_at":"[^"]*"/)) t = substr($0, RSTART + 15, RLENGTH - 16)
      print > ((t != "" && t > after) ? moved : kept)
    }' "$f"
    n=$(wc -l <"$moved")
    if ((n > 0)); then
      cat "$moved" >>"$out/speed/set-aside.jsonl"
      redo=true
      chmod 644 "$kept"
      mv "$kept" "$f"
      echo "final-tables: set aside $n line(s) of $f finished after $1"
    else
      rm -f "$kept"
    fi
    rm -f "$moved"
  done
}

# One probe: 0 when the machine runs at the reference's speed (or the probe became the reference).
probe() {
  local tmp runs row same ratio
  tmp=$(mktemp -u) runs=$(mktemp -d)
  if ! "$bin" bench run -o "$tmp" --runs-dir "$runs" "${probe_cell[@]}" >"$runs/log" 2>&1; then
    cat "$runs/log" >&2
    exit 1
  fi
  rm -rf "$runs"
  if [[ ! -s "$out/speed/reference.jsonl" ]]; then
    mv "$tmp" "$out/speed/reference.jsonl"
    echo "final-tables: speed reference written ($out/speed/reference.jsonl)"
    return 0
  fi
  row=$("$bin" bench compare "$out/speed/reference.jsonl" "$tmp" | grep -E '^\| sim \| sorting \| kdrrf-guided \|' || true)
  rm -f "$tmp"
  same=$(awk -F'|' '{gsub(/ /, "", $6); print $6}' <<<"$row")
  ratio=$(awk -F'|' '{gsub(/ /, "", $11); print $11}' <<<"$row")
  if [[ "$same" != 10 || ! "$ratio" =~ ^[0-9.]+$ ]]; then
    echo "final-tables: the speed probe took other decisions than its reference ($same of 10 the same): is $bin the build of $out?" >&2
    exit 1
  fi
  local verdict=pass
  awk -v r="$ratio" -v t="$tolerance" 'BEGIN { exit !(r >= 1 - t && r <= 1 + t) }' || verdict=fail
  printf '%s\t%s\t%s\n' "$(date -u +%Y-%m-%dT%H:%M:%SZ)" "$ratio" "$verdict" >>"$out/speed/probes.tsv"
  echo "final-tables: speed probe at ${ratio}x the reference's time ($verdict: 1 +- $tolerance)"
  [[ $verdict == pass ]]
}

# Probes until the machine runs at the reference's speed; what was made since the last pass is set aside.
speed_check() {
  [[ "${KDRRF_SPEED_CHECK:-1}" != 0 ]] || return 0
  mkdir -p "$out/speed"
  local started try
  for ((try = 1; try <= ${KDRRF_SPEED_TRIES:-6}; ++try)); do
    started=$(date -u +%Y-%m-%dT%H:%M:%SZ)
    if probe; then
      last_pass=$started
      return 0
    fi
    [[ -z "$last_pass" ]] || set_aside "$last_pass"
    last_pass=""
    if ((try < ${KDRRF_SPEED_TRIES:-6})); then
      echo "final-tables: waiting ${KDRRF_SPEED_WAIT:-600} s for the machine (try $try)"
      sleep "${KDRRF_SPEED_WAIT:-600}"
    fi
  done
  echo "final-tables: the machine stayed off the reference's speed; run the script again later" >&2
  exit 1
}

ran=false
run() {  # results-file stem, then bench run options
  local stem=$1
  shift
  if ! "$bin" bench run --dry-run -o "$out/$stem.jsonl" "$@" | grep -q ', 0 to run,'; then
    speed_check
    ran=true
  fi
  echo "== $stem: $*"
  "$bin" bench run -o "$out/$stem.jsonl" --runs-dir "$out/runs/$stem" "$@"
  check  # a binary built from another commit shows here, after its first cell
}

# One file's provenance, as `kdrrf bench report` gives it: "Trials: N in all, K per cell; scene
# seeds A–B (...); budgets X–Y s of planning; machine: M; kdrrf V; finished T0 to T1."
provenance() {
  local lines
  lines=$("$bin" bench report "$1" | grep '^Trials: ' || true)
  if [[ -z "$lines" || "$lines" == *$'\n'* ]]; then
    echo "final-tables: $1: expected one suite's Trials line from kdrrf bench report" >&2
    exit 1
  fi
  echo "$lines"
}
field() {  # sed expression's first group, from a Trials line
  sed -E "s/$1/\\1/" <<<"$2"
}

write_manifest() {
  local m="$out/MANIFEST.md" tmp stem f line n per ncells rows seeds budgets first last total=0
  local -a machines=() versions=() firsts=() lasts=() table=()
  for f in "$out"/*.jsonl; do
    stem=$(basename "$f" .jsonl)
    [[ -n "${what[$stem]:-}" ]] || { echo "final-tables: $f is no cell of this script" >&2; exit 1; }
  done
  for stem in "${files[@]}"; do
    f="$out/$stem.jsonl"
    [[ -s "$f" ]] || { echo "final-tables: $f is missing" >&2; exit 1; }
    line=$(provenance "$f")
    n=$(field '^Trials: ([0-9]+) in all.*' "$line")
    [[ "$n" =~ ^[0-9]+$ ]] || { echo "final-tables: $f: cannot read '$line'" >&2; exit 1; }
    per=$(field '.* in all, ([^ ]+) per cell.*' "$line")
    seeds=$(field '.*; scene seeds ([^ ]+) .*' "$line")
    budgets=$(field '.*; budgets ([^ ]+) s of planning.*' "$line")
    machines+=("$(field '.*; machine: (.*); kdrrf .*' "$line")")
    versions+=("$(field '.*; kdrrf (.*); finished .*' "$line")")
    first=$(field '.*; finished (.*) to .*' "$line")
    last=$(field '.*; finished .* to (.*)\.$' "$line")
    firsts+=("$first") lasts+=("$last")
    ncells=$(grep -o '"key":"[^"]*"' "$f" | sed -E 's#/seed-[0-9]+"$##' | sort -u | wc -l)
    rows=$(grep -o '"key":"[^"]*"' "$f" | cut -d/ -f3 | sort -u | paste -sd, | sed 's/,/, /g')
    total=$((total + n))
    table+=("| \`$stem.jsonl\` | ${what[$stem]} | $n | $ncells × $per | $rows | $seeds | $budgets | $first to $last | ${shown[$stem]:-docs/results.md} |")
  done
  local built
  built=$(git log -1 --format='%H, committed %cI' "$head^{commit}" 2>/dev/null || echo "not in this repository's history")
  tmp=$(mktemp)
  {
    echo "# $out"
    echo
    echo "A published set of results: the final tables, every cell measured from one build by"
    echo "\`scripts/final-tables.sh\`, which writes this file from the results lines (after its last"
    echo "cell, or with \`--manifest\`). docs/results.md and the README's Table I are generated"
    echo "from the newest published set (\`bash scripts/results-page.sh\`)."
    echo
    echo "- Build: commit $head ($built); the lines say kdrrf $(printf '%s\n' "${versions[@]}" | sort -u | paste -sd';' | sed 's/;/; /g')"
    echo "- Machine: $(printf '%s\n' "${machines[@]}" | sort -u | paste -sd';' | sed 's/;/; /g') (the CPU, the host's name, trials run at a time x threads per trial)"
    echo "- Trials finished: $(printf '%s\n' "${firsts[@]}" | sort | head -1) to $(printf '%s\n' "${lasts[@]}" | sort | tail -1) (UTC)"
    echo "- Trials: $total in ${#files[@]} files"
    if [[ -s "$out/speed/reference.jsonl" && -s "$out/speed/probes.tsv" ]]; then
      local ref aside=0 probes first_probe
      ref=$(provenance "$out/speed/reference.jsonl")
      probes=$(wc -l <"$out/speed/probes.tsv")
      first_probe=$(head -1 "$out/speed/probes.tsv" | cut -f1)
      [[ ! -s "$out/speed/set-aside.jsonl" ]] || aside=$(wc -l <"$out/speed/set-aside.jsonl")
      echo "- Speed: $probes probes (speed/probes.tsv) against speed/reference.jsonl (finished"
      echo "  $(field '.*; finished (.*)\.$' "$ref")); every line finished after the first probe ($first_probe)"
      echo "  was made between two probes within 1 ± $tolerance of the reference's time; $aside line(s) that"
      echo "  were not are in speed/set-aside.jsonl (made again since)"
    fi
    echo
    echo "## Command"
    echo
    echo '```'
    echo "KDRRF_COMMIT=$head bash scripts/final-tables.sh path/to/kdrrf-$short $out"
    echo '```'
    echo
    echo "path/to/kdrrf-$short: kdrrf built from commit $head (in a clean checkout of that commit with"
    echo "it built in build/, \`bash scripts/final-tables.sh\` alone does the same). The script runs these"
    echo "cells in this order, each resuming its results file; each trial's run file went to runs/, which"
    echo "is not committed:"
    echo
    echo '```'
    local cell
    for cell in "${cells[@]}"; do
      stem=${cell%% *}
      echo "kdrrf bench run -o $out/$stem.jsonl --runs-dir $out/runs/$stem ${cell#* }"
    done
    echo '```'
    echo
    echo "## Files"
    echo
    echo "Trials per file and per cell (a cell: one task and one row), scene seeds, planning budgets"
    echo "and the first and last trial's finished_at, from each file's lines; rows: the planners (with"
    echo "@executor or @perception where not the default), or the ablation's variants."
    echo
    echo "| File | What | Trials | Cells × trials | Rows | Scene seeds | Budgets (s) | Finished (UTC) | In the docs |"
    echo "|---|---|--:|---|---|---|---|---|---|"
    printf '%s\n' "${table[@]}"
  } >"$tmp"
  chmod 644 "$tmp"
  mv "$tmp" "$m"
  echo "final-tables: wrote $m"
}

if $manifest_only; then
  write_manifest
  exit 0
fi
mkdir -p "$out/runs"
redo=true  # set again when a probe sets lines aside: the cells run again until none was
while $redo; do
  redo=false
  for cell in "${cells[@]}"; do
    # shellcheck disable=SC2086  # the options are words without spaces
    run ${cell}
  done
  if $ran; then speed_check; fi  # the last cell's lines too were made at the reference's speed
  ran=false
done
check
write_manifest
echo "final-tables: all cells done in $out, every line from build $head"
