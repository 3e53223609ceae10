#!/usr/bin/env python3
"""The lens study of docs/targets.md (issue 16): convergence and steady-state error against
|k1| with and without correction, and how far a wrong k1 estimate is tolerated.

  lens_study.py [VSROBUST] [--trials N] [--threads T] [--out DIR]

VSROBUST, if given, is the vsrobust program of the build whose Python module runs the sweeps
(<build>/python beside it; else the module on PYTHONPATH or this repository's build).

Runs experiments/lens-correction.json (desired image from the model, the lab scene) with
scene.distortion.k1 = K for K in KS (vsrobust.with_overrides, as --set), uncorrected and corrected (calibration.distortion.k1
= K), all on the same trials (fixed values add no sampled dimension), then
experiments/lens-estimate.json (true k1 = -0.2, the estimate drawn uniformly) binned by
k1_hat - k1. Prints Markdown tables. Medians are over the trials that ran to t_max (converged
or timeout: the steady-state statistics of a trial stopped by fov are NaN).
"""
import argparse
import os
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
EXP = os.path.join(HERE, "..", "experiments")
KS = [-0.4, -0.3, -0.2, -0.1, 0.0, 0.1]


def run(experiment, out, sets, trials, threads):
    """Run experiments/EXPERIMENT with the overrides `sets` into `out`; its committed rows."""
    import vsresults
    vsrobust = vsresults.vsrobust
    config = vsrobust.with_overrides(os.path.join(EXP, experiment), sets)
    vsrobust.run(config, out, threads=threads, progress=False, force=True,
                 trials=trials or None)
    return vsrobust.read_trials(out)


def stats(t, mask=None):
    if mask is None:
        mask = np.ones(len(t["trial"]), bool)
    conv = int(t["converged"][mask].sum())
    fov = int((t["status"][mask] == "fov").sum())
    med = lambda c: float(np.nanmedian(t[c][mask])) if np.any(np.isfinite(t[c][mask])) else float("nan")
    return (f"{conv} / {int(mask.sum())} | {fov} | {med('ss_e_p95'):.4g} | "
            f"{med('ss_angle_deg_p95'):.4g}° | {med('ss_e_bias'):.4g}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("vsrobust", nargs="?", help="the vsrobust program whose build's module to use")
    ap.add_argument("--trials", type=int, default=0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default="")
    a = ap.parse_args()
    if a.vsrobust:
        os.environ["VSROBUST"] = a.vsrobust
    out = a.out or tempfile.mkdtemp(prefix="lens_study_")
    os.makedirs(out, exist_ok=True)
    print("| k1 | correction | converged | fov | median ss_e_p95 | median ss_angle_deg_p95 "
          "| median ss_e_bias |")
    print("|---:|---|---:|---:|---:|---:|---:|")
    for k in KS:
        modes = [("none", [])] + ([("k1_hat = k1", [f"calibration.distortion.k1={k}"])] if k else [])
        for name, extra in modes:
            t = run("lens-correction.json",
                    os.path.join(out, f"k{k}-{'c' if extra else 'u'}.h5"),
                    [f"scene.distortion.k1={k}"] + extra, a.trials, a.threads)
            print(f"| {k:g} | {name} | {stats(t)} |")
    sys.stdout.flush()
    t = run("lens-estimate.json", os.path.join(out, "estimate.h5"), [], a.trials, a.threads)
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
