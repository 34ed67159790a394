//! Shared machinery: Butterworth/bilinear filters and one-third-octave bands.
//!
//! Source of reference values: Butterworth magnitude 1/√(1 + (tan(πf/fs)/tan(πf0/fs))^(2n))
//! of the prewarped bilinear design (Oppenheim & Schafer §7.1.2); IEC 61260 base-10 band
//! centres 10^(n/10) with edges ×10^(±1/20).
//! TEST GOAL: filter design hits its corner exactly, DC/HF gains are right, zero-phase
//! filtering does not shift a tone; bands tile the axis; levels have a floor, not −inf.
//! Tolerance: 1e-12 for closed-form magnitudes and band edges (rounding only); 1e-3 for the
//! zero-phase tone check (edge effects excluded).

use super::common;

use common::{assert_abs, assert_rel, sine};
use spancheck::signal::bands::{level_db, power_level_db, third_octave_bands, LEVEL_FLOOR_DB};
use spancheck::signal::filter::SosFilter;
use spancheck::signal::stats::rms;

#[test]
fn butterworth_design() {
    let fs = 1000.0;
    for order in [1, 2, 3, 4, 6] {
        let lp = SosFilter::butterworth_lowpass(order, 50.0, fs).unwrap();
        let hp = SosFilter::butterworth_highpass(order, 50.0, fs).unwrap();
        assert_rel(lp.magnitude(50.0), 0.5f64.sqrt(), 1e-12, "LP −3 dB");
        assert_rel(hp.magnitude(50.0), 0.5f64.sqrt(), 1e-12, "HP −3 dB");
        assert_rel(lp.magnitude(1e-9), 1.0, 1e-12, "LP DC");
        assert!(hp.magnitude(1e-6) < 1e-6, "HP DC");
        let f = 120.0;
        let r = (std::f64::consts::PI * f / fs).tan() / (std::f64::consts::PI * 50.0 / fs).tan();
        let expected = 1.0 / (1.0 + r.powi(2 * order as i32)).sqrt();
        assert_rel(
            lp.magnitude(f),
            expected,
            1e-12,
            &format!("LP order {order} at {f} Hz"),
        );
    }
    assert!(SosFilter::butterworth_lowpass(0, 50.0, fs).is_err());
    assert!(SosFilter::butterworth_lowpass(4, 600.0, fs).is_err());
}

#[test]
fn zero_phase_keeps_the_tone_in_place() {
    let fs = 1000.0;
    let x = sine(1.0, 5.0, 0.7, 1.0 / fs, 4000);
    let lp = SosFilter::butterworth_lowpass(4, 40.0, fs).unwrap();
    let y = lp.filtfilt(&x);
    let err: Vec<f64> = y.iter().zip(&x).map(|(a, b)| a - b).collect();
    assert!(rms(&err[200..3800]).unwrap() < 1e-3);
    // The causal filter, by contrast, delays it.
    let c = lp.filter(&x);
    let err: Vec<f64> = c.iter().zip(&x).map(|(a, b)| a - b).collect();
    assert!(rms(&err[200..3800]).unwrap() > 0.05);
    assert!(lp.filtfilt(&[]).is_empty());
}

#[test]
fn bands_tile_the_axis() {
    let b = third_octave_bands(0, 19);
    assert_eq!(b.len(), 20);
    assert_rel(b[0].center_hz, 1.0, 1e-15, "1 Hz");
    assert_rel(b[19].center_hz, 79.432_823_472_428_15, 1e-12, "80 Hz band");
    assert_rel(b[0].lower_hz, 10f64.powf(-0.05), 1e-15, "lower edge");
    for w in b.windows(2) {
        assert_rel(w[0].upper_hz, w[1].lower_hz, 1e-12, "shared edge");
    }
    assert!(third_octave_bands(3, 2).is_empty());
}

#[test]
fn levels_have_a_floor() {
    assert_eq!(level_db(0.0, 1e-6), LEVEL_FLOOR_DB);
    assert_eq!(power_level_db(0.0, 1.0), LEVEL_FLOOR_DB);
    assert_abs(level_db(1e-2, 1e-6), 80.0, 1e-12, "80 dB");
    assert!(level_db(f64::NAN, 1.0).is_nan());
}
