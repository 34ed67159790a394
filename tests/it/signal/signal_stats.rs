//! Time-domain statistics (ISO 2631-1:1997 Eq. 1–4 applied to plain signals).
//!
//! Source of reference values: closed forms for a sinusoid — RMS A/√2, crest factor √2,
//! running RMS over whole periods A/√2, VDV (3A⁴T/8)^¼.
//! TEST GOAL: the statistics equal the closed forms and handle edge cases without panics.
//! Tolerance: 1e-9 relative (rounding only; windows hold whole periods).

use super::common;

use common::{assert_rel, sine};
use spancheck::signal::stats::{crest_factor, max_running_rms, peak_abs, rms, running_rms, vdv};
use spancheck::signal::SignalError;

#[test]
fn sinusoid_closed_forms() {
    let dt = 0.001;
    let x = sine(2.0, 5.0, 0.0, dt, 10_000); // 10 s, 50 periods
    assert_rel(rms(&x).unwrap(), 2.0 / 2f64.sqrt(), 1e-9, "rms");
    assert_rel(
        crest_factor(&x).unwrap().unwrap(),
        2f64.sqrt(),
        1e-6,
        "crest",
    );
    let r = running_rms(&x, dt, 1.0).unwrap();
    assert_eq!(r.len(), 10_000 - 1000 + 1);
    for v in [r[0], r[4321], r[r.len() - 1]] {
        assert_rel(v, 2.0 / 2f64.sqrt(), 1e-9, "running rms");
    }
    assert_rel(
        vdv(&x, dt).unwrap(),
        (3.0 * 16.0 * 10.0 / 8.0f64).powf(0.25),
        1e-9,
        "vdv",
    );
}

#[test]
fn running_rms_finds_a_burst() {
    let dt = 0.01;
    let mut x = vec![0.0; 1000];
    x[500..600].fill(3.0); // 1 s burst
    assert_rel(max_running_rms(&x, dt, 1.0).unwrap(), 3.0, 1e-12, "burst");
    assert_eq!(peak_abs(&x).unwrap(), (500, 3.0));
}

#[test]
fn edge_cases() {
    assert_eq!(rms(&[]), Err(SignalError::Empty));
    assert_eq!(rms(&[0.0; 10]).unwrap(), 0.0);
    assert_eq!(crest_factor(&[0.0; 10]).unwrap(), None);
    assert!(matches!(
        running_rms(&[1.0; 10], 0.01, 1.0),
        Err(SignalError::TooShort {
            needed: 100,
            got: 10
        })
    ));
    assert!(matches!(
        running_rms(&[1.0; 10], 0.01, 0.001),
        Err(SignalError::InvalidParameter { .. })
    ));
    assert_eq!(
        vdv(&[1.0, f64::NAN], 0.1),
        Err(SignalError::NonFinite { index: 1 })
    );
}
