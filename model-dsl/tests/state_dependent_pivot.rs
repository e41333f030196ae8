//! Unknowns whose only pivots are state dependent (`x * F`, `v * F`): the elimination divides
//! by a coefficient that depends on the state. The emitted code must compile, and the
//! right-hand side with the outputs must satisfy every original equation (checked at points
//! where the pivots do not vanish, against the equations written out by hand).

use nalgebra::SVector;

model_dsl::model! {
    /// Two unknowns, each entering only with state-dependent coefficients, and rows with
    /// derivatives in them.
    pub model Pivots {
        params { k }
        states { x, v }
        unknowns { F, G }
        der(x) == v + G;
        x * der(v) == F;
        v * F + G == -k * x;
        x * G == v * der(v) + F;
    }
}

model_dsl::model! {
    /// The pivot `x` also scales the derivative's row.
    pub model ScaledRow {
        params { k }
        states { x, v }
        unknowns { F }
        der(x) == v;
        x * der(v) + x * F == -k * x;
        x * F == v;
    }
}

#[test]
fn state_dependent_pivot_emits_code_that_solves_the_equations() {
    // Guards: a state-dependent pivot for an unknown (issue 9, item 4) compiles and is right.
    let u = SVector::<f64, 0>::zeros();
    for &(x0, v0, k) in &[(0.7, 0.3, 2.0), (-1.3, 0.45, 0.5), (2.0, -0.8, 3.0)] {
        let x = SVector::<f64, 2>::from([x0, v0]);
        let p = PivotsParams { k };
        let d = Pivots::rhs(&x, &u, &p);
        let y = Pivots::outputs(&x, &u, &p);
        let (dx, dv, f, g) = (d[0], d[1], y[0], y[1]);
        let residuals = [
            dx - (v0 + g),
            x0 * dv - f,
            v0 * f + g + k * x0,
            x0 * g - (v0 * dv + f),
        ];
        for (i, r) in residuals.iter().enumerate() {
            assert!(r.abs() < 1e-12, "Pivots at {x}: equation {i} off by {r}");
        }

        let p = ScaledRowParams { k };
        let d = ScaledRow::rhs(&x, &u, &p);
        let y = ScaledRow::outputs(&x, &u, &p);
        let residuals = [d[0] - v0, x0 * d[1] + x0 * y[0] + k * x0, x0 * y[0] - v0];
        for (i, r) in residuals.iter().enumerate() {
            assert!(r.abs() < 1e-12, "ScaledRow at {x}: equation {i} off by {r}");
        }
    }
}
