//! Simply supported Euler–Bernoulli beam: natural frequencies, mode shapes and exact statics.
//!
//! Sources: frequencies and modes, Clough & Penzien, *Dynamics of Structures*, 2nd ed., §18-2
//! (f_j = (j²π / (2L²))·√(EI/m)); static deflection under a point load, Timoshenko & Young,
//! *Theory of Structures*, 2nd ed., or any beam-formula table (Roark, Table 8.1 case 1e):
//!
//! ```text
//! x ≤ a:  w(x) = P b x (L² − b² − x²) / (6 L EI),   b = L − a
//! x ≥ a:  w(x) = P a (L − x) (L² − a² − (L − x)²) / (6 L EI)
//! ```
//!
//! with w positive downward for a downward load P.

use super::moving_force::MovingForce;
use super::{check_finite, check_positive, Result};
use std::f64::consts::PI;

/// Properties of a uniform simply supported (pinned–pinned) Euler–Bernoulli beam.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamProps {
    /// Span L \[m\], > 0.
    pub span_m: f64,
    /// Flexural rigidity EI \[N·m²\], > 0.
    pub flexural_rigidity_n_m2: f64,
    /// Mass per unit length m \[kg/m\], > 0.
    pub mass_per_length_kg_per_m: f64,
}

/// A static point load at a fixed position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointLoad {
    /// Position measured from the left support \[m\]; a load off the span (< 0 or > L)
    /// contributes nothing.
    pub position_m: f64,
    /// Load \[N\], positive downward.
    pub load_n: f64,
}

/// Maximum over load position of the static midspan deflection of a train of loads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticTrainMax {
    /// Maximum midspan deflection \[m\] (downward positive).
    pub deflection_m: f64,
    /// Position of the leading load (offset 0) at the maximum, measured from the left
    /// support \[m\].
    pub lead_position_m: f64,
}

impl BeamProps {
    /// Builds and validates a beam.
    ///
    /// # Errors
    /// [`super::AnalyticalError::InvalidParameter`] unless all three values are finite and > 0.
    pub fn new(
        span_m: f64,
        flexural_rigidity_n_m2: f64,
        mass_per_length_kg_per_m: f64,
    ) -> Result<Self> {
        let beam = Self {
            span_m,
            flexural_rigidity_n_m2,
            mass_per_length_kg_per_m,
        };
        beam.validate()?;
        Ok(beam)
    }

    /// Checks the valid ranges: span, EI and m finite and > 0.
    ///
    /// # Errors
    /// [`super::AnalyticalError::InvalidParameter`] naming the first value out of range.
    pub fn validate(&self) -> Result<()> {
        check_positive("span_m", self.span_m)?;
        check_positive("flexural_rigidity_n_m2", self.flexural_rigidity_n_m2)?;
        check_positive("mass_per_length_kg_per_m", self.mass_per_length_kg_per_m)
    }

    /// Circular natural frequency ω_j = (jπ/L)²·√(EI/m) \[rad/s\] of mode `mode` (1-based;
    /// `mode = 0` returns 0).
    #[must_use]
    pub fn circular_frequency_rad_per_s(&self, mode: usize) -> f64 {
        debug_assert!(mode >= 1, "modes are 1-based");
        let k = mode as f64 * PI / self.span_m;
        k * k * (self.flexural_rigidity_n_m2 / self.mass_per_length_kg_per_m).sqrt()
    }

    /// Natural frequency f_j = (j²π/(2L²))·√(EI/m) \[Hz\] of mode `mode` (1-based).
    #[must_use]
    pub fn natural_frequency_hz(&self, mode: usize) -> f64 {
        self.circular_frequency_rad_per_s(mode) / (2.0 * PI)
    }

    /// Mode shape φ_j(x) = sin(jπx/L) (unit amplitude; 0 off the span).
    #[must_use]
    pub fn mode_shape(&self, mode: usize, x_m: f64) -> f64 {
        if (0.0..=self.span_m).contains(&x_m) {
            (mode as f64 * PI * x_m / self.span_m).sin()
        } else {
            0.0
        }
    }

    /// Modal mass mL/2 \[kg\] of every mode φ_j = sin(jπx/L).
    #[must_use]
    pub fn modal_mass_kg(&self) -> f64 {
        0.5 * self.mass_per_length_kg_per_m * self.span_m
    }

    /// Critical speed c_cr = 2 f_1 L \[m/s\] (Frýba's speed parameter α = 1).
    #[must_use]
    pub fn critical_speed_m_per_s(&self) -> f64 {
        2.0 * self.natural_frequency_hz(1) * self.span_m
    }

    /// Frýba's speed parameter α = c / (2 f_1 L).
    #[must_use]
    pub fn speed_parameter(&self, speed_m_per_s: f64) -> f64 {
        speed_m_per_s / self.critical_speed_m_per_s()
    }

    /// Exact static midspan deflection P L³ / (48 EI) \[m\] under a midspan point load.
    #[must_use]
    pub fn midspan_static_deflection_central_load_m(&self, load_n: f64) -> f64 {
        load_n * self.span_m.powi(3) / (48.0 * self.flexural_rigidity_n_m2)
    }

    /// Exact static deflection \[m\] at `x_m` under a point load `load_n` at `load_position_m`
    /// (formula in the module header). Zero if either point is off the span.
    #[must_use]
    pub fn static_deflection_point_load_m(
        &self,
        load_n: f64,
        load_position_m: f64,
        x_m: f64,
    ) -> f64 {
        let l = self.span_m;
        if !(0.0..=l).contains(&load_position_m) || !(0.0..=l).contains(&x_m) {
            return 0.0;
        }
        let ei = self.flexural_rigidity_n_m2;
        if x_m <= load_position_m {
            let b = l - load_position_m;
            load_n * b * x_m * (l * l - b * b - x_m * x_m) / (6.0 * l * ei)
        } else {
            let a = load_position_m;
            let xr = l - x_m;
            load_n * a * xr * (l * l - a * a - xr * xr) / (6.0 * l * ei)
        }
    }

    /// Exact static bending moment \[N·m\] at `x_m` under a point load `load_n` at
    /// `load_position_m` (sagging positive): P·(L − a)·x/L for x ≤ a, P·a·(L − x)/L for x ≥ a.
    /// Zero if either point is off the span.
    #[must_use]
    pub fn static_moment_point_load_n_m(&self, load_n: f64, load_position_m: f64, x_m: f64) -> f64 {
        let l = self.span_m;
        if !(0.0..=l).contains(&load_position_m) || !(0.0..=l).contains(&x_m) {
            return 0.0;
        }
        let a = load_position_m;
        if x_m <= a {
            load_n * (l - a) * x_m / l
        } else {
            load_n * a * (l - x_m) / l
        }
    }

    /// The static peaks of a train as BeamDyn computes them (github.com/addeKTH/BeamDyn,
    /// `beamstat2d.js`, described there as "moving a set of point loads over an influence line
    /// is a convolution"), re-derived here from that description with the exact influence
    /// lines of this beam: the span is cut into nodes `node_spacing_m` apart; each axle's load
    /// is split linearly between the two nodes bracketing its offset; the train is moved by
    /// whole node spacings; the largest deflection and sagging moment over every node and every
    /// such position are returned as (deflection m, moment N·m). Between nodes the influence
    /// lines are read linearly (through the axle split) and positions are sampled every
    /// `node_spacing_m`, so the peaks fall slightly below the continuous maxima (0.2 % for the
    /// BeamDyn reference case at 1.25 m). `span_m / node_spacing_m` must be a whole number.
    ///
    /// # Errors
    /// [`super::AnalyticalError::InvalidParameter`] for an invalid beam, a spacing that is not
    /// > 0 or does not divide the span, or a negative or non-finite offset or load.
    pub fn stepped_static_peaks(
        &self,
        forces: &[MovingForce],
        node_spacing_m: f64,
    ) -> Result<(f64, f64)> {
        self.validate()?;
        check_positive("node_spacing_m", node_spacing_m)?;
        let cells = self.span_m / node_spacing_m;
        if (cells - cells.round()).abs() > 1e-9 * cells {
            return Err(super::AnalyticalError::InvalidParameter {
                name: "node_spacing_m",
                value: node_spacing_m,
                expected: "a whole fraction of the span",
            });
        }
        let n_nodes = cells.round() as usize + 1;
        let mut pattern: Vec<f64> = Vec::new();
        for f in forces {
            check_finite("load_n", f.load_n)?;
            if !(f.offset_m.is_finite() && f.offset_m >= 0.0) {
                return Err(super::AnalyticalError::InvalidParameter {
                    name: "offset_m",
                    value: f.offset_m,
                    expected: "finite and >= 0",
                });
            }
            let g = f.offset_m / node_spacing_m;
            let g0 = g.floor();
            let frac = g - g0;
            let i = g0 as usize;
            if pattern.len() < i + 2 {
                pattern.resize(i + 2, 0.0);
            }
            pattern[i] += f.load_n * (1.0 - frac);
            pattern[i + 1] += f.load_n * frac;
        }
        let x = |i: usize| i as f64 * node_spacing_m;
        let (mut d_max, mut m_max) = (0.0_f64, 0.0_f64);
        for c in 0..n_nodes {
            // Influence lines of node c: unit load at node r.
            let il_d: Vec<f64> = (0..n_nodes)
                .map(|r| self.static_deflection_point_load_m(1.0, x(r), x(c)))
                .collect();
            let il_m: Vec<f64> = (0..n_nodes)
                .map(|r| self.static_moment_point_load_n_m(1.0, x(r), x(c)))
                .collect();
            // Shift k puts pattern node m on beam node k − m.
            for k in 0..n_nodes + pattern.len() {
                let (mut d, mut m) = (0.0, 0.0);
                for (j, &p) in pattern.iter().enumerate() {
                    if j > k || k - j >= n_nodes {
                        continue;
                    }
                    d += il_d[k - j] * p;
                    m += il_m[k - j] * p;
                }
                d_max = d_max.max(d);
                m_max = m_max.max(m);
            }
        }
        Ok((d_max, m_max))
    }

    /// Exact static midspan deflection \[m\] of a set of point loads (superposition).
    #[must_use]
    pub fn midspan_static_deflection_m(&self, loads: &[PointLoad]) -> f64 {
        let mid = 0.5 * self.span_m;
        loads
            .iter()
            .map(|p| self.static_deflection_point_load_m(p.load_n, p.position_m, mid))
            .sum()
    }

    /// Static midspan deflection \[m\] of a train of loads whose leading load (offset 0) is at
    /// `lead_position_m`; load k sits at `lead_position_m − offset_k`.
    #[must_use]
    pub fn train_midspan_static_deflection_m(
        &self,
        forces: &[MovingForce],
        lead_position_m: f64,
    ) -> f64 {
        let mid = 0.5 * self.span_m;
        forces
            .iter()
            .map(|f| {
                self.static_deflection_point_load_m(f.load_n, lead_position_m - f.offset_m, mid)
            })
            .sum()
    }

    /// Exact maximum over load position of the static midspan deflection of a train of loads.
    ///
    /// Method: the midspan influence line is the cubic P a (3L² − 4a²)/(48 EI) for
    /// 0 ≤ a ≤ L/2 (mirrored beyond), so the train's midspan deflection is a piecewise cubic
    /// in the leading-load position s with breakpoints where any load passes 0, L/2 or L.
    /// On every piece the cubic is recovered exactly from four samples, the roots of its
    /// derivative are taken in closed form, and the true function is evaluated at those roots
    /// and at the piece ends. The result is exact to rounding (no search tolerance).
    ///
    /// # Errors
    /// [`super::AnalyticalError::InvalidParameter`] for an invalid beam or a non-finite
    /// offset or load.
    pub fn max_midspan_static_deflection_train(
        &self,
        forces: &[MovingForce],
    ) -> Result<StaticTrainMax> {
        self.validate()?;
        for f in forces {
            check_finite("offset_m", f.offset_m)?;
            check_finite("load_n", f.load_n)?;
        }
        let l = self.span_m;
        let mut breaks: Vec<f64> = forces
            .iter()
            .flat_map(|f| [f.offset_m, f.offset_m + 0.5 * l, f.offset_m + l])
            .collect();
        breaks.sort_by(f64::total_cmp);
        breaks.dedup();
        let eval = |s: f64| self.train_midspan_static_deflection_m(forces, s);
        let mut best = StaticTrainMax {
            deflection_m: 0.0,
            lead_position_m: breaks.first().copied().unwrap_or(0.0),
        };
        let consider = |s: f64, best: &mut StaticTrainMax| {
            let w = eval(s);
            if w > best.deflection_m {
                *best = StaticTrainMax {
                    deflection_m: w,
                    lead_position_m: s,
                };
            }
        };
        for pair in breaks.windows(2) {
            let (s0, s1) = (pair[0], pair[1]);
            let h = s1 - s0;
            if h <= 0.0 {
                continue;
            }
            consider(s0, &mut best);
            consider(s1, &mut best);
            // Exact cubic through u = 0, 1/3, 2/3, 1 (u = (s − s0)/h), as
            // p(u) = c0 + c1 u + c2 u² + c3 u³ (Newton forward differences).
            let y: [f64; 4] = [0.0, 1.0, 2.0, 3.0].map(|k| eval(s0 + h * k / 3.0));
            let d1 = [y[1] - y[0], y[2] - y[1], y[3] - y[2]];
            let d2 = [d1[1] - d1[0], d1[2] - d1[1]];
            let d3 = d2[1] - d2[0];
            // In the variable v = 3u: p = y0 + d1₀ v + d2₀ v(v−1)/2 + d3 v(v−1)(v−2)/6.
            // p'(v) = d1₀ + d2₀ (2v − 1)/2 + d3 (3v² − 6v + 2)/6.
            let qa = 0.5 * d3;
            let qb = d2[0] - d3;
            let qc = d1[0] - 0.5 * d2[0] + d3 / 3.0;
            for v in quadratic_roots(qa, qb, qc) {
                if (0.0..=3.0).contains(&v) {
                    consider(s0 + h * v / 3.0, &mut best);
                }
            }
        }
        Ok(best)
    }
}

/// Real roots of a x² + b x + c = 0 (linear or constant cases handled), computed stably.
pub(crate) fn quadratic_roots(a: f64, b: f64, c: f64) -> Vec<f64> {
    let scale = a.abs().max(b.abs()).max(c.abs());
    if scale == 0.0 {
        return Vec::new();
    }
    if a.abs() <= 1e-14 * scale {
        return if b.abs() > 1e-14 * scale {
            vec![-c / b]
        } else {
            Vec::new()
        };
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return Vec::new();
    }
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    if q == 0.0 {
        return vec![0.0];
    }
    vec![q / a, c / q]
}
