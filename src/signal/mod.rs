//! Signal processing for spancheck: track-irregularity synthesis, spectra, and the
//! comfort / environmental / deck metrics that the rule tables compare with limits.
//!
//! # Scope
//!
//! Pure functions over slices with an explicit sample interval `dt_s` (or spatial step
//! `dx_m`). The module knows nothing of bridges, trains or codes: the caller picks the
//! signal (deck acceleration, car-body acceleration, …) and the metric. Everything is SI
//! inside; units are in names (`_m_per_s2`, `_hz`, `_db`, `_vdb`).
//!
//! # Submodules
//!
//! | module | what | source |
//! |---|---|---|
//! | [`spectrum`] | one-sided amplitude spectrum, PSD, Welch PSD | textbook DFT conventions |
//! | [`bands`] | base-10 one-third-octave bands, band mean squares, dB levels | IEC 61260 band centres |
//! | [`filter`] | bilinear-transform biquads, Butterworth, zero-phase filtering | textbook |
//! | [`stats`] | RMS, peak, running RMS, VDV | ISO 2631-1 §6 |
//! | [`irregularity`] | FRA vertical-profile PSD and profile synthesis | seed Eq. 10; FRA |
//! | [`profile`] | C2 cubic-spline rail profile, CSV input | — |
//! | [`resonance`] | driving/dominant frequencies, speed parameter, resonance and cancellation speeds, peak matching | seed Eq. 13–14; Frýba; Yang et al. 1997 |
//! | [`sperling`] | Sperling ride index Wz and comfort scale | seed Eq. 11–12, Table 2 |
//! | [`iso2631`] | Wk/Wd weighting, a_w, MTVV, VDV, crest factor, level | ISO 2631-1:1997 Annex A |
//! | [`gb10070`] | VLz per GB 10071-88 / GB 10070-88 | ISO 2631-1:1985 Z weighting |
//! | [`fta`] | FTA vibration velocity level Lv and 1/3-octave velocity spectrum | FTA 2006/2018 manual |
//! | [`deck`] | EN 1990 A2 deck acceleration after low-pass filtering | EN 1990 A2.4.4.2.1 |
//!
//! # Conventions shared by all metrics
//!
//! * Input validation: empty → [`SignalError::Empty`], NaN/inf → [`SignalError::NonFinite`]
//!   with the first bad index, `dt_s ≤ 0` or non-finite → [`SignalError::InvalidSampleInterval`].
//! * Levels in dB of a zero (or vanishingly small) quantity are reported as
//!   [`bands::LEVEL_FLOOR_DB`] (−100 dB) instead of −inf; see [`bands::level_db`].
//! * Determinism: same input → bit-identical output. No hash maps; profile synthesis uses
//!   `libm` and a ChaCha8 RNG so profiles are identical on every platform. FFT results are
//!   deterministic on one machine; rustfft may pick different SIMD paths on other CPUs, so
//!   FFT-based metrics can differ across machines in the last bits.

pub mod bands;
pub mod deck;
mod error;
pub mod filter;
pub mod fta;
pub mod gb10070;
pub mod irregularity;
pub mod iso2631;
pub mod profile;
pub mod resonance;
pub mod spectrum;
pub mod sperling;
pub mod stats;

pub use error::{Result, SignalError};

/// Checks a signal: not empty, at least `needed` samples, all finite.
pub(crate) fn check_signal(x: &[f64], needed: usize) -> Result<()> {
    if x.is_empty() {
        return Err(SignalError::Empty);
    }
    if x.len() < needed {
        return Err(SignalError::TooShort {
            needed,
            got: x.len(),
        });
    }
    check_finite(x)
}

/// Checks that every sample is finite; reports the first offending index.
pub(crate) fn check_finite(x: &[f64]) -> Result<()> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(SignalError::NonFinite { index }),
        None => Ok(()),
    }
}

/// Checks a sample interval and returns the sample rate 1/dt.
pub(crate) fn check_dt(dt_s: f64) -> Result<f64> {
    if dt_s.is_finite() && dt_s > 0.0 {
        Ok(1.0 / dt_s)
    } else {
        Err(SignalError::InvalidSampleInterval { dt_s })
    }
}

/// Checks `value` is finite and strictly positive.
pub(crate) fn check_positive(name: &str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(invalid(name, value, "a finite value > 0"))
    }
}

/// Builds an [`SignalError::InvalidParameter`].
pub(crate) fn invalid(name: &str, value: f64, expected: impl Into<String>) -> SignalError {
    SignalError::InvalidParameter {
        name: name.to_string(),
        value,
        expected: expected.into(),
    }
}

/// `x` with its arithmetic mean removed. A constant signal gives exact zeros (the
/// rounded mean of a constant need not equal the constant).
pub(crate) fn centred(x: &[f64]) -> Vec<f64> {
    if x.iter().all(|&v| v == x[0]) {
        return vec![0.0; x.len()];
    }
    let m = x.iter().sum::<f64>() / x.len() as f64;
    x.iter().map(|v| v - m).collect()
}
