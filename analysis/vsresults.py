"""Shared reading code for the vsrobust HDF5 results (docs/results.md).

The analysis scripts import this module from their own directory (Python puts a script's
directory first on sys.path). It needs numpy and h5py, and the vsrobust program: every file
is first checked with `vsrobust check` (the validation every reader of a results file uses,
docs/results.md), which is found as $VSROBUST, else `vsrobust` on PATH, else build/vsrobust
of this repository. A file that a sweep is still writing is read without HDF5's file lock:
its committed rows, with Trials.in_progress set.

Layout read here:
  root attributes   format, config (JSON), version, seed, trials, complete, and
                    optionally rows_committed (rows beyond it are not yet written)
  /trials/<column>  1-D datasets of equal length, one per column; a sweep over several
                    controllers has one row per trial and controller (trial-major), the
                    column `controller` naming them in its attribute `names` (by code)
  /trajectories/<trial>/...  per-trial time series (read by plot_paper_figures.py)
"""
import json
import math
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

# Status codes of the C++ enum vsrobust::Status, used when the file does not name them.
DEFAULT_STATUS_NAMES = {
    0: "converged",
    1: "timeout",
    2: "depth",
    3: "fov",
    4: "diverged",
    5: "degenerate",
    6: "numerical",
}

# Rotation-law codes of the C++ enum vsrobust::ControllerKind, used when the file does not
# name them (the `names` attribute of /trials/controller, indexed by code).
DEFAULT_CONTROLLER_NAMES = {
    0: "quaternion",
    1: "axis_angle",
    2: "calibrated_quaternion",
}
# The controller of a file without a `controller` column (older files): the paper's law.
DEFAULT_CONTROLLER = "quaternion"

# Columns written by "sampler": "boundary" (NaN in the rows of any other sampler).
BOUNDARY_COLUMNS = ("edge_empirical", "edge_guaranteed", "edge_guaranteed_true",
                    "edge_censored")

# Attributes of /trials/status that may carry the code -> name mapping.
_STATUS_NAME_ATTRS = ("names", "enum", "status_names")
# Attributes of /trials/controller that may carry it.
_CONTROLLER_NAME_ATTRS = ("names", "enum", "controller_names")
# Sibling dataset of /trials/status that may carry the names, indexed by code.
_STATUS_NAME_DATASET = "status_names"


class InputError(Exception):
    """Bad input (missing file, group, column, unusable option): the script exits with 2."""


def run_main(main):
    """Run main(); report an InputError on stderr and exit 2, else exit with main's code."""
    try:
        code = main()
    except InputError as err:
        prog = os.path.basename(sys.argv[0])
        print(f"{prog}: error: {err}", file=sys.stderr)
        code = 2
    sys.exit(code or 0)


def vsrobust_program():
    """The vsrobust executable: $VSROBUST, else `vsrobust` on PATH, else this repository's build."""
    candidates = [os.environ.get("VSROBUST"), shutil.which("vsrobust"),
                  os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build", "vsrobust")]
    for c in candidates:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    raise InputError("cannot check results files: the vsrobust program was not found "
                     "(set VSROBUST=path/to/vsrobust or put it on PATH)")


def check_file(path):
    """`vsrobust check --format json PATH` as a dict; InputError with its message if refused.

    The one validation of results files (format version, columns, rows_committed, codes,
    flags, config, every chunk's checksum); readers here trust nothing it has not passed.
    """
    if not os.path.isfile(path):
        raise InputError(f"{path}: no such file")
    return _vsrobust_json("check", path, "refused by vsrobust check")


def summary_of(path):
    """`vsrobust summarize --format json PATH` as a dict (docs/summary.md): the summary's own
    tables, for readers that show them (the Theorem 1 rule, censoring: computed once, in C++)."""
    return _vsrobust_json("summarize", path, "vsrobust summarize failed")


def _vsrobust_json(command, path, failure):
    """`vsrobust COMMAND --format json PATH` as a dict; InputError with its message if it fails."""
    done = subprocess.run([vsrobust_program(), command, "--format", "json", path],
                          capture_output=True, text=True, check=False)
    if done.returncode != 0:
        message = done.stderr.strip().replace("vsrobust: error: ", "", 1)
        raise InputError(message or f"{path}: {failure} (exit {done.returncode})")
    return json.loads(done.stdout)


def summary_table(summary, table, controller=None):
    """One table of a summary (summary_of) as a dict, for `controller` (default: the first);
    None where that controller's section does not have it."""
    names = summary.get("controller_names") or []
    name = controller if controller is not None else (names[0] if names else None)
    return summary.get("controllers", {}).get(name, {}).get(table)


def _open_unlocked(path):
    """h5py.File read-only without HDF5's file lock (a live writer holds it)."""
    try:
        return h5py.File(path, "r", locking=False)
    except TypeError:  # h5py < 3.5: the environment variable does the same
        os.environ["HDF5_USE_FILE_LOCKING"] = "FALSE"
        return h5py.File(path, "r")


def open_h5(path):
    """Check the file with `vsrobust check`, then open it read-only; InputError if refused."""
    check_file(path)
    try:
        return _open_unlocked(path)
    except OSError as err:
        raise InputError(f"{path}: not a readable HDF5 file ({err})") from err


def committed_trials(path):
    """Trials(path), refusing a file with no committed rows (use as a context manager)."""
    trials = Trials(path)
    if trials.n == 0:
        trials.file.close()
        raise InputError(f"{path}: no committed trials")
    return trials


def write_figure(path, draw):
    """Call draw() to write the figure at path; a file that cannot be written is bad input."""
    try:
        draw()
    except OSError as err:
        raise InputError(f"cannot write {path}: {err}") from err


def make_output_dir(path):
    """Create directory path (and parents) if needed; InputError if that is impossible."""
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as err:
        raise InputError(f"cannot create output directory {path}: {err.strerror}") from err
    if not os.access(path, os.W_OK):
        raise InputError(f"output directory {path} is not writable")
    return path


def attr_text(value):
    """An HDF5 attribute as a Python str (h5py gives str, bytes or 0-d arrays)."""
    if isinstance(value, np.ndarray) and value.shape == ():
        value = value[()]
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    return str(value)


try:  # the compiled module, when it is built and on PYTHONPATH (docs/python.md); not required
    import vsrobust as _vsrobust
except ImportError:
    _vsrobust = None


def wilson_interval(successes, n, z=1.959963984540054):
    """Wilson score interval for a binomial proportion (default 95%); (nan, nan) if n = 0.

    The summaries' own implementation (vsrobust.wilson_interval) when the Python module is
    importable, else the same formula here (a test checks that the two agree)."""
    if n == 0:
        return math.nan, math.nan
    if _vsrobust is not None:
        return _vsrobust.wilson_interval(successes, n, z)
    return _wilson_formula(successes, n, z)


def _wilson_formula(successes, n, z):
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


class Trials:
    """The /trials table of a results file, limited to the committed rows.

    Use as a context manager; columns are read on demand and cached:
        with Trials("out.h5") as t:
            rate = t.column("converged").mean()
    """

    def __init__(self, path):
        self.path = path
        self.check = check_file(path)
        self.in_progress = bool(self.check.get("in_progress"))
        self.writer_pid = self.check.get("writer_pid")
        try:
            self.file = _open_unlocked(path)
        except OSError as err:
            raise InputError(f"{path}: not a readable HDF5 file ({err})") from err
        try:
            group = self.file.get("trials")
            if not isinstance(group, h5py.Group):
                raise InputError(f"{path}: no /trials group (is it a vsrobust results file?)")
            self.group = group
            self.length = self._table_length()
            self.n = self._committed_rows()
            # Every column holds the committed rows; a running (or killed) sweep may have
            # extended some further than others.
            self._columns = sorted(
                name for name, item in group.items()
                if isinstance(item, h5py.Dataset) and item.ndim == 1 and item.shape[0] >= self.n)
        except InputError:
            self.file.close()
            raise
        self._cache = {}

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.file.close()

    def _table_length(self):
        """Length of the per-trial datasets (that of `trial`, else of the first column)."""
        if "trial" in self.group:
            return self.group["trial"].shape[0]
        for item in self.group.values():
            if isinstance(item, h5py.Dataset) and item.ndim == 1:
                return item.shape[0]
        raise InputError(f"{self.path}: /trials holds no 1-D datasets")

    def _committed_rows(self):
        """rows_committed as `vsrobust check` read it (a running sweep may have written more)."""
        return max(0, min(int(self.check["rows_committed"]), self.length))

    @property
    def attrs(self):
        """The root attributes of the file."""
        return self.file.attrs

    def config(self):
        """The root attribute `config` parsed as JSON (None if absent, the text if not JSON)."""
        if "config" not in self.file.attrs:
            return None
        text = attr_text(self.file.attrs["config"])
        try:
            return json.loads(text)
        except ValueError:
            return text

    def columns(self):
        """Names of the per-trial columns (1-D datasets holding the committed rows)."""
        return list(self._columns)

    def length_declared(self):
        """Rows of the whole sweep (trials x controllers), as the file declares them."""
        return int(self.check["trials"]) * int(self.check["controllers"])

    def has(self, name):
        return name in self._columns

    def column(self, name):
        """The first n rows of /trials/<name> as a numpy array."""
        if name not in self._cache:
            if not self.has(name):
                raise InputError(f"{self.path}: no column /trials/{name}; "
                                 f"columns are: {', '.join(self._columns)}")
            self._cache[name] = self.group[name][: self.n]
        return self._cache[name]

    def flag(self, name):
        """A 0/1 (or boolean) column as a bool array."""
        return self.column(name).astype(bool)

    def units(self, name):
        """The `units` (or `unit`) attribute of a column, '' if it has none."""
        attrs = self.group[name].attrs
        for key in ("units", "unit"):
            if key in attrs:
                return attr_text(attrs[key])
        return ""

    def label(self, name):
        """Axis label for a column: its name with its units in brackets."""
        units = self.units(name)
        return f"{name} [{units}]" if units and units != "1" else name

    def status_names(self):
        """Mapping status code -> name, from the file if it says, else the default."""
        dataset = self.group["status"] if "status" in self.group else None
        if dataset is not None:
            enum = h5py.check_enum_dtype(dataset.dtype)
            if enum:
                return dict(sorted((int(code), str(name)) for name, code in enum.items()))
            for key in _STATUS_NAME_ATTRS:
                if key in dataset.attrs:
                    names = _parse_status_names(dataset.attrs[key])
                    if names:
                        return names
        sibling = self.group.get(_STATUS_NAME_DATASET)
        if isinstance(sibling, h5py.Dataset):
            names = _parse_status_names(sibling[()])
            if names:
                return names
        return dict(DEFAULT_STATUS_NAMES)

    def status_name(self, code, names=None):
        names = self.status_names() if names is None else names
        return names.get(int(code), f"code {int(code)}")

    def controller_names(self):
        """Mapping controller code -> name, from the file if it says, else the default."""
        dataset = self.group["controller"] if "controller" in self.group else None
        if dataset is not None:
            enum = h5py.check_enum_dtype(dataset.dtype)
            if enum:
                return dict(sorted((int(code), str(name)) for name, code in enum.items()))
            for key in _CONTROLLER_NAME_ATTRS:
                if key in dataset.attrs:
                    names = _parse_status_names(dataset.attrs[key])
                    if names:
                        return names
        return dict(DEFAULT_CONTROLLER_NAMES)

    def controllers(self):
        """[(name, mask)] of the controllers in the rows, in order of first appearance.

        A sweep over several controllers has one row per trial and controller (trial-major),
        so that order is the experiment's. A file without a `controller` column is one
        controller: the experiment's "controller" if its config names one, else the paper's
        quaternion law.
        """
        if not self.has("controller"):
            config = self.config()
            name = DEFAULT_CONTROLLER
            if isinstance(config, dict):
                listed = config.get("controllers")
                if isinstance(listed, list) and len(listed) == 1:
                    name = str(listed[0])
                elif isinstance(config.get("controller"), str):
                    name = config["controller"]
            return [(name, np.ones(self.n, dtype=bool))]
        codes = self.column("controller").astype(np.int64)
        names = self.controller_names()
        present, first = np.unique(codes, return_index=True)
        return [(names.get(int(code), f"controller {int(code)}"), codes == code)
                for code in present[np.argsort(first)]]

    def has_boundary(self):
        """True if the file has the boundary-search columns with a finite edge_empirical."""
        return (all(self.has(c) for c in BOUNDARY_COLUMNS)
                and bool(np.isfinite(self.column("edge_empirical").astype(float)).any()))


def _parse_status_names(value):
    """Code -> name mapping from an attribute or dataset value.

    Accepted: an array of names indexed by code; a JSON list (indexed by code) or object
    (name -> code or code -> name); a text "converged,timeout,..." or
    "0=converged,1=timeout,..." (':' also accepted). Returns {} if nothing is recognised.
    """
    if isinstance(value, np.ndarray) and value.ndim == 1:
        return {i: attr_text(v) for i, v in enumerate(value)}
    text = attr_text(value).strip()
    try:
        parsed = json.loads(text)
    except ValueError:
        parsed = None
    if isinstance(parsed, list):
        return {i: str(v) for i, v in enumerate(parsed)}
    if isinstance(parsed, dict):
        return _mapping_from_pairs(parsed.items())
    items = [item.strip() for item in text.split(",") if item.strip()]
    if not items:
        return {}
    if all(("=" in item or ":" in item) for item in items):
        pairs = [item.replace(":", "=", 1).split("=", 1) for item in items]
        return _mapping_from_pairs((k.strip(), v.strip()) for k, v in pairs)
    return dict(enumerate(items))


def _mapping_from_pairs(pairs):
    """{code: name} from (key, value) pairs where either side may be the integer code."""
    mapping = {}
    for key, value in pairs:
        key, value = str(key), str(value)
        if value.lstrip("-").isdigit():
            mapping[int(value)] = key
        elif key.lstrip("-").isdigit():
            mapping[int(key)] = value
    return mapping
