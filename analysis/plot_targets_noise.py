#!/usr/bin/env python3
"""Convergence and steady-state error against pixel noise for N = 4, 9 and 35 target points.

    plot_targets_noise.py [--run] [--dir DIR] [--levels 0,0.25,...] [--threads 2] [--trials N]
                          [--no-m4] [-o docs/targets_noise.png]

Issue 16, docs/targets.md. The lab scene's checkerboard experiments (written by
scripts/make_checkerboard_experiments.py), each run once per pixel noise level sigma with
`--set simulation.pixel_noise_px=SIGMA --set simulation.convergence=practical` (practical is the
default under noise, the criterion changes without it at sigma = 0), so every level has the
same trials (seed 16, 200 trials):

  N = 4   experiments/lab-checkerboard-corners.json  the board's 4 outer corners, 4 directions, minimal
  N = 9   experiments/lab-checkerboard-3x3.json      3 x 3 board of the same extent, 12 directions, dlt
  N = 35  experiments/lab-checkerboard.json          7 x 5 board, 12 directions, dlt

and, unless --no-m4, two diagnostic series that hold the vanishing directions at the corners'
four (`--set scene.vanishing=<the corners' four> --set simulation.vanishing_homography=minimal`):
N = 9 and N = 35 with M = 4, which separate what the target points buy (e, through H) from what
the 12 directions buy (the rotation, through R_hat only).

--run runs every (series, level) into DIR (default results/targets-noise) as KEY-sSIGMA.h5 with
vsrobust.run (the overrides applied by vsrobust.with_overrides, as --set), printing the wall time of each run. Without --run the files
are read from DIR. Then a Markdown table of the numbers plotted is printed (per series and level:
trials, converged, the 95% Wilson interval, every status; over the trials that ran to t_max,
converged or timeout: median and 90th percentile of ss_e_p95, median ss_angle_deg_p95; the
timeouts whose ss_e_p95 is above tol_e), a table of per-trial ratios between series, and the
figure (-o, default docs/targets_noise.png): left, the practical convergence rate with its
Wilson band; middle, median (solid) and 90th percentile (thin dashed) of ss_e_p95, log-log,
with tol_e and the 1/sqrt(N) reference from N = 4; right, median ss_angle_deg_p95, log-log.
sigma = 0 is in the table and the left panel only (no log position; its steady-state error is
the transient's tail, not a noise floor).
"""
import argparse
import collections
import json
import os
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
import matplotlib.lines  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..")
sys.path.insert(0, HERE)
import vsresults  # noqa: E402

LEVELS = (0, 0.25, 0.5, 0.75, 1, 1.5, 2)
# key, label, experiment, N, M, whether the series uses the corners' four directions instead of its own
SERIES = (
    ("corners", "N = 4 (M = 4, minimal)", "lab-checkerboard-corners", 4, 4, False),
    ("3x3", "N = 9 (M = 12, dlt)", "lab-checkerboard-3x3", 9, 12, False),
    ("board", "N = 35 (M = 12, dlt)", "lab-checkerboard", 35, 12, False),
    ("3x3-m4", "N = 9, M = 4 (diagnostic)", "lab-checkerboard-3x3", 9, 4, True),
    ("board-m4", "N = 35, M = 4 (diagnostic)", "lab-checkerboard", 35, 4, True),
)
COLOURS = {4: "C0", 9: "C1", 35: "C2"}


def experiment_path(name):
    return os.path.join(ROOT, "experiments", name + ".json")


def corners_vanishing():
    with open(experiment_path("lab-checkerboard-corners")) as f:
        return json.load(f)["scene"]["vanishing"]


def result_path(directory, key, level):
    return os.path.join(directory, f"{key}-s{level:g}.h5")


def run_all(series, levels, directory, threads, trials):
    vsrobust = vsresults.vsrobust
    vsresults.make_output_dir(directory)
    m4 = ["scene.vanishing=" + json.dumps(corners_vanishing(), separators=(",", ":")),
          "simulation.vanishing_homography=minimal"]
    total = time.monotonic()
    for key, label, name, _, _, use_m4 in series:
        for level in levels:
            out = result_path(directory, key, level)
            config = vsrobust.with_overrides(
                experiment_path(name), [f"simulation.pixel_noise_px={level:g}",
                                        "simulation.convergence=practical"] + (m4 if use_m4 else []))
            start = time.monotonic()
            vsrobust.run(config, out, threads=threads, progress=False, force=True,
                         trials=trials or None)
            print(f"ran {label}, sigma = {level:g} px: {out} ({time.monotonic() - start:.1f} s)", flush=True)
    print(f"all runs: {time.monotonic() - total:.0f} s", flush=True)


def stats(path):
    with vsresults.Trials(path) as t:
        config = t.config()
        tol_e = float(config["simulation"]["tol_e"])
        status = t.column("status")
        conv = t.flag("converged")
        e = t.column("ss_e_p95").astype(float)
        ang = t.column("ss_angle_deg_p95").astype(float)
        trial = t.column("trial").astype(int)
        n, k = len(status), int(conv.sum())
    counts = collections.Counter(str(s) for s in status)
    ran = np.isin(status, ["converged", "timeout"])
    timeout = status == "timeout"
    lo, hi = vsresults.wilson_interval(k, n)
    ev, av = e[ran & np.isfinite(e)], ang[ran & np.isfinite(ang)]
    return {
        "n": n, "converged": k, "rate": k / n, "lo": lo, "hi": hi, "counts": counts, "tol_e": tol_e,
        "ran": int(ran.sum()),
        "e_med": float(np.median(ev)) if ev.size else float("nan"),
        "e_p90": float(np.percentile(ev, 90)) if ev.size else float("nan"),
        "ang_med": float(np.median(av)) if av.size else float("nan"),
        "e_med_conv": float(np.median(e[conv])) if k else float("nan"),
        "timeout_above_tol": int(np.sum(timeout & (e >= tol_e))),
        "by_trial": {"trial": trial, "ran": ran, "e": e, "ang": ang},
    }


def paired_ratio(a, b, column):
    """Median over the trials that ran to t_max in both of a[column] / b[column]."""
    ta, tb = a["by_trial"], b["by_trial"]
    _, ia, ib = np.intersect1d(ta["trial"], tb["trial"], return_indices=True)
    x, y = ta[column][ia], tb[column][ib]
    ok = ta["ran"][ia] & tb["ran"][ib] & np.isfinite(x) & np.isfinite(y) & (y > 0)
    return (float(np.median(x[ok] / y[ok])) if ok.any() else float("nan")), int(ok.sum())


def print_tables(series, levels, table):
    order = ("converged", "timeout", "fov", "depth", "diverged", "degenerate", "numerical")
    print("| series | sigma [px] | trials | converged | rate [95% Wilson] | statuses | ran to t_max | "
          "median ss_e_p95 | p90 ss_e_p95 | median ss_angle_deg_p95 [deg] | timeouts with ss_e_p95 >= tol_e |")
    print("|---|---:|---:|---:|---|---|---:|---:|---:|---:|---:|")
    for key, label, *_ in series:
        for level in levels:
            s = table[key][level]
            statuses = ", ".join(f"{nm} {s['counts'][nm]}" for nm in order if s["counts"].get(nm))
            statuses += "".join(f", {nm} {c}" for nm, c in s["counts"].items() if nm not in order)
            print(f"| {label} | {level:g} | {s['n']} | {s['converged']} | {100 * s['rate']:.1f}% "
                  f"[{100 * s['lo']:.1f}, {100 * s['hi']:.1f}] | {statuses} | {s['ran']} | {s['e_med']:.4g} | "
                  f"{s['e_p90']:.4g} | {s['ang_med']:.4g} | {s['timeout_above_tol']} |")
    keys = [k for k, *_ in series]
    pairs = [(a, b) for a, b in (("corners", "3x3"), ("3x3", "board"), ("corners", "board"),
                                 ("corners", "3x3-m4"), ("3x3-m4", "board-m4"), ("corners", "board-m4"),
                                 ("board-m4", "board"))
             if a in keys and b in keys]
    n_of = {k: n for k, _, _, n, _, _ in series}
    m_of = {k: m for k, _, _, _, m, _ in series}
    print()
    print("Median over trials (that ran to t_max in both) of the per-trial ratio A / B; "
          "sqrt(N_B/N_A), sqrt(M_B/M_A) for reference:")
    print()
    print("| A / B | sigma [px] | trials | ss_e_p95 | ss_angle_deg_p95 | sqrt(N_B/N_A) | sqrt(M_B/M_A) |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for a, b in pairs:
        for level in levels:
            if level == 0:
                continue
            re_, n = paired_ratio(table[a][level], table[b][level], "e")
            ra, _ = paired_ratio(table[a][level], table[b][level], "ang")
            print(f"| {a} / {b} | {level:g} | {n} | {re_:.3g} | {ra:.3g} | {np.sqrt(n_of[b] / n_of[a]):.3g} | "
                  f"{np.sqrt(m_of[b] / m_of[a]):.3g} |")


def draw(series, levels, table, output, trials_label):
    fig, axes = plt.subplots(1, 3, figsize=(15, 5.2))
    positive = [lv for lv in levels if lv > 0]
    tol_e = None
    handles = []
    for key, label, _, n_pts, m_dirs, use_m4 in series:
        rows = [table[key][lv] for lv in levels]
        tol_e = rows[0]["tol_e"]
        colour = COLOURS.get(n_pts, "C3")
        style = dict(linestyle="--", marker="s", markerfacecolor="none", alpha=0.8) if use_m4 else \
            dict(linestyle="-", marker="o")
        x = np.array(levels, dtype=float)
        if not use_m4:
            axes[0].fill_between(x, [r["lo"] for r in rows], [r["hi"] for r in rows], color=colour, alpha=0.15,
                                 linewidth=0)
        (h,) = axes[0].plot(x, [r["rate"] for r in rows], color=colour, label=label, **style)
        handles.append(h)
        xp = np.array(positive, dtype=float)
        prow = [table[key][lv] for lv in positive]
        axes[1].plot(xp, [r["e_med"] for r in prow], color=colour, **style)
        if not use_m4:
            axes[1].plot(xp, [r["e_p90"] for r in prow], color=colour, linestyle=":", linewidth=1, alpha=0.6)
        axes[2].plot(xp, [r["ang_med"] for r in prow], color=colour, **style)
    keys = {s[0] for s in series}
    if "board" in keys and table["board"][levels[0]]["counts"].get("fov"):
        fov = sorted({table[k][lv]["counts"].get("fov", 0) for k in ("3x3", "board") if k in keys for lv in levels})
        axes[0].annotate(f"M = 12: {'/'.join(map(str, fov))} fov (the vanishing points leave the image) at every sigma",
                         (0.02, 0.80), xycoords="axes fraction", fontsize=7, color="C2")
    # 1/sqrt(N) from the four corners: what the target points alone would give for e.
    if "corners" in keys:
        base = np.array([table["corners"][lv]["e_med"] for lv in positive])
        for n_pts in sorted({s[3] for s in series if s[3] != 4}):
            axes[1].plot(positive, base / np.sqrt(n_pts / 4), color=COLOURS.get(n_pts, "C3"), linewidth=0.9,
                         linestyle="-.")
        base = np.array([table["corners"][lv]["ang_med"] for lv in positive])
        axes[2].plot(positive, base / np.sqrt(3), color="grey", linewidth=1, linestyle=(0, (1, 3)),
                     label="N = 4 median x sqrt(4/12)")
    grey = dict(color="grey")
    axes[1].legend(handles=[matplotlib.lines.Line2D([], [], linestyle="-", **grey, label="median"),
                            matplotlib.lines.Line2D([], [], linestyle=":", linewidth=1, **grey,
                                                    label="90th percentile (N = 4, 9, 35)"),
                            matplotlib.lines.Line2D([], [], linestyle="-.", linewidth=0.9, **grey,
                                                    label="N = 4 median x sqrt(4/N): a 1/sqrt(N) law")],
                   loc="lower right", fontsize=7)
    axes[0].set_ylim(-0.02, 1.02)
    axes[0].set_xlabel("pixel noise sigma [px]")
    axes[0].set_ylabel("practical convergence rate (95% Wilson band)")
    axes[0].set_title("converged: ||q_v||, ||e|| < 0.01 over the last 5 s of 20 s", fontsize=9)
    if tol_e:
        axes[1].axhline(tol_e, color="grey", linewidth=1)
        axes[1].annotate(f"tol_e = {tol_e:g}", (0.02, tol_e), xycoords=("axes fraction", "data"), xytext=(0, 3),
                         textcoords="offset points", fontsize=7, color="grey")
    axes[1].set_ylabel("ss_e_p95 (||e|| p95 over the steady window)")
    axes[1].set_title("translation error e, trials that ran to t_max", fontsize=9)
    axes[2].set_ylabel("ss_angle_deg_p95 [deg], median")
    axes[2].set_title("rotation error (fed by the M vanishing directions only)", fontsize=9)
    axes[2].legend(loc="upper left", fontsize=7)
    for ax in axes[1:]:
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xticks(positive)
        ax.set_xticklabels([f"{lv:g}" for lv in positive])
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlabel("pixel noise sigma [px] (log; sigma = 0 in the table)")
    for ax in axes:
        ax.grid(True, alpha=0.3, which="both")
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8, frameon=False)
    fig.suptitle(f"Lab scene, checkerboard targets: N target points, M vanishing directions ({trials_label}, "
                 "the same trials at every sigma; analysis/plot_targets_noise.py)", fontsize=10)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    fig.savefig(output, dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", action="store_true", help="run the sweeps first (build/vsrobust or $VSROBUST)")
    ap.add_argument("--dir", default=os.path.join("results", "targets-noise"))
    ap.add_argument("--levels", default=",".join(f"{lv:g}" for lv in LEVELS))
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--trials", type=int, default=0, help="run only the first N trials (default: the files' 200)")
    ap.add_argument("--no-m4", action="store_true", help="leave out the two M = 4 diagnostic series")
    ap.add_argument("-o", "--output", default=os.path.join(ROOT, "docs", "targets_noise.png"))
    args = ap.parse_args()
    try:
        levels = [float(v) for v in args.levels.split(",")]
    except ValueError as err:
        raise vsresults.InputError(f"--levels: {err}") from err
    series = [s for s in SERIES if not (args.no_m4 and s[5])]
    if args.run:
        run_all(series, levels, args.dir, args.threads, args.trials)
    table = {}
    for key, *_ in series:
        table[key] = {}
        for level in levels:
            path = result_path(args.dir, key, level)
            if not os.path.exists(path):
                raise vsresults.InputError(f"{path}: no such file (run with --run)")
            table[key][level] = stats(path)
    print_tables(series, levels, table)
    n = {table[k][lv]["n"] for k in table for lv in levels}
    label = f"{n.pop()} trials" if len(n) == 1 else "trials per file differ"
    vsresults.write_figure(args.output, lambda: draw(series, levels, table, args.output, label))
    print(args.output)
    return 0


if __name__ == "__main__":
    vsresults.run_main(main)
