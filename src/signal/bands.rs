//! Base-10 one-third-octave bands, band mean squares from the PSD, and dB levels.
//!
//! Shared by [`super::gb10070`] (acceleration bands) and [`super::fta`] (velocity bands).
//!
//! # Band definition
//!
//! Band `n` has the exact centre `f_c = 10^(n/10)` Hz (IEC 61260 / ANSI S1.11 base-10
//! series; band 0 = 1 Hz, band 19 = 79.43 Hz, nominally "80 Hz") and edges
//! `f_c·10^(∓1/20)`. Adjacent bands share their edge.
//!
//! # Band mean square (method)
//!
//! The mean is removed, the record is zero-padded if needed so that the narrowest band
//! holds at least [`MIN_BINS_PER_BAND`] bins, and the one-sided rectangular-window PSD `G_k`
//! (see [`super::spectrum::psd_zero_padded`]) is summed over the bins with
//! `lower ≤ f_k < upper`: `ms_band = Σ G_k·df`. The rectangular window conserves energy
//! (a transient keeps its full energy); a tone that is not on a bin leaks a little into the
//! neighbouring bands. Mean squares refer to the whole record duration.

use super::spectrum::{psd_zero_padded, Window};
use super::{centred, check_dt, check_signal, Result, SignalError};

/// Level reported for a zero (or vanishingly small) quantity instead of −inf, in dB.
///
/// −100 dB is far below anything physical here (re 1e-6 m/s² it is 1e-11 m/s²), so a
/// comparison `level ≤ limit` still passes for a zero signal and no −inf reaches a report.
pub const LEVEL_FLOOR_DB: f64 = -100.0;

/// Minimum number of PSD bins in the narrowest band; the record is zero-padded to reach it.
pub const MIN_BINS_PER_BAND: usize = 4;

/// Largest zero-padded FFT length [`band_mean_squares`] will use (2²⁴ samples). Records
/// needing more padding for the band resolution get [`SignalError::TooShort`].
pub const MAX_PADDED_LEN: usize = 1 << 24;

/// One one-third-octave band.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThirdOctaveBand {
    /// Band number `n`: exact centre `10^(n/10)` Hz.
    pub index: i32,
    /// Exact centre frequency, Hz.
    pub center_hz: f64,
    /// Lower edge `f_c·10^(−1/20)`, Hz.
    pub lower_hz: f64,
    /// Upper edge `f_c·10^(+1/20)`, Hz.
    pub upper_hz: f64,
}

impl ThirdOctaveBand {
    /// Band number `n` (centre `10^(n/10)` Hz).
    #[must_use]
    pub fn new(index: i32) -> Self {
        let center_hz = 10f64.powf(f64::from(index) / 10.0);
        let edge = 10f64.powf(1.0 / 20.0);
        Self {
            index,
            center_hz,
            lower_hz: center_hz / edge,
            upper_hz: center_hz * edge,
        }
    }

    /// Band width `upper − lower`, Hz.
    #[must_use]
    pub fn width_hz(&self) -> f64 {
        self.upper_hz - self.lower_hz
    }
}

/// Bands `lowest..=highest` (band numbers, centre `10^(n/10)` Hz). Empty if
/// `lowest > highest`.
#[must_use]
pub fn third_octave_bands(lowest: i32, highest: i32) -> Vec<ThirdOctaveBand> {
    (lowest..=highest).map(ThirdOctaveBand::new).collect()
}

/// Mean square of `x` in each band (method in the module docs), in (unit of x)².
///
/// # Errors
/// Empty/non-finite input or fewer than 2 samples; invalid `dt_s`; no bands; a record
/// that would need padding beyond [`MAX_PADDED_LEN`] ([`SignalError::TooShort`]);
/// [`SignalError::SampleRateTooLow`] if the Nyquist frequency is below the upper edge of
/// the highest band.
pub fn band_mean_squares(x: &[f64], dt_s: f64, bands: &[ThirdOctaveBand]) -> Result<Vec<f64>> {
    let fs = check_dt(dt_s)?;
    check_signal(x, 2)?;
    let (Some(narrowest), Some(top)) = (
        bands.iter().map(ThirdOctaveBand::width_hz).reduce(f64::min),
        bands.iter().map(|b| b.upper_hz).reduce(f64::max),
    ) else {
        return Err(super::invalid("bands", 0.0, "at least one band"));
    };
    if fs < 2.0 * top {
        return Err(SignalError::SampleRateTooLow {
            fs_hz: fs,
            min_hz: 2.0 * top,
            reason: "the highest one-third-octave band (Nyquist above its upper edge)",
        });
    }
    let centred = centred(x);
    // df = fs/n_fft ≤ narrowest/MIN_BINS_PER_BAND.
    let needed = (MIN_BINS_PER_BAND as f64 * fs / narrowest).ceil() as usize;
    if needed > x.len() && needed > MAX_PADDED_LEN {
        // Padding that far would exhaust memory: ask for a longer record instead.
        return Err(SignalError::TooShort {
            needed,
            got: x.len(),
        });
    }
    let n_fft = x.len().max(needed);
    let p = psd_zero_padded(&centred, dt_s, Window::Rectangular, n_fft)?;
    Ok(bands
        .iter()
        .map(|b| p.power_between(b.lower_hz, b.upper_hz))
        .collect())
}

/// Level `20·log10(value/reference)` in dB, with [`LEVEL_FLOOR_DB`] as the floor
/// (a zero `value` gives the floor, never −inf). `value` is an amplitude-like quantity
/// (RMS), `reference > 0`.
#[must_use]
pub fn level_db(value: f64, reference: f64) -> f64 {
    power_level_db(value * value, reference * reference)
}

/// Level `10·log10(power/reference_power)` in dB with the same floor as [`level_db`].
#[must_use]
pub fn power_level_db(power: f64, reference_power: f64) -> f64 {
    let ratio = power / reference_power;
    if ratio.is_nan() {
        return f64::NAN;
    }
    let floor_ratio = 10f64.powf(LEVEL_FLOOR_DB / 10.0);
    if ratio <= floor_ratio {
        LEVEL_FLOOR_DB
    } else {
        10.0 * ratio.log10()
    }
}
