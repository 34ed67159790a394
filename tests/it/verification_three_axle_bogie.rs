//! Vehicles with three-axle bogies (12 DOFs): statics by the lever rule, the coupled solver's
//! static state, and the crawl limit (issue 27 item 4, "three-axle bogie statics by the lever
//! rule").
//!
//! Source: rigid-body statics. The carbody weight m_c·g splits between the bogies by moment
//! balance about its centre of gravity (front share m_c·L1/(L1+L2), rear m_c·L2/(L1+L2)). A
//! three-axle bogie is a rigid frame loaded at its pivot, over the centre axle, resting on three
//! equal primary springs at −Lb, 0, +Lb: by symmetry it settles without pitching, so the three
//! springs compress alike and carry equal shares, (carbody share + bogie mass)/3 each; every
//! wheelset adds its own weight. Hand computations (g = 9.806 65 m/s²):
//!
//! * Asymmetric test vehicle: length 20 m (centre at 10 m), L1 = 5 m, L2 = 7 m, axle base 3 m,
//!   m_c = 60 000 kg, bogie 9 000 kg, wheelset 2 000 kg. Front share 60 000·5/12 = 25 000 kg,
//!   rear 35 000 kg. Front axles (25 000 + 9 000)/3 + 2 000 = 13 333.333 kg = 130 755.33 N,
//!   at 10 − 7 = 3 m ∓ 1.5 m: 1.5, 3.0, 4.5 m behind the front; rear axles
//!   (35 000 + 9 000)/3 + 2 000 = 16 666.667 kg = 163 444.17 N at 10 + 5 = 15 m: 13.5, 15.0,
//!   16.5 m. Total 3·(130 755.33 + 163 444.17) = 882 598.5 N = (60 000 + 18 000 + 12 000)·g.
//! * The library's WAP-7 (`trains/indian-railways.toml`): m_c = 84 800 kg, L1 = L2 = 6 m,
//!   bogie 9 500 kg, wheelset 3 200 kg: every axle (42 400 + 9 500)/3 + 3 200 = 20 500 kg =
//!   201 036.33 N, the sourced 20.5 t; axles at 2.431, 4.281, 6.131, 14.431, 16.281, 18.131 m
//!   behind the front (the reference note's derived list, en1991-2-dynamic.md §2.3).
//!
//! TEST GOAL 1: `CoachParams::axles` gives these positions within 1e-12 m and loads within
//! 1e-12 relative.
//! TEST GOAL 2: `CoupledSystem::static_state` (unstrained springs, every body's weight) with
//! the vehicle standing on rigid, smooth ground (every wheel off the modelled beam, with and
//! without a track) gives contact forces equal to the hand-computed axle loads within **1e-9
//! relative** (a linear static solve: round-off only), every secondary spring compressed by
//! its carbody share·g/k_s, every primary by (P − m_w·g)/k_p, and no bogie pitch (|φ_b|·Lb
//! below 1e-9 of the primary compression). Standing on the flexible deck a three-axle bogie
//! is statically indeterminate: the deck deflects differently under its three axles and the
//! shares move apart (0.06 % for the asymmetric vehicle on the 25.28 m span, measured), so
//! there only the total (the vehicle's weight, 1e-9) and the shares within 0.5 % are checked.
//! TEST GOAL 3 (crawl): a WAP-7 hauling two LHB coaches at 1 m/s over the bare 25.28 m deck:
//! the coupled model's peak midspan deflection equals the moving-force model's of the same
//! axle loads within **0.5 %** and the exact static maximum within 1 % (the quasi-static limit,
//! as `verification_crawl_and_convergence.rs` checks for the four-axle coach).

use spancheck::fe::Structure;
use spancheck::model::library::TrainLibrary;
use spancheck::model::{CoachParams, Train, TrainCoach, Vehicle, GRAVITY_M_PER_S2};
use spancheck::solver::coupled::CoupledSystem;
use spancheck::solver::profile::Smooth;
use spancheck::solver::vehicle::Consist;
use spancheck::solver::{moving_force, static_ref, Newmark};

use crate::common::{rel, repo, seed_inventory};

const G: f64 = GRAVITY_M_PER_S2;

fn library() -> TrainLibrary {
    TrainLibrary::load_dir(&repo("trains")).expect("the shipped library loads")
}

fn wap7() -> Vehicle {
    library()
        .vehicles
        .into_iter()
        .map(|(v, _)| v)
        .find(|v| v.id == "WAP-7")
        .expect("WAP-7 in the library")
}

/// The asymmetric hand-computed vehicle of the module docs.
fn asymmetric() -> Vehicle {
    let mut coach = wap7().coach;
    coach = CoachParams {
        length_m: 20.0,
        carbody_mass_kg: 60_000.0,
        bogie_mass_kg: 9_000.0,
        wheelset_mass_kg: 2_000.0,
        rear_bogie_distance_m: 5.0,
        front_bogie_distance_m: 7.0,
        axle_base_m: 3.0,
        ..coach
    };
    Vehicle {
        id: "ASYM".into(),
        name: None,
        coach,
    }
}

fn one(vehicle: usize) -> Train {
    Train {
        id: "one".into(),
        name: None,
        coaches: vec![TrainCoach { vehicle, count: 1 }],
        axle_loads: None,
    }
}

/// Hand-computed axle list of a vehicle (module docs): (offset m, load N).
fn hand(v: &str) -> Vec<(f64, f64)> {
    match v {
        "ASYM" => {
            let f = 13_333.333_333_333_334 * G;
            let r = 16_666.666_666_666_668 * G;
            vec![
                (1.5, f),
                (3.0, f),
                (4.5, f),
                (13.5, r),
                (15.0, r),
                (16.5, r),
            ]
        }
        _ => {
            let p = 20_500.0 * G;
            [2.431, 4.281, 6.131, 14.431, 16.281, 18.131]
                .map(|x| (x, p))
                .to_vec()
        }
    }
}

#[test]
fn three_axle_lever_rule_matches_hand_computation() {
    for v in [asymmetric(), wap7()] {
        let axles = v.coach.axles();
        let want = hand(&v.id);
        assert_eq!(axles.len(), 6, "{}", v.id);
        for (k, (&(x, p), &(wx, wp))) in axles.iter().zip(&want).enumerate() {
            assert!(
                (x - wx).abs() < 1e-12,
                "{} axle {k}: at {x} m, want {wx} m",
                v.id
            );
            assert!(rel(p, wp) < 1e-12, "{} axle {k}: {p} N, want {wp} N", v.id);
        }
        let total: f64 = axles.iter().map(|a| a.1).sum();
        assert!(
            rel(total, v.coach.total_mass_kg() * G) < 1e-12,
            "{} total",
            v.id
        );
    }
    // The hand numbers themselves: 130 754.33 N and 163 444.17 N; 201 036.33 N.
    assert!((hand("ASYM")[0].1 - 130_755.33).abs() < 0.01);
    assert!((hand("ASYM")[5].1 - 163_444.17).abs() < 0.01);
    assert!((hand("WAP-7")[0].1 - 201_036.33).abs() < 0.01);
}

fn check_static(v: &Vehicle, s: &Structure, front_x: f64, rigid: bool, what: &str) {
    let vehicles = vec![v.clone()];
    let consist = Consist::coaches(&one(0), &vehicles);
    assert_eq!(consist.units.len(), 1);
    assert_eq!(
        consist.n_dof, 12,
        "{what}: carbody, two bogies, six wheelsets"
    );
    assert_eq!(consist.wheels.len(), 6);
    let st = CoupledSystem::static_state(s, &consist, front_x).unwrap();
    let tol = 1e-9;
    let want = hand(&v.id);
    let total: f64 = st.contact_force_n.iter().sum();
    assert!(
        rel(total, v.coach.total_mass_kg() * G) < tol,
        "{what}: total {total} N"
    );
    if !rigid {
        for (w, (&force, &(_, load))) in st.contact_force_n.iter().zip(&want).enumerate() {
            assert!(
                rel(force, load) < 5e-3,
                "{what}: wheel {w} contact force {force} N vs lever-rule load {load} N"
            );
        }
        return;
    }
    for (w, (&force, &(_, load))) in st.contact_force_n.iter().zip(&want).enumerate() {
        assert!(
            rel(force, load) < tol,
            "{what}: wheel {w} contact force {force} N vs hand axle load {load} N"
        );
    }
    let p = &v.coach;
    let q = &st.vehicle_q;
    let (l1, l2, lb) = (
        p.rear_bogie_distance_m,
        p.front_bogie_distance_m,
        0.5 * p.axle_base_m,
    );
    let (yc, pc, ybr, pbr, ybf, pbf) = (q[0], q[1], q[2], q[3], q[4], q[5]);
    let ks = p.secondary_stiffness_n_per_m;
    let front_share = p.carbody_mass_kg * l1 / (l1 + l2) * G;
    let rear_share = p.carbody_mass_kg * l2 / (l1 + l2) * G;
    let sec_front = (yc + l2 * pc) - ybf;
    let sec_rear = (yc - l1 * pc) - ybr;
    assert!(
        rel(sec_front, front_share / ks) < tol,
        "{what}: front secondary"
    );
    assert!(
        rel(sec_rear, rear_share / ks) < tol,
        "{what}: rear secondary"
    );
    // Wheelsets front first: front bogie (+Lb, 0, −Lb), rear bogie (+Lb, 0, −Lb).
    let bogie = [
        (ybf, pbf, lb),
        (ybf, pbf, 0.0),
        (ybf, pbf, -lb),
        (ybr, pbr, lb),
        (ybr, pbr, 0.0),
        (ybr, pbr, -lb),
    ];
    for (w, &(yb, pb, e)) in bogie.iter().enumerate() {
        let primary = (yb + e * pb) - q[6 + w];
        let want_c = (want[w].1 - p.wheelset_mass_kg * G) / p.primary_stiffness_n_per_m;
        assert!(
            rel(primary, want_c) < tol,
            "{what}: wheelset {w} primary {primary} m vs {want_c} m"
        );
        assert!(
            (pb * lb).abs() < tol * want_c,
            "{what}: bogie pitches by {pb} rad under a symmetric load"
        );
    }
}

#[test]
fn coupled_static_state_of_three_axle_bogies_gives_the_axle_loads() {
    let inv = seed_inventory();
    let deck = inv.bridge("IR-25.28").unwrap();
    let track = inv.track("R2").unwrap();
    let bare = Structure::bridge_only(deck).unwrap();
    let on_track = Structure::with_track(deck, track, 30.0).unwrap();
    for v in [asymmetric(), wap7()] {
        // Front 300 m past the exit: every wheel beyond the modelled rail, on rigid ground.
        check_static(
            &v,
            &on_track,
            300.0,
            true,
            &format!("{} on rigid ground", v.id),
        );
        check_static(
            &v,
            &bare,
            300.0,
            true,
            &format!("{} beyond the bare deck", v.id),
        );
        // Front at 22 m: every wheel on the span (statically indeterminate bogies).
        check_static(
            &v,
            &bare,
            22.0,
            false,
            &format!("{} on the bare deck", v.id),
        );
        check_static(
            &v,
            &on_track,
            22.0,
            false,
            &format!("{} on the span, R2", v.id),
        );
    }
}

#[test]
fn crawl_of_a_co_co_locomotive_equals_its_moving_forces() {
    let lib = library();
    let vehicles: Vec<Vehicle> = lib.vehicles.iter().map(|(v, _)| v.clone()).collect();
    let loco = vehicles.iter().position(|v| v.id == "WAP-7").unwrap();
    let coach = vehicles.iter().position(|v| v.id == "LHB-coach").unwrap();
    let train = Train {
        id: "WAP7+LHB-2".into(),
        name: None,
        coaches: vec![
            TrainCoach {
                vehicle: loco,
                count: 1,
            },
            TrainCoach {
                vehicle: coach,
                count: 2,
            },
        ],
        axle_loads: None,
    };
    let inv = seed_inventory();
    let s = Structure::bridge_only(inv.bridge("IR-25.28").unwrap()).unwrap();
    let nm = Newmark {
        dt_s: 5e-3,
        beta: 0.25,
        gamma: 0.5,
    };
    let consist = Consist::coaches(&train, &vehicles);
    assert_eq!(consist.n_dof, 12 + 2 * 10);
    let axles = train.layout(&vehicles).axles;
    assert_eq!(axles.len(), 6 + 2 * 4);
    let coupled = CoupledSystem::new(&s, &consist, nm)
        .unwrap()
        .run(1.0, &Smooth)
        .unwrap();
    let mf = moving_force::run(&s, &axles, 1.0, &nm).unwrap();
    let (a, b) = (
        coupled.max_midspan_displacement_m(),
        mf.max_midspan_displacement_m(),
    );
    let (d_sta, _) = static_ref::max_static_midspan(&s, &axles).unwrap();
    eprintln!(
        "crawl WAP-7 + 2 LHB: coupled {:.6} mm, moving force {:.6} mm ({:.2e}), static {:.6} mm ({:.2e})",
        a * 1e3,
        b * 1e3,
        rel(a, b),
        d_sta * 1e3,
        rel(a, d_sta)
    );
    assert!(rel(a, b) < 5e-3, "coupled {a} m vs moving force {b} m");
    assert!(rel(a, d_sta) < 1e-2, "coupled {a} m vs static {d_sta} m");
}
