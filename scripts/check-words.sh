#!/usr/bin/env bash
# The tree speaks of the product only: no numbered work periods, no references to the project's
# own issue numbers, no account of when CI last ran and no absolute paths of a build machine, in
# code, tests, docs, scripts or results' manifests (result lines are data and are not read).
# Prints every offending line and exits 1 when there is one.
set -euo pipefail
cd "$(dirname "$0")/.."
# The patterns are assembled so that this file does not match itself.
work_period='\b[Ss]ess''ions? [0-9]'
issue_ref='\b[Ii]ss''ue #[0-9]|\(#[0-9]+\)|[a-z] #[0-9]{1,3}([^0-9a-fA-F]|$)'
ci_account='\bCI (last )?(ran|passed) (in|on|at)\b'
machine_path='/wo''rk/|/ho''me/[a-z]'
if [[ -d .git ]] && command -v git >/dev/null; then
  mapfile -t files < <(git ls-files --cached --others --exclude-standard | grep -v -E '\.(jsonl|svg|png|ico)$|^viewer/node_modules/')
else
  mapfile -t files < <(find . -type f -not -path './.git/*' -not -path './build*' -not -path './viewer/node_modules/*' \
    -not -name '*.jsonl' -not -name '*.svg' -not -name '*.png' | sed 's|^\./||')
fi
existing=()
for f in "${files[@]}"; do [[ -f "$f" ]] && existing+=("$f"); done
if grep -n -E "$work_period|$issue_ref|$ci_account|$machine_path" -- "${existing[@]}"; then
  echo "check-words: the lines above use words of the work log, not of the product" >&2
  exit 1
fi
echo "check-words: ${#existing[@]} files, none uses the work log's words"
