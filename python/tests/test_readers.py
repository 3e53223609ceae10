"""The module as the one reader of results files: names from the file (a law the writing program
registered), check, the recorded trajectories as Results, the sampled distributions, --set."""
import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import vsrobust
from conftest import run_cli


@pytest.fixture(scope="session")
def registered_law_file(tmp_path_factory):
    """A sweep of the paper's law and `renamed_quaternion`, a law that only the program which
    wrote the file has (tests/fixtures/registered_law.cpp)."""
    program = os.environ.get("VSROBUST_REGISTERED_LAW")
    if not program:
        pytest.fail("VSROBUST_REGISTERED_LAW (tests/fixtures/registered_law.cpp) is not set: "
                    "run through ctest")
    out = tmp_path_factory.mktemp("law") / "registered.h5"
    subprocess.run([program, str(out)], check=True, capture_output=True)
    return out


def in_a_fresh_interpreter(code, path):
    """What `code` prints as JSON, run with PATH bound to the file in another interpreter:
    reading a file of a law this program lacks registers the law by name for the rest of the
    process (docs/python.md), which the other tests (columns() against the CLI's) must not see."""
    p = subprocess.run([sys.executable, "-c", "import json, vsrobust\nPATH = " + repr(str(path))
                        + "\n" + textwrap.dedent(code)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)


def test_read_trials_takes_a_registered_laws_name_from_the_file(registered_law_file, cli):
    # Issue 29 item 6: IndexError before (codes indexed into the module's built-in names).
    got = in_a_fresh_interpreter("""
        cols = vsrobust.read_trials(PATH)
        law = cols["controller"].tolist()
        print(json.dumps({"known": "renamed_quaternion" in vsrobust.CONTROLLER_NAMES,
                          "laws": list(dict.fromkeys(law)),
                          "rows": law.count("renamed_quaternion")}))
    """, registered_law_file)
    assert got == {"known": False, "laws": ["quaternion", "renamed_quaternion"], "rows": 6}
    # The CLI reads the same file with the same names.
    _, csv, _ = run_cli(cli, "export", registered_law_file)
    assert csv.count("renamed_quaternion") == 6


def test_read_trials_as_frame_has_the_files_categories(registered_law_file):
    pytest.importorskip("pandas")
    got = in_a_fresh_interpreter("""
        frame = vsrobust.read_trials(PATH, as_frame=True)
        print(json.dumps({"dtype": str(frame["controller"].dtype),
                          "categories": list(frame["controller"].cat.categories),
                          "rows": int((frame["controller"] == "renamed_quaternion").sum())}))
    """, registered_law_file)
    assert got["dtype"] == "category" and got["rows"] == 6
    assert got["categories"][-1] == "renamed_quaternion"


def test_recorded_trajectories_read_as_results(registered_law_file):
    got = in_a_fresh_interpreter("""
        r = vsrobust.read_result(PATH, 1, "renamed_quaternion")
        try:
            vsrobust.read_result(PATH, 5)
            missing = ""
        except vsrobust.FileError as e:
            missing = str(e)
        print(json.dumps({"recorded": sorted(vsrobust.recorded(PATH)),
                          "row": [r.row["trial"], r.row["controller"], r.row["t_end"]],
                          "t_last": float(r.t[-1]), "n": len(r.t),
                          "shapes": [r.q.shape, r.e.shape, r.pixels.shape, r.p_star.shape],
                          "missing": missing}))
    """, registered_law_file)
    assert got["recorded"] == [[0, "quaternion"], [0, "renamed_quaternion"], [1, "quaternion"],
                               [1, "renamed_quaternion"]]
    assert got["row"][:2] == [1, "renamed_quaternion"]
    assert got["t_last"] == pytest.approx(got["row"][2])  # the final state is recorded
    n = got["n"]
    assert got["shapes"] == [[n, 4], [n, 3], [n, 4, 2], [4, 2]]
    assert "no trajectory of trial 5 (quaternion); recorded: 0 (quaternion)" in got["missing"]


def test_a_recorded_trajectory_equals_the_simulated_one(tmp_path):
    # (19), (23): the file's q and e are what simulate() computes for the same trial.
    cfg = {"trials": 3, "simulation": {"t_max": 1}, "record": {"trajectories": 3, "every": 1}}
    out = tmp_path / "r.h5"
    vsrobust.run(cfg, out, progress=False)
    stored = vsrobust.read_result(out, 2)
    fresh = vsrobust.simulate(cfg, trial=2)
    assert np.array_equal(stored.q, fresh.q) and np.array_equal(stored.e, fresh.e)
    # what the camera delivered, through the file (issue 29): NaN where no frame was taken
    assert np.array_equal(stored.pixels_measured, fresh.pixels_measured, equal_nan=True)
    assert stored.row.keys() == fresh.row.keys()
    for k, v in fresh.row.items():  # bit for bit, NaN where it does not apply
        assert stored.row[k] == v or (v != v and stored.row[k] != stored.row[k]), k


def test_check_raises_on_a_damaged_file(tmp_path):
    out = tmp_path / "d.h5"
    vsrobust.run({"trials": 3, "simulation": {"t_max": 1}}, out, progress=False)
    info = vsrobust.check(out)
    assert info["rows"] == 3 and info["complete"] and not info["in_progress"]
    assert info["chunks"] > 0
    bad = tmp_path / "bad.h5"
    bad.write_bytes(b"not hdf5")
    with pytest.raises(vsrobust.FileError, match="not an HDF5 file"):
        vsrobust.check(bad)


def test_sampled_parameters_give_each_distribution():
    cfg = {"sampler": "lhs", "calibration": {"alpha_scale": {"dist": "loguniform", "min": 0.5, "max": 2}},
           "initial_pose": {"preset": "random", "model": "orbit",
                            "polar_deg": {"dist": "uniform", "min": 0, "max": 10}}}
    got = {d["name"]: d["distribution"] for d in vsrobust.sampled_parameters(cfg)}
    assert got["alpha_scale"] == {"dist": "loguniform", "min": 0.5, "max": 2}
    assert got["init_polar_deg"] == {"dist": "uniform", "min": 0, "max": 10}


def test_with_overrides_is_the_clis_set():
    cfg = vsrobust.with_overrides("paper-1", ["simulation.t_max=3", "name=x"])
    assert cfg["simulation"]["t_max"] == 3 and cfg["name"] == "x"
    with pytest.raises(vsrobust.ConfigError):
        vsrobust.with_overrides("paper-1", ["simulation.t_max"])


def test_margins_are_the_summarys_margin_series(tmp_path):
    # (47), (49): margins() is the series the summary's table "margins" takes its quantiles of
    # (one computation, margin_series in C++), row for row in read_trials' order.
    out = tmp_path / "m.h5"
    vsrobust.run({"trials": 40, "gains": {"k_v1": {"dist": "loguniform", "min": 1, "max": 100}},
                  "simulation": {"t_max": 2}}, out, progress=False)
    m = vsrobust.margins(out)
    rows = vsrobust.read_trials(out)
    assert list(m) == ["Kv1/bound1", "Kv2/bound2", "(Kv1+Kv2)/kv_sum_bound", "lambda0"]
    assert all(len(v) == len(rows["trial"]) for v in m.values())
    assert np.array_equal(m["lambda0"], rows["lambda0"], equal_nan=True)
    table = vsrobust.summarize(out)["controllers"]["quaternion"]["margins"]
    converged = rows["converged"]
    for r in table["rows"]:
        v = m[r["margin"]][converged == (r["outcome"] == "converged")]
        v = v[np.isfinite(v)]
        assert r["n"] == len(v), r
        if len(v):
            assert r["q50"] == pytest.approx(np.quantile(v, 0.5), rel=1e-12), r
