//! Natural frequencies of a simply supported Euler–Bernoulli beam.
//!
//! Source: closed form f_n = n²π/(2L²)·√(EI/m) (e.g. Clough & Penzien, *Dynamics of
//! Structures*, §18-2; benchmarks.md conventions).
//! TEST GOAL: the FE modal analysis of the three seed spans (Table 3 as printed, 0.5 m Hermite
//! elements, consistent mass) reproduces f1..f3 within 0.1 % (the tolerance; the
//! observed error of consistent-mass Hermite elements at ~40 elements per half-wave is ~1e-7).
//! Also: Table 3 as printed gives f1 = 10.07, 7.88, 6.48 Hz, not the paper's 9.38/7.335/6.034.

use spancheck::fe::modes::bridge_modes;

use crate::common::{assert_case, rel, seed_inventory};

/// The catalogue case `FREQ` (f1..f3 of the three seed spans against the closed form, 0.1 %).
#[test]
fn seed_spans_match_closed_form_within_0_1_percent() {
    let rows = assert_case("FREQ");
    assert_eq!(rows.len(), 9);
}

#[test]
fn table3_as_printed_gives_these_first_frequencies() {
    // Issue 2 "must show": 10.07, 7.88, 6.48 Hz (±0.1 %).
    let inv = seed_inventory();
    let expected = [("IR-19.4", 10.07), ("IR-25.28", 7.88), ("IR-31.9", 6.48)];
    for (id, f1) in expected {
        let b = inv.bridge(id).unwrap();
        let f = bridge_modes(b, 1).unwrap().frequencies_hz[0];
        assert!(rel(f, f1) < 1e-3, "{id}: f1 = {f}, expected {f1}");
    }
}

#[test]
fn mode_shapes_are_sines() {
    let inv = seed_inventory();
    let b = inv.bridge("IR-25.28").unwrap();
    let m = bridge_modes(b, 3).unwrap();
    for (j, shape) in m.shapes.iter().enumerate() {
        let k = (j + 1) as f64;
        // Normalised to max |w| = 1 with a positive peak; compare with ±sin up to sign.
        let sign = if shape
            .iter()
            .zip(&m.x_m)
            .map(|(w, x)| w * (k * std::f64::consts::PI * x / b.span_m).sin())
            .sum::<f64>()
            >= 0.0
        {
            1.0
        } else {
            -1.0
        };
        // The shape is scaled by its largest nodal value; scale the sine the same way.
        let sine: Vec<f64> = m
            .x_m
            .iter()
            .map(|x| (k * std::f64::consts::PI * x / b.span_m).sin())
            .collect();
        let peak = sine.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        for ((w, x), s) in shape.iter().zip(&m.x_m).zip(&sine) {
            let exact = sign * s / peak;
            assert!(
                (w - exact).abs() < 2e-3,
                "mode {}: {w} vs {exact} at x = {x}",
                j + 1
            );
        }
    }
}
