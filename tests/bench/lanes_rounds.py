#!/usr/bin/env python3
"""SIMD across trials on three stages (tests/bench/lanes.hpp) and on the whole step
(tests/bench/lanes_step.hpp): trial-steps a second of each lane-wise form against the scalar
stage (for the whole step: BM_StepImage, observe() + advance()), in alternating rounds of one
binary.

  /usr/bin/python3 tests/bench/lanes_rounds.py build/tests/bench/vsrobust_bench [ROUNDS]

Every round runs all BM_Lanes* benchmarks and BM_StepImage once (--benchmark_min_time=0.2); each lane-wise
form's rate is divided by its stage's scalar rate of the same round (the library's function,
one trial at a time), and the table gives the median and the range of these ratios over the
rounds, with the median rates. On a shared host only such same-round ratios mean something.
"""
import json
import statistics
import subprocess
import sys

# The scalar benchmark of each stage and regime (one trial at a time): the reference.
SCALAR = {"BM_LanesPoseUpdateScalar/1/0", "BM_LanesPoseUpdateScalar/1/1",
          "BM_LanesQuaternionScalar/1", "BM_LanesHomographyPairScalar/1", "BM_StepImage"}


def stage_of(name):
    if "PoseUpdate" in name:
        return "pose update, closed forms" if name.endswith("/1") else "pose update, series"
    if "Quaternion" in name:
        return "true quaternion"
    if "HomographyPair" in name:
        return "homography pair"
    if "LanesStep" in name or name == "BM_StepImage":
        return "whole step"
    return None


def main():
    binary = sys.argv[1]
    rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 8
    ratios, rates = {}, {}
    for _ in range(rounds):
        out = subprocess.run([binary, "--benchmark_filter=BM_Lanes|^BM_StepImage$", "--benchmark_min_time=0.2",
                              "--benchmark_format=json"], capture_output=True, text=True,
                             check=True).stdout
        rate = {b["name"]: b["items_per_second"] for b in json.loads(out)["benchmarks"]}
        scalar = {stage_of(n): r for n, r in rate.items() if n in SCALAR}
        for name, r in rate.items():
            st = stage_of(name)
            if st is None or st not in scalar:
                continue
            ratios.setdefault((st, name), []).append(r / scalar[st])
            rates.setdefault((st, name), []).append(r)
    print(f"| stage | benchmark | trial-steps/s (median) | / scalar (median) | range |")
    print(f"|---|---|---:|---:|---:|")
    for (st, name), rs in sorted(ratios.items()):
        print(f"| {st} | {name} | {statistics.median(rates[(st, name)]) / 1e6:.1f} M | "
              f"{statistics.median(rs):.2f} | {min(rs):.2f}–{max(rs):.2f} |")
    print(f"({rounds} rounds)")


if __name__ == "__main__":
    main()
