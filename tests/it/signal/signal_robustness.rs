//! Robustness: no entry point panics on degenerate input.
//!
//! Source of reference values: none — the requirement of issue 4 that nothing panics on
//! empty, constant or non-finite input and that errors are typed.
//! TEST GOAL: every public metric returns `Ok` or a typed `Err` for empty, single-sample,
//! constant, zero, NaN/inf-containing input and for bad sample intervals; constant input
//! gives the well-defined value (0 for weighted metrics, the floor for levels).
//! Tolerance: exact (categorical outcomes).

use spancheck::signal::bands::LEVEL_FLOOR_DB;
use spancheck::signal::iso2631::{evaluate, FilterMethod, Weighting};
use spancheck::signal::spectrum::{amplitude_spectrum, psd, welch_psd, Window};
use spancheck::signal::sperling::{sperling_wz, Direction};
use spancheck::signal::{deck, fta, gb10070, stats, SignalError};

fn inputs() -> Vec<Vec<f64>> {
    vec![
        vec![],
        vec![1.0],
        vec![0.0; 3],
        vec![2.5; 3000],
        vec![0.0; 3000],
        vec![1.0, f64::NAN, 2.0],
        vec![f64::INFINITY; 4],
        vec![f64::NEG_INFINITY, 0.0],
        vec![1e300, -1e300, 1e300],
    ]
}

const DTS: [f64; 6] = [0.001, 0.0, -0.001, f64::NAN, f64::INFINITY, 1e-300];

#[test]
fn no_entry_point_panics() {
    for x in inputs() {
        for dt in DTS {
            let _ = amplitude_spectrum(&x, dt, Window::Hann);
            let _ = psd(&x, dt, Window::Rectangular);
            let _ = welch_psd(&x, dt, 2, Window::Hann);
            let _ = sperling_wz(&x, dt, Direction::Vertical);
            let _ = evaluate(&x, dt, Weighting::Wk, FilterMethod::FrequencyDomain);
            let _ = evaluate(&x, dt, Weighting::Wd, FilterMethod::Bilinear);
            let _ = gb10070::vlz(&x, dt);
            let _ = fta::fta_level(&x, dt, &fta::FtaConfig::default());
            let _ = deck::deck_acceleration(&x, dt, 5.0, Some(40.0));
            let _ = stats::running_rms(&x, dt, 1.0);
            let _ = stats::vdv(&x, dt);
        }
    }
}

#[test]
fn non_finite_input_is_reported_with_its_index() {
    let x = [0.0, 0.0, f64::NAN, 0.0];
    let want = Err(SignalError::NonFinite { index: 2 });
    assert_eq!(psd(&x, 0.001, Window::Hann).map(|_| ()), want);
    assert_eq!(sperling_wz(&x, 0.001, Direction::Lateral).map(|_| ()), want);
    assert_eq!(gb10070::vlz(&x, 0.001).map(|_| ()), want);
    assert_eq!(
        deck::deck_acceleration(&x, 0.001, 5.0, None).map(|_| ()),
        want
    );
    assert_eq!(stats::rms(&x).map(|_| ()), want);
}

#[test]
fn bad_sample_interval_is_reported() {
    for dt in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let r = gb10070::vlz(&[0.0; 100], dt);
        assert!(
            matches!(r, Err(SignalError::InvalidSampleInterval { dt_s }) if dt_s.to_bits() == dt.to_bits()),
            "{dt}: {r:?}"
        );
    }
}

#[test]
fn constant_input_gives_well_defined_values() {
    let x = vec![9.81; 4000];
    let dt = 0.001;
    assert_eq!(sperling_wz(&x, dt, Direction::Vertical).unwrap().wz, 0.0);
    assert_eq!(gb10070::vlz(&x, dt).unwrap().vlz_db, LEVEL_FLOOR_DB);
    let f = fta::fta_level(&x, dt, &fta::FtaConfig::default()).unwrap();
    assert_eq!(f.lv_max_vdb, LEVEL_FLOOR_DB);
    let e = evaluate(&x, dt, Weighting::Wk, FilterMethod::FrequencyDomain).unwrap();
    assert_eq!((e.a_w_m_per_s2, e.crest_factor), (0.0, None));
    // The deck check takes the signal as given (no mean removal): a constant passes through.
    let d = deck::deck_acceleration(&x, dt, 5.0, None).unwrap();
    assert!((d.peak_m_per_s2 - 9.81).abs() < 1e-9);
}
