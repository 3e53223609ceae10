#!/usr/bin/env python3
"""The lens study of docs/targets.md (issue 16): convergence and steady-state error against
|k1| with and without correction, and how far a wrong k1 estimate is tolerated.

  lens_study.py VSROBUST [--trials N] [--threads T] [--out DIR]

Runs experiments/lens-correction.json (desired image from the model, the lab scene) with
--set scene.distortion.k1=K for K in KS, uncorrected and corrected (calibration.distortion.k1
= K), all on the same trials (fixed values add no sampled dimension), then
experiments/lens-estimate.json (true k1 = -0.2, the estimate drawn uniformly) binned by
k1_hat - k1. Prints Markdown tables. Medians are over the trials that ran to t_max (converged
or timeout: the steady-state statistics of a trial stopped by fov are NaN).
"""
import argparse
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
EXP = os.path.join(HERE, "..", "experiments")
KS = [-0.4, -0.3, -0.2, -0.1, 0.0, 0.1]
STATUS_FOV = 3  # the order of VSROBUST_STATUSES


def run(vsrobust, experiment, out, sets, trials, threads):
    cmd = [vsrobust, "run", os.path.join(EXP, experiment), "-o", out, "--force", "--quiet",
           "--threads", str(threads)]
    if trials:
        cmd += ["--trials", str(trials)]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True)
    with h5py.File(out, "r") as f:
        n = int(f.attrs["rows_committed"])
        return {k: f["trials"][k][:n] for k in f["trials"]}


def stats(t, mask=None):
    if mask is None:
        mask = np.ones(len(t["trial"]), bool)
    conv = int(t["converged"][mask].sum())
    fov = int((t["status"][mask] == STATUS_FOV).sum())
    med = lambda c: float(np.nanmedian(t[c][mask])) if np.any(np.isfinite(t[c][mask])) else float("nan")
    return (f"{conv} / {int(mask.sum())} | {fov} | {med('ss_e_p95'):.4g} | "
            f"{med('ss_angle_deg_p95'):.4g}° | {med('ss_e_bias'):.4g}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("vsrobust")
    ap.add_argument("--trials", type=int, default=0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default="")
    a = ap.parse_args()
    out = a.out or tempfile.mkdtemp(prefix="lens_study_")
    os.makedirs(out, exist_ok=True)
    print("| k1 | correction | converged | fov | median ss_e_p95 | median ss_angle_deg_p95 "
          "| median ss_e_bias |")
    print("|---:|---|---:|---:|---:|---:|---:|")
    for k in KS:
        modes = [("none", [])] + ([("k1_hat = k1", [f"calibration.distortion.k1={k}"])] if k else [])
        for name, extra in modes:
            t = run(a.vsrobust, "lens-correction.json",
                    os.path.join(out, f"k{k}-{'c' if extra else 'u'}.h5"),
                    [f"scene.distortion.k1={k}"] + extra, a.trials, a.threads)
            print(f"| {k:g} | {name} | {stats(t)} |")
    sys.stdout.flush()
    t = run(a.vsrobust, "lens-estimate.json", os.path.join(out, "estimate.h5"), [], a.trials,
            a.threads)
    err = t["distortion_hat_k1"] - t["distortion_k1"]
    print()
    print("| k1_hat - k1 | converged | fov | median ss_e_p95 | median ss_angle_deg_p95 "
          "| median ss_e_bias |")
    print("|---|---:|---:|---:|---:|---:|")
    edges = np.linspace(-0.25, 0.25, 11)
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = (err >= lo) & (err < hi)
        print(f"| [{lo:+.2f}, {hi:+.2f}) | {stats(t, m)} |")
    print(f"\n(files in {out})", file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())
