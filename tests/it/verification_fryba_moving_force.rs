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
//! TEST GOAL 2: the same runs against the benchmark 1a table (ξ = 2 % in all 10 modes) at all
//! eleven speeds it lists: within **0.5 %** — the damping-model sensitivity is < 0.05 % (benchmarks.md
//! §1.2) and the FE/Newmark discretisation error is ≤ 0.1 %.
//! TEST GOAL 3: the LHB train of forces (seed inventory, 10 coaches, 40 axles, Lc = 24 m) at the
//! resonance speeds v = f1·Lc/n, n = 2, 3, 4 (n = 3: ≈ 63 m/s): peak within **1 %** of the exact
//! modal peak, and the n = 3 resonance builds up (peak above the peaks at ±15 % of its speed).
//!
//! Goals 1–3 are the catalogue cases `MF-SINGLE`, `MF-1A` and `MF-TRAIN` of
//! `spancheck::verification` (what `spancheck selftest` runs and `docs/verification.md` lists);
//! these tests run them and add the checks that are not catalogue rows.
//!
//! Parameters: elements 0.5 m (51 elements, the production mesh), Newmark average
//! acceleration, dt = 0.5 ms (α = 1: 127 steps over the crossing; 0.5 ms elsewhere too, so
//! one time step is used throughout), reference with 25 modes (the 10- and 50-mode statics
//! differ by 1.6e-4 relative; 25 modes is converged to < 1e-5 for the displacement).

use spancheck::analytical::BeamProps;
use spancheck::fe::Structure;
use spancheck::solver::{moving_force, Newmark};
use spancheck::verification::{benchmark_1a_bridge, fryba_engine_and_exact};

use crate::common::{assert_case, rel, seed_inventory};

/// The engine's time step in these cases (`spancheck::verification`).
const DT: f64 = 5e-4;

fn beam_props() -> BeamProps {
    let b = benchmark_1a_bridge();
    BeamProps::new(
        b.span_m,
        b.flexural_rigidity_n_m2(),
        b.mass_per_length_kg_per_m,
    )
    .unwrap()
}

/// The catalogue case `MF-SINGLE` (goal 1).
#[test]
fn single_force_matches_exact_modal_solution_within_1_percent() {
    let v_cr = beam_props().critical_speed_m_per_s();
    assert!((v_cr - 398.34).abs() < 0.01, "c_cr = {v_cr}");
    let rows = assert_case("MF-SINGLE");
    assert_eq!(rows.len(), 6);
}

/// The catalogue case `MF-1A` (goal 2), every row of the benchmark table.
#[test]
fn single_force_matches_benchmark_1a_table_within_half_a_percent() {
    assert_eq!(assert_case("MF-1A").len(), 11);
}

/// The catalogue case `MF-TRAIN` (goal 3, at n = 2, 3, 4), and the resonance build-up at n = 3.
#[test]
fn lhb_train_at_third_resonance_speed_matches_exact_within_1_percent() {
    assert_case("MF-TRAIN");
    let inv = seed_inventory();
    let train = &inv.trains[0];
    let axles = train.layout(&inv.vehicles).axles;
    let lc = train.characteristic_length_m(&inv.vehicles);
    let bridge = benchmark_1a_bridge();
    let v_res = beam_props().natural_frequency_hz(1) * lc / 3.0;
    assert!((v_res - 63.03).abs() < 0.01, "v_res = {v_res}");
    let (fe, exact) = fryba_engine_and_exact(&bridge, &axles, v_res).unwrap();
    assert!(rel(fe, exact) < 1e-2, "{fe} vs {exact}");
    // Resonance: the response at the resonance speed exceeds that ±15 % away.
    let s = Structure::bridge_only(&bridge).unwrap();
    let newmark = Newmark {
        dt_s: DT,
        beta: 0.25,
        gamma: 0.5,
    };
    for f in [0.85, 1.15] {
        let r = moving_force::run(&s, &axles, f * v_res, &newmark).unwrap();
        assert!(
            r.max_midspan_displacement_m() < fe,
            "{f}·v_res: {} ≥ {fe}",
            r.max_midspan_displacement_m()
        );
    }
}
