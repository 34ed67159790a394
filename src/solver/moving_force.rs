//! Constant axle forces crossing the structure at constant speed (the moving-force model).
//! Its result is a [`CoupledResponse`] without vehicle units, so every consumer reads one type.
//!
//! `M·ü + C·u̇ + K·u = Σₖ Pₖ·N(xₖ(t))` with `xₖ(t) = x₀ + v·t − offsetₖ`, integrated with
//! Newmark-β. The effective matrix `K + a0·M + a1·C` is constant and factorised once; each
//! step costs two banded matrix–vector products and one banded solve, `O(n·b)`.
//!
//! The run starts with the first axle at the entry end of the running beam (structure at rest)
//! and ends [`super::free_vibration_tail_s`] after the last axle has left it.

use super::coupled::CoupledResponse;
use super::{Newmark, Stats};
use crate::error::{Error, Result};
use crate::fe::{beam::Shape, factor_error, Structure};
use crate::model::Axle;

/// Adds the consistent nodal loads of the axles on the running beam at train-front position
/// `front_x` to `f` (which is cleared first).
fn axle_loads(structure: &Structure, axles: &[Axle], front_x: f64, f: &mut [f64]) {
    f.fill(0.0);
    let beam = structure.running_beam();
    for a in axles {
        if let Some((e, xi)) = beam.locate(front_x - a.offset_m) {
            let s = Shape::at(xi, beam.element_length(e));
            for (k, d) in beam.element_dofs(e).iter().enumerate() {
                if let Some(i) = d {
                    f[*i] += a.load_n * s.n[k];
                }
            }
        }
    }
}

/// Runs constant axle forces across `structure` at `speed_m_per_s`.
///
/// # Errors
/// [`Error::Usage`] for a non-positive speed or invalid Newmark parameters,
/// [`Error::Diverged`] if the response becomes non-finite.
pub fn run(
    structure: &Structure,
    axles: &[Axle],
    speed_m_per_s: f64,
    newmark: &Newmark,
) -> Result<CoupledResponse> {
    #[cfg(target_arch = "x86_64")]
    if crate::numeric::has_avx2_fma() {
        // SAFETY: the CPU supports AVX2 and FMA, checked on the line above.
        return unsafe { run_fma(structure, axles, speed_m_per_s, newmark) };
    }
    run_portable(structure, axles, speed_m_per_s, newmark)
}

/// [`run`] compiled for AVX2 and FMA: the banded kernels round every multiply–add once
/// (`mul_add`), which without FMA is a library call; the results are the same bits.
///
/// # Safety
/// The CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn run_fma(
    structure: &Structure,
    axles: &[Axle],
    speed_m_per_s: f64,
    newmark: &Newmark,
) -> Result<CoupledResponse> {
    run_portable(structure, axles, speed_m_per_s, newmark)
}

/// The time loop of [`run`], for any CPU; always inlined, so [`run_fma`] compiles its own copy.
#[inline(always)]
fn run_portable(
    structure: &Structure,
    axles: &[Axle],
    speed_m_per_s: f64,
    newmark: &Newmark,
) -> Result<CoupledResponse> {
    newmark.validate()?;
    if !(speed_m_per_s.is_finite() && speed_m_per_s > 0.0) {
        return Err(Error::Usage(format!(
            "speed must be a positive number of m/s, got {speed_m_per_s}"
        )));
    }
    if axles.is_empty() {
        return Err(Error::Usage("the train has no axles".into()));
    }
    let n = structure.n_dof;
    let c = newmark.coefficients();
    let dt = newmark.dt_s;
    let beam = structure.running_beam();
    let (x0, x1) = beam.extent();
    let first = axles
        .iter()
        .map(|a| a.offset_m)
        .fold(f64::INFINITY, f64::min);
    let last = axles.iter().map(|a| a.offset_m).fold(0.0, f64::max);
    let front0 = x0 + first;
    let t_exit = (x1 + last - front0) / speed_m_per_s;
    let steps = super::run_steps(t_exit, structure.f1_hz, dt);

    let k_eff = structure
        .stiffness
        .plus_scaled(c.a0, &structure.mass)
        .plus_scaled(c.a1, &structure.damping);
    let k_eff = k_eff
        .factor()
        .map_err(factor_error("effective stiffness"))?;

    let mut u = vec![0.0; n];
    let mut v = vec![0.0; n];
    let mut a = vec![0.0; n];
    let mut f = vec![0.0; n];
    // Initial acceleration from M·ü₀ = F₀ (structure at rest).
    axle_loads(structure, axles, front0, &mut f);
    if f.iter().any(|&x| x != 0.0) {
        let mf = structure
            .mass
            .factor()
            .map_err(factor_error("mass matrix"))?;
        a.copy_from_slice(&f);
        mf.solve_in_place(&mut a);
    }
    // The right-hand side lives in a padded vector so the solve needs no copy (see
    // `LdlBand::solve_padded`).
    let pad = k_eff.padding();
    let mut rhs_pad = vec![0.0; n + 2 * pad];
    let mut tmp = vec![0.0; n];
    let mut disp = Vec::with_capacity(steps + 1);
    let mut acc = Vec::with_capacity(steps + 1);
    let mut deck = super::record::DeckRecorder::new(&structure.deck, steps + 1);
    disp.push(structure.deck_midspan(&u));
    acc.push(structure.deck_midspan(&a));
    deck.push(&u, |i| a[i]);
    for step in 1..=steps {
        let t = step as f64 * dt;
        axle_loads(structure, axles, front0 + speed_m_per_s * t, &mut f);
        let rhs = &mut rhs_pad[pad..pad + n];
        rhs.copy_from_slice(&f);
        for i in 0..n {
            tmp[i] = c.a0 * u[i] + c.a2 * v[i] + c.a3 * a[i];
        }
        structure.mass.mul_vec_add(1.0, &tmp, rhs);
        for i in 0..n {
            tmp[i] = c.a1 * u[i] + c.a4 * v[i] + c.a5 * a[i];
        }
        structure.damping.mul_vec_add(1.0, &tmp, rhs);
        k_eff.solve_padded(&mut rhs_pad);
        let rhs = &rhs_pad[pad..pad + n];
        for i in 0..n {
            let a_new = c.a0 * (rhs[i] - u[i]) - c.a2 * v[i] - c.a3 * a[i];
            v[i] += dt * ((1.0 - newmark.gamma) * a[i] + newmark.gamma * a_new);
            a[i] = a_new;
            u[i] = rhs[i];
        }
        let d = structure.deck_midspan(&u);
        if !d.is_finite() {
            return Err(Error::Diverged {
                step,
                time_s: t,
                cause: "midspan displacement is not finite".into(),
            });
        }
        disp.push(d);
        acc.push(structure.deck_midspan(&a));
        deck.push(&u, |i| a[i]);
    }
    // Constant forces: every "contact force" is its axle load, and nothing ever lifts.
    let loads: Vec<f64> = axles.iter().map(|a| a.load_n).collect();
    Ok(CoupledResponse {
        dt_s: dt,
        midspan_displacement_m: disp,
        midspan_acceleration_m_per_s2: acc,
        rail_midspan_displacement_m: None,
        units: Vec::new(),
        min_contact_force_n: loads.clone(),
        max_contact_force_n: loads.clone(),
        contact_loss: None,
        min_contact_force_on_bridge_n: loads.clone(),
        min_contact_force_off_bridge_n: loads.clone(),
        static_load_n: loads,
        contact_loss_on_bridge: None,
        deck: deck.finish(),
        speed_m_per_s,
        front_start_x_m: front0,
        bridge_extent_m: (0.0, structure.span_m),
        stats: Stats {
            steps,
            structure_dofs: n,
            bandwidth: structure.mass.bandwidth(),
        },
    })
}
