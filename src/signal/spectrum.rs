//! One-sided amplitude spectrum and power spectral density of a real signal, and the
//! shared FFT machinery (frequency-domain filtering) used by the metrics.
//!
//! # Conventions (all functions here)
//!
//! * DFT: `X_k = Σ_{n=0}^{N−1} w_n·x_n·e^{−2πikn/N}` (rustfft forward, unnormalised), with
//!   `w_n` the window. No detrending or mean removal is done here; callers that need it do
//!   it first.
//! * Frequency axis: `f_k = k·fs/N_fft` for `k = 0 ..= ⌊N_fft/2⌋`, in Hz (cycles per unit of
//!   `dt_s`: use `dt_s = dx_m` for spatial signals and get cycles per metre).
//! * Windows: [`Window::Rectangular`] (default) or periodic [`Window::Hann`]
//!   `w_n = ½(1 − cos(2πn/N))`.
//! * One-sided: the bins `0 < k < N_fft/2` carry the energy of their negative-frequency twin
//!   (factor 2); the DC bin and, for even `N_fft`, the Nyquist bin are not doubled.

use std::cell::RefCell;
use std::sync::Arc;

use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftDirection, FftPlanner};

use super::{check_dt, check_signal, Result, SignalError};

/// Data window applied before the DFT.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Window {
    /// `w_n = 1`. Exact Parseval for the PSD; leaks for off-bin tones.
    #[default]
    Rectangular,
    /// Periodic (DFT-even) Hann window `w_n = ½(1 − cos(2πn/N))`.
    Hann,
}

impl Window {
    /// The `n` window coefficients.
    #[must_use]
    pub fn coefficients(self, n: usize) -> Vec<f64> {
        match self {
            Window::Rectangular => vec![1.0; n],
            Window::Hann => (0..n)
                .map(|i| 0.5 * (1.0 - (2.0 * std::f64::consts::PI * i as f64 / n as f64).cos()))
                .collect(),
        }
    }
}

/// One-sided amplitude spectrum: `amplitude[k]` is the peak amplitude of a sinusoid
/// at `frequency_hz[k]` (in the signal's unit).
#[derive(Debug, Clone, PartialEq)]
pub struct AmplitudeSpectrum {
    /// Bin frequencies `k·fs/N`, Hz.
    pub frequency_hz: Vec<f64>,
    /// Peak amplitude per bin, signal unit.
    pub amplitude: Vec<f64>,
}

/// One-sided power spectral density.
#[derive(Debug, Clone, PartialEq)]
pub struct Psd {
    /// Bin frequencies `k·df`, Hz.
    pub frequency_hz: Vec<f64>,
    /// Density per bin, (signal unit)²/Hz.
    pub density: Vec<f64>,
    /// Bin spacing `fs/N_fft`, Hz.
    pub df_hz: f64,
}

impl Psd {
    /// `Σ_k G_k·df`: the mean square of the (windowed, window-power-normalised) signal.
    #[must_use]
    pub fn total_power(&self) -> f64 {
        self.density.iter().sum::<f64>() * self.df_hz
    }

    /// `Σ G_k·df` over the bins with `f_lo_hz ≤ f_k < f_hi_hz` (half-open, so adjacent
    /// bands never count a bin twice).
    #[must_use]
    pub fn power_between(&self, f_lo_hz: f64, f_hi_hz: f64) -> f64 {
        self.frequency_hz
            .iter()
            .zip(&self.density)
            .filter(|(f, _)| **f >= f_lo_hz && **f < f_hi_hz)
            .map(|(_, g)| *g)
            .sum::<f64>()
            * self.df_hz
    }
}

/// One-sided amplitude spectrum of a real signal.
///
/// `A_k = c_k·|X_k| / Σw_n`, with `c_k = 2` for `0 < k < N/2` and 1 for DC and Nyquist
/// (coherent-gain normalisation): a sinusoid of amplitude `A` whose frequency is a bin
/// frequency gives exactly `A` at its bin with either window.
///
/// # Errors
/// Empty or non-finite input, invalid `dt_s`.
pub fn amplitude_spectrum(x: &[f64], dt_s: f64, window: Window) -> Result<AmplitudeSpectrum> {
    let fs = check_dt(dt_s)?;
    check_signal(x, 1)?;
    let n = x.len();
    let w = window.coefficients(n);
    let spectrum = forward_fft(x, &w, n);
    let sum_w: f64 = w.iter().sum();
    let half = n / 2;
    let amplitude = (0..=half)
        .map(|k| one_sided_factor(k, n) * spectrum[k].norm() / sum_w)
        .collect();
    Ok(AmplitudeSpectrum {
        frequency_hz: frequency_axis(half, fs / n as f64),
        amplitude,
    })
}

/// One-sided PSD (periodogram) of a real signal, no zero padding.
///
/// `G_k = c_k·|X_k|² / (fs·Σw_n²)`, `c_k` as in [`amplitude_spectrum`], so that
/// `Σ_k G_k·df = Σ w_n²x_n² / Σ w_n²`; for the rectangular window that is exactly the mean
/// square of `x` (Parseval).
///
/// # Errors
/// Empty or non-finite input, invalid `dt_s`.
pub fn psd(x: &[f64], dt_s: f64, window: Window) -> Result<Psd> {
    psd_zero_padded(x, dt_s, window, x.len())
}

/// One-sided PSD with the windowed signal zero-padded to `n_fft ≥ x.len()` samples.
///
/// The normalisation `G_k = c_k·|X_k|² / (fs·Σw_n²)` uses the window of the *unpadded*
/// signal, so `Σ G_k·df` is still the window-weighted mean square of `x`: padding only
/// interpolates the spectrum onto a finer grid `df = fs/n_fft`.
///
/// # Errors
/// Empty or non-finite input, invalid `dt_s`, `n_fft < x.len()`.
pub fn psd_zero_padded(x: &[f64], dt_s: f64, window: Window, n_fft: usize) -> Result<Psd> {
    let fs = check_dt(dt_s)?;
    check_signal(x, 1)?;
    if n_fft < x.len() {
        return Err(super::invalid(
            "n_fft",
            n_fft as f64,
            format!("at least the signal length {}", x.len()),
        ));
    }
    let w = window.coefficients(x.len());
    let spectrum = forward_fft(x, &w, n_fft);
    let sum_w2: f64 = w.iter().map(|v| v * v).sum();
    let half = n_fft / 2;
    let density = (0..=half)
        .map(|k| one_sided_factor(k, n_fft) * spectrum[k].norm_sqr() / (fs * sum_w2))
        .collect();
    Ok(Psd {
        frequency_hz: frequency_axis(half, fs / n_fft as f64),
        density,
        df_hz: fs / n_fft as f64,
    })
}

/// Welch-averaged one-sided PSD: segments of `segment_len` samples, 50 % overlap
/// (hop `segment_len/2`, trailing samples that do not fill a segment are dropped), each
/// windowed and normalised as in [`psd`], then averaged.
///
/// # Errors
/// Invalid `dt_s`, non-finite input, `segment_len < 2`, fewer samples than `segment_len`.
pub fn welch_psd(x: &[f64], dt_s: f64, segment_len: usize, window: Window) -> Result<Psd> {
    if segment_len < 2 {
        return Err(super::invalid(
            "segment_len",
            segment_len as f64,
            "an integer ≥ 2",
        ));
    }
    check_dt(dt_s)?;
    check_signal(x, segment_len)?;
    let hop = segment_len / 2;
    let mut acc: Option<Psd> = None;
    let mut count = 0usize;
    let mut start = 0usize;
    while start + segment_len <= x.len() {
        let p = psd(&x[start..start + segment_len], dt_s, window)?;
        match acc.as_mut() {
            None => acc = Some(p),
            Some(a) => a
                .density
                .iter_mut()
                .zip(&p.density)
                .for_each(|(s, v)| *s += v),
        }
        count += 1;
        start += hop;
    }
    // `check_signal` guaranteed at least one full segment.
    let mut out = acc.ok_or(SignalError::TooShort {
        needed: segment_len,
        got: x.len(),
    })?;
    out.density.iter_mut().for_each(|v| *v /= count as f64);
    Ok(out)
}

/// How a signal is extended for frequency-domain filtering.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Extension {
    /// No padding: the record is treated as one period (circular convolution). Keeps the
    /// filtered RMS exactly equal to the PSD-domain integral (Parseval).
    Periodic,
    /// Zero-padded to the next power of two ≥ 2N, which removes the wrap-around of the
    /// impulse response for responses that decay within N samples.
    ZeroPadded,
}

/// Applies a frequency response `H(f)` to a real signal by FFT multiplication and returns
/// the first `x.len()` samples of the inverse FFT.
///
/// Bins `0..=M/2` are multiplied by `H(f_k)`, negative-frequency bins by `conj(H(|f_k|))`
/// so the output stays real; at the Nyquist bin only `Re H` is applied.
pub(crate) fn apply_frequency_response(
    x: &[f64],
    dt_s: f64,
    extension: Extension,
    response: impl Fn(f64) -> Complex64,
) -> Vec<f64> {
    let n = x.len();
    let m = match extension {
        Extension::Periodic => n,
        Extension::ZeroPadded => (2 * n).next_power_of_two(),
    };
    let fs = 1.0 / dt_s;
    let df = fs / m as f64;
    let ones = vec![1.0; n];
    let mut spec = forward_fft(x, &ones, m);
    // H once per frequency: bin k and its mirror m − k.
    for k in 0..=m / 2 {
        let h = response(k as f64 * df);
        if 2 * k == m {
            spec[k] *= Complex64::new(h.re, 0.0);
            continue;
        }
        spec[k] *= h;
        if k > 0 {
            spec[m - k] *= h.conj();
        }
    }
    planned(m, FftDirection::Inverse).process(&mut spec);
    spec.iter().take(n).map(|c| c.re / m as f64).collect()
}

/// Forward FFT of `w·x` zero-padded to `n_fft` (caller guarantees `n_fft ≥ x.len()`).
pub(crate) fn forward_fft(x: &[f64], w: &[f64], n_fft: usize) -> Vec<Complex64> {
    let mut buf: Vec<Complex64> = x
        .iter()
        .zip(w)
        .map(|(v, wi)| Complex64::new(v * wi, 0.0))
        .chain(std::iter::repeat(Complex64::new(0.0, 0.0)))
        .take(n_fft)
        .collect();
    planned(n_fft, FftDirection::Forward).process(&mut buf);
    buf
}

/// Forward FFT of `buf` in place (unnormalised), with this thread's kept plan.
pub(crate) fn forward_fft_in_place(buf: &mut [Complex64]) {
    planned(buf.len(), FftDirection::Forward).process(buf);
}

/// FFTs a thread keeps planned (see [`planned`]).
const PLANS_KEPT: usize = 8;

/// A planned FFT: length, direction, plan.
type Plan = (usize, FftDirection, Arc<dyn Fft<f64>>);

thread_local! {
    /// This thread's most recently used plans, newest last.
    static PLANS: RefCell<Vec<Plan>> = const { RefCell::new(Vec::new()) };
}

/// The FFT of length `len` in direction `dir`. Planning a length computes its twiddle factors
/// (sines and cosines) and, for awkward lengths, inner FFTs: more work than transforming one
/// signal. All metrics of one run transform signals of the run's length, so a thread keeps its
/// last [`PLANS_KEPT`] plans (a sweep has a new length at every speed, and a plan holds memory
/// in proportion to its length). Each plan comes from a planner of its own, so it is exactly
/// the plan every call made before plans were kept: with one planner per thread, whose
/// choices can draw on what it already holds, an `assess` gave FTA band levels that differed
/// from the earlier build's in the 15th digit (not reduced to a unit case), and results must
/// not depend on which runs a thread happened to do before.
fn planned(len: usize, dir: FftDirection) -> Arc<dyn Fft<f64>> {
    PLANS.with(|cell| {
        let plans = &mut *cell.borrow_mut();
        if let Some(i) = plans.iter().position(|p| p.0 == len && p.1 == dir) {
            let plan = plans.remove(i);
            let fft = Arc::clone(&plan.2);
            plans.push(plan);
            return fft;
        }
        let fft = FftPlanner::new().plan_fft(len, dir);
        if plans.len() >= PLANS_KEPT {
            plans.remove(0);
        }
        plans.push((len, dir, Arc::clone(&fft)));
        fft
    })
}

fn one_sided_factor(k: usize, n: usize) -> f64 {
    if k == 0 || 2 * k == n {
        1.0
    } else {
        2.0
    }
}

fn frequency_axis(half: usize, df: f64) -> Vec<f64> {
    (0..=half).map(|k| k as f64 * df).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn signal(n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| (i as f64 * 0.013).sin() + 0.1 * (i as f64 * 0.41).cos())
            .collect()
    }

    fn bits(v: &[Complex64]) -> Vec<(u64, u64)> {
        v.iter().map(|c| (c.re.to_bits(), c.im.to_bits())).collect()
    }

    /// The transform with a planner made for it alone (what every call did before plans were
    /// kept).
    fn fresh(x: &[f64]) -> Vec<Complex64> {
        let mut buf: Vec<Complex64> = x.iter().map(|&v| Complex64::new(v, 0.0)).collect();
        FftPlanner::<f64>::new()
            .plan_fft_forward(x.len())
            .process(&mut buf);
        buf
    }

    /// A kept plan gives the bits of a plan made afresh, forward and inverse, whatever the
    /// thread planned before: the lengths of a sweep's runs (one record per speed and the power
    /// of two ≥ 2n of its zero-padded filters), primes, powers of two in rising order, in
    /// order and again in reverse, so that most are served from the kept plans.
    #[test]
    fn kept_plans_give_the_bits_of_fresh_ones() {
        let lengths: Vec<usize> = [2.0_f64, 6.0, 14.0, 22.0, 38.0, 44.0, 62.0, 94.0, 110.0]
            .iter()
            .map(|v| (325.0 / v * 1000.0) as usize % 40_000 + 1_100)
            .flat_map(|n| [n, (2 * n).next_power_of_two(), 1_000])
            // Primes and large prime factors (Rader's and Bluestein's algorithms, whose inner
            // FFTs a planner shares).
            .chain([7_919, 10_007, 2 * 4_999, 3 * 3_323, 20_011])
            // Powers of two in rising order (a planner may build one from the one before).
            .chain((6..=18).map(|k| 1 << k))
            .chain([3_000, 6_000, 12_000, 24_000, 48_000])
            .collect();
        for &n in lengths.iter().chain(lengths.iter().rev()) {
            let x = signal(n);
            let mut kept = forward_fft(&x, &vec![1.0; n], n);
            let mut reference = fresh(&x);
            assert_eq!(bits(&kept), bits(&reference), "forward, n = {n}");
            planned(n, FftDirection::Inverse).process(&mut kept);
            FftPlanner::<f64>::new()
                .plan_fft_inverse(n)
                .process(&mut reference);
            assert_eq!(bits(&kept), bits(&reference), "inverse, n = {n}");
        }
    }
}
