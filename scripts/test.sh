#!/usr/bin/env bash
# Builds microsim and runs every test: the normal build (warnings as errors), then
# ASan+UBSan over everything, ThreadSanitizer over the threaded code, and a short
# libFuzzer smoke run of every fuzz target. GL tests run under Xvfb.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
export CTEST_OUTPUT_ON_FAILURE=1
# Everything a test needs is installed: a test that would skip for want of data fails,
# and any skip the logs show that tests/allowed_skips.txt does not list fails the run.
export MICROSIM_NO_SKIPS=1
logs=$(mktemp -d)

# A real PostgreSQL server for the results tests (Debian's postgresql, initdb into a
# temporary folder, a Unix socket there, no TCP), stopped when this script ends.
pgroot=$(mktemp -d)
chmod 755 "$pgroot"
MICROSIM_TEST_POSTGRES=$(scripts/postgres-server.sh start "$pgroot/pg")
export MICROSIM_TEST_POSTGRES MICROSIM_REQUIRE_POSTGRES=1
trap 'scripts/postgres-server.sh stop "$pgroot/pg" || true; rm -rf "$pgroot" "$logs"' EXIT
echo "== PostgreSQL for the results tests: $MICROSIM_TEST_POSTGRES"

# Every option each stage relies on is passed, so that whatever an earlier command
# (scripts/run.sh configures build/ without tests) left in a build folder's cache, the
# whole suite is built; and every ctest call refuses to find no tests.
# Line tables only (-g1): backtraces and perf keep file and line, and the build takes a
# quarter less time than with -g.
# ctest starts the longest tests first when it knows their times from an earlier run
# (Testing/Temporary/CTestCostData.txt). A fresh clone has none, and the real-time
# sessions (a minute each) would start wherever their number falls, leaving one CPU
# idle at the end; so a build folder without its own times gets those of a run on this
# project's CI-class machine (tests/ctest_costs.txt: name, runs, seconds).
seed_costs() {
  mkdir -p "$1/Testing/Temporary"
  [[ -f $1/Testing/Temporary/CTestCostData.txt ]] || cp tests/ctest_costs.txt "$1/Testing/Temporary/CTestCostData.txt"
}

echo "== build (RelWithDebInfo with -g1, -Werror)"
scripts/build.sh build -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" -DMICROSIM_WERROR=ON -DMICROSIM_TESTS=ON -DMICROSIM_BENCH=ON -DMICROSIM_SANITIZE= -DMICROSIM_FUZZ=OFF
echo "== tests"
seed_costs build
xvfb-run -a -s "-screen 0 1280x1024x24" ctest --test-dir build -j "$jobs" --no-tests=error | tee "$logs/tests.log"
scripts/check-skips.sh "$logs/tests.log"

echo "== ASan + UBSan"
scripts/build.sh build-asan -DMICROSIM_WERROR=ON -DMICROSIM_SANITIZE=address -DMICROSIM_TESTS=ON -DMICROSIM_BENCH=OFF -DMICROSIM_FUZZ=OFF
# intercept_tls_get_addr=0: GCC 12's sanitizer runtime mistakes a dynamic TLS block
# (Mesa's) that happens to start 16 bytes into a page for a pre-2.25 glibc header, and
# LeakSanitizer's tracer then segfaults at exit after the test has passed
# ("Tracer caught signal 11"); fixed in GCC 14 / LLVM 17.
seed_costs build-asan
LSAN_OPTIONS=suppressions=$PWD/tests/lsan.supp \
ASAN_OPTIONS=detect_leaks=1:verify_asan_link_order=0:intercept_tls_get_addr=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  xvfb-run -a -s "-screen 0 1280x1024x24" ctest --test-dir build-asan -j "$jobs" -LE fixture --no-tests=error | tee "$logs/asan.log"
scripts/check-skips.sh "$logs/asan.log"

echo "== ThreadSanitizer (lock-free buffers, haptic thread, the field thread, device threads, the recorder, the audio thread, the bench loop)"
BUILD_TARGET=rt_tests scripts/build.sh build-tsan -DMICROSIM_SANITIZE=thread -DMICROSIM_TESTS=ON -DMICROSIM_BENCH=OFF -DMICROSIM_FUZZ=OFF
BUILD_TARGET=device_tests scripts/build.sh build-tsan
BUILD_TARGET=record_tests scripts/build.sh build-tsan
BUILD_TARGET=audio_tests scripts/build.sh build-tsan
BUILD_TARGET=bench_tests scripts/build.sh build-tsan
for t in rt_tests device_tests record_tests audio_tests bench_tests; do
  TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 build-tsan/tests/$t | tee "$logs/tsan_$t.log"
done
scripts/check-skips.sh "$logs"/tsan_*.log

echo "== libFuzzer smoke run (clang-14)"
CC=clang-14 CXX=clang++-14 BUILD_TARGET=fuzz_all scripts/build.sh build-fuzz -DMICROSIM_FUZZ=ON -DMICROSIM_TESTS=OFF -DMICROSIM_BENCH=OFF -DMICROSIM_SANITIZE=
ctest --test-dir build-fuzz -L fuzz -j "$jobs" --no-tests=error
