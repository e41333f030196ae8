"""Shared helpers: the `ctc` binary whose JSON the package must reproduce."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def ctc_binary() -> str:
    # CTC_BIN, else the workspace's debug build (CARGO_TARGET_DIR or target/).
    if "CTC_BIN" in os.environ:
        return os.environ["CTC_BIN"]
    target = os.environ.get("CARGO_TARGET_DIR", str(ROOT / "target"))
    return str(pathlib.Path(target) / "debug" / "ctc")


@pytest.fixture
def cli():
    """Runs `ctc ARGS --json` and returns (parsed stdout, stderr, status)."""

    def run(*args, json_out=True):
        argv = [ctc_binary(), *args] + (["--json"] if json_out else [])
        p = subprocess.run(argv, capture_output=True, text=True, cwd=ROOT)
        out = json.loads(p.stdout) if json_out and p.returncode == 0 else p.stdout
        return out, p.stderr, p.returncode

    return run
