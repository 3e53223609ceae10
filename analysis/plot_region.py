"""Map the empirical convergence region over two columns of a sweep, against the sufficient
conditions: the paper's (47)-(49) and the sum condition on K_v1 + K_v2 (cond_49_sum).

    /usr/bin/python3 analysis/plot_region.py OUT.h5 --x COLUMN --y COLUMN -o FILE.png
        [--bins N] [--logx] [--logy] [--cond COND [COND ...]]

Each cell of an x-y grid is coloured by the fraction of its trials that converged (empty
cells are left blank). Over it, for each condition column asked for (default: cond_49 and
cond_49_sum, overlaid), is drawn the contour at level 0.5 of the cell mean of that column:
the boundary of the region where the condition holds, hatched on the side where it does,
each condition in its own colour and hatch. Both regions are fixed-weight conditions: (49)
the paper's gain condition (weight 2), cond_49_sum the sum condition (weight 1); Theorem 1
itself needs only (47) (docs/theory.md), so neither gap is "Lyapunov conservatism". A file
without a requested
column (one written before it existed) draws the others and says so.
An axis is logarithmic when --logx/--logy ask for it or, by default, where the sweep sampled
the column on a log scale (`loguniform`, or a values grid spanning decades:
vsrobust.sampled_parameters); a column the sweep did not sample, when it is strictly positive
and spans more than 1.5 decades. A column with at most 30 distinct values (a grid axis) gets
one cell per value, centred on it; a continuous axis gets cells for the sample's density
(density_bins: about CELL_TRIALS trials per cell) unless --bins says. The map is of one control
law's trials (--controller, default the experiment's first): every law runs the same trials,
and the title counts them.
"""
import argparse
from dataclasses import dataclass

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
import numpy as np  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter  # noqa: E402

import vsresults  # noqa: E402

AUTO_LOG_DECADES = 1.5  # a positive column spanning more than this gets a log axis
MAX_GRID_VALUES = 30    # a column with at most this many distinct values is a grid axis
CELL_TRIALS = 10        # density_bins: about this many trials per cell of a continuous map
MIN_BINS, MAX_BINS = 4, 20
CONDITIONS = {
    "cond_49": "(47)–(49) hold (paper)",
    "cond_49_true": r"(47)–(49) hold (true $z_1^*$, $\|m_1^*\|$)",
    "cond_49_sum": r"(47) and $K_{v1}+K_{v2}$ > kv_sum_bound (sum, weight 1)",
    "cond_49_sum_true": r"$K_{v1}+K_{v2}$ > kv_sum_bound_true (sum, weight 1, true values)",
}
DEFAULT_CONDITIONS = ("cond_49", "cond_49_sum")
# Contour colour and hatch per condition (the paper's (49) red, the sharper condition white:
# both read over viridis).
STYLE = {
    "cond_49": ("red", "//"),
    "cond_49_true": ("magenta", "||"),
    "cond_49_sum": ("white", "\\\\"),
    "cond_49_sum_true": ("orange", "--"),
}


@dataclass
class Axis:
    """The binning of one column: cell edges, cell centres and each trial's cell index."""
    edges: np.ndarray
    centres: np.ndarray
    index: np.ndarray
    log: bool


def spans_decades(values, decades=AUTO_LOG_DECADES):
    """True if values are strictly positive and span more than `decades` decades."""
    return bool(values.size and values.min() > 0
                and np.log10(values.max() / values.min()) > decades)


def sampled_log(trials, name, values, grid_decades=AUTO_LOG_DECADES):
    """Whether an axis of column `name` is logarithmic: where the sweep sampled it, as it was
    sampled (`loguniform`: yes; uniform, normal: no; a values grid: spanning more than
    grid_decades decades); a column it did not sample, spans_decades of its values."""
    d = trials.distributions().get(name)
    values = values[np.isfinite(values)]
    if isinstance(d, dict):
        if isinstance(d.get("values"), list):
            return spans_decades(values, grid_decades)
        return d.get("dist") == "loguniform"
    return spans_decades(values)


def density_bins(n):
    """Cells per continuous axis of a map of n trials: about CELL_TRIALS trials per cell
    (sqrt(n / CELL_TRIALS) per axis), within MIN_BINS..MAX_BINS."""
    return int(np.clip(round(np.sqrt(n / CELL_TRIALS)), MIN_BINS, MAX_BINS))


def bin_axis(values, bins, log):
    """Bin values (finite) into an Axis; log None means choose automatically."""
    if log is None:
        log = spans_decades(values)
    elif log and values.min() <= 0:
        raise vsresults.InputError("a log axis needs strictly positive values; "
                                   f"the column's minimum is {values.min():g}")
    forward, inverse = (np.log10, lambda s: 10.0 ** s) if log else (np.asarray, np.asarray)
    distinct = np.unique(values)
    if distinct.size <= MAX_GRID_VALUES:
        # Grid axis: one cell per value, edges half-way between neighbours (in log10 if log).
        s = forward(distinct)
        if s.size == 1:
            half = 0.1 if log else max(0.05 * abs(s[0]), 0.5)
            s_edges = np.array([s[0] - half, s[0] + half])
        else:
            mid = 0.5 * (s[1:] + s[:-1])
            s_edges = np.concatenate(([s[0] - (mid[0] - s[0])], mid,
                                      [s[-1] + (s[-1] - mid[-1])]))
        return Axis(inverse(s_edges), distinct, np.searchsorted(distinct, values), log)
    s_edges = np.linspace(forward(values.min()), forward(values.max()), bins + 1)
    edges = inverse(s_edges)
    centres = inverse(0.5 * (s_edges[1:] + s_edges[:-1]))
    index = np.clip(np.searchsorted(edges, values, side="right") - 1, 0, bins - 1)
    return Axis(edges, centres, index, log)


def readable_log_ticks(axis, lo, hi):
    """Label a log axis (axis: ax.xaxis or ax.yaxis) spanning lo..hi with plain numbers;
    under two decades, label 1, 1.5, 2, 3, 4, 5, 7 of each decade too."""
    if hi / lo < 100:
        axis.set_major_locator(LogLocator(subs=(1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 7.0)))
        axis.set_minor_formatter(NullFormatter())
    axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))


def cell_means(x_axis, y_axis, values):
    """Mean of values per (x, y) cell as an (nx, ny) array, NaN in empty cells."""
    nx, ny = x_axis.centres.size, y_axis.centres.size
    flat = x_axis.index * ny + y_axis.index
    counts = np.bincount(flat, minlength=nx * ny)
    sums = np.bincount(flat, weights=values.astype(float), minlength=nx * ny)
    with np.errstate(invalid="ignore", divide="ignore"):
        means = np.where(counts > 0, sums / counts, np.nan)
    return means.reshape(nx, ny)


def as_conditions(cond):
    """A condition name or a sequence of them as a tuple, each checked against CONDITIONS."""
    conds = (cond,) if isinstance(cond, str) else tuple(cond)
    for c in conds:
        if c not in CONDITIONS:
            raise vsresults.InputError(f"--cond {c}: must be one of {', '.join(CONDITIONS)}")
    if not conds:
        raise vsresults.InputError("--cond: name at least one condition column")
    return conds


def draw_condition(ax, x_axis, y_axis, holds, cond, notes):
    """Outline and hatch where condition column cond holds (holds: its values per kept trial).
    Returns a legend handle, or None (then a sentence is appended to notes)."""
    colour, hatch = STYLE[cond]
    label = CONDITIONS[cond]
    holding = cell_means(x_axis, y_axis, holds)
    lo, hi = np.nanmin(holding), np.nanmax(holding)
    if x_axis.centres.size > 1 and y_axis.centres.size > 1 and lo < 0.5 < hi:
        # Boundary at level 0.5, and hatching on the side where the condition holds.
        masked = np.ma.masked_invalid(holding).T
        hatched = ax.contourf(x_axis.centres, y_axis.centres, masked, levels=[0.5, 1.0 + 1e-9],
                              colors="none", hatches=[hatch])
        for collection in hatched.collections:
            collection.set_edgecolor(colour)
            collection.set_linewidth(0.0)
        ax.contour(x_axis.centres, y_axis.centres, masked, levels=[0.5],
                   colors=colour, linewidths=2.0)
        return Patch(facecolor="0.55", edgecolor=colour, hatch=hatch, lw=2.0,
                     label=f"{label}: {holds.mean():.0%} of trials")
    if lo >= 0.5:
        where = "in every cell"
    elif hi <= 0.5:
        where = "in no cell"
    else:
        where = f"for {holds.mean():.0%} of the trials (one value on an axis: no contour)"
    notes.append(f"{label} {where}")
    return None


def law_rows(trials, controller=None):
    """(name, mask) of one control law's rows: `controller`, else the experiment's first
    (a file of one law: all rows). InputError for a law the file does not have."""
    laws = trials.controllers()
    if controller is None:
        return laws[0]
    for name, mask in laws:
        if name == controller:
            return name, mask
    raise vsresults.InputError(f"--controller {controller}: the file's controllers are "
                               f"{', '.join(name for name, _ in laws)}")


def draw_region(ax, trials, x, y, bins=None, logx=None, logy=None, cond=DEFAULT_CONDITIONS,
                controller=None):
    """Draw the convergence-rate map of one law's trials (law_rows) over columns x, y into
    ax, with the region of each condition column in cond (a name or a sequence of names)
    outlined and hatched; bins None: density_bins of the trials.

    Returns the QuadMesh (for a colourbar). Trials with a non-finite x or y are left out.
    """
    conds = as_conditions(cond)
    law, rows = law_rows(trials, controller)
    xs = trials.column(x).astype(float)
    ys = trials.column(y).astype(float)
    converged = trials.flag("converged")
    keep = rows & np.isfinite(xs) & np.isfinite(ys)
    if not keep.any():
        raise vsresults.InputError(f"no trial has finite values of both {x} and {y}")
    n = int(keep.sum())
    bins = density_bins(n) if bins is None else bins
    if logx is None:
        logx = sampled_log(trials, x, xs)
    if logy is None:
        logy = sampled_log(trials, y, ys)
    try:
        x_axis = bin_axis(xs[keep], bins, logx)
        y_axis = bin_axis(ys[keep], bins, logy)
    except vsresults.InputError as err:
        raise vsresults.InputError(f"{x} / {y}: {err}") from err

    rate = cell_means(x_axis, y_axis, converged[keep])
    mesh = ax.pcolormesh(x_axis.edges, y_axis.edges, np.ma.masked_invalid(rate).T,
                         cmap="viridis", vmin=0.0, vmax=1.0, shading="flat")
    handles, notes = [], []
    for c in conds:
        if not trials.has(c):
            notes.append(f"{c}: not in this file (written before the column existed)")
            continue
        handle = draw_condition(ax, x_axis, y_axis, trials.flag(c)[keep], c, notes)
        if handle is not None:
            handles.append(handle)
    if handles:
        # Under the axes, where it hides no cell.
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.13),
                  fontsize="small", framealpha=0.85)
    if notes:
        ax.text(0.02, 0.98, "\n".join(notes), transform=ax.transAxes, va="top",
                fontsize="small", bbox=dict(facecolor="white", alpha=0.85, edgecolor="red"))
    ax.set_xscale("log" if x_axis.log else "linear")
    ax.set_yscale("log" if y_axis.log else "linear")
    ax.set_xlim(x_axis.edges[0], x_axis.edges[-1])
    ax.set_ylim(y_axis.edges[0], y_axis.edges[-1])
    ax.set_xlabel(trials.label(x))
    ax.set_ylabel(trials.label(y))
    ax.set_title(region_title(trials, law, n, converged[keep].mean(),
                              x_axis.centres.size * y_axis.centres.size))
    return mesh


def region_title(trials, law, n, rate, cells):
    """'400 trials of the quaternion law (one of 3 laws on the same trials)' over
    'convergence rate 91.2%, 36 cells'."""
    laws = len(trials.controllers())
    of = f" of the {law} law" + (f" (one of {laws} laws on the same trials)" if laws > 1 else "")
    return f"{n} trials{of}\nconvergence rate {rate:.1%}, {cells} cells"


def save_region_map(trials, x, y, filename, bins=None, logx=None, logy=None,
                    cond=DEFAULT_CONDITIONS, controller=None):
    """Draw the region map of columns x, y into a new figure and save it as filename."""
    fig, ax = plt.subplots(figsize=(7.5, 6.6))
    mesh = draw_region(ax, trials, x, y, bins=bins, logx=logx, logy=logy, cond=cond,
                       controller=controller)
    fig.colorbar(mesh, ax=ax, label="empirical convergence rate")
    fig.tight_layout()
    fig.savefig(filename, dpi=120)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(
        description="Empirical convergence rate over two columns, with the regions of the "
                    "sufficient conditions ((47)-(49) and the sharper cond_49_sum, overlaid).")
    parser.add_argument("results", metavar="OUT.h5", help="results file with /trials")
    parser.add_argument("--x", required=True, metavar="COLUMN", help="column on the x axis")
    parser.add_argument("--y", required=True, metavar="COLUMN", help="column on the y axis")
    parser.add_argument("-o", "--output", required=True, metavar="FILE.png",
                        help="image to write")
    parser.add_argument("--bins", type=int, default=None, metavar="N",
                        help="cells per continuous axis (default: about "
                             f"{CELL_TRIALS} trials per cell, {MIN_BINS} to {MAX_BINS})")
    parser.add_argument("--controller", metavar="LAW",
                        help="the control law whose trials are mapped (default: the first)")
    parser.add_argument("--logx", action="store_true", default=None,
                        help="logarithmic x axis (default: automatic)")
    parser.add_argument("--logy", action="store_true", default=None,
                        help="logarithmic y axis (default: automatic)")
    parser.add_argument("--cond", choices=sorted(CONDITIONS), nargs="+",
                        default=list(DEFAULT_CONDITIONS),
                        help="condition columns whose regions are outlined, overlaid "
                             "(default: cond_49 cond_49_sum)")
    args = parser.parse_args()
    if args.bins is not None and args.bins < 1:
        raise vsresults.InputError(f"--bins {args.bins}: must be >= 1")

    with vsresults.committed_trials(args.results) as trials:
        vsresults.write_figure(args.output, lambda: save_region_map(
            trials, args.x, args.y, args.output, bins=args.bins, logx=args.logx, logy=args.logy, cond=args.cond,
            controller=args.controller))
    print(args.output)
    return 0


if __name__ == "__main__":
    vsresults.run_main(main)
