//! Cantero's VBI-2D verification set — sprung mass on a simple beam with a ramp and vehicle
//! damping: the coupled engine vs the published values and the modal reference (issue 3).
//!
//! Source: github.com/DanielCanteroNTNU/VBI-2D, `V01_Analytical_Verification_Examples.m` and
//! `Verification/*.mat`, as tabulated in benchmarks.md §4.1 (midspan displacement, upward
//! positive there; engine displacements are positive down, so published = −engine).
//!
//! Parameters: L = 25 m, E = 3.5e10 Pa, I = 1.3901 m⁴, m = 18 358 kg/m, undamped, pinned–pinned;
//! m_V = 5750 kg, k_V = 1595e3 N/m, v = 25 m/s, start at x = 0 in static equilibrium, g = 9.81
//! (set through the wheel's static load: the engine's own g is 9.80665). Engine: no track,
//! `Consist::push_sprung_mass` (massless contact), 0.5 m elements, Newmark average
//! acceleration, dt = 1 ms (the production step; samples land on 0.2/0.4/0.6/0.8 s).
//!
//! Cases: **SprungVeh** (c_V = 0, smooth), **RampOn** (`Ramp` rising +10 mm, i.e. an upward
//! elevation of the rail top, between L/3 and L/2 — the sign that reproduces the published
//! numbers: the mass is thrown up the ramp and comes down harder, deflection grows from
//! 0.398 to 0.413 mm at 0.4 s), **DampOn** (RampOn + c_V = 4e5 N·s/m).
//! **AccOn** (braking/acceleration a = 10 m/s²) is NOT tested: the engine runs at constant
//! speed only (`CoupledSystem::run(speed, …)`).
//!
//! The published comparisons are the catalogue case `VBI2D` (`spancheck::verification`,
//! `spancheck selftest`); this test adds every sample against the converged reference.
//!
//! TEST GOAL and tolerance: the minimum over the crossing (t ≤ L/v, 1 ms samples as published)
//! and the midspan displacement at t = 0.2, 0.4, 0.6, 0.8 s within **0.5 %** of the published
//! analytical values, except DampOn at 0.6 s. That published value
//! (−0.30384 mm) carries the time-step error of VBI-2D's own 1 ms scheme: the converged modal
//! reference gives −0.30568 mm (0.6 % away; shown in `analytical/sprung_mass_cantero_vbi2d.rs`
//! with a replica of the published scheme). For that sample the engine is asserted within
//! 0.5 % of the converged reference computed here instead (and its distance to the published
//! value is printed). Every sample of every case is also asserted within 0.5 % of that
//! reference (20 modes, rtol 1e-10, g = 9.81).

use spancheck::verification::{vbi2d_engine, vbi2d_reference, VBI2D_SAMPLE_T_S, VBI2D_VARIANTS};

use crate::common::{assert_case, rel};

/// The catalogue case `VBI2D` (engine against the published values; the DampOn outlier against
/// the converged reference), and every sample of every variant against that reference.
#[test]
fn vbi2d_sprung_veh_ramp_on_damp_on() {
    assert_case("VBI2D");
    let mut failures = Vec::new();
    for c in &VBI2D_VARIANTS {
        let (w, _) = vbi2d_engine(c).unwrap();
        let w_ref = vbi2d_reference(c).unwrap();
        for i in 0..4 {
            let e_ref = rel(w[i], w_ref[i]);
            eprintln!(
                "{} w({}) engine {:.5} mm, published {:.5} ({:.2e}), reference {:.5} ({e_ref:.2e})",
                c.name,
                VBI2D_SAMPLE_T_S[i],
                w[i],
                c.published_mm[i],
                rel(w[i], c.published_mm[i]),
                w_ref[i],
            );
            if e_ref >= 5e-3 {
                failures.push(format!(
                    "{} w({} s): engine {:.5} mm vs reference {:.5} mm ({:.3} %)",
                    c.name,
                    VBI2D_SAMPLE_T_S[i],
                    w[i],
                    w_ref[i],
                    e_ref * 100.0
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
