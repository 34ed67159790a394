//! ISO 2631-1:1997 weightings and evaluation quantities.
//!
//! Source of reference values: ISO 2631-1:1997 Table 3 as reproduced in the reference sheet
//! §4 (Wk at 1, 2, 4, 6.3, 8, 10, 16, 80, 100 Hz = 0.4825 0.531 0.965 1.054 1.037 0.988
//! 0.774 0.134 0.0887; Wd(1 Hz) = 1.011); ISO Eq. 1–4 for a_w, MTVV, VDV.
//! TEST GOAL: the analog weighting reproduces Table 3; both time-domain methods give the
//! sinusoid RMS |W(f)|·A/√2; evaluation quantities of a sinusoid are the closed forms.
//! Tolerances: 0.5 % for Table 3 (the brief; the table is printed to 3–4 digits). Table 3 is
//! evaluated at the exact base-10 band centres 10^(n/10) — at the nominal 16 and 80 Hz the
//! analog |Wk| is 0.7 % and 1.2 % off the table, so nominal frequencies would fail.
//! Sinusoid RMS: 0.2 % for the frequency-domain method (start-up transient excluded, only
//! rounding and the Hh tail remain); bilinear 1.5 % at 1 kHz and 0.4 % at 2 kHz (measured
//! warping error, module docs).

use super::common;

use common::{assert_abs, assert_rel, sine};
use spancheck::signal::bands::LEVEL_FLOOR_DB;
use spancheck::signal::iso2631::{evaluate, weighted_acceleration, FilterMethod, Weighting};
use spancheck::signal::stats::rms;
use spancheck::signal::SignalError;

/// The catalogue case `WK` (Table 3 at the exact band centres, 0.5 %, and a weighted
/// sinusoid), plus the documented pitfall.
#[test]
fn wk_matches_iso_table_3_at_band_centres() {
    let rows = crate::common::assert_case("WK");
    assert_eq!(rows.len(), spancheck::verification::WK_TABLE_3.len() + 1);
    // Documented pitfall: nominal frequencies are not the band centres.
    assert!((Weighting::Wk.magnitude(80.0) / 0.134 - 1.0).abs() > 0.01);
}

#[test]
fn wd_at_1_hz() {
    assert_rel(Weighting::Wd.magnitude(1.0), 1.011, 0.0005, "Wd(1 Hz)");
}

fn steady_rms(y: &[f64], skip: usize) -> f64 {
    rms(&y[skip..]).unwrap()
}

#[test]
fn sinusoid_rms_frequency_domain() {
    let dt = 0.001;
    let n = 20_000;
    for w in [Weighting::Wk, Weighting::Wd] {
        for &f in &[0.8, 1.0, 4.0, 7.3, 16.0, 31.5, 63.0, 80.0, 120.0] {
            let a = 0.7;
            let y = weighted_acceleration(
                &sine(a, f, 0.2, dt, n),
                dt,
                w,
                FilterMethod::FrequencyDomain,
            )
            .unwrap();
            let expected = w.magnitude(f) * a / 2f64.sqrt();
            assert_rel(
                steady_rms(&y, 5000),
                expected,
                0.002,
                &format!("{w:?} FD at {f} Hz"),
            );
        }
    }
}

#[test]
fn sinusoid_rms_bilinear() {
    for (fs, tol) in [(1000.0, 0.015), (2000.0, 0.004)] {
        let dt = 1.0 / fs;
        let n = (20.0 * fs) as usize;
        for w in [Weighting::Wk, Weighting::Wd] {
            for &f in &[1.0, 4.0, 16.0, 31.5, 63.0, 80.0] {
                let a = 1.3;
                let y =
                    weighted_acceleration(&sine(a, f, 0.0, dt, n), dt, w, FilterMethod::Bilinear)
                        .unwrap();
                let expected = w.magnitude(f) * a / 2f64.sqrt();
                assert_rel(
                    steady_rms(&y, n / 4),
                    expected,
                    tol,
                    &format!("{w:?} bilinear at {f} Hz, fs {fs}"),
                );
            }
        }
    }
}

#[test]
fn evaluation_of_a_sinusoid() {
    let dt = 0.001;
    let n = 30_000;
    let (a, f) = (0.5, 8.0);
    let x = sine(a, f, 0.0, dt, n);
    let e = evaluate(&x, dt, Weighting::Wk, FilterMethod::FrequencyDomain).unwrap();
    let peak_w = Weighting::Wk.magnitude(f) * a;
    // The record includes the ≈2 s start-up of Hh, so whole-record values carry a small bias.
    assert_rel(e.a_w_m_per_s2, peak_w / 2f64.sqrt(), 0.005, "a_w");
    // MTVV sees the start-up overshoot of the filter (the sine starts abruptly at rest):
    // at least the steady RMS, within 1 % of it.
    assert!(e.mtvv_m_per_s2 >= peak_w / 2f64.sqrt() * 0.999);
    assert_rel(e.mtvv_m_per_s2, peak_w / 2f64.sqrt(), 0.01, "MTVV");
    // VDV of a sinusoid: (∫ A⁴ sin⁴ dt)^¼ = (3A⁴T/8)^¼.
    let vdv = (3.0 * peak_w.powi(4) * (n as f64 * dt) / 8.0).powf(0.25);
    assert_rel(e.vdv_m_per_s1_75, vdv, 0.005, "VDV");
    // Peak: the abrupt start overshoots by ≈7 %; crest factor is peak/a_w by definition
    // (the √2 of a steady sinusoid is checked in signal_stats.rs).
    assert!(e.peak_m_per_s2 >= peak_w && e.peak_m_per_s2 <= 1.1 * peak_w);
    assert_eq!(e.crest_factor, Some(e.peak_m_per_s2 / e.a_w_m_per_s2));
    assert_abs(
        e.level_db,
        20.0 * (e.a_w_m_per_s2 / 1e-6).log10(),
        1e-12,
        "level",
    );
}

#[test]
fn zero_and_constant_signals() {
    for x in [vec![0.0; 2000], vec![9.81; 2000]] {
        let e = evaluate(&x, 0.001, Weighting::Wk, FilterMethod::Bilinear).unwrap();
        assert_eq!(e.a_w_m_per_s2, 0.0);
        assert_eq!(e.crest_factor, None);
        assert_eq!(e.level_db, LEVEL_FLOOR_DB);
    }
}

#[test]
fn errors() {
    assert!(matches!(
        evaluate(
            &[0.0; 500],
            0.001,
            Weighting::Wk,
            FilterMethod::FrequencyDomain
        ),
        Err(SignalError::TooShort {
            needed: 1000,
            got: 500
        })
    ));
    assert!(matches!(
        weighted_acceleration(&[0.0; 500], 0.002, Weighting::Wk, FilterMethod::Bilinear),
        Err(SignalError::SampleRateTooLow { .. })
    ));
    // The frequency-domain method has no minimum rate.
    assert!(weighted_acceleration(
        &[0.0; 500],
        0.01,
        Weighting::Wk,
        FilterMethod::FrequencyDomain
    )
    .is_ok());
    assert_eq!(
        weighted_acceleration(&[], 0.001, Weighting::Wd, FilterMethod::Bilinear),
        Err(SignalError::Empty)
    );
}
