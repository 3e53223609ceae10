#!/usr/bin/env bash
# Build the libFuzzer target of the experiment loader with clang 14 (ASan + UBSan) and run
# it for a bounded time (FUZZ_SECONDS, default 60) from a seed corpus of experiments/*.json.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="${FUZZ_BUILD_DIR:-$ROOT/build-fuzz}"
SECONDS_BUDGET="${FUZZ_SECONDS:-60}"
"$ROOT/scripts/setup.sh" clang libclang-rt-14-dev
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang \
  -DVSROBUST_FUZZ=ON -DBUILD_TESTING=OFF -DVSROBUST_BUILD_BENCH=OFF >/dev/null
cmake --build "$BUILD" --target vsrobust_fuzz_experiment -j"$(nproc)"
CORPUS="$BUILD/corpus"
mkdir -p "$CORPUS"
cp "$ROOT"/experiments/*.json "$CORPUS"/
echo "fuzzing the experiment loader for ${SECONDS_BUDGET} s"
"$BUILD/tests/fuzz/vsrobust_fuzz_experiment" "$CORPUS" -max_total_time="$SECONDS_BUDGET" -max_len=8192 \
  -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 2>&1 | tail -15
