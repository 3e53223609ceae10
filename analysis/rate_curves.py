"""Convergence rate against one sampled parameter, with 95% Wilson bands; and the choice of
axes from what the sweep sampled.

The root attribute `sampled_parameters` (a JSON list of column names, in sampler order) says
which inputs the sweep drew; vsrobust.sampled_parameters gives each one's distribution in the
experiment, so an axis is logarithmic where the sampling was (`loguniform`, or a `values` grid
spanning decades) and linear for uniform and normal draws, not where a column merely happens
to be positive. Used by report.py and plot_compare.py.
"""
import numpy as np
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

import plot_region
import vsresults

CURVE_BINS = 16         # bins of a continuous parameter's curve
MIN_BIN_TRIALS = 10     # bins with fewer trials get no rate point (their count is still drawn)
BAND_ALPHA = 0.25       # opacity of a Wilson band
GRID_LOG_DECADES = 1.5  # a positive values-grid spanning more decades gets a log axis


def sampled_parameters(trials):
    """The sampled parameters that are columns of the file and vary, in sampler order.

    None if the file has no `sampled_parameters` attribute (an older file).
    """
    names = trials.sampled_parameters()
    if names is None:
        return None
    out = []
    for name in names if isinstance(names, list) else []:
        if isinstance(name, str) and trials.has(name):
            values = trials.column(name).astype(float)
            if np.unique(values[np.isfinite(values)]).size >= 2:
                out.append(name)
    return out


def distribution(trials, name):
    """The distribution the experiment draws a sampled parameter from (vsrobust's
    sampled_parameters: a dict), or None where it is not sampled."""
    return trials.distributions().get(name)


def log_axis(trials, name, values):
    """True if the parameter was sampled on a log scale (plot_region.sampled_log: `loguniform`,
    or a positive `values` grid spanning more than GRID_LOG_DECADES decades); uniform and
    normal draws get a linear axis."""
    return plot_region.sampled_log(trials, name, values, GRID_LOG_DECADES)


def distribution_text(trials, name):
    """'loguniform [0.1, 10]' for a caption; '' where the parameter is not sampled."""
    d = distribution(trials, name)
    if not isinstance(d, dict):
        return ""
    if "values" in d:
        return f"{len(d['values'])} values"
    if d.get("dist") == "normal":
        return f"normal (mean {d.get('mean', 0):g}, sd {d.get('sd', 1):g})"
    return f"{d['dist']} [{d['min']:g}, {d['max']:g}]"


def edges_for(values, log, bins=CURVE_BINS):
    """Bin edges over finite values: None for a grid axis (one point per distinct value)."""
    values = values[np.isfinite(values)]
    if np.unique(values).size <= plot_region.MAX_GRID_VALUES:
        return None
    lo, hi = values.min(), values.max()
    return np.geomspace(lo, hi, bins + 1) if log else np.linspace(lo, hi, bins + 1)


def min_bin_trials(counts):
    """The fewest trials a bin needs for a rate point: MIN_BIN_TRIALS, or a quarter of the
    median count of the non-empty bins when that is less (a grid of few trials per value keeps
    its points; a bin of 2 trials among bins of 25 draws no dip)."""
    counts = np.asarray(counts)
    filled = counts[counts > 0]
    if filled.size == 0:
        return 1
    return int(min(MIN_BIN_TRIALS, max(1, np.ceil(np.median(filled) / 4))))


def curve(values, converged, edges, min_n=None):
    """Per bin (or per distinct value when edges is None): x (centre), trials, converged,
    rate and the 95% Wilson interval, as arrays, for the bins of at least min_n trials
    (default: min_bin_trials of these counts; the dict's "min_n" says which); "counts" holds
    n, left and right of every non-empty bin, for the trials-per-bin bars."""
    values = np.asarray(values, dtype=float)
    converged = np.asarray(converged, dtype=bool)
    keep = np.isfinite(values)
    values, converged = values[keep], converged[keep]
    if edges is None:
        xs = np.unique(values)
        index = np.searchsorted(xs, values)
    else:
        log = edges[0] > 0 and np.allclose(edges[1:] / edges[:-1], edges[1] / edges[0])
        xs = np.sqrt(edges[1:] * edges[:-1]) if log else 0.5 * (edges[1:] + edges[:-1])
        index = np.clip(np.searchsorted(edges, values, side="right") - 1, 0, len(xs) - 1)
    n = np.bincount(index, minlength=len(xs))
    k = np.bincount(index, weights=converged, minlength=len(xs)).astype(int)
    min_n = min_bin_trials(n) if min_n is None else int(min_n)
    used = (n >= min_n) & (n > 0)
    bands = np.array([vsresults.wilson_interval(int(a), int(b)) for a, b in zip(k[used], n[used])])
    bands = bands.reshape(-1, 2)
    if edges is None:  # a grid: half-way to the neighbours (a tenth of the value if alone)
        mid = 0.5 * (xs[1:] + xs[:-1])
        left = np.concatenate(([xs[0] - (mid[0] - xs[0]) if len(xs) > 1 else 0.9 * xs[0]], mid))
        right = np.concatenate((mid, [xs[-1] + (xs[-1] - mid[-1]) if len(xs) > 1 else 1.1 * xs[0]]))
    else:
        left, right = edges[:-1], edges[1:]
    filled = n > 0
    return {"x": xs[used], "n": n[used], "k": k[used], "rate": k[used] / n[used],
            "lo": bands[:, 0], "hi": bands[:, 1], "left": left[used], "right": right[used],
            "min_n": min_n,
            "counts": {"n": n[filled], "left": left[filled], "right": right[filled],
                       "short": n[filled] < min_n}}


def draw_counts(ax, c, colour="0.7"):
    """Trials per bin as bars spanning their bins; bins with too few trials for a rate point
    hatched."""
    counts = c["counts"]
    width = counts["right"] - counts["left"]
    bars = ax.bar(counts["left"] + 0.05 * width, counts["n"], width=0.9 * width, align="edge",
                  color=colour)
    for bar, short in zip(bars, counts["short"]):
        if short:
            bar.set_hatch("///")
            bar.set_facecolor("white")
            bar.set_edgecolor(colour)


def min_count_note(c):
    """The caption's words for the minimum count of a rate point."""
    return f"rate points: bins of ≥ {c['min_n']} trials" + (
        " (hatched bars: fewer)" if c["counts"]["short"].any() else "")


def draw_curve(ax, c, label, colour, marker="o"):
    """The rate line with its Wilson band."""
    ax.fill_between(c["x"], c["lo"], c["hi"], color=colour, alpha=BAND_ALPHA, lw=0,
                    step=None)
    ax.plot(c["x"], c["rate"], marker=marker, ms=4, lw=1.5, color=colour, label=label)


def style_rate_axis(ax, trials_label, log):
    """Labels, limits and a log x axis with readable ticks."""
    ax.set_ylim(-0.03, 1.03)
    ax.set_ylabel("converged fraction")
    ax.set_xlabel(trials_label)
    ax.grid(True, alpha=0.3)
    if log:
        ax.set_xscale("log")
        lo, hi = ax.get_xlim()
        if lo > 0 and hi / lo < 100:
            plot_region.readable_log_ticks(ax.xaxis, lo, hi)
        elif lo > 0 and hi / lo < 1e4:  # up to four decades: 1, 2, 5 of each
            ax.xaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
            ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
            ax.xaxis.set_minor_formatter(NullFormatter())
