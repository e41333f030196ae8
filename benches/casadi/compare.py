"""Checks and timing of benches/casadi/compare.sh (which builds everything and calls this).

1. Same model: at the timing point, CasADi's compiled rhs and Jacobian equal the project's
   (ctc_models::estm::Estm) to 1e-12 relative, entry by entry; at the equilibrium x = 0, u = 0
   for a few speeds, the eigenvalues of CasADi's Jacobian equal those of
   `ctc analyze estm --speed V --json` to 1e-9 relative. Any difference: exit 1, loudly.
2. Timing: the C driver (CasADi's code) and the Rust timing program alternate ROUNDS times in
   this one run, each timing rhs and Jacobian with the same call count and repeats; the medians
   over rounds and their ratios (project / CasADi) are printed for the unprepared
   (`Estm::rhs(x, u, p)`) and the prepared (`Estm::prepare(&p).rhs(x, u)`, issue 16) project
   paths, the last line being exactly `rhs ratio R, jacobian ratio J`, for the prepared path.

Usage: python compare.py --driver D --lib L --rust R --ctc C --point P --work DIR
       [--rounds 3] [--calls 20000] [--repeats 51]
"""

import argparse
import json
import statistics
import subprocess
import sys

import numpy as np

SPEEDS = [10.0, 20.0, 30.0, 40.0]  # m/s: below and above the critical speed (31.4 m/s)
RHS_TOL = 1e-12
EIG_TOL = 1e-9


def run(cmd):
    out = subprocess.run(cmd, check=False, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"FAILED: {' '.join(cmd)} (exit {out.returncode}):\n{out.stderr}")
    return out.stdout


def records(text):
    """`key v1 v2 ...` lines as {key: [floats]} (the names line kept as strings)."""
    out = {}
    for line in text.splitlines():
        words = line.split()
        if not words:
            continue
        out[words[0]] = words[1:] if words[0] == "names" else [float(w) for w in words[1:]]
    return out


def write_point(path, names, x, u, p):
    with open(path, "w") as fp:
        fp.write("names " + " ".join(names) + "\n")
        for key, v in (("x", x), ("u", u), ("p", p)):
            fp.write(key + " " + " ".join(repr(float(a)) for a in v) + "\n")


def max_rel(a, b):
    """The largest entry-wise |a - b| / max(|a|, |b|) (0 where both are 0)."""
    a, b = np.asarray(a), np.asarray(b)
    scale = np.maximum(np.abs(a), np.abs(b))
    diff = np.abs(a - b)
    return float(np.max(np.where(scale > 0, diff / np.where(scale > 0, scale, 1.0), 0.0)))


def match_eigenvalues(a, b):
    """The largest |a_i - b_pi(i)| / |b_pi(i)| over a greedy nearest-neighbour matching."""
    b = list(b)
    worst = 0.0
    for z in a:
        k = min(range(len(b)), key=lambda i: abs(b[i] - z))
        worst = max(worst, abs(b[k] - z) / max(abs(b[k]), 1e-300))
        b.pop(k)
    return worst


def ctc_eigenvalues(ctc, speed):
    """The eigenvalues `ctc analyze estm --speed V --json` reports at speed V."""
    doc = json.loads(run([ctc, "analyze", "estm", "--speed", repr(speed), "--json"]))
    found = []

    def walk(node):
        if isinstance(node, dict):
            if "eigenvalues" in node:
                found.append(node["eigenvalues"])
            for v in node.values():
                walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)

    walk(doc)
    if len(found) != 1:
        sys.exit(f"FAILED: expected one `eigenvalues` list in ctc's JSON, found {len(found)}")
    return [complex(re, im) for re, im in found[0]]


def check(args):
    """The same-model checks; returns True if every one passed."""
    ok = True
    pt = records(open(args.point).read())
    cas = records(run([args.driver, args.lib, "eval", args.point]))
    rs = records(run([args.rust, "eval", args.point]))
    for key in ("rhs", "jacobian"):
        err = max_rel(cas[key], rs[key])
        good = err <= RHS_TOL
        ok &= good
        print(
            f"check {key:8} at the timing point: max relative difference {err:.3e} "
            f"(tolerance {RHS_TOL:g}) {'ok' if good else 'MISMATCH'}"
        )
    ivx = pt["names"].index("vx")
    for speed in SPEEDS:
        p = list(pt["p"])
        p[ivx] = speed
        eq = f"{args.work}/equilibrium_{speed:g}.txt"
        write_point(eq, pt["names"], [0.0] * 8, [0.0], p)
        cas_j = np.array(records(run([args.driver, args.lib, "eval", eq]))["jacobian"])
        rs_j = np.array(records(run([args.rust, "eval", eq]))["jacobian"])
        cas_eig = np.linalg.eigvals(cas_j.reshape(8, 8, order="F"))
        ctc_eig = ctc_eigenvalues(args.ctc, speed)
        err = match_eigenvalues(cas_eig, ctc_eig)
        jerr = max_rel(cas_j, rs_j)
        good = err <= EIG_TOL and len(ctc_eig) == 8
        ok &= good
        lead = max(cas_eig, key=lambda z: z.real)
        print(
            f"check eigenvalues at x = 0, u = 0, vx = {speed:g} m/s: max relative difference "
            f"{err:.3e} (tolerance {EIG_TOL:g}) {'ok' if good else 'MISMATCH'}; "
            f"rightmost {lead.real:.6f}{lead.imag:+.6f}i; "
            f"Jacobians differ by at most {jerr:.3e} relative"
        )
    return ok


def timing(args):
    rows = []
    for k in range(args.rounds):
        t = str(args.calls), str(args.repeats)
        cas = records(run([args.driver, args.lib, "time", args.point, *t]))
        rs = records(run([args.rust, "time", args.point, *t]))
        row = (
            cas["rhs_ns"][0],
            rs["rhs_ns"][0],
            rs["rhs_prepared_ns"][0],
            cas["jacobian_ns"][0],
            rs["jacobian_ns"][0],
            rs["jacobian_prepared_ns"][0],
        )
        rows.append(row)
        print(
            f"round {k + 1}: CasADi rhs {row[0]:8.1f} ns, jacobian {row[3]:8.1f} ns | "
            f"project rhs {row[1]:8.1f} ns, jacobian {row[4]:8.1f} ns | "
            f"prepared rhs {row[2]:8.1f} ns, jacobian {row[5]:8.1f} ns | "
            f"ratios unprepared {row[1] / row[0]:.3f}, {row[4] / row[3]:.3f}, "
            f"prepared {row[2] / row[0]:.3f}, {row[5] / row[3]:.3f}"
        )
    med = [statistics.median(r[i] for r in rows) for i in range(6)]
    print(
        f"median over {args.rounds} rounds ({args.calls} calls x {args.repeats} repeats each): "
        f"CasADi rhs {med[0]:.1f} ns, jacobian {med[3]:.1f} ns | "
        f"project rhs {med[1]:.1f} ns, jacobian {med[4]:.1f} ns | "
        f"prepared rhs {med[2]:.1f} ns, jacobian {med[5]:.1f} ns"
    )
    print(
        f"unprepared: rhs ratio {med[1] / med[0]:.3f}, jacobian ratio {med[4] / med[3]:.3f}"
    )
    print(f"rhs ratio {med[2] / med[0]:.3f}, jacobian ratio {med[5] / med[3]:.3f}")


def main():
    ap = argparse.ArgumentParser()
    for name in ("driver", "lib", "rust", "ctc", "point", "work"):
        ap.add_argument(f"--{name}", required=True)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--calls", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=51)
    args = ap.parse_args()
    if args.rounds < 3:
        sys.exit("at least 3 rounds (alternations) are needed")
    if not check(args):
        sys.exit("FAILED: CasADi's model and the project's differ (see the MISMATCH lines)")
    timing(args)


if __name__ == "__main__":
    main()
