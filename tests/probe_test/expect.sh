#!/bin/bash
# Runs a command and checks both its exit status and its output:
#   expect.sh STATUS REGEX [REGEX...] -- COMMAND [ARG...]
# Each REGEX (grep -E) must match somewhere in stdout and stderr together.
set -u
want=$1; shift
regexes=()
while [ "$#" -gt 0 ] && [ "$1" != "--" ]; do regexes+=("$1"); shift; done
shift
out=$("$@" 2>&1); rc=$?
printf '%s\n' "$out"
if [ "$rc" != "$want" ]; then echo "expect.sh: exit status $rc, expected $want" >&2; exit 1; fi
for r in "${regexes[@]}"; do
  if ! grep -Eq -- "$r" <<<"$out"; then echo "expect.sh: no line matches: $r" >&2; exit 1; fi
done
echo "expect.sh: exit $rc and ${#regexes[@]} pattern(s) as expected"
