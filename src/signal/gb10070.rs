//! Vertical vibration level VLz per GB 10071-88 §2 (measurement method) for the limits of
//! GB 10070-88 (reference sheet §5).
//!
//! # Method
//!
//! 1. One-third-octave band mean squares `a²_rms,i` of the acceleration for the 20 bands
//!    1–80 Hz (band numbers 0..=19, exact centres `10^(n/10)` Hz, edges `f_c·10^(∓1/20)`;
//!    bins of the one-sided rectangular-window PSD summed inside each band — see
//!    [`super::bands`]).
//! 2. `VAL_i = 20·log10(a_rms,i / a0)`, `a0 = 1e-6 m/s²`.
//! 3. Band correction `W_i` of the **ISO 2631-1:1985 Z weighting** (table
//!    [`Z_WEIGHT_1985_DB`], integer dB) — **not** the 1997 Wk.
//! 4. `VLz = 10·log10 Σ_i 10^((VAL_i + W_i)/10)`, computed from the mean squares directly
//!    (so bands with no energy contribute nothing rather than their floor).
//!
//! The result is for the whole record passed in. GB 10071's evaluation of railway
//! vibration uses the maximum reading (1-s time weighting) per passage; pass the relevant
//! window, or slide this over the record. Levels use the −100 dB floor of
//! [`super::bands::level_db`].

use super::bands::{band_mean_squares, power_level_db, third_octave_bands, ThirdOctaveBand};
use super::{invalid, Result};

/// Reference acceleration a0, m/s² (GB 10071-88 §2).
pub const REFERENCE_ACCELERATION_M_PER_S2: f64 = 1e-6;

/// Lowest band number (1 Hz).
pub const LOWEST_BAND: i32 = 0;
/// Highest band number (79.43 Hz, nominal 80 Hz).
pub const HIGHEST_BAND: i32 = 19;

/// ISO 2631-1:1985 vertical (Z) band corrections in dB for the 1/3-octave bands with
/// nominal centres 1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5, 6.3, 8, 10, 12.5, 16, 20, 25, 31.5,
/// 40, 50, 63, 80 Hz (band numbers 0..=19; reference sheet §5 table).
pub const Z_WEIGHT_1985_DB: [f64; 20] = [
    -6.0, -5.0, -4.0, -3.0, -2.0, -1.0, 0.0, 0.0, 0.0, 0.0, -2.0, -4.0, -6.0, -8.0, -10.0, -12.0,
    -14.0, -16.0, -18.0, -20.0,
];

/// Closed form of the 1985 Z weighting (linear factor): `½√f` for 1 ≤ f < 4 Hz, 1 for
/// 4–8 Hz, `8/f` for 8 < f ≤ 80 Hz (reference sheet §5).
///
/// # Errors
/// `f_hz` outside 1–80 Hz (the weighting is defined there only).
pub fn z_weight_1985(f_hz: f64) -> Result<f64> {
    if !(1.0..=80.0).contains(&f_hz) {
        return Err(invalid("f_hz", f_hz, "a frequency in 1..=80 Hz"));
    }
    Ok(if f_hz < 4.0 {
        0.5 * f_hz.sqrt()
    } else if f_hz <= 8.0 {
        1.0
    } else {
        8.0 / f_hz
    })
}

/// One band of a VLz evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandLevel {
    /// The band.
    pub band: ThirdOctaveBand,
    /// Band RMS acceleration, m/s².
    pub a_rms_m_per_s2: f64,
    /// `VAL_i = 20·log10(a_rms,i/a0)`, dB.
    pub val_db: f64,
    /// Band correction `W_i`, dB.
    pub weight_db: f64,
    /// `VAL_i + W_i`, dB (floored).
    pub weighted_db: f64,
}

/// VLz and its band levels.
#[derive(Debug, Clone, PartialEq)]
pub struct Vlz {
    /// The 20 bands, 1 → 80 Hz.
    pub bands: Vec<BandLevel>,
    /// Z-weighted vibration level VLz, dB re 1e-6 m/s².
    pub vlz_db: f64,
}

/// VLz of an acceleration record in m/s² (module docs give the method).
///
/// # Errors
/// Empty/non-finite input or fewer than 2 samples, invalid `dt_s`, sample rate below
/// ≈178 Hz (Nyquist must pass the 80 Hz band's upper edge, 89.1 Hz).
pub fn vlz(a_m_per_s2: &[f64], dt_s: f64) -> Result<Vlz> {
    let bands = third_octave_bands(LOWEST_BAND, HIGHEST_BAND);
    let ms = band_mean_squares(a_m_per_s2, dt_s, &bands)?;
    let a0_sq = REFERENCE_ACCELERATION_M_PER_S2 * REFERENCE_ACCELERATION_M_PER_S2;
    let mut weighted_sum = 0.0;
    let levels = bands
        .iter()
        .zip(&ms)
        .zip(Z_WEIGHT_1985_DB)
        .map(|((band, &ms_i), w_db)| {
            let weighted_ms = ms_i * 10f64.powf(w_db / 10.0);
            weighted_sum += weighted_ms;
            BandLevel {
                band: *band,
                a_rms_m_per_s2: ms_i.sqrt(),
                val_db: power_level_db(ms_i, a0_sq),
                weight_db: w_db,
                weighted_db: power_level_db(weighted_ms, a0_sq),
            }
        })
        .collect();
    Ok(Vlz {
        bands: levels,
        vlz_db: power_level_db(weighted_sum, a0_sq),
    })
}

/// Running VLz: the largest Z-weighted level over windows of `window_s` (GB 10071-88 uses the
/// maximum reading with a 1-s time weighting per passage; a rectangular 1-s window here),
/// dB re 1e-6 m/s².
///
/// The record is weighted in the frequency domain by the same band corrections as [`vlz`]
/// (each 1/3-octave band of 1–80 Hz by its `W_i`, nothing outside 0.89–89.1 Hz), so that over
/// the whole record the weighted mean square equals the band sum of [`vlz`] (Parseval); the
/// running RMS of the weighted signal then gives the level of each window. A record shorter
/// than the window is one window.
///
/// # Errors
/// As [`vlz`]; an invalid `window_s`.
pub fn vlz_max_running(a_m_per_s2: &[f64], dt_s: f64, window_s: f64) -> Result<f64> {
    use super::spectrum::{apply_frequency_response, Extension};
    // The checks of `vlz` (finite, long enough, sample rate).
    vlz(&a_m_per_s2[..a_m_per_s2.len().min(4)], dt_s)?;
    let bands = third_octave_bands(LOWEST_BAND, HIGHEST_BAND);
    let centred = super::centred(a_m_per_s2);
    let weighted = apply_frequency_response(&centred, dt_s, Extension::ZeroPadded, |f| {
        let gain = bands
            .iter()
            .zip(Z_WEIGHT_1985_DB)
            .find(|(b, _)| f >= b.lower_hz && f < b.upper_hz)
            .map_or(0.0, |(_, w)| 10f64.powf(w / 20.0));
        rustfft::num_complex::Complex64::new(gain, 0.0)
    });
    let n_w = super::stats::window_samples(dt_s, window_s)?;
    let rms = if weighted.len() <= n_w {
        super::stats::rms(&weighted)?
    } else {
        super::stats::max_running_rms(&weighted, dt_s, window_s)?
    };
    let a0 = REFERENCE_ACCELERATION_M_PER_S2;
    Ok(power_level_db(rms * rms, a0 * a0))
}
