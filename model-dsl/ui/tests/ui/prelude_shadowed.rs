// Checks that the emitted code is fully qualified: it compiles, and runs, in a module that
// shadows the prelude's `Result`, `Option`, `Some`, `None`, `Ok`, `Err`, `Vec`, `Box` and `String`.

#[allow(dead_code, non_camel_case_types)]
mod shadowed {
    pub struct Result;
    pub struct Option;
    pub struct Some;
    pub struct None;
    pub struct Ok;
    pub struct Err;
    pub struct Vec;
    pub struct Box;
    pub struct String;

    model_dsl::model! {
        /// A car-trailer toy with a parameter speed, an input, an unknown, a `fn` with an `if`,
        /// a `const`, a `require` and a state group, so that every part of the emitter runs.
        pub model Shadowed {
            params { m, c, k, d_pos, d_neg, V }
            speed V;
            const half = 0.5;
            states { x, v }
            group all { x, v }
            inputs { u }
            unknowns { F }

            require m > 0, "the mass must be positive";

            fn damper(s) {
                if s >= 0 { d_pos * s } else { d_neg * s }
            }

            let spring = k * x + half * c * sin(x);

            der(x) == v;
            m * der(v) == -spring - damper(v) + F;
            F == u * V;
        }
    }
}

fn main() {
    use ctc_runtime::Model;
    let p = shadowed::ShadowedParams::from_array([2.0, 1.0, 3.0, 0.5, 0.25, 10.0]);
    let x = ctc_runtime::nalgebra::SVector::<f64, 2>::new(0.1, -0.2);
    let u = ctc_runtime::nalgebra::SVector::<f64, 1>::new(0.3);
    let f = shadowed::Shadowed::rhs(&x, &u, &p);
    // m v' = -(k x + c/2 sin x) - d(v) + u V, with v < 0 on the negative branch.
    let expected = (-(3.0 * 0.1 + 0.5 * 1.0 * 0.1_f64.sin()) - 0.25 * -0.2 + 0.3 * 10.0) / 2.0;
    assert!((f[0] - -0.2).abs() < 1e-12);
    assert!((f[1] - expected).abs() < 1e-12);
    assert_eq!(shadowed::Shadowed.info().params.len(), 6);
}
