"""vsrobust: Monte-Carlo robustness of the quaternion visual servo controller of Hu, Gans and
Dixon (IJRNC 20, 2010, 489-503) under camera calibration error, from Python.

The same names as the command line and the experiment file:

    validate(config)                          -> dict       vsrobust validate
    simulate(config, trial=0, ...)            -> Result     vsrobust simulate
    conditions(config, trial=0)               -> dict       vsrobust conditions
    conditions_box(config, budget=4000)       -> dict       vsrobust conditions --box
    worst(config, objective, output, ...)     -> dict       vsrobust worst --format json
    run(config, output, threads=None, ...)    -> dict       vsrobust run
    summarize(path, by=None, ...)             -> dict       vsrobust summarize --format json
    read_trials(path)                         -> dict       /trials of a results file
    check(path)                               -> dict       vsrobust check --format json
    recorded(path), read_result(path, trial)  -> Result     /trajectories of a results file
    sampled_parameters(config)                -> list       what a sweep draws, and how
    with_overrides(config, ["a.b=1", ...])    -> dict       vsrobust run --set a.b=1
    columns(), schema(), preset(name)                       vsrobust columns / schema

`config` is an experiment: a dict, a JSON string, a path to a JSON file (or to a results
file: the experiment it stores), or a preset name
("paper-1", "paper-2", "paper-3": the paper's Section 8; "lab": the lab scene's real loop).
Bad input raises ConfigError (or another InputError) with the CLI's message, before any work.
Units are SI with angles in degrees where the key says so (`*_deg`) and pixels in px;
equation numbers are the paper's. docs/python.md is the guide.
"""
import math
import operator
import os
import sys
import time
from collections.abc import Iterable, Mapping

from . import _vsrobust
from ._errors import ConfigError, FileError, InputError, Interrupted, WriteError

__all__ = [
    "validate", "simulate", "conditions", "conditions_box", "worst", "run", "summarize", "read_trials",
    "margins",
    "results_info", "check", "recorded", "read_result", "sampled_parameters", "with_overrides",
    "sensitivity",
    "columns", "schema", "preset", "wilson_interval", "clopper_pearson_interval", "Result",
    "ConfigError", "FileError", "InputError", "Interrupted", "WriteError",
    "PRESETS", "STATUS_NAMES", "CONTROLLER_NAMES", "mpi_available", "__version__",
]

__version__ = _vsrobust.__version__
#: The presets of `vsrobust simulate --preset` (and of conditions).
PRESETS = ("paper-1", "paper-2", "paper-3", "lab")
#: Names of the status codes of /trials/status (index = code).
STATUS_NAMES = tuple(_vsrobust.STATUS_NAMES)
#: Names of the rotation-law codes of /trials/controller (index = code).
CONTROLLER_NAMES = tuple(_vsrobust.CONTROLLER_NAMES)
#: Whether this build has the MPI runner (run() itself always runs in this process).
mpi_available = bool(_vsrobust.mpi_available)


def _source(config):
    """(kind, value) of an experiment argument, for the compiled module."""
    if config is None:
        return "default", None
    if isinstance(config, Mapping):
        return "json", dict(config)
    if isinstance(config, os.PathLike):
        return "file", os.fspath(config)
    if isinstance(config, str):
        if config.lstrip().startswith("{"):
            return "text", config
        # A preset, or a word that looks like one (an unknown preset is named as such).
        if config in PRESETS or (os.sep not in config and not config.endswith(".json")
                                 and not os.path.exists(config)):
            return "preset", config
        return "file", config
    raise TypeError("config must be a dict, a JSON string, a path or a preset name "
                    f"({', '.join(PRESETS)}), not {type(config).__name__}")


def _integer(x, what):
    """An integer argument (an int or a NumPy integer): 1.5 or "3" is refused, not rounded."""
    try:
        return operator.index(x)
    except TypeError:
        raise ConfigError(f"{what} = {x!r}: must be an integer") from None


def _strings(xs, what):
    """A list of strings ("rate >= 0.9" alone is one expectation, not a list of characters)."""
    if isinstance(xs, (str, bytes)) or not isinstance(xs, Iterable):
        raise TypeError(f"{what} must be a list of strings, not {type(xs).__name__}")
    xs = list(xs)
    for i, x in enumerate(xs):
        if not isinstance(x, str):
            raise TypeError(f"{what}[{i}] must be a string, not {type(x).__name__}")
    return xs


def _path(p, what):
    if isinstance(p, (str, os.PathLike)):
        return os.fspath(p)
    raise TypeError(f"{what} must be a path, not {type(p).__name__}")


def validate(config):
    """Check an experiment and return it with every default filled in (`vsrobust validate`).

    config: a dict, a JSON string, a path to a JSON file, or a preset name.

    Returns the experiment as a dict, as `vsrobust validate` prints it and as results files
    store it (root attribute `config`). Raises ConfigError naming the JSON path, the value and
    the rule ("/gains/k_omega = -1: must be > 0"), unknown keys with the nearest valid name,
    and a sweep whose first trials' initial poses cannot be made visible. An "expect" list
    (the CI gate's) is checked and left out, as by the CLI.
    """
    return _vsrobust.validate(*_source(config))


class Result:
    """One closed loop (`vsrobust simulate`): its row and its trajectory.

    row         dict: the /trials row of this trial, column names as in the results file
                (columns()): status and controller by name, flags as bool, NaN where a value
                does not apply (t_conv of a run that never converged). Units: t_conv, t_end s;
                k_omega rad/s; k_v1, k_v2 m/s; max_pixel_error px; *_deg deg; *_m m.
    config      dict: the experiment with every default filled in.
    trial       the trial index k.
    p_star      (N, 2) desired pixels p_i* of the target points: the pinhole projection (6)
                of the desired pose through the true A, without the lens, px.
    Trajectory (None with record=False), row j the state at t[j], before that period's
    control acts; one row every record_every control periods and the final state:
    t           (n,) time, s
    q           (n, 4) true rotation error quaternion [q0, q_v] (19), (21), q0 >= 0
    qhat        (n, 4) its estimate [q_hat0, q_hat_v] from R_hat = A~ R A~^-1 (28)-(36)
    e           (n, 3) translation error (23) of target point 1, dimensionless
    v           (n, 3) translation command (41), m/s
    omega       (n, 3) rotation command (38), rad/s
    pixels      (n, N, 2) the target points' true pixels: the pinhole projection (6) of the
                state through the true A, without the lens or noise (what the pixel errors
                and tol_pixel_px are taken on), in the scene's order (the paper's table), px
    pixels_measured (n, N, 2) what the camera delivered to the controller in the frame taken
                at t[j]: through the true lens, then the noise and the rounding, before the
                controller's own undistortion; NaN where no frame was taken at that step
                (between frames at a frame rate, a stop before the image, oracle mode), px
    V           (n,) the Lyapunov function (50) (Remark 1's on the minus branch)
    """

    __slots__ = ("row", "config", "trial", "p_star", "t", "q", "qhat", "e", "v", "omega",
                 "pixels", "pixels_measured", "V")

    def __init__(self, d, trial):
        self.row = d["row"]
        self.config = d["config"]
        self.trial = trial
        self.p_star = d["p_star"]
        tr = d["trajectory"] or {}
        for k in ("t", "q", "qhat", "e", "v", "omega", "pixels", "pixels_measured", "V"):
            setattr(self, k, tr.get(k))

    def __repr__(self):
        r = self.row
        t_conv = r["t_conv"]
        conv = f"t_conv = {t_conv:.4g} s" if not math.isnan(t_conv) else "never converged"
        n = 0 if self.t is None else len(self.t)
        return (f"<vsrobust.Result trial {self.trial} ({r['controller']}): {r['status']}, {conv}, "
                f"t_end = {r['t_end']:.4g} s, {n} samples>")


def simulate(config, trial=0, controller=None, record_every=1, *, record=True):
    """One closed loop: a preset or trial K of an experiment (`vsrobust simulate`).

    config        a dict, a JSON string, a path, or a preset: "paper-1", "paper-2",
                  "paper-3" (Section 8's three simulations) or "lab" (the lab scene).
    trial         trial index K of the experiment (its sampled calibration, gains, initial
                  pose and loop effects); the row equals row K of `vsrobust run`, bit for bit.
    controller    which of the experiment's rotation laws ("quaternion": (38),
                  "axis_angle", "calibrated_quaternion"); default: its first.
    record_every  keep one trajectory row every this many control periods (simulation.dt
                  each), >= 1; the final state is always kept. It changes what is recorded,
                  never the run. (The CLI's -o records every record.every periods.)
    record        False: no trajectory (the row only, less memory).

    Returns a Result: .row (dict, enums by name) and the trajectory as NumPy arrays .t, .q,
    .qhat, .e, .v, .omega, .pixels, .pixels_measured, .V (see Result). The loop: pixels ->
    homographies (11)-(13) -> R_hat = A~ R A~^-1 (14) -> q_hat (28)-(36) -> commands (38),
    (41) -> exact SE(3) pose update; a failed trial is a status ("timeout", "depth", "fov",
    "diverged", "degenerate", "numerical", "lost"; "not_started" when the start cannot be
    posed), never an exception. Raises ConfigError on a bad experiment, trial or controller.
    The GIL is released while the loop runs.
    """
    kind, value = _source(config)
    trial = _integer(trial, "trial")
    return Result(_vsrobust.simulate(kind, value, trial, controller,
                                     _integer(record_every, "record_every"), bool(record)), trial)


def conditions(config, trial=0):
    """The sufficient conditions (47)-(49) of Theorem 1 at a trial, without simulating
    (`vsrobust conditions`).

    Returns a dict with the /trials names: k_omega (rad/s), k_v1, k_v2 (m/s); at11 ... at23,
    the entries of A~ = A_hat^-1 A (10); lambda0, lambda1, the extreme eigenvalues of the
    symmetric part of A~ (47), (48); eig_min_AtA, eig_max_AtA of A~'A~; kv1_bound, kv2_bound
    (m/s), the gains (49) requires with the bounds z1_star_max and m1_star_norm_max, and
    kv1_bound_true, kv2_bound_true with the true z1* (m) and ||m1*||; cond_47, cond_49,
    cond_49_true, bounds_hold as bool; z1_star, m1_star_norm.
    """
    kind, value = _source(config)
    return _vsrobust.conditions(kind, value, _integer(trial, "trial"))


def conditions_box(config, budget=4000):
    """(47)-(49) over the box of the experiment's sampled calibration and gain ranges
    (`vsrobust conditions --box --format json`): min lambda0 and where, the largest
    kv_sum_bound, kv1_bound, kv2_bound (m/s) and where, each beside the extreme over the box's
    corners, and whether (47), the sum condition and (49) hold on the whole box. Each extreme
    is searched by NLopt's DIRECT-L, then BOBYQA, with `budget` evaluations.
    """
    kind, value = _source(config)
    return _vsrobust.conditions_box(kind, value, int(budget))


def worst(config, objective, output, budget=1000, *, trials=1000, against=None,
          stream_trial=None, controller=None, force=False):
    """The worst trial over the box of every sampled quantity (`vsrobust worst --format json`).

    objective     "t_settle", "ss_angle_deg_p95", "ss_e_p95", "feature_excursion_px" or
                  "converged" (a margin: docs/theory.md, "Worst cases"); larger is worse.
    output        the results file of every evaluated trial (the "points" sampler: summarize
                  and simulate --trial read it like a sweep's).
    budget        closed loops the search may run (DIRECT-L, then BOBYQA).
    trials        the Monte-Carlo sweep compared with (or `against`, a results file of it).
    stream_trial  the trial whose other random draws every point takes (None: the sweep's worst).

    Returns the comparison: the objective, the evaluations, the search's and the sweep's worst
    (value, row or trial, status, the sampled quantities). The GIL is released while it runs.
    """
    kind, value = _source(config)
    return _vsrobust.worst(kind, value, str(objective), os.fspath(output), int(budget),
                           int(trials), "" if against is None else os.fspath(against),
                           -1 if stream_trial is None else int(stream_trial), controller,
                           bool(force))


class _ProgressBar:
    """The CLI's progress bar on stderr (only when stderr is a terminal)."""

    def __init__(self):
        self.enabled = sys.stderr.isatty()
        self.t0 = time.monotonic()
        self.start = None

    def __call__(self, done, total):
        if not self.enabled:
            return
        if self.start is None:
            self.start = done
        el = time.monotonic() - self.t0
        rate = (done - self.start) / el if el > 0 else 0.0
        eta = (total - done) / rate if rate > 0 else 0.0
        fill = int(30 * done / total) if total else 30
        sys.stderr.write(f"\r[{'#' * fill:<30}] {done}/{total}  {rate:.0f} trials/s  ETA {eta:.0f} s ")
        sys.stderr.flush()

    def finish(self):
        if self.enabled:
            sys.stderr.write("\n")


def run(config, output, threads=None, resume=False, progress=True, *, force=False, trials=None,
        block=1024):
    """Run a sweep into an HDF5 results file (`vsrobust run EXPERIMENT -o OUTPUT`).

    config    a dict, a JSON string, a path, a preset name, or None: the built-in default
              sweep (the paper's scene under calibration error).
    output    the results file; the same file the CLI writes (docs/results.md).
    threads   OpenMP threads (default: all cores), as --threads.
    resume    continue an interrupted sweep of the same experiment from its last committed
              block (--resume); the rows are those of an uninterrupted run.
    progress  True: the CLI's progress bar on stderr when it is a terminal; False: none; or a
              callable progress(done, total) called before the first block and after each
              committed block (an exception from it stops the sweep and is raised).
    force     overwrite an existing file (--force). trials: override the number of trials
              (--trials). block: rows per committed block (--block).

    Returns a dict: output, trials (committed), total, interrupted, stopped_early (the stop
    rule stop.ci_half_width was met), seconds. The GIL is released while the sweep runs.
    Ctrl-C stops it at the next block boundary and raises Interrupted (a KeyboardInterrupt):
    the rows committed before it are in the file, complete = 0, and resume=True continues it.
    Raises ConfigError before any work on a bad experiment, FileError when the output exists
    (without force/resume) or cannot be created, WriteError when writing fails (the committed
    rows are intact).
    """
    kind, value = _source(config)
    bar = _ProgressBar() if progress is True else None
    callback = bar if bar is not None else (progress if callable(progress) else None)
    try:
        return _vsrobust.run(kind, value, _path(output, "output"),
                             0 if threads is None else _integer(threads, "threads"), bool(resume),
                             bool(force), None if trials is None else _integer(trials, "trials"),
                             _integer(block, "block"), callback)
    finally:
        if bar is not None:
            bar.finish()


def summarize(path, by=None, bins=10, equal_width=False, expect=()):
    """The summary tables of a results file as data (`vsrobust summarize --format json`).

    by, bins, equal_width   bin the rates by a column (--by, --bins, --equal-width: quantile
                            bins by default).
    expect                  expectations of the CI gate ("rate >= 0.9", "t_conv_p50 <= 20",
                            ...): their verdicts are added as the table "expectations".

    Returns the dict `vsrobust summarize --format json` prints: format, trials, controller_names
    and per controller its tables ("theorem47": (47) x outcome over the trials in Theorem 1's
    scope, converged / censored / failed; overall rate with 95% Wilson and Clopper-Pearson
    intervals and the censored count; status breakdown, conditions x outcome, margins, times
    by outcome, the Kaplan-Meier settling time with its median and p90 ("settling") and curve
    ("settling_curve": rows t, at_risk, settled, p_settled, p_settled_95), Theorem 1 flags,
    the local stability tables, ...).
    Also reads a file whose sweep was interrupted (its committed rows).
    """
    return _vsrobust.summarize(_path(path, "path"), by or "", _integer(bins, "bins"),
                               bool(equal_width), _strings(expect, "expect"))


def read_trials(path, as_frame=False):
    """The committed rows of /trials: {column name: NumPy array} (columns(): units, types).

    Float columns are float64 (NaN where a value does not apply), counts int32/int64, flags
    bool; status and controller are named categories: NumPy arrays of their names, the names
    the file gives its codes (a control law that the program which wrote the file registered
    reads by its name). With as_frame=True a pandas DataFrame (pandas must be installed),
    status and controller as pandas Categoricals whose categories are the file's names. The
    file is validated as `vsrobust summarize` validates it (FileError on a missing, foreign or
    damaged file).
    """
    d = _vsrobust.read_trials(_path(path, "path"))
    cols, names = d["columns"], d["names"]
    import numpy as np
    if as_frame:
        import pandas as pd
        out = {}
        for k, a in cols.items():
            if k in names:
                out[k] = pd.Categorical.from_codes(a.astype(np.int64), categories=list(names[k]))
            else:
                out[k] = a
        return pd.DataFrame(out)
    for k, n in names.items():
        cols[k] = np.asarray(n)[cols[k]]
    return cols


def margins(path):
    """The margins of the sufficient conditions per committed row, as the summary's table
    "margins" has them: {"Kv1/bound1", "Kv2/bound2" ((49)), "(Kv1+Kv2)/kv_sum_bound" (its
    sum form, in a file that has the column), "lambda0" ((47)): float64 arrays in the row
    order of read_trials}. An infinite bound gives 0, an undefined one (where (47) fails) NaN.
    """
    return _vsrobust.margins(_path(path, "path"))


def results_info(path):
    """The root attributes of a results file, validated as read_trials validates it: rows
    (committed), trials, controllers (of the experiment: rows = trials x controllers),
    complete, in_progress (a live sweep is still writing it) and writer_pid, format_version,
    seed, config (the experiment, dict), sampled_parameters (the columns the sweep drew, in
    sampler order; None in a file without the attribute) and trajectories (the names of the
    recorded trajectories: "<trial>", "<trial>_<controller>" for the experiment's other laws)."""
    return _vsrobust.results_info(_path(path, "path"))


def check(path):
    """Validate a results file and read every chunk of its committed rows and every recorded
    trajectory, each against its checksum (`vsrobust check`): results_info's fields and chunks,
    trajectory_datasets, uncommitted_rows. Raises FileError with vsrobust check's message for a
    missing, foreign, damaged or tampered file."""
    return _vsrobust.check(_path(path, "path"))


def recorded(path):
    """The recorded trajectories of a results file as [(trial, controller)], in the file's
    order (its experiment's `record.trajectories`: the first trials, every controller)."""
    info = results_info(path)
    laws = info["config"]["controllers"]  # the filled-in experiment lists them
    out = []
    for name in info["trajectories"]:
        trial, _, law = name.partition("_")
        out.append((int(trial), law or laws[0]))
    return out


def read_result(path, trial, controller=None):
    """A recorded trial of a results file as a Result (the one simulate() returns for it): its
    /trials row, the file's experiment and the trajectory of /trajectories/<trial> (or
    <trial>_<controller> for a law other than the experiment's first), each dataset checked
    against its checksum. FileError if the file did not record it (recorded() lists what it
    did)."""
    path = _path(path, "path")
    trial = _integer(trial, "trial")
    info = results_info(path)
    laws = info["config"]["controllers"]  # the filled-in experiment lists them
    law = laws[0] if controller is None else str(controller)
    name = str(trial) if law == laws[0] else f"{trial}_{law}"
    if name not in info["trajectories"]:
        shown = ", ".join(f"{k} ({c})" for k, c in recorded(path)) or "none"
        raise FileError(f"{path}: no trajectory of trial {trial} ({law}); recorded: {shown}")
    tr = _vsrobust.read_trajectory(path, name)
    cols = read_trials(path)
    rows = [i for i in range(len(cols["trial"]))
            if cols["trial"][i] == trial and ("controller" not in cols or cols["controller"][i] == law)]
    row = {k: _scalar(v[rows[0]]) for k, v in cols.items()} if rows else None
    return Result({"row": row, "config": info["config"], "p_star": tr.pop("p_star", None),
                   "trajectory": tr}, trial)


def _scalar(x):
    """A NumPy element as the Python scalar simulate()'s row has."""
    return x.item() if hasattr(x, "item") else x


def with_overrides(config, assignments):
    """The experiment (a dict) with the command line's overrides applied, as `--set` applies
    them: each "a.b.c=VALUE" sets that key, VALUE parsed as JSON, else taken as a string
    (docs/cli.md). Nothing is validated until the dict is used; a malformed assignment raises
    ConfigError with the CLI's message."""
    return _vsrobust.with_overrides(*_source(config), _strings(assignments, "assignments"))


def sensitivity(path, output="converged", bootstrap=500):
    """First-order and total Sobol indices of a saltelli sweep (`vsrobust sensitivity --format
    json`): output "converged", "t_conv" (censored at t_end where it never converged) or
    "decay_rate" (non-finite counts 0), over the first controller's rows in whole Saltelli
    groups, with bootstrap 95% intervals of `bootstrap` resamples. Returns output, base_points
    and indices: [{parameter, first, first_95, total, total_95}] in sampler order."""
    return _vsrobust.sensitivity(_path(path, "path"), str(output), _integer(bootstrap, "bootstrap"))


def sampled_parameters(config):
    """The quantities an experiment samples, in sampler order (the dimensions of its lhs /
    sobol / grid / saltelli design; the root attribute sampled_parameters of its results):
    [{"name": column name, "distribution": as the experiment file writes it, e.g.
    {"dist": "loguniform", "min": 0.1, "max": 10} or {"values": [...]}}]. config: as for
    validate(), or a results file (the experiment it stores)."""
    return _vsrobust.sampled_parameters(*_source(config))


def columns():
    """The columns of /trials (`vsrobust columns --format json`): a list of dicts with name,
    unit, type (NumPy dtype), description, since (the results-format version that introduced
    it) and, for status and controller, names (index = code)."""
    return _vsrobust.columns()


def schema():
    """The JSON Schema (2020-12) of experiment files (`vsrobust schema`), as a dict."""
    return _vsrobust.schema()


def preset(name):
    """A preset as an experiment dict ("paper-1", "paper-2", "paper-3", "lab"), to modify and
    pass to simulate() or run()."""
    return _vsrobust.preset(str(name))


def wilson_interval(successes, n, z=1.959963984540054):
    """The Wilson score interval (lo, hi) of a binomial proportion successes / n (95% by
    default); the one the summaries and the CI gate use. (0, 1) for n = 0."""
    return _vsrobust.wilson_interval(_integer(successes, "successes"), _integer(n, "n"), float(z))


def clopper_pearson_interval(successes, n, alpha=0.05):
    """The Clopper-Pearson (exact) interval (lo, hi) at level 1 - alpha."""
    return _vsrobust.clopper_pearson_interval(_integer(successes, "successes"), _integer(n, "n"),
                                              float(alpha))
