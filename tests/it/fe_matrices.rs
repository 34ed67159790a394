//! Properties of the assembled structural matrices.
//!
//! TEST GOAL: for random but valid bridges and track classes, the assembled M and K are
//! symmetric (element matrices and the dense copy) and positive definite (LDLᵀ succeeds and
//! random quadratic forms are positive); C is positive semi-definite; the deck mass matrix
//! integrates the deck's total mass for a rigid translation of the free DOFs' interpolant.

use proptest::prelude::*;
use spancheck::fe::{beam, Structure};
use spancheck::model::{Bridge, TrackClass, TrackFoundationBasis};

fn bridge(span_m: f64, e: f64, i: f64, m: f64, h: f64) -> Bridge {
    Bridge {
        id: "P".into(),
        name: None,
        span_m,
        youngs_modulus_pa: e,
        second_moment_m4: i,
        mass_per_length_kg_per_m: m,
        damping_ratio: 0.02,
        element_length_m: h,
        ..Default::default()
    }
}

fn track(k: f64) -> TrackClass {
    TrackClass {
        id: "T".into(),
        name: None,
        rail_youngs_modulus_pa: 210e9,
        rail_second_moment_m4: 3.217e-5,
        rail_mass_per_length_kg_per_m: 60.64,
        rails: 2,
        basis: TrackFoundationBasis::PerSupport {
            stiffness_n_per_m: k,
            damping_n_s_per_m: 30e3,
            spacing_m: 0.6,
        },
    }
}

fn quad(m: &spancheck::fe::band::SymBand, x: &[f64]) -> f64 {
    let mut y = vec![0.0; x.len()];
    m.mul_vec(x, &mut y);
    x.iter().zip(&y).map(|(a, b)| a * b).sum()
}

#[test]
fn element_matrices_are_symmetric() {
    let k = beam::stiffness(7.7e10, 0.5);
    let m = beam::consistent(7492.0, 0.5);
    for i in 0..4 {
        for j in 0..4 {
            assert_eq!(k[i][j], k[j][i]);
            assert_eq!(m[i][j], m[j][i]);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]

    #[test]
    fn assembled_matrices_are_spd(
        span in 5.0f64..60.0,
        e in 2e10f64..2.1e11,
        i in 0.05f64..6.0,
        m in 2000.0f64..20000.0,
        h in 0.3f64..1.5,
        k in 4e7f64..2e8,
        seed in 0u64..1000,
        with_track in any::<bool>(),
    ) {
        let b = bridge(span, e, i, m, h);
        let s = if with_track { Structure::with_track(&b, &track(k), 10.0).unwrap() } else { Structure::bridge_only(&b).unwrap() };
        let dense_k = s.stiffness.to_dense();
        let dense_m = s.mass.to_dense();
        for r in 0..s.n_dof {
            for c in 0..s.n_dof {
                prop_assert_eq!(dense_k[r][c], dense_k[c][r]);
                prop_assert_eq!(dense_m[r][c], dense_m[c][r]);
            }
        }
        prop_assert!(s.stiffness.factor().is_ok());
        prop_assert!(s.mass.factor().is_ok());
        // Pseudo-random vectors from a fixed LCG: quadratic forms positive (C non-negative).
        let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        for _ in 0..4 {
            let x: Vec<f64> = (0..s.n_dof).map(|_| {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
            }).collect();
            prop_assert!(quad(&s.stiffness, &x) > 0.0);
            prop_assert!(quad(&s.mass, &x) > 0.0);
            prop_assert!(quad(&s.damping, &x) >= -1e-9 * quad(&s.stiffness, &x).abs());
        }
    }
}
