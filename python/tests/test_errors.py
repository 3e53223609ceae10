"""Bad configurations raise ConfigError with the CLI's message, before any work."""
import json
import os

import pytest

import vsrobust
from conftest import run_cli

BAD = [
    ({"gains": {"k_omega": -1}}, "/gains/k_omega", -1, "must be > 0"),
    ({"simulation": {"tmax": 3}}, "/simulation/tmax", None, 'unknown key; did you mean "t_max"?'),
    ({"trails": 10}, "/trails", None, 'unknown key; did you mean "trials"?'),
    ({"sampler": "sobbol"}, "/sampler", "sobbol", None),
    ({"calibration": {"alpha_scale": {"dist": "uniform", "min": 2, "max": 1}}}, "/calibration/alpha_scale", None,
     "min = 2 > max = 1: must have min <= max"),
    ({"simulation": {"dt": "abc"}}, "/simulation/dt", "abc", "must be a number"),
    ({"trials": 4, "expect": ["rate >= 0.5", 7]}, "/expect/1", 7, None),
]


def cli_message(cli, path, *args):
    code, out, err = run_cli(cli, *args, path, check=False)
    assert code == 2, (code, out, err)
    lines = [l for l in err.splitlines() if l.startswith("vsrobust: error: ")]
    assert len(lines) == 1, err
    return lines[0][len("vsrobust: error: "):]


@pytest.mark.parametrize("config,path,value,rule", BAD)
def test_the_message_is_the_clis(cli, tmp_path, config, path, value, rule):
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(config))
    expected = cli_message(cli, f, "validate")
    for call in (lambda c: vsrobust.validate(c), lambda c: vsrobust.simulate(c),
                 lambda c: vsrobust.conditions(c)):
        for given in (config, json.dumps(config), str(f), f):
            with pytest.raises(vsrobust.ConfigError) as e:
                call(given)
            assert str(e.value) == expected
            assert e.value.path == path
            if value is not None:
                assert e.value.value == value
            if rule is not None:
                assert e.value.rule == rule
            assert isinstance(e.value, vsrobust.InputError) and isinstance(e.value, ValueError)


def test_run_writes_nothing_for_a_bad_config(cli, tmp_path):
    out = tmp_path / "out.h5"
    f = tmp_path / "bad.json"
    f.write_text('{"gains": {"k_v1": 0}}')
    expected = cli_message(cli, f, "run", "-o", tmp_path / "cli.h5")
    with pytest.raises(vsrobust.ConfigError) as e:
        vsrobust.run(str(f), out, progress=False)
    assert str(e.value) == expected == "/gains/k_v1 = 0: must be > 0"
    assert not out.exists() and not (tmp_path / "cli.h5").exists()


def test_malformed_json_and_missing_files(cli, tmp_path):
    f = tmp_path / "malformed.json"
    f.write_text('{\n  "trials": 10,\n}\n')
    expected = cli_message(cli, f, "validate")
    with pytest.raises(vsrobust.ConfigError) as e:
        vsrobust.validate(f)
    assert str(e.value) == expected and "line 3" in expected
    with pytest.raises(vsrobust.ConfigError, match="cannot open the experiment file"):
        vsrobust.validate(tmp_path / "none.json")
    with pytest.raises(vsrobust.ConfigError, match=r'^paper-4: unknown preset; must be one of "paper-1"'):
        vsrobust.simulate("paper-4")


def test_a_value_that_is_not_json():
    with pytest.raises(TypeError, match="/gains/k_v1: cannot be given as JSON"):
        vsrobust.validate({"gains": {"k_v1": object()}})
    with pytest.raises(TypeError, match="config must be a dict"):
        vsrobust.validate(42)


def test_numpy_scalars_are_numbers():
    import numpy as np
    cfg = vsrobust.validate({"trials": np.int64(3), "gains": {"k_v1": np.float64(2.5)}})
    assert cfg["trials"] == 3 and cfg["gains"]["k_v1"] == 2.5


def test_validate_equals_the_clis(cli):
    from conftest import cli_json, experiment
    path = experiment("smoke.json")
    assert vsrobust.validate(path) == cli_json(cli, "validate", path)


def test_results_file_errors(tmp_path):
    with pytest.raises(vsrobust.FileError, match="no such file"):
        vsrobust.read_trials(tmp_path / "none.h5")
    (tmp_path / "text.h5").write_text("plain text")
    with pytest.raises(vsrobust.FileError, match="not an HDF5 file"):
        vsrobust.summarize(tmp_path / "text.h5")


# Hostile arguments (issue 28): each crashed the interpreter (SIGFPE, a stack overflow), was
# ignored or was silently changed before; now the CLI's validation, before any work.
SMALL = {"trials": 2, "simulation": {"t_max": 0.05, "dt": 0.01}}


@pytest.mark.parametrize("kwargs,message", [
    ({"block": 0}, "block = 0: must be >= 1 and <= 1048576"),
    ({"threads": 10**6}, "threads = 1000000: must be >= 0 and <= 4096"),
    ({"trials": 0}, "trials = 0: must be >= 1 and <= 1000000000"),
    ({"trials": 1.5}, "trials = 1.5: must be an integer"),
    ({"block": "8"}, "block = '8': must be an integer"),
])
def test_run_checks_every_argument_before_any_work(tmp_path, kwargs, message):
    out = tmp_path / "o.h5"
    with pytest.raises(vsrobust.ConfigError) as e:
        vsrobust.run(SMALL, out, progress=False, **kwargs)
    assert str(e.value).startswith(message)
    assert not out.exists() and not (tmp_path / "o.h5.tmp").exists()


def test_nested_values_are_bounded_like_json_text():
    cyclic = {"name": "x"}
    cyclic["gains"] = cyclic
    with pytest.raises(vsrobust.ConfigError, match="nested deeper than the 64 levels"):
        vsrobust.validate(cyclic)
    deep = []
    for _ in range(10**5):
        deep = [deep]
    with pytest.raises(vsrobust.ConfigError, match=r"^/name/0/0/.*: nested deeper than the 64"):
        vsrobust.validate({"name": deep})
    with pytest.raises(vsrobust.ConfigError, match="a string of 65537 bytes: longer than the 65536"):
        vsrobust.validate({"name": "a" * 65537})


def test_integers_are_not_rounded_and_lists_not_split(tmp_path):
    with pytest.raises(vsrobust.ConfigError, match=r"^trial = 1.5: must be an integer$"):
        vsrobust.simulate(SMALL, trial=1.5)
    with pytest.raises(vsrobust.ConfigError, match=r"^trial = 1.5: must be an integer$"):
        vsrobust.conditions(SMALL, trial=1.5)
    assert vsrobust.simulate(SMALL, trial=vsrobust._integer(1, "trial")).trial == 1
    with pytest.raises(vsrobust.ConfigError, match=r"^successes = 11: must be >= 0 and <= n = 10$"):
        vsrobust.wilson_interval(11, 10)
    with pytest.raises(vsrobust.ConfigError, match=r"^successes = -1: must be >= 0 and <= n = 10$"):
        vsrobust.clopper_pearson_interval(-1, 10)
    out = tmp_path / "o.h5"
    vsrobust.run(SMALL, out, progress=False)
    with pytest.raises(TypeError, match="^expect must be a list of strings, not str$"):
        vsrobust.summarize(out, expect="rate >= 0")
    assert "expectations" in vsrobust.summarize(out, expect=["rate >= 0"])["tables"]


def test_summarize_in_the_process_running_run(tmp_path):
    # From the progress callback, in the thread running the sweep, between committed blocks.
    out = tmp_path / "o.h5"
    seen = []

    def progress(done, total):
        if done:
            seen.append(vsrobust.summarize(out)["trials"])

    vsrobust.run({"trials": 4, "simulation": {"t_max": 0.05, "dt": 0.01}}, out, progress=progress,
                 block=2)
    assert seen == [2, 4]
