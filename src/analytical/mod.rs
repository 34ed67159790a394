//! Closed-form and independent reference solutions for verifying the engine.
//!
//! # Brief overview
//!
//! Nothing on the production path calls this module: the verification tests and the
//! `selftest` command do. Every function here is an *independent* reference, built from the
//! textbook solution rather than from the engine's finite elements and Newmark stepping.
//!
//! | file | reference | source |
//! |---|---|---|
//! | [`beam`] | simply supported Euler–Bernoulli beam: frequencies, modes, exact statics, exact maximum static midspan deflection of a train of loads | any structural text, e.g. Timoshenko & Young, *Theory of Structures* |
//! | [`dense_eigen`] | dense generalised symmetric eigenproblem by Cholesky reduction (the modal analysis before it went banded) | Golub & Van Loan, *Matrix Computations*, 4th ed., §8.7.2 |
//! | [`moving_force`] | Frýba's printed series for one moving force; exact piecewise modal solution for a train of constant forces with any modal damping | Frýba, *Vibration of Solids and Structures under Moving Loads*, 3rd ed. 1999, ch. 1 |
//! | [`sprung_mass`] | modal Galerkin beam + sprung masses (vehicle–bridge interaction), adaptive Dormand–Prince 5(4) | Yang & Yau 1997, J. Struct. Eng. 123(11):1512; Cantero, VBI-2D |
//! | [`winkler`] | infinite beam on an elastic (Winkler) foundation under a point load | Hetényi, *Beams on Elastic Foundation*, 1946, ch. 2 |
//! | [`ode`] | the explicit Dormand–Prince 5(4) integrator used by [`sprung_mass`] | Hairer, Nørsett & Wanner, *Solving ODEs I*, 2nd ed., §II.4–II.5 and `dopri5.f` |
//!
//! # Conventions
//!
//! SI units throughout, the unit in every name. Deflection is positive **downward**, loads are
//! positive downward, and a beam response is at midspan unless stated. Modes are
//! φ_j(x) = sin(jπx/L) (1-based `j`), ω_j = (jπ/L)²√(EI/m), modal mass mL/2, so the modal
//! equation of a simply supported beam is
//!
//! ```text
//! q̈_j + 2 ξ_j ω_j q̇_j + ω_j² q_j = (2 / (m L)) Σ_k F_k(t) φ_j(x_k(t)),   w(x,t) = Σ_j q_j(t) φ_j(x)
//! ```
//!
//! Invalid parameters give an [`AnalyticalError`] naming the parameter and the value at fault;
//! nothing here panics or prints.

pub mod beam;
pub mod dense_eigen;
pub mod moving_force;
pub mod ode;
mod sdof;
pub mod sprung_mass;
pub mod winkler;

pub use beam::{BeamProps, PointLoad, StaticTrainMax};
pub use moving_force::{
    fryba_single_force_deflection_m, moving_force_peak, moving_forces_modal_states,
    moving_forces_response, ModalDamping, ModalState, MovingForce, MovingForceResponse,
};
pub use ode::{DormandPrince54, OdeStats, OdeTolerances};
pub use sprung_mass::{
    sprung_mass_response, sprung_mass_train_response, Irregularity, SprungMass, SprungMassOptions,
    SprungMassResponse, SprungMassTrainResponse, TrainAxle, VehicleHistory, VehicleRun,
};
pub use winkler::WinklerBeam;

use std::fmt;

/// Result alias of this module.
pub type Result<T> = std::result::Result<T, AnalyticalError>;

/// What went wrong in a reference computation.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum AnalyticalError {
    /// A scalar parameter is outside its valid range.
    InvalidParameter {
        /// Parameter name as spelled in the API (e.g. `"span_m"`).
        name: &'static str,
        /// The offending value.
        value: f64,
        /// The valid range, in words (e.g. `"finite and > 0"`).
        expected: &'static str,
    },
    /// An element of an input list is invalid (e.g. output times not ascending).
    InvalidListEntry {
        /// List name as spelled in the API (e.g. `"times_s"`).
        list: &'static str,
        /// Index of the offending entry.
        index: usize,
        /// The offending value.
        value: f64,
        /// What was expected, in words.
        expected: &'static str,
    },
    /// The closed form is singular for these parameters (its limit exists, but the printed
    /// formula cannot be evaluated); use the general modal solution instead.
    SingularClosedForm {
        /// Mode number at which the denominator vanishes.
        mode: usize,
        /// Why, in words.
        reason: &'static str,
    },
    /// The ODE integrator could not reach the end time.
    IntegrationFailed {
        /// Time reached \[s\].
        time_s: f64,
        /// Last step size tried \[s\].
        step_s: f64,
        /// Why, in words.
        reason: &'static str,
    },
}

impl fmt::Display for AnalyticalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidParameter {
                name,
                value,
                expected,
            } => write!(f, "invalid parameter {name} = {value}: expected {expected}"),
            Self::InvalidListEntry {
                list,
                index,
                value,
                expected,
            } => write!(f, "invalid {list}[{index}] = {value}: expected {expected}"),
            Self::SingularClosedForm { mode, reason } => {
                write!(f, "closed form singular in mode {mode}: {reason}")
            }
            Self::IntegrationFailed {
                time_s,
                step_s,
                reason,
            } => write!(
                f,
                "ODE integration failed at t = {time_s} s (step {step_s} s): {reason}"
            ),
        }
    }
}

impl std::error::Error for AnalyticalError {}

/// An extreme value of a history and when it occurs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// The extreme value (in the unit of the history it was taken from).
    pub value: f64,
    /// Time at which it occurs \[s\].
    pub time_s: f64,
}

impl Peak {
    /// Largest value of `values` (first occurrence) with its time; `None` if empty.
    #[must_use]
    pub fn max_of(times_s: &[f64], values: &[f64]) -> Option<Self> {
        Self::extreme_by(times_s, values, |v| v)
    }

    /// Largest absolute value of `values` (first occurrence) with its time; `None` if empty.
    /// The returned `value` is the absolute value.
    #[must_use]
    pub fn max_abs_of(times_s: &[f64], values: &[f64]) -> Option<Self> {
        Self::extreme_by(times_s, values, f64::abs)
    }

    fn extreme_by(times_s: &[f64], values: &[f64], key: impl Fn(f64) -> f64) -> Option<Self> {
        let mut best: Option<Self> = None;
        for (&t, &v) in times_s.iter().zip(values) {
            let k = key(v);
            if best.is_none_or(|b| k > b.value) {
                best = Some(Self {
                    value: k,
                    time_s: t,
                });
            }
        }
        best
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(AnalyticalError::InvalidParameter {
            name,
            value,
            expected: "finite and > 0",
        })
    }
}

/// Checks that `value` is finite and non-negative.
pub(crate) fn check_non_negative(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(AnalyticalError::InvalidParameter {
            name,
            value,
            expected: "finite and >= 0",
        })
    }
}

/// Checks that `value` is finite.
pub(crate) fn check_finite(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(AnalyticalError::InvalidParameter {
            name,
            value,
            expected: "finite",
        })
    }
}

/// Checks that `times` is finite and non-decreasing.
pub(crate) fn check_ascending(list: &'static str, times: &[f64]) -> Result<()> {
    let mut prev = f64::NEG_INFINITY;
    for (index, &t) in times.iter().enumerate() {
        if !t.is_finite() || t < prev {
            return Err(AnalyticalError::InvalidListEntry {
                list,
                index,
                value: t,
                expected: "finite and non-decreasing",
            });
        }
        prev = t;
    }
    Ok(())
}

/// Uniform time grid `0, dt, 2 dt, …` up to and including `t_end_s` (the last point is
/// `t_end_s` itself when it is not a multiple of `dt`).
///
/// # Errors
/// [`AnalyticalError::InvalidParameter`] unless `t_end_s ≥ 0` and `dt_s > 0` (both finite).
pub fn time_grid(t_end_s: f64, dt_s: f64) -> Result<Vec<f64>> {
    check_non_negative("t_end_s", t_end_s)?;
    check_positive("dt_s", dt_s)?;
    let n = (t_end_s / dt_s + 1e-9).floor() as usize;
    let mut out: Vec<f64> = (0..=n).map(|i| i as f64 * dt_s).collect();
    if let Some(&last) = out.last() {
        if t_end_s - last > 1e-9 * dt_s {
            out.push(t_end_s);
        }
    }
    Ok(out)
}
