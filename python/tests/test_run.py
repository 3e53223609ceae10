"""run writes the file the CLI writes; read_trials and summarize read it as the CLI does."""
import threading

import h5py
import numpy as np
import pytest

import vsrobust
from conftest import cli_json, experiment, run_cli


def same_rows(a, b):
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        assert sorted(fa["trials"]) == sorted(fb["trials"])
        for k in fa["trials"]:
            assert fa["trials"][k][()].tobytes() == fb["trials"][k][()].tobytes(), k
        for k in ("config", "config_hash", "seed", "trials", "complete", "rows_committed", "format"):
            assert fa.attrs[k] == fb.attrs[k], k
        assert sorted(fa["trajectories"]) == sorted(fb["trajectories"])


def test_run_writes_the_same_rows_as_the_cli(smoke_cli, tmp_path):
    out = tmp_path / "smoke.h5"
    o = vsrobust.run(experiment("smoke.json"), out, threads=2, progress=False)
    assert o == {"output": str(out), "trials": 200, "total": 200, "interrupted": False,
                 "stopped_early": False, "seconds": o["seconds"]}
    same_rows(smoke_cli, out)


def test_an_existing_file_needs_force(tmp_path):
    out = tmp_path / "x.h5"
    cfg = {"trials": 3, "simulation": {"t_max": 1}}
    vsrobust.run(cfg, out, progress=False)
    with pytest.raises(vsrobust.FileError, match="exists; pass force=True"):
        vsrobust.run(cfg, out, progress=False)
    assert vsrobust.run(cfg, out, progress=False, force=True)["trials"] == 3


def test_progress_callback_and_the_gil(tmp_path):
    calls = []
    ticks = [0]
    done = threading.Event()

    def spin():  # runs only while run() has released the GIL
        while not done.is_set():
            ticks[0] += 1

    t = threading.Thread(target=spin)
    t.start()
    try:
        vsrobust.run(experiment("smoke.json"), tmp_path / "p.h5", threads=2, block=50,
                     progress=lambda d, n: calls.append((d, n)))
    finally:
        done.set()
        t.join()
    assert calls == [(0, 200), (50, 200), (100, 200), (150, 200), (200, 200)]
    assert ticks[0] > 10000


def test_an_exception_in_the_callback_stops_the_sweep(tmp_path):
    out = tmp_path / "cb.h5"

    def boom(done, total):
        if done >= 100:
            raise RuntimeError("enough")

    with pytest.raises(RuntimeError, match="enough"):
        vsrobust.run(experiment("smoke.json"), out, block=50, progress=boom)
    info = vsrobust.results_info(out)
    assert info["rows"] == 100 and not info["complete"]
    assert vsrobust.run(experiment("smoke.json"), out, block=50, resume=True, progress=False)["trials"] == 200


def test_read_trials(smoke_cli):
    cols = vsrobust.read_trials(smoke_cli)
    spec = {c["name"]: c for c in vsrobust.columns()}
    with h5py.File(smoke_cli, "r") as f:
        assert set(cols) == set(f["trials"])
        for k, a in cols.items():
            assert a.shape == (200,), k
            stored = f["trials"][k][()]
            if k in ("status", "controller"):
                names = vsrobust.STATUS_NAMES if k == "status" else vsrobust.CONTROLLER_NAMES
                assert list(a) == [names[i] for i in stored]
            elif spec[k]["type"] == "uint8":
                assert a.dtype == np.bool_ and (a == (stored != 0)).all()
            else:
                assert a.dtype == np.dtype(spec[k]["type"]), k
                assert a.tobytes() == stored.tobytes(), k
    assert (cols["converged"] == (cols["status"] == "converged")).all()


def test_read_trials_as_a_dataframe(smoke_cli):
    pd = pytest.importorskip("pandas")
    df = vsrobust.read_trials(smoke_cli, as_frame=True)
    assert isinstance(df, pd.DataFrame) and len(df) == 200
    assert list(df["status"].cat.categories) == list(vsrobust.STATUS_NAMES)
    assert (df["converged"] == (df["status"] == "converged")).all()


def test_summarize_equals_the_clis(cli, smoke_cli):
    assert vsrobust.summarize(smoke_cli) == cli_json(cli, "summarize", smoke_cli, "--format", "json")
    assert (vsrobust.summarize(smoke_cli, by="k_v1", bins=4)
            == cli_json(cli, "summarize", smoke_cli, "--by", "k_v1", "--bins", "4", "--format", "json"))
    gated = vsrobust.summarize(smoke_cli, expect=["rate >= 0.9"])
    assert gated == cli_json(cli, "summarize", smoke_cli, "--expect", "rate >= 0.9", "--format", "json")
    with pytest.raises(vsrobust.ConfigError, match="^by = nothing: no such column"):
        vsrobust.summarize(smoke_cli, by="nothing")


def test_summarize_returns_the_kaplan_meier_settling_tables(smoke_cli):
    tables = vsrobust.summarize(smoke_cli)["controllers"]["quaternion"]
    row = tables["settling"]["rows"][0]
    assert row["settled"] + row["censored"] + row["never_settled"] == row["trials"] == 200
    curve = tables["settling_curve"]["rows"]
    assert sum(r["settled"] for r in curve) == row["settled"]
    p = [r["p_settled"] for r in curve]
    assert p == sorted(p) and all(lo <= x <= hi for x, (lo, hi) in
                                  zip(p, (r["p_settled_95"] for r in curve)))
    assert row["km_median"] == next(r["t"] for r in curve if r["p_settled"] >= 0.5)


def test_columns_equal_the_clis(cli):
    assert vsrobust.columns() == cli_json(cli, "columns", "--format", "json")
    assert vsrobust.schema() == cli_json(cli, "schema")


def test_wilson_interval_is_the_summarys(smoke_cli):
    s = vsrobust.summarize(smoke_cli)
    row = s["controllers"]["quaternion"]["overall"]["rows"][0]
    assert list(vsrobust.wilson_interval(row["converged"], row["trials"])) == row["wilson_95"]
    assert list(vsrobust.clopper_pearson_interval(row["converged"], row["trials"])) == row["clopper_pearson_95"]


def test_analysis_uses_the_module():
    import importlib.util
    import os
    from conftest import SRC
    spec = importlib.util.spec_from_file_location("vsresults", os.path.join(SRC, "analysis", "vsresults.py"))
    vsresults = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(vsresults)
    assert vsresults.vsrobust is vsrobust  # analysis/ reads through this module
    assert vsresults.wilson_interval is vsrobust.wilson_interval  # no copy of the formula
