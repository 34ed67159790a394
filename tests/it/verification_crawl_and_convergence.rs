//! Coupled engine: quasi-static (crawl) limit, convergence in dt and element length,
//! determinism and divergence detection (issue 3).
//!
//! Source: the quasi-static limit of any moving-load model (at v → 0 inertia vanishes, so a
//! coach and constant axle forces of its static loads load the structure identically; Frýba's
//! amplification at S = v/(2 f1 L) = 0.0025 is 1 + O(S)); convergence and determinism are the
//! engine's own properties (issue 3).
//!
//! TEST GOAL 1 (crawl): at 1 m/s, the 10-DOF coach model and the moving-force model of the same
//! train (seed inventory, 10 LHB coaches) give the same maximum deck midspan deflection within
//! **0.5 %**, over track R2 and on the bare deck; on the bare deck the coach's maximum is also
//! within 1 % of the exact static maximum of the train (`max_static_midspan`; the quasi-static
//! bound of `moving_force_limits.rs`). Parameters: IR-25.28, approach 30 m, elements 0.5 m,
//! dt = **5 ms** (5 mm of travel per step), for both models: at 1 m/s nothing above the
//! structure's first mode (7.9 Hz, 25 steps per period) is excited and Newmark average
//! acceleration is unconditionally stable. Measured when this test was written: coach vs
//! moving force 4.0e-6 (track R2) and 7.0e-6 (no track) at 5 ms, and 4.0e-6 / 1.9e-6 at the
//! production 1 ms (~320 k steps per coach run, 48 s — too slow for the suite); a 2-coach
//! train gives the same maximum (2.304776 mm over R2) since the span holds at most the axles
//! of two adjacent coaches.
//! TEST GOAL 2 (convergence, 44 m/s, 10 LHB coaches, track R2): halving dt (1 → 0.5 ms) and the
//! element length (0.5 → 0.25 m) together changes the peak deck midspan displacement by less
//! than **0.5 %**; the change of the peak carbody acceleration is printed and asserted below
//! 5 % (a sanity bound: the acceleration is a second derivative and converges more slowly).
//! TEST GOAL 3: two identical coupled runs are bit-identical.
//! TEST GOAL 4: a run that blows up (a ramp rising 5 m, or a profile returning NaN) stops with
//! `Error::Diverged` naming the time and the cause, instead of returning numbers.

use spancheck::error::Error;
use spancheck::fe::Structure;
use spancheck::model::{Train, TrainCoach};
use spancheck::solver::coupled::{CoupledResponse, CoupledSystem};
use spancheck::solver::profile::{ProfileSample, RailProfile, Ramp, Smooth};
use spancheck::solver::vehicle::Consist;
use spancheck::solver::{moving_force, static_ref, Newmark};

use crate::common::{rel, seed_inventory};

fn newmark(dt_s: f64) -> Newmark {
    Newmark {
        dt_s,
        beta: 0.25,
        gamma: 0.5,
    }
}

fn lhb(count: usize) -> Train {
    Train {
        id: format!("LHB-{count}"),
        name: None,
        coaches: vec![TrainCoach { vehicle: 0, count }],
        axle_loads: None,
    }
}

fn structure(h: f64, track: bool) -> Structure {
    let inv = seed_inventory();
    let mut b = inv.bridge("IR-25.28").unwrap().clone();
    b.element_length_m = h;
    if track {
        Structure::with_track(&b, inv.track("R2").unwrap(), 30.0).unwrap()
    } else {
        Structure::bridge_only(&b).unwrap()
    }
}

fn coach_run(
    s: &Structure,
    train: &Train,
    v: f64,
    dt: f64,
    profile: &dyn RailProfile,
) -> spancheck::error::Result<CoupledResponse> {
    let inv = seed_inventory();
    let consist = Consist::coaches(train, &inv.vehicles);
    CoupledSystem::new(s, &consist, newmark(dt))?.run(v, profile)
}

#[test]
fn crawl_coach_equals_moving_force_with_and_without_track() {
    let inv = seed_inventory();
    let train = lhb(10);
    let axles = train.layout(&inv.vehicles).axles;
    let dt = 5e-3;
    for track in [true, false] {
        let s = structure(0.5, track);
        let coach = coach_run(&s, &train, 1.0, dt, &Smooth).unwrap();
        let mf = moving_force::run(&s, &axles, 1.0, &newmark(dt)).unwrap();
        let (a, b) = (
            coach.max_midspan_displacement_m(),
            mf.max_midspan_displacement_m(),
        );
        eprintln!(
            "crawl, track {track}: coach {:.6} mm, moving force {:.6} mm, rel {:.2e}",
            a * 1e3,
            b * 1e3,
            rel(a, b)
        );
        assert!(
            rel(a, b) < 5e-3,
            "track {track}: coach {a} m vs moving force {b} m"
        );
        if !track {
            let (d_sta, _) = static_ref::max_static_midspan(&s, &axles).unwrap();
            eprintln!(
                "crawl, no track: coach vs exact static {:.2e}",
                rel(a, d_sta)
            );
            assert!(rel(a, d_sta) < 1e-2, "coach {a} m vs static {d_sta} m");
        }
    }
}

#[test]
fn coach_peak_converges_in_dt_and_element_length_at_44_m_per_s() {
    let train = lhb(10);
    let coarse = coach_run(&structure(0.5, true), &train, 44.0, 1e-3, &Smooth).unwrap();
    let fine = coach_run(&structure(0.25, true), &train, 44.0, 5e-4, &Smooth).unwrap();
    let (wa, wb) = (
        coarse.max_midspan_displacement_m(),
        fine.max_midspan_displacement_m(),
    );
    let (aa, ab) = (
        coarse.max_carbody_acceleration_m_per_s2(),
        fine.max_carbody_acceleration_m_per_s2(),
    );
    eprintln!(
        "convergence 44 m/s: w {:.6} → {:.6} mm ({:.2e}); carbody acc {aa:.5} → {ab:.5} m/s² ({:.2e})",
        wa * 1e3,
        wb * 1e3,
        rel(wa, wb),
        rel(aa, ab)
    );
    assert!(
        rel(wa, wb) < 5e-3,
        "peak deck displacement {wa} (1 ms, 0.5 m) vs {wb} (0.5 ms, 0.25 m)"
    );
    assert!(
        rel(aa, ab) < 5e-2,
        "peak carbody acceleration {aa} (1 ms, 0.5 m) vs {ab} (0.5 ms, 0.25 m)"
    );
}

#[test]
fn coupled_runs_are_bit_identical() {
    let s = structure(0.5, true);
    let ramp = Ramp {
        start_m: 5.0,
        end_m: 15.0,
        rise_m: 2e-3,
    };
    let a = coach_run(&s, &lhb(2), 44.0, 1e-3, &ramp).unwrap();
    let b = coach_run(&s, &lhb(2), 44.0, 1e-3, &ramp).unwrap();
    assert!(a.max_midspan_displacement_m() > 0.0);
    assert_eq!(a, b);
}

/// A profile that is NaN beyond `from_m`.
struct NanBeyond {
    from_m: f64,
}

impl RailProfile for NanBeyond {
    fn at(&self, x_m: f64) -> ProfileSample {
        if x_m > self.from_m {
            ProfileSample {
                z_m: f64::NAN,
                slope: f64::NAN,
                curvature_per_m: f64::NAN,
            }
        } else {
            ProfileSample::default()
        }
    }
}

/// Runs one coach at 20 m/s over `profile` and returns the divergence (time, cause, message).
fn diverged(profile: &dyn RailProfile) -> (f64, String, String) {
    let s = structure(0.5, true);
    match coach_run(&s, &lhb(1), 20.0, 1e-3, profile) {
        Ok(r) => panic!(
            "run did not fail; max deck displacement {} m",
            r.max_midspan_displacement_m()
        ),
        Err(e) => {
            let msg = e.to_string();
            match e {
                Error::Diverged { time_s, cause, .. } => (time_s, cause, msg),
                other => panic!("expected Error::Diverged, got {other}"),
            }
        }
    }
}

#[test]
fn absurd_ramp_is_reported_as_divergence() {
    // The front wheel starts at the rail's entry end (x = −30 m) and reaches the ramp start
    // (x = 5 m) at t = 35/20 = 1.75 s.
    let (t, cause, msg) = diverged(&Ramp {
        start_m: 5.0,
        end_m: 10.0,
        rise_m: 5.0,
    });
    eprintln!("ramp: {msg}");
    assert!((1.75..=2.5).contains(&t), "divergence time {t} s: {msg}");
    assert!(cause.contains("unbounded growth"), "{msg}");
    assert!(msg.contains("diverged") && msg.contains("t = "), "{msg}");
}

#[test]
fn nan_profile_is_reported_as_divergence() {
    let (t, cause, msg) = diverged(&NanBeyond { from_m: 10.0 });
    eprintln!("NaN: {msg}");
    // The front wheel reaches x = 10 m at t = 40/20 = 2 s.
    assert!(
        (2.0..=2.0 + 2e-3).contains(&t),
        "divergence time {t} s: {msg}"
    );
    assert!(cause.contains("non-finite"), "{msg}");
    assert!(msg.contains("diverged") && msg.contains("t = "), "{msg}");
}
