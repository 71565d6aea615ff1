#!/usr/bin/env bash
# The simulator's main job on its default scene: builds microsim and runs it headless
# with the simulated probe (see README). Extra arguments go to `microsim run`.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh build -DMICROSIM_TESTS=OFF
ch2=/usr/share/mricron/templates/ch2.nii.gz
src=phantom:256
[ -f "$ch2" ] && src=$ch2
mkdir -p build/out
build/rt/microsim encode "$src" -o build/out/head.llo
build/rt/microsim info build/out/head.llo
build/rt/microsim decode build/out/head.llo -o build/out/head_decoded.nii.gz
echo "decoded volume: build/out/head_decoded.nii.gz"
