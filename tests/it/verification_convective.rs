//! A wheelset that follows a moving, curved contact path feels the convective acceleration
//! v²·r″ (issue 3: "include the convective terms or state and test why not").
//!
//! spancheck keeps each wheelset's mass on its own DOF, joined to the rail top by the Hertzian
//! contact spring (docs/model.md §5): the convective kinematics of the contact point enter
//! through the wheelset's inertia, not through explicitly differentiated shape functions. This
//! test shows that they do. A rigid deck (E = 1e14 Pa) carries one LHB coach as four
//! sprung-mass axles (sprung mass on the primary suspension over the 1,600 kg wheelset on
//! k_H ≈ 2.5e9 N/m) at v = 40 m/s over a sinusoidal rail-top profile r(x) = A·sin(2πx/λ),
//! A = 0.5 mm, λ = 2 m: every wheelset is base-excited at ω = 2πv/λ (20 Hz), a pure
//! convective effect (∂r/∂t = 0, d²r/dt² = v²·r″).
//!
//! Reference: the exact steady-state harmonic response of the two-DOF axle (sprung mass
//! m_s = P/g − m_w on k_p, c_p; wheelset m_w on k_H) to the base motion, computed in closed form
//! below; its contact-force amplitude |P̂| = k_H·|Ẑ_w − A| is 12.4 kN, dominated by m_w·ω²·A.
//! TEST GOAL: the engine's contact-force swing (max − min)/2 of the front axle, over a run in
//! which the profile is faded in smoothly after the start, equals |P̂| within 2 % (Newmark at
//! dt = 1 ms resolves 20 Hz with 50 steps per period; the period error (ωΔt)²/12 ≈ 0.13 %).
//! Without the convective acceleration (the wheelset riding at the rail-top elevation without
//! its inertia) the swing would be k_p·A-scale, ≈ 0.6 kN: the test would fail by 20×.

use spancheck::fe::Structure;
use spancheck::model::{Bridge, Train, TrainCoach, GRAVITY_M_PER_S2};
use spancheck::solver::coupled::CoupledSystem;
use spancheck::solver::profile::{ProfileSample, RailProfile, Windowed};
use spancheck::solver::vehicle::Consist;
use spancheck::solver::Newmark;

use crate::common::{rel, seed_inventory};

const A: f64 = 0.5e-3;
const LAMBDA: f64 = 2.0;
const V: f64 = 40.0;

struct Sine;

impl RailProfile for Sine {
    fn at(&self, x: f64) -> ProfileSample {
        let k = 2.0 * std::f64::consts::PI / LAMBDA;
        ProfileSample {
            z_m: A * (k * x).sin(),
            slope: A * k * (k * x).cos(),
            curvature_per_m: -A * k * k * (k * x).sin(),
        }
    }
}

/// |k_H·(Ẑ_w − Â)| for the base-excited two-DOF axle at circular frequency `w`.
fn contact_amplitude(ms: f64, mw: f64, kp: f64, cp: f64, kh: f64, w: f64) -> f64 {
    // Complex arithmetic on (re, im) pairs.
    let mul = |a: (f64, f64), b: (f64, f64)| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
    let div = |a: (f64, f64), b: (f64, f64)| {
        let d = b.0 * b.0 + b.1 * b.1;
        ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
    };
    let s = (kp, cp * w); // k_p + iωc_p
                          // Sprung mass: (−ω²m_s + s)·Y = s·Z  →  Y = s/(s − ω²m_s)·Z.
    let t = div(s, (s.0 - w * w * ms, s.1));
    // Wheelset: (−ω²m_w + s + k_H)·Z − s·Y = k_H·R  →  Z = k_H / (−ω²m_w + s + k_H − s·t)·R.
    let st = mul(s, t);
    let den = (-w * w * mw + s.0 + kh - st.0, s.1 - st.1);
    let z = div((kh, 0.0), den);
    kh * ((z.0 - 1.0).powi(2) + z.1.powi(2)).sqrt() * A
}

#[test]
fn wheelset_feels_the_convective_acceleration_of_a_curved_contact_path() {
    let inv = seed_inventory();
    let p = inv.vehicles[0].coach;
    let deck = Bridge {
        id: "RIGID".into(),
        span_m: 20.0,
        youngs_modulus_pa: 1e14,
        second_moment_m4: 2.0,
        mass_per_length_kg_per_m: 8000.0,
        damping_ratio: 0.02,
        element_length_m: 0.5,
        ..Default::default()
    };
    let s = Structure::bridge_only(&deck).unwrap();
    let train = Train {
        id: "T".into(),
        name: None,
        coaches: vec![TrainCoach {
            vehicle: 0,
            count: 1,
        }],
        axle_loads: None,
    };
    let consist = Consist::sprung_masses(&train, &inv.vehicles);
    let sys = CoupledSystem::new(
        &s,
        &consist,
        Newmark {
            dt_s: 1e-3,
            beta: 0.25,
            gamma: 0.5,
        },
    )
    .unwrap();
    // Fade the profile in after the start (x = 5 … 15 m) so every axle starts at rest.
    let profile = Windowed {
        inner: &Sine,
        start_m: 5.0,
        end_m: 1e4,
        taper_m: 10.0,
    };
    let r = sys.run(V, &profile).unwrap();
    let swing = 0.5 * (r.max_contact_force_n[0] - r.min_contact_force_n[0]);

    let front_axle_load = p.axles()[0].1;
    let ms = front_axle_load / GRAVITY_M_PER_S2 - p.wheelset_mass_kg;
    let w = 2.0 * std::f64::consts::PI * V / LAMBDA;
    let exact = contact_amplitude(
        ms,
        p.wheelset_mass_kg,
        p.primary_stiffness_n_per_m,
        p.primary_damping_n_s_per_m,
        p.contact_stiffness_n_per_m,
        w,
    );
    println!("contact-force swing {swing:.1} N, exact {exact:.1} N");
    assert!(exact > 10e3 && exact < 15e3, "reference {exact} N");
    assert!(
        rel(swing, exact) < 0.02,
        "contact-force swing {swing:.1} N vs exact {exact:.1} N"
    );
    assert!(r.contact_loss.is_none());
}
