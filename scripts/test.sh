#!/usr/bin/env bash
# The whole test suite: installs missing Debian packages, then builds and runs every test twice —
# an optimised build with assertions of the tests, and a build under AddressSanitizer +
# UndefinedBehaviorSanitizer; then every test that starts threads (ctest label "threads") under
# ThreadSanitizer and a short fuzz run of the readers (scripts/fuzz.sh). Build directories:
# build/test, build/asan, build/tsan, build/fuzz. Every configuration requires all optional
# dependencies (RAYPROBE_REQUIRE_ALL), so no layer's tests go missing; after each run,
# scripts/check_test_count.py checks that ctest ran every test case of every Catch2 program once.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
jobs="${RAYPROBE_JOBS:-$(nproc)}"
start=$(date +%s)
stage() { echo "== $1 (at $(( $(date +%s) - start )) s) =="; }
# run_ctest <build dir> [ctest options]: runs ctest with a JUnit record of what ran; then checks
# that every Catch2 test case ran once (or, given CHECK_LABEL, that exactly the tests with that
# label in build/test ran). Fails when either fails.
run_ctest() {
  local dir=$1 rc=0
  shift
  ctest --test-dir "$dir" --output-on-failure -j "$jobs" \
    --output-junit "$root/$dir/ctest-junit.xml" "$@" || rc=$?
  if [ -n "${CHECK_LABEL:-}" ]; then
    python3 scripts/check_test_count.py --label "$CHECK_LABEL" build/test "$dir/ctest-junit.xml" ||
      rc=1
  else
    python3 scripts/check_test_count.py "$dir" "$dir/ctest-junit.xml" || rc=1
  fi
  return $rc
}

scripts/install-deps.sh

stage "build and test (RelWithDebInfo)"
# -O2 with line tables only (-g1, as the sanitizer builds): backtraces keep file and line, and
# test_kdtree.cpp compiles in 12.4 s against 18.3 s with full debug information (-g).
cmake -S . -B build/test -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" \
  -DRAYPROBE_REQUIRE_ALL=ON > build-test-configure.log 2>&1 ||
  { cat build-test-configure.log; exit 1; }
rm -f build-test-configure.log
cmake --build build/test -j "$jobs"
run_ctest build/test

stage "build and test under ASan + UBSan"
san="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
# -O0 with line tables only: compiles in about a third of the time of -O1 -g (measured on
# test_experiment.cpp: 45-54 s against 146 s), and the tests, about 30 s at -O1, stay short.
cmake -S . -B build/asan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=-g1 -DCMAKE_CXX_FLAGS="-O0 $san" \
  -DCMAKE_EXE_LINKER_FLAGS="$san" -DRAYPROBE_CONSUMER_TEST=OFF -DRAYPROBE_LAYER_TEST=OFF -DRAYPROBE_BUILD_BENCHMARKS=OFF \
  -DRAYPROBE_REQUIRE_ALL=ON > build-asan-configure.log 2>&1 ||
  { cat build-asan-configure.log; exit 1; }
rm -f build-asan-configure.log
cmake --build build/asan -j "$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1 \
  run_ctest build/asan

stage "tests that start threads under ThreadSanitizer"
# Exactly the tests labelled "threads" in build/test: the Catch2 test cases tagged [threads]
# (tests/catch_main.cpp fails an unlabelled test that starts a thread, and a labelled one that
# starts none) and the `rayprobe run` tests that start threads (THREADS in tests/cli). Only the
# programs that hold them are built; check_test_count.py checks that exactly those tests ran.
tsan="-fsanitize=thread -fno-omit-frame-pointer"
cmake -S . -B build/tsan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=-g1 -DCMAKE_CXX_FLAGS="-O1 $tsan" \
  -DCMAKE_EXE_LINKER_FLAGS="$tsan" -DRAYPROBE_CONSUMER_TEST=OFF -DRAYPROBE_LAYER_TEST=OFF -DRAYPROBE_BUILD_BENCHMARKS=OFF \
  -DRAYPROBE_REQUIRE_ALL=ON > build-tsan-configure.log 2>&1 || { cat build-tsan-configure.log; exit 1; }
rm -f build-tsan-configure.log
cmake --build build/tsan -j "$jobs" --target core_tests testbed_tests cli_args_tests embree_tests \
  rayprobe_cli
TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 CHECK_LABEL=threads \
  run_ctest build/tsan --no-tests=error -L threads

stage "short fuzz run (libFuzzer, 30 s per target)"
RAYPROBE_JOBS="$jobs" scripts/fuzz.sh 30

echo "test.sh: all tests passed in $(( $(date +%s) - start )) s"
