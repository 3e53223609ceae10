"""The module as the one reader of results files: names from the file (a law the writing program
registered), check, the recorded trajectories as Results, the sampled distributions, --set."""
import os
import subprocess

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


def test_read_trials_takes_a_registered_laws_name_from_the_file(registered_law_file, cli):
    # Issue 29 item 6: IndexError before (codes indexed into the module's built-in names).
    cols = vsrobust.read_trials(registered_law_file)
    assert "renamed_quaternion" not in vsrobust.CONTROLLER_NAMES  # the module lacks the law
    assert list(dict.fromkeys(cols["controller"].tolist())) == ["quaternion", "renamed_quaternion"]
    assert (cols["controller"] == "renamed_quaternion").sum() == 6  # one row per trial and law
    # The CLI reads the same file with the same names.
    _, csv, _ = run_cli(cli, "export", registered_law_file, "--columns", "trial,controller")
    assert csv.count("renamed_quaternion") == 6


def test_read_trials_as_frame_has_the_files_categories(registered_law_file):
    pd = pytest.importorskip("pandas")
    frame = vsrobust.read_trials(registered_law_file, as_frame=True)
    assert isinstance(frame["controller"].dtype, pd.CategoricalDtype)
    assert "renamed_quaternion" in list(frame["controller"].cat.categories)
    assert (frame["controller"] == "renamed_quaternion").sum() == 6


def test_recorded_trajectories_read_as_results(registered_law_file):
    assert sorted(vsrobust.recorded(registered_law_file)) == [
        (0, "quaternion"), (0, "renamed_quaternion"), (1, "quaternion"), (1, "renamed_quaternion")]
    r = vsrobust.read_result(registered_law_file, 1, "renamed_quaternion")
    assert r.row["trial"] == 1 and r.row["controller"] == "renamed_quaternion"
    n = len(r.t)
    assert r.q.shape == (n, 4) and r.e.shape == (n, 3) and r.pixels.shape == (n, 4, 2)
    assert r.p_star.shape == (4, 2)
    assert r.t[-1] == pytest.approx(r.row["t_end"])  # the final state is recorded
    with pytest.raises(vsrobust.FileError, match="no trajectory of trial 5 .*recorded: 0"):
        vsrobust.read_result(registered_law_file, 5)


def test_a_recorded_trajectory_equals_the_simulated_one(tmp_path):
    # (19), (23): the file's q and e are what simulate() computes for the same trial.
    cfg = {"trials": 3, "simulation": {"t_max": 1}, "record": {"trajectories": 3, "every": 1}}
    out = tmp_path / "r.h5"
    vsrobust.run(cfg, out, progress=False)
    stored = vsrobust.read_result(out, 2)
    fresh = vsrobust.simulate(cfg, trial=2)
    assert np.array_equal(stored.q, fresh.q) and np.array_equal(stored.e, fresh.e)
    assert stored.row == fresh.row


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
