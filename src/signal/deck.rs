//! EN 1990 Annex A2 (A2.4.4.2.1) deck vertical acceleration: peak |a| after low-pass
//! filtering at the greatest of 30 Hz, 1.5·f1 and f3 (reference sheet §3).
//!
//! # Filter
//!
//! A2.4.4.2.1 asks to consider every frequency up to the cut-off, so the filter must *pass*
//! them: its passband ends at the cut-off, not its −3 dB point. spancheck uses a zero-phase
//! Butterworth low-pass of order 8 (four bilinear biquads, prewarped) run forward and backward
//! ([`super::filter::SosFilter::filtfilt`]), so peaks are neither shifted nor distorted by
//! phase. The forward–backward magnitude is `|H|²`, maximally flat and monotonic; the design
//! corner is placed at `f0 ≈ 1.39·f_cut` ([`design_corner_hz`], exact for the digital filter)
//! so that the **complete** filter's gain at the cut-off is [`PASSBAND_GAIN_AT_CUTOFF`] =
//! 0.995: the passband error is at most 0.5 % (at the cut-off; 0.004 % at `0.7·f_cut`, none at
//! 0 Hz). Above the cut-off content is let through partly, on the safe side: 50 % at
//! `1.39·f_cut`, 0.3 % (−50 dB) at `2·f_cut`. (Before issue 24 the complete filter was −3 dB at
//! the cut-off, which took about 29 % off a mode sitting at the cut-off, as f3 does for the seed
//! spans.) No mean removal: the caller passes the dynamic acceleration.

use super::filter::SosFilter;
use super::stats::peak_abs;
use super::{check_dt, check_positive, check_signal, Result, SignalError};

/// Lowest cutoff of A2.4.4.2.1, Hz.
pub const MIN_CUTOFF_HZ: f64 = 30.0;
/// Butterworth order of one pass.
pub const FILTER_ORDER: usize = 8;

/// Gain of the complete (forward–backward) filter at the cut-off: the passband's worst error.
pub const PASSBAND_GAIN_AT_CUTOFF: f64 = 0.995;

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

/// Zero-phase low-pass passing every frequency up to `cutoff_hz` (gain ≥
/// [`PASSBAND_GAIN_AT_CUTOFF`]; module docs).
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

/// Design corner `f0` of one pass such that the forward–backward digital filter's gain at
/// `cutoff_hz` is exactly `g` = [`PASSBAND_GAIN_AT_CUTOFF`]. The bilinear Butterworth
/// prewarped at `f0` has `|H|² = 1/(1 + (tan(πf/fs)/tan(πf0/fs))^(2n))`, so
/// `tan(πf0/fs) = tan(πf_cut/fs)/(1/g − 1)^(1/(2n))` (n = [`FILTER_ORDER`]); for
/// `f_cut ≪ fs` this is `f0 ≈ 1.392·f_cut`.
#[must_use]
pub fn design_corner_hz(cutoff_hz: f64, fs_hz: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let r = (1.0 / PASSBAND_GAIN_AT_CUTOFF - 1.0).powf(1.0 / (2 * FILTER_ORDER) as f64);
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
