//! Static midspan deflection of a simply supported beam under a central point load.
//!
//! Source: δ = P·L³/(48·E·I) (any strength-of-materials text, e.g. Timoshenko & Gere,
//! *Mechanics of Materials*, App. G, case 5).
//! TEST GOAL: the FE static solve (through the reciprocity influence line used for the
//! impact-factor reference) gives PL³/48EI within 0.1 % (issue tolerance). Hermite elements
//! give exact nodal values under point loads, so with midspan at a node the error is round-off
//! (asserted < 1e-9); with midspan inside an element it is the cubic interpolant's (< 1e-4 up to 1 m elements).
//! And the exact static maximum of a train equals the closed-form superposition.

use spancheck::fe::Structure;
use spancheck::model::Axle;
use spancheck::solver::static_ref::max_static_midspan;

use crate::common::{assert_case, beam_25_28, rel};

/// The catalogue case `STATIC`: 100 kN at midspan with 0.5, 0.37 and 1 m elements (1e-9 with
/// midspan at a node, 1e-4 inside an element), and the LHB train's maximum against the exact
/// piecewise-cubic influence line.
#[test]
fn central_point_load_matches_pl3_over_48ei() {
    let rows = assert_case("STATIC");
    // benchmarks.md §1.2: 0.437246 mm for this beam and load.
    assert!((rows[0].reference - 0.437246).abs() < 1e-6);
}

/// Closed-form midspan deflection of a simply supported beam under a point load at `a`.
fn midspan_deflection(l: f64, ei: f64, a: f64) -> f64 {
    if !(0.0..=l).contains(&a) {
        return 0.0;
    }
    let b = a.min(l - a); // symmetric about midspan
    b * (3.0 * l * l - 4.0 * b * b) / (48.0 * ei)
}

#[test]
fn train_maximum_equals_closed_form_superposition() {
    let b = beam_25_28(0.5, 0.02);
    let s = Structure::bridge_only(&b).unwrap();
    let axles: Vec<Axle> = [0.0, 2.56, 17.46, 20.02, 30.54, 33.1]
        .iter()
        .map(|&o| Axle {
            offset_m: o,
            load_n: 160e3,
        })
        .collect();
    let (fe_max, at) = max_static_midspan(&s, &axles).unwrap();
    let ei = b.flexural_rigidity_n_m2();
    // Brute-force the closed form on a fine grid of front positions.
    let mut best = 0.0_f64;
    let mut s_front = 0.0;
    while s_front < b.span_m + 34.0 {
        let d: f64 = axles
            .iter()
            .map(|a| a.load_n * midspan_deflection(b.span_m, ei, s_front - a.offset_m))
            .sum();
        best = best.max(d);
        s_front += 1e-3;
    }
    let at_closed: f64 = axles
        .iter()
        .map(|a| a.load_n * midspan_deflection(b.span_m, ei, at - a.offset_m))
        .sum();
    assert!(
        rel(fe_max, at_closed) < 1e-9,
        "FE {fe_max} vs closed form at the same position {at_closed}"
    );
    assert!(
        fe_max >= best * (1.0 - 1e-9),
        "search missed the maximum: {fe_max} < {best}"
    );
}
