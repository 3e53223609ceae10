"""simulate and conditions give what the CLI gives, bit for bit."""
import json
import math
import struct

import h5py
import numpy as np
import pytest

import vsrobust
from conftest import cli_json, experiment, run_cli


def same_value(a, b):
    """Bitwise equality of two row values (floats by their bits, NaN included)."""
    if isinstance(a, float) or isinstance(b, float):
        return struct.pack("<d", float(a)) == struct.pack("<d", float(b))
    return a == b


def file_row(path, k):
    """Row k of a results file as the module names it (enums by name, flags as bool)."""
    with h5py.File(path, "r") as f:
        t = f["trials"]
        row = {}
        for name, d in t.items():
            x = d[k]
            if "names" in d.attrs:
                names = [n.decode() if isinstance(n, bytes) else n for n in d.attrs["names"]]
                row[name] = names[int(x)]
            elif d.dtype == np.uint8:
                row[name] = bool(x)
            elif d.dtype.kind in "iu":
                row[name] = int(x)
            else:
                row[name] = float(x)
        return row


def test_paper_1_t_conv_equals_the_cli(cli):
    cli_row = cli_json(cli, "simulate", "--preset", "paper-1", "--format", "json")
    r = vsrobust.simulate("paper-1")
    assert r.row["status"] == "converged"
    assert r.row["t_conv"] == cli_row["t_conv"] == 8.77
    assert repr(r.row["t_conv"]) == repr(cli_row["t_conv"])


@pytest.mark.parametrize("k", [0, 17, 199])
def test_a_row_equals_the_sweeps_row_bit_for_bit(smoke_cli, k):
    r = vsrobust.simulate(experiment("smoke.json"), trial=k, record=False)
    expected = file_row(smoke_cli, k)
    assert set(r.row) == set(expected)
    differ = [c for c in expected if not same_value(r.row[c], expected[c])]
    assert not differ, [(c, r.row[c], expected[c]) for c in differ]


def test_the_trajectory_equals_the_clis(cli, tmp_path):
    out = tmp_path / "p1.h5"
    run_cli(cli, "simulate", "--preset", "paper-1", "-o", out)
    r = vsrobust.simulate("paper-1", record_every=10)  # the CLI records every record.every = 10
    with h5py.File(out, "r") as f:
        g = f["trajectories/0"]
        for name in ("t", "q", "qhat", "e", "v", "omega", "pixels", "pixels_measured", "V"):
            a = getattr(r, name)
            assert a.shape == g[name].shape, name
            assert a.tobytes() == np.ascontiguousarray(g[name][()]).tobytes(), name
        assert np.array_equal(r.p_star, g["p_star"][()])
    row = file_row(out, 0)
    assert all(same_value(r.row[c], row[c]) for c in row)


def test_recording_does_not_change_the_run():
    a = vsrobust.simulate("paper-2", record_every=1)
    b = vsrobust.simulate("paper-2", record=False)
    assert all(same_value(a.row[c], b.row[c]) for c in a.row)
    assert b.t is None and a.t.shape == (a.q.shape[0],) and a.q.shape[1] == 4
    assert a.pixels.shape[1:] == (4, 2) and a.e.shape[1] == 3 and a.V.ndim == 1
    # (30): q_hat0 = q0 throughout; the final state is the last row.
    assert np.allclose(a.qhat[:, 0], a.q[:, 0], atol=1e-9)
    assert a.t[-1] == pytest.approx(a.row["t_end"])


def test_arrays_are_views_of_one_buffer_not_copies():
    # The state arrays are views of the C++ trajectory (one owner); pixels (n x N x 2, N the
    # scene's target points, rows of their own in C++) are the one copy.
    r = vsrobust.simulate("paper-3", record_every=5)
    assert r.q.base is not None and r.q.base is r.e.base and r.q.base is r.V.base
    assert r.q.flags["C_CONTIGUOUS"]
    assert r.pixels.flags["C_CONTIGUOUS"] and r.pixels.shape[1:] == (4, 2)


def test_presets_and_the_lab_scene():
    lab = vsrobust.simulate("lab", record=False)
    assert lab.row["status"] in vsrobust.STATUS_NAMES
    assert lab.config["scene"]["preset"] == "lab"
    assert vsrobust.preset("paper-1")["gains"] == {"k_omega": 5.0, "k_v1": 2.0, "k_v2": 3.0}


def test_controller_by_name(tmp_path):
    cfg = {"trials": 2, "controllers": ["quaternion", "axis_angle"], "simulation": {"t_max": 3}}
    r = vsrobust.simulate(cfg, trial=1, controller="axis_angle", record=False)
    assert r.row["controller"] == "axis_angle" and r.row["trial"] == 1
    with pytest.raises(vsrobust.ConfigError, match="the experiment's controllers are quaternion, axis_angle"):
        vsrobust.simulate(cfg, controller="calibrated_quaternion")


def test_conditions_equal_the_clis(cli):
    mine = vsrobust.conditions("paper-2")
    theirs = cli_json(cli, "conditions", "--preset", "paper-2", "--format", "json")
    assert list(mine) == [c for c in (x["name"] for x in vsrobust.columns()) if c in theirs]
    for k, v in theirs.items():
        assert (v is None and math.isnan(mine[k])) or mine[k] == v, k
    assert mine["kv1_bound"] == pytest.approx(617.075, abs=1e-3)  # (49) with K_omega = 8


def test_trial_out_of_range():
    with pytest.raises(vsrobust.ConfigError, match=r"^trial = 5: must be >= 0 and < trials = 1$"):
        vsrobust.simulate("paper-1", trial=5)
    with pytest.raises(vsrobust.ConfigError, match=r"^record_every = 0: must be >= 1$"):
        vsrobust.simulate("paper-1", record_every=0)


SMALL = {"seed": 3, "trials": 24,
         "calibration": {"alpha_scale": {"dist": "uniform", "min": 0.3, "max": 3}},
         "gains": {"k_omega": {"dist": "uniform", "min": 0.3, "max": 3}, "k_v1": 1, "k_v2": 1},
         "initial_pose": {"preset": "random",
                          "rotation_angle_deg": {"dist": "uniform", "min": 5, "max": 60},
                          "translation_offset_m": 0.1},
         "simulation": {"measurement": "oracle", "dt": 0.01, "t_max": 4, "dwell_s": 0.1,
                        "tol_qv": 1e-3, "tol_e": 1e-3}}


def test_conditions_box_equals_the_cli(cli, tmp_path):
    path = tmp_path / "small.json"
    path.write_text(json.dumps(SMALL))
    box = vsrobust.conditions_box(SMALL, budget=300)
    assert box == cli_json(cli, "conditions", path, "--box", "--budget", 300, "--format", "json")
    assert [d["name"] for d in box["box"]] == ["alpha_scale", "k_omega"]
    assert box["lambda0_min"]["value"] <= box["lambda0_min"]["corners"]


def test_worst_equals_the_cli_and_its_file_reruns(cli, tmp_path):
    path = tmp_path / "small.json"
    path.write_text(json.dumps(SMALL))
    w = vsrobust.worst(SMALL, "converged", tmp_path / "py.h5", budget=40, trials=24)
    c = cli_json(cli, "worst", path, "--objective", "converged", "--budget", 40, "--trials", 24,
                 "-o", tmp_path / "cli.h5", "--format", "json")
    assert w == c
    assert w["search"]["value"] >= w["sweep"]["value"]
    k = w["search"]["row"]
    row = vsrobust.simulate(str(tmp_path / "py.h5"), trial=k, record=False).row
    assert all(same_value(row[n], v) for n, v in file_row(tmp_path / "py.h5", k).items())
