#!/usr/bin/env bash
# Renderer figures on whatever GPU this machine has: builds the benchmarks (Release,
# into build-gpu/ unless MICROSIM_BUILD names a build folder that already has them),
# then runs bench_render and bench_dllo through headless EGL, each capped at two
# minutes, and prints the GL renderer and the figures. Google Benchmark's JSON goes to
# OUT (default build-gpu/results/). Under 5 minutes on a machine with the Debian
# packages of scripts/install-deps.sh; on a machine without a GPU it measures llvmpipe.
# Usage: scripts/gpu-bench.sh [OUT]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${MICROSIM_BUILD:-build-gpu}
out=${1:-$build/results}
if [[ ! -x $build/tests/bench/bench_render || ! -x $build/tests/bench/bench_dllo ]]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DMICROSIM_TESTS=ON -DMICROSIM_BENCH=ON \
    -DMICROSIM_SANITIZE= -DMICROSIM_FUZZ=OFF >/dev/null
  cmake --build "$build" --target bench_render bench_dllo
fi
mkdir -p "$out"
export EGL_PLATFORM=surfaceless
command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader || true
run() {  # NAME FILTER: one benchmark program, two minutes at most
  local name=$1 filter=$2
  echo "== $name ($filter)"
  timeout 120 "$build/tests/bench/$name" --benchmark_filter="$filter" --benchmark_min_time=0.3 \
    --benchmark_out="$out/$name.json" --benchmark_out_format=json 2>&1 | grep -E "^gl:|^BM_|^-|Benchmark" || true
}
# The renderer against the naive one, both transfer functions; lighting's cost.
run bench_render 'BM_OctantFrame/[01]/0|BM_NaiveFrame|BM_LitFrame'
# Level of detail: ch2 against ch2 resampled to 0.5 mm, seen whole.
run bench_render 'BM_LodFrame/./[012]/0'
run bench_dllo '.'
echo "results in $out/"
