#!/usr/bin/env bash
# Build the libFuzzer targets with clang 14 (ASan + UBSan) and run them for a bounded time
# (FUZZ_SECONDS, default 60, split in half between them): the experiment loader from a seed
# corpus of experiments/*.json, the results reader from a small valid results file
# (tests/fuzz/seed_results.json) and 16 bit-flipped copies of it (tests/fuzz/bitflip.py).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="${FUZZ_BUILD_DIR:-$ROOT/build-fuzz}"
SECONDS_BUDGET="${FUZZ_SECONDS:-60}"
"$ROOT/scripts/setup.sh" clang libclang-rt-14-dev
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang \
  -DVSROBUST_FUZZ=ON -DBUILD_TESTING=OFF -DVSROBUST_BUILD_BENCH=OFF >/dev/null
cmake --build "$BUILD" --target vsrobust_fuzz_experiment vsrobust_fuzz_results vsrobust -j"$(nproc)"
HALF=$(( (SECONDS_BUDGET + 1) / 2 ))
CORPUS="$BUILD/corpus"
mkdir -p "$CORPUS"
cp "$ROOT"/experiments/*.json "$CORPUS"/
echo "fuzzing the experiment loader for ${HALF} s"
"$BUILD/tests/fuzz/vsrobust_fuzz_experiment" "$CORPUS" -max_total_time="$HALF" -max_len=8192 \
  -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 2>&1 | tail -15
RESULTS="$BUILD/corpus_results"
rm -rf "$RESULTS" && mkdir -p "$RESULTS"
"$BUILD/vsrobust" run "$ROOT/tests/fuzz/seed_results.json" -o "$RESULTS/seed.h5" --block 4 --quiet 2>/dev/null
# (the flipped copies are the seeds here; the verdicts are bitflip_results' and the fuzzer's)
python3 "$ROOT/tests/fuzz/bitflip.py" "$BUILD/vsrobust" "$RESULTS/seed.h5" --flips 16 --corpus "$RESULTS" \
  --limit-mb 0 >/dev/null || true
echo "fuzzing the results reader for ${HALF} s"
"$BUILD/tests/fuzz/vsrobust_fuzz_results" "$RESULTS" -max_total_time="$HALF" -max_len=1048576 \
  -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=512 -print_final_stats=1 2>&1 | tail -15
