//! FTA ground-borne vibration velocity level Lv (VdB) and the one-third-octave velocity
//! spectrum for the detailed-analysis criteria (FTA-VA-90-1003-06 ch. 8; FTA Report 0123
//! §6.2; reference sheet §6).
//!
//! # Method
//!
//! 1. Acceleration → velocity by **frequency-domain integration**: mean removed,
//!    zero-padded to the next power of two ≥ 2N (no wrap-around), each bin multiplied by
//!    `H(f) = G(f)/(j2πf)` with `G(f) = 1/√(1 + (f_c/f)^8)` — the magnitude of a 4th-order
//!    Butterworth high-pass at the corner `f_c` (default 1 Hz), applied with **zero phase**
//!    — and `H(0) = 0`. Why: the integration is exact at every bin (no trapezoid gain
//!    error), there is no drift (DC and the sub-corner band are removed, which is what a
//!    velocity transducer's own high-pass does), and the smooth roll-off avoids the
//!    ringing of a brick-wall cut. At 4 Hz, two octaves above the 1 Hz corner, the gain is
//!    −0.0001 dB; at 2 Hz −0.017 dB.
//! 2. `v_rms(t)`: 1-s running RMS with linear integration ([`super::stats::running_rms`]).
//! 3. `Lv = 20·log10(max v_rms / v_ref)`, `v_ref = 1 µin/s = 2.54e-8 m/s`.
//! 4. Spectrum: one-third-octave band RMS velocities of the whole record (machinery of
//!    [`super::bands`], shared with [`super::gb10070`]), in VdB.

use rustfft::num_complex::Complex64;

use super::bands::{band_mean_squares, level_db, third_octave_bands, ThirdOctaveBand};
use super::spectrum::{apply_frequency_response, Extension};
use super::stats::max_running_rms;
use super::{centred, check_dt, check_positive, check_signal, invalid, Result};

/// Velocity reference of VdB: 1 µin/s = 2.54e-8 m/s.
pub const REFERENCE_VELOCITY_M_PER_S: f64 = 2.54e-8;

/// Lv of a velocity RMS in m/s: `20·log10(v/2.54e-8)`, VdB, floored at −100.
#[must_use]
pub fn velocity_level_vdb(v_rms_m_per_s: f64) -> f64 {
    level_db(v_rms_m_per_s, REFERENCE_VELOCITY_M_PER_S)
}

/// VdB → µin/s: `10^(L/20)`.
#[must_use]
pub fn vdb_to_micro_inch_per_s(level_vdb: f64) -> f64 {
    10f64.powf(level_vdb / 20.0)
}

/// µin/s → VdB: `20·log10(v)`, floored at −100.
#[must_use]
pub fn micro_inch_per_s_to_vdb(v_micro_inch_per_s: f64) -> f64 {
    level_db(v_micro_inch_per_s, 1.0)
}

/// VdB → m/s.
#[must_use]
pub fn vdb_to_m_per_s(level_vdb: f64) -> f64 {
    vdb_to_micro_inch_per_s(level_vdb) * REFERENCE_VELOCITY_M_PER_S
}

/// Settings of an FTA evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FtaConfig {
    /// High-pass corner of the integration, Hz, `0 < f_c`. Default 1 Hz (the lowest
    /// one-third-octave band evaluated is 1 Hz; FTA criteria start at 1–4 Hz).
    pub highpass_corner_hz: f64,
    /// Running-RMS integration time, s. Default 1 s (FTA).
    pub running_rms_window_s: f64,
    /// Lowest band number of the spectrum (centre `10^(n/10)` Hz). Default 0 (1 Hz).
    pub lowest_band: i32,
    /// Highest band number. Default 19 (nominal 80 Hz).
    pub highest_band: i32,
}

impl Default for FtaConfig {
    fn default() -> Self {
        Self {
            highpass_corner_hz: 1.0,
            running_rms_window_s: 1.0,
            lowest_band: 0,
            highest_band: 19,
        }
    }
}

impl FtaConfig {
    /// Checks the fields; the error names the field and its range.
    ///
    /// # Errors
    /// [`super::SignalError::InvalidParameter`].
    pub fn validate(&self) -> Result<()> {
        check_positive("highpass_corner_hz", self.highpass_corner_hz)?;
        check_positive("running_rms_window_s", self.running_rms_window_s)?;
        if self.lowest_band > self.highest_band {
            return Err(invalid(
                "lowest_band",
                f64::from(self.lowest_band),
                format!("≤ highest_band = {}", self.highest_band),
            ));
        }
        Ok(())
    }
}

/// One band of the velocity spectrum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandVelocityLevel {
    /// The band.
    pub band: ThirdOctaveBand,
    /// Band RMS velocity, m/s.
    pub v_rms_m_per_s: f64,
    /// Band level, VdB re 1 µin/s.
    pub level_vdb: f64,
}

/// FTA evaluation of one record.
#[derive(Debug, Clone, PartialEq)]
pub struct FtaLevel {
    /// Maximum of the running RMS velocity, m/s.
    pub v_rms_max_m_per_s: f64,
    /// `Lv` = level of `v_rms_max`, VdB re 1 µin/s.
    pub lv_max_vdb: f64,
    /// One-third-octave velocity spectrum of the record.
    pub spectrum: Vec<BandVelocityLevel>,
}

/// Velocity from acceleration (step 1 of the module docs), m/s.
///
/// # Errors
/// Empty/non-finite input, invalid `dt_s`, non-positive corner.
pub fn acceleration_to_velocity(
    a_m_per_s2: &[f64],
    dt_s: f64,
    highpass_corner_hz: f64,
) -> Result<Vec<f64>> {
    check_dt(dt_s)?;
    check_signal(a_m_per_s2, 1)?;
    check_positive("highpass_corner_hz", highpass_corner_hz)?;
    let centred = centred(a_m_per_s2);
    Ok(apply_frequency_response(
        &centred,
        dt_s,
        Extension::ZeroPadded,
        |f| {
            if f <= 0.0 {
                return Complex64::new(0.0, 0.0);
            }
            let g = 1.0 / (1.0 + (highpass_corner_hz / f).powi(8)).sqrt();
            // 1/(jω) = −j/ω
            Complex64::new(0.0, -g / (2.0 * std::f64::consts::PI * f))
        },
    ))
}

/// FTA vibration velocity level of an acceleration record in m/s² (module docs).
///
/// # Errors
/// Invalid config, input or `dt_s`; a record shorter than the running-RMS window; a sample
/// rate too low for the highest band.
pub fn fta_level(a_m_per_s2: &[f64], dt_s: f64, config: &FtaConfig) -> Result<FtaLevel> {
    config.validate()?;
    let v = acceleration_to_velocity(a_m_per_s2, dt_s, config.highpass_corner_hz)?;
    let v_max = max_running_rms(&v, dt_s, config.running_rms_window_s)?;
    let bands = third_octave_bands(config.lowest_band, config.highest_band);
    let ms = band_mean_squares(&v, dt_s, &bands)?;
    Ok(FtaLevel {
        v_rms_max_m_per_s: v_max,
        lv_max_vdb: velocity_level_vdb(v_max),
        spectrum: bands
            .into_iter()
            .zip(ms)
            .map(|(band, ms_i)| BandVelocityLevel {
                band,
                v_rms_m_per_s: ms_i.sqrt(),
                level_vdb: velocity_level_vdb(ms_i.sqrt()),
            })
            .collect(),
    })
}
