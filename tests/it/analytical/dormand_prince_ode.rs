//! Dormand–Prince 5(4) integrator used by the sprung-mass reference.
//!
//! Source: Hairer, Nørsett & Wanner, *Solving ODEs I*, 2nd ed. (1993), §II.4–II.5.
//!
//! TEST GOAL: on the harmonic oscillator y'' = −ω² y (exact: cos ωt), the global error after
//! 10 periods scales with the tolerance and is < 1e-9 at rtol = 1e-11; outputs land exactly on
//! the requested times; the step statistics are consistent (6 RHS calls per attempted step
//! plus the initial ones) and a coarser tolerance takes fewer steps; bad tolerances are errors.
//!
//! Tolerance: 1e-9 absolute on unit amplitude (global error ≈ 10–100 × rtol over 10 periods).

use spancheck::analytical::{DormandPrince54, OdeTolerances};
use std::f64::consts::PI;

fn run(rtol: f64) -> (f64, spancheck::analytical::OdeStats, Vec<(f64, f64)>) {
    let w = 2.0 * PI;
    let mut ode = DormandPrince54::new(OdeTolerances {
        rtol,
        atol: vec![rtol; 2],
    })
    .unwrap();
    let mut y = [1.0, 0.0];
    let outs: Vec<f64> = (0..=20).map(|i| i as f64 * 0.5).collect();
    let mut rec = Vec::new();
    ode.integrate(
        |_, y, dy| {
            dy[0] = y[1];
            dy[1] = -w * w * y[0];
        },
        0.0,
        10.0,
        &mut y,
        &outs,
        |_, t, y| rec.push((t, y[0])),
    )
    .unwrap();
    let err = rec
        .iter()
        .map(|(t, v)| (v - (w * t).cos()).abs())
        .fold(0.0, f64::max);
    (err, ode.stats(), rec)
}

#[test]
fn harmonic_oscillator_accuracy_and_stats() {
    let (err_fine, st_fine, rec) = run(1e-11);
    assert!(err_fine < 1e-9, "{err_fine}");
    assert_eq!(rec.len(), 21);
    for (i, (t, _)) in rec.iter().enumerate() {
        assert_eq!(*t, i as f64 * 0.5);
    }
    let (err_coarse, st_coarse, _) = run(1e-6);
    assert!(err_coarse < 1e-4 && err_coarse > err_fine);
    assert!(st_coarse.n_accepted < st_fine.n_accepted);
    let attempted = st_fine.n_accepted + st_fine.n_rejected;
    // 1 initial RHS + 1 for the start-step heuristic + 6 per attempted step.
    assert_eq!(st_fine.n_rhs_evals, 2 + 6 * attempted);
}

#[test]
fn bad_tolerances_are_errors() {
    assert!(DormandPrince54::new(OdeTolerances {
        rtol: 0.0,
        atol: vec![1.0]
    })
    .is_err());
    assert!(DormandPrince54::new(OdeTolerances {
        rtol: 1e-8,
        atol: vec![1.0, -1.0]
    })
    .is_err());
}
