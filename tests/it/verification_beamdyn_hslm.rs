//! The BeamDyn reference case and HSLM-A1 on its beam (issue 28 item 6).
//!
//! Source: BeamDyn (github.com/addeKTH/BeamDyn, README "Validation"), as recorded in
//! `shared/reference/en1991-2-dynamic.md` §3.1(a): L = 25 m pinned–pinned, m = 15 000 kg/m,
//! EI = 30e9 N·m², ζ = 1 %; f = 3.554308 / 14.217321 / 31.989846 Hz (its FE, 1.25 m mesh);
//! static d_max = 1.123341e-2 m, M_max = 5.077227e6 N·m under EN 15528 D2 (six wagons, 22.5 t
//! axles at 1.5 / 3.3 / 10.75 / 12.55 m of each 14.05 m wagon, g = 9.81). The reference note's
//! check (C): exact f = 3.554306 / 14.217225 / 31.988757 Hz; the continuous influence-line
//! maximum 11.254 mm at midspan.
//!
//! TEST GOAL 1 (catalogue `BEAMDYN`): FE frequencies (0.5 m elements) within **1e-4** of
//! BeamDyn's and **1e-6** of the closed form; the FE static maximum midspan deflection under
//! D2 within **1e-6** of the exact continuous maximum, which is 11.254 mm to the note's 4
//! digits and 0.18 % above BeamDyn's stepped value.
//! TEST GOAL 2 (catalogue `REF-BEAMDYN`): BeamDyn's stepped procedure, re-derived
//! (`BeamProps::stepped_static_peaks`), gives its d_max and M_max to half a unit of their 7th
//! printed digit — so the D2 load is read as BeamDyn reads it.
//! TEST GOAL 3 (catalogue `HSLM-A1`): HSLM-A1's 50 forces crossing the beam: the moving-force
//! engine (dt 0.5 ms) within **1 %** of the exact modal series (25 modes, the engine's Rayleigh
//! damping) at 115.2 (f1·D/2), 180, 230.3 (f1·D, the first resonance) and 300 km/h;
//! and the resonance builds up: the peak at f1·D stands above the peaks at ±10 % of it, in both
//! the engine and the reference.

use spancheck::analytical::{moving_force_peak, BeamProps, ModalDamping, MovingForce};
use spancheck::en1991_2::hslm_a;
use spancheck::fe::Structure;
use spancheck::solver::{free_vibration_tail_s, moving_force, Newmark};
use spancheck::verification::{
    beamdyn_bridge, beamdyn_d2_axles, fryba_engine_and_exact, BEAMDYN_NODE_SPACING_M,
};

use crate::common::{assert_case, rel};

fn props() -> BeamProps {
    let b = beamdyn_bridge();
    BeamProps::new(
        b.span_m,
        b.flexural_rigidity_n_m2(),
        b.mass_per_length_kg_per_m,
    )
    .unwrap()
}

#[test]
fn beamdyn_frequencies_and_static_maximum() {
    let rows = assert_case("BEAMDYN");
    assert_eq!(rows.len(), 7);
    // The note's exact frequencies and continuous maximum, to their printed digits.
    let b = props();
    for (n, f) in [(1, 3.554306), (2, 14.217225), (3, 31.988757)] {
        assert!((b.natural_frequency_hz(n) - f).abs() < 5e-7, "f{n}");
    }
    let forces: Vec<MovingForce> = beamdyn_d2_axles()
        .iter()
        .map(|a| MovingForce::new(a.offset_m, a.load_n))
        .collect();
    assert_eq!(forces.len(), 24);
    let exact = b.max_midspan_static_deflection_train(&forces).unwrap();
    assert!(
        (exact.deflection_m * 1e3 - 11.254).abs() < 5e-4,
        "{}",
        exact.deflection_m
    );
    let (stepped, _) = b
        .stepped_static_peaks(&forces, BEAMDYN_NODE_SPACING_M)
        .unwrap();
    let gap = exact.deflection_m / stepped - 1.0;
    assert!(
        (1.5e-3..2.2e-3).contains(&gap),
        "continuous vs stepped {gap}"
    );
}

#[test]
fn beamdyn_stepped_static_peaks_are_reproduced() {
    assert_eq!(assert_case("REF-BEAMDYN").len(), 2);
}

#[test]
fn hslm_a1_matches_the_exact_modal_series_and_resonates_at_f1_d() {
    let rows = assert_case("HSLM-A1");
    assert_eq!(rows.len(), 4);
    let b = beamdyn_bridge();
    let h = hslm_a(1).unwrap();
    let axles = h.axles();
    let v_res = props().natural_frequency_hz(1) * h.coach_length_m;
    assert!((v_res * 3.6 - 230.32).abs() < 0.01, "{}", v_res * 3.6);
    let (fe, exact) = fryba_engine_and_exact(&b, &axles, v_res).unwrap();
    assert!(rel(fe, exact) < 1e-2);
    // Build-up: ±10 % away the peak is lower, in the engine and in the exact series.
    let s = Structure::bridge_only(&b).unwrap();
    let nm = Newmark {
        dt_s: 5e-4,
        beta: 0.25,
        gamma: 0.5,
    };
    let forces: Vec<MovingForce> = axles
        .iter()
        .map(|a| MovingForce::new(a.offset_m, a.load_n))
        .collect();
    let damping = ModalDamping::Rayleigh {
        mass_coeff_per_s: s.rayleigh.alpha_per_s,
        stiffness_coeff_s: s.rayleigh.beta_s,
    };
    for f in [0.9, 1.1] {
        let v = f * v_res;
        let r = moving_force::run(&s, &axles, v, &nm).unwrap();
        assert!(
            r.max_midspan_displacement_m() < 0.8 * fe,
            "engine at {f}·v_res: {} vs {fe}",
            r.max_midspan_displacement_m()
        );
        let t_end = (b.span_m + h.first_to_last_axle_m()) / v + free_vibration_tail_s(s.f1_hz);
        let pk = moving_force_peak(&props(), &forces, v, &damping, 25, 12.5, t_end).unwrap();
        assert!(
            pk.value < 0.8 * exact,
            "exact at {f}·v_res: {} vs {exact}",
            pk.value
        );
    }
}
