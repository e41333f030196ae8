"""The FMUs of `ctc fmu` checked by FMPy (docs/fmu.md, "What CI checks"); run by .ci/run.

    python fmpy_check.py CTC_BINARY WORKDIR

For every shipped model and FMI 2 and 3: `fmpy.validation.validate_fmu` reports no problems
(and for Model Exchange or Co-Simulation alone, on one model).
For the ESTM (both FMI versions): `fmpy.simulate_fmu` under the steering pulse (0.2 rad for
0.5 s at 28 m/s, 20 s) matches the trajectory of `ctc simulate` to 1e-6 in every state at every
sample, for Model Exchange (FMPy's CVode) and Co-Simulation (the FMU's own integrator); a
source-only copy of the FMU compiled by FMPy (`fmpy.build.build_platform_binary`, the CMake
build that replaced `fmpy.util.compile_platform_binary` in FMPy 0.3.2x) gives the same
Co-Simulation result; and a parameter set through its start value (m2 = 1500) changes the
result as `ctc simulate --set m2=1500` does. Every check prints one line; any failure exits 1.
The last line is `N passed, M failed`.
"""

import csv
import json
import os
import subprocess
import sys
import time
import zipfile

import numpy as np
from fmpy import extract, simulate_fmu
from fmpy.build import build_platform_binary
from fmpy.validation import validate_fmu

TOL = 1e-6
SPEED = 28.0
AMP, DURATION, T_END, DT = 0.2, 0.5, 20.0, 0.01

ctc, work = sys.argv[1], sys.argv[2]
os.makedirs(work, exist_ok=True)
passed, failed = 0, 0


def check(name, ok, detail=""):
    global passed, failed
    if ok:
        passed += 1
    else:
        failed += 1
    print(f"{'ok  ' if ok else 'FAIL'} {name}{': ' + detail if detail else ''}", flush=True)


def run(*args):
    return subprocess.run([ctc, *args], check=True, capture_output=True, text=True).stdout


def build(model, fmi, extra=()):
    path = os.path.join(work, f"{model}_fmi{fmi}.fmu")
    info = json.loads(run("fmu", model, "--out", path, "--fmi", str(fmi), "--json", *extra))
    assert info["path"] == path and info["fmi"] == fmi, info
    return path, info


def reference(extra=()):
    """`ctc simulate`'s trajectory: times and states (from its --out trajectory.csv)."""
    out = os.path.join(work, "sim-" + "-".join(extra).replace("=", "_") if extra else "sim")
    run("simulate", "estm", "--speed", str(SPEED), "--input", f"steer-pulse:{AMP}:{DURATION}",
        "--t-end", str(T_END), "--dt", str(DT), "--out", out, *extra)
    with open(os.path.join(out, "trajectory.csv")) as f:
        rows = list(csv.DictReader(f))
    return rows


def compare(rows, res, states):
    """The largest state difference at the reference's sample times (every one must exist)."""
    t = res["time"]
    worst = 0.0
    for r in rows:
        tr = float(r["t"])
        i = int(np.argmin(np.abs(t - tr)))
        if abs(t[i] - tr) > 1e-9:
            return float("inf")
        for s in states:
            worst = max(worst, abs(res[s][i] - float(r[s])))
    return worst


def simulate(fmu, kind, start=None):
    sig = np.array([(0.0, AMP), (DURATION, AMP), (DURATION, 0.0), (T_END, 0.0)],
                   dtype=[("time", float), ("delta_H", float)])
    values = {"vx": SPEED}
    values.update(start or {})
    return simulate_fmu(fmu, fmi_type=kind, stop_time=T_END, output_interval=DT,
                        start_values=values, input=sig, output=STATES + OUTPUTS,
                        relative_tolerance=1e-10 if kind == "ModelExchange" else None)


models = [m["name"] for m in json.loads(run("models", "--json"))]
check("ctc models lists the shipped models", len(models) >= 5, ", ".join(models))

for fmi in (2, 3):
    for model in models:
        path, _ = build(model, fmi)
        problems = validate_fmu(path)
        check(f"validate_fmu {model} FMI {fmi}", problems == [], "; ".join(problems))
    for kind in ("me", "cs"):
        path = os.path.join(work, f"pacejka_stm_fmi{fmi}_{kind}.fmu")
        run("fmu", "pacejka_stm", "--out", path, "--fmi", str(fmi), "--kind", kind)
        problems = validate_fmu(path)
        check(f"validate_fmu pacejka_stm FMI {fmi} --kind {kind}", problems == [],
              "; ".join(problems))

rows = reference()
# The ESTM's states as `ctc models --json` lists them, and the outputs after them in the FMU
# and in the trajectory: the eliminated hitch force Fyh and the named ay1, ay2, r2.
STATES = next(m for m in json.loads(run("models", "--json")) if m["name"] == "estm")["states"]
OUTPUTS = ["Fyh", "ay1", "ay2", "r2"]
rows_m2 = reference(("--set", "m2=1500"))
for fmi in (2, 3):
    path, info = build("estm", fmi)
    check(f"FMI {fmi} states are the model's", info["states"] == STATES, str(info["states"]))
    for kind in ("ModelExchange", "CoSimulation"):
        t0 = time.time()
        res = simulate(path, kind)
        err = compare(rows, res, STATES)
        check(f"FMI {fmi} {kind} steering pulse matches ctc simulate to {TOL}", err <= TOL,
              f"max |dx| = {err:.3g} over {len(rows)} samples ({time.time() - t0:.2f} s)")
        # The outputs (the hitch force in N, the accelerations, the trailer yaw rate) to 1e-6
        # of each one's largest magnitude. They depend on the input directly (through der()),
        # so at the pulse's end they have two values (before and after the jump) and the two
        # tools sample different sides: that instant is left out.
        smooth = [r for r in rows if abs(float(r["t"]) - DURATION) > 1e-9]
        for y in OUTPUTS:
            scale = max(abs(float(r[y])) for r in rows)
            err = compare(smooth, res, [y]) / scale
            check(f"FMI {fmi} {kind} output {y} matches ctc simulate to {TOL} relative",
                  err <= TOL, f"max |d{y}| / max |{y}| = {err:.3g}")
        res = simulate(path, kind, {"m2": 1500.0})
        err = compare(rows_m2, res, STATES)
        moved = compare(rows, res, STATES)
        check(f"FMI {fmi} {kind} start value m2=1500 matches --set m2=1500",
              err <= TOL and moved > 100 * TOL,
              f"max |dx| = {err:.3g}; differs from the default by {moved:.3g}")
    # A source-only copy, compiled by FMPy.
    src = os.path.join(work, f"estm_fmi{fmi}_sources.fmu")
    with zipfile.ZipFile(path) as zi, zipfile.ZipFile(src, "w", zipfile.ZIP_DEFLATED) as zo:
        for item in zi.infolist():
            if not item.filename.startswith("binaries/"):
                zo.writestr(item, zi.read(item.filename))
    unzipped = extract(src, unzipdir=os.path.join(work, f"estm_fmi{fmi}_sources"))
    t0 = time.time()
    build_platform_binary(unzipped)
    built = time.time() - t0
    res = simulate(unzipped, "CoSimulation")
    err = compare(rows, res, STATES)
    check(f"FMI {fmi} source-only FMU built by FMPy matches ctc simulate to {TOL}", err <= TOL,
          f"max |dx| = {err:.3g} (build {built:.1f} s)")

print(f"fmpy: {passed} passed, {failed} failed")
sys.exit(1 if failed else 0)
