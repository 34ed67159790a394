//! Time-domain statistics: RMS, peak, running RMS, vibration dose value.
//!
//! Definitions follow ISO 2631-1:1997 §6 (Eq. 1 RMS, Eq. 2 running RMS with linear
//! integration, Eq. 3 MTVV, Eq. 4 VDV), applied to whatever signal is passed in.

use super::{check_dt, check_signal, invalid, Result};

/// Root mean square `[(1/N)·Σ x_n²]^½` (no mean removal). A zero signal gives 0.
///
/// # Errors
/// Empty or non-finite input.
pub fn rms(x: &[f64]) -> Result<f64> {
    check_signal(x, 1)?;
    Ok((x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt())
}

/// Largest `|x_n|` and its index (the first one if several are equal).
///
/// # Errors
/// Empty or non-finite input.
pub fn peak_abs(x: &[f64]) -> Result<(usize, f64)> {
    check_signal(x, 1)?;
    let mut best = (0usize, x[0].abs());
    for (i, v) in x.iter().enumerate().skip(1) {
        if v.abs() > best.1 {
            best = (i, v.abs());
        }
    }
    Ok(best)
}

/// Running RMS with linear (rectangular) integration over `window_s`
/// (ISO 2631-1:1997 Eq. 2): `r_j = [(1/n_w)·Σ_{i=j}^{j+n_w−1} x_i²]^½`, with
/// `n_w = round(window_s/dt_s)` samples. Output `j` belongs to the window ending at sample
/// `j + n_w − 1`; there are `N − n_w + 1` values (complete windows only).
///
/// # Errors
/// Invalid `dt_s` or `window_s`; `window_s < dt_s`; a record shorter than the window
/// ([`super::SignalError::TooShort`]); empty or non-finite input.
pub fn running_rms(x: &[f64], dt_s: f64, window_s: f64) -> Result<Vec<f64>> {
    check_dt(dt_s)?;
    let n_w = window_samples(dt_s, window_s)?;
    check_signal(x, n_w)?;
    // Prefix sums of squares; a window is a difference of two of them. Rounding can make
    // a tiny difference negative, hence the clamp.
    let mut prefix = Vec::with_capacity(x.len() + 1);
    prefix.push(0.0);
    let mut acc = 0.0;
    for v in x {
        acc += v * v;
        prefix.push(acc);
    }
    Ok((0..=x.len() - n_w)
        .map(|j| ((prefix[j + n_w] - prefix[j]).max(0.0) / n_w as f64).sqrt())
        .collect())
}

/// Maximum of [`running_rms`] (ISO 2631-1:1997 Eq. 3, MTVV when `x` is weighted
/// acceleration and `window_s = 1`).
///
/// # Errors
/// As [`running_rms`].
pub fn max_running_rms(x: &[f64], dt_s: f64, window_s: f64) -> Result<f64> {
    let r = running_rms(x, dt_s, window_s)?;
    Ok(r.into_iter().fold(0.0, f64::max))
}

/// Vibration dose value `[Σ x_n⁴·dt]^¼` (ISO 2631-1:1997 Eq. 4, rectangle rule), in
/// (unit of x)·s^¼ — m/s^1.75 for acceleration in m/s².
///
/// # Errors
/// Invalid `dt_s`; empty or non-finite input.
pub fn vdv(x: &[f64], dt_s: f64) -> Result<f64> {
    check_dt(dt_s)?;
    check_signal(x, 1)?;
    Ok((x.iter().map(|v| (v * v) * (v * v)).sum::<f64>() * dt_s).powf(0.25))
}

/// Crest factor `max|x| / rms(x)`; `None` for an all-zero signal (0/0).
///
/// # Errors
/// Empty or non-finite input.
pub fn crest_factor(x: &[f64]) -> Result<Option<f64>> {
    let r = rms(x)?;
    let (_, p) = peak_abs(x)?;
    Ok(if r > 0.0 { Some(p / r) } else { None })
}

/// Number of samples of a window of `window_s` seconds.
pub(crate) fn window_samples(dt_s: f64, window_s: f64) -> Result<usize> {
    if !(window_s.is_finite() && window_s >= dt_s) {
        return Err(invalid(
            "window_s",
            window_s,
            format!("a finite duration ≥ dt_s = {dt_s}"),
        ));
    }
    // `as` saturates, so an absurdly long window becomes a `TooShort` error later.
    Ok((window_s / dt_s).round() as usize)
}
