//! EN 1990 A2.4.4.2.1 deck acceleration.
//!
//! Source of reference values: reference sheet §3 (cutoff = greatest of 30 Hz, 1.5·f1, f3);
//! Butterworth magnitude `|H|² = 1/(1 + (f/f0)^8)` of the forward–backward 4th-order filter.
//! TEST GOAL: a 10 Hz sinusoid plus 200 Hz content gives the 10 Hz amplitude after
//! filtering; the cutoff logic picks the right branch; the complete filter is −3 dB at the
//! cutoff.
//! Tolerances: 2 % on the peak (the brief; the filter's passband loss at 10 Hz is 0.01 %,
//! the 200 Hz residue is < 0.1 % of its amplitude); 0.5 % on the −3 dB gain (bilinear
//! design corner is computed from the digital response, so only rounding and the
//! finite record remain).

use super::common;

use common::{assert_abs, assert_rel, sine};
use spancheck::signal::deck::{cutoff_hz, deck_acceleration, lowpass_zero_phase};
use spancheck::signal::stats::rms;
use spancheck::signal::SignalError;

const DT: f64 = 0.001;

#[test]
fn ten_hz_amplitude_survives_200_hz_content() {
    let n = 5000;
    let low = sine(1.2, 10.0, 0.3, DT, n);
    let high = sine(2.0, 200.0, 0.0, DT, n);
    let x: Vec<f64> = low.iter().zip(&high).map(|(a, b)| a + b).collect();
    let raw_peak = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(raw_peak > 3.0, "the 200 Hz content dominates the raw peak");
    let d = deck_acceleration(&x, DT, 5.0, None).unwrap();
    assert_eq!(d.cutoff_hz, 30.0);
    assert_rel(d.peak_m_per_s2, 1.2, 0.02, "filtered peak");
    // Zero phase: the filtered signal lines up with the 10 Hz component (no delay).
    let y = lowpass_zero_phase(&x, DT, 30.0).unwrap();
    let err: Vec<f64> = y.iter().zip(&low).map(|(a, b)| a - b).collect();
    assert!(rms(&err[500..4500]).unwrap() < 0.005, "no phase shift");
}

#[test]
fn cutoff_selection() {
    assert_eq!(cutoff_hz(5.0, None).unwrap(), 30.0);
    assert_eq!(cutoff_hz(20.0, None).unwrap(), 30.0); // 1.5·20 = 30
    assert_eq!(cutoff_hz(24.0, None).unwrap(), 36.0);
    assert_eq!(cutoff_hz(5.0, Some(45.0)).unwrap(), 45.0);
    assert_eq!(cutoff_hz(30.0, Some(40.0)).unwrap(), 45.0);
    assert!(matches!(
        cutoff_hz(0.0, None),
        Err(SignalError::InvalidParameter { .. })
    ));
    assert!(matches!(
        cutoff_hz(5.0, Some(f64::NAN)),
        Err(SignalError::InvalidParameter { .. })
    ));
}

#[test]
fn complete_filter_is_minus_3_db_at_the_cutoff() {
    let n = 20_000;
    for cut in [30.0, 45.0, 80.0] {
        let y = lowpass_zero_phase(&sine(1.0, cut, 0.0, DT, n), DT, cut).unwrap();
        let gain = rms(&y[2000..18_000]).unwrap() * 2f64.sqrt();
        assert_rel(gain, 0.5f64.sqrt(), 0.005, &format!("gain at {cut} Hz"));
    }
}

#[test]
fn edge_cases() {
    assert!(matches!(
        deck_acceleration(&[0.0; 100], 0.02, 5.0, None),
        Err(SignalError::SampleRateTooLow { .. })
    ));
    assert_eq!(
        deck_acceleration(&[], DT, 5.0, None),
        Err(SignalError::Empty)
    );
    let d = deck_acceleration(&[0.0; 100], DT, 5.0, None).unwrap();
    assert_eq!(d.peak_m_per_s2, 0.0);
    // A single sample and a constant pass straight through (edge padding degenerates).
    assert_abs(
        deck_acceleration(&[0.7], DT, 5.0, None)
            .unwrap()
            .peak_m_per_s2,
        0.7,
        1e-12,
        "one sample",
    );
    assert_abs(
        deck_acceleration(&[0.7; 50], DT, 5.0, None)
            .unwrap()
            .peak_m_per_s2,
        0.7,
        1e-12,
        "constant",
    );
}
