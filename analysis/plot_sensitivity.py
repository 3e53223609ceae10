"""Global sensitivity: first-order and total Sobol indices of a "sampler": "saltelli" sweep.

    /usr/bin/python3 analysis/plot_sensitivity.py OUT.h5 -o FILE.png \
        [--output converged|t_conv|decay_rate] [--bootstrap N]

Saltelli's scheme: the root attribute `sampled_parameters` lists the d sampled parameters in
sampler order, and trial k is row j = k mod (d + 2) of group g = k div (d + 2): j = 0 is the
base point A, j = 1 the base point B, j = 2 + i is AB_i (A with coordinate i taken from B).
A sweep over several controllers has one row per trial and controller (trial-major): only
the first controller's rows are used. Only whole groups are used (N = their number).

The output f is `converged` (0/1), `t_conv` (a trial that never converged is censored at
its `t_end`) or `decay_rate` (NaN taken as 0). With V the sample variance (ddof = 1) of
f_A and f_B together:
    S_i  = mean(f_B (f_ABi - f_A)) / V       first order (Saltelli et al. 2010)
    ST_i = mean((f_A - f_ABi)^2) / (2 V)     total (Jansen 1999)
(both 0 if V = 0). The indices and their 95% intervals (bootstrap percentiles over groups
resampled with replacement, default 500 resamples) are the library's, from
vsrobust.sensitivity: the numbers of `vsrobust sensitivity`.

The figure has one row per parameter (sampler order, top down), a bar for S_i and one for
ST_i, with the bootstrap intervals as error bars. S_i well below ST_i means the parameter
acts through interactions; ST_i near 0 means the output does not depend on it.

Exits with 2 if the file is not a saltelli sweep (config "sampler" is not "saltelli", or no
`sampled_parameters` attribute) or holds fewer than 2 whole groups.
"""
import argparse
import json
from dataclasses import dataclass

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
import numpy as np  # noqa: E402

import vsresults  # noqa: E402

DPI = 120
OUTPUTS = ("converged", "t_conv", "decay_rate")
BOOTSTRAP = 500
CONFIDENCE = 95  # percent
FIRST_COLOUR = "tab:blue"    # S_i
TOTAL_COLOUR = "tab:orange"  # ST_i
# How non-finite values of each output are replaced (the C++ tool does the same).
CENSORING = {
    "converged": "",
    "t_conv": "never converged: censored at t_end",
    "decay_rate": "NaN taken as 0",
}


@dataclass
class Sobol:
    """Sobol indices of one output, with bootstrap intervals (arrays of length d)."""
    output: str
    names: list
    groups: int          # N, the base points (whole Saltelli groups) used
    variance: float      # V
    mean: float          # mean of f_A and f_B
    first: np.ndarray
    first_lo: np.ndarray
    first_hi: np.ndarray
    total: np.ndarray
    total_lo: np.ndarray
    total_hi: np.ndarray
    controller: str = ""  # the controller whose rows were used, if the file has several
    controllers: int = 1

    @property
    def d(self):
        return len(self.names)


# ---------------------------------------------------------------------------- estimators

def from_module(result, names, mean, variance):
    """A Sobol from vsrobust.sensitivity's dict (the library's estimators and bootstrap)."""
    by_name = {x["parameter"]: x for x in result["indices"]}
    rows = [by_name[n] for n in names]

    def col(key, i=None):
        return np.array([r[key] if i is None else r[key][i] for r in rows], dtype=float)

    return Sobol(result["output"], list(names), int(result["base_points"]), variance, mean,
                 col("first"), col("first_95", 0), col("first_95", 1),
                 col("total"), col("total_95", 0), col("total_95", 1))


# ------------------------------------------------------------------------------ reading

def sampled_parameters(trials):
    """The d sampled parameter names of a saltelli sweep; InputError for any other file."""
    config = trials.config()
    sampler = config.get("sampler") if isinstance(config, dict) else None
    if sampler != "saltelli":
        raise vsresults.InputError(
            f"{trials.path}: not a saltelli sweep (config \"sampler\" is "
            f"{json.dumps(sampler) if sampler is not None else 'not given'}); Sobol indices "
            "need \"sampler\": \"saltelli\"")
    names = trials.sampled_parameters()
    if names is None:
        raise vsresults.InputError(
            f"{trials.path}: no root attribute sampled_parameters (written by vsrobust run "
            "for a saltelli sweep); cannot tell d")
    if not isinstance(names, list) or not names:
        raise vsresults.InputError(
            f"{trials.path}: sampled_parameters is not a non-empty JSON list: {names!r}")
    return [str(name) for name in names]


def is_saltelli(trials):
    """True if the file is a saltelli sweep with its sampled_parameters attribute."""
    try:
        sampled_parameters(trials)
    except vsresults.InputError:
        return False
    return True


def output_values(trials, output, d):
    """f of the first controller's rows in Saltelli order, whole groups only.

    Non-finite values are replaced as CENSORING says (t_conv by the row's t_end, others 0).
    """
    if output not in OUTPUTS:
        raise vsresults.InputError(f"--output {output}: must be one of {', '.join(OUTPUTS)}")
    _, rows = trials.controllers()[0]  # rows of the first controller, in trial order
    values = trials.column(output).astype(float)[rows]
    bad = ~np.isfinite(values)
    if output == "t_conv":
        values[bad] = trials.column("t_end").astype(float)[rows][bad]
    else:
        values[bad] = 0.0
    if trials.has("trial"):
        # Trial k's place in the scheme is k itself: the rows must run 0, 1, 2, ...
        trial = trials.column("trial")[rows].astype(np.int64)
        if not np.array_equal(trial, np.arange(trial.size)):
            raise vsresults.InputError(
                f"{trials.path}: the first controller's rows are not trials 0, 1, 2, ... in "
                "order; cannot rebuild Saltelli's groups")
    groups = values.size // (d + 2)
    if groups < 2:
        raise vsresults.InputError(
            f"{trials.path}: fewer than 2 complete Saltelli groups of {d + 2} trials "
            f"({values.size} trials of the first controller)")
    return values[: groups * (d + 2)]


def sensitivity(trials, output="converged", bootstrap=BOOTSTRAP):
    """Sobol indices of an output of a saltelli sweep (vsrobust.sensitivity), with the mean
    and variance of f_A and f_B; InputError if it is not one."""
    names = sampled_parameters(trials)
    f = output_values(trials, output, len(names)).reshape(-1, len(names) + 2)[:, :2]
    s = from_module(vsresults.vsrobust.sensitivity(trials.path, output, bootstrap), names,
                    float(f.mean()), float(np.var(f, ddof=1)))
    controllers = trials.controllers()
    s.controller, s.controllers = controllers[0][0], len(controllers)
    return s


# ------------------------------------------------------------------------------- tables

def interval_text(value, lo, hi):
    """'0.191 [-0.026, 0.397]' (no interval if it is NaN)."""
    if np.isnan(lo):
        return f"{value:.3f}"
    return f"{value:.3f} [{lo:.3f}, {hi:.3f}]"


def summary_rows(s):
    """Headers and rows of a table of the indices (for report.py)."""
    headers = ["parameter", f"S_i [{CONFIDENCE}%]", f"ST_i [{CONFIDENCE}%]"]
    rows = [[name, interval_text(s.first[i], s.first_lo[i], s.first_hi[i]),
             interval_text(s.total[i], s.total_lo[i], s.total_hi[i])]
            for i, name in enumerate(s.names)]
    return headers, rows


def output_description(s, trials=None):
    """'t_conv [s] (never converged: censored at t_end)'."""
    label = trials.label(s.output) if trials is not None else s.output
    return label + (f" ({CENSORING[s.output]})" if CENSORING.get(s.output) else "")


# ------------------------------------------------------------------------------ figure

def draw_sensitivity(ax, s):
    """Grouped horizontal bars, S_i and ST_i per parameter, bootstrap intervals as errors."""
    y = np.arange(s.d)
    height = 0.38
    spans = [s.first, s.total, s.first_lo, s.total_lo, s.first_hi, s.total_hi]
    finite = np.concatenate([v[np.isfinite(v)] for v in spans])
    left = min(0.0, finite.min()) if finite.size else 0.0
    right = max(1.0, finite.max()) if finite.size else 1.0
    width = right - left
    ax.set_xlim(left - 0.03 * width, right + 0.1 * width)  # room for the value labels
    for offset, values, lo, hi, colour, label in (
            (-height / 2, s.first, s.first_lo, s.first_hi, FIRST_COLOUR,
             r"first order $S_i$"),
            (height / 2, s.total, s.total_lo, s.total_hi, TOTAL_COLOUR, r"total $ST_i$")):
        err = None
        if not np.isnan(lo).all():
            err = np.vstack([np.maximum(values - lo, 0), np.maximum(hi - values, 0)])
        bars = ax.barh(y + offset, values, height, color=colour, label=label,
                       xerr=err, error_kw={"ecolor": "0.2", "capsize": 3, "lw": 1})
        # The value at the end of its error bar (or bar), where it overlaps nothing.
        ends = np.maximum(values, hi) if err is not None else values
        for bar, value, end in zip(bars, values, ends):
            text = f"{value:.2f}".replace("-0.00", "0.00")
            ax.text(max(end, 0) + 0.012 * width, bar.get_y() + bar.get_height() / 2, text,
                    va="center", ha="left", fontsize="small", color=colour)
    ax.axvline(0, color="k", lw=0.8)
    ax.set_yticks(y, s.names)
    ax.invert_yaxis()  # sampler order, top down
    ax.set_xlabel(f"Sobol index (error bars: {CONFIDENCE}% bootstrap intervals)")
    ax.grid(axis="x", alpha=0.3)
    return ax.get_legend_handles_labels()


def legend_title(s):
    """The sums of the indices, and what they say."""
    return (rf"$\Sigma S_i$ = {s.first.sum():.2f}, $\Sigma ST_i$ = {s.total.sum():.2f} "
            r"(1 $-$ $\Sigma S_i$: share of the variance due to interactions)")


def save_sensitivity_figure(s, filename, trials=None):
    """Draw the bar chart of Sobol indices s and save it as filename."""
    height = 2.2 + 0.62 * s.d
    fig, ax = plt.subplots(figsize=(9, height))
    handles, labels = draw_sensitivity(ax, s)
    # Under the panel, where it hides no bar.
    fig.legend(handles, labels, loc="lower center", ncol=2, frameon=False,
               title=legend_title(s), title_fontsize="small")
    title = (f"Sobol indices of {output_description(s, trials)}\n"
             f"Saltelli: N = {s.groups} base points, d = {s.d} parameters "
             f"({s.groups * (s.d + 2)} trials); mean {s.mean:.3g}, variance {s.variance:.3g}")
    if s.controllers > 1:
        title += f"\nrows of {s.controller}, the first of {s.controllers} controllers"
    ax.set_title(title, fontsize="medium")
    if not s.variance > 0:
        ax.text(0.5, 0.5, f"{s.output} does not vary: all indices set to 0", ha="center",
                transform=ax.transAxes, color="tab:red")
    fig.tight_layout(rect=(0, 0.5 / height, 1, 1))  # 0.5 in for the legend
    fig.savefig(filename, dpi=DPI)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(
        description="First-order and total Sobol indices of a \"sampler\": \"saltelli\" "
                    "sweep, as a bar chart.")
    parser.add_argument("results", metavar="OUT.h5", help="results file with /trials")
    parser.add_argument("-o", "--output-file", dest="png", required=True,
                        metavar="FILE.png", help="image to write")
    parser.add_argument("--output", choices=OUTPUTS, default="converged",
                        help="the trial output to explain (default converged)")
    parser.add_argument("--bootstrap", type=int, default=BOOTSTRAP, metavar="N",
                        help=f"bootstrap resamples for the intervals (default {BOOTSTRAP}; "
                             "< 2: none)")
    args = parser.parse_args()

    with vsresults.committed_trials(args.results) as trials:
        s = sensitivity(trials, args.output, args.bootstrap)
        vsresults.write_figure(args.png, lambda: save_sensitivity_figure(s, args.png, trials))
    print(args.png)
    return 0


if __name__ == "__main__":
    vsresults.run_main(main)
