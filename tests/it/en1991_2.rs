//! EN 1991-2 data functions (`spancheck::en1991_2`) against values computed by hand (issue 28
//! items 1–2).
//!
//! Source: `shared/reference/en1991-2-dynamic.md` §1.2–1.6 (Table 6.6 V2, Fig. 6.15 V2−,
//! Annex C φ″ V2, Table 6.4 V1 + U, Fig. 6.14 V1 chart reading) and its spot values (C).
//! Hand computations (per cent in the formulas, fractions in the API):
//!
//! * Table 6.6: steel/composite L = 10 m: 0.5 + 0.125·(20 − 10) = 1.75 %; L = 25 m: 0.5 %;
//!   prestressed L = 15 m: 1.0 + 0.07·5 = 1.35 %; filler/RC L = 5 m: 1.5 + 0.07·15 = 2.55 %;
//!   L = 20 m: 1.5 % (the L ≥ 20 branch).
//! * Δζ = (0.0187 L − 0.00064 L²)/(1 − 0.0441 L − 0.0044 L² + 0.000255 L³) %:
//!   L = 5: 0.0775/0.701375 = 0.110497 %; L = 10: 0.123/0.374 = 0.328877 %;
//!   L = 20: 0.118/0.398 = 0.296482 %; L = 29.5: numerator 0.55165 − 0.55696 < 0 → 0 (clamp);
//!   L = 30 and above: 0.
//! * φ″ = (a/100)·[56 e^(−(Lφ/10)²) + 50 (Lφ n0/80 − 1) e^(−(Lφ/20)²)], a = min(v/22, 1):
//!   Lφ 10, n0 8, 300 km/h: 56·e^(−1) = 20.601249 → 0.206012; Lφ 20, n0 5, 300 km/h:
//!   56·e^(−4) + 50·0.25·e^(−1) = 1.025675 + 4.598493 → 0.056242; Lφ 10, n0 16.88, 30 km/h
//!   (a = 8.3333/22 = 0.378788): (20.601249 + 50·1.11·e^(−0.25) = 43.223442)·0.378788/100 =
//!   0.241760; Lφ 20, n0 1: 1.025675 − 13.795482 < 0 → 0.
//! * Table 6.4: simply supported 5 m → HSLM-B; 7 m → HSLM-A; continuous 5 m → HSLM-A;
//!   local modes 30 m → A and B.
//! * HSLM-B (Fig. 6.14 reading at the nearest label): L = 6.0 m → 5.8 m: N = 15, d = 3.5 m
//!   (15 × 170 kN = 2550 kN over 14 × 3.5 = 49 m); L = 1.2 m → 1.0 m: N = 10, d = 3.5 m.
//!
//! TEST GOAL: each function returns the hand value within 1e-6 of it (1e-12 for the exact
//! table rows), clamps where stated, and rejects spans out of its range.

use spancheck::en1991_2::{
    additional_damping_ratio, hslm_b, lower_bound_damping_ratio, phi_double_prime,
    universal_trains, BridgeType, StructureKind,
};

fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol * b.abs().max(1e-300),
        "{what}: {a} vs {b}"
    );
}

#[test]
fn table_6_6_lower_bound_damping() {
    use BridgeType::*;
    for (t, l, pct) in [
        (SteelComposite, 10.0, 1.75),
        (SteelComposite, 25.0, 0.5),
        (PrestressedConcrete, 15.0, 1.35),
        (FillerBeamReinforcedConcrete, 5.0, 2.55),
        (FillerBeamReinforcedConcrete, 20.0, 1.5),
    ] {
        let z = lower_bound_damping_ratio(t, l).unwrap();
        close(z, pct / 100.0, 1e-12, &format!("{t:?} {l} m"));
    }
    assert!(lower_bound_damping_ratio(SteelComposite, 0.0).is_err());
    for t in BridgeType::ALL {
        assert_eq!(BridgeType::from_name(t.name()), Some(t));
    }
}

#[test]
fn fig_6_15_additional_damping_clamped_at_zero() {
    for (l, pct) in [(5.0, 0.110497), (10.0, 0.328877), (20.0, 0.296482)] {
        close(
            additional_damping_ratio(l).unwrap(),
            pct / 100.0,
            1e-5,
            &format!("{l} m"),
        );
    }
    assert_eq!(additional_damping_ratio(29.5).unwrap(), 0.0);
    assert_eq!(additional_damping_ratio(30.0).unwrap(), 0.0);
    assert_eq!(additional_damping_ratio(45.0).unwrap(), 0.0);
    assert!(additional_damping_ratio(-1.0).is_err());
}

#[test]
fn annex_c_phi_double_prime() {
    for (l, n0, kmh, want) in [
        (10.0, 8.0, 300.0, 0.206012),
        (20.0, 5.0, 300.0, 0.056242),
        (10.0, 16.88, 30.0, 0.241760),
    ] {
        close(
            phi_double_prime(l, n0, kmh / 3.6).unwrap(),
            want,
            1e-5,
            &format!("Lφ {l}, n0 {n0}, {kmh} km/h"),
        );
    }
    assert_eq!(phi_double_prime(20.0, 1.0, 80.0).unwrap(), 0.0);
    assert!(phi_double_prime(10.0, 0.0, 10.0).is_err());
}

#[test]
fn table_6_4_universal_trains_and_hslm_b() {
    let c = |l, k| {
        let u = universal_trains(l, k).unwrap();
        assert!(u.source.clause.contains("Table 6.4"));
        (u.hslm_a, u.hslm_b)
    };
    assert_eq!(c(5.0, StructureKind::SimplySupported), (false, true));
    assert_eq!(c(7.0, StructureKind::SimplySupported), (true, false));
    assert_eq!(c(5.0, StructureKind::ContinuousOrComplex), (true, false));
    assert_eq!(c(30.0, StructureKind::ComplexWithLocalModes), (true, true));
    let b = hslm_b(6.0).unwrap();
    assert_eq!((b.axle_count, b.spacing_m, b.chart_span_m), (15, 3.5, 5.8));
    let axles = b.axles();
    assert_eq!(axles.len(), 15);
    close(axles[14].offset_m, 49.0, 1e-12, "B length");
    close(
        axles.iter().map(|a| a.load_n).sum::<f64>(),
        2.55e6,
        1e-12,
        "B total",
    );
    let b = hslm_b(1.2).unwrap();
    assert_eq!((b.axle_count, b.spacing_m), (10, 3.5));
    assert!(hslm_b(7.0).is_err());
    assert!(hslm_b(0.0).is_err());
}

/// An inventory bridge given `en1991_2_bridge_type` instead of `damping_ratio` (issue 28
/// item 2): its damping is the Table 6.6 lower bound for its span (the hand values above),
/// plus Δζ where asked (moving forces only), and its Rayleigh damping takes that ratio at f1 and
/// at the highest frequency considered, the deck filter's cut-off max(30 Hz, 1.5·f1, f3), and
/// less between them. Tolerance 1e-12 (the Rayleigh pair solves two equations exactly).
#[test]
fn an_en_bridge_type_sets_table_6_6_damping_at_f1_and_the_cut_off() {
    use spancheck::fe::Structure;
    use spancheck::model::inventory::parse;
    use spancheck::model::DampingFit;
    use std::path::Path;
    let src = |span: f64, ty: &str, extra: &str| {
        format!(
            "[sweep]\n{extra}\n[[bridge]]\nid = \"E\"\nspan_m = {span}\nyoungs_modulus_pa = 34e9\n\
             second_moment_m4 = 0.8\nmass_per_length_kg_per_m = 9000\nen1991_2_bridge_type = \"{ty}\"\n"
        )
    };
    let b = parse(Path::new("en.toml"), &src(15.0, "prestressed_concrete", ""))
        .unwrap()
        .bridges
        .remove(0);
    assert!(
        (b.damping_ratio - 0.0135).abs() < 1e-12,
        "{}",
        b.damping_ratio
    );
    assert_eq!(b.damping_fit, DampingFit::F1AndCutoff);
    assert_eq!(
        b.en1991_2_bridge_type,
        Some(BridgeType::PrestressedConcrete)
    );
    let s = Structure::bridge_only(&b).unwrap();
    let f = spancheck::fe::modes::bridge_modes(&b, 3)
        .unwrap()
        .frequencies_hz;
    let cut = 30f64.max(1.5 * f[0]).max(f[2]);
    let w = |hz: f64| 2.0 * std::f64::consts::PI * hz;
    for hz in [f[0], cut] {
        let z = s.rayleigh.ratio_at(w(hz));
        assert!((z - 0.0135).abs() < 1e-12, "ζ({hz} Hz) = {z}");
    }
    let between = s.rayleigh.ratio_at(w((f[0] * cut).sqrt()));
    assert!(between < 0.0135, "ζ between f1 and the cut-off: {between}");

    // Δζ with moving forces: steel/composite 10 m, 1.75 % + 0.328877 %.
    let b = parse(
        Path::new("en.toml"),
        &(src(10.0, "steel_composite", "model = \"moving-force\"")
            + "en1991_2_additional_damping = true\n"),
    )
    .unwrap()
    .bridges
    .remove(0);
    assert!(
        (b.damping_ratio - (0.0175 + 0.00328877)).abs() < 1e-8,
        "{}",
        b.damping_ratio
    );
    assert!((b.en1991_2_additional_damping_ratio - 0.00328877).abs() < 1e-8);
}

/// The damping keys' errors name file, line and key.
#[test]
fn en_damping_errors_name_the_key() {
    use spancheck::model::inventory::parse;
    use std::path::Path;
    let base = "[[bridge]]\nid = \"E\"\nspan_m = 15\nyoungs_modulus_pa = 34e9\n\
                second_moment_m4 = 0.8\nmass_per_length_kg_per_m = 9000\n";
    for (extra, key, what) in [
        ("", "damping_ratio", "missing"),
        (
            "damping_ratio = 0.02\nen1991_2_bridge_type = \"steel_composite\"\n",
            "damping_ratio",
            "not both",
        ),
        (
            "en1991_2_bridge_type = \"timber\"\n",
            "en1991_2_bridge_type",
            "expected one of",
        ),
        (
            "en1991_2_bridge_type = \"steel_composite\"\nen1991_2_additional_damping = true\n",
            "en1991_2_additional_damping",
            "moving-force",
        ),
        (
            "damping_ratio = 0.02\nen1991_2_additional_damping = true\n",
            "en1991_2_additional_damping",
            "give en1991_2_bridge_type",
        ),
    ] {
        let e = parse(Path::new("en.toml"), &format!("{base}{extra}"))
            .err()
            .unwrap_or_else(|| panic!("{extra}: accepted"))
            .to_string();
        assert!(
            e.starts_with("en.toml:") && e.contains(key) && e.contains(what),
            "{extra}: {e}"
        );
    }
}
