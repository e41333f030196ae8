//! Regression tests of issue 9 (items 1–4, naming and emission): models that once compiled to
//! wrong numbers, panicked, or emitted code that did not compile, each compiled with `model!`
//! and checked against values worked out by hand.

#![allow(non_snake_case)] // parameters named `E`, `Some`, `None`, `Ok`, `Err` on purpose

use ctc_runtime::Model;
use nalgebra::{SMatrix, SVector};

mod collide {
    model_dsl::model! {
        /// Issue 9 item 1, with the parameter `_t0` (now rejected) renamed `t0`: the emitted
        /// temporary is `__t0`, the parameter's local `_t0`, so neither shadows the other.
        pub model Collide {
            params { a, t0 }
            states { x, y }
            der(x) == sin(a) * y;
            der(y) == sin(a) * x + t0 * y;
        }
    }
}

/// Guards issue 9 item 1: a parameter named like an emitted temporary is not shadowed by it
/// (with `_t0`, `B[1][1]` was −sin(1) instead of −2). `_t0` itself is now rejected (UI case
/// `names/reserved_prefix_param`); `t0` is bound as `_t0`, exactly the old temporary's name,
/// so this fails again if temporaries ever leave the `__` namespace.
#[test]
fn param_named_t0_is_not_shadowed() {
    let p = collide::CollideParams { a: 1.0, t0: 2.0 };
    let b = collide::Collide::linear_matrix(&p);
    let s = 1f64.sin();
    assert_eq!(b, SMatrix::<f64, 2, 2>::new(0.0, -s, -s, -2.0));
    let f = collide::Collide::rhs(&SVector::from([0.5, -1.5]), &SVector::<f64, 0>::zeros(), &p);
    assert_eq!(f, SVector::from([s * -1.5, s * 0.5 + 2.0 * -1.5]));
}

#[allow(dead_code, non_camel_case_types)]
mod every_name {
    // Unit structs in the using module named like two parameters: a local pattern `Some` or
    // `None` would resolve to them (or to the prelude's variants) and not compile.
    pub struct Some;
    pub struct None;

    model_dsl::model! {
        /// Parameters named like the model, like the emitted function arguments (`p` used in
        /// a `require`, `x`, `u`), like the emitter's helpers and old temporaries (`m`, `r`,
        /// `dr`, `xd`, `t0`, `a`, `s`, `name`, `value`, `pairs`, `vals`, `i`, `out`) and like
        /// the prelude's variants; states `v` and `d_v` (the old emitted name of der(v) was
        /// `_d_v`) with a state-dependent mass matrix; an input and an unknown.
        pub model E {
            params {
                E, p, x, u, m, r, dr, xd, t0, a, s, name, value, pairs, vals, i, out,
                Some, None, Ok, Err,
            }
            states { v, d_v }
            inputs { w }
            unknowns { F }
            require p > 0, "p must be positive";
            require None >= 0, "None must be non-negative";
            der(d_v) == v;
            (E + d_v^2) * der(v) + F == -p * v - m * d_v + x * w;
            F == r * v + dr * Some + xd * None + t0 * Ok + Err * a + s * name + value * pairs
                + vals * i + out * u;
        }
    }
}

/// The parameters of `every_name::E`, in declaration order: 1.5, 2, 2.5, ...
fn every_name_params() -> every_name::EParams {
    every_name::EParams::from_array(std::array::from_fn(|k| 1.5 + 0.5 * k as f64))
}

/// Guards issue 9 item 4 (names): parameters named `p` (in a `require`, once emitted as `p.p`),
/// `E` like the model, `Some`/`None`/`Ok`/`Err`, and every emitted local name, and states `v`,
/// `d_v` with a state-dependent mass: the model compiles and gives the hand-computed numbers.
#[test]
fn params_named_like_emitted_locals_compile_and_evaluate() {
    use every_name::{E, EParams};
    let q = every_name_params();
    assert_eq!((q.E, q.p, q.Err), (1.5, 2.0, 11.5));
    let (vv, dv, w) = (0.3, -0.7, 0.4);
    let (xs, us) = (SVector::from([vv, dv]), SVector::from([w]));
    let force = q.r * vv
        + q.dr * q.Some
        + q.xd * q.None
        + q.t0 * q.Ok
        + q.Err * q.a
        + q.s * q.name
        + q.value * q.pairs
        + q.vals * q.i
        + q.out * q.u;
    let dvdt = (-q.p * vv - q.m * dv + q.x * w - force) / (q.E + dv * dv);
    let f = E::rhs(&xs, &us, &q);
    assert!((f[0] - dvdt).abs() <= 1e-12 * dvdt.abs(), "{f} vs {dvdt}");
    assert_eq!(f[1], vv);
    let y = E::outputs(&xs, &us, &q);
    assert!((y[0] - force).abs() <= 1e-12 * force.abs());
    // The Jacobian of the state-dependent-mass model against central differences.
    let j = E::jacobian(&xs, &us, &q);
    for c in 0..2 {
        let h = 1e-6;
        let mut xp = xs;
        let mut xm = xs;
        xp[c] += h;
        xm[c] -= h;
        let fd = (E::rhs(&xp, &us, &q) - E::rhs(&xm, &us, &q)) / (2.0 * h);
        for row in 0..2 {
            assert!(
                (j[(row, c)] - fd[row]).abs() <= 1e-6 * (1.0 + fd[row].abs()),
                "∂f{row}/∂x{c}: {} vs {}",
                j[(row, c)],
                fd[row]
            );
        }
    }
    // `require p > 0` reads the parameter `p`, not a field of the argument `p`.
    assert_eq!(q.validate(), Ok(()));
    let bad = EParams { p: -1.0, ..q };
    let err = bad.validate().expect_err("p = -1 violates p > 0");
    assert_eq!((err.param, err.value, err.condition), ("p", -1.0, "p > 0"));
    let bad = EParams { None: -2.0, ..q };
    assert_eq!(bad.validate().map_err(|e| e.param), Err("None"));
    assert_eq!(EParams::index_of("None"), Option::Some(18));
    assert_eq!(E.info().params[0].name, "E");
}

mod big_power {
    model_dsl::model! {
        /// Integer powers beyond `i32` (issue 9 item 2).
        pub model BigPower {
            params { k }
            states { x, y }
            der(x) == x^-10000000000;
            der(y) == k * y^10000000000;
        }
    }
}

/// Guards issue 9 item 2: `x^-10000000000` was emitted as `1.0 / x.powi(2147483647)` (the
/// exponent truncated to `i32`), giving −1 instead of 1 at `x = −1`.
#[test]
fn integer_power_beyond_i32_is_not_truncated() {
    use big_power::{BigPower, BigPowerParams};
    let p = BigPowerParams { k: 1.0 };
    let u = SVector::<f64, 0>::zeros();
    let f = BigPower::rhs(&SVector::from([-1.0, -1.0]), &u, &p);
    assert_eq!(f, SVector::from([1.0, 1.0]));
    // Near 1, (1 + 1e-10)^(-1e10) ≈ 1/e and (1 - 1e-10)^(1e10) ≈ 1/e; the truncated exponent
    // 2147483647 gave about e^(-0.215).
    let (x, y) = (1.0 + 1e-10, 1.0 - 1e-10);
    let f = BigPower::rhs(&SVector::from([x, y]), &u, &p);
    assert_eq!(f, SVector::from([x.powf(-1e10), y.powf(1e10)]));
    assert!((f[0] - (-1f64).exp()).abs() < 1e-5, "{}", f[0]);
    // d/dx x^-1e10 = -1e10 x^(-1e10 - 1): at x = -1 (odd exponent) that is 1e10.
    let j = BigPower::jacobian(&SVector::from([-1.0, 0.5]), &u, &p);
    assert_eq!(j[(0, 0)], 1e10);
}

mod unit_rows {
    model_dsl::model! {
        /// Every row of `A` a unit row (issue 9 item 3).
        pub model E { params { k } states { x } der(x) == -k * x; }
    }
}

/// Guards issue 9 item 3: `E::rhs` panicked in `solve_mass` (a 0 × 0 LU) when every row of
/// the mass matrix is a unit row.
#[test]
fn model_with_only_unit_rows_evaluates() {
    use unit_rows::{E, EParams};
    let p = EParams { k: 3.0 };
    let (x, u) = (SVector::from([2.0]), SVector::<f64, 0>::zeros());
    assert_eq!(E::rhs(&x, &u, &p)[0], -6.0);
    assert_eq!(E::jacobian(&x, &u, &p)[(0, 0)], -3.0);
    let mut out = [0.0];
    E.rhs(&[2.0], &[], &[3.0], &mut out);
    assert_eq!(out, [-6.0]);
}

mod input_times_state {
    model_dsl::model! {
        /// An input multiplying a state (issue 9 item 4).
        pub model Gain {
            params { k, m }
            states { x, y }
            inputs { F }
            der(x) == F * x - k * x;
            m * der(y) == F * (x + y) + 2 * y;
        }
    }
}

/// Guards issue 9 item 4: in `der(x) == F * x` with an input `F`, `linear_matrix` referenced
/// `F` (so the model did not compile); the term belongs to `V(x, u)`, and `B = B(p)`.
#[test]
fn input_times_state_is_in_the_remainder() {
    use input_times_state::{Gain, GainParams};
    let p = GainParams { k: 0.5, m: 2.0 };
    let b = Gain::linear_matrix(&p);
    assert_eq!(b, SMatrix::<f64, 2, 2>::new(0.5, 0.0, 0.0, -2.0));
    let (x, u) = (SVector::from([0.3, -0.2]), SVector::from([4.0]));
    assert_eq!(
        Gain::nonlinear(&x, &u, &p),
        SVector::from([4.0 * 0.3, 4.0 * (0.3 - 0.2)])
    );
    let f = Gain::rhs(&x, &u, &p);
    let expected = [
        4.0 * 0.3 - 0.5 * 0.3,
        (4.0 * (0.3 - 0.2) + 2.0 * -0.2) / 2.0,
    ];
    for (a, e) in f.iter().zip(expected) {
        assert!((a - e).abs() <= 1e-15, "{f}");
    }
    let j = Gain::jacobian(&x, &u, &p);
    assert_eq!(j, SMatrix::<f64, 2, 2>::new(3.5, 0.0, 2.0, 3.0));
    let ju = Gain::input_jacobian(&x, &u, &p);
    assert!(
        (ju[0] - 0.3).abs() <= 1e-15 && (ju[1] - 0.05).abs() <= 1e-15,
        "{ju}"
    );
}

mod literal_base {
    model_dsl::model! {
        /// A number raised to a parameter (`2 ^ m`, `(-2) ^ m`): no constant to fold, so the
        /// emitted power's receiver is a literal.
        pub model LiteralBase {
            params { m }
            states { x }
            der(x) == 2 ^ m * x - (-2) ^ m + 1 / 2 ^ m;
        }
    }
}

/// Guards fuzz cases 519 and 562 (seed 20240909: `1 / 2 ^ m` in a kinetic energy): a literal
/// base of `powf` was emitted untyped, `2.0.powf(m)`, which does not compile ("can't call
/// method `powf` on ambiguous numeric type `{float}`"); it is now `2f64.powf(m)`.
#[test]
fn literal_base_raised_to_a_parameter_compiles() {
    let p = literal_base::LiteralBaseParams { m: 3.0 };
    let f = literal_base::LiteralBase::rhs(&SVector::from([1.0]), &SVector::<f64, 0>::zeros(), &p);
    assert_eq!(f, SVector::from([8.0 + 8.0 + 0.125]));
}
