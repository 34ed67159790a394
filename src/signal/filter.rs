//! Digital IIR filters from analog prototypes: bilinear-transform biquads, Butterworth
//! low/high-pass cascades, causal and zero-phase (forward–backward) application.
//!
//! # Method
//!
//! An analog section `H(s) = (n0 + n1·s + n2·s²)/(d0 + d1·s + d2·s²)` is mapped with the
//! bilinear transform `s = c·(1 − z⁻¹)/(1 + z⁻¹)`, prewarped at `f_p`:
//! `c = 2πf_p / tan(πf_p/fs)`, so the digital response equals the analog one exactly at
//! `f_p` (Oppenheim & Schafer, *Discrete-Time Signal Processing*, §7.1.2). First-order
//! sections (`n2 = d2 = 0`) stay first order. Sections run in transposed direct form II.

use super::{check_positive, invalid, Result, SignalError};

/// One second-order section `H(z) = (b0 + b1 z⁻¹ + b2 z⁻²)/(1 + a1 z⁻¹ + a2 z⁻²)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    /// Numerator `[b0, b1, b2]`.
    pub b: [f64; 3],
    /// Denominator `[a1, a2]` (`a0 = 1`).
    pub a: [f64; 2],
}

impl Biquad {
    /// Bilinear transform of the analog section with numerator `num` and denominator `den`
    /// (coefficients in ascending powers of `s`, `s` in rad/s), prewarped at `prewarp_hz`.
    ///
    /// # Errors
    /// `prewarp_hz` not in `(0, fs/2)`, invalid `fs_hz`, or a degenerate denominator.
    pub fn from_analog(num: [f64; 3], den: [f64; 3], prewarp_hz: f64, fs_hz: f64) -> Result<Self> {
        check_positive("fs_hz", fs_hz)?;
        if !(prewarp_hz > 0.0 && prewarp_hz < 0.5 * fs_hz) {
            return Err(SignalError::SampleRateTooLow {
                fs_hz,
                min_hz: 2.0 * prewarp_hz,
                reason: "bilinear transform (prewarp frequency below Nyquist)",
            });
        }
        let wp = 2.0 * std::f64::consts::PI * prewarp_hz;
        let c = wp / (std::f64::consts::PI * prewarp_hz / fs_hz).tan();
        let map = |p: [f64; 3]| -> [f64; 3] {
            if num[2] == 0.0 && den[2] == 0.0 {
                [p[0] + p[1] * c, p[0] - p[1] * c, 0.0]
            } else {
                [
                    p[0] + p[1] * c + p[2] * c * c,
                    2.0 * p[0] - 2.0 * p[2] * c * c,
                    p[0] - p[1] * c + p[2] * c * c,
                ]
            }
        };
        let bn = map(num);
        let an = map(den);
        if an[0] == 0.0 || !an[0].is_finite() {
            return Err(invalid("den", an[0], "a non-degenerate analog denominator"));
        }
        Ok(Self {
            b: [bn[0] / an[0], bn[1] / an[0], bn[2] / an[0]],
            a: [an[1] / an[0], an[2] / an[0]],
        })
    }

    /// Gain at DC, `H(z = 1)`.
    #[must_use]
    pub fn dc_gain(&self) -> f64 {
        (self.b[0] + self.b[1] + self.b[2]) / (1.0 + self.a[0] + self.a[1])
    }

    /// `|H(e^{jωT})|` at `f_hz` for sample rate `fs_hz`.
    #[must_use]
    pub fn magnitude(&self, f_hz: f64, fs_hz: f64) -> f64 {
        let w = 2.0 * std::f64::consts::PI * f_hz / fs_hz;
        let (c1, s1, c2, s2) = (w.cos(), w.sin(), (2.0 * w).cos(), (2.0 * w).sin());
        let nr = self.b[0] + self.b[1] * c1 + self.b[2] * c2;
        let ni = -(self.b[1] * s1 + self.b[2] * s2);
        let dr = 1.0 + self.a[0] * c1 + self.a[1] * c2;
        let di = -(self.a[0] * s1 + self.a[1] * s2);
        ((nr * nr + ni * ni) / (dr * dr + di * di)).sqrt()
    }

    /// Runs the section over `x` in place from state `(s1, s2)` (transposed DF-II).
    fn run(&self, x: &mut [f64], mut s1: f64, mut s2: f64) {
        let [b0, b1, b2] = self.b;
        let [a1, a2] = self.a;
        for v in x.iter_mut() {
            let input = *v;
            let y = b0 * input + s1;
            s1 = b1 * input - a1 * y + s2;
            s2 = b2 * input - a2 * y;
            *v = y;
        }
    }

    /// State `(s1, s2)` of the section in steady state under a constant input `x0`.
    fn steady_state(&self, x0: f64) -> (f64, f64) {
        let y0 = self.dc_gain() * x0;
        let s2 = self.b[2] * x0 - self.a[1] * y0;
        (y0 - self.b[0] * x0, s2)
    }
}

/// A cascade of biquads at a fixed sample rate.
#[derive(Debug, Clone, PartialEq)]
pub struct SosFilter {
    sections: Vec<Biquad>,
    fs_hz: f64,
    /// Lowest characteristic frequency, Hz: sets the edge padding of [`Self::filtfilt`].
    slowest_hz: f64,
}

impl SosFilter {
    /// Cascade of `sections` at `fs_hz`; `slowest_hz` is the lowest corner frequency (it
    /// sets how much edge padding [`Self::filtfilt`] uses).
    ///
    /// # Errors
    /// Invalid `fs_hz` or `slowest_hz`.
    pub fn new(sections: Vec<Biquad>, fs_hz: f64, slowest_hz: f64) -> Result<Self> {
        check_positive("fs_hz", fs_hz)?;
        check_positive("slowest_hz", slowest_hz)?;
        Ok(Self {
            sections,
            fs_hz,
            slowest_hz,
        })
    }

    /// Butterworth low-pass of `order` (1–12) with −3 dB at `cutoff_hz`, bilinear with
    /// prewarping at the cutoff. Analog prototype sections have
    /// `Q_k = 1/(2·sin((2k−1)π/(2·order)))` (plus one first-order section for odd order).
    ///
    /// # Errors
    /// Order outside 1–12; cutoff not in `(0, fs/2)`.
    pub fn butterworth_lowpass(order: usize, cutoff_hz: f64, fs_hz: f64) -> Result<Self> {
        Self::butterworth(order, cutoff_hz, fs_hz, false)
    }

    /// Butterworth high-pass, counterpart of [`Self::butterworth_lowpass`].
    ///
    /// # Errors
    /// As [`Self::butterworth_lowpass`].
    pub fn butterworth_highpass(order: usize, cutoff_hz: f64, fs_hz: f64) -> Result<Self> {
        Self::butterworth(order, cutoff_hz, fs_hz, true)
    }

    fn butterworth(order: usize, cutoff_hz: f64, fs_hz: f64, highpass: bool) -> Result<Self> {
        if !(1..=12).contains(&order) {
            return Err(invalid("order", order as f64, "an integer in 1..=12"));
        }
        check_positive("cutoff_hz", cutoff_hz)?;
        let w0 = 2.0 * std::f64::consts::PI * cutoff_hz;
        let mut sections = Vec::with_capacity(order.div_ceil(2));
        for k in 1..=order / 2 {
            let q = 1.0
                / (2.0 * ((2 * k - 1) as f64 * std::f64::consts::PI / (2 * order) as f64).sin());
            let den = [1.0, 1.0 / (q * w0), 1.0 / (w0 * w0)];
            let num = if highpass {
                [0.0, 0.0, 1.0 / (w0 * w0)]
            } else {
                [1.0, 0.0, 0.0]
            };
            sections.push(Biquad::from_analog(num, den, cutoff_hz, fs_hz)?);
        }
        if order % 2 == 1 {
            let den = [1.0, 1.0 / w0, 0.0];
            let num = if highpass {
                [0.0, 1.0 / w0, 0.0]
            } else {
                [1.0, 0.0, 0.0]
            };
            sections.push(Biquad::from_analog(num, den, cutoff_hz, fs_hz)?);
        }
        Self::new(sections, fs_hz, cutoff_hz)
    }

    /// The sections, in order of application.
    #[must_use]
    pub fn sections(&self) -> &[Biquad] {
        &self.sections
    }

    /// Sample rate, Hz.
    #[must_use]
    pub fn fs_hz(&self) -> f64 {
        self.fs_hz
    }

    /// `|H|` of the cascade at `f_hz` (one pass).
    #[must_use]
    pub fn magnitude(&self, f_hz: f64) -> f64 {
        self.sections
            .iter()
            .map(|s| s.magnitude(f_hz, self.fs_hz))
            .product()
    }

    /// Causal filtering from rest (zero initial state).
    #[must_use]
    pub fn filter(&self, x: &[f64]) -> Vec<f64> {
        let mut y = x.to_vec();
        for s in &self.sections {
            s.run(&mut y, 0.0, 0.0);
        }
        y
    }

    /// Zero-phase filtering: forward pass, then backward pass (magnitude `|H|²`, no phase
    /// shift). Edges: the record is extended at both ends by an **even** (mirror)
    /// reflection `x_{−i} = x_i` of `min(N − 1, max(3·(2·sections + 1), ⌈3·fs/slowest_hz⌉))`
    /// samples, and each pass starts from the steady state of its first input sample.
    /// (The odd reflection `2·x_0 − x_i` of scipy/MATLAB `filtfilt` pins the end samples to
    /// their raw values, letting unfiltered content through exactly where a peak metric
    /// looks; the mirror does not.)
    #[must_use]
    pub fn filtfilt(&self, x: &[f64]) -> Vec<f64> {
        let n = x.len();
        if n == 0 {
            return Vec::new();
        }
        let want = (3 * (2 * self.sections.len() + 1))
            .max((3.0 * self.fs_hz / self.slowest_hz).ceil() as usize);
        let pad = want.min(n - 1);
        let mut ext = Vec::with_capacity(n + 2 * pad);
        ext.extend((1..=pad).rev().map(|i| x[i]));
        ext.extend_from_slice(x);
        ext.extend((1..=pad).map(|i| x[n - 1 - i]));
        self.pass_from_steady_state(&mut ext);
        ext.reverse();
        self.pass_from_steady_state(&mut ext);
        ext.reverse();
        ext[pad..pad + n].to_vec()
    }

    fn pass_from_steady_state(&self, y: &mut [f64]) {
        for s in &self.sections {
            let (s1, s2) = s.steady_state(y[0]);
            s.run(y, s1, s2);
        }
    }
}
