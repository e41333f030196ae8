"""The ESTM (models/estm.ctc, docs/models.md sections 1 and 2) written in CasADi's SX, for the
side-by-side comparison of benches/casadi/compare.sh.

The equations are those of models/estm.ctc, term for term: the same kinematics, tyre forces,
Magic Formula dampers (models/magic_formula.ctc, full asymmetric form with the blow-off term)
and the nine implicit equations in (der(x), Fyh). The mass matrix is not inverted by hand:
the nine equations are linear in z = (der(x), Fyh), so CasADi builds A = dF/dz and
b = -F(z = 0) and solves `solve(A, b)` symbolically; f(x, u, p) is the first eight entries.

One choice of form, with identical values: the roll damper moment of an axle,
w (damper(w dphi) - damper(-w dphi)), is written with one switch on the sign of dphi instead of
one per damper (for dphi >= 0 the first damper is in rebound and the second in compression, and
the other way round for dphi < 0). Both forms give the same value everywhere; the difference is
only at dphi = 0, where CasADi's if_else differentiates the branch it takes: per damper it would
give 2 w^2 F_rebound'(0), while the true derivative (and the project's mean-of-one-sided rule,
docs/models.md section 2) is w^2 (F_rebound'(0) + F_compression'(0)), which the per-axle switch
gives exactly. Without it the equilibrium Jacobian would be a different linear model.

Usage (from compare.sh): python estm_casadi.py POINTFILE OUTDIR
writes OUTDIR/estm_casadi.c with the functions rhs(x, u, p) -> f (8) and
jacobian(x, u, p) -> densify(df/dx) (8 x 8, column-major), p in the order of the point file's
`names` line.
"""

import sys

import casadi as ca

G = 9.81


def read_names(path):
    """The parameter names, in the order of the point file's `names` line."""
    with open(path) as fp:
        for line in fp:
            words = line.split()
            if words and words[0] == "names":
                return words[1:]
    raise SystemExit(f"{path}: no `names` line")


def mf(x, B, C, D, R, K, Gb, H):
    """The Magic Formula damper force, models/magic_formula.ctc `fn mf`."""
    z = B * x - ca.atan(B * x)
    return D * ca.sin(C * ca.atan(B * x - R * z + K * ca.atan(B * x))) + D * Gb * ca.sign(
        z
    ) * ca.fabs(z) ** H


def build(names):
    """The CasADi functions rhs and jacobian, and the symbols (x, u, p)."""
    x = ca.SX.sym("x", 8)
    u = ca.SX.sym("u", 1)
    p = ca.SX.sym("p", len(names))
    P = {n: p[i] for i, n in enumerate(names)}
    vy1, r1, theta_h, dtheta_h, phi1, dphi1, phi2, dphi2 = ca.vertsplit(x)
    (delta_H,) = ca.vertsplit(u)
    xd = ca.SX.sym("xd", 8)
    Fyh = ca.SX.sym("Fyh")
    d_vy1, d_r1, d_theta_h, d_dtheta_h, d_phi1, d_dphi1, d_phi2, d_dphi2 = ca.vertsplit(xd)

    m1, m2, ms1, ms2 = P["m1"], P["m2"], P["ms1"], P["ms2"]
    Iz1, Iz2, Ixs1, Ixs2, Ixz1, Ixz2 = (P[k] for k in ("Iz1", "Iz2", "Ixs1", "Ixs2", "Ixz1", "Ixz2"))
    lf1, lr1, lh1, lf2, lr2, lh2 = (P[k] for k in ("lf1", "lr1", "lh1", "lf2", "lr2", "lh2"))
    h1, h2, w1, w2, c1, c2 = (P[k] for k in ("h1", "h2", "w1", "w2", "c1", "c2"))
    Cf1, Cr1, Cf2, Cr2 = P["Cf1"], P["Cr1"], P["Cf2"], P["Cr2"]
    ef1, er1, ef2, er2 = P["ef1"], P["er1"], P["ef2"], P["er2"]
    is_, vx = P["is"], P["vx"]

    def damper_set(axle, kind):
        return [P[f"d{axle}{kind}_{c}"] for c in "BCDRKGH"]

    def roll_damper_moment(axle, w, dphi):
        """w (damper(w dphi) - damper(-w dphi)), rebound for a damper velocity >= 0."""
        reb, comp = damper_set(axle, "r"), damper_set(axle, "c")
        pos = mf(w * dphi, *reb) - mf(-w * dphi, *comp)  # dphi >= 0
        neg = mf(w * dphi, *comp) - mf(-w * dphi, *reb)  # dphi < 0
        return w * ca.if_else(dphi >= 0, pos, neg)

    delta_w = delta_H / is_  # (11)
    r2 = r1 - dtheta_h  # (12)
    d_r2 = d_r1 - d_dtheta_h
    vy2 = vy1 - r1 * lh1 - r2 * lh2  # (13)
    d_vy2 = d_vy1 - d_r1 * lh1 - d_r2 * lh2
    ay1 = d_vy1 + vx * r1  # (15)
    ay2 = d_vy2 + vx * r1
    Fyf1 = Cf1 * (delta_w - vy1 / vx - r1 * lf1 / vx + ef1 * phi1)  # (4)
    Fyr1 = Cr1 * (-vy1 / vx + r1 * lr1 / vx + er1 * phi1)  # (5)
    Fyf2 = Cf2 * (-theta_h - vy2 / vx - r2 * lf2 / vx + ef2 * phi2)  # (9)
    Fyr2 = Cr2 * (-theta_h - vy2 / vx + r2 * lr2 / vx + er2 * phi2)  # (10)
    Md1 = roll_damper_moment(1, w1, dphi1)
    Md2 = roll_damper_moment(2, w2, dphi2)

    F = ca.vertcat(
        d_theta_h - dtheta_h,
        d_phi1 - dphi1,
        d_phi2 - dphi2,
        m1 * ay1 - ms1 * h1 * d_dphi1 - (Fyf1 + Fyr1 - Fyh),  # (1')
        Iz1 * d_r1 - Ixz1 * d_dphi1 - (Fyf1 * lf1 - Fyr1 * lr1 + Fyh * lh1),  # (2)
        Ixs1 * d_dphi1
        - Ixz1 * d_r1
        - (ms1 * ay1 * h1 + ms1 * G * h1 * phi1 - c1 * w1**2 * phi1 - Md1),  # (3)
        m2 * ay2 - ms2 * h2 * d_dphi2 - (Fyf2 + Fyr2 + Fyh),  # (6')
        Iz2 * d_r2 - Ixz2 * d_dphi2 - (Fyf2 * lf2 - Fyr2 * lr2 + Fyh * lh2),  # (7)
        Ixs2 * d_dphi2
        - Ixz2 * d_r2
        - (ms2 * ay2 * h2 + ms2 * G * h2 * phi2 - c2 * w2**2 * phi2 - Md2),  # (8)
    )
    z = ca.vertcat(xd, Fyh)
    A = ca.jacobian(F, z)  # the equations are linear in z: A depends on p only
    if ca.depends_on(A, ca.vertcat(x, u, z)):
        raise SystemExit("the ESTM's coefficient matrix depends on the state: not the model")
    b = -ca.substitute(F, z, ca.DM.zeros(9))
    sol = ca.solve(A, b)
    f = sol[0:8]
    # SX builds a new node for every call (atan(B x) twice in each `mf`); the project's
    # expression graph is hash-consed. CasADi's own common-subexpression elimination `cse`
    # gives its code generator the same sharing.
    J = ca.densify(ca.jacobian(f, x))
    rhs = ca.Function("rhs", [x, u, p], [ca.cse(f)], ["x", "u", "p"], ["f"])
    jac = ca.Function("jacobian", [x, u, p], [ca.cse(J)], ["x", "u", "p"], ["J"])
    return rhs, jac


def main():
    if len(sys.argv) != 3:
        raise SystemExit("usage: estm_casadi.py POINTFILE OUTDIR")
    names = read_names(sys.argv[1])
    rhs, jac = build(names)
    gen = ca.CodeGenerator("estm_casadi.c", {"with_header": False})
    gen.add(rhs)
    gen.add(jac)
    gen.generate(sys.argv[2].rstrip("/") + "/")
    print(
        f"CasADi {ca.__version__}: rhs {rhs.n_instructions()} instructions, "
        f"jac {jac.n_instructions()} instructions (SX algorithm size)"
    )


if __name__ == "__main__":
    main()
