//! Trains of moving forces: resonance and cancellation speeds.
//!
//! Source: Frýba, *Dynamics of Railway Bridges* (1996); Yang, Yau & Hsu, Eng. Struct. 19
//! (1997) 936; Xia, Li, Guo & De Roeck, J. Eng. Mech. 140(5) (2014) — resonance
//! v_res,n = f1·d/n, cancellation v_canc,i = 2f1L/(2i − 1) (cos(πf1L/v) = 0); benchmarks.md
//! §1.1 ([computed] damped minima 132.75, 79.5, 56.75, 44.25, 36.25, 30.5 m/s on a 0.25 m/s
//! scan; "with 2 % damping the minima are about 0.02 mm").
//!
//! TEST GOAL: the general exact modal solution shows both phenomena.
//! * One undamped mode: the residual amplitude of one force is the closed form
//!   2v0·α|cos(π/(2α))|/|1 − α²| (zero at the cancellation speeds), and a train of N equal
//!   forces leaves exactly N times the single-force amplitude at v = f1·d/n.
//! * ξ = 2 %, 10 modes (25.28 m beam): the residual mode-1 amplitude of one force has its
//!   minima within 5e-4 relative of theory (found: 132.736, 79.645, 56.889, 44.246, 36.201,
//!   30.631 m/s — damping moves them down by ≈ 3.3e-4) and within 0.3 m/s of the
//!   benchmark's 0.25 m/s-scan minima, ≈ 0.02 mm deep (0.019–0.028 mm); a train of 10 forces
//!   at d = 18 m has its train/single amplification peak within 0.5 % of f1·d/n, n = 1, 2, 3
//!   (found 141.99, 70.94, 47.28 vs 141.82, 70.91, 47.27 m/s).
//!
//! Tolerance: identities 1e-10 relative; located speeds as stated (damping moves a minimum
//! off the undamped root, and the benchmark's own minima are on a 0.25 m/s scan of a
//! residual measure it does not define exactly).

use spancheck::analytical::{
    moving_force_peak, moving_forces_modal_states, BeamProps, ModalDamping, MovingForce,
};
use std::f64::consts::PI;

fn beam() -> BeamProps {
    BeamProps::new(25.28, 31.6e9 * 2.436, 7492.0).unwrap()
}

/// Mode-1 free-vibration amplitude left when the last force leaves the span.
fn residual(b: &BeamProps, forces: &[MovingForce], v: f64, d: &ModalDamping, n: usize) -> f64 {
    let last = forces.iter().map(|f| f.offset_m).fold(0.0, f64::max);
    let t_exit = (last + b.span_m) / v;
    moving_forces_modal_states(b, forces, v, d, n, t_exit).unwrap()[0].free_vibration_amplitude_m()
}

fn golden(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64, tol: f64, maximise: bool) -> f64 {
    let sgn = if maximise { -1.0 } else { 1.0 };
    let g = 0.5 * (5.0_f64.sqrt() - 1.0);
    let mut c = hi - g * (hi - lo);
    let mut d = lo + g * (hi - lo);
    let (mut fc, mut fd) = (sgn * f(c), sgn * f(d));
    while hi - lo > tol {
        if fc < fd {
            hi = d;
            d = c;
            fd = fc;
            c = hi - g * (hi - lo);
            fc = sgn * f(c);
        } else {
            lo = c;
            c = d;
            fc = fd;
            d = lo + g * (hi - lo);
            fd = sgn * f(d);
        }
    }
    0.5 * (lo + hi)
}

const P: f64 = 1e5;

#[test]
fn single_force_residual_closed_form_and_cancellation() {
    let b = beam();
    let one = [MovingForce::new(0.0, P)];
    let v0 = 2.0 * P * b.span_m.powi(3) / (PI.powi(4) * b.flexural_rigidity_n_m2);
    for alpha in [0.1, 0.33, 0.7, 1.0 + 1e-3, 1.7] {
        let v = alpha * b.critical_speed_m_per_s();
        let a = residual(&b, &one, v, &ModalDamping::Undamped, 1);
        let exact =
            2.0 * v0 * alpha * (PI / (2.0 * alpha)).cos().abs() / (1.0 - alpha * alpha).abs();
        assert!(
            (a - exact).abs() < 1e-10 * exact,
            "α = {alpha}: {a} {exact}"
        );
    }
    let f1l = b.natural_frequency_hz(1) * b.span_m;
    for i in 2..=7 {
        let v = 2.0 * f1l / (2.0 * i as f64 - 1.0);
        let a = residual(&b, &one, v, &ModalDamping::Undamped, 1);
        assert!(a < 1e-12 * v0, "i = {i}: {a}");
    }
}

#[test]
fn damped_cancellation_minima() {
    let b = beam();
    let one = [MovingForce::new(0.0, P)];
    let f1l = b.natural_frequency_hz(1) * b.span_m;
    let bench = [132.75, 79.5, 56.75, 44.25, 36.25, 30.5];
    for (i, v_bench) in (2..=7).zip(bench) {
        let theory = 2.0 * f1l / (2.0 * i as f64 - 1.0);
        let amp = |v| residual(&b, &one, v, &ModalDamping::Uniform(0.02), 10);
        let v_min = golden(amp, 0.95 * theory, 1.05 * theory, 1e-4, false);
        assert!(
            (v_min / theory - 1.0).abs() <= 5e-4,
            "i = {i}: {v_min} vs {theory}"
        );
        assert!(
            (v_min - v_bench).abs() <= 0.3,
            "i = {i}: {v_min} vs bench {v_bench}"
        );
        let depth_mm = amp(v_min) * 1e3;
        assert!((0.01..0.04).contains(&depth_mm), "i = {i}: {depth_mm} mm");
    }
}

#[test]
fn train_resonance() {
    let b = beam();
    let d = 18.0;
    let n_loads = 10;
    let train: Vec<MovingForce> = (0..n_loads)
        .map(|k| MovingForce::new(k as f64 * d, P))
        .collect();
    let one = [MovingForce::new(0.0, P)];
    let f1 = b.natural_frequency_hz(1);
    for n in 1..=3 {
        let v_res = f1 * d / n as f64;
        // Undamped, 1 mode: all N free vibrations in phase.
        let ratio = residual(&b, &train, v_res, &ModalDamping::Undamped, 1)
            / residual(&b, &one, v_res, &ModalDamping::Undamped, 1);
        assert!((ratio - n_loads as f64).abs() < 1e-9, "n = {n}: {ratio}");
        // 2 %, 10 modes: the train/single amplification peaks at f1·d/n.
        let xi = ModalDamping::Uniform(0.02);
        let gain = |v| residual(&b, &train, v, &xi, 10) / residual(&b, &one, v, &xi, 10);
        let v_peak = golden(gain, 0.95 * v_res, 1.05 * v_res, 1e-4, true);
        assert!(
            (v_peak / v_res - 1.0).abs() < 5e-3,
            "n = {n}: {v_peak} vs {v_res}"
        );
        // And the forced midspan maximum is larger at resonance than 10 % either side.
        let wmax = |v: f64| {
            let t_end = ((n_loads - 1) as f64 * d + b.span_m) / v;
            moving_force_peak(&b, &train, v, &xi, 10, b.span_m / 2.0, t_end)
                .unwrap()
                .value
        };
        let at = wmax(v_res);
        assert!(at > wmax(0.9 * v_res) && at > wmax(1.1 * v_res), "n = {n}");
    }
}
