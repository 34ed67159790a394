//! EN 1990 A2.4.4.2.1 deck acceleration.
//!
//! Source of reference values: reference sheet §3 (cutoff = greatest of 30 Hz, 1.5·f1, f3);
//! Butterworth magnitude `|H|² = 1/(1 + (f/f0)^16)` of the forward–backward 8th-order filter,
//! its corner placed so that the complete filter passes the cut-off at 0.995.
//! TEST GOAL: a 10 Hz sinusoid plus 200 Hz content gives the 10 Hz amplitude after
//! filtering; the cutoff logic picks the right branch; the complete filter passes every
//! frequency up to the cut-off (issue 24: gain at the cut-off within 1 % of 1) and stops
//! twice the cut-off.
//! Tolerances: 2 % on the peak (the brief; the filter's passband loss at 10 Hz is below 1e-6,
//! the 200 Hz residue is < 0.1 % of its amplitude); the gain at the cut-off within 1 % of 1
//! (the issue; the design value is 0.995, only rounding and the finite record remain).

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
fn complete_filter_passes_the_cutoff_and_stops_twice_it() {
    let n = 20_000;
    let gain_at = |f: f64, cut: f64| {
        let y = lowpass_zero_phase(&sine(1.0, f, 0.0, DT, n), DT, cut).unwrap();
        rms(&y[2000..18_000]).unwrap() * 2f64.sqrt()
    };
    for cut in [30.0, 45.0, 80.0] {
        let g = gain_at(cut, cut);
        assert!((g - 1.0).abs() < 0.01, "gain at the cut-off {cut} Hz: {g}");
        assert_rel(g, 0.995, 0.002, &format!("design gain at {cut} Hz"));
        // Flat below: at 0.7·f_cut the loss is under 0.1 %.
        assert!((gain_at(0.7 * cut, cut) - 1.0).abs() < 1e-3);
        // Stopped above: twice the cut-off is below −40 dB.
        assert!(gain_at(2.0 * cut, cut) < 0.01, "gain at {} Hz", 2.0 * cut);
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
