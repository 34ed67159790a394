//! Sperling ride index Wz (passenger comfort), as the seed paper computes it, plus the
//! original single-frequency form and the comfort scale of seed Table 2.
//!
//! # Filter method (seed Fig. 7, Eq. 11–12; reference sheet §7)
//!
//! 1. The mean is removed from the acceleration (m/s²).
//! 2. FFT of the whole record, **no padding** (the record is one period). This keeps the
//!    time-domain route of the seed paper identical, by Parseval, to the PSD form
//!    `Wz = [2·∫ B²·G_a df]^0.15` of the reference sheet (G_a one-sided in (cm/s²)²/Hz).
//! 3. Each bin is multiplied by `B(f)` (zero phase) for `0.5 ≤ f ≤ 30 Hz` and by 0 outside
//!    (brick-wall band limits per reference sheet §7).
//! 4. RMS `a_w` of the weighted acceleration in m/s², from the weighted spectrum by Parseval,
//!    `a_w² = Σ_k |B_k·X_k|² / N²` over all `N` bins: the same value as the RMS of the inverse
//!    FFT ([`weighted_acceleration`] returns that signal), without computing it. Several
//!    records of one run ([`sperling_wz_all`]) are transformed two at a time, one as the real
//!    and one as the imaginary part of one complex FFT, and separated by the symmetry of real
//!    signals' spectra, `X_k = (Z_k + conj Z_{N−k})/2`, `Y_k = (Z_k − conj Z_{N−k})/2j`.
//!    Both routes agree with the inverse-FFT route to round-off (about 1e-15 relative; a test
//!    holds them to 1e-12).
//! 5. `Wz = 4.42·a_w^0.3` (seed Eq. 12). 4.42 is the printed constant; the exact value of
//!    `(100·√2)^0.3` (m→cm and RMS→peak folded in) is 4.4170, 0.07 % lower.
//!
//! `Wz` of a zero signal is 0 (well defined).

use rustfft::num_complex::Complex64;

use super::spectrum::{apply_frequency_response, forward_fft_in_place, Extension};
use super::{centred, check_dt, check_signal, invalid, Result, SignalError};

/// Constant of seed Eq. 12, `Wz = 4.42·a_w^0.3` with `a_w` in m/s².
pub const SPERLING_CONSTANT: f64 = 4.42;
/// Lower band limit of the B-weighting, Hz (reference sheet §7).
pub const BAND_LOW_HZ: f64 = 0.5;
/// Upper band limit of the B-weighting, Hz (reference sheet §7).
pub const BAND_HIGH_HZ: f64 = 30.0;

/// Direction of the car-body acceleration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// Vertical: `B_z(f)` of seed Eq. 11.
    Vertical,
    /// Lateral: `B_y = 1.25·B_z` (reference sheet §7).
    Lateral,
}

/// Sperling comfort weighting `B(f)` (seed Eq. 11):
/// `B_z = 0.588·√{(1.911f² + (0.25f²)²) / [(1 − 0.277f²)² + (1.563f − 0.0368f³)²]}`,
/// `B_y = 1.25·B_z`. Not band-limited (the band limits are applied in [`sperling_wz`]).
#[must_use]
pub fn weighting(f_hz: f64, direction: Direction) -> f64 {
    let f2 = f_hz * f_hz;
    let num = 1.911 * f2 + (0.25 * f2) * (0.25 * f2);
    let d1 = 1.0 - 0.277 * f2;
    let d2 = 1.563 * f_hz - 0.0368 * f2 * f_hz;
    let bz = 0.588 * (num / (d1 * d1 + d2 * d2)).sqrt();
    match direction {
        Direction::Vertical => bz,
        Direction::Lateral => 1.25 * bz,
    }
}

/// Frequency correction `F(f)` of the original single-frequency form (reference sheet §7):
/// vertical `0.325f²` (0.5–5.9 Hz), `400/f²` (5.9–20 Hz), 1 (> 20 Hz); lateral `0.8f²`
/// (0.5–5.4 Hz), `650/f²` (5.4–26 Hz), 1 (> 26 Hz). Each breakpoint belongs to the upper
/// branch.
///
/// # Errors
/// `f_hz` not finite or below 0.5 Hz.
pub fn frequency_correction(f_hz: f64, direction: Direction) -> Result<f64> {
    if !(f_hz.is_finite() && f_hz >= BAND_LOW_HZ) {
        return Err(invalid("f_hz", f_hz, "a finite frequency ≥ 0.5 Hz"));
    }
    let f2 = f_hz * f_hz;
    Ok(match direction {
        Direction::Vertical if f_hz < 5.9 => 0.325 * f2,
        Direction::Vertical if f_hz < 20.0 => 400.0 / f2,
        Direction::Lateral if f_hz < 5.4 => 0.8 * f2,
        Direction::Lateral if f_hz < 26.0 => 650.0 / f2,
        _ => 1.0,
    })
}

/// Original single-frequency Sperling index `Wz = 0.896·(A³·F(f)/f)^(1/10)` with `A` the
/// **peak** acceleration in **cm/s²** (reference sheet §7; Sperling 1941).
///
/// # Errors
/// `peak_cm_per_s2` negative or non-finite; `f_hz` as in [`frequency_correction`].
pub fn wz_single_frequency(peak_cm_per_s2: f64, f_hz: f64, direction: Direction) -> Result<f64> {
    if !(peak_cm_per_s2.is_finite() && peak_cm_per_s2 >= 0.0) {
        return Err(invalid(
            "peak_cm_per_s2",
            peak_cm_per_s2,
            "a finite amplitude ≥ 0",
        ));
    }
    let f = frequency_correction(f_hz, direction)?;
    Ok(0.896 * (peak_cm_per_s2.powi(3) * f / f_hz).powf(0.1))
}

/// Result of [`sperling_wz`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SperlingIndex {
    /// Ride index Wz (dimensionless).
    pub wz: f64,
    /// B-weighted RMS acceleration, m/s².
    pub weighted_rms_m_per_s2: f64,
}

impl SperlingIndex {
    /// Comfort class of seed Table 2.
    #[must_use]
    pub fn comfort(&self) -> ComfortScale {
        ComfortScale::from_wz(self.wz)
    }
}

/// `B(f)` inside the band `0.5 ≤ f ≤ 30 Hz` and 0 outside (module docs, step 3).
fn band_weighting(f_hz: f64, direction: Direction) -> f64 {
    if (BAND_LOW_HZ..=BAND_HIGH_HZ).contains(&f_hz) {
        weighting(f_hz, direction)
    } else {
        0.0
    }
}

/// Wz from the B-weighted RMS acceleration in m/s² (step 5 of the module docs):
/// `4.42·a_w^0.3`.
#[must_use]
pub fn wz_from_weighted_rms(a_w_m_per_s2: f64) -> f64 {
    SPERLING_CONSTANT * a_w_m_per_s2.powf(0.3)
}

/// B-weighted acceleration (steps 1–4 of the module docs), m/s².
///
/// # Errors
/// Empty/non-finite input, invalid `dt_s`,
/// [`SignalError::SampleRateTooLow`] below 60 Hz (Nyquist must reach the 30 Hz band edge).
pub fn weighted_acceleration(
    a_m_per_s2: &[f64],
    dt_s: f64,
    direction: Direction,
) -> Result<Vec<f64>> {
    let fs = check_dt(dt_s)?;
    check_signal(a_m_per_s2, 1)?;
    if fs < 2.0 * BAND_HIGH_HZ {
        return Err(SignalError::SampleRateTooLow {
            fs_hz: fs,
            min_hz: 2.0 * BAND_HIGH_HZ,
            reason: "the Sperling band (0.5–30 Hz)",
        });
    }
    let centred = centred(a_m_per_s2);
    Ok(apply_frequency_response(
        &centred,
        dt_s,
        Extension::Periodic,
        |f| Complex64::new(band_weighting(f, direction), 0.0),
    ))
}

/// Sperling ride index of a car-body acceleration record (module docs give the method).
///
/// # Errors
/// As [`weighted_acceleration`].
pub fn sperling_wz(a_m_per_s2: &[f64], dt_s: f64, direction: Direction) -> Result<SperlingIndex> {
    let mut all = sperling_wz_all(&[a_m_per_s2], dt_s, direction)?;
    Ok(all.remove(0))
}

/// Sperling ride indices of several car-body acceleration records sampled together (one run:
/// the same length and time step), in the order given; two records share one FFT (module
/// docs, step 4).
///
/// # Errors
/// As [`weighted_acceleration`] for each record; [`SignalError::Empty`] for no records,
/// [`SignalError::LengthMismatch`] if they differ in length.
pub fn sperling_wz_all(
    records: &[&[f64]],
    dt_s: f64,
    direction: Direction,
) -> Result<Vec<SperlingIndex>> {
    let fs = check_dt(dt_s)?;
    let Some(first) = records.first() else {
        return Err(SignalError::Empty);
    };
    let n = first.len();
    for r in records {
        check_signal(r, 1)?;
        if r.len() != n {
            return Err(SignalError::LengthMismatch {
                left_name: "the first record",
                left: n,
                right_name: "another record",
                right: r.len(),
            });
        }
    }
    if fs < 2.0 * BAND_HIGH_HZ {
        return Err(SignalError::SampleRateTooLow {
            fs_hz: fs,
            min_hz: 2.0 * BAND_HIGH_HZ,
            reason: "the Sperling band (0.5–30 Hz)",
        });
    }
    // B² per bin, bin k and its mirror N − k at the same |f|.
    let df = fs / n as f64;
    let b2: Vec<f64> = (0..n)
        .map(|k| {
            let b = band_weighting(k.min(n - k) as f64 * df, direction);
            b * b
        })
        .collect();
    let index = |sum_sq: f64| {
        let aw = (sum_sq / (n as f64 * n as f64)).sqrt();
        SperlingIndex {
            wz: wz_from_weighted_rms(aw),
            weighted_rms_m_per_s2: aw,
        }
    };
    let mut out = Vec::with_capacity(records.len());
    let mut buf = vec![Complex64::new(0.0, 0.0); n];
    for pair in records.chunks(2) {
        let re = centred(pair[0]);
        let im = pair.get(1).map(|r| centred(r));
        for (t, z) in buf.iter_mut().enumerate() {
            *z = Complex64::new(re[t], im.as_ref().map_or(0.0, |im| im[t]));
        }
        forward_fft_in_place(&mut buf);
        if im.is_none() {
            out.push(index(
                buf.iter().zip(&b2).map(|(z, b2)| b2 * z.norm_sqr()).sum(),
            ));
            continue;
        }
        // 2·X_k = Z_k + conj Z_{N−k}, 2j·Y_k = Z_k − conj Z_{N−k}.
        let (mut sx, mut sy) = (0.0, 0.0);
        for (k, b2) in b2.iter().enumerate() {
            let (z, m) = (buf[k], buf[(n - k) % n].conj());
            sx += b2 * (z + m).norm_sqr();
            sy += b2 * (z - m).norm_sqr();
        }
        out.push(index(0.25 * sx));
        out.push(index(0.25 * sy));
    }
    Ok(out)
}

/// Comfort scale of seed Table 2 (Sperling; Springer Urban Rail Transit 2015 Table 4).
///
/// The table lists the Wz value at which each perception starts; a class holds from its
/// value (inclusive) up to the next one (exclusive), e.g. `2.0 ≤ Wz < 2.5` is
/// [`ComfortScale::ClearlyNoticeable`]. Below 1 is [`ComfortScale::BelowJustNoticeable`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum ComfortScale {
    /// Wz < 1.
    BelowJustNoticeable,
    /// 1 ≤ Wz < 2.
    JustNoticeable,
    /// 2 ≤ Wz < 2.5.
    ClearlyNoticeable,
    /// 2.5 ≤ Wz < 3.
    MorePronouncedNotUnpleasant,
    /// 3 ≤ Wz < 3.25.
    StrongIrregularTolerable,
    /// 3.25 ≤ Wz < 3.5.
    VeryIrregular,
    /// 3.5 ≤ Wz < 4.
    ExtremelyIrregular,
    /// Wz ≥ 4.
    ExtremelyUnpleasant,
}

impl ComfortScale {
    /// All classes in increasing order.
    pub const ALL: [ComfortScale; 8] = [
        ComfortScale::BelowJustNoticeable,
        ComfortScale::JustNoticeable,
        ComfortScale::ClearlyNoticeable,
        ComfortScale::MorePronouncedNotUnpleasant,
        ComfortScale::StrongIrregularTolerable,
        ComfortScale::VeryIrregular,
        ComfortScale::ExtremelyIrregular,
        ComfortScale::ExtremelyUnpleasant,
    ];

    /// Class of a Wz value (NaN maps to [`ComfortScale::BelowJustNoticeable`]; callers get
    /// finite Wz from [`sperling_wz`]).
    #[must_use]
    pub fn from_wz(wz: f64) -> Self {
        Self::ALL
            .iter()
            .rev()
            .copied()
            .find(|c| wz >= c.lower_bound_wz())
            .unwrap_or(ComfortScale::BelowJustNoticeable)
    }

    /// Wz at which the class starts (seed Table 2); 0 for the class below the table.
    #[must_use]
    pub fn lower_bound_wz(self) -> f64 {
        match self {
            ComfortScale::BelowJustNoticeable => 0.0,
            ComfortScale::JustNoticeable => 1.0,
            ComfortScale::ClearlyNoticeable => 2.0,
            ComfortScale::MorePronouncedNotUnpleasant => 2.5,
            ComfortScale::StrongIrregularTolerable => 3.0,
            ComfortScale::VeryIrregular => 3.25,
            ComfortScale::ExtremelyIrregular => 3.5,
            ComfortScale::ExtremelyUnpleasant => 4.0,
        }
    }

    /// Perception text of seed Table 2.
    #[must_use]
    pub fn perception(self) -> &'static str {
        match self {
            ComfortScale::BelowJustNoticeable => "below just noticeable",
            ComfortScale::JustNoticeable => "just noticeable",
            ComfortScale::ClearlyNoticeable => "clearly noticeable",
            ComfortScale::MorePronouncedNotUnpleasant => "more pronounced but not unpleasant",
            ComfortScale::StrongIrregularTolerable => "strong, irregular, but still tolerable",
            ComfortScale::VeryIrregular => "very irregular",
            ComfortScale::ExtremelyIrregular => {
                "extremely irregular, unpleasant, annoying, prolonged exposure intolerable"
            }
            ComfortScale::ExtremelyUnpleasant => "extremely unpleasant, prolonged exposure harmful",
        }
    }
}
