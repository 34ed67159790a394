//! Time integration and the static reference.
//!
//! * [`Newmark`]: the Newmark-β parameters and their integration constants.
//! * [`moving_force`]: constant axle forces crossing the structure.
//! * [`static_ref`]: the exact maximum static midspan deflection of a train (influence line),
//!   the `d_sta` of the impact factor (seed Eq. 15).

pub mod coupled;
pub mod moving_force;
pub mod profile;
pub mod static_ref;
pub mod vehicle;

use serde::Serialize;

use crate::error::{Error, Result};
use crate::model::Analysis;

/// Newmark-β time-stepping parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Newmark {
    /// Time step, s.
    pub dt_s: f64,
    /// β (1/4: average acceleration).
    pub beta: f64,
    /// γ (1/2: no numerical damping).
    pub gamma: f64,
}

impl Newmark {
    /// Parameters from an inventory's `[analysis]`.
    #[must_use]
    pub fn from_analysis(a: &Analysis) -> Self {
        Self {
            dt_s: a.dt_s,
            beta: a.newmark_beta,
            gamma: a.newmark_gamma,
        }
    }

    /// Checks the parameter ranges (Newmark is unconditionally stable for γ ≥ ½, β ≥ γ/4).
    ///
    /// # Errors
    /// [`Error::Usage`] naming the parameter and its valid range.
    pub fn validate(&self) -> Result<()> {
        if !(self.dt_s.is_finite() && self.dt_s > 0.0 && self.dt_s <= 0.05) {
            return Err(Error::Usage(format!(
                "dt must be in (0, 0.05] s, got {}",
                self.dt_s
            )));
        }
        if !(self.gamma >= 0.5 && self.gamma <= 1.0) {
            return Err(Error::Usage(format!(
                "Newmark γ must be in [0.5, 1], got {}",
                self.gamma
            )));
        }
        if !(self.beta >= 0.25 * self.gamma && self.beta <= 0.5) {
            return Err(Error::Usage(format!(
                "Newmark β must be in [γ/4, 0.5] = [{}, 0.5], got {}",
                0.25 * self.gamma,
                self.beta
            )));
        }
        Ok(())
    }

    /// The integration constants `a0 … a5` of the displacement form:
    /// `ü₊ = a0·(u₊ − u) − a2·u̇ − a3·ü`, `u̇₊ = a1·(u₊ − u) − a4·u̇ − a5·ü`.
    #[must_use]
    pub fn coefficients(&self) -> NewmarkCoefficients {
        let (b, g, dt) = (self.beta, self.gamma, self.dt_s);
        NewmarkCoefficients {
            a0: 1.0 / (b * dt * dt),
            a1: g / (b * dt),
            a2: 1.0 / (b * dt),
            a3: 1.0 / (2.0 * b) - 1.0,
            a4: g / b - 1.0,
            a5: dt * (g / (2.0 * b) - 1.0),
        }
    }
}

/// Newmark integration constants (see [`Newmark::coefficients`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[allow(missing_docs)]
pub struct NewmarkCoefficients {
    pub a0: f64,
    pub a1: f64,
    pub a2: f64,
    pub a3: f64,
    pub a4: f64,
    pub a5: f64,
}

impl NewmarkCoefficients {
    /// All zeros: a static solve's (no inertia or damping terms in the step's matrices).
    pub(crate) const STATIC: Self = Self {
        a0: 0.0,
        a1: 0.0,
        a2: 0.0,
        a3: 0.0,
        a4: 0.0,
        a5: 0.0,
    };
}

/// Counters of a time-domain run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Stats {
    /// Time steps taken.
    pub steps: usize,
    /// Structural degrees of freedom.
    pub structure_dofs: usize,
    /// Half-bandwidth of the structural matrices.
    pub bandwidth: usize,
}

/// Length of free vibration simulated after the last axle leaves the structure: two periods of
/// the first mode, and at least 0.25 s. The largest free-vibration displacement after a single
/// crossing occurs within the first half period after exit and the largest acceleration within
/// the first period, so two periods capture both with margin.
#[must_use]
pub fn free_vibration_tail_s(f1_hz: f64) -> f64 {
    (2.0 / f1_hz).max(0.25)
}

/// Shortest record a run produces, s: the 1-s running-RMS metrics (ISO 2631 MTVV, FTA) need at
/// least one full window, so a short fast crossing is extended with free vibration.
pub const MIN_RECORD_S: f64 = 1.1;

/// Number of steps of a run whose last axle leaves the structure at `t_exit_s`: the crossing,
/// then [`free_vibration_tail_s`], and at least [`MIN_RECORD_S`] in all.
#[must_use]
pub fn run_steps(t_exit_s: f64, f1_hz: f64, dt_s: f64) -> usize {
    let total = (t_exit_s + free_vibration_tail_s(f1_hz)).max(MIN_RECORD_S);
    (total / dt_s).ceil() as usize
}
