#!/bin/bash
# An installed tree runs from any working directory, and a scenario copied with its
# files to another folder runs from there:
#   install_tree.sh BUILD_DIR WORK_DIR
# 1. `cmake --install BUILD_DIR --prefix WORK_DIR/prefix`; from an empty folder, the
#    installed binary checks its own config and runs the default scenario (ch2) headless;
# 2. the config copied elsewhere: its phantom scenario runs from there, and reads the
#    copy's files; --config-dir and MICROSIM_CONFIG choose it too;
# 3. a file the scenario names that is missing: exit 2, naming the scenario, the key and
#    the resolved path; a binary copied without its share/ folder says where it looked.
set -euo pipefail
build=$1 work=$2
rm -rf "$work" && mkdir -p "$work/empty"
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" > "$work/install.log"
ms=$prefix/bin/microsim
cfg=$prefix/share/microsim/config
test -x "$ms" && test -f "$cfg/scenarios/craniotomy.json" && test -f "$prefix/share/doc/microsim/README.md"
cd "$work/empty"
fail() { echo "install_tree: $*" >&2; exit 1; }

out=$("$ms" check "$cfg/scenarios/craniotomy.json")
grep -qF "$cfg/tissues.json" <<<"$out" || fail "check did not read the installed tissues: $out"
"$ms" run --headless --seconds 1 --realtime off --quiet --json > "$work/default.json"
grep -q "\"scenario\":\"$cfg/scenarios/craniotomy.json\"" "$work/default.json" || fail "the default scenario is not the installed one"

elsewhere=$work/elsewhere/my-config
mkdir -p "$(dirname "$elsewhere")" && cp -r "$cfg" "$elsewhere"
"$ms" run --headless --seconds 1 --realtime off --quiet --json --scenario "$elsewhere/scenarios/phantom.json" \
  --record "$work/copied.h5" > "$work/copied.json"
"$ms" replay --headless --json "$work/copied.h5" > "$work/replayed.json" || fail "the copied scenario's recording does not replay"
"$ms" --config-dir "$elsewhere" run --headless --seconds 1 --realtime off --quiet --json > "$work/dir.json"
grep -q "\"scenario\":\"$elsewhere/scenarios/craniotomy.json\"" "$work/dir.json" || fail "--config-dir did not choose the copy's default scenario"
MICROSIM_CONFIG=$elsewhere "$ms" run --headless --seconds 1 --realtime off --quiet --json > "$work/env.json"
grep -q "\"scenario\":\"$elsewhere/scenarios/craniotomy.json\"" "$work/env.json" || fail "MICROSIM_CONFIG did not choose the copy's default scenario"

rm "$elsewhere/tissues.json"
set +e
out=$("$ms" run --headless --seconds 1 --realtime off --quiet --scenario "$elsewhere/scenarios/phantom.json" 2>&1); rc=$?
set -e
[ "$rc" = 2 ] || fail "a missing tissues file gave exit $rc, not 2: $out"
grep -qF "$elsewhere/scenarios/phantom.json: field 'tissues': $elsewhere/tissues.json does not exist" <<<"$out" ||
  fail "the error does not name the scenario, the key and the path: $out"

mkdir -p "$work/lone/bin" && cp "$ms" "$work/lone/bin/"
set +e
out=$("$work/lone/bin/microsim" run --headless --seconds 1 --realtime off --quiet 2>&1); rc=$?
set -e
[ "$rc" = 2 ] || fail "a binary without its config gave exit $rc, not 2: $out"
grep -qF "$work/lone/share/microsim/config (beside the binary) does not exist: give --config-dir" <<<"$out" || fail "the lone binary does not say where it looked: $out"
set +e
out=$("$ms" --config-dir "$work/nowhere" devices 2>&1); rc=$?
set -e
[ "$rc" = 2 ] && grep -qF -- "--config-dir" <<<"$out" || fail "a --config-dir that is no folder was not refused by name: $out"
echo "install_tree: installed, ran from $work/empty, the copied scenario ran and replayed, missing files named"
