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
//! The case is the catalogue's `YANG-YAU` (`spancheck::verification`, `spancheck selftest`).
//!
//! TEST GOAL and tolerance: peak midspan deflection and peak |vehicle acceleration| within
//! **2 %** (issue tolerance) of the reference computed here and of the benchmark values; the
//! measured differences are far smaller (printed), and the deflection is additionally asserted
//! at 0.5 %.

use spancheck::verification::{yang_yau_engine, yang_yau_reference};

use crate::common::{assert_case, rel};

/// The catalogue case `YANG-YAU` (engine against benchmarks.md §2 and against the reference on
/// the engine's grid).
#[test]
fn yang_yau_peak_deflection_and_vehicle_acceleration() {
    assert_case("YANG-YAU");
    let (w, a) = yang_yau_engine().unwrap();
    let (w_ref, a_ref) = yang_yau_reference().unwrap();
    eprintln!(
        "Yang–Yau: engine w {:.5} mm, |a_v| {a:.5}; reference {:.5} mm, {a_ref:.5}",
        w * 1e3,
        w_ref * 1e3
    );
    assert!(rel(w, w_ref) < 5e-3, "w: {w} vs {w_ref}");
}
