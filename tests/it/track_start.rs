//! The start of the modelled track, and how much track is modelled, do not reach the comfort
//! values (issue 24, "Stated windows": doubling the approach changes Wz by < 2 %).
//!
//! Sources and tolerances:
//! - Static deflection of an infinite beam on a Winkler foundation under a point load,
//!   `δ₀ = P·β/(2k)`, `β = (k/4EI)^¼` (Hetényi 1946, *Beams on Elastic Foundation*, §10): the
//!   lowering of a wheel's contact point on rigid ground (`solver::track_start`) must be the
//!   open track's deflection under it, the other wheels' share by Hetényi's
//!   `η(βx) = e^(−βx)(cos βx + sin βx)` included (a bogie's second axle 2.5 m away: −3 %).
//!   Tolerance 2 %: the model's rail is under two Hermite elements per 1/β (0.5 m elements,
//!   1/β ≈ 0.65 m on R2).
//! - Approach independence: the issue's own criterion, < 2 % on Sperling's Wz when the
//!   modelled approach doubles (30 → 60 and 60 → 120 m), on the case `docs/model.md` §13
//!   limitation 8 measured at 2–15 % before the track start was hidden and the lead-in was
//!   tied to the settling time (IR-25.28, FRA class 6, seeds 1 and 3, 30–85 m/s). Smooth
//!   track: < 1 % (the start of the track was the only cause there; 2–4 % before).

use spancheck::fe::Structure;
use spancheck::model::Inventory;
use spancheck::signal::irregularity::IrregularityConfig;
use spancheck::simulate::{self, Request};
use spancheck::solver::coupled::{CoupledSystem, Histories};
use spancheck::solver::profile::Smooth;
use spancheck::solver::vehicle::{Consist, VehicleModel};
use spancheck::solver::Newmark;

use crate::common::seed_inventory;

fn with_approach(approach_m: f64) -> Inventory {
    let mut inv = seed_inventory();
    inv.analysis.approach_length_m = approach_m;
    inv
}

fn wz(inv: &Inventory, bridge: &str, track: &str, v: f64, seed: Option<u64>) -> f64 {
    let req = Request {
        inventory: inv,
        bridge_id: bridge,
        train_id: None,
        speed_m_per_s: v,
        dt_s: None,
        model: VehicleModel::Coach,
        track: Some(track),
        irregularity: seed.map(|seed| IrregularityConfig {
            fra_class: 6,
            seed,
            ..IrregularityConfig::default()
        }),
    };
    let (summary, _) = simulate::run(&req).expect("the run completes");
    summary.sperling_wz.expect("a coach model has Wz")
}

/// A coach standing on rigid ground before the modelled track sits as low as on the open
/// track (the closed form), and crawling onto the track it neither drops nor rises: its
/// carbody on the open approach is where it started. Without the lowering it would start
/// δ₀ higher and drop by δ₀ (0.40 mm on R2) over the transition.
#[test]
fn a_coach_enters_the_modelled_track_at_the_open_tracks_level() {
    let inv = seed_inventory();
    let b = inv.bridge("IR-25.28").unwrap();
    let track = inv.tracks.iter().find(|t| t.id == "R2").unwrap();
    let s = Structure::with_track(b, track, 60.0).unwrap();
    let mut train = inv.trains[0].clone();
    train.coaches.truncate(1);
    train.coaches[0].count = 1;
    let consist = Consist::coaches(&train, &inv.vehicles);
    let newmark = Newmark {
        dt_s: 5e-3,
        beta: 0.25,
        gamma: 0.5,
    };
    let sys = CoupledSystem::new(&s, &consist, newmark).unwrap();

    let (k, _) = track.beam_foundation();
    let ei = track.beam_flexural_rigidity_n_m2();
    let beta = (k / (4.0 * ei)).powf(0.25);
    let p = consist.wheels[0].static_load_n;
    assert!(consist.wheels.iter().all(|w| w.static_load_n == p));
    // Under the front wheel with the coach's four on the open track (Hetényi's η).
    let eta = |x: f64| (-beta * x).exp() * ((beta * x).cos() + (beta * x).sin());
    let o0 = consist.wheels[0].offset_m;
    let delta0: f64 = consist
        .wheels
        .iter()
        .map(|w| p * beta / (2.0 * k) * eta((w.offset_m - o0).abs()))
        .sum();
    let own = p * beta / (2.0 * k);
    assert!(
        delta0 < 0.99 * own,
        "the second axle lifts the rail: {delta0:e} of {own:e} m"
    );
    let table = sys.track_start().expect("a modelled track");
    let offsets: Vec<f64> = consist.wheels.iter().map(|w| w.offset_m).collect();
    let loads: Vec<f64> = consist.wheels.iter().map(|w| w.static_load_n).collect();
    let lowered =
        table.effective_loads_n(&offsets, &loads)[0] * table.open_track_flexibility_m_per_n();
    assert!(
        (lowered / delta0 - 1.0).abs() < 0.02,
        "lowering {lowered:e} m against the closed form {delta0:e} m"
    );

    let v = 2.0;
    let resp = sys.run_keeping(v, &Smooth, Histories::All).unwrap();
    let body = &resp.units[0].carbody_displacement_m;
    let centre = resp.units[0].position_offset_m;
    // The carbody when the coach's centre is 30 m before the entry bearing: every wheel on
    // the open approach (the transition ends 50 m before it), 2.5 s of crawl after the last
    // wheel left the transition.
    let at = |x_centre: f64| {
        let t = (x_centre + centre - resp.front_start_x_m) / v;
        body[(t / resp.dt_s).round() as usize]
    };
    let (start, open) = (body[0], at(-30.0));
    eprintln!(
        "δ₀ {delta0:e} m (own {own:e}), lowering {lowered:e}, start {start:e}, open {open:e}"
    );
    assert!(
        (start / delta0 - 1.0).abs() < 0.02,
        "standing on rigid ground: {start:e} m against δ₀ = {delta0:e} m"
    );
    assert!(
        (open - start).abs() < 0.02 * delta0,
        "on the open track {open:e} m, at the start {start:e} m (δ₀ = {delta0:e} m)"
    );
    // And on the way: no dip or rise of note while the wheels cross the transition.
    let worst = body[..(((-30.0 + centre - resp.front_start_x_m) / v) / resp.dt_s) as usize]
        .iter()
        .map(|q| (q - start).abs())
        .fold(0.0, f64::max);
    assert!(
        worst < 0.05 * delta0,
        "{worst:e} m off level (δ₀ {delta0:e} m)"
    );
}

/// Doubling the modelled approach moves Wz by less than 2 % on the case that moved by
/// 2–15 %, and by less than 1 % on smooth track.
#[test]
fn wz_does_not_follow_the_modelled_approach() {
    let invs = [
        with_approach(30.0),
        with_approach(60.0),
        with_approach(120.0),
    ];
    let mut worst = (0.0_f64, String::new());
    for (track, seeds, tol) in [
        ("R6", vec![Some(1), Some(3)], 0.02),
        ("R6", vec![None], 0.01),
    ] {
        for seed in seeds {
            for v in [30.0, 50.0, 70.0, 85.0] {
                let w: Vec<f64> = invs
                    .iter()
                    .map(|inv| wz(inv, "IR-25.28", track, v, seed))
                    .collect();
                for (i, pair) in w.windows(2).enumerate() {
                    let change = pair[1] / pair[0] - 1.0;
                    let case = format!(
                        "IR-25.28 {track} seed {seed:?} {v} m/s, approach {} → {} m: Wz {:.4} → {:.4} ({:+.2} %)",
                        [30, 60, 120][i],
                        [30, 60, 120][i + 1],
                        pair[0],
                        pair[1],
                        100.0 * change
                    );
                    assert!(change.abs() < tol, "{case}");
                    if change.abs() > worst.0 {
                        worst = (change.abs(), case);
                    }
                }
            }
        }
    }
    eprintln!("largest change: {}", worst.1);
}
