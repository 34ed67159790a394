//! Explicit Runge–Kutta Dormand–Prince 5(4) with adaptive step size (FSAL, PI control).
//!
//! Source: Hairer, Nørsett & Wanner, *Solving Ordinary Differential Equations I*, 2nd ed.,
//! Springer 1993, §II.4 (tableau, Table 4.6 "DOPRI5"; error norm eq. 4.11) and §II.5 and
//! `dopri5.f` (step-size control with the stabilising factor β = 0.04, safety 0.9, step ratio
//! limited to \[0.2, 10\], the initial-step heuristic `hinit`). Defaults are those of
//! `dopri5.f`.
//!
//! The integrator lands exactly on every requested output time (the step is clipped), so the
//! outputs carry the full local accuracy without a dense-output interpolant. It is explicit:
//! for stiff modal systems the step settles near the stability limit h·ω_max ≈ 3.3, which is
//! the price of having no linear algebra; the step statistics say so.

use super::{check_ascending, check_positive, AnalyticalError, Result};

/// Error tolerances: a component i is accepted when |err_i| ≤ atol_i + rtol·|y_i|.
#[derive(Debug, Clone, PartialEq)]
pub struct OdeTolerances {
    /// Relative tolerance, 1e-14 ≤ rtol ≤ 0.1.
    pub rtol: f64,
    /// Absolute tolerance per component (> 0), length = system dimension.
    pub atol: Vec<f64>,
}

/// Work done by an integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct OdeStats {
    /// Right-hand-side evaluations.
    pub n_rhs_evals: usize,
    /// Accepted steps.
    pub n_accepted: usize,
    /// Rejected steps.
    pub n_rejected: usize,
}

/// Dormand–Prince 5(4) integrator state (buffers, last step size, statistics).
#[derive(Debug, Clone)]
pub struct DormandPrince54 {
    tol: OdeTolerances,
    /// Upper bound on the step \[s\] (default: unbounded).
    pub h_max: f64,
    /// Upper bound on the number of attempted steps per call (default 10⁷).
    pub max_steps: usize,
    stats: OdeStats,
    h_next: Option<f64>,
    facold: f64,
    k: [Vec<f64>; 7],
    ytmp: Vec<f64>,
    ynew: Vec<f64>,
}

// Butcher tableau of DOPRI5 (Hairer et al., Table II.4.6).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

// Step-size control constants of dopri5.f.
const SAFE: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;
const BETA: f64 = 0.04;
const EXPO1: f64 = 0.2 - BETA * 0.75;

impl DormandPrince54 {
    /// New integrator for a system of dimension `tol.atol.len()`.
    ///
    /// # Errors
    /// [`AnalyticalError::InvalidParameter`] when rtol is outside \[1e-14, 0.1\], and
    /// [`AnalyticalError::InvalidListEntry`] for a non-positive absolute tolerance.
    pub fn new(tol: OdeTolerances) -> Result<Self> {
        if !(tol.rtol.is_finite() && (1e-14..=0.1).contains(&tol.rtol)) {
            return Err(AnalyticalError::InvalidParameter {
                name: "rtol",
                value: tol.rtol,
                expected: "1e-14 <= rtol <= 0.1",
            });
        }
        for (index, &a) in tol.atol.iter().enumerate() {
            if !(a.is_finite() && a > 0.0) {
                return Err(AnalyticalError::InvalidListEntry {
                    list: "atol",
                    index,
                    value: a,
                    expected: "finite and > 0",
                });
            }
        }
        let n = tol.atol.len();
        Ok(Self {
            tol,
            h_max: f64::INFINITY,
            max_steps: 10_000_000,
            stats: OdeStats::default(),
            h_next: None,
            facold: 1e-4,
            k: std::array::from_fn(|_| vec![0.0; n]),
            ytmp: vec![0.0; n],
            ynew: vec![0.0; n],
        })
    }

    /// Statistics accumulated over all calls so far.
    #[must_use]
    pub fn stats(&self) -> OdeStats {
        self.stats
    }

    fn norm(&self, v: &[f64], y0: &[f64], y1: &[f64]) -> f64 {
        let n = v.len().max(1) as f64;
        let s: f64 = v
            .iter()
            .zip(y0.iter().zip(y1))
            .zip(&self.tol.atol)
            .map(|((&e, (&a, &b)), &at)| {
                let sk = at + self.tol.rtol * a.abs().max(b.abs());
                (e / sk).powi(2)
            })
            .sum();
        (s / n).sqrt()
    }

    /// Integrates y' = f(t, y) from `t0` to `t1` (t1 > t0), overwriting `y` with y(t1).
    ///
    /// `on_output(i, t, y)` is called at every `outputs[i]` in \[t0, t1\] (ascending), at
    /// exactly that time; entries outside \[t0, t1\] are skipped. The last accepted step size
    /// is kept for the next call, so consecutive segments (e.g. between load breakpoints)
    /// continue smoothly; the first-same-as-last stage is recomputed at every call because
    /// the right-hand side may be discontinuous at a segment boundary.
    ///
    /// # Errors
    /// [`AnalyticalError::InvalidParameter`] for t1 ≤ t0 or a dimension mismatch,
    /// [`AnalyticalError::InvalidListEntry`] for outputs not ascending, and
    /// [`AnalyticalError::IntegrationFailed`] when the step underflows, a non-finite value
    /// appears or `max_steps` is exceeded.
    pub fn integrate<F, O>(
        &mut self,
        mut f: F,
        t0: f64,
        t1: f64,
        y: &mut [f64],
        outputs: &[f64],
        mut on_output: O,
    ) -> Result<()>
    where
        F: FnMut(f64, &[f64], &mut [f64]),
        O: FnMut(usize, f64, &[f64]),
    {
        let n = self.tol.atol.len();
        if y.len() != n {
            return Err(AnalyticalError::InvalidParameter {
                name: "y.len()",
                value: y.len() as f64,
                expected: "equal to atol.len()",
            });
        }
        check_positive("t1 - t0", t1 - t0)?;
        check_ascending("outputs", outputs)?;
        let eps_t = 1e-13 * t1.abs().max(t0.abs()).max(1e-300);
        let mut out_idx = outputs.partition_point(|&t| t < t0 - eps_t);
        while out_idx < outputs.len() && outputs[out_idx] <= t0 + eps_t {
            on_output(out_idx, t0, y);
            out_idx += 1;
        }
        let mut k = std::mem::take(&mut self.k);
        let mut ytmp = std::mem::take(&mut self.ytmp);
        let mut ynew = std::mem::take(&mut self.ynew);
        f(t0, y, &mut k[0]);
        self.stats.n_rhs_evals += 1;
        let mut h = match self.h_next {
            Some(h) => h,
            None => self.initial_step(&mut f, t0, y, &k[0], &mut ytmp, &mut ynew),
        }
        .min(self.h_max)
        .min(t1 - t0);
        let mut t = t0;
        let mut steps = 0usize;
        let mut last_rejected = false;
        let result = loop {
            if t >= t1 - eps_t {
                break Ok(());
            }
            steps += 1;
            if steps > self.max_steps {
                break Err(AnalyticalError::IntegrationFailed {
                    time_s: t,
                    step_s: h,
                    reason: "more than max_steps steps",
                });
            }
            if h < 1e-14 * t.abs().max(1e-300) || !h.is_finite() {
                break Err(AnalyticalError::IntegrationFailed {
                    time_s: t,
                    step_s: h,
                    reason: "step size underflow",
                });
            }
            let target = if out_idx < outputs.len() {
                outputs[out_idx].min(t1)
            } else {
                t1
            };
            let (h_try, clipped) = if t + h >= target - eps_t {
                (target - t, true)
            } else {
                (h, false)
            };
            // Stages 2..7.
            let [k1, k2, k3, k4, k5, k6, k7] = &mut k;
            for i in 0..n {
                ytmp[i] = y[i] + h_try * A21 * k1[i];
            }
            f(t + C2 * h_try, &ytmp, k2);
            for i in 0..n {
                ytmp[i] = y[i] + h_try * (A31 * k1[i] + A32 * k2[i]);
            }
            f(t + C3 * h_try, &ytmp, k3);
            for i in 0..n {
                ytmp[i] = y[i] + h_try * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
            }
            f(t + C4 * h_try, &ytmp, k4);
            for i in 0..n {
                ytmp[i] = y[i] + h_try * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
            }
            f(t + C5 * h_try, &ytmp, k5);
            for i in 0..n {
                ytmp[i] = y[i]
                    + h_try * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
            }
            let t_new = if clipped { target } else { t + h_try };
            f(t_new, &ytmp, k6);
            for i in 0..n {
                ynew[i] = y[i]
                    + h_try * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
            }
            f(t_new, &ynew, k7);
            self.stats.n_rhs_evals += 6;
            for i in 0..n {
                ytmp[i] = h_try
                    * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            }
            let err = self.norm(&ytmp, y, &ynew);
            if !err.is_finite() {
                break Err(AnalyticalError::IntegrationFailed {
                    time_s: t,
                    step_s: h_try,
                    reason: "non-finite error estimate",
                });
            }
            let fac11 = err.powf(EXPO1);
            if err <= 1.0 {
                self.stats.n_accepted += 1;
                let fac =
                    (fac11 / self.facold.powf(BETA) / SAFE).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
                let mut h_new = h_try / fac;
                if last_rejected {
                    h_new = h_new.min(h_try);
                }
                last_rejected = false;
                y.copy_from_slice(&ynew);
                k1.copy_from_slice(k7);
                t = t_new;
                if clipped && h_try < 0.5 * h {
                    // A step shortened to hit an output says little about the step the
                    // solution allows: keep the previous proposal and controller memory.
                } else {
                    self.facold = err.max(1e-4);
                    h = h_new.min(self.h_max);
                }
                while out_idx < outputs.len() && outputs[out_idx] <= t + eps_t {
                    on_output(out_idx, t, y);
                    out_idx += 1;
                }
            } else {
                self.stats.n_rejected += 1;
                last_rejected = true;
                h = h_try / (1.0 / FAC_MIN).min(fac11 / SAFE);
            }
        };
        self.h_next = Some(h);
        self.k = k;
        self.ytmp = ytmp;
        self.ynew = ynew;
        result
    }

    /// Initial step heuristic of `dopri5.f` (`hinit`; Hairer et al. §II.4).
    fn initial_step<F>(
        &mut self,
        f: &mut F,
        t0: f64,
        y0: &[f64],
        f0: &[f64],
        y1: &mut [f64],
        f1: &mut [f64],
    ) -> f64
    where
        F: FnMut(f64, &[f64], &mut [f64]),
    {
        let d0 = self.norm(y0, y0, y0);
        let d1 = self.norm(f0, y0, y0);
        let h0 = if d0 < 1e-10 || d1 < 1e-10 {
            1e-6
        } else {
            0.01 * d0 / d1
        }
        .min(self.h_max);
        for i in 0..y0.len() {
            y1[i] = y0[i] + h0 * f0[i];
        }
        f(t0 + h0, y1, f1);
        self.stats.n_rhs_evals += 1;
        for i in 0..y0.len() {
            y1[i] = f1[i] - f0[i];
        }
        let d2 = self.norm(y1, y0, y0) / h0;
        let dm = d1.max(d2);
        let h1 = if dm <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / dm).powf(0.2)
        };
        (100.0 * h0).min(h1)
    }
}
