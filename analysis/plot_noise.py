#!/usr/bin/env python3
"""Practical convergence and steady-state error against pixel noise, one curve per scene.

    plot_noise.py LAB.h5 PAPER.h5 [MORE.h5 ...] -o FILE.png [--label NAME ...] [--x COLUMN]
                  [--table]

Each file is a sweep over `pixel_noise_px` (experiments/noise-sweep.json, run once as it is and
once with --set scene.preset=paper). Per noise level (one point per distinct value of --x,
default pixel_noise_px): left, the practical convergence rate with its 95% Wilson band;
middle, the median over the converged trials of ss_angle_deg_p95 (the true rotation error
angle's 95th percentile over the steady window, deg); right, the median of ss_e_p95 (||e||'s).
Levels where no trial converged have no steady-state point; dashed, the same medians over
every trial that ran to t_max (converged or timeout), which shows where a scene settles when it
does not settle inside the ball. With --table the numbers behind
the figure are printed as a Markdown table (also the failure statuses per level).
Labels default to the scene of each file's config (scene.preset).
"""
import argparse
import collections
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import vsresults  # noqa: E402

SS_COLUMNS = (("ss_angle_deg_p95", "rotation error p95 [deg]"),
              ("ss_e_p95", "||e|| p95"))


def level_stats(trials, x):
    """Per distinct value of column x: n, converged, Wilson band, steady-state medians, statuses."""
    xs = trials.column(x).astype(float)
    conv = trials.flag("converged")
    status = trials.column("status")
    ss = {c: trials.column(c).astype(float) for c, _ in SS_COLUMNS}
    # Trials that ran to t_max (converged or timeout): their steady window exists, converged or not.
    ran = np.isin(status, ["converged", "timeout"])
    rows = []
    for level in np.unique(xs):
        m = xs == level
        n, k = int(m.sum()), int((m & conv).sum())
        lo, hi = vsresults.wilson_interval(k, n)
        row = {"level": float(level), "n": n, "converged": k, "rate": k / n if n else float("nan"),
               "lo": lo, "hi": hi,
               "failures": collections.Counter(str(s) for s in status[m & ~conv])}
        for c, _ in SS_COLUMNS:
            for key, sel in ((c, m & conv), (c + "_ran", m & ran)):
                v = ss[c][sel]
                v = v[np.isfinite(v)]
                row[key] = float(np.median(v)) if v.size else float("nan")
        rows.append(row)
    return rows


def tolerance(path):
    """simulation.tol_e of a file's config (None if it does not say)."""
    with vsresults.Trials(path) as t:
        config = t.config()
    if isinstance(config, dict):
        value = config.get("simulation", {}).get("tol_e")
        return float(value) if isinstance(value, (int, float)) else None
    return None


def scene_label(trials, path):
    config = trials.config()
    if isinstance(config, dict):
        scene = config.get("scene", {})
        if isinstance(scene, dict) and isinstance(scene.get("preset"), str):
            return f"{scene['preset']} scene"
    return os.path.basename(path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="+")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--label", nargs="*", default=None)
    ap.add_argument("--x", default="pixel_noise_px")
    ap.add_argument("--table", action="store_true")
    args = ap.parse_args()
    if args.label and len(args.label) != len(args.files):
        raise vsresults.InputError(f"--label: {len(args.label)} labels for {len(args.files)} files")
    series = []
    for i, path in enumerate(args.files):
        if not os.path.exists(path):
            raise vsresults.InputError(f"{path}: no such file")
        with vsresults.Trials(path) as t:
            label = args.label[i] if args.label else scene_label(t, path)
            series.append((label, level_stats(t, args.x), t.n))

    if args.table:
        print(f"| scene | {args.x} | trials | converged | rate [95% Wilson] | failures | "
              "median ss_angle_deg_p95 | median ss_e_p95 | (all that ran to t_max) ss_angle_deg_p95 | ss_e_p95 |")
        print("|---|---:|---:|---:|---|---|---:|---:|---:|---:|")
        for label, rows, _ in series:
            for r in rows:
                fails = ", ".join(f"{c} {s}" for s, c in sorted(r["failures"].items())) or "—"
                print(f"| {label} | {r['level']:g} | {r['n']} | {r['converged']} | "
                      f"{100 * r['rate']:.1f}% [{100 * r['lo']:.1f}, {100 * r['hi']:.1f}] | {fails} | "
                      f"{r['ss_angle_deg_p95']:.4g} | {r['ss_e_p95']:.4g} | "
                      f"{r['ss_angle_deg_p95_ran']:.4g} | {r['ss_e_p95_ran']:.4g} |")

    def draw():
        fig, axes = plt.subplots(1, 3, figsize=(14, 4.4))
        for j, (label, rows, n) in enumerate(series):
            x = np.array([r["level"] for r in rows])
            colour = f"C{j}"
            rate = np.array([r["rate"] for r in rows])
            axes[0].fill_between(x, [r["lo"] for r in rows], [r["hi"] for r in rows], color=colour,
                                 alpha=0.2, linewidth=0)
            axes[0].plot(x, rate, "o-", color=colour, label=f"{label} ({n} trials)")
            for ax, (c, _) in zip(axes[1:], SS_COLUMNS):
                y = np.array([r[c] for r in rows])
                ok = np.isfinite(y)
                ax.plot(x[ok], y[ok], "o-", color=colour, label=f"{label}, converged")
                y = np.array([r[c + "_ran"] for r in rows])
                ok = np.isfinite(y)
                ax.plot(x[ok], y[ok], "x--", color=colour, alpha=0.7, label=f"{label}, all that ran to t_max")
        axes[0].set_ylim(-0.02, 1.02)
        axes[0].set_ylabel("practical convergence rate (95% Wilson band)")
        axes[0].legend(loc="lower left", fontsize=8)
        axes[1].legend(loc="center right", fontsize=7)
        tol = tolerance(args.files[0])
        if tol:
            axes[2].axhline(tol, color="grey", linestyle=":", linewidth=1)
            axes[2].annotate(f"tol_e = {tol:g}", (0.0, tol), xycoords=("axes fraction", "data"),
                             xytext=(4, 3), textcoords="offset points", fontsize=7, color="grey")
        for ax, (_, name) in zip(axes[1:], SS_COLUMNS):
            ax.set_yscale("log")
            ax.set_ylabel(f"steady window: {name} (median)")
        for ax in axes:
            ax.set_xlabel(f"{args.x} [px], quantized")
            ax.grid(True, alpha=0.3)
        fig.suptitle("Pixel noise: lab scene vs paper scene (experiments/noise-sweep.json)")
        fig.tight_layout()
        fig.savefig(args.output, dpi=110)
        plt.close(fig)

    vsresults.write_figure(args.output, draw)
    print(args.output)
    return 0


if __name__ == "__main__":
    vsresults.run_main(main)
