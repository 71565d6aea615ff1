#!/usr/bin/env bash
# Fails when a test log (ctest's, or a GoogleTest binary's) shows a skipped test that
# tests/allowed_skips.txt does not list with its reason. Usage: check-skips.sh LOG...
set -euo pipefail
allow="$(dirname "$0")/../tests/allowed_skips.txt"
patterns=$(grep -v '^#' "$allow" | grep -v '^[[:space:]]*$' | cut -f1)
skipped=$(cat "$@" | sed -nE 's/^[[:space:]]*[0-9]+ - ([^ ]+).*\(Skipped\)$/\1/p; s/^\[  SKIPPED \] ([^ ]+) \([0-9]+ ms\)$/\1/p' | sort -u)
bad=0
for name in $skipped; do
  listed=0
  while IFS= read -r p; do
    [[ -n "$p" ]] && [[ "$name" =~ ^($p)$ ]] && listed=1
  done <<< "$patterns"
  if [[ $listed == 0 ]]; then
    echo "check-skips: $name was skipped, and tests/allowed_skips.txt does not list it" >&2
    bad=1
  else
    echo "check-skips: $name skipped (listed in tests/allowed_skips.txt)"
  fi
done
exit $bad
