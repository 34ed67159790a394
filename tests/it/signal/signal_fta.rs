//! FTA vibration velocity level.
//!
//! Source of reference values: reference sheet §6 — Lv = 20·log10(v_rms/2.54e-8 m/s),
//! conversions 65/72/80 VdB ↔ 1778/3981/10000 µin/s ↔ 0.045/0.101/0.254 mm/s; analytic
//! integral of a sinusoid: a = A·cos(2πft) → v = A/(2πf)·sin(2πft), v_rms = A/(2πf·√2).
//! TEST GOAL: the integration and running RMS give the analytic velocity level; the
//! 1/3-octave spectrum puts the level in the tone's band; the conversions hold.
//! Tolerances: 0.2 dB for the levels (the brief; the method's error at ≥ 4 Hz is
//! < 0.01 dB); conversions to the printed rounding (0.5 µin/s, 0.0005 mm/s).

use super::common;

use common::{assert_abs, sine};
use spancheck::signal::fta::{
    acceleration_to_velocity, fta_level, micro_inch_per_s_to_vdb, vdb_to_m_per_s,
    vdb_to_micro_inch_per_s, FtaConfig,
};
use spancheck::signal::SignalError;
use std::f64::consts::PI;

const DT: f64 = 0.001;

#[test]
fn sinusoid_gives_analytic_velocity_level() {
    for &(a_peak, f) in &[
        (0.01, 4.0),
        (0.05, 10.0),
        (0.2, 31.5),
        (0.3, 63.0),
        (0.002, 2.5),
    ] {
        // a = A·cos(ωt): the exact velocity (A/ω)·sin(ωt) starts from rest with zero mean.
        // (A sine start would imply a velocity step of A/ω at t = 0, which the 1 Hz
        // high-pass turns into a ≈1 s transient that legitimately raises Lv.)
        let a = sine(a_peak, f, PI / 2.0, DT, 16_000);
        let r = fta_level(&a, DT, &FtaConfig::default()).unwrap();
        let v_rms = a_peak / (2.0 * PI * f) / 2f64.sqrt();
        let lv = 20.0 * (v_rms / 2.54e-8).log10();
        assert_abs(r.lv_max_vdb, lv, 0.2, &format!("Lv at {f} Hz"));
        let top = r
            .spectrum
            .iter()
            .max_by(|x, y| x.level_vdb.total_cmp(&y.level_vdb))
            .unwrap();
        assert!(
            top.band.lower_hz <= f && f < top.band.upper_hz,
            "band of the tone"
        );
        assert_abs(top.level_vdb, lv, 0.2, &format!("band level at {f} Hz"));
    }
}

#[test]
fn integration_has_no_drift() {
    // A constant acceleration offset (e.g. a sensor bias) must not turn into a ramp.
    let a: Vec<f64> = sine(0.05, 8.0, 0.0, DT, 10_000)
        .iter()
        .map(|v| v + 0.3)
        .collect();
    let v = acceleration_to_velocity(&a, DT, 1.0).unwrap();
    let expected_peak = 0.05 / (2.0 * PI * 8.0);
    let max = v[2000..8000].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(
        (max / expected_peak - 1.0).abs() < 0.01,
        "peak {max} vs {expected_peak}"
    );
}

#[test]
fn conversions_of_the_reference_sheet() {
    for (vdb, uin, mm) in [
        (65.0, 1778.0, 0.045),
        (72.0, 3981.0, 0.101),
        (80.0, 10_000.0, 0.254),
    ] {
        assert_abs(vdb_to_micro_inch_per_s(vdb), uin, 0.5, "µin/s");
        assert_abs(vdb_to_m_per_s(vdb) * 1e3, mm, 0.0005, "mm/s");
        assert_abs(micro_inch_per_s_to_vdb(uin), vdb, 0.01, "VdB");
    }
    // VC-A: 2000 µin/s = 66.0 VdB.
    assert_abs(micro_inch_per_s_to_vdb(2000.0), 66.0, 0.03, "VC-A");
}

#[test]
fn errors_and_zero_signal() {
    let z = fta_level(&[0.0; 3000], DT, &FtaConfig::default()).unwrap();
    assert_eq!(z.lv_max_vdb, -100.0);
    assert!(matches!(
        fta_level(&[0.0; 500], DT, &FtaConfig::default()),
        Err(SignalError::TooShort { .. })
    ));
    let bad = FtaConfig {
        highpass_corner_hz: -1.0,
        ..FtaConfig::default()
    };
    assert!(matches!(
        fta_level(&[0.0; 3000], DT, &bad),
        Err(SignalError::InvalidParameter { ref name, .. }) if name == "highpass_corner_hz"
    ));
}
