"""ctc_dynamics: stability analysis of car-trailer combinations from Python.

One function per command of the ``ctc`` command line (``models``, ``params``, ``analyze``,
``critical``, ``sweep``, ``map``, ``simulate``, ``cycles``), keyword arguments named like its
flags (``--t-end`` is ``t_end``). Each runs the command line's own flag checks, analysis and
JSON rendering in-process (the GIL is released meanwhile) and returns the JSON contract of
``ctc COMMAND --json`` (docs/json.md) as dicts, every list of numbers a NumPy array. Bad input
raises :class:`CtcError` with the message ``ctc`` prints.

A model is a shipped model's name (``models()``) or a path ending in ``.ctc`` (loaded at run
time). ``params=`` is a complete parameter set: a dict (as ``params(MODEL)`` returns) or the
path of a TOML file; ``set=`` overrides single parameters, ``{"m2": 1500}``.
"""

from __future__ import annotations

import json
import os
import tempfile
import tomllib
from typing import Any

import numpy as np

from . import _native

__all__ = [
    "CtcError",
    "models",
    "params",
    "analyze",
    "critical",
    "sweep",
    "map",
    "simulate",
    "cycles",
]
__version__ = _native.__version__


class CtcError(ValueError):
    """A command failed: ``args[0]`` is the message ``ctc`` prints after ``error:``, and
    ``exit_code`` its exit status (2: bad input, 1: the analysis failed numerically)."""

    def __init__(self, message: str, exit_code: int = 2) -> None:
        super().__init__(message)
        self.exit_code = exit_code


def _number(v: Any) -> str:
    # repr of a float is its shortest round-trip form, so the command line reads the same value.
    if isinstance(v, bool):
        raise TypeError(f"expected a number, got {v!r}")
    return repr(float(v)) if isinstance(v, float) else str(v)


def _spec(v: Any) -> str:
    """A ``FROM:TO[:N]`` (or ``NAME:FROM:TO:N``) flag from a tuple, or a string as given."""
    if isinstance(v, str):
        return v
    return ":".join(x if isinstance(x, str) else _number(x) for x in v)


def _assignments(v: Any) -> list[str]:
    """``NAME=VALUE`` strings from a dict (or an iterable of strings)."""
    if isinstance(v, dict):
        return [f"{k}={_number(x)}" for k, x in v.items()]
    if isinstance(v, str):
        return [v]
    return list(v)


def _toml(values: dict) -> str:
    return "".join(f"{k} = {_number(float(x))}\n" for k, x in values.items())


def _run(command: str, args: list[str]) -> str:
    status, text = getattr(_native, command)(args)
    if status != 0:
        raise CtcError(text, status)
    return text


def _model_args(model, params, set, files: list) -> list[str]:
    args = [] if model is None else [os.fspath(model)]
    if params is not None:
        if isinstance(params, dict):
            f = tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False)
            with f:
                f.write(_toml(params))
            files.append(f.name)
            params = f.name
        args += ["--params", os.fspath(params)]
    for a in _assignments(set or ()):
        args += ["--set", a]
    return args


def _arrays(v: Any) -> Any:
    """The JSON value with every non-empty list of numbers (or of equal-length lists of
    numbers, e.g. eigenvalues ``[re, im]``) as a float NumPy array."""
    if isinstance(v, dict):
        return {k: _arrays(x) for k, x in v.items()}
    if isinstance(v, list):
        if v and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
            return np.array(v, dtype=float)
        items = [_arrays(x) for x in v]
        if (
            items
            and all(isinstance(x, np.ndarray) and x.ndim == 1 for x in items)
            and len({x.shape for x in items}) == 1
        ):
            return np.stack(items)
        return items
    return v


def _command(command: str, model, params, set, flags: list[str]) -> Any:
    files: list[str] = []
    try:
        args = _model_args(model, params, set, files) + flags + ["--json"]
        return _arrays(json.loads(_run(command, args)))
    finally:
        for f in files:
            os.unlink(f)


def _flag(name: str, value: Any) -> list[str]:
    if value is None:
        return []
    if isinstance(value, (tuple, list)) and not isinstance(value, str):
        value = _spec(value)
    elif not isinstance(value, str):
        value = _number(value)
    return [name, value]


def models() -> list[dict]:
    return json.loads(_run("models", ["--json"]))


def params(model: str) -> dict:
    return tomllib.loads(_run("params", [os.fspath(model)]))


def analyze(model=None, *, params=None, set=None, speeds=None, speed=None) -> dict:
    return _command(
        "analyze", model, params, set, _flag("--speeds", speeds) + _flag("--speed", speed)
    )


def critical(model=None, *, params=None, set=None, range=None) -> dict:
    return _command("critical", model, params, set, _flag("--range", range))


def sweep(model=None, *, params=None, set=None, param, values, range=None) -> dict:
    flags = _flag("--param", param) + _flag("--values", values) + _flag("--range", range)
    return _command("sweep", model, params, set, flags)


def map(model=None, *, params=None, set=None, x, y, variant=None) -> dict:
    flags = _flag("--x", x) + _flag("--y", y)
    for v in variant or ():
        flags += ["--variant", v if isinstance(v, str) else ",".join(_assignments(v))]
    return _command("map", model, params, set, flags)


def simulate(
    model=None, *, params=None, set=None, speed=None, x0=None, input=None, t_end=None, dt=None
) -> dict:
    flags = _flag("--speed", speed)
    for a in _assignments(x0 or ()):
        flags += ["--x0", a]
    flags += _flag("--input", input) + _flag("--t-end", t_end) + _flag("--dt", dt)
    return _command("simulate", model, params, set, flags)


def cycles(
    model=None, *, params=None, set=None, range=None, state=None, max_points=None,
    max_amplitude=None,
) -> dict:
    flags = (
        _flag("--range", range)
        + _flag("--state", state)
        + _flag("--max-points", max_points)
        + _flag("--max-amplitude", max_amplitude)
    )
    return _command("cycles", model, params, set, flags)


_PYTHON_NOTE = """
In Python: ctc_dynamics.{name}({sig}) returns the JSON object of `ctc {name} --json` as a
dict (lists of numbers as NumPy arrays) and raises CtcError with ctc's message on bad input.
Keyword arguments are the flags below (`--t-end` is t_end); a range or grid is a tuple
(5.0, 80.0) or the string "5:80"; set= and x0= take dicts, params= a dict or a TOML path.

The command line's help:

"""

_SIGNATURES = {
    "models": "",
    "params": "model",
    "analyze": "model, *, params, set, speeds, speed",
    "critical": "model, *, params, set, range",
    "sweep": "model, *, params, set, param, values, range",
    "map": "model, *, params, set, x, y, variant",
    "simulate": "model, *, params, set, speed, x0, input, t_end, dt",
    "cycles": "model, *, params, set, range, state, max_points, max_amplitude",
}

for _name, _sig in _SIGNATURES.items():
    _f = globals()[_name]
    _f.__doc__ = _PYTHON_NOTE.format(name=_name, sig=_sig) + _native.help_text(_name)
del _name, _sig, _f
