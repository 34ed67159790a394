//! Rail profile spline and CSV input.
//!
//! Source of reference values: analytic cosine z = A·cos(2πx/λ) and its derivatives;
//! spline error bounds for a natural cubic spline (de Boor ch. IV: O(h⁴) in z, O(h³) in
//! z', O(h²) in z'' away from the ends).
//! TEST GOAL: the spline reproduces the samples exactly, and the derivatives of a known
//! cosine between the samples; CSV errors name the file and the line; clamping outside.
//! Tolerances (λ = 10 m, h = 0.05 m, kh = 0.0314, interior points ≥ 1 m from the ends):
//! z 1e-6·A (bound (5/384)(kh)⁴ ≈ 1.3e-8; measured 2.5e-9), slope 1e-4·kA (measured
//! ≈ 2e-7), curvature 1e-3·k²A (≈ (kh)²/12 ≈ 8e-5; measured 4e-5).

use super::common;

use common::assert_abs;
use spancheck::signal::profile::Profile;
use spancheck::signal::SignalError;
use std::f64::consts::PI;
use std::path::PathBuf;

fn tmp(name: &str, body: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("spancheck-signal-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    p
}

#[test]
fn spline_reproduces_a_cosine_and_its_derivatives() {
    let (a, lambda, dx) = (0.004, 10.0, 0.05);
    let k = 2.0 * PI / lambda;
    let z: Vec<f64> = (0..=1000).map(|j| a * (k * j as f64 * dx).cos()).collect();
    let p = Profile::from_samples(0.0, dx, z.clone()).unwrap();
    for (j, zj) in z.iter().enumerate().step_by(37) {
        assert_abs(p.eval(j as f64 * dx).z_m, *zj, 1e-15, "knot value");
    }
    for i in 0..388 {
        let x = 1.0 + i as f64 * 0.1237; // stays inside [1, 49] m
        let e = p.eval(x);
        assert_abs(e.z_m, a * (k * x).cos(), 1e-6 * a, "z");
        assert_abs(e.slope, -a * k * (k * x).sin(), 1e-4 * a * k, "slope");
        assert_abs(
            e.curvature_per_m,
            -a * k * k * (k * x).cos(),
            1e-3 * a * k * k,
            "curvature",
        );
    }
}

#[test]
fn outside_the_range_is_clamped() {
    let p = Profile::from_samples(10.0, 1.0, vec![1.0, 2.0, 4.0]).unwrap();
    let before = p.eval(0.0);
    assert_eq!(
        (before.z_m, before.slope, before.curvature_per_m),
        (1.0, 0.0, 0.0)
    );
    let after = p.eval(100.0);
    assert_eq!(
        (after.z_m, after.slope, after.curvature_per_m),
        (4.0, 0.0, 0.0)
    );
    assert!(p.contains(12.0) && !p.contains(12.5));
    assert!(p.eval(f64::NAN).z_m.is_nan());
    // Two points: a straight line.
    let q = Profile::from_samples(0.0, 2.0, vec![0.0, 1.0]).unwrap();
    assert_abs(q.eval(0.5).z_m, 0.25, 1e-15, "linear");
    assert_abs(q.eval(0.5).slope, 0.5, 1e-15, "linear slope");
}

#[test]
fn rms_of_samples() {
    // z = ±1 alternating: trapezoid RMS over the knots is 1.
    let p = Profile::from_samples(0.0, 0.1, vec![1.0, -1.0, 1.0, -1.0, 1.0]).unwrap();
    assert_abs(p.rms_m(), 1.0, 1e-15, "rms");
}

#[test]
fn csv_non_uniform_profile() {
    let path = tmp(
        "ok.csv",
        "x_m,z_m\n0.0,0.0\n0.5,0.001\n1.5,-0.002\n 2.0 , 0.0005 \n",
    );
    let p = Profile::from_csv(&path).unwrap();
    assert_eq!(p.x_m(), &[0.0, 0.5, 1.5, 2.0]);
    assert_eq!(p.dx_m(), None);
    assert_abs(p.eval(1.5).z_m, -0.002, 1e-15, "knot");
    // Non-uniform spline: continuous curvature across a knot.
    let l = p.eval(0.5 - 1e-9).curvature_per_m;
    let r = p.eval(0.5 + 1e-9).curvature_per_m;
    assert_abs(l, r, 1e-6, "C2 at a knot");
}

#[test]
fn csv_errors_name_file_and_line() {
    let cases = [
        ("header.csv", "x,z\n0,0\n1,1\n", 1, "header"),
        ("text.csv", "x_m,z_m\n0,0\n1,abc\n", 3, "not a number"),
        (
            "order.csv",
            "x_m,z_m\n0,0\n1,0\n1,0.1\n",
            4,
            "strictly increasing",
        ),
        ("fields.csv", "x_m,z_m\n0,0\n1\n", 3, "expected 2 fields"),
        ("nan.csv", "x_m,z_m\n0,0\n1,NaN\n", 3, "not finite"),
        ("short.csv", "x_m,z_m\n0,0\n", 0, "at least 2"),
    ];
    for (name, body, line, fragment) in cases {
        let path = tmp(name, body);
        match Profile::from_csv(&path) {
            Err(SignalError::Csv {
                path: p,
                line: l,
                message,
            }) => {
                assert_eq!(p, path);
                assert_eq!(l, line, "{name}: {message}");
                assert!(message.contains(fragment), "{name}: {message}");
                let shown = SignalError::Csv {
                    path: p,
                    line: l,
                    message,
                }
                .to_string();
                assert!(shown.contains(name), "{shown}");
            }
            other => panic!("{name}: {other:?}"),
        }
    }
    assert!(matches!(
        Profile::from_csv("/nonexistent/profile.csv"),
        Err(SignalError::Csv { line: 0, .. })
    ));
}

#[test]
fn sample_errors() {
    assert_eq!(
        Profile::from_samples(0.0, 0.1, vec![]),
        Err(SignalError::Empty)
    );
    assert!(matches!(
        Profile::from_samples(0.0, 0.1, vec![1.0]),
        Err(SignalError::TooShort { needed: 2, got: 1 })
    ));
    assert!(matches!(
        Profile::from_samples(0.0, 0.0, vec![1.0, 2.0]),
        Err(SignalError::InvalidParameter { .. })
    ));
    assert_eq!(
        Profile::from_samples(0.0, 0.1, vec![1.0, f64::NAN]),
        Err(SignalError::NonFinite { index: 1 })
    );
    assert!(matches!(
        Profile::from_points(vec![0.0, 2.0, 1.0], vec![0.0; 3]),
        Err(SignalError::NotIncreasing { index: 2, .. })
    ));
}
