//! Response quantities a verdict rests on (issue 24): the whole deck, wheel unloading, and the
//! convergence of the contact force.
//!
//! TEST GOAL 1 (whole deck, closed form): one 100 kN axle crawling (1 m/s, dt = 5 ms) over the
//! bare 25.28 m span (benchmark 1a beam of benchmarks.md §1.2, 0.5 m elements). Source: the
//! quasi-static limit of a moving point load on a simply supported beam: the deflection at x
//! under a load at a is largest for x = a = L/2, `P·L³/(48·EI)` (any strength-of-materials
//! text; Frýba 1999 ch. 1 for the dynamic amplification 1 + O(S), S = v/(2·f1·L) = 0.005
//! here). The deck record's maximum must sit at midspan (±1 element), equal the midspan
//! probe's maximum bit for bit (the same node) and the closed form within **1 %** (the
//! dynamic increment at S = 0.005 and the FE error of a 0.5 m mesh, < 0.1 %). A symmetric
//! single-mode response cannot put its maximum anywhere else.
//! TEST GOAL 2 (whole deck, antisymmetric mode): the same axle at 120 m/s excites the second
//! (antisymmetric) mode, whose node is at midspan: the filtered deck acceleration over the
//! deck must exceed the midspan value by more than 5 % and lie away from midspan, and no node
//! may exceed the deck value (the maximum is a maximum). Measured when written: 0.488 vs
//! 0.443 m/s² at x = 10.41 m (midspan 12.64 m).
//! TEST GOAL 3 (wheel unloading, static closed form): a WAP-7 locomotive (three-axle bogies,
//! `trains/indian-railways.toml`) crawls at 0.5 m/s (dt = 1 ms) over a raised-cosine bump of height
//! Δz = 10 mm and base 3 m on an effectively rigid deck (EI × 10⁴). A three-axle bogie is a
//! rigid frame on three equal primary springs loaded at its pivot over the centre axle: when
//! the rail under one wheelset rises by Δz (and the others stay level), moment and force
//! balance give the spring compressions (−⅓, +⅔, −⅓)·Δz with the centre wheelset raised and
//! (+⅙, −⅓, +⅙)·Δz with an outer one raised (Δz − Δz/3 − Δz/2 at the raised one), each through
//! the primary spring in series with the contact spring, `k = k_p·k_c/(k_p + k_c)`. So the
//! largest unloading over the crossing is `k·Δz/3` (the centre wheelset when an outer one is
//! on the crest, and the outer ones when the centre is): ΔQ/Q₀ = k·Δz/(3·Q₀) with Q₀ the
//! static wheelset load 201 036 N. The carbody sits on the bogie pivot, so its own motion
//! loads the three wheelsets alike and does not enter (statically determinate above the
//! bogie). Tolerance **3 %**: the bump passes in 6 s, 0.17 Hz against bogie modes of 5 Hz and
//! more (quasi-static within 0.1 %; the carbody's 1 Hz bounce lags by 3 % of a pivot motion
//! that loads the three wheelsets alike, about 0.1 % of ΔQ), plus the rigid-deck residual.
//! TEST GOAL 4 (contact-force convergence): IR-19.4 over track R1 at 70 m/s with FRA class 6,
//! seed 1 — the run in which the previous model lost contact (issue 24) — in the seed
//! inventory's 10-coach LHB train: the minimum contact force on the bridge and its ΔQ/Q₀ change
//! by less than **1 %** from dt = 0.5 to 0.25 ms and from 0.5 to 0.25 m elements (the issue's
//! convergence evidence; tolerance the 2 % solution-check default halved). Measured when
//! written: 127.10 / 127.43 / 127.51 kN at dt 1 / 0.5 / 0.25 ms and 127.40 kN at h = 0.25 m;
//! ΔQ/Q₀ 0.2112 / 0.2091 / 0.2086 and 0.2093 (static wheelset load ≈ 161 kN).

use spancheck::fe::Structure;
use spancheck::model::library::TrainLibrary;
use spancheck::model::{Axle, Train, TrainCoach};
use spancheck::signal::irregularity::IrregularityConfig;
use spancheck::solver::coupled::{CoupledResponse, CoupledSystem};
use spancheck::solver::profile::{ProfileSample, RailProfile};
use spancheck::solver::vehicle::Consist;
use spancheck::solver::{moving_force, Newmark};

use crate::common::{beam_25_28, rel, repo, seed_inventory};

fn newmark(dt_s: f64) -> Newmark {
    Newmark {
        dt_s,
        beta: 0.25,
        gamma: 0.5,
    }
}

fn one_axle() -> Vec<Axle> {
    vec![Axle {
        offset_m: 0.0,
        load_n: 100_000.0,
    }]
}

fn deck_metrics(resp: &CoupledResponse, f1: f64, f3: f64) -> spancheck::metrics::RunMetrics {
    spancheck::metrics::compute(resp, f1, f3).expect("metrics of a finished run")
}

#[test]
fn deck_maximum_of_a_crawling_axle_is_the_closed_form_at_midspan() {
    let b = beam_25_28(0.5, 0.02);
    let s = Structure::bridge_only(&b).unwrap();
    let modes = spancheck::fe::modes::bridge_modes(&b, 3).unwrap();
    let resp = moving_force::run(&s, &one_axle(), 1.0, &newmark(5e-3)).unwrap();
    let m = deck_metrics(&resp, modes.frequencies_hz[0], modes.frequencies_hz[2]);
    let (d, x) = (m.max_deck_displacement_m, m.max_deck_displacement_x_m);
    let mid = resp.max_midspan_displacement_m();
    let closed = 100_000.0 * b.span_m.powi(3) / (48.0 * b.flexural_rigidity_n_m2());
    assert!(
        (x - 0.5 * b.span_m).abs() <= 1e-9,
        "deck maximum at x = {x} m, not midspan"
    );
    // 25.28 m in 51 elements of 0.4957 m: midspan lies inside an element, where the cubic
    // interpolation of the probe exceeds both nodes; the deck maximum takes it.
    assert_eq!(
        d.to_bits(),
        mid.to_bits(),
        "deck {d} m vs midspan probe {mid} m"
    );
    let nodes = resp.deck.max_displacement().unwrap().0;
    assert!(nodes <= d, "nodes {nodes} m above the deck maximum {d} m");
    assert!(rel(d, closed) < 0.01, "deck {d} m vs PL³/48EI {closed} m");
}

#[test]
fn deck_acceleration_of_the_antisymmetric_mode_is_found_off_midspan() {
    let b = beam_25_28(0.5, 0.02);
    let s = Structure::bridge_only(&b).unwrap();
    let modes = spancheck::fe::modes::bridge_modes(&b, 3).unwrap();
    let (f1, f3) = (modes.frequencies_hz[0], modes.frequencies_hz[2]);
    let resp = moving_force::run(&s, &one_axle(), 120.0, &newmark(2.5e-4)).unwrap();
    let m = deck_metrics(&resp, f1, f3);
    let (deck, mid) = (
        m.deck_acceleration_filtered_m_per_s2,
        m.deck_acceleration_filtered_midspan_m_per_s2,
    );
    eprintln!(
        "filtered deck acceleration {deck:.4} m/s² at x = {:.2} m, midspan {mid:.4} m/s²",
        m.deck_acceleration_filtered_x_m
    );
    assert!(deck > 1.05 * mid, "deck {deck} vs midspan {mid}");
    assert!(
        (m.deck_acceleration_filtered_x_m - 0.5 * b.span_m).abs() > 2.0,
        "the maximum of the antisymmetric mode is off midspan"
    );
    // No node above the deck value: the filtered maximum of every node history.
    let cut = m.deck_filter_cutoff_hz;
    for (x, h) in resp.deck.x_m.iter().zip(&resp.deck.acceleration_m_per_s2) {
        let f = spancheck::signal::deck::lowpass_zero_phase(h, resp.dt_s, cut)
            .unwrap()
            .iter()
            .fold(0.0_f64, |m, a| m.max(a.abs()));
        assert!(
            f <= deck * (1.0 + 1e-12),
            "node at {x} m: {f} > deck {deck}"
        );
    }
}

/// A raised-cosine bump of height `h_m` on `[x0, x0 + base]`.
struct Bump {
    x0: f64,
    base: f64,
    h_m: f64,
}

impl RailProfile for Bump {
    fn at(&self, x: f64) -> ProfileSample {
        let s = x - self.x0;
        if !(0.0..=self.base).contains(&s) {
            return ProfileSample::default();
        }
        let a = 2.0 * std::f64::consts::PI / self.base;
        ProfileSample {
            z_m: 0.5 * self.h_m * (1.0 - (a * s).cos()),
            slope: 0.5 * self.h_m * a * (a * s).sin(),
            curvature_per_m: 0.5 * self.h_m * a * a * (a * s).cos(),
        }
    }
}

#[test]
fn wheel_unloading_of_a_three_axle_bogie_over_a_bump_is_the_closed_form() {
    let lib = TrainLibrary::load_dir(&repo("trains")).unwrap();
    let vehicles: Vec<_> = lib.vehicles.into_iter().map(|(v, _)| v).collect();
    let i = vehicles.iter().position(|v| v.id == "WAP-7").unwrap();
    let train = Train {
        id: "loco".into(),
        name: None,
        coaches: vec![TrainCoach {
            vehicle: i,
            count: 1,
        }],
        axle_loads: None,
    };
    let consist = Consist::coaches(&train, &vehicles);
    let mut b = beam_25_28(0.5, 0.02);
    b.youngs_modulus_pa *= 1e4;
    let s = Structure::bridge_only(&b).unwrap();
    let sys = CoupledSystem::new(&s, &consist, newmark(1e-3)).unwrap();
    let dz = 0.01;
    let bump = Bump {
        x0: 11.0,
        base: 3.0,
        h_m: dz,
    };
    let resp = sys.run(0.5, &bump).unwrap();
    let c = &vehicles[i].coach;
    let k = c.primary_stiffness_n_per_m * c.contact_stiffness_n_per_m
        / (c.primary_stiffness_n_per_m + c.contact_stiffness_n_per_m);
    let q0 = resp.static_load_n[0];
    let closed = k * dz / (3.0 * q0);
    let m = deck_metrics(&resp, 100.0, 300.0);
    eprintln!(
        "ΔQ/Q₀ {:.6} vs k·Δz/(3·Q₀) {closed:.6} (Q₀ {q0:.1} N, k {k:.4e} N/m)",
        m.wheel_unloading_ratio
    );
    assert!(
        rel(m.wheel_unloading_ratio, closed) < 0.03,
        "ΔQ/Q₀ {} vs closed form {closed}",
        m.wheel_unloading_ratio
    );
}

/// The minimum contact force on the bridge (N) and ΔQ/Q₀ of IR-19.4, R1, 70 m/s, class 6,
/// seed 1, at `dt_s` and element length `h_m`.
fn contact_on_ir19(dt_s: f64, h_m: f64) -> (f64, f64) {
    let inv = seed_inventory();
    let mut b = inv.bridge("IR-19.4").unwrap().clone();
    b.element_length_m = h_m;
    let track = inv.tracks.iter().find(|t| t.id == "R1").unwrap();
    let s = Structure::with_track(&b, track, inv.analysis.approach_length_m).unwrap();
    let consist = Consist::coaches(&inv.trains[0], &inv.vehicles);
    let spread = inv.trains[0].layout(&inv.vehicles).length_m;
    let cfg = IrregularityConfig {
        fra_class: 6,
        seed: 1,
        ..IrregularityConfig::default()
    };
    let irr = spancheck::simulate::irregularity(&cfg, &s, spread, 70.0).unwrap();
    let sys = CoupledSystem::new(&s, &consist, newmark(dt_s))
        .unwrap()
        .with_irregularity_lead_in();
    let resp = sys
        .run(70.0, &spancheck::simulate::windowed(&s, &irr, 70.0))
        .unwrap();
    assert!(
        resp.contact_loss.is_none(),
        "contact held at dt {dt_s}, h {h_m}"
    );
    let min = resp
        .min_contact_force_on_bridge_n
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let m = deck_metrics(&resp, 100.0, 300.0);
    (min, m.wheel_unloading_ratio)
}

#[test]
fn contact_force_converges_in_dt_and_element_length() {
    let base = contact_on_ir19(5e-4, 0.5);
    let half_dt = contact_on_ir19(2.5e-4, 0.5);
    let half_h = contact_on_ir19(5e-4, 0.25);
    let coarse = contact_on_ir19(1e-3, 0.5);
    eprintln!(
        "min contact force on the bridge, kN: dt 1 ms {:.2}, 0.5 ms {:.2}, 0.25 ms {:.2}, \
         h 0.25 m {:.2}; ΔQ/Q₀ {:.4} {:.4} {:.4} {:.4}",
        coarse.0 / 1e3,
        base.0 / 1e3,
        half_dt.0 / 1e3,
        half_h.0 / 1e3,
        coarse.1,
        base.1,
        half_dt.1,
        half_h.1
    );
    for (what, v) in [("dt/2", half_dt), ("h/2", half_h)] {
        assert!(
            rel(v.0, base.0) < 0.01,
            "{what}: min force {} vs {}",
            v.0,
            base.0
        );
        assert!(
            rel(v.1, base.1) < 0.01,
            "{what}: ΔQ/Q₀ {} vs {}",
            v.1,
            base.1
        );
    }
}
