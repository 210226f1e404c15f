#!/usr/bin/env bash
# The final tables of docs/benchmark.md, every cell from one build: Table I (sim), Table II's
# emulation (real), the ablation, the full-physics executor's cells and the camera cells.
#
#   bash scripts/final-tables.sh [BINARY] [RESULTS_DIR]
#
# BINARY defaults to build/kdrrf, RESULTS_DIR to results/final. Every results file is resumed: run
# the script again (after a stop, or on another machine with the same commit built) and it runs
# only the trials that are missing. Each results line carries the commit that was built
# (kdrrf_commit); the script refuses to mix builds: every line in RESULTS_DIR must name one clean
# commit, by default this tree's HEAD. To go on with a build of an older commit (a worktree of it,
# built), name that commit: KDRRF_COMMIT=0adbd87676 bash scripts/final-tables.sh
# /work/bin/kdrrf-0adbd87 results/rerun. Keep the machine otherwise idle: planning time is wall time.
# Each trial's run file (with its trajectory) goes to RESULTS_DIR/runs, which is not committed.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/kdrrf}
out=${2:-results/final}
mkdir -p "$out/runs"
if [[ -n "${KDRRF_COMMIT:-}" ]]; then
  head=$KDRRF_COMMIT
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
commits() { cat "$out"/*.jsonl 2>/dev/null | grep -o '"kdrrf_commit":"[^"]*"' | sort -u | cut -d'"' -f4 || true; }
check() {
  local seen
  seen=$(commits | tr '\n' ' ')
  if [[ -n "$seen" && "$seen" != "$head " ]]; then
    echo "final-tables: $out holds results of build(s) $seen; expected $head only" >&2
    exit 1
  fi
}
check

run() {  # results-file-stem, then bench run options
  local stem=$1
  shift
  echo "== $stem: $*"
  "$bin" bench run -o "$out/$stem.jsonl" --runs-dir "$out/runs/$stem" "$@"
  check  # a binary built from another commit shows here, after its first cell
}

# Table I and its cell on the full-physics executor first (the headline, and issue #13's sim
# figures), then Table II on both executors and the rest of the real suite, the contact-aware option
# on both executors, the camera cells (the slowest: every observation is rendered) and the
# ablation. The squeeze bound's cells are not here: their figures are the option's measurement in
# docs/benchmark.md (results/options/).
run sim-full --suite sim --trials 20 --executor full --planners kdrrf
run sim --suite sim --trials 20
run real-full --suite real --executor full --planners kdrrf,dhrrt,kdrrf-guided
run real --suite real --planners kdrrf,dhrrt,kdrrf-guided
run real --suite real
run contact-full --suite real --executor full --planners kdrrf --param contact_penalty=0.01
run contact --suite real --planners kdrrf --param contact_penalty=0.01
run real-camera --suite real --perception camera --planners kdrrf,dhrrt
run ablation --suite ablation
check
echo "final-tables: all cells done in $out, every line from build $head"
