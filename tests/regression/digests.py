#!/usr/bin/env python3
"""Regression digests of the shipped experiments: bitwise, per column.

Runs a prefix of every experiment in experiments/ (the number of trials is per experiment,
in the reference file, so the whole check stays within seconds) and compares a SHA-256
digest of each column of /trials with the reference in tests/regression/digests.json.

  digests.py VSROBUST SOURCE_DIR            check (exit 1 on a moved column)
  digests.py VSROBUST SOURCE_DIR --update   re-baseline (after a change that moves results
                                            on purpose: name the columns and why in the
                                            commit and in CHANGELOG.md)

A column present in the file but not in the reference is reported as new and not checked;
a column of the reference that the file lacks is a failure.

The same runs also check docs/theory.md's derivation of Theorem 1 under (47) alone: on every
row in Theorem 1's scope (in_theorem_scope) V_c must not grow beyond its O(dt^2) allowance
(Vc_increase_ratio <= 1, NaN where (47) fails); a row above it is a failure too.
"""
import hashlib
import json
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

# Trials run per experiment when the reference does not name a number (boundary searches
# and Saltelli groups run many closed loops per trial: fewer).
DEFAULT_PREFIX = 64
PREFIX = {"boundary": 24, "sensitivity": 8, "lab-checkerboard-rendered": 1}  # rendered: ~5 s a trial


def column_digests(path):
    with h5py.File(path, "r") as f:
        n = int(f.attrs["rows_committed"])
        out = {}
        for name, d in f["trials"].items():
            a = np.ascontiguousarray(d[:n])
            out[name] = hashlib.sha256(a.dtype.str.encode() + a.tobytes()).hexdigest()[:20]
        return out


def lyapunov_violations(path):
    """Rows in Theorem 1's scope whose V_c grew beyond its allowance (Vc_increase_ratio > 1)."""
    with h5py.File(path, "r") as f:
        n = int(f.attrs["rows_committed"])
        t = f["trials"]
        if "Vc_increase_ratio" not in t:
            return []
        scope = t["in_theorem_scope"][:n] == 1
        ratio = t["Vc_increase_ratio"][:n]
        return [int(k) for k in t["trial"][:n][scope & (ratio > 1)]]


# What a build without OpenCV says to measurement "rendered" (docs/rendered.md): its
# experiments are skipped there, not failed.
NO_RENDERED = "needs a build with OpenCV"


def is_rendered(experiment):
    with open(experiment) as f:
        return json.load(f).get("simulation", {}).get("measurement") == "rendered"


def run(vsrobust, experiment, trials, out):
    """Run the prefix; False when this build cannot run the experiment (no OpenCV)."""
    p = subprocess.run([vsrobust, "run", experiment, "-o", out, "--trials", str(trials), "--quiet",
                        "--force", "--threads", "2"], stderr=subprocess.PIPE, text=True)
    if p.returncode == 2 and NO_RENDERED in p.stderr:
        return False
    sys.stderr.write(p.stderr)
    p.check_returncode()
    return True


def main():
    if len(sys.argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    vsrobust, src = sys.argv[1], sys.argv[2]
    update = "--update" in sys.argv[3:]
    # The lane-path variants (ctest regression_digests_lanes_*) check what the lanes compute:
    # an experiment that never takes them is run once, by regression_digests.
    lanes_only = os.environ.get("VSROBUST_LANES")
    ref_path = os.path.join(src, "tests", "regression", "digests.json")
    reference = {}
    if os.path.exists(ref_path):
        with open(ref_path) as f:
            reference = json.load(f)
    exp_dir = os.path.join(src, "experiments")
    names = sorted(f[:-5] for f in os.listdir(exp_dir) if f.endswith(".json") and f != "schema.json")
    failures = 0
    new_ref = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            ref = reference.get(name, {})
            trials = ref.get("trials", PREFIX.get(name, DEFAULT_PREFIX))
            out = os.path.join(tmp, name + ".h5")
            if lanes_only and is_rendered(os.path.join(exp_dir, name + ".json")):
                print(f"{name}: skipped (VSROBUST_LANES={lanes_only}: rendered trials never take "
                      "the lanes, lanes_pack.hpp's fast_path)")
                if ref:
                    new_ref[name] = ref
                continue
            if not run(vsrobust, os.path.join(exp_dir, name + ".json"), trials, out):
                print(f"{name}: skipped (measurement rendered: this build has no OpenCV)")
                if ref:
                    new_ref[name] = ref  # (an update keeps its reference)
                continue
            got = column_digests(out)
            new_ref[name] = {"trials": trials, "columns": got}
            grew = lyapunov_violations(out)
            if grew:
                failures += 1
                print(f"{name}: V_c grew beyond O(dt^2) on in-scope trials {grew} "
                      "(Vc_increase_ratio > 1): contradicts docs/theory.md or is a bug")
            if update:
                continue
            if not ref:
                print(f"{name}: no reference (new experiment); run with --update to add it")
                continue
            moved = [c for c, h in ref["columns"].items() if got.get(c) != h]
            added = [c for c in got if c not in ref["columns"]]
            if moved:
                failures += 1
                print(f"{name}: {len(moved)} column(s) moved: {', '.join(moved)}")
            else:
                print(f"{name}: {len(ref['columns'])} columns identical over {trials} trials"
                      + (f" (new, unchecked: {', '.join(added)})" if added else ""))
        for name in reference:
            if name not in names:
                print(f"{name}: in the reference but no longer shipped")
    if update:
        with open(ref_path, "w") as f:
            json.dump(new_ref, f, indent=1, sort_keys=True)
            f.write("\n")
        print(f"wrote {ref_path} ({len(new_ref)} experiments)")
        return 0
    if failures:
        print(f"{failures} experiment(s) moved: if on purpose, re-baseline with --update and "
              "say which columns moved and why (CHANGELOG.md)")
        return 1
    print(f"regression digests: {len(names)} experiments identical")
    return 0


if __name__ == "__main__":
    sys.exit(main())
