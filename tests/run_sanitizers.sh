#!/usr/bin/env bash
# The sanitizer stage: the test suite under ASan + UBSan, then the readers' fuzzers.
#   bash tests/run_sanitizers.sh [FUZZ_SECONDS_PER_READER]   (default 10; 0: no fuzzing)
# 1. Configures build-asan/ (BOPEVAL_ASAN_BUILD overrides) with clang: -DBOPEVAL_FUZZ=ON
#    (ASan + UBSan with float-cast-overflow, no recovery: the first report fails), -O1 with
#    line tables, a unity build, no benchmarks; builds every library, test and the harness.
# 2. Runs the ctest suite there. Any sanitizer report aborts its process, so its test fails.
#    LeakSanitizer suppressions: tests/dataset/lsan.supp (fontconfig, outside bopeval).
# 3. Fuzzes each reader for FUZZ_SECONDS_PER_READER (tests/dataset/run_fuzz.sh).
# BOPEVAL_ASAN_FOLDERS="core dataset ..." builds and runs only those folders' tests
# (tests/<folder>/, binary <folder>_test, ctest label <folder>) and the fuzz harness: what
# .ci/test runs, with 3 s per reader, inside CI's time budget. The whole suite under the
# sanitizers (about 8 min of build and 8 min of tests on 2 cores) is this script without it.
set -euo pipefail
cd "$(dirname "$0")/.."
FUZZ_SECONDS=${1:-10}
B=${BOPEVAL_ASAN_BUILD:-build-asan}
command -v clang++ >/dev/null || {
  echo "run_sanitizers: clang++ is missing (apt-get install clang)" >&2
  exit 1
}
cmake -S . -B "$B" -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS="-O1 -gline-tables-only" \
  -DCMAKE_CXX_COMPILER=clang++ -DBOPEVAL_FUZZ=ON -DBOPEVAL_BUILD_TESTS=ON \
  -DBOPEVAL_BUILD_BENCH=OFF -DCMAKE_UNITY_BUILD=ON -DCMAKE_UNITY_BUILD_BATCH_SIZE=8 >/dev/null
targets=() labels=()
for f in ${BOPEVAL_ASAN_FOLDERS:-}; do
  targets+=(--target "${f}_test")
  labels+=("$f")
  # The merge's parts-folder harness (tests/eval/fuzz_shard_parts.cc) comes with eval.
  if [[ $f == eval ]]; then targets+=(--target fuzz_shard_parts); fi
done
if ((${#targets[@]})); then
  cmake --build "$B" -j"$(nproc)" "${targets[@]}" --target fuzz_readers
  ctest_args=(-L "^($(IFS='|'; echo "${labels[*]}"))\$")
else
  cmake --build "$B" -j"$(nproc)"
  ctest_args=()
fi
export ASAN_OPTIONS=abort_on_error=1:detect_leaks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions=$PWD/tests/dataset/lsan.supp
# LeakSanitizer stops the process's threads with ptrace; where a container forbids that, it
# fails every process ("LeakSanitizer has encountered a fatal error"). There the leak check
# is off, said on stderr; ASan and UBSan still run.
probe=$("$B/tests/core/core_test" --gtest_list_tests 2>&1 >/dev/null || true)
if grep -q "LeakSanitizer has encountered a fatal error" <<<"$probe"; then
  echo "run_sanitizers: note: LeakSanitizer cannot run here (ptrace denied); no leak check" >&2
  export ASAN_OPTIONS=abort_on_error=1:detect_leaks=0
fi
ctest --test-dir "$B" --output-on-failure --no-tests=error -j"$(nproc)" "${ctest_args[@]}"
if ((FUZZ_SECONDS > 0)); then
  bash tests/dataset/run_fuzz.sh "$FUZZ_SECONDS" "$B"
fi
