//! Sprung mass on a simple beam — Cantero's VBI-2D verification set (SprungVeh, RampOn,
//! DampOn, AccOn).
//!
//! Source: github.com/DanielCanteroNTNU/VBI-2D, `V01_Analytical_Verification_Examples.m` and
//! `Verification/*.mat`; numbers as tabulated in benchmarks.md §4.1 (midspan displacement,
//! **upward positive** there; min w and w at 0.2/0.4/0.6/0.8 s, in mm).
//!
//! ```text
//!            ┌──┐ m_V = 5750 kg
//!            └┬─┘
//!             ≷║ k_V = 1595e3 N/m, c_V = 0 | 4e5 N·s/m    → v = 25 m/s (+ a = 10 m/s²)
//!   ──────────●─────────╱‾‾‾‾‾‾‾  ramp 0 → 10 mm (upward) between L/3 and L/2 (RampOn…)
//!   △                          ○  L = 25 m, E = 3.5e10, I = 1.3901, m = 18358, undamped
//! ```
//!
//! Start at x = 0 in static equilibrium, g = 9.81 (the script's value), run until the vehicle
//! leaves (L/v, or (√(v²+2aL) − v)/a = 0.854 s for AccOn, x0 = 0 as the analytical script).
//! Sign convention: VBI-2D's profile h enters the vehicle as k_V h + c_V ḣ, i.e. it is an
//! elevation (upward) of the running surface — our `Irregularity::Ramp { rise_m: +0.01 }` —
//! and it makes the deflection larger, as published.
//!
//! TEST GOAL and agreement reached (our ODE solution at rtol 1e-10, 20 modes — identical to
//! 50 and 100 modes within 1e-5 relative — vs published, relative differences):
//!
//! | case | min w | w(0.2) | w(0.4) | w(0.6) | w(0.8) |
//! |---|---|---|---|---|---|
//! | SprungVeh | 1.9e-4 | 2.0e-4 | <1e-5 | 4.8e-4 | 5.2e-4 |
//! | RampOn | 1.9e-4 | 2.0e-4 | <1e-4 | 1.4e-3 | 5.2e-4 |
//! | DampOn | 1.5e-3 | <1e-4 | 3.8e-4 | **6.0e-3** | 3.2e-3 |
//! | AccOn | 1.7e-3 | <1e-4 | 3.9e-4 | 1.7e-3 | **4.5e-2** |
//!
//! All within the 0.5 % target except DampOn w(0.6 s) (0.60 %) and AccOn w(0.8 s) (4.5 %,
//! a value of 0.05 mm close to a zero crossing: 2.3e-3 mm absolute, 0.5 % of the peak). Both
//! are explained, not loosened: the published numbers come from Newmark average acceleration
//! at dt = 1 ms with the coupling matrices taken at the start of each step and ḣ by a
//! backward difference. An independent implementation of that scheme (below, 16 modes)
//! reproduces the published table to ≤ 2e-5 mm at dt = 1 ms, and at dt = 0.1 ms it moves to
//! within 3e-4 mm of our solution — the residual is the published solution's time-step error.
//! So: published values are asserted to 0.5 % where that holds, and the two outliers are
//! asserted through the replica (published = replica(1 ms); ours ≈ replica(0.1 ms) with
//! |ours − replica(0.1 ms)| < 0.15·|ours − replica(1 ms)|).
//!
//! Time of the minimum: ours (on a 0.1 ms grid) 0.4362 / 0.4548 / 0.4227 / 0.4124 s vs published 0.436 / 0.454 /
//! 0.424 / 0.414 s (1 ms grid); asserted within 2 ms = two published steps, since the 1 ms
//! scheme itself shifts the damped cases by ≈ 1–1.5 ms (its 0.1 ms run gives 0.422 / 0.413 s).
//! The test samples our solution on the published 1 ms grid plus the four sample times.

use spancheck::analytical::{
    sprung_mass_response, time_grid, BeamProps, Irregularity, SprungMass, SprungMassOptions,
    VehicleRun,
};
use std::f64::consts::PI;
use std::sync::OnceLock;

const L: f64 = 25.0;
const E: f64 = 3.5e10;
const I: f64 = 1.3901;
const MB: f64 = 18358.0;
const MV: f64 = 5750.0;
const KV: f64 = 1595e3;
const V0: f64 = 25.0;
const SAMPLE_T: [f64; 4] = [0.2, 0.4, 0.6, 0.8];

#[derive(Clone, Copy)]
struct Case {
    name: &'static str,
    ramp: bool,
    c_v: f64,
    acc: f64,
    /// Published: min w [mm] (upward), t at min, w at SAMPLE_T [mm].
    min_mm: f64,
    t_min: f64,
    w_mm: [f64; 4],
}

const CASES: [Case; 4] = [
    Case {
        name: "SprungVeh",
        ramp: false,
        c_v: 0.0,
        acc: 0.0,
        min_mm: -0.41855,
        t_min: 0.436,
        w_mm: [-0.25925, -0.39784, -0.35263, -0.17334],
    },
    Case {
        name: "RampOn",
        ramp: true,
        c_v: 0.0,
        acc: 0.0,
        min_mm: -0.46721,
        t_min: 0.454,
        w_mm: [-0.25925, -0.41324, -0.22940, -0.32629],
    },
    Case {
        name: "DampOn",
        ramp: true,
        c_v: 4e5,
        acc: 0.0,
        min_mm: -0.46260,
        t_min: 0.424,
        w_mm: [-0.25961, -0.44363, -0.30384, -0.08529],
    },
    Case {
        name: "AccOn",
        ramp: true,
        c_v: 4e5,
        acc: 10.0,
        min_mm: -0.46912,
        t_min: 0.414,
        w_mm: [-0.26751, -0.46311, -0.34757, 0.05052],
    },
];

fn t_end(c: &Case) -> f64 {
    if c.acc == 0.0 {
        L / V0
    } else {
        ((V0 * V0 + 2.0 * c.acc * L).sqrt() - V0) / c.acc
    }
}

fn ramp() -> Irregularity {
    Irregularity::Ramp {
        start_m: L / 3.0,
        end_m: L / 2.0,
        rise_m: 0.01,
    }
}

/// Our solution, upward positive in mm: (min, t at min, w at SAMPLE_T); computed once per
/// case for the whole test binary.
fn ours(c: &Case) -> (f64, f64, [f64; 4]) {
    static CACHE: OnceLock<Vec<(f64, f64, [f64; 4])>> = OnceLock::new();
    let all = CACHE.get_or_init(|| CASES.iter().map(solve_ours).collect());
    let i = CASES.iter().position(|k| k.name == c.name).unwrap();
    all[i]
}

fn solve_ours(c: &Case) -> (f64, f64, [f64; 4]) {
    let beam = BeamProps::new(L, E * I, MB).unwrap();
    let vehicle = SprungMass {
        mass_kg: MV,
        stiffness_n_per_m: KV,
        damping_n_s_per_m: c.c_v,
    };
    let mut run = VehicleRun::constant_speed(0.0, V0);
    run.acceleration_m_per_s2 = c.acc;
    if c.ramp {
        run.irregularity = ramp();
    }
    // 1 ms output grid, as published (the integrator lands on each output, so a finer grid
    // only costs steps; the min on a 1 ms grid is within 1e-4 relative of the true min).
    let mut times = time_grid(t_end(c), 1e-3).unwrap();
    times.extend(SAMPLE_T);
    times.sort_by(f64::total_cmp);
    let mut opts = SprungMassOptions::new(times.clone());
    // 20 modes: every tabulated value within 3e-6 mm (< 1e-5 relative) of 50 and 100 modes
    // (checked when this test was written); 50 modes costs 8x more.
    opts.n_modes = 20;
    let r = sprung_mass_response(&beam, &vehicle, &run, &opts).unwrap();
    let at = SAMPLE_T.map(|ts| {
        let i = times.iter().position(|&t| t == ts).unwrap();
        -r.beam_displacement_m[i] * 1e3
    });
    (
        -r.max_beam_displacement.value * 1e3,
        r.max_beam_displacement.time_s,
        at,
    )
}

/// Independent implementation of the scheme the published numbers come from (upward
/// positive, mass-normalised modes √(2/L) sin(jπx/L)): Newmark average acceleration on
/// [y_v, q_1..q_N] with the vehicle–beam coupling stiffness/damping evaluated at the
/// position of the step start, the load and profile at the step end, ḣ by backward
/// difference. Returns (t, w_mid [m]) pairs.
fn newmark_replica(c: &Case, n_modes: usize, dt: f64) -> Vec<(f64, f64)> {
    let g = -9.81;
    let n = n_modes + 1;
    let steps = (t_end(c) / dt + 1e-9).floor() as usize;
    let pos = |t: f64| V0 * t + 0.5 * c.acc * t * t;
    let height = |x: f64| {
        if !c.ramp {
            0.0
        } else {
            let (a, b) = (L / 3.0, L / 2.0);
            0.01 * ((x - a) / (b - a)).clamp(0.0, 1.0)
        }
    };
    let on = |x: f64| (0.0..=L).contains(&x);
    let phi = |j: usize, x: f64| {
        if on(x) {
            (2.0 / L).sqrt() * (j as f64 * PI * x / L).sin()
        } else {
            0.0
        }
    };
    let dphi = |j: usize, x: f64| {
        if on(x) {
            (2.0 / L).sqrt() * (j as f64 * PI / L) * (j as f64 * PI * x / L).cos()
        } else {
            0.0
        }
    };
    let wb2: Vec<f64> = (1..=n_modes)
        .map(|j| (j as f64 * PI / L).powi(4) * E * I / MB)
        .collect();
    let mass: Vec<f64> = (0..n).map(|r| if r == 0 { MV } else { MB }).collect();
    let (beta, gamma) = (0.25, 0.5);
    let a0 = 1.0 / (beta * dt * dt);
    let a1 = gamma / (beta * dt);
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut out = vec![(0.0, 0.0)];
    for k in 0..steps {
        let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
        let (x0, x1) = (pos(t0), pos(t1));
        let v = V0 + c.acc * t0;
        let p: Vec<f64> = (1..=n_modes).map(|j| phi(j, x0)).collect();
        let dp: Vec<f64> = (1..=n_modes).map(|j| dphi(j, x0)).collect();
        let mut kk = vec![vec![0.0; n]; n];
        let mut cc = vec![vec![0.0; n]; n];
        kk[0][0] = KV;
        cc[0][0] = c.c_v;
        for a in 0..n_modes {
            kk[0][a + 1] = -KV * p[a] - c.c_v * v * dp[a];
            kk[a + 1][0] = -KV * p[a];
            cc[0][a + 1] = -c.c_v * p[a];
            cc[a + 1][0] = -c.c_v * p[a];
            for b in 0..n_modes {
                let (lo, hi) = (a.min(b), a.max(b));
                kk[a + 1][b + 1] = KV * p[a] * p[b] + c.c_v * v * p[lo] * dp[hi];
                cc[a + 1][b + 1] = c.c_v * p[a] * p[b];
            }
            kk[a + 1][a + 1] += MB * wb2[a];
        }
        let h1 = height(x1);
        let hd1 = (h1 - height(x0)) / dt;
        let mut rhs = vec![0.0; n];
        rhs[0] = KV * h1 + c.c_v * hd1;
        for a in 0..n_modes {
            rhs[a + 1] = (MV * g - KV * h1 - c.c_v * hd1) * phi(a + 1, x1);
        }
        // Effective system K* q1 = F + M A + C B (Newmark, average acceleration).
        let aa: Vec<f64> = (0..n)
            .map(|r| a0 * q[r] + qd[r] / (beta * dt) + (0.5 / beta - 1.0) * qdd[r])
            .collect();
        let bb: Vec<f64> = (0..n)
            .map(|r| {
                a1 * q[r] - (1.0 - gamma / beta) * qd[r] - (1.0 - 0.5 * gamma / beta) * dt * qdd[r]
            })
            .collect();
        let mut keff = kk;
        for r in 0..n {
            rhs[r] += mass[r] * aa[r] + (0..n).map(|s| cc[r][s] * bb[s]).sum::<f64>();
            for s in 0..n {
                keff[r][s] += a1 * cc[r][s];
            }
            keff[r][r] += a0 * mass[r];
        }
        let q1 = lu_solve(keff, rhs);
        for r in 0..n {
            qd[r] = a1 * q1[r] - bb[r];
            qdd[r] = a0 * q1[r] - aa[r];
        }
        q = q1;
        let w: f64 = (1..=n_modes).map(|j| phi(j, L / 2.0) * q[j]).sum();
        out.push((t1, w));
    }
    out
}

/// Gaussian elimination with partial pivoting (small dense systems only).
fn lu_solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
    let n = b.len();
    for col in 0..n {
        let piv = (col..n)
            .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
            .unwrap();
        a.swap(col, piv);
        b.swap(col, piv);
        let (top, bottom) = a.split_at_mut(col + 1);
        let pivot_row = &top[col];
        for (r, row) in bottom.iter_mut().enumerate() {
            let f = row[col] / pivot_row[col];
            for (x, p) in row[col..].iter_mut().zip(&pivot_row[col..]) {
                *x -= f * p;
            }
            b[col + 1 + r] -= f * b[col];
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|k| a[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    x
}

/// Modes of the replica: 16 reproduces the published 100-mode table to ≤ 2e-5 mm.
const REPLICA_MODES: usize = 16;

fn replica_samples(c: &Case, dt: f64) -> (f64, [f64; 4]) {
    let h = newmark_replica(c, REPLICA_MODES, dt);
    let min = h.iter().map(|p| p.1).fold(f64::INFINITY, f64::min) * 1e3;
    let at = SAMPLE_T.map(|ts| {
        h.iter()
            .min_by(|a, b| (a.0 - ts).abs().total_cmp(&(b.0 - ts).abs()))
            .unwrap()
            .1
            * 1e3
    });
    (min, at)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// (case, sample index) pairs that miss 0.5 % against the published table (see header).
const OUTLIERS: [(&str, usize); 2] = [("DampOn", 2), ("AccOn", 3)];

#[test]
fn published_values_within_half_a_percent() {
    for c in &CASES {
        let (min, t_min, w) = ours(c);
        assert!(
            rel(min, c.min_mm) < 5e-3,
            "{}: min {min} vs {}",
            c.name,
            c.min_mm
        );
        assert!((t_min - c.t_min).abs() <= 2e-3, "{}: t_min {t_min}", c.name);
        for (i, (&mine, &publ)) in w.iter().zip(&c.w_mm).enumerate() {
            if OUTLIERS.contains(&(c.name, i)) {
                continue;
            }
            assert!(
                rel(mine, publ) < 5e-3,
                "{} w({}) = {mine} vs {publ}",
                c.name,
                SAMPLE_T[i]
            );
        }
    }
}

#[test]
fn sprung_veh_and_ramp_on_match_to_6e_4_and_1_5e_3() {
    // Tighter statement for the undamped cases (pure time-step error of the published 1 ms).
    for (c, tol) in [(&CASES[0], 6e-4), (&CASES[1], 1.5e-3)] {
        let (min, _, w) = ours(c);
        assert!(rel(min, c.min_mm) < tol);
        for (mine, publ) in w.iter().zip(&c.w_mm) {
            assert!(rel(*mine, *publ) < tol, "{}: {mine} vs {publ}", c.name);
        }
    }
}

#[test]
fn outliers_are_the_published_time_step_error() {
    for c in CASES.iter().filter(|c| c.c_v > 0.0) {
        let (_, _, w_ours) = ours(c);
        let (min_1ms, w_1ms) = replica_samples(c, 1e-3);
        let (_, w_01ms) = replica_samples(c, 1e-4);
        // The replica at the published dt reproduces the published table.
        assert!((min_1ms - c.min_mm).abs() < 2e-5, "{}: {min_1ms}", c.name);
        for (i, (rep, publ)) in w_1ms.iter().zip(&c.w_mm).enumerate() {
            assert!((rep - publ).abs() < 2e-5, "{} w_1ms[{i}]", c.name);
        }
        // Refining dt converges onto our exact-ODE solution.
        for &(name, i) in OUTLIERS.iter().filter(|o| o.0 == c.name) {
            let e_coarse = (w_ours[i] - w_1ms[i]).abs();
            let e_fine = (w_ours[i] - w_01ms[i]).abs();
            assert!(
                e_fine < 0.15 * e_coarse,
                "{name} [{i}]: {e_fine} vs {e_coarse}"
            );
        }
    }
}
