//! Moving-force model: quasi-static limit and convergence.
//!
//! TEST GOAL 1 (quasi-static limit): at 1 m/s the LHB train's dynamic midspan peak on the
//! 25.28 m span exceeds the exact static maximum by less than 1 % (impact factor < 0.01):
//! S1 = v/(2 f1 L) = 0.0025, where Frýba's series gives amplification ~1 + O(S1).
//! TEST GOAL 2 (convergence, issue 2): at 44 m/s, halving dt (1 → 0.5 ms) and the element length
//! (0.5 → 0.25 m) together changes the peak midspan displacement by less than 0.5 %.
//! TEST GOAL 3: two identical runs are bit-identical.

use spancheck::fe::Structure;
use spancheck::solver::{moving_force, static_ref, Newmark};

use crate::common::{beam_25_28, rel, seed_inventory};

fn newmark(dt_s: f64) -> Newmark {
    Newmark {
        dt_s,
        beta: 0.25,
        gamma: 0.5,
    }
}

#[test]
fn crawl_speed_impact_factor_below_one_percent() {
    let inv = seed_inventory();
    let axles = inv.trains[0].layout(&inv.vehicles).axles;
    let s = Structure::bridge_only(inv.bridge("IR-25.28").unwrap()).unwrap();
    let r = moving_force::run(&s, &axles, 1.0, &newmark(1e-3)).unwrap();
    let (d_sta, _) = static_ref::max_static_midspan(&s, &axles).unwrap();
    let i = (r.max_midspan_displacement_m() - d_sta) / d_sta;
    assert!(i.abs() < 0.01, "impact factor at 1 m/s = {i}");
    assert!(
        i > -1e-3,
        "dynamic peak should not fall below the static maximum: {i}"
    );
}

#[test]
fn peak_converges_in_dt_and_element_length_at_44_m_per_s() {
    let inv = seed_inventory();
    let axles = inv.trains[0].layout(&inv.vehicles).axles;
    let coarse = Structure::bridge_only(&beam_25_28(0.5, 0.02)).unwrap();
    let fine = Structure::bridge_only(&beam_25_28(0.25, 0.02)).unwrap();
    let a = moving_force::run(&coarse, &axles, 44.0, &newmark(1e-3)).unwrap();
    let b = moving_force::run(&fine, &axles, 44.0, &newmark(5e-4)).unwrap();
    let (pa, pb) = (
        a.max_midspan_displacement_m(),
        b.max_midspan_displacement_m(),
    );
    assert!(
        rel(pa, pb) < 5e-3,
        "peak {pa} (dt 1 ms, 0.5 m) vs {pb} (dt 0.5 ms, 0.25 m)"
    );
}

#[test]
fn runs_are_bit_identical() {
    let inv = seed_inventory();
    let axles = inv.trains[0].layout(&inv.vehicles).axles;
    let s = Structure::bridge_only(inv.bridge("IR-19.4").unwrap()).unwrap();
    let a = moving_force::run(&s, &axles, 56.0, &newmark(1e-3)).unwrap();
    let b = moving_force::run(&s, &axles, 56.0, &newmark(1e-3)).unwrap();
    assert_eq!(a, b);
}

#[test]
fn bad_speed_is_a_usage_error() {
    let inv = seed_inventory();
    let axles = inv.trains[0].layout(&inv.vehicles).axles;
    let s = Structure::bridge_only(inv.bridge("IR-19.4").unwrap()).unwrap();
    for v in [0.0, -5.0, f64::NAN] {
        let e = moving_force::run(&s, &axles, v, &newmark(1e-3)).unwrap_err();
        assert!(e.is_input(), "{e}");
    }
}
