//! VLz per GB 10071-88 / GB 10070-88.
//!
//! Source of reference values: reference sheet §5 — VAL = 20·log10(a/1e-6), the ISO
//! 2631-1:1985 Z band-correction table (integer dB) and its closed form ½√f / 1 / 8/f,
//! VLz = 10·log10 Σ 10^((VAL_i + W_i)/10), and the conversions 65/70/80 dB ↔
//! 1.78e-3/3.16e-3/1.0e-2 m/s².
//! TEST GOAL: a tone of RMS a inside the flat 4–8 Hz range reads 20·log10(a/1e-6); a tone
//! at 16 Hz is corrected by −6 dB; tones in several bands sum by energy; the table matches
//! the closed form.
//! Tolerances: ±0.1 dB for tones (on-bin tones, rectangular window: only rounding and the
//! interpolation leakage of zero padding, < 0.01 dB); 0.6 dB for table vs closed form
//! (the table is rounded to 1 dB, plus nominal-vs-exact centre).

use super::common;

use common::{assert_abs, sine};
use spancheck::signal::bands::{third_octave_bands, LEVEL_FLOOR_DB};
use spancheck::signal::gb10070::{vlz, z_weight_1985, Z_WEIGHT_1985_DB};
use spancheck::signal::SignalError;

const DT: f64 = 0.001;
const N: usize = 20_000;

fn db(a_rms: f64) -> f64 {
    20.0 * (a_rms / 1e-6).log10()
}

#[test]
fn six_hz_tone_reads_its_rms_level() {
    for a_rms in [1.78e-3, 3.16e-3, 1.0e-2, 0.5] {
        let x = sine(a_rms * 2f64.sqrt(), 6.0, 0.4, DT, N);
        let v = vlz(&x, DT).unwrap();
        assert_abs(
            v.vlz_db,
            db(a_rms),
            0.1,
            &format!("VLz of {a_rms} m/s² at 6 Hz"),
        );
        let band = v.bands.iter().find(|b| b.band.index == 8).unwrap(); // 6.3 Hz band
        assert_abs(band.val_db, db(a_rms), 0.1, "VAL in the 6.3 Hz band");
        assert_eq!(band.weight_db, 0.0);
    }
    // The conversions of the reference sheet: 65/70/80 dB.
    for (level, a) in [(65.0, 1.78e-3), (70.0, 3.16e-3), (80.0, 1.0e-2)] {
        assert_abs(db(a), level, 0.02, "conversion");
    }
}

#[test]
fn sixteen_hz_tone_is_corrected_by_minus_6_db() {
    let a_rms = 0.01;
    let v = vlz(&sine(a_rms * 2f64.sqrt(), 16.0, 0.0, DT, N), DT).unwrap();
    assert_abs(v.vlz_db, db(a_rms) - 6.0, 0.1, "VLz at 16 Hz");
}

#[test]
fn tones_in_several_bands_add_by_energy() {
    let (a1, a2) = (0.02, 0.05);
    let x: Vec<f64> = sine(a1 * 2f64.sqrt(), 4.0, 0.0, DT, N)
        .iter()
        .zip(sine(a2 * 2f64.sqrt(), 31.5, 1.0, DT, N))
        .map(|(u, v)| u + v)
        .collect();
    let v = vlz(&x, DT).unwrap();
    let expected = 10.0 * (10f64.powf(db(a1) / 10.0) + 10f64.powf((db(a2) - 12.0) / 10.0)).log10();
    assert_abs(v.vlz_db, expected, 0.1, "energy sum");
}

#[test]
fn correction_table_matches_closed_form() {
    for (band, w_db) in third_octave_bands(0, 19).iter().zip(Z_WEIGHT_1985_DB) {
        let f = band.center_hz.clamp(1.0, 80.0);
        let closed = 20.0 * z_weight_1985(f).unwrap().log10();
        assert_abs(w_db, closed, 0.6, &format!("band {:.2} Hz", band.center_hz));
    }
}

#[test]
fn zero_signal_and_errors() {
    let v = vlz(&[0.0; 5000], DT).unwrap();
    assert_eq!(v.vlz_db, LEVEL_FLOOR_DB);
    assert!(v.bands.iter().all(|b| b.val_db == LEVEL_FLOOR_DB));
    assert!(matches!(
        vlz(&[0.0; 5000], 0.01),
        Err(SignalError::SampleRateTooLow { .. })
    ));
    assert!(matches!(
        vlz(&[1.0], DT),
        Err(SignalError::TooShort { needed: 2, got: 1 })
    ));
    assert!(matches!(
        z_weight_1985(90.0),
        Err(SignalError::InvalidParameter { .. })
    ));
}
