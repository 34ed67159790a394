//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::f64::consts::PI;

/// `amplitude·sin(2πft + phase)` sampled at `t = j·dt`, `j = 0..n`.
pub fn sine(amplitude: f64, f_hz: f64, phase: f64, dt_s: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|j| amplitude * (2.0 * PI * f_hz * j as f64 * dt_s + phase).sin())
        .collect()
}

/// Relative difference `|a − b| / |b|`.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Asserts `|a − b| ≤ tol·|b|` with a readable message.
#[track_caller]
pub fn assert_rel(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        rel(a, b) <= tol,
        "{what}: got {a}, expected {b} (relative error {:.3e} > {tol:.1e})",
        rel(a, b)
    );
}

/// Asserts `|a − b| ≤ tol`.
#[track_caller]
pub fn assert_abs(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol,
        "{what}: got {a}, expected {b} (|error| {:.3e} > {tol:.1e})",
        (a - b).abs()
    );
}

/// Small deterministic pseudo-random sequence in [−1, 1) (xorshift64*), for test signals.
pub fn noise(seed: u64, n: usize) -> Vec<f64> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    (0..n)
        .map(|_| {
            s ^= s >> 12;
            s ^= s << 25;
            s ^= s >> 27;
            let u = (s.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
            2.0 * u - 1.0
        })
        .collect()
}
