#!/bin/bash
# The config --write-config writes: from a wrong one (the Falcon's motor scale doubled)
# to one that passes the bench again, that validates against its schema, that `check`
# reads, and that `run` drives a session with. Usage: roundtrip.sh MICROSIM SOURCE_DIR OUT_DIR
set -eu
ms=$1; src=$2; out=$3
mkdir -p "$out"
"$ms" probe-test --device falcon-emulator --device-config "$src/tests/probe_test/falcon_motor_scale_doubled.json" \
  --script "$src/tests/probe_test/falcon_force_scale.bench.json" --report "$out/first.txt" --write-config "$out/falcon_calibrated.json" > "$out/first.log" 2>&1 \
  && { echo "the wrong config passed"; exit 1; } || true
grep -E "geometry.newton_mm_per_count 0.2[0-9]* -> 0.(09|10)" "$out/first.log" || { cat "$out/first.log"; exit 1; }
"$ms" check "$out/falcon_calibrated.json"
/usr/bin/python3 -c '
import json, sys, jsonschema
doc = json.load(open(sys.argv[1]))
jsonschema.Draft202012Validator(json.load(open(sys.argv[2]))).validate(doc)
print("valid against", sys.argv[2])' "$out/falcon_calibrated.json" "$src/config/schema/device-usb.schema.json"
"$ms" probe-test --device falcon-emulator --device-config "$out/falcon_calibrated.json" --script "$src/tests/probe_test/falcon_force_scale.bench.json" \
  --report "$out/second.txt" > "$out/second.log" 2>&1 || { cat "$out/second.log"; exit 1; }
grep -q "all checks passed" "$out/second.log"
"$ms" run --headless --seconds 2 --scenario "$src/config/scenarios/phantom.json" --device falcon-emulator \
  --device-config "$out/falcon_calibrated.json" --output "$out/run"
echo "roundtrip: written, checked, passed, and ran a session"
