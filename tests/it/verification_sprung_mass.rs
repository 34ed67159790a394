//! Sprung mass crossing a simple beam — Yang & Yau (1997) / Biggs (1964): the coupled engine
//! vs the modal sprung-mass reference (issue 3).
//!
//! Source: Yang & Yau, J. Struct. Eng. 123(11) (1997) 1512; benchmarks.md §2 ([computed]
//! converged values 2.4073 mm at 0.371 s and |ÿ_v| = 0.1480 m/s² at 0.448 s over the crossing
//! t ∈ [0, 0.9 s], g = 9.81). Reference solution: `spancheck::analytical::sprung_mass_response`
//! (modal Galerkin + Dormand–Prince at rtol 1e-10, verified against §2 in
//! `analytical/sprung_mass_yang_yau_1997.rs`), recomputed here on the engine's own 1 ms grid.
//!
//! Parameters: L = 25 m, E = 2.87e9 Pa, I = 2.90 m⁴, m = 2303 kg/m, undamped beam
//! (damping_ratio 0), M_v = 5750 kg, k_v = 1595e3 N/m, c_v = 0, v = 100/3.6 m/s, smooth, no
//! track (the mass runs on the deck through `Consist::push_sprung_mass`, a massless contact).
//! The engine's sprung mass weighs M_v·`GRAVITY_M_PER_S2` (9.80665); the benchmark uses 9.81,
//! so the wheel's static load is set to M_v·9.81 (on a smooth rail the response is linear in
//! the static load, and nothing else in the run depends on g). Engine: 0.5 m elements (midspan
//! at a node), Newmark average acceleration, dt = 1 ms (the production step).
//!
//! The engine run continues into free vibration after the mass leaves the span; both maxima
//! are taken over the crossing, samples with t = i·dt ≤ L/v, as the benchmark.
//!
//! TEST GOAL and tolerance: peak midspan deflection and peak |vehicle acceleration| within
//! **2 %** (issue tolerance) of the reference computed here and of the benchmark values; the
//! measured differences are far smaller (printed), and the deflection is additionally asserted
//! at 0.5 %.

use spancheck::analytical::{
    sprung_mass_response, time_grid, BeamProps, SprungMass, SprungMassOptions, VehicleRun,
};
use spancheck::fe::Structure;
use spancheck::model::Bridge;
use spancheck::solver::coupled::CoupledSystem;
use spancheck::solver::profile::Smooth;
use spancheck::solver::vehicle::Consist;
use spancheck::solver::Newmark;

use crate::common::rel;

const L: f64 = 25.0;
const E: f64 = 2.87e9;
const I: f64 = 2.90;
const MB: f64 = 2303.0;
const MV: f64 = 5750.0;
const KV: f64 = 1595e3;
const G: f64 = 9.81;
const DT: f64 = 1e-3;

fn v() -> f64 {
    100.0 / 3.6
}

fn bridge() -> Bridge {
    Bridge {
        id: "YY97".into(),
        name: None,
        span_m: L,
        youngs_modulus_pa: E,
        second_moment_m4: I,
        mass_per_length_kg_per_m: MB,
        damping_ratio: 0.0,
        element_length_m: 0.5,
        ..Default::default()
    }
}

/// Engine maxima over the crossing: (w_mid,max [m], |ÿ_v|max [m/s²]).
fn engine() -> (f64, f64) {
    let s = Structure::bridge_only(&bridge()).unwrap();
    let mut consist = Consist::empty();
    consist.push_sprung_mass(0.0, MV, KV, 0.0);
    consist.wheels[0].static_load_n = MV * G; // the benchmark's g (see header)
    let sys = CoupledSystem::new(
        &s,
        &consist,
        Newmark {
            dt_s: DT,
            beta: 0.25,
            gamma: 0.5,
        },
    )
    .unwrap();
    let r = sys.run(v(), &Smooth).unwrap();
    let n_cross = ((L / v()) / DT + 1e-9).floor() as usize + 1;
    let w = r.midspan_displacement_m[..n_cross]
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    let a = r.units[0].carbody_centre_m_per_s2[..n_cross]
        .iter()
        .fold(0.0_f64, |m, x| m.max(x.abs()));
    (w, a)
}

/// Reference maxima over the crossing on the same 1 ms grid (20 modes: converged row of §2).
fn reference() -> (f64, f64) {
    let beam = BeamProps::new(L, E * I, MB).unwrap();
    let vehicle = SprungMass {
        mass_kg: MV,
        stiffness_n_per_m: KV,
        damping_n_s_per_m: 0.0,
    };
    let run = VehicleRun::constant_speed(0.0, v());
    let mut opts = SprungMassOptions::new(time_grid(L / v(), DT).unwrap());
    opts.n_modes = 20;
    opts.gravity_m_per_s2 = G;
    let r = sprung_mass_response(&beam, &vehicle, &run, &opts).unwrap();
    (
        r.max_beam_displacement.value,
        r.max_abs_vehicle_acceleration.value,
    )
}

#[test]
fn yang_yau_peak_deflection_and_vehicle_acceleration() {
    let (w, a) = engine();
    let (w_ref, a_ref) = reference();
    let (w_bench, a_bench) = (2.4073e-3, 0.1480);
    eprintln!(
        "Yang–Yau: engine w {:.5} mm, |a_v| {a:.5}; reference {:.5} mm, {a_ref:.5}; \
         rel. w {:.2e} / {:.2e} (bench), a {:.2e} / {:.2e} (bench)",
        w * 1e3,
        w_ref * 1e3,
        rel(w, w_ref),
        rel(w, w_bench),
        rel(a, a_ref),
        rel(a, a_bench)
    );
    for (what, x, r) in [
        ("w vs reference", w, w_ref),
        ("w vs benchmark 2.4073 mm", w, w_bench),
        ("|a_v| vs reference", a, a_ref),
        ("|a_v| vs benchmark 0.1480", a, a_bench),
    ] {
        assert!(rel(x, r) < 2e-2, "{what}: {x:.6e} vs {r:.6e}");
    }
    assert!(rel(w, w_ref) < 5e-3, "w: {w} vs {w_ref}");
}
