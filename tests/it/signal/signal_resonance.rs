//! Resonance bookkeeping.
//!
//! Source of reference values: seed paper Table 5 (L, v, f1) = (19.4 m, 56 m/s, 9.38 Hz),
//! (25.28, 44, 7.335), (31.9, 36, 6.034), with S1 = v/(2 f1 L) printed as 0.154 / 0.119 /
//! 0.094, S1 = Lc/(2nL) (Lc = 24 m, n = 4) printed as 0.154 / 0.119 / 0.094, and dominant
//! frequencies (n = 4) 9.33 / 7.33 / 6 Hz; benchmarks §1.1: cancellation speeds of the
//! 25.28 m beam (f1 = 7.8786 Hz) 132.78, 79.67, 56.91, 44.26, 36.21, 30.64 m/s.
//! TEST GOAL: our formulas reproduce the paper's internal arithmetic; predicted v4 = f1·24/4
//! sits at the paper's resonance speed; peaks of a synthetic curve are found and matched.
//! Tolerances: 1e-3 absolute on S1 — the paper prints 3 decimals and *truncates*
//! 24/(8·19.4) = 0.15464 to 0.154; 0.01 Hz on dominant frequencies (2 decimals);
//! 1 % between v4 and the paper's rounded resonance speed; 0.01 m/s on the benchmark speeds.

use super::common;

use common::{assert_abs, assert_rel};
use spancheck::signal::resonance::{
    axle_cancellation_factor, cancellation_speeds_m_per_s, dominant_frequencies_hz,
    driving_frequencies_hz, find_peaks, match_peaks, resonance_speeds, resonant_speed_parameter,
    speed_parameter,
};
use spancheck::signal::SignalError;

const TABLE5: [(f64, f64, f64, f64, f64, f64); 3] = [
    // L, v, f1, f_do(n=4), S1 printed (both columns)
    (19.4, 56.0, 9.38, 9.33, 0.154, 0.154),
    (25.28, 44.0, 7.335, 7.33, 0.119, 0.119),
    (31.9, 36.0, 6.034, 6.0, 0.094, 0.094),
];

#[test]
fn seed_table_5_arithmetic() {
    for (l, v, f1, f_do, s1_a, s1_b) in TABLE5 {
        assert_abs(
            speed_parameter(v, f1, l, 1).unwrap(),
            s1_a,
            1e-3,
            "S1 = v/(2 f1 L)",
        );
        assert_abs(
            resonant_speed_parameter(24.0, l, 4).unwrap(),
            s1_b,
            1e-3,
            "S1 = Lc/(2nL)",
        );
        assert_abs(
            dominant_frequencies_hz(v, 24.0, 4).unwrap()[3],
            f_do,
            0.01,
            "f_do, n = 4",
        );
        let v4 = resonance_speeds(&[f1], 24.0, 4, None)
            .unwrap()
            .into_iter()
            .find(|r| r.harmonic == 4)
            .unwrap();
        assert_rel(v4.speed_m_per_s, f1 * 24.0 / 4.0, 1e-15, "v4 = f1·Lc/4");
        assert_rel(
            v4.speed_m_per_s,
            v,
            0.01,
            "v4 vs the paper's resonance speed",
        );
    }
}

#[test]
fn eq13_general_mode_and_driving_frequencies() {
    // S_k = kπv/(ω_k L) with ω_k = 2π f_k.
    let (v, fk, l) = (50.0, 31.5, 25.28);
    let s = speed_parameter(v, fk, l, 2).unwrap();
    assert_rel(
        s,
        2.0 * std::f64::consts::PI * v / (2.0 * std::f64::consts::PI * fk * l),
        1e-15,
        "S2",
    );
    let fd = driving_frequencies_hz(56.0, 19.4, 3).unwrap();
    assert_rel(fd[0], 56.0 / 38.8, 1e-15, "f_dr, n = 1");
    assert_rel(fd[2], 3.0 * 56.0 / 38.8, 1e-15, "f_dr, n = 3");
}

#[test]
fn resonance_speeds_sorted_and_restricted() {
    let r = resonance_speeds(&[7.335, 29.0], 24.0, 6, Some((20.0, 120.0))).unwrap();
    assert!(r
        .windows(2)
        .all(|w| w[0].speed_m_per_s <= w[1].speed_m_per_s));
    assert!(r.iter().all(|x| (20.0..=120.0).contains(&x.speed_m_per_s)));
    assert!(r.iter().any(|x| x.mode_index == 1 && x.harmonic == 6)); // 29·4 = 116 m/s
    assert!(matches!(
        resonance_speeds(&[7.0, -1.0], 24.0, 3, None),
        Err(SignalError::InvalidParameter { ref name, .. }) if name == "natural_frequencies_hz[1]"
    ));
}

#[test]
fn cancellation_speeds_of_benchmark_1_1() {
    let v = cancellation_speeds_m_per_s(7.8786, 25.28, 7).unwrap();
    for (got, want) in v.iter().zip([132.78, 79.67, 56.91, 44.26, 36.21, 30.64]) {
        assert_abs(*got, want, 0.01, "cancellation speed");
    }
}

#[test]
fn axle_factor() {
    // Bogie centres = Lc/2: odd harmonics of the bogie pattern cancel exactly.
    assert_abs(
        axle_cancellation_factor(1, 24.0, 12.0, 0.0).unwrap(),
        0.0,
        1e-15,
        "n = 1",
    );
    assert_abs(
        axle_cancellation_factor(2, 24.0, 12.0, 0.0).unwrap(),
        1.0,
        1e-15,
        "n = 2",
    );
    // LHB-like coach: Lc = 24, d_b = 14.9, d_a = 2.56 (the factor is ≤ 1 and symmetric).
    for n in 1..=8 {
        let f = axle_cancellation_factor(n, 24.0, 14.9, 2.56).unwrap();
        assert!((0.0..=1.0).contains(&f));
        let expected = ((std::f64::consts::PI * f64::from(n) * 2.56 / 24.0).cos()
            * (std::f64::consts::PI * f64::from(n) * 14.9 / 24.0).cos())
        .abs();
        assert_abs(f, expected, 1e-15, "closed form");
    }
}

#[test]
fn peaks_are_found_and_matched() {
    // Two resonance humps (at 44 and 88 m/s) on a rising background, plus a tiny ripple.
    let speeds: Vec<f64> = (10..=110).step_by(2).map(f64::from).collect();
    let curve: Vec<f64> = speeds
        .iter()
        .map(|&v| {
            0.01 * v
                + 2.0 / (1.0 + ((v - 44.0) / 3.0).powi(2))
                + 1.0 / (1.0 + ((v - 88.0) / 4.0).powi(2))
                + 0.01 * (v * 1.7).sin()
        })
        .collect();
    let peaks = find_peaks(&speeds, &curve, 0.3).unwrap();
    assert_eq!(peaks.len(), 2, "{peaks:?}");
    assert_eq!(peaks[0].speed_m_per_s, 44.0);
    assert_eq!(peaks[1].speed_m_per_s, 88.0);
    let predicted = resonance_speeds(&[7.335], 24.0, 4, None).unwrap(); // sorted: 44.0, 58.7, 88.0, 176
    let m = match_peaks(&peaks, &predicted, 2.0).unwrap();
    assert_eq!(m[0].resonance.unwrap().harmonic, 4);
    assert_eq!(m[1].resonance.unwrap().harmonic, 2);
    assert!(m[0].speed_error_m_per_s.abs() < 0.1);
    // Nothing predicted nearby → unmatched.
    assert!(match_peaks(&peaks, &predicted[3..], 2.0).unwrap()[0]
        .resonance
        .is_none());
}

#[test]
fn plateau_and_edges() {
    let s = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
    let p = find_peaks(&s, &[0.0, 1.0, 1.0, 1.0, 0.0, 5.0], 0.0).unwrap();
    assert_eq!(p.len(), 1);
    assert_eq!(p[0].index, 2);
    assert_abs(p[0].prominence, 1.0, 1e-15, "plateau prominence");
    // End points are never peaks; constant curve has none.
    assert!(find_peaks(&s, &[5.0, 4.0, 3.0, 2.0, 1.0, 0.0], 0.0)
        .unwrap()
        .is_empty());
    assert!(find_peaks(&s, &[1.0; 6], 0.0).unwrap().is_empty());
    assert!(find_peaks(&[], &[], 0.0).unwrap().is_empty());
    assert!(matches!(
        find_peaks(&[1.0, 1.0], &[0.0, 1.0], 0.0),
        Err(SignalError::NotIncreasing { index: 1, .. })
    ));
    assert!(matches!(
        find_peaks(&s, &[1.0], 0.0),
        Err(SignalError::LengthMismatch { .. })
    ));
}
