//! `spancheck selftest`: the verification catalogue passes, through the library and through
//! the binary, and `docs/verification.md` is its current output.
//!
//! The catalogue itself (cases, references, tolerances) is `src/verification/`; the
//! verification tests of this directory call its cases (`common::assert_case`) and add the
//! checks that are not catalogue rows.

use std::collections::BTreeSet;
use std::sync::OnceLock;

use spancheck::verification::{self, Inputs, Report, REPORT_COMMAND};

use crate::common::{repo, seed_inventory, shipped_codes, spancheck};

/// The catalogue, run once for this test binary.
fn report() -> &'static Report {
    static REPORT: OnceLock<Report> = OnceLock::new();
    REPORT.get_or_init(|| {
        let inventory = seed_inventory();
        let codes = shipped_codes();
        verification::run(&Inputs {
            inventory: &inventory,
            codes: &codes,
        })
        .unwrap_or_else(|e| panic!("{e}"))
    })
}

#[test]
fn every_check_of_the_catalogue_passes() {
    let r = report();
    let failed: Vec<String> = r
        .rows()
        .filter(|row| !row.passed)
        .map(|row| format!("{row:?}"))
        .collect();
    assert!(failed.is_empty(), "failed checks:\n{}", failed.join("\n"));
    assert!(r.all_passed());
    // The catalogue covers what issue 8 lists; a case silently dropped is a regression.
    let ids: Vec<&str> = r.cases.iter().map(|c| c.case.id).collect();
    for id in [
        "FREQ",
        "STATIC",
        "MF-SINGLE",
        "MF-1A",
        "MF-TRAIN",
        "WINKLER",
        "YANG-YAU",
        "VBI2D",
        "SPERLING",
        "WK",
        "GOLDEN",
    ] {
        assert!(ids.contains(&id), "case {id} missing from the catalogue");
    }
    assert!(r.rows().count() >= 90, "{} checks", r.rows().count());
}

#[test]
fn ids_are_unique_and_every_row_cites_a_source() {
    let r = report();
    let cases: BTreeSet<&str> = r.cases.iter().map(|c| c.case.id).collect();
    assert_eq!(cases.len(), r.cases.len(), "duplicate case id");
    let rows: BTreeSet<&str> = r.rows().map(|row| row.id.as_str()).collect();
    assert_eq!(rows.len(), r.rows().count(), "duplicate check id");
    for c in &r.cases {
        assert!(!c.case.about.is_empty(), "{}: no description", c.case.id);
        for row in &c.rows {
            assert!(
                row.id.starts_with(&format!("{}/", c.case.id)),
                "{}: id not under its case",
                row.id
            );
            assert!(!row.source.is_empty(), "{}: no source", row.id);
            assert!(row.tolerance.value >= 0.0, "{}: negative tolerance", row.id);
        }
    }
}

#[test]
fn docs_verification_md_is_current() {
    let path = repo("docs/verification.md");
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    let fresh = report().to_markdown();
    if committed != fresh {
        let line = committed
            .lines()
            .zip(fresh.lines())
            .position(|(a, b)| a != b)
            .map_or_else(
                || committed.lines().count().min(fresh.lines().count()) + 1,
                |i| i + 1,
            );
        panic!(
            "docs/verification.md is not the current selftest output (first difference at line \
             {line}); regenerate it with `{REPORT_COMMAND}` and commit it"
        );
    }
}

#[test]
fn binary_prints_the_table_writes_the_same_report_and_exits_0() {
    let tmp = tempfile::tempdir().unwrap();
    let out_md = tmp.path().join("verification.md");
    let (code, out, err) = spancheck(&["selftest", "--report", out_md.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}\n{err}");
    let first = out.lines().next().unwrap_or_default();
    for col in [
        "check",
        "source",
        "reference",
        "computed",
        "difference",
        "tolerance",
        "result",
    ] {
        assert!(first.contains(col), "header lacks {col}: {first}");
    }
    assert!(out.contains("MF-SINGLE/v=80.00"), "{out}");
    assert!(
        out.trim_end()
            .ends_with(&format!("selftest: {}", report().summary())),
        "{out}"
    );
    assert!(!out.contains("FAIL"), "{out}");
    let written = std::fs::read_to_string(&out_md).unwrap();
    assert_eq!(
        written,
        report().to_markdown(),
        "binary and library reports differ"
    );
    // No temporary file left beside the report.
    let names: Vec<_> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
}

#[test]
fn a_failing_check_exits_1_and_is_named() {
    // A copy of the tables with one golden example made wrong: the catalogue's GOLDEN row for
    // that table fails, the others still pass.
    let tmp = crate::common::codes_with_wrong_rdso_limit();
    let (code, out, err) = spancheck(&["selftest", "--codes", tmp.path().to_str().unwrap()]);
    assert_eq!(code, 1, "{out}\n{err}");
    assert!(out.contains("failed: GOLDEN/RDSO\n"), "{out}");
    assert!(out.contains("1 failed"), "{out}");
}

#[test]
fn missing_inputs_are_input_errors() {
    let (code, _, err) = spancheck(&["selftest", "--inventory", "no/such/inventory.toml"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("no/such/inventory.toml"), "{err}");
}
