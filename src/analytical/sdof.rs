//! Exact response of a linear single-degree-of-freedom oscillator
//! q̈ + 2ξω q̇ + ω² q = f_s sin(Ωs) + f_c cos(Ωs), from any initial state.
//!
//! Source: Clough & Penzien, *Dynamics of Structures*, 2nd ed., ch. 2–3 (free and harmonic
//! response); the resonance-safe form follows the φ-function treatment of exponential
//! integrators (Hochbruck & Ostermann, Acta Numerica 19 (2010) 209, §2).
//!
//! Two evaluations are used so that no parameter combination loses accuracy:
//!
//! * ξ < 0.5: the forced response from rest is the convolution of the impulse response
//!   g(s) = (e^{λ₁s} − e^{λ₂s})/(λ₁ − λ₂), λ₁,₂ = −ξω ± iω_d, with e^{iΩs}. Each half is
//!   J(λ) = s·e^{λs}·φ₁((iΩ − λ)s), φ₁(z) = (eᶻ − 1)/z, which stays exact **at and near
//!   resonance** (Ω = ω_d, ξ = 0 gives the secular term s·cos ωs with no division by zero).
//!   λ₁ − λ₂ = 2iω_d ≥ 1.7iω is far from zero for ξ < 0.5.
//! * ξ ≥ 0.5: the steady-state amplitude denominator (ω² − Ω²)² + (2ξωΩ)² ≥ 0.75 ω⁴ can not be
//!   small, so particular + homogeneous solution is exact; the homogeneous part uses
//!   [`free_response`], which covers under-, critically and over-damped cases (series near
//!   ξ = 1, exponent-combined hyperbolic functions above it, so no overflow).

/// Minimal complex number for the resonance-safe formulas.
#[derive(Debug, Clone, Copy)]
struct Cx {
    re: f64,
    im: f64,
}

impl Cx {
    const fn new(re: f64, im: f64) -> Self {
        Self { re, im }
    }
    fn add(self, o: Self) -> Self {
        Self::new(self.re + o.re, self.im + o.im)
    }
    fn sub(self, o: Self) -> Self {
        Self::new(self.re - o.re, self.im - o.im)
    }
    fn mul(self, o: Self) -> Self {
        Self::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
    fn scale(self, k: f64) -> Self {
        Self::new(self.re * k, self.im * k)
    }
    fn div(self, o: Self) -> Self {
        // Smith's algorithm: avoids overflow/underflow of |o|².
        if o.re.abs() >= o.im.abs() {
            let r = o.im / o.re;
            let d = o.re + o.im * r;
            Self::new((self.re + self.im * r) / d, (self.im - self.re * r) / d)
        } else {
            let r = o.re / o.im;
            let d = o.re * r + o.im;
            Self::new((self.re * r + self.im) / d, (self.im * r - self.re) / d)
        }
    }
    fn exp(self) -> Self {
        let m = self.re.exp();
        Self::new(m * self.im.cos(), m * self.im.sin())
    }
    fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }
}

/// φ₁(z) = (eᶻ − 1)/z by its Taylor series, for |z| ≤ 1 (≤ 20 terms, truncation < 1e-18).
fn phi1_series(z: Cx) -> Cx {
    let mut term = Cx::new(1.0, 0.0);
    let mut sum = term;
    for k in 2..=22 {
        term = term.mul(z).scale(1.0 / k as f64);
        sum = sum.add(term);
        if term.abs() < 1e-18 * sum.abs() {
            break;
        }
    }
    sum
}

/// J(λ) = ∫₀ˢ e^{λ(s−u)} e^{iΩu} du, exact for every λ (including λ = iΩ).
fn conv_exp(lambda: Cx, big_omega: f64, s: f64) -> Cx {
    let i_omega = Cx::new(0.0, big_omega);
    let d = i_omega.sub(lambda);
    let z = d.scale(s);
    if z.abs() <= 1.0 {
        lambda.scale(s).exp().mul(phi1_series(z)).scale(s)
    } else {
        i_omega.scale(s).exp().sub(lambda.scale(s).exp()).div(d)
    }
}

/// A damped linear oscillator: circular frequency ω > 0 and damping ratio ξ ≥ 0.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Sdof {
    pub omega: f64,
    pub xi: f64,
}

impl Sdof {
    /// e^{−ξωs}·C(s) and e^{−ξωs}·S(s), with C = cos(ω_d s), S = sin(ω_d s)/ω_d when
    /// underdamped (and their hyperbolic/polynomial continuations otherwise), C' = −zS,
    /// S' = C, z = ω²(1 − ξ²).
    fn damped_cs(&self, s: f64) -> (f64, f64) {
        let a = self.xi * self.omega;
        let z = self.omega * self.omega * (1.0 - self.xi * self.xi);
        let zs2 = z * s * s;
        if zs2.abs() < 1e-2 {
            // Series in −z s²; |z s²| < 1e-2 so 8 terms reach < 1e-30.
            let x = -zs2;
            let (mut c, mut sn) = (0.0, 0.0);
            let (mut tc, mut ts) = (1.0, 1.0);
            for k in 0..8 {
                c += tc;
                sn += ts;
                let k2 = 2.0 * k as f64;
                tc *= x / ((k2 + 1.0) * (k2 + 2.0));
                ts *= x / ((k2 + 2.0) * (k2 + 3.0));
            }
            let e = (-a * s).exp();
            (e * c, e * s * sn)
        } else if z > 0.0 {
            let wd = z.sqrt();
            let e = (-a * s).exp();
            (e * (wd * s).cos(), e * (wd * s).sin() / wd)
        } else {
            let wh = (-z).sqrt();
            let ep = ((-a + wh) * s).exp();
            let em = ((-a - wh) * s).exp();
            (0.5 * (ep + em), 0.5 * (ep - em) / wh)
        }
    }

    /// Free response after time `s` from state (q0, v0): returns (q, q̇).
    pub fn free_response(&self, q0: f64, v0: f64, s: f64) -> (f64, f64) {
        let a = self.xi * self.omega;
        let z = self.omega * self.omega * (1.0 - self.xi * self.xi);
        let (ec, es) = self.damped_cs(s);
        let b = v0 + a * q0;
        let q = q0 * ec + b * es;
        let v = -a * q + (-q0 * z * es + b * ec);
        (q, v)
    }

    /// Response from rest to f_s sin(Ωs) + f_c cos(Ωs) after time `s`: returns (q, q̇).
    fn harmonic_from_rest(&self, big_omega: f64, fs: f64, fc: f64, s: f64) -> (f64, f64) {
        let w = self.omega;
        let xi = self.xi;
        if xi < 0.5 {
            let a = xi * w;
            let wd = w * (1.0 - xi * xi).sqrt();
            let l1 = Cx::new(-a, wd);
            let l2 = Cx::new(-a, -wd);
            let j1 = conv_exp(l1, big_omega, s);
            let j2 = conv_exp(l2, big_omega, s);
            let den = Cx::new(0.0, 2.0 * wd);
            let i0 = j1.sub(j2).div(den);
            let i1 = l1.mul(j1).sub(l2.mul(j2)).div(den);
            (fs * i0.im + fc * i0.re, fs * i1.im + fc * i1.re)
        } else {
            let d = w * w - big_omega * big_omega;
            let e = 2.0 * xi * w * big_omega;
            let den = d * d + e * e;
            let amp_s = (d * fs + e * fc) / den;
            let amp_c = (d * fc - e * fs) / den;
            let (sn, cs) = (big_omega * s).sin_cos();
            let qp = amp_s * sn + amp_c * cs;
            let vp = big_omega * (amp_s * cs - amp_c * sn);
            let (qh, vh) = self.free_response(-amp_c, -amp_s * big_omega, s);
            (qp + qh, vp + vh)
        }
    }

    /// Full response after time `s` from (q0, v0) under f_s sin(Ωs) + f_c cos(Ωs):
    /// returns (q, q̇, q̈).
    pub fn propagate(
        &self,
        q0: f64,
        v0: f64,
        big_omega: f64,
        fs: f64,
        fc: f64,
        s: f64,
    ) -> (f64, f64, f64) {
        let (qf, vf) = self.free_response(q0, v0, s);
        let (q, v) = if fs == 0.0 && fc == 0.0 {
            (qf, vf)
        } else {
            let (qh, vh) = self.harmonic_from_rest(big_omega, fs, fc, s);
            (qf + qh, vf + vh)
        };
        let (sn, cs) = (big_omega * s).sin_cos();
        let force = fs * sn + fc * cs;
        let acc = force - 2.0 * self.xi * self.omega * v - self.omega * self.omega * q;
        (q, v, acc)
    }
}

#[cfg(test)]
mod tests {
    use super::Sdof;

    /// Undamped resonance from rest: q = (F/(2ω²))(sin ωt − ωt cos ωt) (Clough & Penzien
    /// eq. 3-21 limit). TEST GOAL: the φ₁ form is exact at Ω = ω.
    #[test]
    fn undamped_resonance_secular_term() {
        let s = Sdof {
            omega: 3.0,
            xi: 0.0,
        };
        for &t in &[0.1, 1.0, 7.3] {
            let (q, v, _) = s.propagate(0.0, 0.0, 3.0, 2.0, 0.0, t);
            let qe = 2.0 / 18.0 * ((3.0 * t).sin() - 3.0 * t * (3.0 * t).cos());
            let ve = 2.0 / 18.0 * (3.0 * 3.0 * t * (3.0 * t).sin());
            assert!((q - qe).abs() < 1e-14 * (1.0 + qe.abs()), "{q} {qe}");
            assert!((v - ve).abs() < 1e-13 * (1.0 + ve.abs()), "{v} {ve}");
        }
    }

    /// TEST GOAL: the two evaluation branches (ξ < 0.5 and ξ ≥ 0.5) agree at the switch, and
    /// critical damping (series branch) is continuous with its neighbours.
    #[test]
    fn branches_agree() {
        let t = 0.37;
        let a = Sdof {
            omega: 10.0,
            xi: 0.5 - 1e-12,
        }
        .propagate(1e-3, 0.2, 7.0, 3.0, -1.0, t);
        let b = Sdof {
            omega: 10.0,
            xi: 0.5,
        }
        .propagate(1e-3, 0.2, 7.0, 3.0, -1.0, t);
        assert!((a.0 - b.0).abs() < 1e-13, "{a:?} {b:?}");
        assert!((a.1 - b.1).abs() < 1e-12, "{a:?} {b:?}");
        let c0 = Sdof {
            omega: 10.0,
            xi: 1.0,
        }
        .free_response(1.0, 0.0, t);
        let c1 = Sdof {
            omega: 10.0,
            xi: 1.0 + 1e-7,
        }
        .free_response(1.0, 0.0, t);
        let exact = (1.0 + 10.0 * t) * (-10.0 * t).exp();
        assert!((c0.0 - exact).abs() < 1e-15);
        assert!((c1.0 - exact).abs() < 1e-7);
    }
}
