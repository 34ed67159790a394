//! A 10-DOF LHB coach standing still on the structure reproduces its static axle loads and
//! spring compressions (issue 3).
//!
//! Source: statics of the seed paper's coach (Fig. 1, Eq. 1–6, Table 1): the carbody weight
//! m_c·g splits between the bogies by the lever rule (front share m_c·L1/(L1+L2), rear share
//! m_c·L2/(L1+L2)); each bogie carries half its carbody share and half its own weight to each of
//! its wheelsets; each wheelset adds its own weight. So, with displacements positive down,
//!
//! * secondary spring over bogie b: (y_c ± L·φ_c) − y_b = carbody share_b·g / k_s,
//! * primary spring of wheelset w: (y_b ± Lb·φ_b) − z_w = (P_w − m_w·g) / k_p,
//! * Hertzian contact of wheelset w: z_w − w_rail(x_w) = P_w / k_H,
//!
//! with P_w = `CoachParams::axles()` (g = `GRAVITY_M_PER_S2`).
//!
//! TEST GOAL: `CoupledSystem::static_state` (unstrained springs, every body's weight applied)
//! gives contact forces equal to P_w within **1e-9 relative** and the three compressions above
//! within 1e-9 relative — a linear static solve is exact up to round-off. Checked for one coach
//! standing on the span over track R2, on the approach over track R2 (no deck involved), and on
//! the bare deck (track none). The seed inventory's LHB: m_c = 46 720 kg, bogie 6 300 kg,
//! wheelset 1 600 kg, L1 = L2 = 7.45 m, Lb = 1.28 m, k_p = 1.106e6, k_s = 6.12e5 N/m, k_H
//! from the Hertz formula (2.5e9 N/m).

use spancheck::fe::Structure;
use spancheck::model::{Train, TrainCoach, GRAVITY_M_PER_S2};
use spancheck::solver::coupled::CoupledSystem;
use spancheck::solver::vehicle::Consist;

use crate::common::{rel, seed_inventory};

fn one_coach() -> Train {
    Train {
        id: "LHB-1".into(),
        name: None,
        coaches: vec![TrainCoach {
            vehicle: 0,
            count: 1,
        }],
        axle_loads: None,
    }
}

fn check(s: &Structure, front_x: f64, what: &str) {
    let inv = seed_inventory();
    let p = inv.vehicles[0].coach;
    let consist = Consist::coaches(&one_coach(), &inv.vehicles);
    assert_eq!(consist.units.len(), 1);
    assert_eq!(consist.wheels.len(), 4);
    let st = CoupledSystem::static_state(s, &consist, front_x).unwrap();
    let g = GRAVITY_M_PER_S2;
    let axles = p.axles();
    let beam = s.running_beam();
    let (x0, x1) = beam.extent();
    let tol = 1e-9;
    // Axle loads.
    for (w, (&force, &(off, load))) in st.contact_force_n.iter().zip(&axles).enumerate() {
        let x = front_x - off;
        assert!((x0..=x1).contains(&x), "{what}: wheel {w} off the beam");
        assert!(
            rel(force, load) < tol,
            "{what}: wheel {w} contact force {force} N vs axle load {load} N"
        );
    }
    let total: f64 = st.contact_force_n.iter().sum();
    assert!(rel(total, p.total_mass_kg() * g) < tol, "{what}: total");
    // Spring compressions.
    let q = &st.vehicle_q;
    let (l1, l2, lb) = (
        p.rear_bogie_distance_m,
        p.front_bogie_distance_m,
        0.5 * p.axle_base_m,
    );
    let (yc, pc, ybr, pbr, ybf, pbf) = (q[0], q[1], q[2], q[3], q[4], q[5]);
    let front_share = p.carbody_mass_kg * l1 / (l1 + l2) * g;
    let rear_share = p.carbody_mass_kg * l2 / (l1 + l2) * g;
    let ks = p.secondary_stiffness_n_per_m;
    let sec_front = (yc + l2 * pc) - ybf;
    let sec_rear = (yc - l1 * pc) - ybr;
    assert!(
        rel(sec_front, front_share / ks) < tol,
        "{what}: front secondary {sec_front} m vs {}",
        front_share / ks
    );
    assert!(
        rel(sec_rear, rear_share / ks) < tol,
        "{what}: rear secondary {sec_rear} m vs {}",
        rear_share / ks
    );
    // Wheelsets front first: front bogie (+Lb, −Lb), rear bogie (+Lb, −Lb).
    let bogie = [
        (ybf, pbf, lb),
        (ybf, pbf, -lb),
        (ybr, pbr, lb),
        (ybr, pbr, -lb),
    ];
    for (w, &(yb, pb, e)) in bogie.iter().enumerate() {
        let zw = q[6 + w];
        let (off, load) = axles[w];
        let primary = (yb + e * pb) - zw;
        let want = (load - p.wheelset_mass_kg * g) / p.primary_stiffness_n_per_m;
        assert!(
            rel(primary, want) < tol,
            "{what}: wheelset {w} primary {primary} m vs {want} m"
        );
        let contact = zw - beam.value_at(front_x - off, &st.structure_u);
        let want = load / p.contact_stiffness_n_per_m;
        assert!(
            rel(contact, want) < tol,
            "{what}: wheelset {w} contact {contact} m vs {want} m"
        );
    }
}

#[test]
fn coach_standing_on_span_over_track() {
    let inv = seed_inventory();
    let s = Structure::with_track(
        inv.bridge("IR-25.28").unwrap(),
        inv.track("R2").unwrap(),
        30.0,
    )
    .unwrap();
    // Front at 24 m: wheels at 20.73, 18.17, 5.83 and 3.27 m, all on the span.
    check(&s, 24.0, "track R2, on the span");
}

#[test]
fn coach_standing_on_approach_over_track() {
    let inv = seed_inventory();
    let s = Structure::with_track(
        inv.bridge("IR-25.28").unwrap(),
        inv.track("R2").unwrap(),
        30.0,
    )
    .unwrap();
    // Front at −1 m: wheels between −4.27 and −21.73 m (the last in the transition zone).
    check(&s, -1.0, "track R2, on the approach");
}

#[test]
fn coach_standing_on_bare_deck() {
    let inv = seed_inventory();
    let s = Structure::bridge_only(inv.bridge("IR-25.28").unwrap()).unwrap();
    check(&s, 24.0, "track none, on the deck");
}
