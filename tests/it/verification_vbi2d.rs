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
//! TEST GOAL and tolerance: the minimum over the crossing (t ≤ L/v, 1 ms samples as published)
//! and the midspan displacement at t = 0.2, 0.4, 0.6, 0.8 s within **0.5 %** of the published
//! analytical values, except DampOn at 0.6 s. That published value
//! (−0.30384 mm) carries the time-step error of VBI-2D's own 1 ms scheme: the converged modal
//! reference gives −0.30568 mm (0.6 % away; shown in `analytical/sprung_mass_cantero_vbi2d.rs`
//! with a replica of the published scheme). For that sample the engine is asserted within
//! 0.5 % of the converged reference computed here instead (and its distance to the published
//! value is printed). Every sample of every case is also asserted within 0.5 % of that
//! reference (20 modes, rtol 1e-10, g = 9.81).

use spancheck::analytical::{
    sprung_mass_response, BeamProps, Irregularity, SprungMass, SprungMassOptions, VehicleRun,
};
use spancheck::fe::Structure;
use spancheck::model::Bridge;
use spancheck::solver::coupled::CoupledSystem;
use spancheck::solver::profile::{RailProfile, Ramp, Smooth};
use spancheck::solver::vehicle::Consist;
use spancheck::solver::Newmark;

use crate::common::rel;

const L: f64 = 25.0;
const E: f64 = 3.5e10;
const I: f64 = 1.3901;
const MB: f64 = 18358.0;
const MV: f64 = 5750.0;
const KV: f64 = 1595e3;
const V: f64 = 25.0;
const G: f64 = 9.81;
const DT: f64 = 1e-3;
const SAMPLE_T: [f64; 4] = [0.2, 0.4, 0.6, 0.8];

struct Case {
    name: &'static str,
    ramp: bool,
    c_v: f64,
    /// Published w(SAMPLE_T) [mm], upward positive.
    published_mm: [f64; 4],
    /// Published minimum over the crossing [mm].
    published_min_mm: f64,
}

const CASES: [Case; 3] = [
    Case {
        name: "SprungVeh",
        ramp: false,
        c_v: 0.0,
        published_mm: [-0.25925, -0.39784, -0.35263, -0.17334],
        published_min_mm: -0.41855,
    },
    Case {
        name: "RampOn",
        ramp: true,
        c_v: 0.0,
        published_mm: [-0.25925, -0.41324, -0.22940, -0.32629],
        published_min_mm: -0.46721,
    },
    Case {
        name: "DampOn",
        ramp: true,
        c_v: 4e5,
        published_mm: [-0.25961, -0.44363, -0.30384, -0.08529],
        published_min_mm: -0.46260,
    },
];

/// (case, sample) whose published value carries VBI-2D's time-step error (see header).
const PUBLISHED_OUTLIER: (&str, usize) = ("DampOn", 2);

fn bridge() -> Bridge {
    Bridge {
        id: "VBI2D".into(),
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

/// Engine midspan displacement at SAMPLE_T and its minimum over the crossing t ≤ L/v, mm,
/// upward positive.
fn engine(c: &Case) -> ([f64; 4], f64) {
    let s = Structure::bridge_only(&bridge()).unwrap();
    let mut consist = Consist::empty();
    consist.push_sprung_mass(0.0, MV, KV, c.c_v);
    consist.wheels[0].static_load_n = MV * G;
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
    let ramp = Ramp {
        start_m: L / 3.0,
        end_m: L / 2.0,
        rise_m: 0.01,
    };
    let profile: &dyn RailProfile = if c.ramp { &ramp } else { &Smooth };
    let r = sys.run(V, profile).unwrap();
    let n_cross = (L / V / DT).round() as usize + 1;
    let min = r.midspan_displacement_m[..n_cross]
        .iter()
        .map(|w| -w * 1e3)
        .fold(f64::INFINITY, f64::min);
    (
        SAMPLE_T.map(|t| -r.midspan_displacement_m[(t / DT).round() as usize] * 1e3),
        min,
    )
}

/// Converged modal reference at SAMPLE_T, mm, upward positive.
fn reference(c: &Case) -> [f64; 4] {
    let beam = BeamProps::new(L, E * I, MB).unwrap();
    let vehicle = SprungMass {
        mass_kg: MV,
        stiffness_n_per_m: KV,
        damping_n_s_per_m: c.c_v,
    };
    let mut run = VehicleRun::constant_speed(0.0, V);
    if c.ramp {
        run.irregularity = Irregularity::Ramp {
            start_m: L / 3.0,
            end_m: L / 2.0,
            rise_m: 0.01,
        };
    }
    let mut opts = SprungMassOptions::new(SAMPLE_T.to_vec());
    opts.n_modes = 20;
    opts.gravity_m_per_s2 = G;
    let r = sprung_mass_response(&beam, &vehicle, &run, &opts).unwrap();
    std::array::from_fn(|i| -r.beam_displacement_m[i] * 1e3)
}

#[test]
fn vbi2d_sprung_veh_ramp_on_damp_on() {
    let mut failures = Vec::new();
    for c in &CASES {
        let (w, min) = engine(c);
        let w_ref = reference(c);
        let e_min = rel(min, c.published_min_mm);
        eprintln!(
            "{} min w engine {min:.5} mm, published {:.5} ({e_min:.2e})",
            c.name, c.published_min_mm
        );
        if e_min >= 5e-3 {
            failures.push(format!(
                "{}: min w engine {min:.5} mm vs published {:.5} mm",
                c.name, c.published_min_mm
            ));
        }
        for i in 0..4 {
            let (e_pub, e_ref) = (rel(w[i], c.published_mm[i]), rel(w[i], w_ref[i]));
            eprintln!(
                "{} w({}) engine {:.5} mm, published {:.5} ({:.2e}), reference {:.5} ({:.2e})",
                c.name, SAMPLE_T[i], w[i], c.published_mm[i], e_pub, w_ref[i], e_ref
            );
            if e_ref >= 5e-3 {
                failures.push(format!(
                    "{} w({} s): engine {:.5} mm vs reference {:.5} mm ({:.3} %)",
                    c.name,
                    SAMPLE_T[i],
                    w[i],
                    w_ref[i],
                    e_ref * 100.0
                ));
            }
            if (c.name, i) != PUBLISHED_OUTLIER && e_pub >= 5e-3 {
                failures.push(format!(
                    "{} w({} s): engine {:.5} mm vs published {:.5} mm ({:.3} %)",
                    c.name,
                    SAMPLE_T[i],
                    w[i],
                    c.published_mm[i],
                    e_pub * 100.0
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
