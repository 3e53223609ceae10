"""Convergence rate of each controller against one column of a sweep.

    /usr/bin/python3 analysis/plot_controllers.py OUT.h5 --x COLUMN -o FILE.png
        [--bins N] [--logx | --linx]

The trials with a finite x are binned (the same bins for every controller; a column with at
most 30 distinct values gets one bin per value, as in plot_region.py; a positive column
spanning more than 1.5 decades gets log bins unless --logx or --linx says otherwise). Top panel: per
controller, the fraction of its trials in each bin that converged, with 95% Wilson
intervals as error bars (the controllers are offset a little sideways so that equal rates
stay visible) and the number of trials per bin along the top. Bottom panel: the median
t_conv of the converged trials per bin and controller, bars from the 25% to the 75%
quantile. A file without a `controller` column, or with one controller, gets one line.
"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
import numpy as np  # noqa: E402
from matplotlib import transforms  # noqa: E402

import plot_region  # noqa: E402
import vsresults  # noqa: E402

DPI = 120
# A fixed colour per controller, so that figures of different sweeps read alike.
COLOURS = {"quaternion": "tab:blue", "axis_angle": "tab:orange",
           "calibrated_quaternion": "tab:green"}
OTHER_COLOURS = ("tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan")
MARKERS = ("o", "s", "^", "D", "v", "P", "X")
DODGE = 0.1  # sideways offset between controllers, as a fraction of the narrowest bin


def colour_of(name, index):
    return COLOURS.get(name, OTHER_COLOURS[index % len(OTHER_COLOURS)])


def per_bin(axis, mask, values=None):
    """Counts of mask per bin, and (if values) the rows of values per bin."""
    counts = np.bincount(axis.index[mask], minlength=axis.centres.size)
    if values is None:
        return counts
    return counts, [values[mask & (axis.index == b)] for b in range(axis.centres.size)]


def dodged(axis, j, m):
    """Bin centres shifted for controller j of m (in log10 space on a log axis)."""
    forward, inverse = (np.log10, lambda s: 10.0 ** s) if axis.log else (np.asarray, np.asarray)
    s_edges = forward(axis.edges)
    step = DODGE * float(np.min(np.diff(s_edges)))
    return inverse(forward(axis.centres) + (j - (m - 1) / 2) * step)


def save_controllers_figure(trials, x, filename, bins=12, logx=None):
    """Rate and median t_conv of each controller against column x, saved as filename.

    logx: True or False forces the x axis, None: as the sweep sampled x (plot_region.sampled_log).
    """
    xs = trials.column(x).astype(float)
    if logx is None:
        logx = plot_region.sampled_log(trials, x, xs)
    converged = trials.flag("converged")
    t_conv = trials.column("t_conv").astype(float)
    keep = np.isfinite(xs)
    if not keep.any():
        raise vsresults.InputError(f"no trial has a finite {x}")
    try:
        axis = plot_region.bin_axis(xs[keep], bins, logx)
    except vsresults.InputError as err:
        raise vsresults.InputError(f"{x}: {err}") from err
    # The bin of every row (rows with a non-finite x are left out through `keep`).
    index = np.zeros(trials.n, dtype=np.int64)
    index[keep] = axis.index
    axis.index = index

    controllers = trials.controllers()
    m = len(controllers)
    # The legend gets its own row on top, where it hides no error bar.
    fig, (legend_ax, rate_ax, time_ax) = plt.subplots(
        3, 1, figsize=(9, 9),
        gridspec_kw={"height_ratios": [0.05 if m <= 3 else 0.05 * m, 1.25, 1.0]})
    time_ax.sharex(rate_ax)
    rate_ax.tick_params(labelbottom=False)
    counts_per_controller = []
    for j, (name, mask) in enumerate(controllers):
        rows = mask & keep
        n = per_bin(axis, rows)
        k = per_bin(axis, rows & converged)
        counts_per_controller.append(n)
        occupied = n > 0
        with np.errstate(invalid="ignore", divide="ignore"):
            rate = np.where(occupied, k / np.maximum(n, 1), np.nan)
        lo, hi = np.array([vsresults.wilson_interval(int(a), int(b))
                           for a, b in zip(k, n)]).T
        xpos = dodged(axis, j, m)
        colour, marker = colour_of(name, j), MARKERS[j % len(MARKERS)]
        total, good = int(rows.sum()), int((rows & converged).sum())
        label = f"{name}: {good}/{total} = {good / total:.1%}" if total else name
        rate_ax.errorbar(xpos[occupied], rate[occupied],
                         # (clipped: rounding can put a bound a hair inside rate 0 or 1)
                         yerr=np.clip([(rate - lo)[occupied], (hi - rate)[occupied]], 0, None),
                         fmt="-", marker=marker, color=colour, capsize=3, lw=1.5, ms=5,
                         label=label)

        _, times = per_bin(axis, rows & converged & np.isfinite(t_conv), t_conv)
        quart = np.array([np.percentile(t, (25, 50, 75)) if t.size else [np.nan] * 3
                          for t in times])
        has = np.isfinite(quart[:, 1])
        if has.any():
            time_ax.errorbar(xpos[has], quart[has, 1],
                             yerr=np.clip([quart[has, 1] - quart[has, 0],
                                           quart[has, 2] - quart[has, 1]], 0, None),
                             fmt="-", marker=marker, color=colour, capsize=3, lw=1.5, ms=5,
                             label=name)

    # Trials per bin along the top of the rate panel (a range if the controllers differ).
    counts = np.array(counts_per_controller)
    top = transforms.blended_transform_factory(rate_ax.transData, rate_ax.transAxes)
    for b, centre in enumerate(axis.centres):
        lo_n, hi_n = counts[:, b].min(), counts[:, b].max()
        if hi_n:
            text = f"{lo_n}" if lo_n == hi_n else f"{lo_n}–{hi_n}"
            rate_ax.text(centre, 0.985, text, transform=top, ha="center", va="top",
                         fontsize="x-small", color="0.35")

    rate_ax.set_ylim(-0.03, 1.12)
    rate_ax.axhline(1.0, color="0.8", lw=0.8, zorder=0)
    rate_ax.set_ylabel("convergence rate (95% Wilson interval)")
    rate_ax.grid(alpha=0.25)
    handles, labels = rate_ax.get_legend_handles_labels()
    legend_ax.axis("off")
    legend_ax.legend(handles, labels, loc="center", ncol=1 if m > 3 else m, frameon=False,
                     fontsize="small" if m > 2 else "medium")
    time_ax.set_ylabel(f"median {trials.label('t_conv')} of converged trials\n"
                       "(bars: 25%–75%)")
    time_ax.grid(alpha=0.25)
    if not time_ax.has_data():  # (no legend otherwise: colours and markers as above)
        time_ax.text(0.5, 0.5, "no trial converged", ha="center", transform=time_ax.transAxes)
    time_ax.set_xscale("log" if axis.log else "linear")
    if axis.log:
        plot_region.readable_log_ticks(time_ax.xaxis, axis.edges[0], axis.edges[-1])
    time_ax.set_xlim(axis.edges[0], axis.edges[-1])
    time_ax.set_xlabel(trials.label(x))

    n_rows = int(keep.sum())
    if m > 1:
        # Trials, not rows: each trial has a row per controller (fewer in a partial block).
        n_trials = (np.unique(trials.column("trial")[keep]).size if trials.has("trial")
                    else max(int(c.sum()) for c in counts_per_controller))
        title = f"Convergence against {x}: {m} controllers, {n_rows} rows of {n_trials} trials"
    else:
        title = f"Convergence of {controllers[0][0]} against {x}: {n_rows} trials"
    legend_ax.set_title(title + "\nnumbers along the top: trials per bin", fontsize="medium")
    fig.tight_layout()
    fig.savefig(filename, dpi=DPI)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(
        description="Convergence rate (95% Wilson interval) and median t_conv of each "
                    "controller against one column.")
    parser.add_argument("results", metavar="OUT.h5", help="results file with /trials")
    parser.add_argument("--x", required=True, metavar="COLUMN", help="column on the x axis")
    parser.add_argument("-o", "--output", required=True, metavar="FILE.png",
                        help="image to write")
    parser.add_argument("--bins", type=int, default=12, metavar="N",
                        help="bins of a continuous column (default 12)")
    scale = parser.add_mutually_exclusive_group()
    scale.add_argument("--logx", action="store_true", default=None,
                       help="logarithmic x axis (default: automatic)")
    scale.add_argument("--linx", action="store_false", dest="logx",
                       help="linear x axis (default: automatic)")
    args = parser.parse_args()
    if args.bins < 1:
        raise vsresults.InputError(f"--bins {args.bins}: must be >= 1")

    with vsresults.committed_trials(args.results) as trials:
        vsresults.write_figure(args.output, lambda: save_controllers_figure(
            trials, args.x, args.output, bins=args.bins, logx=args.logx))
    print(args.output)
    return 0


if __name__ == "__main__":
    vsresults.run_main(main)
