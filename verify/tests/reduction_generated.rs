//! The ESTM → single-track reduction (docs/models.md §1, "Check that must hold") on the generated
//! models themselves: with h1 = h2 = 0, Ixz = 0, no roll steer, Cf2 = 0 and lf2 = 0, the
//! generated `estm`'s yaw block decouples from roll and its eigenvalues equal those of the
//! generated `pacejka_stm` under the mapping (1e-10 relative to the spectral radius).

#![allow(non_snake_case)]

mod common;

use ctc_models::estm::{Estm, EstmParams as GenEstm};
use ctc_models::pacejka_stm::{PacejkaStm, PacejkaStmParams};
use nalgebra::{Matrix4, SVector};
use proptest::prelude::*;
use verify::estm::EstmParams;
use verify::{mapping, stability};

fn generated(p: &EstmParams) -> GenEstm {
    let pairs: Vec<(&str, f64)> = EstmParams::NAMES
        .iter()
        .map(|&n| (n, p.get(n).expect("a parameter")))
        .collect();
    GenEstm::from_pairs(&pairs).expect("the same parameter names")
}

proptest! {
    #![proptest_config(common::config(128, 0x5ed0))]

    #[test]
    fn generated_estm_reduces_to_generated_pacejka_stm(p in common::estm_params()) {
        let r = mapping::reducible(&p);
        let s = mapping::to_stm(&r).expect("reducible");
        let q = PacejkaStmParams {
            m: s.m, I: s.I, a: s.a, b: s.b, C1: s.C1, C2: s.C2, mc: s.mc, Ic: s.Ic,
            h: s.h, f: s.f, g: s.g, C3: s.C3, V: s.V,
        };
        let j = Estm::jacobian(&SVector::zeros(), &SVector::zeros(), &generated(&r));
        let yaw: Matrix4<f64> = j.fixed_view::<4, 4>(0, 0).into_owned();
        let roll_to_yaw = j.fixed_view::<4, 4>(0, 4).amax();
        prop_assert!(roll_to_yaw == 0.0, "roll drives yaw: {}", roll_to_yaw);
        let a = PacejkaStm::jacobian(&SVector::zeros(), &SVector::zeros(), &q);
        let (ey, ea) = (stability::eigenvalues(&yaw), stability::eigenvalues(&a));
        let radius = ea.iter().map(|l| l.norm()).fold(0.0, f64::max);
        let d = stability::spectral_distance(&ey, &ea);
        prop_assert!(d <= 1e-10 * radius, "distance {:e}, radius {:e}", d, radius);
    }
}
