"""Overlay the convergence rate against one parameter from several sweeps, with 95% Wilson
bands: before and after a code change, two gain sets, two calibration ranges.

    /usr/bin/python3 analysis/plot_compare.py A.h5 B.h5 [C.h5 ...] -o FILE.png
        [--x COLUMN] [--label NAME ...] [--bins N] [--logx | --linx]

--x defaults to the first parameter that every file sampled (root attribute
`sampled_parameters`, in sampler order). All files share the same bins (over the union of
their values; one point per value for a grid axis); the axis is logarithmic where the first
file's config sampled the parameter log-uniformly (or on a values grid spanning decades),
unless --logx/--linx say otherwise. Files with several controllers get one curve per
controller. Labels default to the file names. Below the curves: trials per bin and file (the
trials, not the rows: every law of a file runs the same trials, so its first law's rows are
counted).
"""
import argparse
import contextlib
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
import numpy as np  # noqa: E402

import rate_curves  # noqa: E402
import vsresults  # noqa: E402

COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown",
           "tab:pink", "tab:olive")
MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")
DPI = 120


def default_x(files):
    """The first parameter every file sampled, in the first file's sampler order."""
    listed = [rate_curves.sampled_parameters(t) for t in files]
    if any(p is None for p in listed):
        raise vsresults.InputError("a file has no sampled_parameters attribute; give --x COLUMN")
    common = [p for p in listed[0] if all(p in other for other in listed[1:])]
    if not common:
        raise vsresults.InputError("the files sampled no parameter in common "
                                   f"({'; '.join(', '.join(p) or '-' for p in listed)}); give --x COLUMN")
    return common[0]


def trials_per_bin(trials, values, edges):
    """The trials of a file per bin (rate_curves.curve's "counts"): the rows of its first
    law, since every law of a sweep runs the same trials (a file of 4 laws x 400 trials has
    400 trials, not 1600)."""
    _, first = trials.controllers()[0]
    return rate_curves.curve(values[first], np.ones(int(first.sum()), dtype=bool), edges)


def save_compare_figure(files, labels, x, filename, bins=rate_curves.CURVE_BINS, log=None):
    for t in files:
        if not t.has(x):
            raise vsresults.InputError(f"{t.path}: no column /trials/{x}")
    values = [t.column(x).astype(float) for t in files]
    union = np.concatenate(values)
    if log is None:
        log = rate_curves.log_axis(files[0], x, union)
    elif log and not (np.nanmin(union) > 0):
        raise vsresults.InputError(f"--logx needs positive values of {x}")
    edges = rate_curves.edges_for(union, log, bins)
    fig, (ax, count_ax) = plt.subplots(2, 1, figsize=(9, 5.8), sharex=True,
                                       gridspec_kw={"height_ratios": (3.2, 1)})
    j = 0
    width = len(files)
    for f, (t, label, v) in enumerate(zip(files, labels, values)):
        converged = t.flag("converged")
        controllers = t.controllers()
        for name, mask in controllers:
            c = rate_curves.curve(v[mask], converged[mask], edges)
            text = f"{label}: {name}" if len(controllers) > 1 else label
            n, k = int(mask.sum()), int((mask & converged).sum())
            rate_curves.draw_curve(ax, c, f"{text} ({k}/{n} = {100 * k / n:.1f}%)" if n else text,
                                   COLOURS[j % len(COLOURS)], MARKERS[j % len(MARKERS)])
            j += 1
        c = trials_per_bin(t, v, edges)
        count_ax.plot(c["counts"]["left"] / 2 + c["counts"]["right"] / 2, c["counts"]["n"],
                      drawstyle="steps-mid", color=COLOURS[(j - 1) % len(COLOURS)], lw=1.2,
                      label=label)
    rate_curves.style_rate_axis(ax, "", log)
    ax.set_xlabel("")
    ax.legend(fontsize="small", loc="best")
    ax.set_title(f"Convergence rate against {x}, {width} runs (95% Wilson bands)\n"
                 f"{rate_curves.min_count_note(c)}", fontsize="medium")
    several = any(len(t.controllers()) > 1 for t in files)
    count_ax.set_ylabel("trials per law" if several else "trials")
    count_ax.set_xlabel(files[0].label(x))
    count_ax.grid(True, alpha=0.3)
    count_ax.set_ylim(0, 1.15 * max(count_ax.get_ylim()[1], 1))
    fig.tight_layout()
    fig.savefig(filename, dpi=DPI)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(
        description="Overlay rate-vs-parameter curves with Wilson bands from several sweeps.")
    parser.add_argument("results", nargs="+", metavar="OUT.h5", help="two or more results files")
    parser.add_argument("-o", "--output", required=True, metavar="FILE.png")
    parser.add_argument("--x", metavar="COLUMN", help="the parameter (default: the first sampled by all)")
    parser.add_argument("--label", nargs="+", metavar="NAME", help="one label per file")
    parser.add_argument("--bins", type=int, default=rate_curves.CURVE_BINS, metavar="N")
    scale = parser.add_mutually_exclusive_group()
    scale.add_argument("--logx", dest="log", action="store_true", default=None)
    scale.add_argument("--linx", dest="log", action="store_false")
    args = parser.parse_args()
    if len(args.results) < 2:
        raise vsresults.InputError("give two or more results files to compare")
    if args.label and len(args.label) != len(args.results):
        raise vsresults.InputError(f"{len(args.label)} labels for {len(args.results)} files")
    if args.bins < 1:
        raise vsresults.InputError("--bins must be at least 1")
    labels = args.label or [os.path.basename(p) for p in args.results]
    with contextlib.ExitStack() as stack:
        files = [stack.enter_context(vsresults.committed_trials(p)) for p in args.results]
        x = args.x or default_x(files)
        vsresults.write_figure(args.output, lambda: save_compare_figure(
            files, labels, x, args.output, bins=args.bins, log=args.log))
    print(args.output)
    return 0


if __name__ == "__main__":
    vsresults.run_main(main)
