//! Calibration of a bridge model to a measured first frequency (issue 27, item 5).
//!
//! Source: for a uniform simply supported Euler–Bernoulli span every natural frequency is
//! `f_n = n²·π/(2L²)·√(EI/m)`, so scaling m by `(f1/f1_measured)²` or E by its inverse
//! matches f1 exactly and keeps every ratio `f_n/f1` (Clough & Penzien, *Dynamics of
//! Structures*, §18-2). The reference here is the finite-element modal analysis of the
//! calibrated model (`fe::modes`), a computation independent of the scaling rule: it must
//! give the measured f1 to 1e-6 (the FE's own error at 0.5 m elements is about 1e-8) and the
//! uncalibrated model's f2/f1, f3/f1 to 1e-9.

use std::path::Path;

use spancheck::fe::modes::bridge_modes;
use spancheck::model::inventory::parse;
use spancheck::model::CalibrationMethod;
use spancheck::Error;

fn bridge(extra: &str) -> String {
    format!(
        r#"
[[bridge]]
id = "B1"
span_m = 19.4
youngs_modulus_pa = 31.6e9
second_moment_m4 = 1.198
mass_per_length_kg_per_m = 6498
damping_ratio = 0.02
{extra}
"#
    )
}

fn load(extra: &str) -> spancheck::model::Bridge {
    parse(Path::new("bridges/cal.toml"), &bridge(extra))
        .unwrap()
        .bridges
        .remove(0)
}

fn err(extra: &str) -> String {
    match parse(Path::new("bridges/cal.toml"), &bridge(extra)) {
        Err(e @ Error::Input(_)) => e.to_string(),
        Err(e) => panic!("expected an input error, got {e}"),
        Ok(_) => panic!("expected an error for {extra}"),
    }
}

#[test]
fn mass_or_stiffness_calibration_matches_the_measured_frequency_and_keeps_the_mode_ratios() {
    let given = load("");
    let f_given = bridge_modes(&given, 3).unwrap().frequencies_hz;
    let measured = 9.38; // the seed paper's Table 5 value for this span
    for (method, key) in [
        (CalibrationMethod::Mass, "mass"),
        (CalibrationMethod::Stiffness, "stiffness"),
    ] {
        let b = load(&format!(
            "measured_frequency_hz = {measured}\nmeasured_damping_ratio = 0.015\ncalibrate = \"{key}\""
        ));
        let c = b.calibration.as_ref().expect("a calibration record");
        assert_eq!(c.method, method);
        let f = bridge_modes(&b, 3).unwrap().frequencies_hz;
        assert!((f[0] / measured - 1.0).abs() < 1e-6, "{key}: f1 = {}", f[0]);
        for n in 1..3 {
            let (r, r0) = (f[n] / f[0], f_given[n] / f_given[0]);
            assert!(
                (r / r0 - 1.0).abs() < 1e-9,
                "{key}: f{}/f1 {r} against {r0}",
                n + 1
            );
        }
        assert_eq!(
            b.damping_ratio, 0.015,
            "{key}: the measured damping is used"
        );
        assert_eq!(c.given_damping_ratio, 0.02);
        match method {
            CalibrationMethod::Mass => {
                assert_eq!(b.youngs_modulus_pa, given.youngs_modulus_pa);
                assert!(b.mass_per_length_kg_per_m > given.mass_per_length_kg_per_m);
            }
            _ => {
                assert_eq!(b.mass_per_length_kg_per_m, given.mass_per_length_kg_per_m);
                assert!(b.youngs_modulus_pa < given.youngs_modulus_pa);
            }
        }
    }
}

#[test]
fn calibrate_none_keeps_the_model_and_records_the_measurement() {
    let given = load("");
    let b = load("measured_frequency_hz = 9.38\nmeasured_damping_ratio = 0.015");
    let c = b.calibration.as_ref().expect("a calibration record");
    assert_eq!(c.method, CalibrationMethod::None);
    assert_eq!(c.factor, 1.0);
    assert_eq!(b.mass_per_length_kg_per_m, given.mass_per_length_kg_per_m);
    assert_eq!(b.youngs_modulus_pa, given.youngs_modulus_pa);
    assert_eq!(b.damping_ratio, 0.02, "the model keeps its damping");
    assert!(
        (c.given_frequency_hz / 10.074 - 1.0).abs() < 1e-3,
        "{}",
        c.given_frequency_hz
    );
    assert!(given.calibration.is_none());
}

#[test]
fn calibration_errors_name_file_line_and_key() {
    for (extra, key, what) in [
        (
            "calibrate = \"mass\"",
            "calibrate",
            "needs measured_frequency_hz",
        ),
        (
            "measured_damping_ratio = 0.01",
            "measured_damping_ratio",
            "needs measured_frequency_hz",
        ),
        (
            "measured_frequency_hz = 9.0\ncalibrate = \"weight\"",
            "calibrate",
            "expected one of",
        ),
        (
            "measured_frequency_hz = 0.0",
            "measured_frequency_hz",
            "0.1",
        ),
        (
            "measured_frequency_hz = 9.0\nmeasured_damping_ratio = 0.5",
            "measured_damping_ratio",
            "0.2",
        ),
    ] {
        let e = err(extra);
        assert!(
            e.contains("bridges/cal.toml") && e.contains(key) && e.contains(what),
            "{extra}: {e}"
        );
        let src = bridge(extra);
        let line = src
            .lines()
            .position(|l| l.starts_with(&format!("{key} =")))
            .expect("the key is in the source")
            + 1;
        assert!(
            e.starts_with(&format!("bridges/cal.toml:{line}:")),
            "{extra}: not at line {line}: {e}"
        );
    }
}
