#!/usr/bin/env bash
# Build the libFuzzer targets with clang 14 (ASan + UBSan) and run them for a bounded time
# (FUZZ_SECONDS, default 60): the experiment loader from a seed corpus of experiments/*.json;
# with FUZZ_RESULTS=1 also the results reader (the time split in half), from a small valid
# results file (tests/fuzz/seed_results.json) and 16 bit-flipped copies of it
# (tests/fuzz/bitflip.py). The results fuzzer is off by default, and so in CI: it finds a heap
# overflow inside HDF5 1.10's H5HG_read within about 1 000 inputs (docs/results.md, "Damage
# that crashes HDF5"), a bug of the library that this project cannot fix; the CLI's readers
# contain it in a child process.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="${FUZZ_BUILD_DIR:-$ROOT/build-fuzz}"
SECONDS_BUDGET="${FUZZ_SECONDS:-60}"
"$ROOT/scripts/setup.sh" clang libclang-rt-14-dev
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang \
  -DVSROBUST_FUZZ=ON -DBUILD_TESTING=OFF -DVSROBUST_BUILD_BENCH=OFF >/dev/null
RESULTS_FUZZ="${FUZZ_RESULTS:-0}"
if [ "$RESULTS_FUZZ" = 1 ]; then
  cmake --build "$BUILD" --target vsrobust_fuzz_experiment vsrobust_fuzz_results vsrobust -j"$(nproc)"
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
"$BUILD/vsrobust" run "$ROOT/tests/fuzz/seed_results.json" -o "$RESULTS/seed.h5" --block 4 --quiet 2>/dev/null
# (the flipped copies are the seeds here; the verdicts are bitflip_results' and the fuzzer's)
python3 "$ROOT/tests/fuzz/bitflip.py" "$BUILD/vsrobust" "$RESULTS/seed.h5" --flips 16 --corpus "$RESULTS" \
  --limit-mb 0 >/dev/null || true
echo "fuzzing the results reader for ${HALF} s"
"$BUILD/tests/fuzz/vsrobust_fuzz_results" "$RESULTS" -max_total_time="$HALF" -max_len=1048576 \
  -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=512 -print_final_stats=1 2>&1 | tail -15
