//! Time integration and the static reference.
//!
//! * [`Newmark`]: the Newmark-β parameters and their integration constants.
//! * [`moving_force`]: constant axle forces crossing the structure.
//! * [`static_ref`]: the exact maximum static midspan deflection of a train (influence line),
//!   the `d_sta` of the impact factor (seed Eq. 15).

pub mod coupled;
pub mod moving_force;
pub mod profile;
pub mod record;
pub mod static_ref;
pub mod track_start;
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

/// Length over which an irregular run's train meets the irregularity, m: the long-wave part
/// of the profile is faded in with a raised cosine (`w = ½(1 − cos πs/L)`) over this length,
/// ending [`irregularity_full_from_m`]; from there on it is applied unchanged to the end of
/// the run, with no fade-out. The train starts in static equilibrium on smooth rigid ground
/// at the start of the fade ([`lead_in_m`]). Why a long fade: a fade-in over a few metres is
/// a short ramp of the long waves (the FRA band reaches 304.8 m, amplitudes of centimetres),
/// a transient the carbody carries for seconds. Over 60 m the ramp's curvature,
/// ≈ A·π²/(2·60²) = 1.4e-3·A per m², is of the order of the 300 m wave's own
/// (A·(2π/300)² = 4.4e-4·A).
pub const IRREGULARITY_LEAD_IN_M: f64 = 60.0;

/// Time the vehicles run over the full irregularity before the first comfort window opens, s
/// ([`irregularity_full_from_m`]). Why: the start of the profile is a transient that the
/// carbody (≈ 1 Hz, ζ ≈ 0.2: decay time 1/(ζω) ≈ 0.8 s on the seed coach) carries for
/// seconds; with the fade ending at a fixed distance, a comfort value depended on how much
/// track was modelled and how fast the train ran (Wz moved by 3–6 % when the approach
/// doubled, issue 24). After 3 s (≈ 3.7 decay times) the start has faded to a few per cent of
/// itself; measured on IR-25.28, R6, class 6, seeds 1 and 3, 30–85 m/s: approach 30 → 60 →
/// 120 m moves Wz by at most 0.93 % (test `wz_does_not_follow_the_modelled_approach`), and over
/// 72 cases of the three seed spans by at most 2.4 % (`docs/model.md` §13.8). The steps before the
/// first wheel reaches the modelled track cost a fraction of a coupled step (the structure is
/// at rest and unloaded; [`coupled::CoupledSystem`] advances the vehicles alone).
pub const IRREGULARITY_SETTLE_S: f64 = 3.0;

/// Where the irregularity of a run at `speed_m_per_s` is complete, m (x from the entry
/// bearing): [`IRREGULARITY_SETTLE_S`] of travel before the first comfort window opens
/// ([`crate::metrics::COMFORT_WINDOW_EXTENSION_M`] before the entry bearing), and never after
/// `x0`, the start of the running beam (so that every wheel meets the whole profile on the
/// modelled track). Independent of the modelled approach wherever the approach is shorter
/// than that distance.
#[must_use]
pub fn irregularity_full_from_m(x0: f64, speed_m_per_s: f64) -> f64 {
    x0.min(-(crate::metrics::COMFORT_WINDOW_EXTENSION_M + speed_m_per_s * IRREGULARITY_SETTLE_S))
}

/// The lead-in a run at `speed_m_per_s` starts its train with, m before `x0`, the start of
/// the running beam: for a coupled (vehicle) model on an irregular rail, the fade
/// [`IRREGULARITY_LEAD_IN_M`] before [`irregularity_full_from_m`]; else none. The one place
/// that decides it, for the runs (`assess`, `simulate`) and their resource estimate.
#[must_use]
pub fn lead_in_m(coupled: bool, irregular: bool, x0: f64, speed_m_per_s: f64) -> f64 {
    if coupled && irregular {
        IRREGULARITY_LEAD_IN_M + (x0 - irregularity_full_from_m(x0, speed_m_per_s))
    } else {
        0.0
    }
}

/// Wavelength at which the irregularity is split for the lead-in, m: the waves at least this
/// long are faded in over the lead-in on rigid ground, the shorter ones over the first
/// [`crate::fe::TRANSITION_LENGTH_M`] (10 m) of the modelled track. Why: on rigid ground a
/// wheel meets the profile through its contact spring alone (≈ 2.5e9 N/m, no rail or pad
/// compliance), so the short waves there load and unload it far more than any track would
/// (measured: unloading ratios of 0.7 and contact loss at 85 m/s on the lead-in, against 0.4
/// on the track); the long waves, which the carbody carries for seconds, it follows
/// quasi-statically, as on the track. A raised-cosine fade-in over 10 m of waves shorter than
/// 10 m is gradual and leaves no transient of note. The split is a device of the start of the
/// run; the profile a wheel meets on the modelled track is the whole sample.
pub const IRREGULARITY_SPLIT_WAVELENGTH_M: f64 = 10.0;

/// Samples per period of the highest frequency that matters, in the time-step rule
/// ([`time_step_for`]). Newmark's average-acceleration rule errs on a period by about
/// (ω·dt)²/12, 0.8 % at 20 samples a period; measured on the seed study's 19.4 m span at
/// 70 m/s (f_cut = f3 = 90.7 Hz), the filtered deck acceleration moves by 6.3 % from
/// dt = 1 ms (11 samples) to 0.5 ms and by 0.7 % from 0.5 to 0.25 ms (22 → 44 samples).
pub const SAMPLES_PER_PERIOD: f64 = 20.0;

/// The time step of one run (issue 24/29 time-step rule; `docs/model.md` §8):
/// `dt = dt_max / k`, k the smallest integer with `dt ≤ 1/(N·f_max)`, N =
/// [`SAMPLES_PER_PERIOD`], where `f_max` is the highest frequency that matters at that
/// speed: the EN 1990 A2 deck filter's cut-off `f_cut` = max(30 Hz, 1.5·f1, f3) (the deck
/// acceleration is evaluated up to it), and with an irregularity the frequency at which the
/// shortest wavelength passes the wheels, `v/λ_min`. Vehicle modes (bodies ≤ 10 Hz; the
/// wheelset on its contact spring near 1 kHz, which Newmark integrates stably and which the
/// 1.524 m irregularity band excites little: the minimum contact force moved 0.4 % from 1 to
/// 0.5 ms in the same run) do not enter. `dt_max` is the inventory's `[analysis] dt_s` (an
/// upper bound) and integer division keeps dt an exact fraction of it. Returns `(dt, k, f_max)`.
#[must_use]
pub fn time_step_for(
    dt_max_s: f64,
    f_cut_hz: f64,
    speed_m_per_s: f64,
    lambda_min_m: Option<f64>,
) -> (f64, u32, f64) {
    let f_max = lambda_min_m.map_or(f_cut_hz, |l| f_cut_hz.max(speed_m_per_s / l));
    let k = (dt_max_s * SAMPLES_PER_PERIOD * f_max - 1e-9)
        .ceil()
        .max(1.0);
    // Bounded by the inventory's limits (dt ≥ 1e-6 s): k ≤ 50,000 for any dt_max ≤ 0.05 s.
    let k = k.min(50_000.0) as u32;
    (dt_max_s / f64::from(k), k, f_max)
}

#[cfg(test)]
mod time_step_tests {
    use super::*;

    /// The seed spans: f_cut = f3 = 90.7, 70.9, 58.3 Hz → 1/(20·f) = 0.55, 0.71, 0.86 ms →
    /// 1 ms / 2 for all three. A span with f_cut = 30 Hz at 100 m/s over 1.524 m waves:
    /// 65.6 Hz → 0.76 ms → 1 ms / 2; at 20 m/s (13 Hz) the cut-off governs: 1/(20·30 Hz) =
    /// 1.67 ms ≥ 1 ms → 1 ms.
    #[test]
    fn the_rule_by_hand() {
        for f in [90.67, 70.91, 58.32] {
            assert_eq!(time_step_for(1e-3, f, 40.0, Some(1.524)).1, 2);
        }
        assert_eq!(
            time_step_for(1e-3, 30.0, 20.0, Some(1.524)),
            (1e-3, 1, 30.0)
        );
        let (dt, k, f) = time_step_for(1e-3, 30.0, 100.0, Some(1.524));
        assert!((f - 100.0 / 1.524).abs() < 1e-12);
        assert_eq!((k, dt), (2, 5e-4));
        // 20 samples a period exactly: no extra halving for rounding.
        assert_eq!(time_step_for(1e-3, 50.0, 1.0, None).1, 1);
        assert_eq!(time_step_for(1e-3, 50.01, 1.0, None).1, 2);
        // Without irregularity the speed does not matter.
        assert_eq!(time_step_for(1e-3, 40.0, 300.0, None).1, 1);
    }
}
