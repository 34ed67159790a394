//! ISO 2631-1:1997 frequency weightings Wk and Wd and the evaluation quantities
//! (a_w, MTVV, VDV, crest factor, level).
//!
//! # Weighting definition (ISO 2631-1:1997 Annex A; ISO 8041; reference sheet §4)
//!
//! `H(s) = K·Hh·Hl·Ht·Hs`, `s = j2πf`, `ωi = 2πfi`:
//! * band-limit high-pass `Hh = 1/(1 + √2·ω1/s + (ω1/s)²)`,
//! * band-limit low-pass `Hl = 1/(1 + √2·s/ω2 + (s/ω2)²)`,
//! * acceleration–velocity transition `Ht = (1 + s/ω3)/(1 + s/(Q4ω4) + (s/ω4)²)`,
//! * upward step `Hs = (ω5/ω6)²·(1 + s/(Q5ω5) + (s/ω5)²)/(1 + s/(Q6ω6) + (s/ω6)²)`
//!   (Wd: `Hs = 1`).
//!
//! [`Weighting::magnitude`] evaluates `|H|` of the analog definition exactly.
//!
//! # Application to a time signal
//!
//! Two methods ([`FilterMethod`]):
//! * [`FilterMethod::FrequencyDomain`] (default): the record (mean removed) is zero-padded
//!   to the next power of two ≥ 2N and each FFT bin is multiplied by the **complex analog
//!   response** `H(j2πf)`. Magnitude and phase are those of the analog definition at
//!   every bin, with no frequency warping and no minimum sample rate (content above
//!   Nyquist is simply absent from the record). The padding means the filter starts from
//!   rest like an instrument; the implied impulse response wraps with period 2N·dt, which
//!   is negligible once the record is longer than a few seconds (Hh decays with a 0.56 s
//!   time constant).
//! * [`FilterMethod::Bilinear`]: causal IIR cascade of the four sections, each mapped by the
//!   **bilinear transform prewarped** at its own characteristic frequency (Hh at f1, Hl at
//!   f2, Ht at f4, Hs at √(f5·f6)); see [`super::filter`]. For streaming use
//!   ([`Weighting::digital_filter`]). Measured |H| error against the analog definition, over
//!   the base-10 band centres 0.4–80 Hz: worst at 80 Hz, −5.6 % at 500 Hz, −1.4 % at
//!   1 kHz, −0.34 % at 2 kHz (warping of the Ht/Hs asymptotes). Minimum sample rate
//!   [`MIN_SAMPLE_RATE_HZ`] = 800 Hz (≈ −2.2 % at 80 Hz).

use rustfft::num_complex::Complex64;

use super::bands::level_db;
use super::filter::{Biquad, SosFilter};
use super::spectrum::{apply_frequency_response, Extension};
use super::stats::{crest_factor, max_running_rms, peak_abs, rms, vdv};
use super::{centred, check_dt, check_signal, Result, SignalError};

/// Reference acceleration of the dB level, m/s² (ISO 1683; reference sheet §4).
pub const REFERENCE_ACCELERATION_M_PER_S2: f64 = 1e-6;

/// Minimum sample rate of [`FilterMethod::Bilinear`], Hz (|H| within ≈2.2 % of the analog
/// definition up to 80 Hz; module docs).
pub const MIN_SAMPLE_RATE_HZ: f64 = 800.0;

/// How the weighting is applied to a time signal (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FilterMethod {
    /// FFT multiplication by the exact analog response (default).
    #[default]
    FrequencyDomain,
    /// Causal bilinear-transform IIR cascade.
    Bilinear,
}

/// Integration time of the running RMS for MTVV, s (ISO 2631-1:1997 §6.3.1).
pub const MTVV_WINDOW_S: f64 = 1.0;

/// The weightings implemented.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Weighting {
    /// Vertical (z) whole-body, seated/standing/recumbent.
    Wk,
    /// Horizontal (x, y) whole-body.
    Wd,
}

/// Parameters of one weighting (ISO 2631-1:1997 Table A.2; reference sheet §4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightingParameters {
    /// High-pass band limit f1, Hz.
    pub f1_hz: f64,
    /// Low-pass band limit f2, Hz.
    pub f2_hz: f64,
    /// Transition zero f3, Hz.
    pub f3_hz: f64,
    /// Transition pole f4, Hz.
    pub f4_hz: f64,
    /// Transition Q4.
    pub q4: f64,
    /// Upward step `(f5, Q5, f6, Q6)`; `None` when `Hs = 1`.
    pub step: Option<(f64, f64, f64, f64)>,
    /// Gain K.
    pub k: f64,
}

impl Weighting {
    /// Parameters (reference sheet §4 table).
    #[must_use]
    pub fn parameters(self) -> WeightingParameters {
        match self {
            Weighting::Wk => WeightingParameters {
                f1_hz: 0.4,
                f2_hz: 100.0,
                f3_hz: 12.5,
                f4_hz: 12.5,
                q4: 0.63,
                step: Some((2.37, 0.91, 3.35, 0.91)),
                k: 1.0,
            },
            Weighting::Wd => WeightingParameters {
                f1_hz: 0.4,
                f2_hz: 100.0,
                f3_hz: 2.0,
                f4_hz: 2.0,
                q4: 0.63,
                step: None,
                k: 1.0,
            },
        }
    }

    /// The four analog sections as `(numerator, denominator, prewarp_hz)`, coefficients in
    /// ascending powers of `s` (rad/s).
    fn analog_sections(self) -> Vec<([f64; 3], [f64; 3], f64)> {
        let p = self.parameters();
        let w = |f: f64| 2.0 * std::f64::consts::PI * f;
        let (w1, w2, w3, w4) = (w(p.f1_hz), w(p.f2_hz), w(p.f3_hz), w(p.f4_hz));
        let sqrt2 = std::f64::consts::SQRT_2;
        let mut out = vec![
            // Hh = s²/(s² + √2ω1 s + ω1²)
            ([0.0, 0.0, 1.0], [w1 * w1, sqrt2 * w1, 1.0], p.f1_hz),
            // Hl = 1/(1 + √2 s/ω2 + s²/ω2²), K folded in here
            ([p.k, 0.0, 0.0], [1.0, sqrt2 / w2, 1.0 / (w2 * w2)], p.f2_hz),
            // Ht
            (
                [1.0, 1.0 / w3, 0.0],
                [1.0, 1.0 / (p.q4 * w4), 1.0 / (w4 * w4)],
                p.f4_hz,
            ),
        ];
        if let Some((f5, q5, f6, q6)) = p.step {
            let (w5, w6) = (w(f5), w(f6));
            let g = (w5 / w6) * (w5 / w6);
            out.push((
                [g, g / (q5 * w5), g / (w5 * w5)],
                [1.0, 1.0 / (q6 * w6), 1.0 / (w6 * w6)],
                (f5 * f6).sqrt(),
            ));
        }
        out
    }

    /// `|H(j2πf)|` of the analog definition at `f_hz > 0` (0 at f = 0).
    #[must_use]
    pub fn magnitude(self, f_hz: f64) -> f64 {
        self.response(f_hz).norm()
    }

    /// Complex analog response `H(j2πf)`:
    /// each section is `(n0 − n2ω² + j·n1ω)/(d0 − d2ω² + j·d1ω)`.
    fn response(self, f_hz: f64) -> Complex64 {
        sections_response(&self.analog_sections(), f_hz)
    }

    /// The digital cascade at `fs_hz` (module docs give the method).
    ///
    /// # Errors
    /// [`SignalError::SampleRateTooLow`] below [`MIN_SAMPLE_RATE_HZ`].
    pub fn digital_filter(self, fs_hz: f64) -> Result<SosFilter> {
        if fs_hz.is_nan() || fs_hz < MIN_SAMPLE_RATE_HZ {
            return Err(SignalError::SampleRateTooLow {
                fs_hz,
                min_hz: MIN_SAMPLE_RATE_HZ,
                reason: "the ISO 2631 weighting filter (bilinear transform, band limit at 100 Hz)",
            });
        }
        let sections = self
            .analog_sections()
            .into_iter()
            .map(|(n, d, fp)| Biquad::from_analog(n, d, fp, fs_hz))
            .collect::<Result<Vec<_>>>()?;
        SosFilter::new(sections, fs_hz, self.parameters().f1_hz)
    }
}

/// `H(j2πf)` of a cascade of analog sections (as [`Weighting::analog_sections`] lists them):
/// each section is `(n0 − n2ω² + j·n1ω)/(d0 − d2ω² + j·d1ω)`.
fn sections_response(sections: &[([f64; 3], [f64; 3], f64)], f_hz: f64) -> Complex64 {
    let w = 2.0 * std::f64::consts::PI * f_hz;
    sections
        .iter()
        .map(|(n, d, _)| {
            Complex64::new(n[0] - n[2] * w * w, n[1] * w)
                / Complex64::new(d[0] - d[2] * w * w, d[1] * w)
        })
        .product()
}

/// Frequency-weighted acceleration `a_w(t)` in m/s², mean removed first (module docs give
/// both methods).
///
/// # Errors
/// Empty/non-finite input, invalid `dt_s`; for [`FilterMethod::Bilinear`] a sample rate
/// below [`MIN_SAMPLE_RATE_HZ`].
pub fn weighted_acceleration(
    a_m_per_s2: &[f64],
    dt_s: f64,
    weighting: Weighting,
    method: FilterMethod,
) -> Result<Vec<f64>> {
    let fs = check_dt(dt_s)?;
    check_signal(a_m_per_s2, 1)?;
    let centred = centred(a_m_per_s2);
    match method {
        FilterMethod::FrequencyDomain => {
            // The sections once, not once per bin (the same values, so the same bits).
            let sections = weighting.analog_sections();
            Ok(apply_frequency_response(
                &centred,
                dt_s,
                Extension::ZeroPadded,
                |f| {
                    if f > 0.0 {
                        sections_response(&sections, f)
                    } else {
                        Complex64::new(0.0, 0.0)
                    }
                },
            ))
        }
        FilterMethod::Bilinear => Ok(weighting.digital_filter(fs)?.filter(&centred)),
    }
}

/// ISO 2631-1 evaluation of one weighted record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IsoEvaluation {
    /// Weighted RMS acceleration a_w over the whole record (ISO Eq. 1), m/s².
    pub a_w_m_per_s2: f64,
    /// Maximum transient vibration value: max of the 1-s running RMS (ISO Eq. 2–3), m/s².
    pub mtvv_m_per_s2: f64,
    /// Vibration dose value (ISO Eq. 4), m/s^1.75.
    pub vdv_m_per_s1_75: f64,
    /// Peak of |a_w(t)|, m/s².
    pub peak_m_per_s2: f64,
    /// `peak / a_w`; `None` for a zero signal.
    pub crest_factor: Option<f64>,
    /// `20·log10(a_w / 1e-6 m/s²)`, dB, floored at [`super::bands::LEVEL_FLOOR_DB`].
    pub level_db: f64,
}

/// Weights the record and evaluates a_w, MTVV, VDV, peak, crest factor and level. ISO
/// recommends MTVV/VDV in addition to a_w when the crest factor exceeds 9.
///
/// # Errors
/// As [`weighted_acceleration`]; [`SignalError::TooShort`] for a record shorter than 1 s
/// (MTVV window).
pub fn evaluate(
    a_m_per_s2: &[f64],
    dt_s: f64,
    weighting: Weighting,
    method: FilterMethod,
) -> Result<IsoEvaluation> {
    let aw = weighted_acceleration(a_m_per_s2, dt_s, weighting, method)?;
    let a_w = rms(&aw)?;
    Ok(IsoEvaluation {
        a_w_m_per_s2: a_w,
        mtvv_m_per_s2: max_running_rms(&aw, dt_s, MTVV_WINDOW_S)?,
        vdv_m_per_s1_75: vdv(&aw, dt_s)?,
        peak_m_per_s2: peak_abs(&aw)?.1,
        crest_factor: crest_factor(&aw)?,
        level_db: level_db(a_w, REFERENCE_ACCELERATION_M_PER_S2),
    })
}
