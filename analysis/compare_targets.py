#!/usr/bin/env python3
"""Paired comparison of two results files run on the same trials (issue 16, docs/targets.md).

  compare_targets.py A.h5 B.h5 [--columns ss_e_p95,ss_angle_deg_p95]

For each column: the median and mean over trials present in both files with a finite value in
both, and the median of the per-trial ratio A / B; with the convergence rate and the status
counts of each file. Reads the files with the vsrobust module (vsrobust.read_trials).
"""
import sys

import numpy as np

import vsresults


def read(path, columns):
    """The committed rows' columns (and trial, status, converged) of a results file."""
    t = vsresults.committed_trials(path)
    return {c: t.column(c) for c in columns + ["trial", "status", "converged"]}


def main(argv):
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    columns = ["ss_e_p95", "ss_angle_deg_p95"]
    if "--columns" in argv:
        columns = argv[argv.index("--columns") + 1].split(",")
    a = read(argv[0], columns)
    b = read(argv[1], columns)
    for label, d, path in (("A", a, argv[0]), ("B", b, argv[1])):
        counts = {str(k): int(np.sum(d["status"] == k)) for k in np.unique(d["status"])}
        print(f"{label} = {path}: {len(d['trial'])} trials, converged {np.mean(d['converged']):.3f}, status {counts}")
    common, ia, ib = np.intersect1d(a["trial"], b["trial"], return_indices=True)
    print(f"trials in both: {len(common)}")
    print("| column | median A | median B | mean A | mean B | median of A/B per trial | trials |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for c in columns:
        x, y = a[c][ia].astype(float), b[c][ib].astype(float)
        ok = np.isfinite(x) & np.isfinite(y) & (y > 0)
        x, y = x[ok], y[ok]
        print(f"| {c} | {np.median(x):.4g} | {np.median(y):.4g} | {np.mean(x):.4g} | {np.mean(y):.4g} | "
              f"{np.median(x / y):.3g} | {ok.sum()} |")
    return 0


if __name__ == "__main__":
    vsresults.run_main(lambda: main(sys.argv[1:]))
