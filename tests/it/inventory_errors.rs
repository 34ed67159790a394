//! Inventory validation: every bad input names file, line, key and the expectation.

use std::path::Path;

use spancheck::model::inventory::parse;
use spancheck::Error;

const GOOD_BRIDGE: &str = r#"
[[bridge]]
id = "B1"
span_m = 20.0
youngs_modulus_pa = 31.6e9
second_moment_m4 = 1.2
mass_per_length_kg_per_m = 6500
damping_ratio = 0.02
"#;

fn err(src: &str) -> String {
    match parse(Path::new("bridges/test.toml"), src) {
        Err(e @ Error::Input(_)) => e.to_string(),
        Err(e) => panic!("expected an input error, got {e}"),
        Ok(_) => panic!("expected an error for:\n{src}"),
    }
}

#[test]
fn shipped_inventory_is_valid() {
    let inv = crate::common::seed_inventory();
    assert_eq!(inv.bridges.len(), 3);
    assert_eq!(inv.tracks.len(), 6);
    assert_eq!(inv.trains[0].layout(&inv.vehicles).axles.len(), 40);
}

#[test]
fn good_minimal_inventory_parses_with_defaults() {
    let inv = parse(Path::new("x.toml"), GOOD_BRIDGE).unwrap();
    assert_eq!(inv.bridges[0].element_length_m, 0.5);
    assert_eq!(inv.analysis.dt_s, 1e-3);
}

#[test]
fn out_of_range_value_names_file_line_key_and_range() {
    let src = GOOD_BRIDGE.replace("span_m = 20.0", "span_m = -3.0");
    let e = err(&src);
    assert!(e.starts_with("bridges/test.toml:4:10:"), "{e}");
    assert!(e.contains("bridge \"B1\".span_m"), "{e}");
    assert!(
        e.contains("expected a finite number in [1, 300] m, got -3"),
        "{e}"
    );
}

#[test]
fn unknown_key_is_an_error_with_position() {
    let src = GOOD_BRIDGE.replace("damping_ratio = 0.02", "damping_ratio = 0.02\nspan_ft = 60");
    let e = err(&src);
    assert!(e.contains("bridges/test.toml:"), "{e}");
    assert!(e.contains("unknown field `span_ft`"), "{e}");
}

#[test]
fn wrong_type_is_an_error_with_position() {
    let src = GOOD_BRIDGE.replace("span_m = 20.0", "span_m = \"twenty\"");
    let e = err(&src);
    assert!(e.contains("bridges/test.toml:4:10:"), "{e}");
    assert!(e.contains("expected f64"), "{e}");
}

#[test]
fn missing_key_is_named() {
    let src = GOOD_BRIDGE.replace("mass_per_length_kg_per_m = 6500\n", "");
    let e = err(&src);
    assert!(
        e.contains("missing field `mass_per_length_kg_per_m`"),
        "{e}"
    );
    // The damping may come from either of two keys; its absence names both.
    let src = GOOD_BRIDGE.replace("damping_ratio = 0.02\n", "");
    let e = err(&src);
    assert!(
        e.contains("bridges/test.toml:2:1: bridge \"B1\".damping_ratio: missing")
            && e.contains("en1991_2_bridge_type"),
        "{e}"
    );
}

#[test]
fn duplicate_ids_are_rejected() {
    let src = format!("{GOOD_BRIDGE}{GOOD_BRIDGE}");
    let e = err(&src);
    assert!(e.contains("duplicate bridge id \"B1\""), "{e}");
}

#[test]
fn train_referencing_unknown_vehicle_is_rejected() {
    let src = format!(
        "{GOOD_BRIDGE}\n[[train]]\nid = \"T\"\ncoaches = [{{ vehicle = \"ICF\", count = 3 }}]\n"
    );
    let e = err(&src);
    assert!(e.contains("no [[vehicle]] with id \"ICF\""), "{e}");
}

#[test]
fn mixed_foundation_basis_is_rejected() {
    let src = format!(
        "{GOOD_BRIDGE}\n[[track]]\nid = \"R\"\nrail_youngs_modulus_pa = 210e9\nrail_second_moment_m4 = 3.2e-5\n\
         rail_mass_per_length_kg_per_m = 60\nrails = 2\nsupport_stiffness_n_per_m = 9e7\nfoundation_damping_n_s_per_m2 = 5e4\n"
    );
    let e = err(&src);
    assert!(e.contains("either per rail support"), "{e}");
}

#[test]
fn nan_and_syntax_errors_are_reported() {
    let e = err(&GOOD_BRIDGE.replace("span_m = 20.0", "span_m = nan"));
    assert!(e.contains("got NaN"), "{e}");
    let e = err("[[bridge]\nid = 1");
    assert!(e.contains("bridges/test.toml:1:"), "{e}");
}

#[test]
fn empty_inventory_is_rejected() {
    let e = err("[inventory]\nname = \"nothing\"\n");
    assert!(e.contains("no [[bridge]]"), "{e}");
}
