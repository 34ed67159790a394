//! Simply supported Euler–Bernoulli beam: frequencies and exact statics.
//!
//! Source: benchmarks.md §1.2 (Benchmark 1a beam: L = 25.28 m, E = 31.6e9 Pa, I = 2.436 m⁴,
//! m = 7492 kg/m → f1..f4 = 7.8786, 31.5144, 70.9074, 126.058 Hz, c_cr = 398.34 m/s,
//! PL³/48EI = 0.437246 mm for P = 100 kN); Roark's Formulas, Table 8.1 case 1e (point load on
//! a simple beam); Maxwell–Betti reciprocity.
//!
//! TEST GOAL: the closed forms in `analytical::beam` — frequencies, static deflection
//! anywhere, superposition, and the exact maximum of a train's static midspan deflection
//! (checked against a dense brute-force scan).
//!
//! Tolerance: printed reference digits (half a unit in the last place); identities to 1e-14
//! relative (pure rounding).

use spancheck::analytical::{BeamProps, MovingForce, PointLoad};

fn beam_1a() -> BeamProps {
    BeamProps::new(25.28, 31.6e9 * 2.436, 7492.0).unwrap()
}

#[test]
fn benchmark_1a_frequencies_and_static() {
    let b = beam_1a();
    for (j, f_ref, half_ulp) in [
        (1, 7.8786, 5e-5),
        (2, 31.5144, 5e-5),
        (3, 70.9074, 5e-5),
        (4, 126.058, 5e-4),
    ] {
        assert!(
            (b.natural_frequency_hz(j) - f_ref).abs() <= half_ulp,
            "f{j}"
        );
    }
    assert!((b.critical_speed_m_per_s() - 398.34).abs() < 5e-3);
    let w = b.midspan_static_deflection_central_load_m(1e5);
    assert!((w * 1e3 - 0.437246).abs() < 5e-7, "{w}");
    // f_j = j² f_1 exactly.
    assert!((b.natural_frequency_hz(7) / b.natural_frequency_hz(1) - 49.0).abs() < 1e-12);
}

#[test]
fn point_load_formula_identities() {
    let b = beam_1a();
    let l = b.span_m;
    let p = 1e5;
    // Midspan load at midspan: PL³/48EI.
    let w = b.static_deflection_point_load_m(p, l / 2.0, l / 2.0);
    let exact = b.midspan_static_deflection_central_load_m(p);
    assert!((w - exact).abs() < 1e-14 * exact);
    // Maxwell–Betti: w(x; load at a) = w(a; load at x); both branches of the formula.
    for &(a, x) in &[(3.0, 17.0), (20.0, 4.5), (12.64, 1.0)] {
        let w1 = b.static_deflection_point_load_m(p, a, x);
        let w2 = b.static_deflection_point_load_m(p, x, a);
        assert!((w1 - w2).abs() < 1e-14 * w1.abs(), "{a} {x}");
    }
    // Zero at the supports and for loads off the span.
    assert_eq!(b.static_deflection_point_load_m(p, 5.0, 0.0), 0.0);
    assert!(b.static_deflection_point_load_m(p, 5.0, l).abs() < 1e-18);
    assert_eq!(b.static_deflection_point_load_m(p, -1.0, 10.0), 0.0);
    // Superposition.
    let loads = [
        PointLoad {
            position_m: 4.0,
            load_n: 2e5,
        },
        PointLoad {
            position_m: 15.0,
            load_n: 1e5,
        },
    ];
    let sum = b.static_deflection_point_load_m(2e5, 4.0, l / 2.0)
        + b.static_deflection_point_load_m(1e5, 15.0, l / 2.0);
    assert!((b.midspan_static_deflection_m(&loads) - sum).abs() < 1e-16);
}

#[test]
fn train_static_max_is_exact() {
    let b = beam_1a();
    // Single load: maximum PL³/48EI with the load at midspan.
    let single = [MovingForce::new(0.0, 1e5)];
    let m = b.max_midspan_static_deflection_train(&single).unwrap();
    let exact = b.midspan_static_deflection_central_load_m(1e5);
    assert!((m.deflection_m - exact).abs() < 1e-14 * exact);
    assert!((m.lead_position_m - b.span_m / 2.0).abs() < 1e-9);
    // An irregular train (two bogies): compare with a brute-force scan at 0.1 mm.
    let train = [
        MovingForce::new(0.0, 170e3),
        MovingForce::new(3.0, 170e3),
        MovingForce::new(11.0, 200e3),
        MovingForce::new(13.5, 200e3),
        MovingForce::new(30.0, 170e3),
    ];
    let m = b.max_midspan_static_deflection_train(&train).unwrap();
    let mut best = 0.0_f64;
    let n = 600_000;
    for i in 0..=n {
        let s = (b.span_m + 30.0) * i as f64 / n as f64;
        best = best.max(b.train_midspan_static_deflection_m(&train, s));
    }
    assert!(m.deflection_m >= best * (1.0 - 1e-14), "exact below scan");
    assert!(
        (m.deflection_m - best) / best < 1e-9,
        "{} {}",
        m.deflection_m,
        best
    );
    let at = b.train_midspan_static_deflection_m(&train, m.lead_position_m);
    assert!((at - m.deflection_m).abs() < 1e-15);
}

#[test]
fn invalid_beam_is_an_error() {
    assert!(BeamProps::new(0.0, 1.0, 1.0).is_err());
    assert!(BeamProps::new(10.0, f64::NAN, 1.0).is_err());
    assert!(BeamProps::new(10.0, 1.0, -1.0).is_err());
    let b = beam_1a();
    assert!(b
        .max_midspan_static_deflection_train(&[MovingForce::new(f64::INFINITY, 1.0)])
        .is_err());
}
