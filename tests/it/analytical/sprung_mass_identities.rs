//! Sprung-mass (VBI) modal reference: identities and limits.
//!
//! Sources: the moving-force limit of a sprung mass (soft suspension: the contact force tends
//! to M g; Yang, Yau & Wu, *Vehicle–Bridge Interaction Dynamics*, 2004, §2), superposition,
//! time invariance, and static equilibrium after braking to rest.
//!
//! TEST GOAL:
//! 1. soft springs (ω_v ≈ 0.4 rad/s): a 3-axle sprung train gives the exact moving-force
//!    response of `moving_forces_response` (loads M g, 2 % beam damping) — 1e-4 of the peak
//!    (the residual spring-force variation k·w/(M g) ≈ 2e-5);
//! 2. two identical axles at the same offset ≡ one axle with 2M, 2k, 2c — 1e-8 of the peak;
//! 3. starting 5 m before the span on rigid ground = the x0 = 0 run shifted by 5/v — 1e-8;
//! 4. braking to rest at midspan with damped beam and vehicle → static equilibrium
//!    M g L³/48EI (10 modes; truncation 3e-5), vehicle at y = w, acceleration → 0 — 1e-3;
//! 5. self-convergence: rtol 1e-10 vs 1e-12 on the Yang–Yau case agree to 1e-8 relative;
//! 6. invalid input is an error naming the field.

use spancheck::analytical::{
    moving_forces_response, sprung_mass_response, sprung_mass_train_response, time_grid,
    AnalyticalError, BeamProps, ModalDamping, MovingForce, SprungMass, SprungMassOptions,
    TrainAxle, VehicleRun,
};

fn yang_yau_beam() -> BeamProps {
    BeamProps::new(25.0, 2.87e9 * 2.90, 2303.0).unwrap()
}

fn peak_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |a, x| a.max(x.abs()))
}

#[test]
fn soft_suspension_is_the_moving_force_solution() {
    let beam = BeamProps::new(25.28, 31.6e9 * 2.436, 7492.0).unwrap();
    let soft = SprungMass {
        mass_kg: 5750.0,
        stiffness_n_per_m: 1e3,
        damping_n_s_per_m: 0.0,
    };
    let offsets = [0.0, 2.5, 15.0];
    let axles: Vec<TrainAxle> = offsets
        .iter()
        .map(|&o| TrainAxle {
            offset_m: o,
            vehicle: soft,
        })
        .collect();
    let speed = 60.0;
    let times = time_grid((15.0 + 25.28) / speed + 0.2, 1e-3).unwrap();
    let mut opts = SprungMassOptions::new(times.clone());
    opts.n_modes = 20;
    opts.beam_damping = ModalDamping::Uniform(0.02);
    let r = sprung_mass_train_response(
        &beam,
        &axles,
        &VehicleRun::constant_speed(0.0, speed),
        &opts,
    )
    .unwrap();
    let forces: Vec<MovingForce> = offsets
        .iter()
        .map(|&o| MovingForce::new(o, 5750.0 * 9.81))
        .collect();
    let exact = moving_forces_response(
        &beam,
        &forces,
        speed,
        &ModalDamping::Uniform(0.02),
        20,
        beam.span_m / 2.0,
        &times,
    )
    .unwrap();
    let scale = peak_abs(&exact.displacement_m);
    for (a, b) in r.beam_displacement_m.iter().zip(&exact.displacement_m) {
        assert!((a - b).abs() < 1e-4 * scale, "{a} {b}");
    }
    assert_eq!(r.vehicles.len(), 3);
    assert!(r.stats.n_accepted > 0 && r.stats.n_rhs_evals >= 6 * r.stats.n_accepted);
}

#[test]
fn two_identical_axles_equal_one_double_axle() {
    let beam = yang_yau_beam();
    let v = SprungMass {
        mass_kg: 5750.0,
        stiffness_n_per_m: 1595e3,
        damping_n_s_per_m: 2e4,
    };
    let double = SprungMass {
        mass_kg: 2.0 * v.mass_kg,
        stiffness_n_per_m: 2.0 * v.stiffness_n_per_m,
        damping_n_s_per_m: 2.0 * v.damping_n_s_per_m,
    };
    let run = VehicleRun::constant_speed(0.0, 30.0);
    let mut opts = SprungMassOptions::new(time_grid(0.8, 1e-3).unwrap());
    opts.n_modes = 10;
    let axle = TrainAxle {
        offset_m: 0.0,
        vehicle: v,
    };
    let two = sprung_mass_train_response(&beam, &[axle, axle], &run, &opts).unwrap();
    let one = sprung_mass_response(&beam, &double, &run, &opts).unwrap();
    let scale = peak_abs(&one.beam_displacement_m);
    for (a, b) in two.beam_displacement_m.iter().zip(&one.beam_displacement_m) {
        assert!((a - b).abs() < 1e-8 * scale);
    }
    let ys = peak_abs(&one.vehicle_displacement_m);
    for (a, b) in two.vehicles[1]
        .displacement_m
        .iter()
        .zip(&one.vehicle_displacement_m)
    {
        assert!((a - b).abs() < 1e-8 * ys);
    }
}

#[test]
fn start_before_the_span_is_a_time_shift() {
    let beam = yang_yau_beam();
    let v = SprungMass {
        mass_kg: 5750.0,
        stiffness_n_per_m: 1595e3,
        damping_n_s_per_m: 0.0,
    };
    let speed = 100.0 / 3.6;
    let shift = 5.0 / speed;
    let base = time_grid(0.8, 1e-2).unwrap();
    let shifted: Vec<f64> = base.iter().map(|t| t + shift).collect();
    let mut o1 = SprungMassOptions::new(base);
    o1.n_modes = 10;
    let mut o2 = SprungMassOptions::new(shifted);
    o2.n_modes = 10;
    let a = sprung_mass_response(&beam, &v, &VehicleRun::constant_speed(0.0, speed), &o1).unwrap();
    let b = sprung_mass_response(&beam, &v, &VehicleRun::constant_speed(-5.0, speed), &o2).unwrap();
    let scale = peak_abs(&a.beam_displacement_m);
    for (x, y) in a.beam_displacement_m.iter().zip(&b.beam_displacement_m) {
        assert!((x - y).abs() < 1e-8 * scale, "{x} {y}");
    }
    for (x, y) in a.vehicle_position_m.iter().zip(&b.vehicle_position_m) {
        assert!((x - y).abs() < 1e-9);
    }
}

#[test]
fn braking_to_rest_reaches_static_equilibrium() {
    let beam = yang_yau_beam();
    let v = SprungMass {
        mass_kg: 5750.0,
        stiffness_n_per_m: 1595e3,
        damping_n_s_per_m: 2e5,
    };
    // 10 m/s, −5 m/s² from x = 2.5 m: stops at x = 12.5 m (midspan) after 2 s.
    let run = VehicleRun {
        start_position_m: 2.5,
        speed_m_per_s: 10.0,
        acceleration_m_per_s2: -5.0,
        irregularity: spancheck::analytical::Irregularity::Smooth,
    };
    let mut opts = SprungMassOptions::new(time_grid(9.0, 0.05).unwrap());
    opts.n_modes = 10;
    opts.beam_damping = ModalDamping::Uniform(0.05);
    let r = sprung_mass_response(&beam, &v, &run, &opts).unwrap();
    let last = r.times_s.len() - 1;
    assert!((r.vehicle_position_m[last] - 12.5).abs() < 1e-12);
    let st = beam.midspan_static_deflection_central_load_m(5750.0 * 9.81);
    let w = r.beam_displacement_m[last];
    assert!((w - st).abs() < 1e-3 * st, "{w} {st}");
    assert!((r.vehicle_displacement_m[last] - w).abs() < 1e-3 * st);
    assert!(r.vehicle_acceleration_m_per_s2[last].abs() < 1e-3);
    assert!((r.contact_force_n[last] - 5750.0 * 9.81).abs() < 1e-2 * 5750.0);
}

#[test]
fn integrator_self_convergence() {
    let beam = yang_yau_beam();
    let v = SprungMass {
        mass_kg: 5750.0,
        stiffness_n_per_m: 1595e3,
        damping_n_s_per_m: 0.0,
    };
    let run = VehicleRun::constant_speed(0.0, 100.0 / 3.6);
    let mut o = SprungMassOptions::new(time_grid(0.9, 1e-2).unwrap());
    o.n_modes = 10;
    let a = sprung_mass_response(&beam, &v, &run, &o).unwrap();
    o.rtol = 1e-12;
    let b = sprung_mass_response(&beam, &v, &run, &o).unwrap();
    let scale = peak_abs(&b.beam_displacement_m);
    for (x, y) in a.beam_displacement_m.iter().zip(&b.beam_displacement_m) {
        assert!((x - y).abs() < 1e-8 * scale);
    }
    assert!(b.stats.n_accepted > a.stats.n_accepted);
}

#[test]
fn invalid_input_names_the_field() {
    let beam = yang_yau_beam();
    let good = SprungMass {
        mass_kg: 5750.0,
        stiffness_n_per_m: 1595e3,
        damping_n_s_per_m: 0.0,
    };
    let run = VehicleRun::constant_speed(0.0, 10.0);
    let opts = SprungMassOptions::new(vec![0.0, 0.1]);
    let bad = SprungMass {
        mass_kg: -1.0,
        ..good
    };
    match sprung_mass_response(&beam, &bad, &run, &opts) {
        Err(AnalyticalError::InvalidListEntry { list, .. }) => assert_eq!(list, "axles.mass_kg"),
        other => panic!("{other:?}"),
    }
    let mut o = opts.clone();
    o.output_times_s = vec![0.2, 0.1];
    assert!(sprung_mass_response(&beam, &good, &run, &o).is_err());
    o.output_times_s = vec![];
    assert!(sprung_mass_response(&beam, &good, &run, &o).is_err());
    let mut o = opts.clone();
    o.n_modes = 0;
    assert!(sprung_mass_response(&beam, &good, &run, &o).is_err());
    let mut r = run.clone();
    r.irregularity = spancheck::analytical::Irregularity::Ramp {
        start_m: 5.0,
        end_m: 5.0,
        rise_m: 0.01,
    };
    let e = sprung_mass_response(&beam, &good, &r, &opts).unwrap_err();
    assert!(e.to_string().contains("ramp.end_m"), "{e}");
}
