//! EN 1990 Annex A2 (A2.4.4.2.1) deck vertical acceleration: peak |a| after low-pass
//! filtering at the greatest of 30 Hz, 1.5·f1 and f3 (reference sheet §3).
//!
//! # Filter
//!
//! Zero-phase Butterworth low-pass: a 4th-order Butterworth (two bilinear biquads,
//! prewarped) run forward and backward ([`super::filter::SosFilter::filtfilt`]), so peaks
//! are not shifted or distorted by phase. The forward–backward magnitude is `|H|²`; the
//! design corner is raised to `f0 ≈ 1.116·f_cut` ([`design_corner_hz`], exact for the
//! digital filter) so that the **complete** zero-phase filter is −3 dB at `f_cut` (content at the highest frequency the
//! code asks to consider is kept at ≥ 71 %; at `f_cut/2` the loss is 0.2 %, at `f_cut/3`
//! below 0.02 %; above `2·f_cut` the attenuation exceeds 40 dB). No mean removal: the
//! caller passes the dynamic acceleration.

use super::filter::SosFilter;
use super::stats::peak_abs;
use super::{check_dt, check_positive, check_signal, Result, SignalError};

/// Lowest cutoff of A2.4.4.2.1, Hz.
pub const MIN_CUTOFF_HZ: f64 = 30.0;
/// Butterworth order of one pass.
pub const FILTER_ORDER: usize = 4;

/// `max(30 Hz, 1.5·f1, f3)` (EN 1990 A2.4.4.2.1). `f3_hz` is the third vertical bending
/// frequency if known (`None`: not considered).
///
/// # Errors
/// `f1_hz` or a given `f3_hz` not finite and > 0.
pub fn cutoff_hz(f1_hz: f64, f3_hz: Option<f64>) -> Result<f64> {
    check_positive("f1_hz", f1_hz)?;
    let mut c = MIN_CUTOFF_HZ.max(1.5 * f1_hz);
    if let Some(f3) = f3_hz {
        check_positive("f3_hz", f3)?;
        c = c.max(f3);
    }
    Ok(c)
}

/// Zero-phase low-pass with −3 dB at `cutoff_hz` (module docs).
///
/// # Errors
/// Empty/non-finite input, invalid `dt_s` or cutoff,
/// [`SignalError::SampleRateTooLow`] when `fs < 2.5·cutoff_hz`.
pub fn lowpass_zero_phase(a_m_per_s2: &[f64], dt_s: f64, cutoff_hz: f64) -> Result<Vec<f64>> {
    let fs = check_dt(dt_s)?;
    check_signal(a_m_per_s2, 1)?;
    check_positive("cutoff_hz", cutoff_hz)?;
    if fs < 2.5 * cutoff_hz {
        return Err(SignalError::SampleRateTooLow {
            fs_hz: fs,
            min_hz: 2.5 * cutoff_hz,
            reason: "the deck-acceleration low-pass (cutoff at most 0.4·fs)",
        });
    }
    let f0 = design_corner_hz(cutoff_hz, fs);
    let filter = SosFilter::butterworth_lowpass(FILTER_ORDER, f0, fs)?;
    Ok(filter.filtfilt(a_m_per_s2))
}

/// Design corner `f0` of one pass such that the forward–backward digital filter is exactly
/// −3 dB at `cutoff_hz`. The bilinear Butterworth prewarped at `f0` has
/// `|H|² = 1/(1 + (tan(πf/fs)/tan(πf0/fs))^(2n))`, so
/// `tan(πf0/fs) = tan(πf_cut/fs)/(√2 − 1)^(1/(2n))` (n = [`FILTER_ORDER`]); for
/// `f_cut ≪ fs` this is `f0 ≈ 1.116·f_cut`.
#[must_use]
pub fn design_corner_hz(cutoff_hz: f64, fs_hz: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let r = (std::f64::consts::SQRT_2 - 1.0).powf(1.0 / (2 * FILTER_ORDER) as f64);
    fs_hz / pi * ((pi * cutoff_hz / fs_hz).tan() / r).atan()
}

/// Result of [`deck_acceleration`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeckAcceleration {
    /// Peak |a| of the filtered acceleration, m/s².
    pub peak_m_per_s2: f64,
    /// Sample index of the peak (first one if tied).
    pub peak_index: usize,
    /// Cutoff used, Hz.
    pub cutoff_hz: f64,
}

/// Peak deck acceleration per A2.4.4.2.1: low-pass at [`cutoff_hz`]`(f1, f3)`, then max |a|.
///
/// # Errors
/// As [`cutoff_hz`] and [`lowpass_zero_phase`].
pub fn deck_acceleration(
    a_m_per_s2: &[f64],
    dt_s: f64,
    f1_hz: f64,
    f3_hz: Option<f64>,
) -> Result<DeckAcceleration> {
    let cut = cutoff_hz(f1_hz, f3_hz)?;
    let filtered = lowpass_zero_phase(a_m_per_s2, dt_s, cut)?;
    let (peak_index, peak) = peak_abs(&filtered)?;
    Ok(DeckAcceleration {
        peak_m_per_s2: peak,
        peak_index,
        cutoff_hz: cut,
    })
}
