#!/usr/bin/env bash
# Paired A/B of two builds of the micro-benchmarks on a noisy machine: R rounds, each running
# build A and build B once (A first in odd rounds, B first in even ones, so that a drift of the
# host's speed within a round cancels), and for every benchmark the median over the rounds of
# the ratio B/A of the two runs of one round, its range, and each build's minimum.
#
# Usage: scripts/bench_ab.sh ROUNDS FILTER BENCH_A BENCH_B
#   e.g. scripts/bench_ab.sh 16 'BM_StepImage$|BM_PaperRun' /tmp/old/vsrobust_bench build/tests/bench/vsrobust_bench
# FILTER is Google Benchmark's --benchmark_filter; each run uses --benchmark_min_time=0.1.
# Times are CPU time per iteration (docs/performance.md quotes them as "paired median").
set -euo pipefail
if [[ $# -ne 4 || ! "$1" =~ ^[1-9][0-9]*$ ]]; then
  sed -n '2,10p' "$0" >&2
  exit 2
fi
ROUNDS=$1 FILTER=$2 A=$3 B=$4
for bin in "$A" "$B"; do
  [[ -x "$bin" ]] || { echo "bench_ab.sh: $bin: not an executable" >&2; exit 2; }
done
for ((r = 1; r <= ROUNDS; ++r)); do
  if ((r % 2)); then order="A B"; else order="B A"; fi
  for side in $order; do
    if [[ $side == A ]]; then bin=$A; else bin=$B; fi
    "$bin" --benchmark_filter="$FILTER" --benchmark_min_time=0.1 2>/dev/null |
      awk -v r="$r" -v s="$side" '/^BM/ {print r, s, $1, $4}'
  done
done | /usr/bin/python3 -c '
import collections, statistics, sys
runs = collections.defaultdict(dict)  # (benchmark, round) -> {side: ns}
for line in sys.stdin:
    r, side, name, ns = line.split()
    runs[(name, r)][side] = float(ns)
print("| benchmark | min A ns | min B ns | median B/A | range B/A | rounds |")
print("|---|---:|---:|---:|---:|---:|")
for name in sorted({n for n, _ in runs}):
    pairs = [v for (n, _), v in runs.items() if n == name and len(v) == 2]
    ratios = [v["B"] / v["A"] for v in pairs]
    min_a, min_b = min(v["A"] for v in pairs), min(v["B"] for v in pairs)
    print(f"| {name} | {min_a:.1f} | {min_b:.1f} | {statistics.median(ratios):.3f} | "
          f"{min(ratios):.3f}-{max(ratios):.3f} | {len(ratios)} |")
'
