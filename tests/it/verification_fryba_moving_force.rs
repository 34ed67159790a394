//! Moving constant force(s) on the simply supported 25.28 m beam: FE moving-force engine vs
//! the exact modal solution (issue 2).
//!
//! Source: Frýba, *Vibration of Solids and Structures under Moving Loads*, 3rd ed. 1999, ch. 1;
//! benchmarks.md §1.1 (closed forms, resonance f1·d/n) and §1.2 (benchmark 1a: L = 25.28 m,
//! E = 31.6e9 Pa, I = 2.436 m⁴, m = 7492 kg/m, P = 100 kN). The reference is
//! `spancheck::analytical::moving_force_peak` (exact per-mode piecewise solution, itself
//! verified against the benchmark table in `analytical/benchmark_1a_single_force_25m.rs`).
//!
//! TEST GOAL 1: one 100 kN force crossing the span: the engine's peak midspan displacement
//! (whole run, crossing + free-vibration tail) equals the exact modal peak with the SAME
//! damping (the engine's Rayleigh pair, 2 % at f1 and f2, passed to the reference as
//! `ModalDamping::Rayleigh`) within **1 %** at v = 20, 60, 80 (i = 3 cancellation), 110,
//! 200 (α ≈ 0.5) and 398.34 m/s (α = 1, the first resonance 2·f1·L). Measured agreement is
//! ≤ 0.1 % (see the table in the report / failure messages), so 1 % is the tolerance,
//! not a fitted one.
//! TEST GOAL 2: the same runs against the benchmark 1a table (ξ = 2 % in all 10 modes) for the
//! speeds it lists: within **0.5 %** — the damping-model sensitivity is < 0.05 % (benchmarks.md
//! §1.2) and the FE/Newmark discretisation error is ≤ 0.1 %.
//! TEST GOAL 3: the LHB train of forces (seed inventory, 10 coaches, 40 axles, Lc = 24 m) at the
//! n = 3 resonance speed v = f1·Lc/3 ≈ 63 m/s: peak within **1 %** of the exact modal peak,
//! and the resonance builds up (peak above the peaks at ±15 % of that speed).
//!
//! Parameters: elements 0.5 m (51 elements, the production mesh), Newmark average
//! acceleration, dt = 0.5 ms (α = 1: 127 steps over the crossing; 0.5 ms elsewhere too, so
//! one time step is used throughout), reference with 25 modes (the 10- and 50-mode statics
//! differ by 1.6e-4 relative; 25 modes is converged to < 1e-5 for the displacement).

use spancheck::analytical::{moving_force_peak, BeamProps, ModalDamping, MovingForce};
use spancheck::fe::Structure;
use spancheck::model::Axle;
use spancheck::solver::{free_vibration_tail_s, moving_force, Newmark};

use crate::common::{beam_25_28, rel, seed_inventory};

const N_MODES: usize = 25;
const DT: f64 = 5e-4;

fn newmark(dt_s: f64) -> Newmark {
    Newmark {
        dt_s,
        beta: 0.25,
        gamma: 0.5,
    }
}

fn beam_props() -> BeamProps {
    let b = beam_25_28(0.5, 0.02);
    BeamProps::new(
        b.span_m,
        b.flexural_rigidity_n_m2(),
        b.mass_per_length_kg_per_m,
    )
    .unwrap()
}

fn rayleigh_of(s: &Structure) -> ModalDamping {
    ModalDamping::Rayleigh {
        mass_coeff_per_s: s.rayleigh.alpha_per_s,
        stiffness_coeff_s: s.rayleigh.beta_s,
    }
}

/// Engine peak and exact peak (same damping, same time window) for `axles` at `v`.
fn engine_and_exact(s: &Structure, axles: &[Axle], v: f64) -> (f64, f64) {
    let r = moving_force::run(s, axles, v, &newmark(DT)).unwrap();
    let fe = r.max_midspan_displacement_m();
    let forces: Vec<MovingForce> = axles
        .iter()
        .map(|a| MovingForce::new(a.offset_m - axles[0].offset_m, a.load_n))
        .collect();
    let last = forces.iter().map(|f| f.offset_m).fold(0.0, f64::max);
    let b = beam_props();
    // The engine's run: until the last axle leaves, plus its free-vibration tail.
    let t_end = (b.span_m + last) / v + free_vibration_tail_s(s.f1_hz);
    let exact = moving_force_peak(
        &b,
        &forces,
        v,
        &rayleigh_of(s),
        N_MODES,
        0.5 * b.span_m,
        t_end,
    )
    .unwrap()
    .value;
    (fe, exact)
}

#[test]
fn single_force_matches_exact_modal_solution_within_1_percent() {
    let s = Structure::bridge_only(&beam_25_28(0.5, 0.02)).unwrap();
    let b = beam_props();
    let v_cr = b.critical_speed_m_per_s();
    assert!((v_cr - 398.34).abs() < 0.01, "c_cr = {v_cr}");
    let axle = [Axle {
        offset_m: 0.0,
        load_n: 1e5,
    }];
    let mut worst = 0.0_f64;
    for v in [20.0, 60.0, 80.0, 110.0, 200.0, v_cr] {
        let (fe, exact) = engine_and_exact(&s, &axle, v);
        let e = rel(fe, exact);
        worst = worst.max(e);
        eprintln!(
            "single force v = {v:.2}: engine {:.6} mm, exact {:.6} mm, rel {e:.2e}",
            fe * 1e3,
            exact * 1e3
        );
        assert!(
            e < 1e-2,
            "v = {v} m/s: engine {:.6} mm vs exact {:.6} mm ({:.3} %)",
            fe * 1e3,
            exact * 1e3,
            e * 100.0
        );
    }
    eprintln!("single force: worst engine/exact difference {worst:.2e}");
}

/// Benchmark 1a rows (v [m/s], w_max [mm]) for the speeds of goal 1 (benchmarks.md §1.2).
const TABLE_1A: [(f64, f64); 4] = [
    (20.0, 0.44898),
    (60.0, 0.49895),
    (80.0, 0.45973),
    (110.0, 0.57522),
];

#[test]
fn single_force_matches_benchmark_1a_table_within_half_a_percent() {
    let s = Structure::bridge_only(&beam_25_28(0.5, 0.02)).unwrap();
    let axle = [Axle {
        offset_m: 0.0,
        load_n: 1e5,
    }];
    for (v, w_ref_mm) in TABLE_1A {
        let r = moving_force::run(&s, &axle, v, &newmark(DT)).unwrap();
        let w = r.max_midspan_displacement_m() * 1e3;
        eprintln!(
            "1a v = {v}: engine {w:.5} mm vs {w_ref_mm} ({:.2e})",
            rel(w, w_ref_mm)
        );
        assert!(
            rel(w, w_ref_mm) < 5e-3,
            "v = {v} m/s: engine {w:.5} mm vs benchmark 1a {w_ref_mm} mm ({:.3} %)",
            rel(w, w_ref_mm) * 100.0
        );
    }
}

#[test]
fn lhb_train_at_third_resonance_speed_matches_exact_within_1_percent() {
    let inv = seed_inventory();
    let train = &inv.trains[0];
    let axles = train.layout(&inv.vehicles).axles;
    let lc = train.characteristic_length_m(&inv.vehicles);
    let s = Structure::bridge_only(&beam_25_28(0.5, 0.02)).unwrap();
    let v_res = beam_props().natural_frequency_hz(1) * lc / 3.0;
    assert!((v_res - 63.03).abs() < 0.01, "v_res = {v_res}");
    let (fe, exact) = engine_and_exact(&s, &axles, v_res);
    eprintln!(
        "LHB train v = {v_res:.3}: engine {:.6} mm, exact {:.6} mm, rel {:.2e}",
        fe * 1e3,
        exact * 1e3,
        rel(fe, exact)
    );
    assert!(
        rel(fe, exact) < 1e-2,
        "v = {v_res} m/s: engine {:.6} mm vs exact {:.6} mm",
        fe * 1e3,
        exact * 1e3
    );
    // Resonance: the response at the resonance speed exceeds that ±15 % away.
    for f in [0.85, 1.15] {
        let r = moving_force::run(&s, &axles, f * v_res, &newmark(DT)).unwrap();
        assert!(
            r.max_midspan_displacement_m() < fe,
            "{f}·v_res: {} ≥ {fe}",
            r.max_midspan_displacement_m()
        );
    }
}
