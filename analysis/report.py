"""Write an HTML report of a sweep: the summary tables of docs/summary.md and their figures.

    /usr/bin/python3 analysis/report.py OUT.h5 -o DIR

The file is read through the vsrobust module (its committed rows, vsrobust.read_trials; the
summary tables, vsrobust.summarize). DIR/index.html reads top
to bottom: the file's attributes; "at a glance" (the rate with its 95% Wilson interval, how
many trials the sufficient conditions cover and how many of those converged, for the
paper's gain condition (49) and beside it the sum condition on K_v1 + K_v2, cond_49_sum);
"Theorem 1 under (47) alone": the summary's (47) x outcome table over the trials in the
theorem's scope (converged / censored / failed); a loud warning listing every trial that
contradicts Theorem 1 (an in-scope trial of the quaternion law where (47) holds that diverged,
was lost, timed out without decaying or whose V_c grew: docs/theory.md). Both are taken from
vsrobust.summarize (tables theorem47 and theorem1, and the overall counts), not
computed here: the rule and the censoring exist once, in the library. Then the convergence
against the sampled parameters (root attribute `sampled_parameters`, log axes where the
`config` attribute says the sampling was log): a rate curve with Wilson bands for a 1-D
sweep (rate_curve.png), small multiples (rate_by_parameter.png) and region maps
(region_cond_49.png: the (49) and cond_49_sum regions overlaid, with the bounds;
region_cond_49_true.png: both with the true values) for more; the tables (overall rate,
status breakdown, conditions x outcome for (49) and the sum condition side by side,
margin quantiles for converged and failed trials; the Kaplan-Meier settling table, as
vsrobust.summarize computes it: timeouts still decaying right-censored); more
figures (status_breakdown.png, margins.png, settling.png: P(settled by t) per controller as a
step curve with its 95% band, t_conv.png); the first recorded trajectories in the image with its border
(pixels_trial_K.png); and the `config` attribute.

A sweep over several controllers (column `controller`) also gets a table of each
controller's rate and controllers.png (plot_controllers.py against init_angle_deg if it
varies, else against the first region-map column); every count is of trials, per law (the
overall and status tables, conditions x outcome, the margin quantiles, the region maps,
margins.png: one row of panels per law, t_conv.png: one histogram per law). Every count and
figure is over the trials that ran: a not_started trial is only listed in the status table. A
boundary sweep ("sampler": "boundary", finite edge_empirical) also gets a table of the
edges and boundary.png (plot_boundary.py). A Saltelli sweep ("sampler": "saltelli") also
gets a "Global sensitivity" section: first-order and total Sobol indices with bootstrap 95%
intervals of converged and of t_conv (censored at t_end), as tables and as
sensitivity_converged.png and sensitivity_t_conv.png (plot_sensitivity.py). Files without
these columns get none of these.
"""
import argparse
import html
import itertools
import json
import os
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
import numpy as np  # noqa: E402

import plot_boundary  # noqa: E402
import plot_controllers  # noqa: E402
import plot_paper_figures  # noqa: E402
import plot_region  # noqa: E402
import plot_sensitivity  # noqa: E402
import rate_curves  # noqa: E402
import vsresults  # noqa: E402

QUANTILES = (5, 25, 50, 75, 95)  # percent
# Sampled inputs that make a good region map, first choice (plus any column naming alpha).
REGION_PRIMARY = ("at11", "k_v1", "k_omega", "init_angle_deg")
# Used when fewer than two of the first choice vary.
REGION_SECONDARY = ("at22", "at12", "at13", "at23", "k_v2", "init_translation_m", "lambda0")
# Two inputs this correlated would draw a diagonal streak, not a region.
MAX_REGION_CORRELATION = 0.95
MAX_LISTED_CONTRADICTIONS = 200
# The rotation law Theorem 1 is about: only its failures contradict it.
THEOREM_CONTROLLER = "quaternion"
# Preferred x column of the per-controller figure (the near-180° experiment's input).
CONTROLLER_X = "init_angle_deg"
# Columns shown for each listed contradiction, when the file has them.
CONTRADICTION_COLUMNS = ("t_conv", "final_qv_norm", "final_e_norm", "decay_rate",
                         "max_V_increase")
# Outputs whose Sobol indices a Saltelli sweep's report shows.
SENSITIVITY_OUTPUTS = ("converged", "t_conv")
# Small multiples of the rate against each sampled parameter: at most this many panels.
MAX_PARAMETER_PANELS = 12
PANEL_COLUMNS = 3
# Recorded trajectories drawn in the image (pixel_error_2d of plot_paper_figures).
MAX_TRAJECTORY_FIGURES = 2
CONTROLLER_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown")
DPI = 120


# ---------------------------------------------------------------------------- formatting

def fmt(value, digits=4):
    """A number for a table cell ('–' for NaN or None, '∞' for infinity)."""
    if value is None:
        return "–"
    if not np.isfinite(value):
        return "–" if np.isnan(value) else ("∞" if value > 0 else "−∞")
    return f"{value:.{digits}g}"


def pct(value):
    """A fraction as a percentage for a table cell."""
    return "–" if not np.isfinite(value) else f"{100 * value:.1f}%"


# A cell that holds a number, a percentage, an interval or a dash: right aligned.
NUMERIC_CELL = re.compile(r"^[\s\[\]\(\),.%+\-−–∞≥≤0-9eE]*$")


def html_table(headers, rows):
    """An HTML table; cells are escaped text. Wrapped in a box that scrolls sideways by
    itself if the table is wider than the page, so the page never does."""
    rows = [[str(c) for c in row] for row in rows]
    numeric = [bool(rows) and all(NUMERIC_CELL.match(row[j]) for row in rows if j < len(row))
               for j in range(len(headers))]

    def cls(j):
        return " class='num'" if j < len(numeric) and numeric[j] else ""

    out = ["<div class='table-wrap'><table>"]
    out.append("<thead><tr>" + "".join(f"<th{cls(j)}>{html.escape(str(h))}</th>"
                                       for j, h in enumerate(headers)) + "</tr></thead><tbody>")
    for row in rows:
        out.append("<tr>" + "".join(f"<td{cls(j)}>{html.escape(c)}</td>" for j, c in enumerate(row))
                   + "</tr>")
    out.append("</tbody></table></div>")
    return "\n".join(out)


def rate_cells(successes, n):
    """[rate, Wilson 95% interval] as text."""
    lo, hi = vsresults.wilson_interval(successes, n)
    rate = successes / n if n else np.nan
    return [pct(rate), f"[{pct(lo)}, {pct(hi)}]" if n else "–"]


# ------------------------------------------------------------------------------- tables

def overall_counts(summary):
    """[(law, trials, converged, censored, failed)] from each controller's overall table of
    the summary (a censored trial timed out with V still decaying: slow, not failed). Every
    law runs the same trials: the counts are per law, never pooled."""
    out = []
    for name in summary.get("controller_names") or []:
        table = vsresults.summary_table(summary, "overall", name)
        if table and table["rows"]:
            row = table["rows"][0]
            out.append((name, row["trials"], row["converged"], row.get("censored") or 0,
                        row.get("failed", row["trials"] - row["converged"]) or 0))
    return out


def overall_section(trials, summary):
    counts = overall_counts(summary)
    several = len(counts) > 1
    rows = [([name] if several else []) + [n, k, c, f] + rate_cells(k, n)
            for name, n, k, c, f in counts]
    return "<h2>Overall</h2>\n" + html_table(
        (["controller"] if several else []) + ["trials", "converged", "censored", "failed",
                                               "rate", "95% Wilson interval"], rows) + (
        "<p class='note'>Censored: timed out with V still decaying (slow, not failed; column "
        "<code>censored</code>). The rate counts converged trials only."
        + (" Each law runs the same trials." if several else "") + "</p>")


def summary_row(summary, table, controller, **keys):
    """The row of a controller's summary table whose key cells are `keys` (None if none)."""
    tab = vsresults.summary_table(summary, table, controller)
    for row in (tab or {}).get("rows", []):
        if all(row.get(k) == v for k, v in keys.items()):
            return row
    return None


def converged_t_conv(summary, controller):
    """(n, median) of t_conv over a controller's converged trials: the summary's times table."""
    row = summary_row(summary, "times", controller, outcome="converged", quantity="t_conv")
    return (int(row["n"]), row["q50"]) if row else (0, None)


def controllers_section(summary):
    """The overall rate table, one row per controller (the summary's overall and times
    tables)."""
    rows = []
    for name, n, k, _, _ in overall_counts(summary):
        _, median = converged_t_conv(summary, name)
        rows.append([name, n, k, n - k] + rate_cells(k, n)
                    + [fmt(median) if median is not None else "–"])
    note = (f"<p class='note'>{len(rows)} controllers on the same sampled trials "
            "(one row per trial and controller); every table and figure of this page counts "
            "the trials of each law apart.</p>")
    return "<h2>Controllers</h2>\n" + html_table(
        ["controller", "trials", "converged", "not converged", "rate", "95% Wilson interval",
         "median t_conv [s]"], rows) + note


# The path metrics of docs/path-metrics.md (results format vsrobust-trials/3).
PATH_COLUMNS = ("feature_excursion_px", "retreat_m", "line_excursion_m", "path_ratio",
                "rotation_travelled_deg", "rotation_ratio", "peak_v", "peak_omega")


def path_section(trials, controllers):
    """Per controller: convergence and the median / 95% / max of each path metric, and how
    many trials lost a target point from the image (absent for files before the columns)."""
    if not all(trials.has(c) for c in PATH_COLUMNS + ("fov_exit",)):
        return ""
    converged = trials.flag("converged")
    exits = trials.flag("fov_exit")
    headers = ["controller", "trials", "converged", "target left image"]
    for c in PATH_COLUMNS:
        unit = trials.units(c)
        label = f"{c} [{unit}]" if unit and unit != "1" else c
        headers.append(f"{label} median / 95% / max")
    rows = []
    for name, mask in controllers:
        row = [name, int(mask.sum()), int((mask & converged).sum()), int((mask & exits).sum())]
        for c in PATH_COLUMNS:
            v = trials.column(c).astype(float)[mask]
            v = v[np.isfinite(v)]
            row.append(" / ".join(fmt(x) for x in (np.median(v), np.quantile(v, 0.95), v.max()))
                       if v.size else "–")
        rows.append(row)
    note = ("<p class='note'>How the loop converged (docs/path-metrics.md): the largest distance "
            "of a target point from the image centre, the retreat of the target centre's depth "
            "beyond the start and goal depths, the camera's largest distance from the straight "
            "start–goal line, path length / straight-line distance, rotation travelled and its "
            "ratio to the initial angle, and the peak commanded twist.</p>")
    return "<h2>Path metrics</h2>\n" + html_table(headers, rows) + note


def boundary_section(trials):
    """The boundary-search table (edges per controller)."""
    headers, rows = plot_boundary.summary_rows(trials)
    note = ("<p class='note'>Per direction: the empirical edge is the largest error size s "
            "at which the loop is not unstable (it converged, or still decayed at t_max), the "
            "guaranteed edges the largest at which (47)–(49) "
            "hold (with the bounds, or the true z1*, ‖m1*‖) and at which the sharper condition "
            "on K_v1 + K_v2 holds (true values); Theorem 1 says empirical ≥ "
            "guaranteed (for the quaternion law). A censored direction was not unstable up to "
            "the search limit: its empirical edge, and so the medians marked ≥, are lower "
            "bounds.</p>")
    # Only the quaternion law's directions can contradict Theorem 1.
    below = sum(row[-1] for row in rows if row[0] == THEOREM_CONTROLLER)
    loud = (f"<div class='loud'><b>⚠ {below} direction(s) of the {THEOREM_CONTROLLER} law "
            "with an empirical edge below a guaranteed edge (true values, either condition) by more than the "
            "bisection tolerance: each contradicts Theorem 1 or is a bug. They are ringed in "
            "red in boundary.png.</b></div>\n" if below else "")
    return "<h2>Boundary search</h2>\n" + loud + html_table(headers, rows) + note


def sensitivity_section(trials, target):
    """Sobol indices of SENSITIVITY_OUTPUTS: a table and a bar chart (written via target)
    for each."""
    out = ["<h2>Global sensitivity</h2>"]
    first = None
    for output in SENSITIVITY_OUTPUTS:
        try:
            s = plot_sensitivity.sensitivity(trials, output)
        except vsresults.InputError as err:
            out.append(f"<p class='partial'>No Sobol indices of {html.escape(output)}: "
                       f"{html.escape(str(err))}</p>")
            continue
        first = first or s
        name = f"sensitivity_{output}.png"
        plot_sensitivity.save_sensitivity_figure(s, target(name), trials)
        headers, rows = plot_sensitivity.summary_rows(s)
        flat = (" <b>It does not vary: all indices are set to 0.</b>"
                if not s.variance > 0 else "")
        out += [f"<h3>{html.escape(plot_sensitivity.output_description(s, trials))}</h3>",
                f"<p class='note'>mean {fmt(s.mean)}, variance V = {fmt(s.variance)}; "
                f"ΣS_i = {s.first.sum():.3f}, ΣST_i = {s.total.sum():.3f}.{flat}</p>",
                html_table(headers, rows), img(name, f"Sobol indices of {output}")]
    if first is not None:
        controller = (f" Only the rows of {html.escape(first.controller)}, the first of "
                      f"{first.controllers} controllers, are used."
                      if first.controllers > 1 else "")
        out.insert(1, (
            f"<p class='note'>Saltelli's scheme over the d = {first.d} sampled parameters, "
            f"N = {first.groups} base points (whole groups of d + 2 = {first.d + 2} trials: "
            "A, B, and A with coordinate i taken from B)." + controller + " First order "
            "S_i = mean(f_B (f_ABi − f_A)) / V (the share of the variance due to the "
            "parameter alone), total ST_i = mean((f_A − f_ABi)²) / (2V) (alone and in "
            "interactions), V the variance of f_A and f_B; 95% intervals are bootstrap "
            f"percentiles over {plot_sensitivity.BOOTSTRAP} resamples of the groups. "
            "ST_i near 0: the output does not depend on the parameter. Negative S_i and "
            "ΣS_i > 1 are estimation noise.</p>"))
    return "\n".join(out)


def status_counts(summary):
    """(names, {law: [count of each name]}): the summary's status table of each control law
    (each law runs every trial): every status in code order, not_started last (not run, so in
    no share)."""
    per_law = {}
    names = []
    for law in summary.get("controller_names") or []:
        table = vsresults.summary_table(summary, "status", law)
        names = [row["status"] for row in table["rows"]]
        per_law[law] = [int(row["trials"]) for row in table["rows"]]
    return names, per_law


def status_section(counts):
    names, per_law = counts
    laws = list(per_law)
    rows = []
    ran = {law: sum(c for name, c in zip(names, per_law[law]) if name != vsresults.NOT_STARTED)
           for law in laws}
    for i, name in enumerate(names):
        row = [name]
        for law in laws:
            n = ran[law]
            share = "–" if name == vsresults.NOT_STARTED else pct(per_law[law][i] / n if n
                                                                   else np.nan)
            row += [per_law[law][i], share]
        rows.append(row)
    headers = ["status"] + [h for law in laws for h in (
        (f"{law}: trials", "share") if len(laws) > 1 else ("trials", "share"))]
    return "<h2>Status breakdown</h2>\n" + html_table(headers, rows) + (
        "<p class='note'>Shares are of the trials that ran; a not_started trial (its start "
        "could not be drawn or posed as the experiment asks) is in no other count or figure of "
        "this page.</p>")


# The condition columns, each with its short name in labels: the paper's (49), the gain
# condition of the weight 2, and the sum condition on K_v1 + K_v2, of the weight 1
# (docs/theory.md), with the bounds and with the true z1*, |m1*|.
CONDITION_NAMES = {"cond_49": "(49)", "cond_49_true": "(49)",
                   "cond_49_sum": "Kv1 + Kv2 > kv_sum_bound",
                   "cond_49_sum_true": "Kv1 + Kv2 > kv_sum_bound_true"}


def condition_rows(trials, cond):
    """The three condition classes of a conditions x outcome table (docs/summary.md):
    [(label, mask)]."""
    c47, c49 = trials.flag("cond_47"), trials.flag(cond)
    what = CONDITION_NAMES.get(cond, "(49)")
    return [(f"(47) and {what} hold" if what != "(49)" else "(47)–(49) hold", c47 & c49),
            (f"(47) holds, {what} not", c47 & ~c49),
            ("(47) fails", ~c47)]


def conditions_section(trials, cond, title):
    """Conditions x outcome, per control law (each law runs every trial)."""
    converged = trials.flag("converged")
    laws = trials.controllers()
    rows = []
    for law, rows_of_law in laws:
        for label, mask in condition_rows(trials, cond):
            mask = mask & rows_of_law
            n, k = int(mask.sum()), int((mask & converged).sum())
            rows.append(([law] if len(laws) > 1 else []) + [label, k, n - k, n]
                        + rate_cells(k, n))
    return f"<div><h3>{html.escape(title)}</h3>\n" + html_table(
        (["controller"] if len(laws) > 1 else [])
        + ["conditions", "converged", "not converged", "trials", "rate", "95% Wilson"],
        rows) + "</div>"


def conditions_pair(trials, paper, sharper, paper_title, sharper_title):
    """The paper's (49) and the sharper condition's conditions x outcome, side by side (the
    sharper one only if the file has its column)."""
    parts = [conditions_section(trials, paper, paper_title)]
    if trials.has(sharper):
        parts.append(conditions_section(trials, sharper, sharper_title))
    return "<div class='side'>" + "".join(parts) + "</div>"


def margins(trials):
    """{label: values} of the margins of (49) and (47) per row (vsrobust.margins: the summary's
    own series)."""
    return vsresults.vsrobust.margins(trials.path)


def margins_section(summary):
    """The summary's margins table of each control law (quantiles by outcome)."""
    laws = summary.get("controller_names") or []
    rows = []
    for law in laws:
        table = vsresults.summary_table(summary, "margins", law)
        for r in (table or {}).get("rows", []):
            rows.append(([law] if len(laws) > 1 else []) + [r["margin"], r["outcome"], r["n"]]
                        + [fmt(r[f"q{p:02d}"]) for p in QUANTILES])
    note = ("<p class='note'>Bounds are infinite (margin 0) or undefined where (47) fails; "
            "n counts the trials whose margin is finite and enters the quantiles"
            + (", per law (each law runs every trial)" if len(laws) > 1 else "")
            + " (<code>vsrobust summarize</code>, table margins).</p>")
    return "<h2>Margin quantiles</h2>\n" + html_table(
        (["controller"] if len(laws) > 1 else []) + ["margin", "outcome", "n"]
        + [f"{p}%" for p in QUANTILES], rows) + note


def theorem_controller(summary):
    """The controller whose summary section judges Theorem 1: the quaternion law, else the
    first (whose rows are then all out of the theorem's scope)."""
    names = summary.get("controller_names") or []
    return THEOREM_CONTROLLER if THEOREM_CONTROLLER in names else (names[0] if names else None)


def summary_rows_html(table, columns, notes=True):
    """A summary table's rows (summary_of) as HTML, the given columns in order."""
    def cell(v):
        if isinstance(v, list):
            return f"[{pct(v[0])}, {pct(v[1])}]" if len(v) == 2 else " ".join(map(str, v))
        if isinstance(v, float):
            return pct(v)
        return "–" if v is None else v
    headers = [c["header"] or c["name"] for c in table["columns"] if c["name"] in columns]
    rows = [[cell(r.get(c)) for c in columns] for r in table["rows"]]
    text = "".join(f"<p class='note'>{html.escape(n)}</p>" for n in table.get("notes", []))
    return html_table(headers, rows) + (text if notes else "")


def theorem47_section(summary):
    """The summary's table "(47) x outcome" over the trials in Theorem 1's scope."""
    name = theorem_controller(summary)
    table = vsresults.summary_table(summary, "theorem47", name)
    if table is None:
        return ""
    several = len(summary.get("controller_names") or []) > 1
    return (f"<h2>{html.escape(table['title'])}</h2>\n"
            + (f"<p class='note'>Rows of the {html.escape(name)} controller.</p>" if several else "")
            + summary_rows_html(table, ["condition", "trials", "converged", "censored", "failed",
                                        "rate", "wilson_95"], notes=False)
            + "<p class='note'>Censored: timed out with V still decaying (slow, not failed). "
            "The glance above states what the table says.</p>")


def contradiction_section(trials, summary, margin_values):
    """The loud warning: the trials the summary lists as contradicting Theorem 1 (table
    theorem1, row contradictions_cond_47: in its scope, (47) holds, and failed, timed out
    without decaying, or V_c grew), with their columns; '' if there are none."""
    name = theorem_controller(summary)
    table = vsresults.summary_table(summary, "theorem1", name)
    if table is None:
        return ""
    by_check = {r["check"]: r for r in table["rows"]}
    listed_trials = by_check.get("contradictions_cond_47", {}).get("trials") or []
    if not listed_trials:
        return ""
    mask = np.zeros(trials.n, dtype=bool)
    for cname, m in trials.controllers():
        if cname == name:
            mask |= m
    trial_ids = trials.column("trial") if trials.has("trial") else np.arange(trials.n)
    wanted = set(int(k) for k in listed_trials)
    listed = [i for i in np.flatnonzero(mask) if int(trial_ids[i]) in wanted]
    conds = [c for c in ("cond_49", "cond_49_true", "cond_49_sum", "cond_49_sum_true")
             if trials.has(c)]
    extra = [c for c in CONTRADICTION_COLUMNS if trials.has(c)]
    rows = []
    for i in listed[:MAX_LISTED_CONTRADICTIONS]:
        rows.append([int(trial_ids[i]), str(trials.column("status")[i])]
                    + ["yes" if trials.flag(c)[i] else "no" for c in conds]
                    + [fmt(float(trials.column(c)[i])) for c in extra]
                    + [fmt(float(v[i])) for v in margin_values.values()])
    more = len(listed_trials) - len(rows)
    counts = ", ".join(f"{r['count']} where {r['check'][len('contradictions_'):]} holds too"
                       for c, r in by_check.items()
                       if c.startswith("contradictions_") and c != "contradictions_cond_47")
    return ("<div class='loud'><h2>⚠ WARNING: TRIALS THAT CONTRADICT THEOREM 1</h2>\n"
            f"<p><b>{len(listed_trials)} trial(s) in Theorem 1's scope where (47) holds did not "
            "converge (diverged, lost, failed numerically or timed out without V decaying) or "
            f"had V_c grow beyond O(dt²)" + (f" ({counts})" if counts else "") + ".</b></p>\n"
            + (f"<p>Only rows of the {html.escape(name)} controller are counted: Theorem 1 "
               "says nothing of the others.</p>\n" if len(trials.controllers()) > 1 else "")
            + "<p>Theorem 1 holds under (47) alone (docs/theory.md): each contradicts it or is "
            "a bug. The list is the summary's (<code>vsrobust summarize</code>, table "
            "theorem1).</p>\n"
            + html_table(["trial", "status"] + conds + extra + list(margin_values), rows)
            + (f"<p>… and {more} more.</p>" if more > 0 else "") + "</div>")


# ------------------------------------------------------------------------------ figures

def spread(values):
    """Relative spread of a column: std of ln(values) if positive, else std / mean |v|.

    None if the column does not vary (fewer than two distinct finite values).
    """
    values = values[np.isfinite(values)]
    if np.unique(values).size < 2:
        return None
    if values.min() > 0:
        return float(np.std(np.log(values)))
    scale = float(np.mean(np.abs(values)))
    return float(np.std(values)) / scale if scale > 0 else None


def region_columns(trials):
    """The two varying, not near-collinear inputs with the largest spread (or None).

    The pair is returned in candidate order (at11 before k_v1 ...), so axes are stable.
    """
    primary = list(REGION_PRIMARY) + [c for c in trials.columns() if "alpha" in c.lower()]
    order = primary + list(REGION_SECONDARY)
    ranked = []
    for group in (primary, REGION_SECONDARY):
        scored = [(spread(trials.column(c).astype(float)), c) for c in group if trials.has(c)]
        ranked += [c for s, c in sorted((s, c) for s, c in scored if s is not None)[::-1]]

    def transformed(name):
        v = trials.column(name).astype(float)
        return np.log(v) if np.nanmin(v) > 0 else v

    for first, second in itertools.combinations(ranked, 2):
        a, b = transformed(first), transformed(second)
        ok = np.isfinite(a) & np.isfinite(b)
        if abs(np.corrcoef(a[ok], b[ok])[0, 1]) < MAX_REGION_CORRELATION:
            return tuple(sorted((first, second), key=order.index))
    return None


def controller_x_column(trials, region_pair):
    """x column of the per-controller figure: init_angle_deg if it varies, else the first
    column of the region map, else the varying sampled input with the largest spread."""
    if trials.has(CONTROLLER_X) and spread(trials.column(CONTROLLER_X).astype(float)):
        return CONTROLLER_X
    if region_pair:
        return region_pair[0]
    scored = [(spread(trials.column(c).astype(float)), c)
              for c in list(REGION_PRIMARY) + list(REGION_SECONDARY) if trials.has(c)]
    scored = [(sc, c) for sc, c in scored if sc is not None]
    return max(scored)[1] if scored else None


def status_figure(counts, filename):
    """Trials per status, one bar per control law (each law runs every trial)."""
    names, per_law = counts
    fig, ax = plt.subplots(figsize=(7, 4))
    x = np.arange(len(names))
    width = 0.8 / len(per_law)
    for j, (law, values) in enumerate(per_law.items()):
        colour = (CONTROLLER_COLOURS[j % len(CONTROLLER_COLOURS)] if len(per_law) > 1
                  else ["tab:green" if name == "converged" else "tab:red" for name in names])
        bars = ax.bar(x + (j - (len(per_law) - 1) / 2) * width, values, width=width,
                      color=colour, label=law)
        ax.bar_label(bars, labels=[str(v) for v in values], padding=2, fontsize="small")
    ax.set_xticks(x, names)
    ax.tick_params(axis="x", labelrotation=20)
    ax.set_ylabel("trials")
    n = sum(c for name, c in zip(names, next(iter(per_law.values())))
            if name != vsresults.NOT_STARTED)
    ax.set_title(f"Status of {n} trials" + (f", per law ({len(per_law)} laws)"
                                            if len(per_law) > 1 else ""))
    if len(per_law) > 1:
        ax.legend(fontsize="small")
    ax.margins(y=0.12)
    fig.tight_layout()
    fig.savefig(filename, dpi=DPI)
    plt.close(fig)


def margins_figure(trials, margin_values, filename):
    """Histograms of each margin, converged and failed trials overlaid: one row of panels per
    control law (each law runs every trial)."""
    laws = trials.controllers()
    fig, axes = plt.subplots(len(laws), len(margin_values), squeeze=False,
                             figsize=(3.3 * len(margin_values), 4 * len(laws)))
    for row, (law, rows) in zip(axes, laws):
        draw_margins(row, trials, margin_values, law if len(laws) > 1 else None, rows)
    fig.suptitle("Margins of the sufficient conditions (47), (49)"
                 + (", per law" if len(laws) > 1 else ""))
    fig.tight_layout()
    fig.savefig(filename, dpi=DPI)
    plt.close(fig)


def draw_margins(axes, trials, margin_values, law, rows):
    """One law's row of margin histograms (its trials: the mask rows)."""
    converged = trials.flag("converged") & rows
    failed = ~trials.flag("converged") & rows
    for ax, (label, values) in zip(axes, margin_values.items()):
        finite = np.isfinite(values) & rows
        ratio = label != "lambda0"
        usable = finite & (values > 0) if ratio else finite
        if not usable.any():
            ax.text(0.5, 0.5, "no finite values", ha="center", transform=ax.transAxes)
        else:
            v = values[usable]
            edges = np.logspace(np.log10(v.min()), np.log10(v.max()), 41) \
                if ratio and v.max() > v.min() else 40
            for group, mask, colour in (("converged", converged, "tab:green"),
                                        ("failed", failed, "tab:red")):
                ax.hist(values[usable & mask], bins=edges, alpha=0.55, color=colour,
                        label=f"{group} ({int((usable & mask).sum())})")
            if ratio:
                ax.set_xscale("log")
                hidden = int((rows & ~usable).sum())
                if hidden:
                    ax.set_title(f"{hidden} trials with no finite positive margin "
                                 "not shown", fontsize="small")
            ax.axvline(1.0 if ratio else 0.0, color="k", ls="--", lw=1,
                       label="bound" if ratio else "(47): λ0 > 0")
            ax.legend(fontsize="small")
        ax.set_xlabel(label)
        ax.set_ylabel("trials" if law is None else f"trials of the {law} law")


def draw_t_conv(ax, trials, summary):
    """Histograms of t_conv of each law's converged trials, overlaid on common bins; the
    counts and medians in the legend are the summary's (table times). Returns {law: the
    t_conv values drawn}, empty if none converged."""
    t_conv = trials.column("t_conv").astype(float)
    converged = trials.flag("converged") & np.isfinite(t_conv)
    drawn = {}
    if not converged.any():
        return drawn
    edges = np.histogram_bin_edges(t_conv[converged], bins=40)
    laws = trials.controllers()
    several = len(laws) > 1
    for j, (law, rows) in enumerate(laws):
        n, median = converged_t_conv(summary, law)
        trials_of_law = next((t for name, t, *_ in overall_counts(summary) if name == law), None)
        label = ((f"{law}: " if several else "") + f"{n} of {trials_of_law} trials, median "
                 + (f"{median:.3g} s" if median is not None else "–"))
        drawn[law] = t_conv[converged & rows]
        ax.hist(drawn[law], bins=edges, label=label,
                color=CONTROLLER_COLOURS[j % len(CONTROLLER_COLOURS)],
                alpha=0.5 if several else 1.0, histtype="stepfilled")
    ax.set_xlabel("t_conv [s]")
    ax.set_ylabel("trials per law" if several else "trials")
    ax.set_title("Convergence time of the converged trials" + (", per law" if several else ""))
    ax.legend(fontsize="small")
    return drawn


def t_conv_figure(trials, summary, filename):
    """t_conv.png (draw_t_conv); False, and nothing written, if no trial converged."""
    fig, ax = plt.subplots(figsize=(7, 4))
    drawn = bool(draw_t_conv(ax, trials, summary))
    if drawn:
        fig.tight_layout()
        fig.savefig(filename, dpi=DPI)
    plt.close(fig)
    return drawn


def settling_tables(summary):
    """[(controller, settling table, settling_curve table)] of a `vsrobust summarize` JSON."""
    out = []
    for name in summary.get("controller_names", []):
        tables = summary["controllers"][name]
        if "settling" in tables and "settling_curve" in tables:
            out.append((name, tables["settling"], tables["settling_curve"]))
    return out


def settling_figure(settling, filename):
    """The Kaplan-Meier estimate of P(settled by t) of each controller as a step curve with
    its 95% band, as `vsrobust summarize` computes them (table settling_curve)."""
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for i, (name, table, curve) in enumerate(settling):
        colour = CONTROLLER_COLOURS[i % len(CONTROLLER_COLOURS)]
        row = table["rows"][0]
        steps = curve["rows"]
        end = row["t_last"] if row["t_last"] is not None else 0.0
        t = np.array([0.0] + [r["t"] for r in steps] + [max(end, steps[-1]["t"] if steps else 0)])
        p = np.array([0.0] + [r["p_settled"] for r in steps])
        lo = np.array([0.0] + [r["p_settled_95"][0] for r in steps])
        hi = np.array([0.0] + [r["p_settled_95"][1] for r in steps])
        p, lo, hi = (np.append(a, a[-1]) for a in (p, lo, hi))
        median = row["km_median"]
        label = (f"{name}: median {fmt(median) if median is not None else 'not reached'} s, "
                 f"{row['censored']} censored, {row['never_settled']} never settled")
        ax.step(t, p, where="post", color=colour, lw=1.6, label=label)
        ax.fill_between(t, lo, hi, step="post", color=colour, alpha=0.2, lw=0)
    ax.axhline(0.5, color="0.5", ls=":", lw=1)
    ax.axhline(0.9, color="0.5", ls=":", lw=1)
    ax.set_ylim(0, 1.02)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("P(settled by t)")
    ax.set_title("Settling time, Kaplan–Meier (timeouts still decaying right-censored)")
    ax.legend(fontsize="small", loc="lower right")
    ax.grid(alpha=0.25)
    fig.tight_layout()
    fig.savefig(filename, dpi=DPI)
    plt.close(fig)


def settling_section(settling):
    """The settling table of each controller (numbers as `vsrobust summarize` gives them)."""
    rows = []
    for name, table, _ in settling:
        r = table["rows"][0]
        interval = r["p_settled_last_95"]

        def time(x):
            return "not reached" if x is None else fmt(x)

        rows.append([name, r["trials"], r["settled"], r["censored"], r["never_settled"],
                     time(r["km_median"]), time(r["km_p90"]), fmt(r["t_last"]),
                     pct(r["p_settled_last"]),
                     f"[{pct(interval[0])}, {pct(interval[1])}]" if interval else "–"])
    note = ("<p class='note'>" + html.escape(settling[0][1]["notes"][0]) + "</p>"
            if settling and settling[0][1]["notes"] else "")
    return "<h2>Settling time (Kaplan–Meier)</h2>\n" + html_table(
        ["controller", "trials", "settled", "censored", "never settled", "median [s]",
         "p90 [s]", "last time [s]", "P(settled by last time)", "95% interval"], rows) + note


def img(name, alt, caption=""):
    """A figure: the image (scaled to the page width) and an optional caption."""
    cap = f"<figcaption>{html.escape(caption)}</figcaption>" if caption else ""
    return (f"<figure><img src='{html.escape(name)}' alt='{html.escape(alt)}'>{cap}"
            "</figure>")


# ---------------------------------------------------------- the sampled parameters

def _controller_masks(trials):
    """[(name, mask, colour)] of the controllers."""
    return [(name, mask, CONTROLLER_COLOURS[i % len(CONTROLLER_COLOURS)])
            for i, (name, mask) in enumerate(trials.controllers())]


def rate_curve_figure(trials, x, filename):
    """The rate against one sampled parameter with 95% Wilson bands (one curve per
    controller), the share of trials where (47)-(49) hold (dashed), trials per bin below."""
    values = trials.column(x).astype(float)
    log = rate_curves.log_axis(trials, x, values)
    edges = rate_curves.edges_for(values, log)
    converged = trials.flag("converged")
    fig, (ax, count_ax) = plt.subplots(2, 1, figsize=(9, 5.6), sharex=True,
                                       gridspec_kw={"height_ratios": (3.2, 1)})
    for name, mask, colour in _controller_masks(trials):
        c = rate_curves.curve(values[mask], converged[mask], edges)
        several = len(trials.controllers()) > 1
        rate_curves.draw_curve(ax, c, f"{name}: converged (95% Wilson band)" if several
                               else "converged (95% Wilson band)", colour)
        if name == THEOREM_CONTROLLER or not several:
            for cond, style, colour in (("cond_49", "--", "0.25"), ("cond_49_true", ":", "0.25"),
                                        ("cond_49_sum", "--", "tab:red"),
                                        ("cond_49_sum_true", ":", "tab:red")):
                if trials.has(cond):
                    g = rate_curves.curve(values[mask], trials.flag(cond)[mask], edges)
                    what = ("(49), weight 2, holds" if CONDITION_NAMES[cond] == "(49)"
                            else "sum condition, weight 1, holds")
                    ax.plot(g["x"], g["rate"], style, color=colour, lw=1.3,
                            label=f"{what} ({cond})")
            rate_curves.draw_counts(count_ax, c)
    rate_curves.style_rate_axis(ax, "", log)
    ax.set_xlabel("")
    ax.legend(fontsize="small", loc="best")
    dist = rate_curves.distribution_text(trials, x)
    ax.set_title(f"Convergence against {x}" + (f" (sampled {dist})" if dist else "")
                 + f"; {rate_curves.min_count_note(c)}", fontsize="medium")
    count_ax.set_ylabel("trials per law" if len(trials.controllers()) > 1 else "trials")
    count_ax.set_xlabel(trials.label(x))
    count_ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(filename, dpi=DPI)
    plt.close(fig)


def parameter_panels_figure(trials, params, filename):
    """Small multiples: the rate against each sampled parameter (marginal over the others),
    with 95% Wilson bands, log axes where the sampling was log."""
    params = params[:MAX_PARAMETER_PANELS]
    cols = min(PANEL_COLUMNS, len(params))
    rows = (len(params) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.1 * rows), squeeze=False)
    converged = trials.flag("converged")
    for ax, x in zip(axes.flat, params):
        values = trials.column(x).astype(float)
        log = rate_curves.log_axis(trials, x, values)
        edges = rate_curves.edges_for(values, log, bins=10)
        for name, mask, colour in _controller_masks(trials):
            rate_curves.draw_curve(ax, rate_curves.curve(values[mask], converged[mask], edges),
                                   name, colour)
        rate_curves.style_rate_axis(ax, trials.label(x), log)
        dist = rate_curves.distribution_text(trials, x)
        if dist:
            ax.set_title(dist, fontsize="small")
    for ax in list(axes.flat)[len(params):]:
        ax.set_visible(False)
    if len(trials.controllers()) > 1:
        axes.flat[0].legend(fontsize="x-small")
    fig.suptitle("Convergence rate against each sampled parameter (95% Wilson bands)")
    fig.tight_layout()
    fig.savefig(filename, dpi=DPI)
    plt.close(fig)


def dependence(trials, x):
    """How strongly the rate depends on a parameter: the chi-square statistic of the rate's
    homogeneity over its bins, per degree of freedom (0 when every trial converged, or none)."""
    values = trials.column(x).astype(float)
    c = rate_curves.curve(values, trials.flag("converged"),
                          rate_curves.edges_for(values, rate_curves.log_axis(trials, x, values), bins=10))
    n, k = c["n"].sum(), c["k"].sum()
    p = k / n if n else 0.0
    if len(c["n"]) < 2 or p <= 0 or p >= 1:
        return 0.0
    return float(np.sum(c["n"] * (c["rate"] - p) ** 2) / (p * (1 - p)) / (len(c["n"]) - 1))


def sampled_pair(trials, params):
    """Two of the sampled parameters for a region map: the pair itself if there are two,
    else the two on which the rate depends most (ties: sampler order) that are not
    near-collinear, in sampler order."""
    if len(params) == 2:
        return tuple(params)
    ranked = [c for _, _, c in sorted((-dependence(trials, c), i, c) for i, c in enumerate(params))]
    for first, second in itertools.combinations(ranked, 2):
        a, b = trials.column(first).astype(float), trials.column(second).astype(float)
        ok = np.isfinite(a) & np.isfinite(b)
        if ok.sum() > 2 and abs(np.corrcoef(a[ok], b[ok])[0, 1]) < MAX_REGION_CORRELATION:
            return tuple(sorted((first, second), key=params.index))
    return None


def parameters_section(trials, target):
    """The figures over what the sweep sampled: a rate curve for one parameter, region maps
    (and small multiples) for two or more. Returns (html, region pair or None)."""
    params = rate_curves.sampled_parameters(trials)
    out = ["<h2>Convergence against the sampled parameters</h2>"]
    if params is None:  # an older file: guess the axes as before
        pair = region_columns(trials)
        out.append("<p class='note'>The file does not say which parameters were sampled "
                   "(no <code>sampled_parameters</code> attribute): the region map uses the "
                   "two most spread inputs.</p>")
        logs = (None, None)
    elif not params:
        out.append("<p>No sampled parameter varies: every trial has the same inputs.</p>")
        return "\n".join(out), None
    else:
        out.append("<p class='note'>Sampled: " + ", ".join(
            f"<code>{html.escape(p)}</code> ({html.escape(rate_curves.distribution_text(trials, p) or '?')})"
            for p in params) + ".</p>")
        if len(params) == 1:
            x = params[0]
            rate_curve_figure(trials, x, target("rate_curve.png"))
            out.append(img("rate_curve.png", f"convergence rate against {x}",
                           f"The empirical convergence rate against {x} with its 95% Wilson "
                           "band, and the share of trials where the sufficient conditions "
                           "hold (grey: the paper's (47)–(49); red: the sharper condition "
                           "on K_v1 + K_v2; dashed: with the bounds; dotted: with the true "
                           "z1*, ‖m1*‖). Below: trials per bin."))
            return "\n".join(out), None
        pair = sampled_pair(trials, params)
        logs = tuple(rate_curves.log_axis(trials, c, trials.column(c).astype(float))
                     for c in pair) if pair else (None, None)
        parameter_panels_figure(trials, params, target("rate_by_parameter.png"))
        out.append(img("rate_by_parameter.png", "convergence rate against each parameter",
                       "The rate against each sampled parameter, averaged over the others, "
                       "with 95% Wilson bands."))
    if pair:
        laws = [name for name, _ in trials.controllers()]
        for law in laws:
            for cond, what in (("cond_49", "with the bounds"),
                               ("cond_49_true", "with the true values")):
                suffix = "" if law == laws[0] else f"_{law}"
                name = f"region_{cond}{suffix}.png"
                sharper = cond.replace("cond_49", "cond_49_sum")
                plot_region.save_region_map(trials, *pair, target(name), cond=(cond, sharper),
                                            logx=logs[0], logy=logs[1], controller=law)
                of = f", the {law} law" if len(laws) > 1 else ""
                out.append(f"<h3>Convergence region over {html.escape(pair[0])} and "
                           f"{html.escape(pair[1])}{html.escape(of)} ({cond} and {sharper}, "
                           f"{what})</h3>\n"
                           + img(name, f"region map {cond}{suffix}",
                                 f"Cell colour: the converged fraction of the cell's trials "
                                 f"(about {plot_region.CELL_TRIALS} per cell: cells follow the "
                                 f"sample's density); hatched red: where the "
                                 f"paper's gain condition (weight 2), (47)–(49), holds ({cond}); "
                                 f"hatched white: where the sum condition (weight 1) on "
                                 f"K_v1 + K_v2 holds ({sharper}); both fix the weight of the "
                                 "Lyapunov function, and Theorem 1 itself needs only (47) "
                                 "(docs/theory.md); blank: no trials."))
    else:
        out.append("<p>No region map: fewer than two sampled inputs vary independently.</p>")
    return "\n".join(out), pair


def trajectories_section(trials, target):
    """The recorded trajectories' pixel paths in the image, with its border (the first
    MAX_TRAJECTORY_FIGURES recorded trials of the experiment's first law)."""
    first = trials.controllers()[0][0]
    recorded = [k for k, law in trials.recorded() if law == first][:MAX_TRAJECTORY_FIGURES]
    if not recorded:
        return ""
    out = ["<h2>Recorded trajectories in the image</h2>"]
    for k in recorded:
        data = plot_paper_figures.trajectory_data(trials.result(k))
        name = f"pixels_trial_{k}.png"
        plot_paper_figures.pixel_2d_figure(data, target(name))
        out.append(img(name, f"pixel trajectories of trial {k}",
                       f"Trial {k}: the target points from 'o' to '*' in the image "
                       "(dashed: the image border)."))
    return "\n".join(out)


# --------------------------------------------------------------------------------- page

STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 0 auto;
       padding: 1.5em 2em; max-width: 72em; line-height: 1.45; color: #222; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
h2 { font-size: 1.3em; border-bottom: 1px solid #ddd; padding-bottom: 0.2em; margin-top: 1.8em; }
h3 { font-size: 1.05em; margin-top: 1.3em; }
.table-wrap { max-width: 100%; overflow-x: auto; margin: 0.5em 0 1em 0; }
table { border-collapse: collapse; font-size: 0.92em; font-variant-numeric: tabular-nums; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.7em; text-align: left; white-space: nowrap; }
th.num, td.num { text-align: right; }
th { background: #f0f0f0; position: sticky; top: 0; }
tbody tr:nth-child(even) { background: #fafafa; }
.glance { font-size: 1.05em; background: #f5f8ff; border-left: 4px solid #36c; padding: 0.6em 1em; }
.glance li { margin: 0.15em 0; }
.loud { border: 4px solid #c00; background: #fee; color: #900; padding: 0.5em 1em; }
.loud h2 { color: #c00; border: none; }
.note { color: #555; font-size: 90%; }
.side { display: flex; flex-wrap: wrap; gap: 0 2em; }
.partial { border: 2px solid #c80; background: #ffd; padding: 0.5em 1em; }
figure { margin: 1em 0; }
figure img { max-width: 100%; height: auto; display: block; }
figcaption { color: #555; font-size: 90%; max-width: 60em; }
pre { background: #f6f6f6; padding: 1em; overflow-x: auto; max-width: 100%; box-sizing: border-box; }
code { background: #f3f3f3; padding: 0 0.2em; }
details summary { cursor: pointer; font-weight: bold; }
"""


def header_section(trials):
    info = trials.info
    meta = [("format", f"vsrobust-trials/{info['format_version']}"), ("seed", info["seed"]),
            ("trials", info["trials"]), ("controllers", info["controllers"]),
            ("complete", "yes" if info["complete"] else "no"),
            ("rows used", f"{trials.n} of {trials.length_declared()}"
             + (f" ({trials.not_started} more did not start: status not_started)"
                if trials.not_started else ""))]
    out = [f"<h1>vsrobust report: {html.escape(os.path.basename(trials.path))}</h1>",
           html_table(["attribute", "value"], meta)]
    if trials.in_progress:
        out.append(f"<p class='partial'>In progress: {trials.n} of {trials.length_declared()} "
                   f"rows committed; a sweep (pid {trials.writer_pid}) is still writing this file, "
                   f"and these tables cover the rows committed so far.</p>")
    elif not info["complete"]:
        out.append(f"<p class='partial'>The sweep has not finished: these tables cover the "
                   f"{trials.n} rows committed so far.</p>")
    return "\n".join(out)


def config_section(trials):
    config = trials.config()
    if config is None:
        return "<h2>Configuration</h2>\n<p>The file has no <code>config</code> attribute.</p>"
    text = json.dumps(config, indent=2, ensure_ascii=False) if not isinstance(config, str) \
        else config
    return ("<h2>Configuration</h2>\n<details><summary>The experiment as run (the "
            f"<code>config</code> attribute)</summary>\n<pre>{html.escape(text)}</pre></details>")


def glance_section(trials, summary):
    """What a reader wants first: how many trials, how many converged or were censored, what
    Theorem 1 (under (47) alone) covers, whether anything contradicts it."""
    counts = overall_counts(summary)
    several = len(counts) > 1
    items = []
    for name, n, k, c, f in counts:
        lo, hi = vsresults.wilson_interval(k, n)
        items.append((f"{html.escape(name)}: " if several else "")
                     + f"<b>{k} of {n}</b> trials converged: <b>{pct(k / n if n else np.nan)}</b> "
                     f"(95% Wilson {pct(lo)} – {pct(hi)}); {c} censored (timed out with V still "
                     f"decaying), {f} failed.")
    t47 = vsresults.summary_table(summary, "theorem47", theorem_controller(summary))
    if t47 is not None:
        items += [html.escape(note) for note in t47.get("notes", [])]
    # The conditions are of a trial's calibration and gains, the same for every law: counted
    # over the trials of one law (the theorem's, else the first), beside its outcomes.
    names = [name for name, _ in trials.controllers()]
    law, rows = plot_region.law_rows(
        trials, THEOREM_CONTROLLER if THEOREM_CONTROLLER in names else None)
    n = int(rows.sum())
    under = f" under the {html.escape(law)} law" if several else ""
    for cond, what in (("cond_49", "with the bounds z̄1*, m̄1*"),
                       ("cond_49_true", "with the true z1*, ‖m1*‖")):
        if trials.has(cond):
            holds = trials.flag(cond)[rows]
            conv = trials.flag("converged")[rows]
            text = (f"The paper's gain condition (weight 2), (47)–(49), holds {what} for "
                    f"{int(holds.sum())} of {n} trials ({pct(holds.mean() if n else np.nan)}); "
                    f"of those, {int((holds & conv).sum())} converged{under}.")
            sharper = cond.replace("cond_49", "cond_49_sum")
            if trials.has(sharper):
                h = trials.flag(sharper)[rows]
                text += (f" The sum condition (weight 1) K_v1 + K_v2 > kv_sum_bound{'_true' if 'true' in cond else ''} "
                         f"({sharper}) holds for {int(h.sum())} ({pct(h.mean() if n else np.nan)}); "
                         f"of those, {int((h & conv).sum())} converged{under}.")
            items.append(text)
    return "<ul class='glance'>" + "".join(f"<li>{i}</li>" for i in items) + "</ul>"


def write_report(trials, out_dir):
    """Write index.html and its PNGs into out_dir; returns the paths written."""
    written = []

    def target(name):
        """The path of an output file, recorded as written."""
        written.append(os.path.join(out_dir, name))
        return written[-1]

    margin_values = margins(trials)
    summary = vsresults.summary_of(trials.path)
    counts = status_counts(summary)

    parameters, columns = parameters_section(trials, target)

    figures = ["<h2>More figures</h2>"]
    controllers = trials.controllers()
    if len(controllers) > 1:
        x = controller_x_column(trials, columns)
        if x:
            # An angle reads best on a linear axis; other inputs as plot_region chooses.
            plot_controllers.save_controllers_figure(trials, x, target("controllers.png"),
                                                     logx=False if x == CONTROLLER_X else None)
            figures.append(f"<h3>Convergence of each controller against {html.escape(x)}</h3>\n"
                           + img("controllers.png", "convergence rate per controller"))
        else:
            figures.append("<p>No per-controller figure: no sampled input varies.</p>")
    boundary = trials.has_boundary()
    if boundary:
        plot_boundary.save_boundary_figure(trials, target("boundary.png"))
        figures.append("<h3>Boundary search: guaranteed against empirical edge</h3>\n"
                       + img("boundary.png", "boundary search edges"))

    saltelli = plot_sensitivity.is_saltelli(trials)
    sensitivity = sensitivity_section(trials, target) if saltelli else ""

    status_figure(counts, target("status_breakdown.png"))
    figures += ["<h3>Status</h3>", img("status_breakdown.png", "status breakdown")]
    margins_figure(trials, margin_values, target("margins.png"))
    figures += ["<h3>Margins</h3>", img("margins.png", "margin histograms",
                                        "Kv1/bound1, Kv2/bound2 of (49) and λ0 of (47) for "
                                        "converged and failed trials; a margin above 1 "
                                        "(λ0 above 0) satisfies that inequality.")]

    settling = settling_tables(summary)
    if settling:
        settling_figure(settling, target("settling.png"))
        figures += ["<h3>Settling time</h3>",
                    img("settling.png", "Kaplan-Meier settling curves",
                        "P(settled by t) per controller with its 95% interval (Greenwood, "
                        "log(−log)); a timeout still decaying is right-censored at its t_end, "
                        "other failures never settle.")]

    if t_conv_figure(trials, summary, os.path.join(out_dir, "t_conv.png")):
        target("t_conv.png")
        figures += ["<h3>Convergence time</h3>", img("t_conv.png", "t_conv histogram")]
    else:
        figures.append("<p>No trial converged: no t_conv histogram.</p>")

    body = [
        header_section(trials),
        glance_section(trials, summary),
        theorem47_section(summary),
        contradiction_section(trials, summary, margin_values),
        parameters,
        overall_section(trials, summary),
        controllers_section(summary) if len(controllers) > 1 else "",
        path_section(trials, controllers),
        boundary_section(trials) if boundary else "",
        sensitivity,
        status_section(counts),
        settling_section(settling) if settling else "",
        "<h2>Fixed-weight conditions × outcome</h2>",
        "<p class='note'>Left, the paper's gain condition (weight 2), (49); right, the sum "
        "condition (weight 1) on K_v1 + K_v2. Both fix the weight c of V_c = ‖q_v‖² + (1 − q0)² "
        "+ (c/2)‖e‖² in advance; Theorem 1 itself needs only (47) (docs/theory.md).</p>",
        conditions_pair(trials, "cond_49", "cond_49_sum",
                        "cond_49: the paper's gain condition (weight 2), with the bounds z̄1*, m̄1*",
                        "cond_49_sum: the sum condition (weight 1), with the bounds"),
        conditions_pair(trials, "cond_49_true", "cond_49_sum_true",
                        "cond_49_true: the paper's gain condition (weight 2), true z1*, ‖m1*‖",
                        "cond_49_sum_true: the sum condition (weight 1), true z1*, ‖m1*‖"),
        margins_section(summary),
        "\n".join(figures),
        trajectories_section(trials, target),
        config_section(trials),
    ]
    page = ("<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
            "<meta name='viewport' content='width=device-width, initial-scale=1'>"
            f"<title>vsrobust report: {html.escape(os.path.basename(trials.path))}</title>"
            f"<style>{STYLE}</style></head><body>\n"
            + "\n".join(part for part in body if part) + "\n</body></html>\n")
    with open(target("index.html"), "w", encoding="utf-8") as f:
        f.write(page)
    return written


def main():
    parser = argparse.ArgumentParser(
        description="HTML report of a vsrobust sweep: summary tables and figures.")
    parser.add_argument("results", metavar="OUT.h5", help="results file with /trials")
    parser.add_argument("-o", "--output", required=True, metavar="DIR",
                        help="directory for index.html and its PNGs (created if needed)")
    args = parser.parse_args()

    with vsresults.committed_trials(args.results) as trials:
        out_dir = vsresults.make_output_dir(args.output)
        for name in write_report(trials, out_dir):
            print(name)
    return 0


if __name__ == "__main__":
    vsresults.run_main(main)
