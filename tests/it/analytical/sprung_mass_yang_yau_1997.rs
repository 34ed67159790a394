//! Sprung mass crossing a simple beam — Yang & Yau (1997) / Biggs (1964) example.
//!
//! Source: Yang & Yau, J. Struct. Eng. 123(11) (1997) 1512 (VBI element example, compared
//! with Biggs, *Introduction to Structural Dynamics*, 1964, p. 322); reference values from
//! benchmarks.md §2 ([computed], modal Galerkin, adaptive high-order ODE at rtol 1e-10,
//! vehicle in static equilibrium at entry, t ∈ [0, 0.9 s]). The papers give only figures.
//!
//! ```text
//!            ┌──┐ M_v = 5750 kg
//!            └┬─┘
//!             ≷  k_v = 1595 kN/m, c_v = 0      → v = 100 km/h
//!   ──────────●────────────────  L = 25 m, E = 2.87e9 Pa, I = 2.90 m⁴, m = 2303 kg/m
//!   △                          ○               undamped, smooth, g = 9.81 m/s²
//! ```
//!
//! TEST GOAL: `sprung_mass_response` reproduces the converged values (20–50 modes:
//! w_mid,max = 2.4073 mm at 0.371 s, |ÿ_v|max = 0.1480 m/s² at 0.448 s, y_v,max = 2.590 mm),
//! the 1-mode (Biggs) values 2.3839 mm (0.370 s), 0.1836 m/s² (0.453 s), 2.658 mm, and the
//! 3- and 10-mode rows; static M_v g L³/48EI = 2.2062 mm.
//!
//! Tolerance: half a unit in the last printed digit of each value (e.g. ±5e-5 mm on 2.4073);
//! times ±(0.5 ms printed resolution + 0.1 ms output step). The solution itself is converged
//! to better than 1e-8 relative (rtol 1e-10; see `sprung_mass_identities.rs`).

use spancheck::analytical::{
    sprung_mass_response, time_grid, BeamProps, SprungMass, SprungMassOptions, SprungMassResponse,
    VehicleRun,
};

fn solve(n_modes: usize) -> SprungMassResponse {
    let beam = BeamProps::new(25.0, 2.87e9 * 2.90, 2303.0).unwrap();
    let vehicle = SprungMass {
        mass_kg: 5750.0,
        stiffness_n_per_m: 1595e3,
        damping_n_s_per_m: 0.0,
    };
    let run = VehicleRun::constant_speed(0.0, 100.0 / 3.6);
    let mut opts = SprungMassOptions::new(time_grid(0.9, 1e-4).unwrap());
    opts.n_modes = n_modes;
    sprung_mass_response(&beam, &vehicle, &run, &opts).unwrap()
}

fn close(value: f64, reference: f64, half_ulp: f64, what: &str) {
    assert!(
        (value - reference).abs() <= half_ulp,
        "{what}: {value} vs {reference}"
    );
}

const T_TOL: f64 = 6e-4;

#[test]
fn static_deflection() {
    let beam = BeamProps::new(25.0, 2.87e9 * 2.90, 2303.0).unwrap();
    let w = beam.midspan_static_deflection_central_load_m(5750.0 * 9.81);
    close(w * 1e3, 2.2062, 5e-5, "static");
    close(beam.circular_frequency_rad_per_s(1), 30.02, 5e-3, "ω_b1");
}

/// The benchmark's converged row is "20–50 modes"; 20 modes is asserted because it costs
/// ~16x less than 50 (our 20- and 50-mode values differ by 2e-5 mm, 0 in |ÿ_v|).
#[test]
fn converged_20_modes() {
    let r = solve(20);
    close(
        r.max_beam_displacement.value * 1e3,
        2.4073,
        5e-5,
        "w_mid,max",
    );
    close(r.max_beam_displacement.time_s, 0.371, T_TOL, "t(w_max)");
    close(
        r.max_abs_vehicle_acceleration.value,
        0.1480,
        5e-5,
        "|a_v|max",
    );
    close(
        r.max_abs_vehicle_acceleration.time_s,
        0.448,
        T_TOL,
        "t(a_v)",
    );
    close(
        r.max_vehicle_displacement.value * 1e3,
        2.590,
        5e-4,
        "y_v,max",
    );
    // Ratio to static: DAF 1.091.
    close(
        r.max_beam_displacement.value * 1e3 / 2.2062,
        1.091,
        5e-4,
        "DAF",
    );
}

#[test]
fn one_mode_biggs() {
    let r = solve(1);
    close(
        r.max_beam_displacement.value * 1e3,
        2.3839,
        5e-5,
        "w_mid,max",
    );
    close(r.max_beam_displacement.time_s, 0.370, T_TOL, "t(w_max)");
    close(
        r.max_abs_vehicle_acceleration.value,
        0.1836,
        5e-5,
        "|a_v|max",
    );
    close(
        r.max_abs_vehicle_acceleration.time_s,
        0.453,
        T_TOL,
        "t(a_v)",
    );
    close(
        r.max_vehicle_displacement.value * 1e3,
        2.658,
        5e-4,
        "y_v,max",
    );
}

#[test]
fn three_and_ten_modes() {
    let r = solve(3);
    close(r.max_beam_displacement.value * 1e3, 2.4097, 5e-5, "w3");
    close(r.max_abs_vehicle_acceleration.value, 0.1487, 5e-5, "a3");
    close(r.max_vehicle_displacement.value * 1e3, 2.590, 5e-4, "y3");
    let r = solve(10);
    close(r.max_beam_displacement.value * 1e3, 2.4076, 5e-5, "w10");
    close(r.max_abs_vehicle_acceleration.value, 0.1480, 5e-5, "a10");
    close(r.max_vehicle_displacement.value * 1e3, 2.590, 5e-4, "y10");
}
