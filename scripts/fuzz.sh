#!/usr/bin/env bash
# Fuzzes rayprobe's readers with libFuzzer (clang-14): scripts/fuzz.sh [seconds-per-target, 60].
# Configures build/fuzz with clang++-14 and -fsanitize=fuzzer,address,undefined, builds the fuzz
# targets of tests/fuzz, runs each for the given time starting from its committed corpus
# (tests/data/fuzz/<target>, crashes/ included; new inputs go to build/fuzz/corpus/<target>),
# prints executions and corpus size per target, and exits non-zero when a target found a crash,
# a sanitizer report, a foreign exception, a leak or a hang (the input is kept in
# build/fuzz/artifacts/<target>/). A longer run: scripts/fuzz.sh 3600. Environment:
# RAYPROBE_FUZZ_TARGETS (default "nff gltf recording spec"), RAYPROBE_JOBS (build jobs).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
seconds="${1:-60}"
targets="${RAYPROBE_FUZZ_TARGETS:-nff gltf recording spec benchmark_json}"
jobs="${RAYPROBE_JOBS:-$(nproc)}"
out="$root/build/fuzz"

command -v clang++-14 > /dev/null || { echo "fuzz.sh: clang++-14 missing (scripts/install-deps.sh)"; exit 1; }
san="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
cmake -S . -B "$out" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_FLAGS="-g $san" -DCMAKE_EXE_LINKER_FLAGS="$san" \
  -DRAYPROBE_CONSUMER_TEST=OFF -DRAYPROBE_BUILD_EXAMPLES=OFF > "$out.configure.log" 2>&1 || { cat "$out.configure.log"; exit 1; }
rm -f "$out.configure.log"
build_list=()
for t in $targets; do build_list+=(--target "fuzz_$t"); done
cmake --build "$out" -j "$jobs" "${build_list[@]}"

# Scratch files of the targets that read from a path go to memory when possible (a disk-backed
# directory makes those targets several times slower).
scratch_root="$(mktemp -d /dev/shm/rayprobe-fuzz.XXXXXX 2>/dev/null || mktemp -d "$out/tmp.XXXXXX")"
trap 'rm -rf "$scratch_root"' EXIT

failed=()
summary=""
for t in $targets; do
  corpus="$out/corpus/$t"
  artifacts="$out/artifacts/$t"
  scratch="$scratch_root/$t"
  mkdir -p "$corpus" "$artifacts" "$scratch"
  log="$out/fuzz_$t.log"
  echo "== fuzz $t for $seconds s =="
  rc=0
  # -timeout: an input taking longer than 10 s is a hang; -rss_limit_mb: 2 GiB is an OOM.
  TMPDIR="$scratch" ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=0 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$out/tests/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -max_len=16384 -print_final_stats=1 -artifact_prefix="$artifacts/" \
      "$corpus" "tests/data/fuzz/$t" > "$log" 2>&1 || rc=$?
  rm -rf "$scratch"
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  corp=$(grep -o 'corp: [0-9]*/[0-9]*[kKMG]*b' "$log" | tail -1 | sed 's/corp: //')
  line=$(printf '%-10s executions %-10s corpus %-12s %s' "$t" "${execs:-?}" "${corp:-?}" \
    "$([ $rc -eq 0 ] && echo ok || echo "FAILED (exit $rc, see $log)")")
  echo "$line"
  summary+="$line"$'\n'
  if [ $rc -ne 0 ]; then
    failed+=("$t")
    grep -m1 -E 'ERROR: |SUMMARY: |fuzz finding|runtime error|terminate called' "$log" || tail -5 "$log"
    ls "$artifacts"
  fi
done
echo "== fuzz summary ($seconds s per target; corpus = inputs/bytes) =="
printf '%s' "$summary"
if [ ${#failed[@]} -ne 0 ]; then
  echo "fuzz.sh: findings in ${failed[*]}"
  exit 1
fi
