#!/usr/bin/env bash
# Configures and builds microsim. Usage: scripts/build.sh [BUILD_DIR] [extra cmake args...]
# BUILD_TARGET=name builds one target only.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-build}
shift || true
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@" >/dev/null
cmake --build "$dir" ${BUILD_TARGET:+--target "$BUILD_TARGET"}
