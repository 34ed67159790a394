//! `spancheck selftest --seed-study`: the generator of `docs/seed-study.md` on a tiny
//! results file (the small fixture inventory, three speeds), so that it cannot rot while the
//! full study (an hour) is not part of the test suite.
//!
//! TEST GOAL: the binary writes the document and one SVG per span and quantity; every linked
//! figure exists; the output is byte-reproducible and equal to the library's; results from
//! another inventory are refused; the committed `docs/seed-study.md` names the commands that
//! produce it, links only figures that exist, and carries the current generator's header.

use std::path::Path;

use spancheck::verification::seed_study::{self, ASSESS_COMMAND, REPORT_COMMAND};

use crate::common::{repo, spancheck};

const FIXTURE: &str = "tests/fixtures/inventories/small.toml";
/// The mark of the document committed before the full results existed.
const PENDING: &str = "**The numbers of this document are pending.**";

/// Runs `assess` on the fixture over three speeds into `dir`; returns the results path.
fn tiny_results(dir: &Path) -> std::path::PathBuf {
    let out = dir.join("out");
    let (code, o, e) = spancheck(&[
        "assess",
        FIXTURE,
        "--out",
        out.to_str().unwrap(),
        "--format",
        "json",
        "--speeds",
        "60:80:10",
        "--quiet",
    ]);
    assert!(code == 0 || code == 1, "assess: {code}\n{o}\n{e}");
    out.join("results.json")
}

fn generate(results: &Path, report: &Path, inventory: &str) -> (i32, String, String) {
    spancheck(&[
        "selftest",
        "--seed-study",
        results.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
        "--inventory",
        inventory,
    ])
}

/// The links `](dir/name.svg)` of a document.
fn figure_links(md: &str) -> Vec<String> {
    md.split("](")
        .skip(1)
        .filter_map(|s| s.split(')').next())
        .filter(|l| l.ends_with(".svg"))
        .map(str::to_owned)
        .collect()
}

#[test]
fn generator_writes_a_reproducible_document_with_its_figures() {
    let tmp = tempfile::tempdir().unwrap();
    let results = tiny_results(tmp.path());
    let report = tmp.path().join("a").join("seed-study.md");
    std::fs::create_dir_all(report.parent().unwrap()).unwrap();
    let (code, out, err) = generate(&results, &report, FIXTURE);
    assert_eq!(code, 0, "{out}\n{err}");
    let md = std::fs::read_to_string(&report).unwrap();
    for section in [
        "## Summary",
        "## 1. Natural frequency (Table 5)",
        "## 2. Resonance speed",
        "## 3. Which harmonic",
        "## 4. Impact factor",
        "## 5. Midspan displacement and acceleration (Fig. 8)",
        "## 6. Vibration level VAL",
        "## 7. Sperling",
        "## 8. Influence of the track class",
        "## 9. Figures",
    ] {
        assert!(md.contains(section), "missing {section}");
    }
    assert!(md.contains(ASSESS_COMMAND) && md.contains(REPORT_COMMAND));
    // Both fixture spans are seed spans: the paper's f1 and Table 6 appear beside ours.
    assert!(md.contains("| 9.38 |") && md.contains("| 6.034 |"), "{md}");
    assert!(md.contains("| 0.012 |"), "n = 4 geometry factor: {md}");
    let links = figure_links(&md);
    assert_eq!(links.len(), 10, "2 spans × 5 figures: {links:?}");
    for l in &links {
        let svg = std::fs::read_to_string(report.parent().unwrap().join(l))
            .unwrap_or_else(|e| panic!("{l}: {e}"));
        assert!(svg.starts_with("<svg"), "{l}");
    }

    // Byte-reproducible, and the library gives the same document.
    let again = tmp.path().join("b").join("seed-study.md");
    std::fs::create_dir_all(again.parent().unwrap()).unwrap();
    assert_eq!(generate(&results, &again, FIXTURE).0, 0);
    assert_eq!(md, std::fs::read_to_string(&again).unwrap());
    for l in &links {
        assert_eq!(
            std::fs::read(report.parent().unwrap().join(l)).unwrap(),
            std::fs::read(again.parent().unwrap().join(l)).unwrap(),
            "{l} differs between two runs"
        );
    }
    let parsed: spancheck::assess::AssessResults =
        serde_json::from_str(&std::fs::read_to_string(&results).unwrap()).unwrap();
    let inv = spancheck::model::inventory::load(&repo(FIXTURE)).unwrap();
    let codes = spancheck::codes::load_dir(&repo("codes")).unwrap();
    let lib = seed_study::generate(&parsed, &inv, &codes, "seed-study").unwrap();
    assert_eq!(lib.markdown, md);

    // Results of another inventory are refused (exit 2), and --report is required.
    let (code, _, err) = generate(
        &results,
        &tmp.path().join("c.md"),
        "bridges/indian-railways.toml",
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("SHA-256"), "{err}");
    let (code, _, err) = spancheck(&["selftest", "--seed-study", results.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn pending_document_says_so() {
    assert!(seed_study::pending_markdown().contains(PENDING));
}

#[test]
fn committed_document_names_its_commands_and_its_figures_exist() {
    let md = std::fs::read_to_string(repo("docs/seed-study.md")).expect("docs/seed-study.md");
    assert!(
        md.contains(ASSESS_COMMAND),
        "docs/seed-study.md lacks `{ASSESS_COMMAND}`"
    );
    assert!(
        md.contains(REPORT_COMMAND),
        "docs/seed-study.md lacks `{REPORT_COMMAND}`"
    );
    if md.contains(PENDING) {
        return;
    }
    for l in figure_links(&md) {
        assert!(
            repo("docs").join(&l).is_file(),
            "docs/{l} is linked but missing"
        );
    }
    // The text before the results' manifest comes from the generator alone: a generator
    // change that is not followed by a regeneration of the document shows here.
    let head = |s: &str| {
        s.split("**Results used.**")
            .next()
            .unwrap_or_default()
            .to_owned()
    };
    let tmp = tempfile::tempdir().unwrap();
    let results = tiny_results(tmp.path());
    let report = tmp.path().join("seed-study.md");
    assert_eq!(generate(&results, &report, FIXTURE).0, 0);
    assert_eq!(
        head(&md),
        head(&std::fs::read_to_string(&report).unwrap()),
        "docs/seed-study.md was written by another version of the generator; regenerate it \
         with `{REPORT_COMMAND}`"
    );
}

/// A run that lost wheel contact supplies no number to the document (its bilateral contact is
/// unphysical after the loss): a huge value planted in one is nowhere, and the loss is
/// counted.
#[test]
fn a_run_that_lost_contact_supplies_no_number() {
    let tmp = tempfile::tempdir().unwrap();
    let results = tiny_results(tmp.path());
    let mut parsed: spancheck::assess::AssessResults =
        serde_json::from_str(&std::fs::read_to_string(&results).unwrap()).unwrap();
    let inv = spancheck::model::inventory::load(&repo(FIXTURE)).unwrap();
    let codes = spancheck::codes::load_dir(&repo("codes")).unwrap();
    let clean = seed_study::generate(&parsed, &inv, &codes, "seed-study").unwrap();
    let run = parsed.bridges[0]
        .runs
        .iter_mut()
        .find(|r| r.status == "ok" && r.impact_factor.is_some())
        .unwrap();
    run.status = "contact_lost".into();
    run.impact_factor = Some(98.765);
    run.max_midspan_displacement_m = Some(0.987_65);
    let lost = seed_study::generate(&parsed, &inv, &codes, "seed-study").unwrap();
    assert!(clean
        .markdown
        .contains("runs, of which 0 lost wheel–rail contact"));
    assert!(
        lost.markdown
            .contains("runs, of which 1 lost wheel–rail contact"),
        "the loss is counted"
    );
    assert!(
        !lost.markdown.contains("98.76"),
        "a lost run's impact factor is reported"
    );
    assert!(
        !lost.markdown.contains("987.6"),
        "a lost run's displacement is reported"
    );
}
