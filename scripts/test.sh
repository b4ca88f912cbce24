#!/usr/bin/env bash
# The whole test suite: installs missing Debian packages, then builds and runs every test twice —
# an optimised build with assertions of the tests, and a build under AddressSanitizer +
# UndefinedBehaviorSanitizer; then the multi-threaded tests under ThreadSanitizer and a short fuzz
# run of the readers (scripts/fuzz.sh). Build directories: build/test, build/asan, build/tsan,
# build/fuzz.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
jobs="${RAYPROBE_JOBS:-$(nproc)}"
start=$(date +%s)
stage() { echo "== $1 (at $(( $(date +%s) - start )) s) =="; }

scripts/install-deps.sh

stage "build and test (RelWithDebInfo)"
cmake -S . -B build/test -DCMAKE_BUILD_TYPE=RelWithDebInfo > build-test-configure.log 2>&1 ||
  { cat build-test-configure.log; exit 1; }
rm -f build-test-configure.log
cmake --build build/test -j "$jobs"
ctest --test-dir build/test --output-on-failure -j "$jobs"

stage "build and test under ASan + UBSan"
san="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
# -O0 with line tables only: compiles in about a third of the time of -O1 -g (measured on
# test_experiment.cpp: 45-54 s against 146 s), and the tests, about 30 s at -O1, stay short.
cmake -S . -B build/asan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=-g1 -DCMAKE_CXX_FLAGS="-O0 $san" \
  -DCMAKE_EXE_LINKER_FLAGS="$san" -DRAYPROBE_CONSUMER_TEST=OFF -DRAYPROBE_BUILD_BENCHMARKS=OFF \
  > build-asan-configure.log 2>&1 ||
  { cat build-asan-configure.log; exit 1; }
rm -f build-asan-configure.log
cmake --build build/asan -j "$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build/asan --output-on-failure -j "$jobs"

stage "multi-threaded tests under ThreadSanitizer"
# Only the programs that hold the multi-threaded tests (counters, census, recording, TP tiles,
# keyed recording and replay, concurrent RSA queries), and only those tests.
tsan="-fsanitize=thread -fno-omit-frame-pointer"
cmake -S . -B build/tsan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=-g1 -DCMAKE_CXX_FLAGS="-O1 $tsan" \
  -DCMAKE_EXE_LINKER_FLAGS="$tsan" -DRAYPROBE_CONSUMER_TEST=OFF -DRAYPROBE_BUILD_EXAMPLES=OFF \
  > build-tsan-configure.log 2>&1 || { cat build-tsan-configure.log; exit 1; }
rm -f build-tsan-configure.log
cmake --build build/tsan -j "$jobs" --target core_tests testbed_tests
TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 \
  ctest --test-dir build/tsan --output-on-failure --no-tests=error -j "$jobs" \
    -R '^(core|testbed)/.*(thread|a parallel recording|concurrent|worker|per tile|stream|tp replay|tp primary|tp random)'

stage "short fuzz run (libFuzzer, 30 s per target)"
RAYPROBE_JOBS="$jobs" scripts/fuzz.sh 30

echo "test.sh: all tests passed in $(( $(date +%s) - start )) s"
