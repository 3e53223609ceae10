#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (g++).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="${SANITIZE_BUILD_DIR:-$ROOT/build-asan}"
"$ROOT/scripts/setup.sh"
# -O1: sanitizers want little optimisation; Debug keeps Eigen's assertions on. -g1: line tables
# and function names, all a sanitizer's stack trace prints, at half the compile time of -g
# (test_homography.cpp: 22 s of CPU against 45 s; docs/ci.md).
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS=-O1 -DCMAKE_CXX_FLAGS_DEBUG=-g1 \
  -DCMAKE_C_FLAGS_DEBUG=-g1 -DVSROBUST_SANITIZE=ON -DVSROBUST_BUILD_BENCH=OFF >/dev/null
# SANITIZE_TARGETS: build only these targets (default: all of them); CI builds just the Catch2
# suites, as the script-driven tests it leaves out are what need the command line and the probe.
# shellcheck disable=SC2086
cmake --build "$BUILD" -j"$(nproc)" ${SANITIZE_TARGETS:+--target $SANITIZE_TARGETS}
cd "$BUILD"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --output-on-failure -j"$(nproc)" "$@"
