"""Theorem 1's guaranteed edge against the real edge of the convergence region.

    /usr/bin/python3 analysis/plot_boundary.py OUT.h5 -o FILE.png

For a "sampler": "boundary" sweep: each trial is a direction in calibration-error space (or
along boundary.parameter), bisected for the largest error size s at which the loop is not
unstable (edge_empirical: converged, or still decaying at t_max; results format 5 — before it,
converged) and at which (47)-(49) still hold, with the true z1*, |m1*|
(edge_guaranteed_true) or with the user's bounds (edge_guaranteed), and at which the sharper
condition on K_v1 + K_v2 holds with the true values (edge_guaranteed_sum_true), and at which
(47) alone holds (edge_guaranteed_47, results format 5; docs/theory.md, "Boundary study").

Left panel: one point per direction, x the guaranteed edge (filled circle: true values;
hollow diamond: bounds; green triangle: the sharper condition, true values; purple square:
(47) alone; a faint line
joins a direction's (49) edges), y the empirical edge, and
the line y = x: Theorem 1 says every point is on or above it (up to the bisection
tolerance; points below it by more than that are ringed in red). A direction whose loop
was not unstable at the search limit is censored (edge_censored): its empirical edge is only
a lower bound, and is drawn as an upward arrow. Right panel: histogram of
edge_empirical / edge_guaranteed_true (log axis), censored directions stacked in their own
colour, and the ratio edge_empirical / edge_guaranteed_sum_true as a green outline. The title
gives the number of directions and the median ratios under both conditions ("≥" when some
are censored: the median of lower bounds is a lower bound). A sweep over several controllers
gets one row of panels per controller.

Exits with 2 if the file has no finite edge_empirical (not a boundary sweep).
"""
import argparse
from dataclasses import dataclass

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

import plot_region  # noqa: E402
import vsresults  # noqa: E402

DPI = 120
TRUE_COLOUR = "tab:blue"      # edge_guaranteed_true
BOUNDS_COLOUR = "tab:orange"  # edge_guaranteed
SUM_COLOUR = "tab:green"      # edge_guaranteed_sum_true (the sharper condition)
C47_COLOUR = "tab:purple"     # edge_guaranteed_47 ((47) alone)
CENSORED_COLOUR = "tab:gray"  # censored directions in the histogram
ARROW = r"$\uparrow$"         # marker of a censored (lower-bound) empirical edge
HIST_BINS = 30
# What the error size s measures, by boundary.parameter (see experiments/schema.json).
ERROR_MEANING = {
    "": r"$\tilde A = I + s\,D$, $D$ a random unit direction",
    "alpha_scale": r"$s = |\ln \hat\alpha/\alpha|$",
}


@dataclass
class Edges:
    """The boundary-search columns of one controller's directions (finite edge_empirical)."""
    controller: str
    trial: np.ndarray
    empirical: np.ndarray
    guaranteed: np.ndarray
    guaranteed_true: np.ndarray
    censored: np.ndarray
    guaranteed_sum_true: np.ndarray  # NaN in a file written before the column existed
    guaranteed_47: np.ndarray  # likewise (results format 5)

    @property
    def directions(self):
        return int(np.unique(self.trial).size)

    def ratio(self, guaranteed=None):
        """edge_empirical / guaranteed (default edge_guaranteed_true), NaN where the latter is
        not positive."""
        guaranteed = self.guaranteed_true if guaranteed is None else guaranteed
        with np.errstate(divide="ignore", invalid="ignore"):
            r = self.empirical / guaranteed
        return np.where(np.isfinite(r) & (guaranteed > 0), r, np.nan)

    def ratio_sum(self):
        """edge_empirical / edge_guaranteed_sum_true (the sharper condition)."""
        return self.ratio(self.guaranteed_sum_true)

    def below(self, tol):
        """Mask of directions whose empirical edge is below a guaranteed edge with the true
        values, edge_guaranteed_true or edge_guaranteed_sum_true (both are Theorem 1's), by
        more than tol."""
        with np.errstate(invalid="ignore"):
            return ((self.empirical < self.guaranteed_true - tol)
                    | (self.empirical < self.guaranteed_sum_true - tol))


@dataclass
class Search:
    """The boundary settings of the experiment (None where the config does not say)."""
    parameter: str
    max_error: float
    tol: float


def search_settings(trials):
    config = trials.config()
    boundary = config.get("boundary") if isinstance(config, dict) else None
    boundary = boundary if isinstance(boundary, dict) else {}

    def number(key):
        value = boundary.get(key)
        return float(value) if isinstance(value, (int, float)) else None

    return Search(str(boundary.get("parameter") or ""), number("max_error"), number("tol"))


def error_label(search):
    meaning = ERROR_MEANING.get(search.parameter)
    if meaning is None:  # at11 ... at23
        meaning = rf"$\tilde A = I \pm s\,e$ on {search.parameter}"
    return f"error size s ({meaning})"


def read_edges(trials):
    """[Edges] per controller; InputError if no row has a finite edge_empirical."""
    if trials.config().get("sampler") != "boundary" or not trials.has("edge_empirical"):
        raise vsresults.InputError(
            f"{trials.path}: not a boundary search (config \"sampler\" is "
            f"\"{trials.config().get('sampler')}\"); run the sweep with \"sampler\": \"boundary\"")
    empirical = trials.column("edge_empirical").astype(float)
    finite = np.isfinite(empirical)
    if not finite.any():
        raise vsresults.InputError(
            f"{trials.path}: no finite edge_empirical values (the sweep did not use "
            "\"sampler\": \"boundary\")")
    trial = trials.column("trial") if trials.has("trial") else np.arange(trials.n)
    out = []
    for name, mask in trials.controllers():
        rows = mask & finite
        if rows.any():
            out.append(Edges(
                name, trial[rows], empirical[rows],
                trials.column("edge_guaranteed").astype(float)[rows],
                trials.column("edge_guaranteed_true").astype(float)[rows],
                trials.flag("edge_censored")[rows],
                *(trials.column(c).astype(float)[rows] if trials.has(c)
                  else np.full(rows.sum(), np.nan)
                  for c in ("edge_guaranteed_sum_true", "edge_guaranteed_47"))))
    return out


def median_text(edges):
    """'median ratio 2.9 ((49)), 1.7 (sharper)' with '≥' and '(k of n censored)' when some
    directions are censored."""
    k = int(edges.censored.sum())
    ge = "≥ " if k else ""
    parts = []
    for ratio, what in ((edges.ratio(), "(49)"), (edges.ratio_sum(), "sharper")):
        ratio = ratio[np.isfinite(ratio)]
        if ratio.size:
            parts.append(f"{ge}{np.median(ratio):.3g} {what}")
    if not parts:
        return "no finite ratio"
    text = "median ratio " + ", ".join(parts)
    return text + (f" ({k} of {edges.empirical.size} censored)" if k else "")


def summary_rows(trials):
    """Rows of a summary table per controller (for report.py) and its headers."""
    search = search_settings(trials)
    tol = search.tol or 0.0
    headers = ["controller", "directions", "censored", "median edge_empirical",
               "median edge_guaranteed", "median edge_guaranteed_true",
               "median ratio (empirical / guaranteed_true)",
               "median edge_guaranteed_sum_true",
               "median ratio (empirical / guaranteed_sum_true)",
               f"below y = x by > tol ({tol:g})"]
    rows = []
    for e in read_edges(trials):
        ratio = e.ratio()
        ratio = ratio[np.isfinite(ratio)]
        k = int(e.censored.sum())
        med = f"{np.median(ratio):.3g}" if ratio.size else "–"
        ratio_sum = e.ratio_sum()
        ratio_sum = ratio_sum[np.isfinite(ratio_sum)]
        med_sum = f"{np.median(ratio_sum):.3g}" if ratio_sum.size else "–"
        rows.append([e.controller, e.directions, k,
                     f"{'≥ ' if k else ''}{median_of(e.empirical)}",
                     median_of(e.guaranteed), median_of(e.guaranteed_true),
                     f"{'≥ ' if k else ''}{med}",
                     median_of(e.guaranteed_sum_true),
                     f"{'≥ ' if k and ratio_sum.size else ''}{med_sum}", int(e.below(tol).sum())])
    return headers, rows


def median_of(values):
    """The median of the finite values as text ('–' if there are none)."""
    values = values[np.isfinite(values)]
    return f"{np.median(values):.3g}" if values.size else "–"


def draw_scatter(ax, edges, search):
    """Guaranteed (x) against empirical (y) edges, the line y = x, censored as arrows.

    Returns the legend handles (the legend goes under the panel, where it hides nothing).
    """
    e = edges
    # A faint line joins a direction's two guaranteed edges (same y).
    pairs = [((g, y), (gt, y)) for g, gt, y in zip(e.guaranteed, e.guaranteed_true, e.empirical)
             if np.isfinite(g) and np.isfinite(gt)]
    ax.add_collection(LineCollection(pairs, colors="0.6", linewidths=0.6, alpha=0.5, zorder=1))
    for values, colour, marker in ((e.guaranteed, BOUNDS_COLOUR, "D"),
                                   (e.guaranteed_true, TRUE_COLOUR, "o")):
        hollow = marker == "D"
        ok = ~e.censored
        ax.scatter(values[ok], e.empirical[ok], s=26, marker=marker, zorder=3,
                   facecolors="none" if hollow else colour, edgecolors=colour,
                   linewidths=1.1, alpha=0.85)
        ax.scatter(values[~ok], e.empirical[~ok], s=110, marker=ARROW, color=colour,
                   zorder=3, alpha=0.85)
    for values, colour, marker in ((e.guaranteed_sum_true, SUM_COLOUR, "^"),
                                   (e.guaranteed_47, C47_COLOUR, "s")):
        if np.isfinite(values).any():
            ax.scatter(values, e.empirical, s=26, marker=marker, zorder=3, facecolors="none",
                       edgecolors=colour, linewidths=1.1, alpha=0.85)

    tol = search.tol or 0.0
    below = e.below(tol)
    if below.any():
        ax.scatter(np.fmax(e.guaranteed_true, e.guaranteed_sum_true)[below], e.empirical[below],
                   s=140, marker="o",
                   facecolors="none", edgecolors="red", linewidths=1.8, zorder=4)

    values = np.concatenate([e.empirical, e.guaranteed, e.guaranteed_true, e.guaranteed_sum_true,
                             e.guaranteed_47])
    values = values[np.isfinite(values)]
    top = max(values.max(), search.max_error or 0.0) * 1.06
    ax.fill_between([0, top], [0, 0], [0, top], color="red", alpha=0.06, lw=0, zorder=0)
    ax.plot([0, top], [0, top], color="k", lw=1.2, zorder=2)
    if search.max_error:
        ax.axhline(search.max_error, color="0.35", ls=":", lw=1, zorder=1)
    ax.set_xlim(0, top)
    ax.set_ylim(0, top)
    ax.set_aspect("equal")
    ax.set_xlabel("guaranteed edge: largest s where (47)–(49) (or the sharper condition) hold"
                  f"\n{error_label(search)}")
    ax.set_ylabel("empirical edge: largest s where the loop is not unstable")
    ax.grid(alpha=0.25)

    handles = [
        Line2D([], [], ls="", marker="o", color=TRUE_COLOUR, label="x = edge_guaranteed_true "
               r"(true $z_1^*$, $\|m_1^*\|$)"),
        Line2D([], [], ls="", marker="D", mfc="none", color=BOUNDS_COLOUR,
               label=r"x = edge_guaranteed (bounds $\bar z_1^*$, $\bar m_1^*$)"),
        Line2D([], [], ls="", marker="^", mfc="none", color=SUM_COLOUR,
               label=r"x = edge_guaranteed_sum_true (sharper: $K_{v1}+K_{v2}$ > kv_sum_bound_true)"),
        Line2D([], [], ls="", marker="s", mfc="none", color=C47_COLOUR,
               label="x = edge_guaranteed_47 ((47) alone)"),
        Line2D([], [], ls="", marker=ARROW, ms=11, color="0.3",
               label=f"censored ({int(e.censored.sum())}): not unstable up to the search "
                     "limit, y is a lower bound"),
        Line2D([], [], color="k", lw=1.2, label="y = x (Theorem 1: points on or above)"),
    ]
    if search.max_error:
        handles.append(Line2D([], [], color="0.35", ls=":", lw=1,
                              label=f"search limit max_error = {search.max_error:g}"))
    handles.append(Patch(facecolor="red", alpha=0.12, label="below y = x: contradicts Theorem 1"))
    if below.any():
        handles.append(Line2D([], [], ls="", marker="o", mfc="none", mec="red", mew=1.8, ms=10,
                              label=f"{int(below.sum())} below y = x by more than "
                                    f"tol = {tol:g}"))
    return handles


def draw_ratio_histogram(ax, edges):
    """Histogram of edge_empirical / edge_guaranteed_true, censored stacked on top."""
    ratio = edges.ratio()
    usable = np.isfinite(ratio)
    if not usable.any():
        ax.text(0.5, 0.5, "no direction with edge_guaranteed_true > 0", ha="center",
                transform=ax.transAxes)
        return
    lo, hi = ratio[usable].min(), ratio[usable].max()
    if hi <= lo * 1.0001:
        lo, hi = lo / 1.1, hi * 1.1
    bins = np.logspace(np.log10(min(lo, 1.0) / 1.02), np.log10(hi * 1.02), HIST_BINS + 1)
    groups = [(ratio[usable & ~edges.censored], TRUE_COLOUR, "not censored"),
              (ratio[usable & edges.censored], CENSORED_COLOUR,
               "censored (ratio is a lower bound)")]
    ax.hist([g for g, _, _ in groups], bins=bins, stacked=True,
            color=[c for _, c, _ in groups],
            label=[f"{label} ({g.size})" for g, _, label in groups])
    ratio_sum = edges.ratio_sum()
    if np.isfinite(ratio_sum).any():
        ax.hist(ratio_sum[np.isfinite(ratio_sum)], bins=bins, histtype="step", color=SUM_COLOUR,
                lw=1.6, label=f"edge_empirical / edge_guaranteed_sum_true (median "
                              f"{'≥ ' if edges.censored.any() else ''}"
                              f"{np.median(ratio_sum[np.isfinite(ratio_sum)]):.3g})")
    median = np.median(ratio[usable])
    ax.axvline(1.0, color="k", lw=1.2, label="ratio 1: Theorem 1 needs ≥ 1")
    ax.axvline(median, color="tab:red", ls="--", lw=1.2,
               label=f"median {'≥ ' if edges.censored.any() else ''}{median:.3g}")
    ax.set_xscale("log")
    plot_region.readable_log_ticks(ax.xaxis, bins[0], bins[-1])
    hidden = int((~usable).sum())
    ax.set_xlabel("edge_empirical / edge_guaranteed_true"
                  + (f"\n({hidden} directions with edge_guaranteed_true ≤ 0 or NaN not shown)"
                     if hidden else ""))
    ax.set_ylabel("directions")
    ax.legend(fontsize="small", loc="upper left", framealpha=0.9)
    ax.margins(y=0.15)


def save_boundary_figure(trials, filename):
    """Draw the boundary figure of a results file and save it as filename."""
    per_controller = read_edges(trials)
    search = search_settings(trials)
    rows = len(per_controller)
    height = 7.2 * rows
    fig = plt.figure(figsize=(14, height))
    # Per controller: the scatter over its legend (left), the histogram (right).
    grid = fig.add_gridspec(2 * rows, 2, height_ratios=[1.0, 0.2] * rows)
    for i, edges in enumerate(per_controller):
        scatter_ax = fig.add_subplot(grid[2 * i, 0])
        legend_ax = fig.add_subplot(grid[2 * i + 1, 0])
        hist_ax = fig.add_subplot(grid[2 * i, 1])
        handles = draw_scatter(scatter_ax, edges, search)
        legend_ax.axis("off")
        legend_ax.legend(handles=handles, loc="center", ncol=2, fontsize="small",
                         frameon=False)
        draw_ratio_histogram(hist_ax, edges)
        if rows > 1:
            scatter_ax.set_title(f"{edges.controller}: {edges.directions} directions, "
                                 f"{median_text(edges)}", fontsize="medium")
    directions = max(e.directions for e in per_controller)
    if rows == 1:
        title = f"Boundary search: {directions} directions, {median_text(per_controller[0])}"
    else:
        title = f"Boundary search: {directions} directions × {rows} controllers"
    fig.suptitle(title + "\n(ratio = edge_empirical / edge_guaranteed_true)")
    # (tight_layout leaves the suptitle touching the first row's panel title: 0.3 in more)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.3 / height) if rows > 1 else None)
    fig.savefig(filename, dpi=DPI)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(
        description="Guaranteed against empirical edge of the convergence region "
                    "(a \"sampler\": \"boundary\" sweep).")
    parser.add_argument("results", metavar="OUT.h5", help="results file with /trials")
    parser.add_argument("-o", "--output", required=True, metavar="FILE.png",
                        help="image to write")
    args = parser.parse_args()

    with vsresults.committed_trials(args.results) as trials:
        vsresults.write_figure(args.output, lambda: save_boundary_figure(trials, args.output))
    print(args.output)
    return 0


if __name__ == "__main__":
    vsresults.run_main(main)
