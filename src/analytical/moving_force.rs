//! Constant forces crossing a simply supported Euler–Bernoulli beam at constant speed.
//!
//! Sources: L. Frýba, *Vibration of Solids and Structures under Moving Loads*, 3rd ed., Thomas
//! Telford 1999, ch. 1 (eqs. 1.29–1.33: the printed series implemented by
//! [`fryba_single_force_deflection_m`]); for trains of loads Frýba, *Dynamics of Railway
//! Bridges*, 1996, and Yang, Yau & Hsu, Eng. Struct. 19 (1997) 936 (resonance f₁d/n and
//! cancellation 2f₁L/(2i − 1) speeds).
//!
//! # General solution ([`moving_forces_response`])
//!
//! Force k (load P_k, offset o_k behind the first force) enters at t_k = o_k/c and leaves at
//! t_k + L/c. While it is on the span it drives mode j with F_k sin(Ω_j (t − t_k)),
//! F_k = 2P_k/(mL), Ω_j = jπc/L. Between two consecutive entry/exit events the set of forces
//! on the span is fixed, so the modal load is *one* harmonic of frequency Ω_j; the modal state
//! is carried **exactly** from event to event with the closed-form SDOF response (`sdof.rs`,
//! resonance-safe φ₁ form), and every output time is evaluated exactly from the last event
//! state. There is no time stepping: the cost is O(modes × (forces² + times)) and the result
//! is exact to rounding for each mode (the only approximation is truncation to `n_modes`).
//! After the last force leaves the span the modes vibrate freely for as long as the output
//! times ask.

use super::beam::BeamProps;
use super::sdof::Sdof;
use super::{
    check_ascending, check_finite, check_non_negative, check_positive, AnalyticalError, Peak,
    Result,
};
use std::f64::consts::PI;

/// One constant force of a train.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MovingForce {
    /// Distance behind the first force \[m\], ≥ 0 (the first force has offset 0 and enters the
    /// span at t = 0).
    pub offset_m: f64,
    /// Force \[N\], positive downward.
    pub load_n: f64,
}

impl MovingForce {
    /// A force `load_n` \[N\] at `offset_m` \[m\] behind the first force.
    #[must_use]
    pub const fn new(offset_m: f64, load_n: f64) -> Self {
        Self { offset_m, load_n }
    }
}

/// Modal damping of the beam.
#[derive(Debug, Clone, PartialEq)]
pub enum ModalDamping {
    /// ξ_j = 0.
    Undamped,
    /// The same ratio ξ in every mode (e.g. 0.02).
    Uniform(f64),
    /// ξ_j given per mode (`ratios[j − 1]`); modes beyond the list are undamped.
    PerMode(Vec<f64>),
    /// Frýba's viscous damping 2μω_b ẇ: ξ_j = β/j², with β = ω_b/ω₁ the damping parameter.
    Fryba {
        /// Damping parameter β = ω_b/ω₁ (≥ 0).
        beta: f64,
    },
    /// Rayleigh damping C = αM + βK: ξ_j = α/(2ω_j) + βω_j/2.
    Rayleigh {
        /// Mass-proportional coefficient α \[1/s\] (≥ 0).
        mass_coeff_per_s: f64,
        /// Stiffness-proportional coefficient β \[s\] (≥ 0).
        stiffness_coeff_s: f64,
    },
}

impl ModalDamping {
    /// Rayleigh coefficients giving ratio ξ₁ at ω₁ and ξ₂ at ω₂ (Clough & Penzien eq. 12-35);
    /// requires 0 < ω₁ < ω₂.
    ///
    /// # Errors
    /// [`AnalyticalError::InvalidParameter`] for non-positive or equal frequencies.
    pub fn rayleigh_from_two_modes(
        omega1_rad_per_s: f64,
        xi1: f64,
        omega2_rad_per_s: f64,
        xi2: f64,
    ) -> Result<Self> {
        check_positive("omega1_rad_per_s", omega1_rad_per_s)?;
        check_positive("omega2_rad_per_s", omega2_rad_per_s)?;
        if omega2_rad_per_s <= omega1_rad_per_s {
            return Err(AnalyticalError::InvalidParameter {
                name: "omega2_rad_per_s",
                value: omega2_rad_per_s,
                expected: "> omega1_rad_per_s",
            });
        }
        let (w1, w2) = (omega1_rad_per_s, omega2_rad_per_s);
        let den = w2 * w2 - w1 * w1;
        let stiffness = 2.0 * (xi2 * w2 - xi1 * w1) / den;
        let mass = 2.0 * w1 * w2 * (xi1 * w2 - xi2 * w1) / den;
        Ok(Self::Rayleigh {
            mass_coeff_per_s: mass,
            stiffness_coeff_s: stiffness,
        })
    }

    /// Damping ratio ξ_j of mode `mode` (1-based) of `beam`.
    #[must_use]
    pub fn ratio(&self, beam: &BeamProps, mode: usize) -> f64 {
        match self {
            Self::Undamped => 0.0,
            Self::Uniform(xi) => *xi,
            Self::PerMode(v) => v.get(mode.wrapping_sub(1)).copied().unwrap_or(0.0),
            Self::Fryba { beta } => beta / (mode as f64).powi(2),
            Self::Rayleigh {
                mass_coeff_per_s,
                stiffness_coeff_s,
            } => {
                let w = beam.circular_frequency_rad_per_s(mode);
                mass_coeff_per_s / (2.0 * w) + stiffness_coeff_s * w / 2.0
            }
        }
    }

    /// Checks that every coefficient is finite and ≥ 0.
    ///
    /// # Errors
    /// [`AnalyticalError::InvalidParameter`] / [`AnalyticalError::InvalidListEntry`].
    pub fn validate(&self) -> Result<()> {
        match self {
            Self::Undamped => Ok(()),
            Self::Uniform(xi) => check_non_negative("damping_ratio", *xi),
            Self::PerMode(v) => {
                for (index, &xi) in v.iter().enumerate() {
                    if !(xi.is_finite() && xi >= 0.0) {
                        return Err(AnalyticalError::InvalidListEntry {
                            list: "damping_ratios",
                            index,
                            value: xi,
                            expected: "finite and >= 0",
                        });
                    }
                }
                Ok(())
            }
            Self::Fryba { beta } => check_non_negative("beta", *beta),
            Self::Rayleigh {
                mass_coeff_per_s,
                stiffness_coeff_s,
            } => {
                check_non_negative("mass_coeff_per_s", *mass_coeff_per_s)?;
                check_non_negative("stiffness_coeff_s", *stiffness_coeff_s)
            }
        }
    }
}

/// Modal coordinate and velocity of one mode at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModalState {
    /// Mode number j (1-based).
    pub mode: usize,
    /// Circular frequency ω_j \[rad/s\].
    pub omega_rad_per_s: f64,
    /// Damping ratio ξ_j.
    pub damping_ratio: f64,
    /// Modal displacement q_j \[m\] (midspan deflection of this mode is q_j sin(jπ/2)).
    pub displacement_m: f64,
    /// Modal velocity q̇_j \[m/s\].
    pub velocity_m_per_s: f64,
}

impl ModalState {
    /// Amplitude \[m\] of the free vibration this state leaves (valid once no force is on the
    /// span): √(q² + ((q̇ + ξωq)/ω_d)²) for ξ < 1; for ξ ≥ 1 there is no oscillation and |q| is
    /// returned.
    #[must_use]
    pub fn free_vibration_amplitude_m(&self) -> f64 {
        let (w, xi) = (self.omega_rad_per_s, self.damping_ratio);
        if xi >= 1.0 {
            return self.displacement_m.abs();
        }
        let wd = w * (1.0 - xi * xi).sqrt();
        let b = (self.velocity_m_per_s + xi * w * self.displacement_m) / wd;
        self.displacement_m.hypot(b)
    }
}

/// Time histories of a moving-force response at one point.
#[derive(Debug, Clone, PartialEq)]
pub struct MovingForceResponse {
    /// Point of the beam where the response is taken \[m\].
    pub x_m: f64,
    /// Output times \[s\] (as requested).
    pub times_s: Vec<f64>,
    /// Deflection w(x, t) \[m\], positive downward.
    pub displacement_m: Vec<f64>,
    /// Acceleration ẅ(x, t) \[m/s²\], positive downward (truncated modal sum; converges slowly
    /// with the number of modes under point forces).
    pub acceleration_m_per_s2: Vec<f64>,
    /// Largest downward deflection on the output grid.
    pub max_displacement: Peak,
}

/// Per-mode constants of the exact solution.
struct ModeSetup {
    phi_x: f64,
    sdof: Sdof,
    big_omega: f64,
    mode: usize,
}

fn validate_case(
    beam: &BeamProps,
    forces: &[MovingForce],
    speed_m_per_s: f64,
    damping: &ModalDamping,
    n_modes: usize,
) -> Result<()> {
    beam.validate()?;
    check_positive("speed_m_per_s", speed_m_per_s)?;
    damping.validate()?;
    if n_modes == 0 {
        return Err(AnalyticalError::InvalidParameter {
            name: "n_modes",
            value: 0.0,
            expected: ">= 1",
        });
    }
    for (index, f) in forces.iter().enumerate() {
        if !(f.offset_m.is_finite() && f.offset_m >= 0.0) {
            return Err(AnalyticalError::InvalidListEntry {
                list: "forces.offset_m",
                index,
                value: f.offset_m,
                expected: "finite and >= 0",
            });
        }
        if !f.load_n.is_finite() {
            return Err(AnalyticalError::InvalidListEntry {
                list: "forces.load_n",
                index,
                value: f.load_n,
                expected: "finite",
            });
        }
    }
    Ok(())
}

/// Exact modal histories: calls `sink(mode_setup, time_index, q, q̇, q̈)` for every mode and
/// every time. `times` must be validated ascending.
#[allow(clippy::too_many_arguments)]
fn march_modes(
    beam: &BeamProps,
    forces: &[MovingForce],
    speed: f64,
    damping: &ModalDamping,
    n_modes: usize,
    x_m: f64,
    times: &[f64],
    mut sink: impl FnMut(&ModeSetup, usize, f64, f64, f64),
) {
    let l = beam.span_m;
    let crossing = l / speed;
    let scale = 2.0 / (beam.mass_per_length_kg_per_m * l);
    // Events sorted by time: (time, force index, entering?). Exits sort before entries at
    // equal times; it does not matter for the result because a force enters and leaves with
    // zero modal load (sin 0 = sin jπ = 0).
    let mut events: Vec<(f64, usize, bool)> = forces
        .iter()
        .enumerate()
        .flat_map(|(k, f)| {
            let t_in = f.offset_m / speed;
            [(t_in, k, true), (t_in + crossing, k, false)]
        })
        .collect();
    events.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.2.cmp(&b.2)));
    let entry: Vec<f64> = forces.iter().map(|f| f.offset_m / speed).collect();
    let mut active = vec![false; forces.len()];
    for mode in 1..=n_modes {
        let setup = ModeSetup {
            phi_x: beam.mode_shape(mode, x_m),
            sdof: Sdof {
                omega: beam.circular_frequency_rad_per_s(mode),
                xi: damping.ratio(beam, mode),
            },
            big_omega: mode as f64 * PI * speed / l,
            mode,
        };
        active.iter_mut().for_each(|a| *a = false);
        // Anchor: exact state at the last event, with the local harmonic load
        // fs sin(Ω s) + fc cos(Ω s), s = t − t_anchor.
        let (mut t_a, mut q_a, mut v_a, mut fs, mut fc) = (0.0_f64, 0.0, 0.0, 0.0, 0.0);
        let mut ev = 0;
        for (it, &t) in times.iter().enumerate() {
            while ev < events.len() && events[ev].0 <= t {
                let (te, k, entering) = events[ev];
                if te > t_a {
                    let (q, v, _) =
                        setup
                            .sdof
                            .propagate(q_a, v_a, setup.big_omega, fs, fc, te - t_a);
                    (t_a, q_a, v_a) = (te, q, v);
                }
                active[k] = entering;
                // Recompute the local load from the active set (no running sums, no drift).
                (fs, fc) = (0.0, 0.0);
                for (kk, on) in active.iter().enumerate() {
                    if *on {
                        let f = scale * forces[kk].load_n;
                        let (sn, cs) = (setup.big_omega * (t_a - entry[kk])).sin_cos();
                        fs += f * cs;
                        fc += f * sn;
                    }
                }
                ev += 1;
            }
            if t <= 0.0 && ev == 0 {
                sink(&setup, it, 0.0, 0.0, 0.0);
                continue;
            }
            let (q, v, a) = setup
                .sdof
                .propagate(q_a, v_a, setup.big_omega, fs, fc, t - t_a);
            sink(&setup, it, q, v, a);
        }
    }
}

/// Exact modal response of a beam to a train of constant forces moving at constant speed.
///
/// Returns the deflection and acceleration at `x_m` at every time of `times_s` (ascending,
/// any values; before the first force enters at t = 0 the beam is at rest, after the last
/// one leaves at (max offset + L)/c it vibrates freely), using modes 1..=`n_modes`. See the
/// module docs for the method (exact per-mode piecewise solution, no time stepping).
///
/// # Errors
/// [`AnalyticalError`] for an invalid beam, speed ≤ 0, invalid damping, `n_modes = 0`, a
/// negative offset, or times not ascending.
pub fn moving_forces_response(
    beam: &BeamProps,
    forces: &[MovingForce],
    speed_m_per_s: f64,
    damping: &ModalDamping,
    n_modes: usize,
    x_m: f64,
    times_s: &[f64],
) -> Result<MovingForceResponse> {
    validate_case(beam, forces, speed_m_per_s, damping, n_modes)?;
    check_finite("x_m", x_m)?;
    check_ascending("times_s", times_s)?;
    let mut disp = vec![0.0; times_s.len()];
    let mut acc = vec![0.0; times_s.len()];
    march_modes(
        beam,
        forces,
        speed_m_per_s,
        damping,
        n_modes,
        x_m,
        times_s,
        |m, it, q, _v, a| {
            disp[it] += m.phi_x * q;
            acc[it] += m.phi_x * a;
        },
    );
    let max_displacement = Peak::max_of(times_s, &disp).unwrap_or(Peak {
        value: 0.0,
        time_s: 0.0,
    });
    Ok(MovingForceResponse {
        x_m,
        times_s: times_s.to_vec(),
        displacement_m: disp,
        acceleration_m_per_s2: acc,
        max_displacement,
    })
}

/// Exact modal states (q_j, q̇_j), j = 1..=`n_modes`, at time `t_s` (e.g. when the last force
/// leaves, to read the residual free-vibration amplitude).
///
/// # Errors
/// As [`moving_forces_response`].
pub fn moving_forces_modal_states(
    beam: &BeamProps,
    forces: &[MovingForce],
    speed_m_per_s: f64,
    damping: &ModalDamping,
    n_modes: usize,
    t_s: f64,
) -> Result<Vec<ModalState>> {
    validate_case(beam, forces, speed_m_per_s, damping, n_modes)?;
    check_finite("t_s", t_s)?;
    let mut out = Vec::with_capacity(n_modes);
    march_modes(
        beam,
        forces,
        speed_m_per_s,
        damping,
        n_modes,
        0.5 * beam.span_m,
        &[t_s],
        |m, _, q, v, _| {
            out.push(ModalState {
                mode: m.mode,
                omega_rad_per_s: m.sdof.omega,
                damping_ratio: m.sdof.xi,
                displacement_m: q,
                velocity_m_per_s: v,
            });
        },
    );
    Ok(out)
}

/// Largest downward deflection at `x_m` over 0 ≤ t ≤ `t_end_s`, located to ~1e-10 s.
///
/// Method: the exact solution is sampled every T₁/1000 (T₁ the fundamental period), then
/// every sampled local maximum within 1e-3 relative of the best is refined by golden-section
/// search on its two neighbouring intervals, evaluating the exact solution at every trial
/// point. The sampling resolves every mode up to j ≈ 10 with ≥ 10 points per period; the
/// free-vibration ripple of higher symmetric modes is ≲ α·v0/j⁵ (< 1e-6·v0 for j ≥ 15), which
/// bounds how far a golden-section step can be misled by a ripple inside the bracket.
///
/// # Errors
/// As [`moving_forces_response`], plus `t_end_s` must be finite and ≥ 0.
pub fn moving_force_peak(
    beam: &BeamProps,
    forces: &[MovingForce],
    speed_m_per_s: f64,
    damping: &ModalDamping,
    n_modes: usize,
    x_m: f64,
    t_end_s: f64,
) -> Result<Peak> {
    validate_case(beam, forces, speed_m_per_s, damping, n_modes)?;
    check_non_negative("t_end_s", t_end_s)?;
    let dt = 1.0 / (1000.0 * beam.natural_frequency_hz(1));
    let times = super::time_grid(t_end_s, dt)?;
    let r = moving_forces_response(beam, forces, speed_m_per_s, damping, n_modes, x_m, &times)?;
    let w = &r.displacement_m;
    let best = r.max_displacement.value;
    let eval = |t: f64| -> f64 {
        let mut s = 0.0;
        march_modes(
            beam,
            forces,
            speed_m_per_s,
            damping,
            n_modes,
            x_m,
            &[t],
            |m, _, q, _, _| s += m.phi_x * q,
        );
        s
    };
    let mut peak = r.max_displacement;
    let threshold = best - 1e-3 * best.abs();
    for i in 0..w.len() {
        let left = if i > 0 { w[i - 1] } else { f64::NEG_INFINITY };
        let right = if i + 1 < w.len() {
            w[i + 1]
        } else {
            f64::NEG_INFINITY
        };
        if w[i] >= threshold && w[i] >= left && w[i] >= right {
            let a = times[i.saturating_sub(1)];
            let b = times[(i + 1).min(times.len() - 1)];
            let (t, v) = crate::numeric::golden_max(&eval, a, b, 1e-11);
            if v > peak.value {
                peak = Peak {
                    value: v,
                    time_s: t,
                };
            }
        }
    }
    Ok(peak)
}

/// Frýba's printed closed-form series for one force P crossing the span at speed c with
/// Frýba's viscous damping parameter β = ω_b/ω₁ (ξ_j = β/j²), at point `x_m` and time `t_s`.
///
/// For 0 ≤ t ≤ l/c this is Frýba (1999) eq. 1.31 term by term, as reproduced in
/// benchmarks.md §1.1:
///
/// ```text
/// v(x,t) = v0 Σ_j 1/(j²[j²(j²−α²)² + 4α²β²]) · { j²(j²−α²) sin(jωt)
///          − jα[j²(j²−α²) − 2β²]/√(j⁴−β²) · e^{−ω_b t} sin(ω'_j t)
///          − 2jαβ [cos(jωt) − e^{−ω_b t} cos(ω'_j t)] } · sin(jπx/l)
/// ```
///
/// with v0 = 2Pl³/(π⁴EJ), ω = πc/l, α = ω/ω₁, ω'_j = ω₁√(j⁴ − β²). For t > l/c every mode
/// vibrates freely from its state at l/c (the velocity there is the term-by-term derivative
/// of the series); for t < 0 the result is 0.
///
/// # Errors
/// [`AnalyticalError::InvalidParameter`] for an invalid beam, speed ≤ 0, β outside [0, 1),
/// `n_modes = 0` or non-finite x, t, P; [`AnalyticalError::SingularClosedForm`] when α = j
/// and β = 0 for some mode j (the printed form is 0/0 there; its limit is what
/// [`moving_forces_response`] returns).
pub fn fryba_single_force_deflection_m(
    beam: &BeamProps,
    load_n: f64,
    speed_m_per_s: f64,
    beta: f64,
    n_modes: usize,
    x_m: f64,
    t_s: f64,
) -> Result<f64> {
    beam.validate()?;
    check_finite("load_n", load_n)?;
    check_positive("speed_m_per_s", speed_m_per_s)?;
    check_finite("x_m", x_m)?;
    check_finite("t_s", t_s)?;
    if !(beta.is_finite() && (0.0..1.0).contains(&beta)) {
        return Err(AnalyticalError::InvalidParameter {
            name: "beta",
            value: beta,
            expected: "0 <= beta < 1 (first mode underdamped)",
        });
    }
    if n_modes == 0 {
        return Err(AnalyticalError::InvalidParameter {
            name: "n_modes",
            value: 0.0,
            expected: ">= 1",
        });
    }
    if t_s <= 0.0 {
        return Ok(0.0);
    }
    let l = beam.span_m;
    let ei = beam.flexural_rigidity_n_m2;
    let v0 = 2.0 * load_n * l.powi(3) / (PI.powi(4) * ei);
    let w1 = beam.circular_frequency_rad_per_s(1);
    let omega = PI * speed_m_per_s / l;
    let alpha = omega / w1;
    let wb = beta * w1;
    let t_exit = l / speed_m_per_s;
    let tau = t_s.min(t_exit);
    let mut sum = 0.0;
    for j in 1..=n_modes {
        let jf = j as f64;
        let j2 = jf * jf;
        let den = j2 * (j2 * (j2 - alpha * alpha).powi(2) + 4.0 * alpha * alpha * beta * beta);
        if den == 0.0 {
            return Err(AnalyticalError::SingularClosedForm {
                mode: j,
                reason: "alpha = j with beta = 0 (resonant 0/0 in the printed series)",
            });
        }
        let rj = (j2 * j2 - beta * beta).sqrt();
        let wdj = w1 * rj;
        let c1 = j2 * (j2 - alpha * alpha);
        let c2 = -jf * alpha * (j2 * (j2 - alpha * alpha) - 2.0 * beta * beta) / rj;
        let c3 = -2.0 * jf * alpha * beta;
        let jw = jf * omega;
        let e = (-wb * tau).exp();
        let (sj, cj) = (jw * tau).sin_cos();
        let (sd, cd) = (wdj * tau).sin_cos();
        let k = v0 / den;
        let mut q = k * (c1 * sj + c2 * e * sd + c3 * (cj - e * cd));
        if t_s > t_exit {
            let qd = k
                * (c1 * jw * cj
                    + c2 * e * (wdj * cd - wb * sd)
                    + c3 * (-jw * sj + e * (wb * cd + wdj * sd)));
            let sdof = Sdof {
                omega: beam.circular_frequency_rad_per_s(j),
                xi: beta / j2,
            };
            q = sdof.free_response(q, qd, t_s - t_exit).0;
        }
        sum += q * beam.mode_shape(j, x_m);
    }
    Ok(sum)
}
