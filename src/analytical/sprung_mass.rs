//! Sprung masses crossing a simply supported beam: modal Galerkin reference for
//! vehicle–bridge interaction (VBI).
//!
//! Sources: Biggs, *Introduction to Structural Dynamics*, 1964, §8.7 (one-mode sprung mass);
//! Yang & Yau, J. Struct. Eng. 123(11) (1997) 1512 (the L = 25 m example); Cantero, VBI-2D,
//! `Documents/Derivation of beam and 1-DOF moving vehicle coupled formulation.pdf` and
//! `V01_Analytical_Verification_Examples.m` (github.com/DanielCanteroNTNU/VBI-2D).
//!
//! # Model
//!
//! Downward positive. Beam w(x,t) = Σ_{j≤N} q_j(t) sin(jπx/L). Axle k (mass M_k, spring k_k,
//! damper c_k) is at x_k(t) = s(t) − o_k, with the lead position
//! s(t) = x₀ + v t + a t²/2 (clamped at the stop when braking: ṡ = max(v + a t, 0)). The
//! running surface has an elevation r(x) (**upward positive**: a bump or a ramp rise is
//! positive), so the contact point moves down by u_k = w(x_k) − r(x_k) on the span and by
//! −r(x_k) on the rigid ground beyond it. With y_k the mass displacement from its static
//! equilibrium on the undeformed smooth track:
//!
//! ```text
//! M_k ÿ_k + c_k (ẏ_k − u̇_k) + k_k (y_k − u_k) = 0
//! q̈_j + 2ξ_jω_j q̇_j + ω_j² q_j = (2/(mL)) Σ_{k on span} P_k φ_j(x_k),
//! P_k = M_k g + k_k (y_k − u_k) + c_k (ẏ_k − u̇_k)          (contact force, downward on beam)
//! u̇_k = Σ_j (q̇_j φ_j(x_k) + q_j φ_j'(x_k) ṡ) − r'(x_k) ṡ
//! ```
//!
//! Contact is bilateral (the linear model of both sources; P_k < 0 is not flagged).
//! Cantero's script writes the same equations upward positive with the profile h entering as
//! k_V h + c_V ḣ, i.e. h = r here.
//!
//! **Initial state** (t = 0): the static equilibrium of the N-mode model with every axle at
//! its start position (beam statically deflected by the axles already on the span, springs at
//! their static compression: y_k = u_k, q̇ = 0, ẏ_k = u̇_k so the dampers start unloaded).
//!
//! **Integration**: [`DormandPrince54`] at `rtol` (default 1e-10), absolute tolerance
//! rtol × (static midspan deflection of the axles) for displacements and × ω₁ for
//! velocities, restarted at every time at which an axle passes a support or a profile kink
//! (the right-hand side is not smooth there), landing exactly on every output time.

use super::beam::{quadratic_roots, BeamProps};
use super::moving_force::ModalDamping;
use super::ode::{DormandPrince54, OdeStats, OdeTolerances};
use super::{
    check_ascending, check_finite, check_non_negative, check_positive, AnalyticalError, Peak,
    Result,
};
use std::f64::consts::PI;
use std::fmt;
use std::sync::Arc;

/// One sprung mass (a single-DOF vehicle).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SprungMass {
    /// Sprung mass M_v \[kg\], > 0.
    pub mass_kg: f64,
    /// Suspension stiffness k_v \[N/m\], > 0.
    pub stiffness_n_per_m: f64,
    /// Suspension damping c_v \[N·s/m\], ≥ 0.
    pub damping_n_s_per_m: f64,
}

/// A sprung mass of a train at a fixed distance behind the lead axle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrainAxle {
    /// Distance behind the lead axle \[m\], ≥ 0.
    pub offset_m: f64,
    /// The sprung mass.
    pub vehicle: SprungMass,
}

/// Elevation r(x) of the running surface, upward positive (a bump is positive), defined
/// along the whole line (on and off the span).
#[derive(Clone)]
pub enum Irregularity {
    /// r ≡ 0.
    Smooth,
    /// r = 0 for x ≤ `start_m`, rising linearly to `rise_m` at `end_m`, `rise_m` beyond
    /// (Cantero's RampOn: start L/3, end L/2, rise 0.01 m).
    Ramp {
        /// Start of the ramp \[m\].
        start_m: f64,
        /// End of the ramp \[m\], > `start_m`.
        end_m: f64,
        /// Elevation gained over the ramp \[m\] (upward positive).
        rise_m: f64,
    },
    /// Any profile: `elevation_and_slope(x) = (r(x), r'(x))`, with the positions where r or
    /// r' is not smooth (the integrator restarts there).
    Profile {
        /// x ↦ (r \[m\], dr/dx \[-\]).
        elevation_and_slope: Arc<dyn Fn(f64) -> (f64, f64) + Send + Sync>,
        /// Kinks or jumps of r or r' \[m\].
        breakpoints_m: Vec<f64>,
    },
}

impl fmt::Debug for Irregularity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Smooth => write!(f, "Smooth"),
            Self::Ramp {
                start_m,
                end_m,
                rise_m,
            } => f
                .debug_struct("Ramp")
                .field("start_m", start_m)
                .field("end_m", end_m)
                .field("rise_m", rise_m)
                .finish(),
            Self::Profile { breakpoints_m, .. } => f
                .debug_struct("Profile")
                .field("breakpoints_m", breakpoints_m)
                .finish_non_exhaustive(),
        }
    }
}

impl Irregularity {
    /// (r(x), r'(x)).
    #[must_use]
    pub fn elevation_and_slope(&self, x_m: f64) -> (f64, f64) {
        match self {
            Self::Smooth => (0.0, 0.0),
            Self::Ramp {
                start_m,
                end_m,
                rise_m,
            } => {
                if x_m <= *start_m {
                    (0.0, 0.0)
                } else if x_m >= *end_m {
                    (*rise_m, 0.0)
                } else {
                    let slope = rise_m / (end_m - start_m);
                    (slope * (x_m - start_m), slope)
                }
            }
            Self::Profile {
                elevation_and_slope,
                ..
            } => elevation_and_slope(x_m),
        }
    }

    fn breakpoints(&self) -> Vec<f64> {
        match self {
            Self::Smooth => Vec::new(),
            Self::Ramp { start_m, end_m, .. } => vec![*start_m, *end_m],
            Self::Profile { breakpoints_m, .. } => breakpoints_m.clone(),
        }
    }

    fn validate(&self) -> Result<()> {
        match self {
            Self::Smooth => Ok(()),
            Self::Ramp {
                start_m,
                end_m,
                rise_m,
            } => {
                check_finite("ramp.start_m", *start_m)?;
                check_finite("ramp.rise_m", *rise_m)?;
                if !(end_m.is_finite() && end_m > start_m) {
                    return Err(AnalyticalError::InvalidParameter {
                        name: "ramp.end_m",
                        value: *end_m,
                        expected: "finite and > ramp.start_m",
                    });
                }
                Ok(())
            }
            Self::Profile { breakpoints_m, .. } => {
                for (index, &x) in breakpoints_m.iter().enumerate() {
                    if !x.is_finite() {
                        return Err(AnalyticalError::InvalidListEntry {
                            list: "breakpoints_m",
                            index,
                            value: x,
                            expected: "finite",
                        });
                    }
                }
                Ok(())
            }
        }
    }
}

/// How the vehicle (train) runs.
#[derive(Debug, Clone)]
pub struct VehicleRun {
    /// Lead-axle position at t = 0 \[m\] from the left support (negative: before the span).
    pub start_position_m: f64,
    /// Speed at t = 0 \[m/s\], ≥ 0.
    pub speed_m_per_s: f64,
    /// Constant acceleration \[m/s²\] (negative = braking; the vehicle stops and stays when
    /// the speed reaches 0).
    pub acceleration_m_per_s2: f64,
    /// Running-surface elevation.
    pub irregularity: Irregularity,
}

impl VehicleRun {
    /// Constant speed on a smooth surface from `start_position_m`.
    #[must_use]
    pub fn constant_speed(start_position_m: f64, speed_m_per_s: f64) -> Self {
        Self {
            start_position_m,
            speed_m_per_s,
            acceleration_m_per_s2: 0.0,
            irregularity: Irregularity::Smooth,
        }
    }
}

/// Numerical and modelling options.
#[derive(Debug, Clone)]
pub struct SprungMassOptions {
    /// Number of beam modes N ≥ 1 (default 50: midspan deflection converged to < 1e-5
    /// relative in the §2 and §4.1 benchmarks).
    pub n_modes: usize,
    /// Beam modal damping (default undamped, as both benchmark sources).
    pub beam_damping: ModalDamping,
    /// Gravitational acceleration \[m/s²\] (default 9.81, the value of Yang & Yau and of
    /// VBI-2D).
    pub gravity_m_per_s2: f64,
    /// Relative tolerance of the ODE integrator (default 1e-10).
    pub rtol: f64,
    /// Point where the beam response is taken \[m\] (default `None` = midspan).
    pub response_x_m: Option<f64>,
    /// Output times \[s\], ascending, ≥ 0, non-empty; the integration ends at the last one.
    pub output_times_s: Vec<f64>,
}

impl SprungMassOptions {
    /// Defaults (see each field) with the given output times.
    #[must_use]
    pub fn new(output_times_s: Vec<f64>) -> Self {
        Self {
            n_modes: 50,
            beam_damping: ModalDamping::Undamped,
            gravity_m_per_s2: 9.81,
            rtol: 1e-10,
            response_x_m: None,
            output_times_s,
        }
    }
}

/// Histories of one sprung mass.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleHistory {
    /// Axle position \[m\] from the left support.
    pub position_m: Vec<f64>,
    /// Mass displacement y \[m\] from static equilibrium, downward positive.
    pub displacement_m: Vec<f64>,
    /// Mass acceleration ÿ \[m/s²\], downward positive.
    pub acceleration_m_per_s2: Vec<f64>,
    /// Contact force P \[N\] (on the beam while on the span, on the ground otherwise).
    pub contact_force_n: Vec<f64>,
    /// Largest downward displacement.
    pub max_displacement: Peak,
    /// Largest |acceleration|.
    pub max_abs_acceleration: Peak,
}

/// Response of a train of sprung masses.
#[derive(Debug, Clone, PartialEq)]
pub struct SprungMassTrainResponse {
    /// Output times \[s\].
    pub times_s: Vec<f64>,
    /// Where the beam response is taken \[m\].
    pub x_m: f64,
    /// Beam deflection at `x_m` \[m\], downward positive.
    pub beam_displacement_m: Vec<f64>,
    /// Beam acceleration at `x_m` \[m/s²\], downward positive.
    pub beam_acceleration_m_per_s2: Vec<f64>,
    /// Largest downward beam deflection.
    pub max_beam_displacement: Peak,
    /// Largest |beam acceleration|.
    pub max_abs_beam_acceleration: Peak,
    /// One history per axle, in input order.
    pub vehicles: Vec<VehicleHistory>,
    /// Integrator work.
    pub stats: OdeStats,
}

/// Response of one sprung mass.
#[derive(Debug, Clone, PartialEq)]
pub struct SprungMassResponse {
    /// Output times \[s\].
    pub times_s: Vec<f64>,
    /// Where the beam response is taken \[m\].
    pub x_m: f64,
    /// Beam deflection at `x_m` \[m\], downward positive.
    pub beam_displacement_m: Vec<f64>,
    /// Beam acceleration at `x_m` \[m/s²\], downward positive.
    pub beam_acceleration_m_per_s2: Vec<f64>,
    /// Vehicle position \[m\].
    pub vehicle_position_m: Vec<f64>,
    /// Vehicle displacement \[m\] from static equilibrium, downward positive.
    pub vehicle_displacement_m: Vec<f64>,
    /// Vehicle acceleration \[m/s²\], downward positive.
    pub vehicle_acceleration_m_per_s2: Vec<f64>,
    /// Contact force \[N\].
    pub contact_force_n: Vec<f64>,
    /// Largest downward beam deflection.
    pub max_beam_displacement: Peak,
    /// Largest |beam acceleration|.
    pub max_abs_beam_acceleration: Peak,
    /// Largest downward vehicle displacement.
    pub max_vehicle_displacement: Peak,
    /// Largest |vehicle acceleration|.
    pub max_abs_vehicle_acceleration: Peak,
    /// Integrator work.
    pub stats: OdeStats,
}

/// The coupled first-order system.
struct System<'a> {
    span: f64,
    n: usize,
    axles: &'a [TrainAxle],
    run: &'a VehicleRun,
    omega2: Vec<f64>,
    two_xi_omega: Vec<f64>,
    scale: f64,
    g: f64,
    t_stop: f64,
}

struct Scratch {
    phi: Vec<f64>,
    dphi: Vec<f64>,
    generalized: Vec<f64>,
    contact: Vec<f64>,
}

impl Scratch {
    fn new(n: usize, nv: usize) -> Self {
        Self {
            phi: vec![0.0; n],
            dphi: vec![0.0; n],
            generalized: vec![0.0; n],
            contact: vec![0.0; nv],
        }
    }
}

impl System<'_> {
    /// Lead position and speed.
    fn kinematics(&self, t: f64) -> (f64, f64) {
        let (x0, v, a) = (
            self.run.start_position_m,
            self.run.speed_m_per_s,
            self.run.acceleration_m_per_s2,
        );
        let te = t.min(self.t_stop);
        (x0 + v * te + 0.5 * a * te * te, (v + a * te).max(0.0))
    }

    /// φ_j(x) and φ_j'(x) for j = 1..N by the angle-addition recurrence (one sin/cos pair).
    fn shapes(&self, x: f64, phi: &mut [f64], dphi: &mut [f64]) {
        let theta = PI * x / self.span;
        let (s1, c1) = theta.sin_cos();
        let (mut s, mut c) = (s1, c1);
        for j in 0..self.n {
            phi[j] = s;
            dphi[j] = (j + 1) as f64 * PI / self.span * c;
            (s, c) = (s * c1 + c * s1, c * c1 - s * s1);
        }
    }

    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64], sc: &mut Scratch) {
        let n = self.n;
        let nv = self.axles.len();
        let (q, rest) = y.split_at(n);
        let (qd, rest) = rest.split_at(n);
        let (yv, yvd) = rest.split_at(nv);
        let (s, sd) = self.kinematics(t);
        sc.generalized.iter_mut().for_each(|g| *g = 0.0);
        for (k, axle) in self.axles.iter().enumerate() {
            let x = s - axle.offset_m;
            let (r, rp) = self.run.irregularity.elevation_and_slope(x);
            let on_span = (0.0..=self.span).contains(&x);
            let (mut wc, mut wcd) = (0.0, 0.0);
            if on_span {
                self.shapes(x, &mut sc.phi, &mut sc.dphi);
                for j in 0..n {
                    wc += q[j] * sc.phi[j];
                    wcd += qd[j] * sc.phi[j] + q[j] * sc.dphi[j] * sd;
                }
            }
            let uc = wc - r;
            let ucd = wcd - rp * sd;
            let veh = axle.vehicle;
            let spring =
                veh.stiffness_n_per_m * (yv[k] - uc) + veh.damping_n_s_per_m * (yvd[k] - ucd);
            dy[2 * n + k] = yvd[k];
            dy[2 * n + nv + k] = -spring / veh.mass_kg;
            let p = veh.mass_kg * self.g + spring;
            sc.contact[k] = p;
            if on_span {
                for j in 0..n {
                    sc.generalized[j] += p * sc.phi[j];
                }
            }
        }
        for j in 0..n {
            dy[j] = qd[j];
            dy[n + j] = self.scale * sc.generalized[j]
                - self.two_xi_omega[j] * qd[j]
                - self.omega2[j] * q[j];
        }
    }
}

fn validate(
    beam: &BeamProps,
    axles: &[TrainAxle],
    run: &VehicleRun,
    opts: &SprungMassOptions,
) -> Result<()> {
    beam.validate()?;
    if axles.is_empty() {
        return Err(AnalyticalError::InvalidParameter {
            name: "axles.len()",
            value: 0.0,
            expected: ">= 1",
        });
    }
    for (index, a) in axles.iter().enumerate() {
        let bad = |list: &'static str, value: f64, expected: &'static str| {
            Err(AnalyticalError::InvalidListEntry {
                list,
                index,
                value,
                expected,
            })
        };
        let v = a.vehicle;
        if !(a.offset_m.is_finite() && a.offset_m >= 0.0) {
            return bad("axles.offset_m", a.offset_m, "finite and >= 0");
        }
        if !(v.mass_kg.is_finite() && v.mass_kg > 0.0) {
            return bad("axles.mass_kg", v.mass_kg, "finite and > 0");
        }
        if !(v.stiffness_n_per_m.is_finite() && v.stiffness_n_per_m > 0.0) {
            return bad(
                "axles.stiffness_n_per_m",
                v.stiffness_n_per_m,
                "finite and > 0",
            );
        }
        if !(v.damping_n_s_per_m.is_finite() && v.damping_n_s_per_m >= 0.0) {
            return bad(
                "axles.damping_n_s_per_m",
                v.damping_n_s_per_m,
                "finite and >= 0",
            );
        }
    }
    check_finite("start_position_m", run.start_position_m)?;
    check_non_negative("speed_m_per_s", run.speed_m_per_s)?;
    check_finite("acceleration_m_per_s2", run.acceleration_m_per_s2)?;
    run.irregularity.validate()?;
    if opts.n_modes == 0 {
        return Err(AnalyticalError::InvalidParameter {
            name: "n_modes",
            value: 0.0,
            expected: ">= 1",
        });
    }
    opts.beam_damping.validate()?;
    check_non_negative("gravity_m_per_s2", opts.gravity_m_per_s2)?;
    check_positive("rtol", opts.rtol)?;
    if let Some(x) = opts.response_x_m {
        check_finite("response_x_m", x)?;
    }
    check_ascending("output_times_s", &opts.output_times_s)?;
    match opts.output_times_s.first() {
        None => Err(AnalyticalError::InvalidParameter {
            name: "output_times_s.len()",
            value: 0.0,
            expected: ">= 1",
        }),
        Some(&t) if t < 0.0 => Err(AnalyticalError::InvalidListEntry {
            list: "output_times_s",
            index: 0,
            value: t,
            expected: ">= 0",
        }),
        Some(_) => Ok(()),
    }
}

/// Response of a train of independent sprung masses (see the module docs for the model).
///
/// # Errors
/// [`AnalyticalError`] for invalid input (naming the field), or
/// [`AnalyticalError::IntegrationFailed`] if the integrator cannot proceed.
pub fn sprung_mass_train_response(
    beam: &BeamProps,
    axles: &[TrainAxle],
    run: &VehicleRun,
    opts: &SprungMassOptions,
) -> Result<SprungMassTrainResponse> {
    validate(beam, axles, run, opts)?;
    let n = opts.n_modes;
    let nv = axles.len();
    let l = beam.span_m;
    let omega: Vec<f64> = (1..=n)
        .map(|j| beam.circular_frequency_rad_per_s(j))
        .collect();
    let t_stop = if run.acceleration_m_per_s2 < 0.0 {
        -run.speed_m_per_s / run.acceleration_m_per_s2
    } else {
        f64::INFINITY
    };
    let sys = System {
        span: l,
        n,
        axles,
        run,
        omega2: omega.iter().map(|w| w * w).collect(),
        two_xi_omega: (1..=n)
            .map(|j| 2.0 * opts.beam_damping.ratio(beam, j) * omega[j - 1])
            .collect(),
        scale: 2.0 / (beam.mass_per_length_kg_per_m * l),
        g: opts.gravity_m_per_s2,
        t_stop,
    };
    let dim = 2 * n + 2 * nv;

    // Static equilibrium at t = 0.
    let mut y = vec![0.0; dim];
    let mut sc = Scratch::new(n, nv);
    let (s0, sd0) = sys.kinematics(0.0);
    for axle in axles {
        let x = s0 - axle.offset_m;
        if (0.0..=l).contains(&x) {
            sys.shapes(x, &mut sc.phi, &mut sc.dphi);
            let load = sys.scale * axle.vehicle.mass_kg * sys.g;
            for ((qj, phi), w2) in y[..n].iter_mut().zip(&sc.phi).zip(&sys.omega2) {
                *qj += load * phi / w2;
            }
        }
    }
    for (k, axle) in axles.iter().enumerate() {
        let x = s0 - axle.offset_m;
        let (r, rp) = run.irregularity.elevation_and_slope(x);
        let (mut wc, mut wcd) = (0.0, 0.0);
        if (0.0..=l).contains(&x) {
            sys.shapes(x, &mut sc.phi, &mut sc.dphi);
            for ((qj, phi), dphi) in y[..n].iter().zip(&sc.phi).zip(&sc.dphi) {
                wc += qj * phi;
                wcd += qj * dphi * sd0;
            }
        }
        y[2 * n + k] = wc - r;
        y[2 * n + nv + k] = wcd - rp * sd0;
    }

    // Tolerances: displacements scaled by the static midspan deflection of all axles.
    let total_mass: f64 = axles.iter().map(|a| a.vehicle.mass_kg).sum();
    let static_scale = beam.midspan_static_deflection_central_load_m(total_mass * sys.g);
    let d_scale = if static_scale > 0.0 {
        static_scale
    } else {
        1e-6
    };
    let v_scale = d_scale * omega[0];
    let mut atol = vec![opts.rtol * d_scale; dim];
    atol[n..2 * n].fill(opts.rtol * v_scale);
    atol[2 * n + nv..].fill(opts.rtol * v_scale);
    let mut ode = DormandPrince54::new(OdeTolerances {
        rtol: opts.rtol,
        atol,
    })?;

    // Breakpoint times: axles crossing supports and profile kinks, and the stop.
    let times = &opts.output_times_s;
    let t_end = times[times.len() - 1];
    let mut x_breaks = vec![0.0, l];
    x_breaks.extend(run.irregularity.breakpoints());
    let mut t_breaks: Vec<f64> = Vec::new();
    for axle in axles {
        for &xb in &x_breaks {
            // x0 − o + v t + a t²/2 = xb.
            let c = run.start_position_m - axle.offset_m - xb;
            let roots = if run.acceleration_m_per_s2 == 0.0 {
                if run.speed_m_per_s > 0.0 {
                    vec![-c / run.speed_m_per_s]
                } else {
                    Vec::new()
                }
            } else {
                quadratic_roots(0.5 * run.acceleration_m_per_s2, run.speed_m_per_s, c)
            };
            t_breaks.extend(roots.into_iter().filter(|&t| t > 0.0 && t <= t_stop));
        }
    }
    if t_stop.is_finite() {
        t_breaks.push(t_stop);
    }
    t_breaks.retain(|&t| t > 0.0 && t < t_end);
    t_breaks.push(t_end);
    t_breaks.sort_by(f64::total_cmp);
    t_breaks.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * b.abs().max(1.0));

    // Outputs.
    let x_resp = opts.response_x_m.unwrap_or(0.5 * l);
    let phi_resp: Vec<f64> = (1..=n).map(|j| beam.mode_shape(j, x_resp)).collect();
    let nt = times.len();
    let mut beam_w = vec![0.0; nt];
    let mut beam_a = vec![0.0; nt];
    let mut veh_x = vec![vec![0.0; nt]; nv];
    let mut veh_y = vec![vec![0.0; nt]; nv];
    let mut veh_a = vec![vec![0.0; nt]; nv];
    let mut veh_p = vec![vec![0.0; nt]; nv];
    let mut sc_out = Scratch::new(n, nv);
    let mut dy_out = vec![0.0; dim];
    let mut record = |i: usize, t: f64, y: &[f64]| {
        sys.rhs(t, y, &mut dy_out, &mut sc_out);
        beam_w[i] = (0..n).map(|j| y[j] * phi_resp[j]).sum();
        beam_a[i] = (0..n).map(|j| dy_out[n + j] * phi_resp[j]).sum();
        let (s, _) = sys.kinematics(t);
        for k in 0..nv {
            veh_x[k][i] = s - axles[k].offset_m;
            veh_y[k][i] = y[2 * n + k];
            veh_a[k][i] = dy_out[2 * n + nv + k];
            veh_p[k][i] = sc_out.contact[k];
        }
    };
    let mut t0 = 0.0;
    for &t1 in &t_breaks {
        if t1 <= t0 {
            continue;
        }
        ode.integrate(
            |t, yy, dy| sys.rhs(t, yy, dy, &mut sc),
            t0,
            t1,
            &mut y,
            times,
            &mut record,
        )?;
        t0 = t1;
    }
    if t_end == 0.0 {
        record(0, 0.0, &y);
        for i in 1..nt {
            // All remaining output times are 0 as well (ascending, first ≥ 0, last 0).
            record(i, 0.0, &y);
        }
    }

    let zero = Peak {
        value: 0.0,
        time_s: 0.0,
    };
    let vehicles = (0..nv)
        .map(|k| VehicleHistory {
            max_displacement: Peak::max_of(times, &veh_y[k]).unwrap_or(zero),
            max_abs_acceleration: Peak::max_abs_of(times, &veh_a[k]).unwrap_or(zero),
            position_m: std::mem::take(&mut veh_x[k]),
            displacement_m: std::mem::take(&mut veh_y[k]),
            acceleration_m_per_s2: std::mem::take(&mut veh_a[k]),
            contact_force_n: std::mem::take(&mut veh_p[k]),
        })
        .collect();
    Ok(SprungMassTrainResponse {
        times_s: times.clone(),
        x_m: x_resp,
        max_beam_displacement: Peak::max_of(times, &beam_w).unwrap_or(zero),
        max_abs_beam_acceleration: Peak::max_abs_of(times, &beam_a).unwrap_or(zero),
        beam_displacement_m: beam_w,
        beam_acceleration_m_per_s2: beam_a,
        vehicles,
        stats: ode.stats(),
    })
}

/// Response of one sprung mass whose position at t = 0 is `run.start_position_m`
/// (see the module docs for the model).
///
/// # Errors
/// As [`sprung_mass_train_response`].
pub fn sprung_mass_response(
    beam: &BeamProps,
    vehicle: &SprungMass,
    run: &VehicleRun,
    opts: &SprungMassOptions,
) -> Result<SprungMassResponse> {
    let axle = [TrainAxle {
        offset_m: 0.0,
        vehicle: *vehicle,
    }];
    let mut r = sprung_mass_train_response(beam, &axle, run, opts)?;
    let v = r.vehicles.remove(0);
    Ok(SprungMassResponse {
        times_s: r.times_s,
        x_m: r.x_m,
        beam_displacement_m: r.beam_displacement_m,
        beam_acceleration_m_per_s2: r.beam_acceleration_m_per_s2,
        vehicle_position_m: v.position_m,
        vehicle_displacement_m: v.displacement_m,
        vehicle_acceleration_m_per_s2: v.acceleration_m_per_s2,
        contact_force_n: v.contact_force_n,
        max_beam_displacement: r.max_beam_displacement,
        max_abs_beam_acceleration: r.max_abs_beam_acceleration,
        max_vehicle_displacement: v.max_displacement,
        max_abs_vehicle_acceleration: v.max_abs_acceleration,
        stats: r.stats,
    })
}
