#!/usr/bin/env bash
# The simulator's main job: builds microsim and runs the default craniotomy scenario
# headless with the simulated probe (the real head scan when mricron-data is
# installed, else the phantom), then prints the instructor's score. Pictures, the
# report, the session's sound (session.wav) and its recording (session.h5) land in
# build/out/; the recording is then replayed, which checks that it ends bit for bit
# where the session did.
# Extra arguments go to `microsim run`.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh build -DMICROSIM_TESTS=OFF -DMICROSIM_BENCH=OFF
mkdir -p build/out
build/rt/microsim run --headless --output build/out --record build/out/session.h5 --audio-out build/out/session.wav "$@"
exec build/rt/microsim replay build/out/session.h5 --headless
