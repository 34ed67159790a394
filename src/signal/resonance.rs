//! Resonance bookkeeping for a train crossing a simply supported span: driving and
//! dominant frequencies, speed parameter, resonance and cancellation speeds, the axle
//! geometry factor, and matching of observed response peaks to predicted resonances.
//!
//! Sources: seed paper §5 (`f_dr = n·v/(2L)`, `f_do = n·v/L_c`, Eq. 13 `S_k = kπv/(ω_k L)`,
//! Eq. 14 `S_1 = L_c/(2nL)`); Frýba 1996 and Yang, Yau & Hsu 1997 (Eng. Struct. 19:936) for
//! `v_res,n = f·d/n`; benchmarks §1.1 for first-type cancellation `2·f1·L/(2i − 1)`.

use super::{check_finite, check_positive, invalid, Result, SignalError};

/// Driving frequencies `n·v/(2L)`, n = 1..=n_max, Hz (seed §5: a single load crossing a span
/// of length L in time L/v).
///
/// # Errors
/// Non-positive speed or span.
pub fn driving_frequencies_hz(speed_m_per_s: f64, span_m: f64, n_max: u32) -> Result<Vec<f64>> {
    check_positive("speed_m_per_s", speed_m_per_s)?;
    check_positive("span_m", span_m)?;
    Ok((1..=n_max)
        .map(|n| f64::from(n) * speed_m_per_s / (2.0 * span_m))
        .collect())
}

/// Dominant frequencies `n·v/L_c`, n = 1..=n_max, Hz (seed §5: loads repeating every
/// characteristic length `L_c`, e.g. the coach length).
///
/// # Errors
/// Non-positive speed or length.
pub fn dominant_frequencies_hz(
    speed_m_per_s: f64,
    characteristic_length_m: f64,
    n_max: u32,
) -> Result<Vec<f64>> {
    check_positive("speed_m_per_s", speed_m_per_s)?;
    check_positive("characteristic_length_m", characteristic_length_m)?;
    Ok((1..=n_max)
        .map(|n| f64::from(n) * speed_m_per_s / characteristic_length_m)
        .collect())
}

/// Speed parameter of mode k, seed Eq. 13: `S_k = kπv/(ω_k L) = k·v/(2·f_k·L)`
/// (`ω_k = 2π f_k`). For k = 1 this is `S1 = v/(2·f1·L)`, the α of Frýba.
///
/// # Errors
/// Non-positive speed, frequency or span; k = 0.
pub fn speed_parameter(
    speed_m_per_s: f64,
    mode_frequency_hz: f64,
    span_m: f64,
    k: u32,
) -> Result<f64> {
    check_positive("speed_m_per_s", speed_m_per_s)?;
    check_positive("mode_frequency_hz", mode_frequency_hz)?;
    check_positive("span_m", span_m)?;
    if k == 0 {
        return Err(invalid("k", 0.0, "a mode number ≥ 1"));
    }
    Ok(f64::from(k) * speed_m_per_s / (2.0 * mode_frequency_hz * span_m))
}

/// Resonant speed parameter, seed Eq. 14: `S1 = L_c/(2nL)` (Yang et al. 1997): the value of
/// `S1` at which the n-th harmonic of the load repetition `n·v/L_c` equals `f1`.
///
/// # Errors
/// Non-positive lengths; n = 0.
pub fn resonant_speed_parameter(characteristic_length_m: f64, span_m: f64, n: u32) -> Result<f64> {
    check_positive("characteristic_length_m", characteristic_length_m)?;
    check_positive("span_m", span_m)?;
    if n == 0 {
        return Err(invalid("n", 0.0, "a harmonic number ≥ 1"));
    }
    Ok(characteristic_length_m / (2.0 * f64::from(n) * span_m))
}

/// A predicted resonance speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResonanceSpeed {
    /// Index of the bridge mode in the input slice (0 = first given frequency).
    pub mode_index: usize,
    /// Natural frequency of that mode, Hz.
    pub mode_frequency_hz: f64,
    /// Harmonic number n of the load repetition.
    pub harmonic: u32,
    /// `v_n = f·L_c/n`, m/s.
    pub speed_m_per_s: f64,
}

/// Resonance speeds `v = f_j·L_c/n` (Frýba 1996; Yang et al. 1997) for every given natural
/// frequency `f_j` and n = 1..=n_max, optionally restricted to `[v_min, v_max]`
/// (inclusive). Sorted by speed, ties by mode then harmonic.
///
/// # Errors
/// A non-positive or non-finite frequency (the error names its index), non-positive `L_c`,
/// or an invalid speed range.
pub fn resonance_speeds(
    natural_frequencies_hz: &[f64],
    characteristic_length_m: f64,
    n_max: u32,
    speed_range_m_per_s: Option<(f64, f64)>,
) -> Result<Vec<ResonanceSpeed>> {
    check_positive("characteristic_length_m", characteristic_length_m)?;
    for (i, &f) in natural_frequencies_hz.iter().enumerate() {
        check_positive(&format!("natural_frequencies_hz[{i}]"), f)?;
    }
    let (lo, hi) = check_range(speed_range_m_per_s)?;
    let mut out: Vec<ResonanceSpeed> = natural_frequencies_hz
        .iter()
        .enumerate()
        .flat_map(|(mode_index, &f)| {
            (1..=n_max).map(move |n| ResonanceSpeed {
                mode_index,
                mode_frequency_hz: f,
                harmonic: n,
                speed_m_per_s: f * characteristic_length_m / f64::from(n),
            })
        })
        .filter(|r| r.speed_m_per_s >= lo && r.speed_m_per_s <= hi)
        .collect();
    out.sort_by(|a, b| {
        a.speed_m_per_s
            .total_cmp(&b.speed_m_per_s)
            .then(a.mode_index.cmp(&b.mode_index))
            .then(a.harmonic.cmp(&b.harmonic))
    });
    Ok(out)
}

/// First-type cancellation speeds `v_i = 2·f1·L/(2i − 1)`, i = 2..=i_max, m/s (benchmarks
/// §1.1; Yang, Yau & Hsu 1997; Xia et al. 2014): the free vibration left by one load
/// leaving the span vanishes, `cos(π·f1·L/v) = 0`. i = 1 (v = 2·f1·L, S1 = 1) is excluded:
/// there the single-load response is resonant, not cancelled. Descending speeds.
///
/// # Errors
/// Non-positive frequency or span.
pub fn cancellation_speeds_m_per_s(f1_hz: f64, span_m: f64, i_max: u32) -> Result<Vec<f64>> {
    check_positive("f1_hz", f1_hz)?;
    check_positive("span_m", span_m)?;
    Ok((2..=i_max)
        .map(|i| 2.0 * f1_hz * span_m / f64::from(2 * i - 1))
        .collect())
}

/// Axle-geometry factor of harmonic n for a train of identical coaches of length `L_c`,
/// each with two bogies at centre distance `d_b` and two axles per bogie at spacing `d_a`:
/// `|cos(π·n·d_a/L_c)·cos(π·n·d_b/L_c)|`.
///
/// Derivation: the coach's four axle loads sit at `±d_b/2 ± d_a/2` about its centre; the
/// n-th Fourier component of the load pattern repeating every `L_c` (wavenumber
/// `κ = 2πn/L_c`) is `P·Σ_axles e^{iκx_j} = 4P·cos(κd_b/2)·cos(κd_a/2)`. Dividing by the
/// in-phase value 4P gives the factor: 1 = no suppression, 0 = the coach geometry cancels
/// harmonic n completely, so resonance `v = f·L_c/n` is not excited by that harmonic.
///
/// # Errors
/// Non-positive `L_c`; negative or non-finite distances; n = 0.
pub fn axle_cancellation_factor(
    n: u32,
    characteristic_length_m: f64,
    bogie_centres_m: f64,
    axle_base_m: f64,
) -> Result<f64> {
    check_positive("characteristic_length_m", characteristic_length_m)?;
    for (name, v) in [
        ("bogie_centres_m", bogie_centres_m),
        ("axle_base_m", axle_base_m),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(invalid(name, v, "a finite distance ≥ 0 m"));
        }
    }
    if n == 0 {
        return Err(invalid("n", 0.0, "a harmonic number ≥ 1"));
    }
    let k = std::f64::consts::PI * f64::from(n) / characteristic_length_m;
    Ok(((k * axle_base_m).cos() * (k * bogie_centres_m).cos()).abs())
}

/// A local maximum of a response-versus-speed curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// Index into the input (middle of a flat top, lower middle for an even plateau).
    pub index: usize,
    /// Speed at the peak, m/s.
    pub speed_m_per_s: f64,
    /// Response value at the peak (caller's unit).
    pub value: f64,
    /// Topographic prominence (caller's unit).
    pub prominence: f64,
}

/// Local maxima with prominence ≥ `min_prominence`, in speed order.
///
/// A peak is an interior sample (or flat run) higher than the samples on both sides; the
/// end points are never peaks. Prominence (as in scipy `peak_prominences`): from the peak,
/// walk left until a strictly higher value or the start and take the minimum on the way;
/// the same to the right; prominence = value − max(left minimum, right minimum).
///
/// # Errors
/// Length mismatch, non-finite values, speeds not strictly increasing, negative or
/// non-finite `min_prominence`.
pub fn find_peaks(
    speeds_m_per_s: &[f64],
    values: &[f64],
    min_prominence: f64,
) -> Result<Vec<Peak>> {
    if speeds_m_per_s.len() != values.len() {
        return Err(SignalError::LengthMismatch {
            left_name: "speeds_m_per_s",
            left: speeds_m_per_s.len(),
            right_name: "values",
            right: values.len(),
        });
    }
    check_finite(speeds_m_per_s)?;
    check_finite(values)?;
    if let Some(i) = (1..speeds_m_per_s.len()).find(|&i| speeds_m_per_s[i] <= speeds_m_per_s[i - 1])
    {
        return Err(SignalError::NotIncreasing {
            name: "speeds_m_per_s",
            index: i,
        });
    }
    if !(min_prominence.is_finite() && min_prominence >= 0.0) {
        return Err(invalid(
            "min_prominence",
            min_prominence,
            "a finite value ≥ 0",
        ));
    }
    let y = values;
    let n = y.len();
    let mut peaks = Vec::new();
    let mut i = 1;
    while i + 1 < n {
        if y[i] > y[i - 1] {
            // Extend over a plateau.
            let mut j = i;
            while j + 1 < n && y[j + 1] == y[i] {
                j += 1;
            }
            if j + 1 < n && y[j + 1] < y[i] {
                let index = (i + j) / 2;
                let prominence = prominence_at(y, i, j);
                if prominence >= min_prominence {
                    peaks.push(Peak {
                        index,
                        speed_m_per_s: speeds_m_per_s[index],
                        value: y[index],
                        prominence,
                    });
                }
            }
            i = j + 1;
        } else {
            i += 1;
        }
    }
    Ok(peaks)
}

/// Prominence of the plateau `y[first..=last]`.
fn prominence_at(y: &[f64], first: usize, last: usize) -> f64 {
    let h = y[first];
    let mut left_min = h;
    for &v in y[..first].iter().rev() {
        if v > h {
            break;
        }
        left_min = left_min.min(v);
    }
    let mut right_min = h;
    for &v in &y[last + 1..] {
        if v > h {
            break;
        }
        right_min = right_min.min(v);
    }
    h - left_min.max(right_min)
}

/// An observed peak and the predicted resonance nearest to it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeakMatch {
    /// The observed peak.
    pub peak: Peak,
    /// Nearest predicted resonance within the tolerance, if any.
    pub resonance: Option<ResonanceSpeed>,
    /// `peak speed − predicted speed`, m/s (0 when unmatched).
    pub speed_error_m_per_s: f64,
}

/// Matches each peak to the nearest predicted resonance with
/// `|v_peak − v_pred| ≤ tolerance_m_per_s` (ties: the first in `predicted` order). A
/// sensible tolerance is about one speed step of the sweep plus the expected frequency
/// shift from vehicle–bridge interaction.
///
/// # Errors
/// Negative or non-finite tolerance.
pub fn match_peaks(
    peaks: &[Peak],
    predicted: &[ResonanceSpeed],
    tolerance_m_per_s: f64,
) -> Result<Vec<PeakMatch>> {
    if !(tolerance_m_per_s.is_finite() && tolerance_m_per_s >= 0.0) {
        return Err(invalid(
            "tolerance_m_per_s",
            tolerance_m_per_s,
            "a finite speed ≥ 0 m/s",
        ));
    }
    Ok(peaks
        .iter()
        .map(|p| {
            let best = predicted
                .iter()
                .map(|r| (r, p.speed_m_per_s - r.speed_m_per_s))
                .filter(|(_, e)| e.abs() <= tolerance_m_per_s)
                .fold(None::<(&ResonanceSpeed, f64)>, |acc, cand| match acc {
                    Some(a) if a.1.abs() <= cand.1.abs() => Some(a),
                    _ => Some(cand),
                });
            PeakMatch {
                peak: *p,
                resonance: best.map(|(r, _)| *r),
                speed_error_m_per_s: best.map_or(0.0, |(_, e)| e),
            }
        })
        .collect())
}

fn check_range(range: Option<(f64, f64)>) -> Result<(f64, f64)> {
    match range {
        None => Ok((f64::NEG_INFINITY, f64::INFINITY)),
        Some((lo, hi)) => {
            if !(lo.is_finite() && lo >= 0.0) {
                return Err(invalid(
                    "speed_range_m_per_s.0",
                    lo,
                    "a finite speed ≥ 0 m/s",
                ));
            }
            if !(hi.is_finite() && hi >= lo) {
                return Err(invalid(
                    "speed_range_m_per_s.1",
                    hi,
                    format!("a finite speed ≥ the lower bound {lo} m/s"),
                ));
            }
            Ok((lo, hi))
        }
    }
}
