#!/usr/bin/env bash
# The simulator's main job: builds microsim and runs the default craniotomy scenario
# headless with the simulated probe (the real head scan when mricron-data is
# installed, else the phantom), then prints the instructor's score. Pictures and the
# report land in build/out/. Extra arguments go to `microsim run`.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh build -DMICROSIM_TESTS=OFF -DMICROSIM_BENCH=OFF
exec build/rt/microsim run --headless --output build/out "$@"
