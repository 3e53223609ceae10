#!/usr/bin/env bash
# Build the libFuzzer targets with clang 14 (ASan + UBSan) and run them for a bounded time
# (FUZZ_SECONDS, default 60, split in half): the experiment loader from a seed corpus of
# experiments/*.json, then the results reader from a small valid results file (the experiment
# tests/fuzz/seed_results.json, written by tests/fuzz/fuzz_seed.cpp) and 16 bit-flipped copies
# of it (tests/fuzz/bitflip.py). The results fuzzer is off by default, and so in CI
# (FUZZ_RESULTS=1 runs it): the global-heap overflow it used to find in HDF5 1.10 is gone (the
# results format stores no variable-length strings since version 6, docs/results.md), but
# within about 30 inputs it still reaches other faults inside libhdf5 itself on a damaged file
# (an integer division by zero, SIGFPE, and a metadata-cache allocation of a size read from the
# file), which this project cannot fix; the CLI's readers contain them in a child process.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="${FUZZ_BUILD_DIR:-$ROOT/build-fuzz}"
SECONDS_BUDGET="${FUZZ_SECONDS:-60}"
"$ROOT/scripts/setup.sh" clang libclang-rt-14-dev
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang \
  -DVSROBUST_FUZZ=ON -DBUILD_TESTING=OFF -DVSROBUST_BUILD_BENCH=OFF >/dev/null
RESULTS_FUZZ="${FUZZ_RESULTS:-0}"
if [ "$RESULTS_FUZZ" = 1 ]; then
  cmake --build "$BUILD" --target vsrobust_fuzz_experiment vsrobust_fuzz_results vsrobust_fuzz_seed -j"$(nproc)"
  HALF=$(( (SECONDS_BUDGET + 1) / 2 ))
else
  cmake --build "$BUILD" --target vsrobust_fuzz_experiment -j"$(nproc)"
  HALF=$SECONDS_BUDGET
fi
CORPUS="$BUILD/corpus"
mkdir -p "$CORPUS"
cp "$ROOT"/experiments/*.json "$CORPUS"/
echo "fuzzing the experiment loader for ${HALF} s"
"$BUILD/tests/fuzz/vsrobust_fuzz_experiment" "$CORPUS" -max_total_time="$HALF" -max_len=8192 \
  -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 2>&1 | tail -15
[ "$RESULTS_FUZZ" = 1 ] || exit 0
RESULTS="$BUILD/corpus_results"
rm -rf "$RESULTS" && mkdir -p "$RESULTS"
"$BUILD/tests/fuzz/vsrobust_fuzz_seed" "$ROOT/tests/fuzz/seed_results.json" "$RESULTS/seed.h5"
python3 "$ROOT/tests/fuzz/bitflip.py" - "$RESULTS/seed.h5" --flips 16 --corpus "$RESULTS" --corpus-only
echo "fuzzing the results reader for ${HALF} s"
# (HDF5 is not instrumented and leaks on some error paths of a damaged file: those leaks are
# suppressed, ours are reported; a damaged size makes HDF5's metadata cache ask malloc for
# petabytes, which a real malloc refuses with NULL and HDF5 reports as an error: so here too,
# allocator_may_return_null)
ASAN_OPTIONS="allocator_may_return_null=1" LSAN_OPTIONS="suppressions=$ROOT/tests/fuzz/lsan_hdf5.supp:print_suppressions=0" \
  "$BUILD/tests/fuzz/vsrobust_fuzz_results" "$RESULTS" -max_total_time="$HALF" -max_len=1048576 \
  -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=512 -print_final_stats=1 2>&1 | tail -15
