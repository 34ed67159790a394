//! Cases on the bare deck: natural frequencies, statics, moving constant forces.

use std::f64::consts::PI;

use super::{bridge, train, Case, CaseError, Row, Subject, Tolerance};
use crate::analytical::{
    fryba_single_force_deflection_m, moving_force_peak, moving_forces_response, BeamProps,
    ModalDamping, MovingForce,
};
use crate::fe::{modes::bridge_modes, Structure};
use crate::model::{Axle, Bridge};
use crate::solver::static_ref::{max_static_midspan, InfluenceLine};
use crate::solver::{free_vibration_tail_s, moving_force, Newmark};

/// Modes of the exact moving-force reference: the 10- and 50-mode statics differ by 1.6e-4
/// relative; 25 modes is converged to < 1e-5 in displacement.
const REFERENCE_MODES: usize = 25;
/// Time step of the moving-force engine runs: at α = 1 it gives 127 steps over the crossing.
const DT_S: f64 = 5e-4;
/// The single force of benchmark 1a, N.
const P_N: f64 = 1e5;

/// Speeds of the single-force engine check, m/s: below, at (80) and above the i = 3
/// cancellation speed, α ≈ 0.5, and α = 1 (the first critical speed 2·f1·L, appended).
pub const FRYBA_SPEEDS_M_PER_S: [f64; 5] = [20.0, 60.0, 80.0, 110.0, 200.0];

/// Benchmark 1a of benchmarks.md §1.2 (\[computed\], ξ = 2 % in 10 modes): (v m/s, w_max mm).
pub const TABLE_1A: [(f64, f64); 11] = [
    (10.0, 0.44037),
    (20.0, 0.44898),
    (30.0, 0.45085),
    (40.0, 0.46666),
    (50.0, 0.48019),
    (60.0, 0.49895),
    (70.0, 0.48739),
    (80.0, 0.45973),
    (90.0, 0.50232),
    (100.0, 0.54089),
    (110.0, 0.57522),
];

/// The benchmark 1a beam (benchmarks.md §1.2: L = 25.28 m, E = 31.6 GPa, I = 2.436 m⁴,
/// m = 7492 kg/m, the 25.28 m span of seed Table 3) with the production deck settings: 0.5 m
/// elements and Rayleigh damping 2 % at f1 and f2.
#[must_use]
pub fn benchmark_1a_bridge() -> Bridge {
    Bridge {
        id: "B1a".into(),
        name: None,
        span_m: 25.28,
        youngs_modulus_pa: 31.6e9,
        second_moment_m4: 2.436,
        mass_per_length_kg_per_m: 7492.0,
        damping_ratio: 0.02,
        element_length_m: 0.5,
        ..Default::default()
    }
}

fn props(b: &Bridge) -> Result<BeamProps, CaseError> {
    Ok(BeamProps::new(
        b.span_m,
        b.flexural_rigidity_n_m2(),
        b.mass_per_length_kg_per_m,
    )?)
}

fn newmark() -> Newmark {
    Newmark {
        dt_s: DT_S,
        beta: 0.25,
        gamma: 0.5,
    }
}

/// Peak midspan displacement (m) of constant `axles` crossing the bare deck of `bridge` at
/// `speed_m_per_s`: the moving-force engine (FE + Newmark, dt 0.5 ms) and the exact modal
/// solution with the *same* Rayleigh damping over the same window (crossing plus the engine's
/// free-vibration tail), 25 modes.
///
/// # Errors
/// An engine or reference failure.
pub fn fryba_engine_and_exact(
    bridge: &Bridge,
    axles: &[Axle],
    speed_m_per_s: f64,
) -> Result<(f64, f64), CaseError> {
    let s = Structure::bridge_only(bridge)?;
    let r = moving_force::run(&s, axles, speed_m_per_s, &newmark())?;
    let first = axles.first().map_or(0.0, |a| a.offset_m);
    let forces: Vec<MovingForce> = axles
        .iter()
        .map(|a| MovingForce::new(a.offset_m - first, a.load_n))
        .collect();
    let last = forces.iter().map(|f| f.offset_m).fold(0.0, f64::max);
    let b = props(bridge)?;
    let t_end = (b.span_m + last) / speed_m_per_s + free_vibration_tail_s(s.f1_hz);
    let damping = ModalDamping::Rayleigh {
        mass_coeff_per_s: s.rayleigh.alpha_per_s,
        stiffness_coeff_s: s.rayleigh.beta_s,
    };
    let exact = moving_force_peak(
        &b,
        &forces,
        speed_m_per_s,
        &damping,
        REFERENCE_MODES,
        0.5 * b.span_m,
        t_end,
    )?
    .value;
    Ok((r.max_midspan_displacement_m(), exact))
}

const SEED_SPANS: [&str; 3] = ["IR-19.4", "IR-25.28", "IR-31.9"];

pub(super) const FREQ: Case = Case {
    id: "FREQ",
    title: "Natural frequencies of the three seed spans",
    subject: Subject::Engine,
    about: "FE modal analysis (`fe::modes`: 0.5 m Hermite elements, consistent mass, bare \
            deck) of the spans of seed Table 3 as printed, against f_n = n²π/(2L²)·√(EI/m). \
            Tolerance 0.1 % (issue 2); consistent-mass Hermite elements at ~40 elements per \
            half-wave are ~1e-7 off. Test: `tests/it/fe_frequencies.rs`.",
    compute: |inputs| {
        let mut rows = Vec::new();
        for id in SEED_SPANS {
            let b = bridge(inputs, id)?;
            let fe = bridge_modes(b, 3)?;
            let exact = props(b)?;
            for (j, f) in fe.frequencies_hz.iter().enumerate() {
                let n = j + 1;
                rows.push(Row::new(
                    format!("FREQ/{id}/f{n}"),
                    format!("{id} f{n}"),
                    "closed form (Clough & Penzien §18-2)",
                    (exact.natural_frequency_hz(n), *f),
                    "Hz",
                    Tolerance::rel(1e-3),
                ));
            }
        }
        Ok(rows)
    },
};

pub(super) const STATIC: Case = Case {
    id: "STATIC",
    title: "Static midspan deflection of the 25.28 m deck",
    subject: Subject::Engine,
    about: "The FE static solve behind the impact factor's d_sta (midspan influence line by \
            Maxwell–Betti, `solver::static_ref`) against PL³/48EI and against the exact maximum \
            over position of the LHB train's static midspan deflection (piecewise-cubic \
            influence line, `analytical::beam`). Hermite elements are exact at nodes, so with \
            midspan at a node the error is round-off (tolerance 1e-9); with an odd element count \
            midspan lies inside an element and the cubic interpolant is ~1e-6 off (tolerance \
            1e-4). Tests: `tests/it/static_deflection.rs`.",
    compute: |inputs| {
        let mut rows = Vec::new();
        let base = benchmark_1a_bridge();
        let exact = props(&base)?;
        for h in [0.5, 0.37, 1.0] {
            let b = Bridge {
                element_length_m: h,
                ..base.clone()
            };
            let s = Structure::bridge_only(&b)?;
            let il = InfluenceLine::midspan(&s)?;
            let n_el = (b.span_m / h).round() as usize;
            let nodal = n_el % 2 == 0;
            rows.push(Row::new(
                format!("STATIC/P-mid/h={h}"),
                format!(
                    "100 kN at midspan, {n_el} elements of {:.3} m (midspan {})",
                    b.span_m / n_el as f64,
                    if nodal {
                        "at a node"
                    } else {
                        "inside an element"
                    }
                ),
                "PL³/48EI (Timoshenko & Gere App. G)",
                (
                    exact.midspan_static_deflection_central_load_m(P_N) * 1e3,
                    P_N * il.at(&s, 0.5 * b.span_m) * 1e3,
                ),
                "mm",
                Tolerance::rel(if nodal { 1e-9 } else { 1e-4 }),
            ));
        }
        // The seed train on the production deck.
        let inv = inputs.inventory;
        let t = train(inputs, super::TRAIN_ID)?;
        let axles = t.layout(&inv.vehicles).axles;
        let deck = bridge(inputs, super::SPAN_ID)?;
        let s = Structure::bridge_only(deck)?;
        let (fe, _) = max_static_midspan(&s, &axles)?;
        let forces: Vec<MovingForce> = axles
            .iter()
            .map(|a| MovingForce::new(a.offset_m, a.load_n))
            .collect();
        let closed = props(deck)?.max_midspan_static_deflection_train(&forces)?;
        rows.push(Row::new(
            "STATIC/LHB-10-max".into(),
            format!(
                "max over position, {} axles of {} on {}",
                axles.len(),
                super::TRAIN_ID,
                super::SPAN_ID
            ),
            "exact piecewise-cubic influence line",
            (closed.deflection_m * 1e3, fe * 1e3),
            "mm",
            Tolerance::rel(1e-4),
        ));
        Ok(rows)
    },
};

pub(super) const MF_SINGLE: Case = Case {
    id: "MF-SINGLE",
    title: "One moving force on the 25.28 m deck: engine vs exact modal solution",
    subject: Subject::Engine,
    about: "A 100 kN force crossing the benchmark 1a beam (benchmarks.md §1.2). Engine: \
            moving-force FE solver, 0.5 m elements, Newmark average acceleration, dt = 0.5 ms, \
            peak over the crossing and the free-vibration tail. Reference: the exact modal \
            solution (Frýba 1999 ch. 1, `analytical::moving_force_peak`, 25 modes) with the \
            engine's own Rayleigh damping, same window. Speeds: below, at (80 m/s) and above \
            the i = 3 cancellation speed, α ≈ 0.5 (200 m/s) and α = 1 (2·f1·L). Tolerance 1 % \
            (issue 2). Test: `tests/it/verification_fryba_moving_force.rs`.",
    compute: |_| {
        let b = benchmark_1a_bridge();
        let axle = [Axle {
            offset_m: 0.0,
            load_n: P_N,
        }];
        let v_cr = props(&b)?.critical_speed_m_per_s();
        let mut rows = Vec::new();
        for v in FRYBA_SPEEDS_M_PER_S.into_iter().chain([v_cr]) {
            let (fe, exact) = fryba_engine_and_exact(&b, &axle, v)?;
            rows.push(Row::new(
                format!("MF-SINGLE/v={v:.2}"),
                format!("peak midspan w at {v:.2} m/s (α = {:.3})", v / v_cr),
                "exact modal solution (Frýba 1999 ch. 1)",
                (exact * 1e3, fe * 1e3),
                "mm",
                Tolerance::rel(1e-2),
            ));
        }
        Ok(rows)
    },
};

pub(super) const MF_TABLE_1A: Case = Case {
    id: "MF-1A",
    title: "Benchmark 1a table: one 100 kN force, 10–110 m/s",
    subject: Subject::Engine,
    about: "The same engine runs against every row of the benchmark 1a table (benchmarks.md \
            §1.2, [computed], ξ = 2 % in all 10 modes, printed to 5 significant digits). The \
            engine damps with Rayleigh 2 % at f1 and f2; the damping-model sensitivity is \
            < 0.05 % (benchmarks.md §1.2) and the FE/Newmark error ≤ 0.1 %, hence 0.5 %. The \
            80 m/s dip is the i = 3 cancellation speed (79.67 m/s). Test: \
            `tests/it/verification_fryba_moving_force.rs`.",
    compute: |_| {
        let b = benchmark_1a_bridge();
        let s = Structure::bridge_only(&b)?;
        let axle = [Axle {
            offset_m: 0.0,
            load_n: P_N,
        }];
        let mut rows = Vec::new();
        for (v, w_mm) in TABLE_1A {
            let r = moving_force::run(&s, &axle, v, &newmark())?;
            rows.push(Row::new(
                format!("MF-1A/v={v:.0}"),
                format!("w_max at {v:.0} m/s"),
                "benchmarks.md §1.2 (5 digits)",
                (w_mm, r.max_midspan_displacement_m() * 1e3),
                "mm",
                Tolerance::rel(5e-3),
            ));
        }
        Ok(rows)
    },
};

pub(super) const MF_TRAIN: Case = Case {
    id: "MF-TRAIN",
    title: "Train of forces (LHB-10, 40 axles) at its resonance speeds",
    subject: Subject::Engine,
    about: "The seed train's static axle loads (ten LHB coaches, Lc = 24 m) as constant forces \
            on the benchmark 1a beam at the resonance speeds v_n = f1·Lc/n (Frýba 1996; Yang, \
            Yau & Hsu 1997), n = 2, 3, 4: the moving-force engine against the exact modal \
            solution of the whole train (superposed time-shifted forces, engine's Rayleigh \
            damping, 25 modes). Tolerance 1 % (issue 2). Test: \
            `tests/it/verification_fryba_moving_force.rs` (also checks that the n = 3 peak \
            stands above the response at ±15 % of its speed).",
    compute: |inputs| {
        let inv = inputs.inventory;
        let t = train(inputs, super::TRAIN_ID)?;
        let axles = t.layout(&inv.vehicles).axles;
        let lc = t.characteristic_length_m(&inv.vehicles);
        let b = benchmark_1a_bridge();
        let f1 = props(&b)?.natural_frequency_hz(1);
        let mut rows = Vec::new();
        for n in [2, 3, 4] {
            let v = f1 * lc / f64::from(n);
            let (fe, exact) = fryba_engine_and_exact(&b, &axles, v)?;
            rows.push(Row::new(
                format!("MF-TRAIN/n={n}"),
                format!("peak midspan w at f1·Lc/{n} = {v:.2} m/s"),
                "exact modal solution (Frýba 1999 ch. 1)",
                (exact * 1e3, fe * 1e3),
                "mm",
                Tolerance::rel(1e-2),
            ));
        }
        Ok(rows)
    },
};

pub(super) const REF_FRYBA: Case = Case {
    id: "REF-FRYBA",
    title: "The moving-force reference against Frýba and benchmarks.md §1",
    subject: Subject::Reference,
    about: "Anchors the exact modal solution the engine cases above are compared with. \
            Frýba's printed series (1999, ch. 1; damping parameter β, ξ_j = β/j²) evaluated \
            term by term against the general per-mode solution; the α = 1, β = 0 one-mode \
            closed form (v0/2)(sin ωt − ωt cos ωt) = (π/2)·v0 at t = l/c; and the [computed] \
            values of benchmarks.md §1.1–1.2 at half a unit of their last printed digit. The \
            full tables (16 α, 50 and 1 modes, the 1.7317 maximum) are in \
            `tests/it/analytical/fryba_moving_force_ss_beam.rs` and \
            `benchmark_1a_single_force_25m.rs`.",
    compute: |_| {
        let b = props(&benchmark_1a_bridge())?;
        let mid = 0.5 * b.span_m;
        let force = [MovingForce::new(0.0, P_N)];
        let v_cr = b.critical_speed_m_per_s();
        let st = b.midspan_static_deflection_central_load_m(P_N);
        let mut rows = vec![
            Row::new(
                "REF-FRYBA/static".into(),
                "PL³/48EI, 100 kN on the 25.28 m beam".into(),
                "benchmarks.md §1.2 (6 digits)",
                (0.437246, st * 1e3),
                "mm",
                Tolerance::abs(5e-7),
            ),
            Row::new(
                "REF-FRYBA/c_cr".into(),
                "critical speed 2·f1·L".into(),
                "benchmarks.md §1.2 (2 decimals)",
                (398.34, v_cr),
                "m/s",
                Tolerance::abs(5e-3),
            ),
        ];
        // Printed series vs the general solution: α = 0.3, β = 0.05, at the force's exit.
        let (alpha, beta, modes) = (0.3, 0.05, 50);
        let speed = alpha * v_cr;
        let t_exit = b.span_m / speed;
        let printed = fryba_single_force_deflection_m(&b, P_N, speed, beta, modes, mid, t_exit)?;
        let general = moving_forces_response(
            &b,
            &force,
            speed,
            &ModalDamping::Fryba { beta },
            modes,
            mid,
            &[t_exit],
        )?
        .displacement_m[0];
        rows.push(Row::new(
            "REF-FRYBA/series".into(),
            "α = 0.3, β = 0.05, 50 modes: w(L/2, L/c)".into(),
            "Frýba 1999 ch. 1, printed series",
            (printed * 1e3, general * 1e3),
            "mm",
            Tolerance::rel(1e-10),
        ));
        // α = 1, β = 0, one mode: (π/2)·v0 at t = l/c.
        let v0 = 2.0 * P_N * b.span_m.powi(3) / (PI.powi(4) * b.flexural_rigidity_n_m2);
        let one = moving_forces_response(
            &b,
            &force,
            v_cr,
            &ModalDamping::Undamped,
            1,
            mid,
            &[b.span_m / v_cr],
        )?
        .displacement_m[0];
        rows.push(Row::new(
            "REF-FRYBA/alpha1-1mode".into(),
            "α = 1, β = 0, 1 mode: w(L/2, L/c)/v0".into(),
            "closed form π/2 (Frýba 1999 §1.4)",
            (PI / 2.0, one / v0),
            "-",
            Tolerance::rel(1e-12),
        ));
        // α = 1, 50 modes, DAF on PL³/48EI.
        let pk = moving_force_peak(
            &b,
            &force,
            v_cr,
            &ModalDamping::Undamped,
            50,
            mid,
            2.0 * b.span_m / v_cr,
        )?;
        rows.push(Row::new(
            "REF-FRYBA/alpha1-50modes".into(),
            "α = 1, β = 0, 50 modes: DAF".into(),
            "benchmarks.md §1.1 (4 decimals)",
            (1.5481, pk.value / st),
            "-",
            Tolerance::abs(5e-5),
        ));
        // Benchmark 1a row at 80 m/s with the benchmark's own damping (ξ = 2 % in 10 modes).
        let pk = moving_force_peak(
            &b,
            &force,
            80.0,
            &ModalDamping::Uniform(0.02),
            10,
            mid,
            b.span_m / 80.0 + 1.0 / b.natural_frequency_hz(1),
        )?;
        rows.push(Row::new(
            "REF-FRYBA/1a-80".into(),
            "benchmark 1a, 80 m/s, ξ = 2 %, 10 modes: w_max".into(),
            "benchmarks.md §1.2 (5 digits)",
            (0.45973, pk.value * 1e3),
            "mm",
            Tolerance::abs(5e-6),
        ));
        Ok(rows)
    },
};
