//! Malformed tables: each error names the file (with line and column), the rule and the key.

use std::path::Path;

use spancheck::codes::{load_dir, load_file, CodesError};

const DIR: &str = "tests/fixtures/codes/malformed";

fn error_of(name: &str) -> String {
    let path = Path::new(DIR).join(name);
    match load_file(&path) {
        Ok(_) => panic!("{} loaded without error", path.display()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn unknown_variable() {
    assert_eq!(
        error_of("unknown_variable.toml"),
        "tests/fixtures/codes/malformed/unknown_variable.toml:14:9: rule BAD-VAR: limit: unknown \
         variable `span_m` (known: L_m, v_kmh, v_m_per_s, f1_hz, S_girder_m, f_hz)"
    );
}

#[test]
fn missing_unit() {
    assert_eq!(
        error_of("missing_unit.toml"),
        "tests/fixtures/codes/malformed/missing_unit.toml:8:1: rule BAD-UNIT: unit: missing unit \
         (the canonical unit of impact_factor is \"-\")"
    );
}

#[test]
fn unit_not_canonical() {
    assert_eq!(
        error_of("unit_mismatch.toml"),
        "tests/fixtures/codes/malformed/unit_mismatch.toml:8:1: rule BAD-UNIT2: unit: unit \"%\" \
         does not match quantity impact_factor (canonical unit \"-\")"
    );
}

#[test]
fn wrong_type() {
    assert_eq!(
        error_of("wrong_type.toml"),
        "tests/fixtures/codes/malformed/wrong_type.toml:22:13: rule BAD-TYPE: \
         example[0].tolerance: failed to parse TOML (invalid type: string \"small\", expected f64)"
    );
}

#[test]
fn duplicate_id_within_a_file() {
    assert_eq!(
        error_of("duplicate_id.toml"),
        "tests/fixtures/codes/malformed/duplicate_id.toml:24:1: duplicate rule id RDSO-LIKE \
         (first defined at tests/fixtures/codes/malformed/duplicate_id.toml:8)"
    );
}

#[test]
fn duplicate_id_across_files() {
    let err = load_dir(&Path::new(DIR).join("dup_across")).unwrap_err();
    assert!(matches!(err, CodesError::DuplicateId { ref id, .. } if id == "SAME-ID"));
    assert_eq!(
        err.to_string(),
        "tests/fixtures/codes/malformed/dup_across/b.toml:8: duplicate rule id SAME-ID \
         (first defined at tests/fixtures/codes/malformed/dup_across/a.toml:8)"
    );
}

#[test]
fn formula_syntax_error() {
    assert_eq!(
        error_of("syntax_error.toml"),
        "tests/fixtures/codes/malformed/syntax_error.toml:14:9: rule BAD-SYNTAX: limit: syntax \
         error in formula `0.15 + 8.0/(6.0 + L_m` (Found an unmatched opening parenthesis '('.)"
    );
}

#[test]
fn unknown_key_in_rule() {
    let msg = error_of("unknown_key.toml");
    assert!(
        msg.starts_with(
            "tests/fixtures/codes/malformed/unknown_key.toml:15:1: rule BAD-KEY: speed_limit: \
             failed to parse TOML (unknown field `speed_limit`, expected one of `id`,"
        ),
        "{msg}"
    );
}

#[test]
fn unknown_key_at_top_level_and_in_header() {
    assert_eq!(
        error_of("unknown_top_key.toml"),
        "tests/fixtures/codes/malformed/unknown_top_key.toml:1:1: extra: failed to parse TOML \
         (unknown field `extra`, expected one of `code`, `constants`, `rule`)"
    );
    assert_eq!(
        error_of("unknown_code_key.toml"),
        "tests/fixtures/codes/malformed/unknown_code_key.toml:2:1: code.id2: failed to parse TOML \
         (unknown field `id2`, expected one of `id`, `title`, `document`, `edition`)"
    );
}

#[test]
fn limit_not_finite_at_probe_point() {
    assert_eq!(
        error_of("not_finite.toml"),
        "tests/fixtures/codes/malformed/not_finite.toml:14:9: rule BAD-PROBE: limit: limit does \
         not evaluate to a finite number at L_m = 20 (result is not finite (inf))"
    );
}

#[test]
fn integer_literal_is_refused() {
    assert_eq!(
        error_of("integer_literal.toml"),
        "tests/fixtures/codes/malformed/integer_literal.toml:14:9: rule BAD-INT: limit: formula \
         `0.15 + 8/(6.0 + L_m)` contains the integer literal 8; write 8.0 (evalexpr divides \
         integers exactly, so 1/2 = 0)"
    );
}

#[test]
fn unknown_selector_value() {
    assert_eq!(
        error_of("unknown_selector_value.toml"),
        "tests/fixtures/codes/malformed/unknown_selector_value.toml:15:23: rule BAD-SEL: \
         when.track_type: selector track_type has no value \"balasted\" (allowed: ballasted, \
         direct_fastened)"
    );
}

#[test]
fn unknown_quantity() {
    let msg = error_of("unknown_quantity.toml");
    assert!(
        msg.starts_with(
            "tests/fixtures/codes/malformed/unknown_quantity.toml:11:12: rule BAD-QTY: quantity: \
             failed to parse TOML (unknown variant `impact`, expected one of `impact_factor`,"
        ),
        "{msg}"
    );
}

#[test]
fn example_must_cover_formula_variables() {
    assert_eq!(
        error_of("example_missing_input.toml"),
        "tests/fixtures/codes/malformed/example_missing_input.toml:19:1: rule BAD-EX: \
         example[0].inputs: inputs do not set `L_m`, which the limit formula uses"
    );
}

#[test]
fn constant_without_unit() {
    assert_eq!(
        error_of("constant_without_unit.toml"),
        "tests/fixtures/codes/malformed/constant_without_unit.toml:8:1: constants.ft.unit: \
         constant `ft` has no unit"
    );
}

#[test]
fn toml_syntax_error_names_file_and_line() {
    let err = spancheck::codes::load_str(
        Path::new("inline.toml"),
        "[code]\nid = \"X\"\ntitle = \"t\"\ndocument = \"d\"\nedition = \"1\"\n[[rule]\n",
    )
    .unwrap_err();
    let msg = err.to_string();
    assert!(msg.starts_with("inline.toml:6:"), "{msg}");
    assert!(msg.contains("failed to parse TOML"), "{msg}");
}

/// Issue 23: a rule must say what kind of limit it is; a table without `kind` does not load.
#[test]
fn missing_kind() {
    assert_eq!(
        error_of("missing_kind.toml"),
        "tests/fixtures/codes/malformed/missing_kind.toml:8:1: rule NO-KIND: kind: every rule \
         must declare its kind: one of \"limit\", \"comfort\", \"environmental\", \"screening\", \
         \"informative\" (see codes/README.md)"
    );
}

#[test]
fn unknown_kind() {
    let e = error_of("unknown_kind.toml");
    assert!(
        e.starts_with("tests/fixtures/codes/malformed/unknown_kind.toml:")
            && e.contains("rule BAD-KIND")
            && e.contains("kind")
            && e.contains("safety"),
        "{e}"
    );
}
