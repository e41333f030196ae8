"""The package returns the CLI's JSON contract and raises the CLI's errors."""

import numpy as np
import pytest

import ctc_dynamics as ctc
from conftest import ROOT


def assert_same(py, cli, path="$"):
    # Equal structure; every number equal to the CLI's within 1e-12 (relative to its size).
    if isinstance(py, np.ndarray):
        want = np.asarray(cli, dtype=float)
        assert py.shape == want.shape, path
        assert np.all(np.abs(py - want) <= 1e-12 * np.maximum(1.0, np.abs(want))), path
    elif isinstance(py, dict):
        assert py.keys() == cli.keys(), path
        for k in py:
            assert_same(py[k], cli[k], f"{path}.{k}")
    elif isinstance(py, list):
        assert len(py) == len(cli), path
        for i, (a, b) in enumerate(zip(py, cli)):
            assert_same(a, b, f"{path}[{i}]")
    elif isinstance(py, float) and not isinstance(cli, bool):
        assert abs(py - cli) <= 1e-12 * max(1.0, abs(cli)), path
    else:
        assert py == cli, path


def test_critical_speed_equals_the_cli(cli):
    want, _, status = cli("critical", "estm", "--set", "m2=1500", "--range", "5:80")
    assert status == 0
    got = ctc.critical("estm", set={"m2": 1500}, range=(5.0, 80.0))
    assert_same(got, want)
    assert isinstance(got["critical"]["eigenvalue"], np.ndarray)


def test_analyze_point_equals_the_cli(cli):
    want, _, status = cli("analyze", "pacejka_stm", "--speeds", "2:40:20")
    assert status == 0
    got = ctc.analyze("pacejka_stm", speeds=(2.0, 40.0, 20))
    assert_same(got, want)
    assert got["points"][3]["eigenvalues"].shape == (4, 2)


def test_simulation_equals_the_cli(cli):
    args = ["estm", "--speed", "28", "--input", "steer-pulse:0.2:0.5", "--t-end", "20"]
    want, _, status = cli("simulate", *args)
    assert status == 0
    got = ctc.simulate("estm", speed=28.0, input="steer-pulse:0.2:0.5", t_end=20.0)
    assert_same(got, want)


def test_models_and_params_are_the_clis(cli):
    want, _, _ = cli("models")
    assert ctc.models() == want
    text, _, _ = cli("params", "estm", json_out=False)
    p = ctc.params("estm")
    estm = next(m for m in want if m["name"] == "estm")
    assert p["m2"] == 1880.0 and len(p) == len(estm["params"])
    # A parameter set as a dict is a complete --params file: the same result as the defaults.
    assert_same(ctc.critical("estm", params=p), cli("critical", "estm")[0])


def test_model_file_at_run_time(cli):
    path = str(ROOT / "models" / "estm.ctc")
    want, _, status = cli("critical", path)
    assert status == 0
    assert_same(ctc.critical(path), want)


@pytest.mark.parametrize(
    "call, args",
    [
        (lambda: ctc.critical("no_such_model"), ["critical", "no_such_model"]),
        (lambda: ctc.critical("estm", set={"m22": 1500}), ["critical", "estm", "--set", "m22=1500"]),
        (lambda: ctc.critical("estm", range=(80.0, 5.0)), ["critical", "estm", "--range", "80.0:5.0"]),
        (lambda: ctc.analyze("estm", speeds="10:60"), ["analyze", "estm", "--speeds", "10:60"]),
    ],
    ids=["unknown_model", "bad_set_name", "bad_range", "malformed_speeds"],
)
def test_bad_input_raises_the_clis_message(cli, call, args):
    _, stderr, status = cli(*args)
    assert status == 2
    with pytest.raises(ctc.CtcError) as e:
        call()
    assert isinstance(e.value, ValueError)
    assert f"error: {e.value}\n" == stderr
    assert e.value.exit_code == 2


def test_help_reads_like_the_cli_help(cli):
    text, _, _ = cli("critical", "--help", json_out=False)
    assert ctc.critical.__doc__.endswith(text)
    assert "--range <FROM:TO>" in ctc.critical.__doc__
