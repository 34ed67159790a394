//! Moving constant force on a simply supported Euler beam — Frýba's closed form.
//!
//! Source: Frýba, *Vibration of Solids and Structures under Moving Loads*, 3rd ed. (1999),
//! ch. 1, eqs. 1.29–1.33 and §1.4.1 Fig. 1.3; reference values from benchmarks.md §1.1
//! ([computed], 50 modes, DAF = max_t w(L/2,t) / (PL³/48EI), max over the crossing and the
//! free vibration after it).
//!
//! ```text
//!        P → c
//!   ─────▼──────────────────────  EI, m
//!   △                          ○
//!   |<────────── L ──────────>|
//! ```
//!
//! TEST GOAL: (1) the printed series equals the general exact modal solution with
//! ξ_j = β/j² during and after the crossing; (2) α = 1, β = 0: (π/2)·v0 at t = l/c with one
//! mode and 1.5481 with 50 modes; (3) the undamped DAF table at all 16 tabulated α, for 50
//! modes and 1 mode; (4) the maximum 1.7317 at α = 0.618.
//!
//! Parameters: the Benchmark 1a beam (L = 25.28 m, EI = 7.6978e10 N·m², m = 7492 kg/m),
//! P = 100 kN (DAF and α are dimensionless, so the beam is immaterial).
//!
//! Tolerance: (1) 1e-10 of the peak response (observed ~1e-15); (2) 1e-12 relative for the
//! closed form, half a unit in the last printed digit for 1.5481; (3)–(4) 1e-4 absolute in DAF
//! (the table is printed to 4 decimals; the max search is converged to ~1e-10 s).

use spancheck::analytical::{
    fryba_single_force_deflection_m, moving_force_peak, moving_forces_response, AnalyticalError,
    BeamProps, ModalDamping, MovingForce,
};
use std::f64::consts::PI;

fn beam() -> BeamProps {
    BeamProps::new(25.28, 31.6e9 * 2.436, 7492.0).unwrap()
}

const P: f64 = 1e5;

fn v0(b: &BeamProps) -> f64 {
    2.0 * P * b.span_m.powi(3) / (PI.powi(4) * b.flexural_rigidity_n_m2)
}

#[test]
fn printed_series_equals_general_solution() {
    let b = beam();
    let force = [MovingForce::new(0.0, P)];
    for &(alpha, beta) in &[
        (0.1, 0.0),
        (0.3, 0.05),
        (0.618, 0.2),
        (1.0, 0.1),
        (2.0, 0.5),
    ] {
        let speed = alpha * b.critical_speed_m_per_s();
        let t_exit = b.span_m / speed;
        let times: Vec<f64> = (0..=300).map(|i| 2.0 * t_exit * i as f64 / 300.0).collect();
        for &x in &[b.span_m / 2.0, 7.3] {
            let r = moving_forces_response(
                &b,
                &force,
                speed,
                &ModalDamping::Fryba { beta },
                30,
                x,
                &times,
            )
            .unwrap();
            let peak = r.displacement_m.iter().fold(0.0_f64, |a, w| a.max(w.abs()));
            for (i, &t) in times.iter().enumerate() {
                let w = fryba_single_force_deflection_m(&b, P, speed, beta, 30, x, t).unwrap();
                let err = (w - r.displacement_m[i]).abs() / peak;
                assert!(err < 1e-10, "α={alpha} β={beta} x={x} t={t}: {err:e}");
            }
        }
    }
}

#[test]
fn resonance_alpha_one_closed_forms() {
    let b = beam();
    let force = [MovingForce::new(0.0, P)];
    let speed = b.critical_speed_m_per_s();
    let t_exit = b.span_m / speed;
    let mid = b.span_m / 2.0;
    // One mode: v(l/2,t) = (v0/2)(sin ωt − ωt cos ωt), = (π/2) v0 at t = l/c.
    let omega = PI * speed / b.span_m;
    let times: Vec<f64> = (0..=50).map(|i| t_exit * i as f64 / 50.0).collect();
    let r =
        moving_forces_response(&b, &force, speed, &ModalDamping::Undamped, 1, mid, &times).unwrap();
    for (i, &t) in times.iter().enumerate() {
        let exact = 0.5 * v0(&b) * ((omega * t).sin() - omega * t * (omega * t).cos());
        assert!(
            (r.displacement_m[i] - exact).abs() < 1e-12 * v0(&b),
            "t = {t}"
        );
    }
    let at_exit = r.displacement_m[50] / v0(&b);
    assert!((at_exit - PI / 2.0).abs() < 1e-12, "{at_exit}");
    // The printed form is 0/0 here and says so.
    assert!(matches!(
        fryba_single_force_deflection_m(&b, P, speed, 0.0, 1, mid, t_exit),
        Err(AnalyticalError::SingularClosedForm { mode: 1, .. })
    ));
    // 50 modes, normalised by the exact static PL³/48EI: 1.5481.
    let st = b.midspan_static_deflection_central_load_m(P);
    let pk = moving_force_peak(
        &b,
        &force,
        speed,
        &ModalDamping::Undamped,
        50,
        mid,
        2.0 * t_exit,
    )
    .unwrap();
    assert!((pk.value / st - 1.5481).abs() < 5e-5, "{}", pk.value / st);
}

const ALPHAS: [f64; 16] = [
    0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.40, 0.50, 0.60, 0.70, 0.80, 0.90, 1.00, 1.20, 1.50, 2.00,
];
const DAF_50: [f64; 16] = [
    1.0482, 1.0965, 1.1703, 1.0653, 1.2576, 1.4105, 1.6129, 1.7054, 1.7311, 1.7204, 1.6787, 1.6127,
    1.5481, 1.3993, 1.1671, 0.9489,
];
// 1.5708 below is the printed table entry (which happens to be π/2 to 4 digits).
#[allow(clippy::approx_constant)]
const DAF_1_OVER_V0: [f64; 16] = [
    1.0497, 1.0998, 1.1737, 1.0825, 1.2681, 1.4182, 1.6249, 1.7321, 1.7678, 1.7548, 1.7101, 1.6459,
    1.5708, 1.4117, 1.2000, 0.9428,
];

/// Max over the crossing plus one fundamental period of free vibration (enough: extending
/// the window to five periods changes no tabulated digit).
fn daf(b: &BeamProps, alpha: f64, n_modes: usize) -> f64 {
    let speed = alpha * b.critical_speed_m_per_s();
    let t_end = b.span_m / speed + 1.0 / b.natural_frequency_hz(1);
    let force = [MovingForce::new(0.0, P)];
    moving_force_peak(
        b,
        &force,
        speed,
        &ModalDamping::Undamped,
        n_modes,
        b.span_m / 2.0,
        t_end,
    )
    .unwrap()
    .value
}

#[test]
fn undamped_daf_table_50_modes() {
    let b = beam();
    let st = b.midspan_static_deflection_central_load_m(P);
    for (alpha, reference) in ALPHAS.iter().zip(DAF_50) {
        let d = daf(&b, *alpha, 50) / st;
        assert!(
            (d - reference).abs() <= 1e-4,
            "α = {alpha}: {d:.5} vs {reference}"
        );
    }
}

#[test]
fn undamped_daf_table_1_mode() {
    let b = beam();
    for (alpha, reference) in ALPHAS.iter().zip(DAF_1_OVER_V0) {
        let d = daf(&b, *alpha, 1) / v0(&b);
        assert!(
            (d - reference).abs() <= 1e-4,
            "α = {alpha}: {d:.5} vs {reference}"
        );
    }
}

#[test]
fn daf_maximum_near_golden_alpha() {
    // Golden-section search over α for the 50-mode DAF maximum: 1.7317 at α = 0.618.
    let b = beam();
    let st = b.midspan_static_deflection_central_load_m(P);
    let f = |a: f64| daf(&b, a, 50) / st;
    let (a_max, _) = spancheck::numeric::golden_max(&f, 0.55, 0.70, 1e-4);
    assert!((a_max - 0.618).abs() < 5e-3, "{a_max}");
    assert!((f(a_max) - 1.7317).abs() <= 1e-4, "{}", f(a_max));
}

#[test]
fn bad_parameters_are_errors() {
    let b = beam();
    assert!(fryba_single_force_deflection_m(&b, P, 10.0, 1.0, 5, 1.0, 0.1).is_err());
    assert!(fryba_single_force_deflection_m(&b, P, -1.0, 0.1, 5, 1.0, 0.1).is_err());
    assert!(fryba_single_force_deflection_m(&b, P, 10.0, 0.1, 0, 1.0, 0.1).is_err());
    let f = [MovingForce::new(0.0, P)];
    let d = ModalDamping::Undamped;
    assert!(moving_forces_response(&b, &f, 10.0, &d, 5, 1.0, &[0.2, 0.1]).is_err());
    assert!(
        moving_forces_response(&b, &[MovingForce::new(-1.0, P)], 10.0, &d, 5, 1.0, &[]).is_err()
    );
    assert!(
        moving_forces_response(&b, &f, 10.0, &ModalDamping::Uniform(-0.1), 5, 1.0, &[]).is_err()
    );
}
