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
# built), name that commit: KDRRF_COMMIT=50780cb218 bash scripts/final-tables.sh
# ../bench/build/kdrrf results/final. Keep the machine otherwise idle: planning time is wall time.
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

# The cells that compare executors and perception first (issues #13 and #16), with the simple
# executor's cells of the same planners; then the contact-aware option on both executors (issue
# #13); then the rest of Table II, Table I and the ablation. The squeeze bound's cells are not
# here: the bound changed after build 50780cb218 (docs/planners.md), and its cells ran from the
# build that has the change (docs/benchmark.md, results/options/).
run real-full --suite real --executor full --planners kdrrf,dhrrt,kdrrf-guided
run real-camera --suite real --perception camera --planners kdrrf,dhrrt
run real --suite real --planners kdrrf,dhrrt,kdrrf-guided
run contact-full --suite real --executor full --planners kdrrf --param contact_penalty=0.01
run sim-full --suite sim --trials 20 --executor full --planners kdrrf
run contact --suite real --planners kdrrf --param contact_penalty=0.01
run real --suite real
run sim --suite sim --trials 20
run ablation --suite ablation
check
echo "final-tables: all cells done in $out, every line from build $head"
