//! Infinite beam on a Winkler foundation under a point load.
//!
//! Source: Hetényi, *Beams on Elastic Foundation* (1946), §2, eqs. 8–11:
//! w = (Pβ/2k) e^{−β|x|}(cos β|x| + sin β|x|), M = (P/4β) e^{−β|x|}(cos β|x| − sin β|x|),
//! β = (k/4EI)^{1/4}.
//!
//! TEST GOAL: identities of the closed form — w(0) = Pβ/(2k), M(0) = P/(4β), the foundation
//! reaction integrates to P, M = −EI w'' and V = −EI w''' (finite differences), V jumps by P.
//!
//! Parameters: a UIC60 rail pair on a stiff support, EI = 2 × 2.059e11 × 3.217e-5 N·m²,
//! k = 1e8 N/m² (β ≈ 1.18 1/m), P = 100 kN.
//!
//! Tolerance: 1e-13 for the closed-form values; 1e-11 for the quadrature (composite Simpson,
//! 40 000 panels over 40/β, tail e^{−40} ≈ 4e-18); 1e-6 for the finite differences (step
//! h = 1e-3/β, truncation O(h²) with rounding ~1e-16/h²).

use spancheck::analytical::WinklerBeam;

fn rail() -> WinklerBeam {
    WinklerBeam::new(2.0 * 2.059e11 * 3.217e-5, 1e8).unwrap()
}

#[test]
fn values_at_the_load() {
    let b = rail();
    let p = 1e5;
    let beta = b.characteristic_wavenumber_per_m();
    let k = b.foundation_modulus_n_per_m2;
    let w0 = b.deflection_m(p, 0.0);
    assert!((w0 - p * beta / (2.0 * k)).abs() < 1e-13 * w0);
    let m0 = b.bending_moment_n_m(p, 0.0);
    assert!((m0 - p / (4.0 * beta)).abs() < 1e-13 * m0);
    // Symmetry, and the first zero of w at β x = 3π/4.
    assert_eq!(b.deflection_m(p, 1.3), b.deflection_m(p, -1.3));
    assert!(b.deflection_m(p, 0.75 * std::f64::consts::PI / beta).abs() < 1e-16);
}

#[test]
fn foundation_reaction_integrates_to_the_load() {
    let b = rail();
    let p = 1e5;
    let beta = b.characteristic_wavenumber_per_m();
    let x_max = 40.0 / beta;
    let n = 40_000; // even
    let h = x_max / n as f64;
    let mut s = b.foundation_reaction_n_per_m(p, 0.0) + b.foundation_reaction_n_per_m(p, x_max);
    for i in 1..n {
        let c = if i % 2 == 1 { 4.0 } else { 2.0 };
        s += c * b.foundation_reaction_n_per_m(p, i as f64 * h);
    }
    let total = 2.0 * s * h / 3.0;
    assert!((total - p).abs() < 1e-11 * p, "{total}");
}

#[test]
fn moment_and_shear_are_derivatives_of_deflection() {
    let b = rail();
    let p = 1e5;
    let beta = b.characteristic_wavenumber_per_m();
    let ei = b.flexural_rigidity_n_m2;
    let h = 1e-3 / beta;
    for &x in &[0.3, 1.0, 2.5, -1.7] {
        let w = |x: f64| b.deflection_m(p, x);
        let w2 = (w(x + h) - 2.0 * w(x) + w(x - h)) / (h * h);
        let m = b.bending_moment_n_m(p, x);
        assert!(
            (-ei * w2 - m).abs() < 1e-6 * b.bending_moment_n_m(p, 0.0),
            "M at {x}"
        );
        let mm = |x: f64| b.bending_moment_n_m(p, x);
        let v = (mm(x + h) - mm(x - h)) / (2.0 * h);
        assert!((v - b.shear_force_n(p, x)).abs() < 1e-6 * p, "V at {x}");
        let th = (w(x + h) - w(x - h)) / (2.0 * h);
        assert!(
            (th - b.rotation_rad(p, x)).abs() < 1e-6 * beta * w(0.0),
            "θ at {x}"
        );
    }
    // Shear jumps by P across the load.
    let jump = b.shear_force_n(p, -1e-12) - b.shear_force_n(p, 1e-12);
    assert!((jump - p).abs() < 1e-9 * p);
    assert!(WinklerBeam::new(1.0, 0.0).is_err());
}
