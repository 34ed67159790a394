//! `check_dir` and `list` on the shipped tables and on an edited copy.

use std::path::Path;

use spancheck::codes::{check_dir, load_dir, run_check, run_list, Context, Metrics, Quantity};

/// Counts of the shipped tables; update when rules or examples are added.
const FILES: usize = 13;
const RULES: usize = 50;
const EXAMPLES: usize = 91;

#[test]
fn shipped_tables_check_clean() {
    let report = check_dir(Path::new("codes")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        (report.files, report.rules, report.examples),
        (FILES, RULES, EXAMPLES)
    );
    assert!(report.failures.is_empty(), "{report}");
    assert_eq!(report.exit_code(), 0);
    // The seed paper's irreproducible Iranian column is recorded, not hidden.
    assert_eq!(report.discrepancies.len(), 4);
    assert!(report.to_string().ends_with(&format!(
        "checked {FILES} files, {RULES} rules, {EXAMPLES} examples in codes: all examples hold"
    )));
}

#[test]
fn edited_limit_fails_its_golden_examples() {
    let tmp = crate::common::codes_with_wrong_rdso_limit();

    let report = check_dir(tmp.path()).unwrap();
    assert_eq!(report.exit_code(), 1);
    assert!(!report.failures.is_empty());
    assert!(report.failures.iter().all(|f| f.rule_id == "RDSO-CDA"));
    let first = &report.failures[0];
    assert_eq!(first.inputs, "L_m = 19.4");
    assert!((first.difference - 1.0 / 25.4).abs() < 1e-3, "{first:?}");
    let text = report.to_string();
    assert!(
        text.contains("rdso-bridge-rules-2008.toml:43: rule RDSO-CDA: example at L_m = 19.4 expected 0.465, got"),
        "{text}"
    );

    let out = run_check(tmp.path());
    assert_eq!(out.exit_code, 1);
    assert!(out.stdout.contains("example(s) FAILED"), "{}", out.stdout);
}

#[test]
fn malformed_dir_is_exit_2() {
    let out = run_check(Path::new("tests/fixtures/codes/malformed/dup_across"));
    assert_eq!(out.exit_code, 2);
    assert!(out.stderr.starts_with("error: "), "{}", out.stderr);
    assert!(out.stderr.contains("duplicate rule id SAME-ID"));
    let out = run_check(Path::new("tests/fixtures/codes/does-not-exist"));
    assert_eq!(out.exit_code, 2);
}

#[test]
fn list_is_an_aligned_table() {
    let out = run_list(Path::new("codes"));
    assert_eq!(out.exit_code, 0);
    let lines: Vec<&str> = out.stdout.lines().collect();
    assert!(lines[0].starts_with("id "));
    assert!(lines[1].starts_with("---"));
    assert_eq!(lines.len(), RULES + 3);
    assert_eq!(*lines.last().unwrap(), format!("{RULES} rules"));
    let rdso = lines.iter().find(|l| l.starts_with("RDSO-CDA ")).unwrap();
    for cell in ["IRS Bridge Rules (RDSO)", "2.4.1.1", "impact_factor", "V2"] {
        assert!(rdso.contains(cell), "{rdso}");
    }
    // Columns line up: the quantity column starts at the header's offset (in characters).
    let col = lines[0]
        .chars()
        .collect::<String>()
        .find("quantity")
        .unwrap();
    let offset = |l: &str| {
        l.chars()
            .collect::<Vec<_>>()
            .windows(13)
            .position(|w| w.iter().collect::<String>() == "impact_factor")
    };
    assert_eq!(offset(rdso), Some(col));
}

#[test]
fn verdict_order_is_file_order_then_rule_order() {
    let codes = load_dir(Path::new("codes")).unwrap();
    let ctx = Context::new()
        .with_span_m(25.28)
        .unwrap()
        .with_speed_kmh(158.4)
        .unwrap();
    let metrics = Metrics::new().with_scalar(Quantity::ImpactFactor, 0.25);
    let a = codes.evaluate(&ctx, &metrics);
    let ids: Vec<&str> = a.verdicts.iter().map(|v| v.rule_id.as_str()).collect();
    let listed: Vec<String> = codes.list().entries.into_iter().map(|e| e.id).collect();
    assert_eq!(ids, listed);
    // Selecting by code id or file stem, in file order whatever the order asked.
    let sel = codes
        .evaluate_selected(&["RDSO", "aashto-standard-17"], &ctx, &metrics)
        .unwrap();
    let ids: Vec<&str> = sel.verdicts.iter().map(|v| v.rule_id.as_str()).collect();
    assert_eq!(ids, ["AASHTO-IMPACT", "RDSO-CDA"]);
    assert!(codes.evaluate_selected(&["NOPE"], &ctx, &metrics).is_err());
    // Seed paper spans, 25.28 m: I = 0.25 is within RDSO (0.406) and AREMA (0.273) but above
    // AASHTO (0.240).
    assert!(a.get("RDSO-CDA").unwrap().passed());
    assert!(a.get("AASHTO-IMPACT").unwrap().failed());
    assert!(a.get("AREMA-IMPACT-V").unwrap().passed());
    let shown = a.to_string();
    assert!(shown.contains("RDSO-CDA"), "{shown}");
    assert!(shown.lines().last().unwrap().ends_with("not applicable"));
}
