//! Benchmark 1a — one 100 kN force crossing the 25.28 m beam, ξ = 2 % in all 10 modes.
//!
//! Source: benchmarks.md §1.2 ([computed] table: w_max, DAF ÷ PL³/48EI, time of the max,
//! load position at the max, for v = 10…110 m/s) and its damping-sensitivity note.
//!
//! ```text
//!        P = 100 kN → v
//!   ─────▼──────────────────────  EI = 7.6978e10 N·m², m = 7492 kg/m
//!   △                          ○
//!   |<──────── 25.28 m ───────>|
//! ```
//!
//! TEST GOAL: the exact modal solution (`moving_force_peak`, 10 modes, ξ = 0.02 per mode)
//! reproduces every row; the dip at 80 m/s is the i = 3 cancellation speed; the DAF changes by
//! < 0.05 % between modal 2 %, Frýba ξ_j = 0.02/j² and Rayleigh 2 % at f1 and f2.
//!
//! Tolerance: w_max 1e-4 relative (the table has 5 significant digits); the time of the max
//! within 1e-4 s (the resolution of the table); load position within 0.01 m (its digits).

use spancheck::analytical::{moving_force_peak, BeamProps, ModalDamping, MovingForce};

fn beam() -> BeamProps {
    BeamProps::new(25.28, 31.6e9 * 2.436, 7492.0).unwrap()
}

/// (v [m/s], w_max [mm], DAF, t at max [s], load position at max [m]).
const TABLE: [(f64, f64, f64, f64, f64); 11] = [
    (10.0, 0.44037, 1.00715, 1.2406, 12.41),
    (20.0, 0.44898, 1.02684, 0.6063, 12.13),
    (30.0, 0.45085, 1.03112, 0.4697, 14.09),
    (40.0, 0.46666, 1.06728, 0.3448, 13.79),
    (50.0, 0.48019, 1.09822, 0.2275, 11.37),
    (60.0, 0.49895, 1.14112, 0.2205, 13.23),
    (70.0, 0.48739, 1.11467, 0.2144, 15.01),
    (80.0, 0.45973, 1.05142, 0.1080, 8.64),
    (90.0, 0.50232, 1.14882, 0.1054, 9.49),
    (100.0, 0.54089, 1.23704, 0.1032, 10.32),
    (110.0, 0.57522, 1.31556, 0.1010, 11.11),
];

fn peak(b: &BeamProps, v: f64, damping: &ModalDamping) -> (f64, f64) {
    let t_end = b.span_m / v + 1.0 / b.natural_frequency_hz(1);
    let p = moving_force_peak(
        b,
        &[MovingForce::new(0.0, 1e5)],
        v,
        damping,
        10,
        b.span_m / 2.0,
        t_end,
    )
    .unwrap();
    (p.value, p.time_s)
}

#[test]
fn table_all_speeds() {
    let b = beam();
    let st = b.midspan_static_deflection_central_load_m(1e5);
    for (v, w_ref_mm, daf_ref, t_ref, x_ref) in TABLE {
        let (w, t) = peak(&b, v, &ModalDamping::Uniform(0.02));
        assert!(
            (w * 1e3 - w_ref_mm).abs() <= 1e-4 * w_ref_mm,
            "v = {v}: {} mm",
            w * 1e3
        );
        assert!((w / st - daf_ref).abs() <= 1e-4 * daf_ref, "v = {v}: DAF");
        assert!((t - t_ref).abs() <= 1e-4, "v = {v}: t = {t}");
        assert!((v * t - x_ref).abs() <= 0.01, "v = {v}: x = {}", v * t);
    }
}

#[test]
fn dip_at_80_is_third_cancellation_speed() {
    let b = beam();
    let v3 = 2.0 * b.natural_frequency_hz(1) * b.span_m / 5.0;
    assert!((v3 - 79.67).abs() < 5e-3);
    let w = |v| peak(&b, v, &ModalDamping::Uniform(0.02)).0;
    assert!(w(80.0) < w(70.0) && w(80.0) < w(90.0));
}

#[test]
fn damping_model_sensitivity_below_0_05_percent() {
    let b = beam();
    let rayleigh = ModalDamping::rayleigh_from_two_modes(
        b.circular_frequency_rad_per_s(1),
        0.02,
        b.circular_frequency_rad_per_s(2),
        0.02,
    )
    .unwrap();
    // The Rayleigh fit reproduces 2 % at both anchor modes.
    for j in [1, 2] {
        assert!((rayleigh.ratio(&b, j) - 0.02).abs() < 1e-15);
    }
    for v in [30.0, 70.0, 110.0] {
        let modal = peak(&b, v, &ModalDamping::Uniform(0.02)).0;
        for d in [ModalDamping::Fryba { beta: 0.02 }, rayleigh.clone()] {
            let other = peak(&b, v, &d).0;
            assert!((other - modal).abs() / modal < 5e-4, "v = {v}, {d:?}");
        }
    }
}
