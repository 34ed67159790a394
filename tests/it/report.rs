//! Reports (issue 7): golden report data and HTML for a small inventory, the PDF's pages and
//! text, escaping of hostile strings in both formats, byte-reproducibility, the missing-typst
//! message, sign-off input, and `spancheck verify`.
//!
//! Golden files live in `tests/golden/`; volatile fields (git revision) are masked and the SVG
//! figures are replaced by a placeholder in the HTML golden (they are checked for count and
//! well-formedness instead). Regenerate after an intended change with
//! `SPANCHECK_BLESS=1 cargo test --release --test it report::` and review the diff.
//!
//! The PDF tests need the `typst` CLI and `pdftotext`/`pdfinfo` (poppler-utils); `.ci/run`
//! installs them. They fail — never skip — when either is missing.

use std::path::{Path, PathBuf};

use crate::common::{repo, spancheck, spancheck_env};

const FIXTURE: &str = "tests/fixtures/inventories/report.toml";
const NASTY: &str =
    r#"Girder <script>alert("x")</script> & 'q' #set text(red) *b* $x^2$ [l](u) @r"#;

fn tmp(name: &str) -> PathBuf {
    tempfile::Builder::new()
        .prefix(name)
        .tempdir()
        .unwrap()
        .keep()
}

fn assess(out: &Path, format: &str, extra: &[&str]) -> (i32, String, String) {
    let mut args = vec![
        "assess",
        FIXTURE,
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--format",
        format,
    ];
    args.extend_from_slice(extra);
    spancheck(&args)
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Masks what legitimately changes between builds: the git revision.
fn mask(s: &str) -> String {
    s.replace(spancheck::manifest::GIT_REVISION, "<git-revision>")
}

/// Replaces every inline `<svg …</svg>` by `<svg/>`.
fn strip_svg(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    while let Some(a) = rest.find("<svg") {
        out.push_str(&rest[..a]);
        let b = rest[a..].find("</svg>").expect("closed svg") + a + "</svg>".len();
        out.push_str("<svg/>");
        rest = &rest[b..];
    }
    out.push_str(rest);
    out
}

fn golden(name: &str, actual: &str) {
    let path = repo(&format!("tests/golden/{name}"));
    if std::env::var_os("SPANCHECK_BLESS").is_some() {
        std::fs::write(&path, actual).unwrap();
        return;
    }
    let expected = read(&path);
    if expected != actual {
        let line = expected
            .lines()
            .zip(actual.lines())
            .position(|(a, b)| a != b)
            .map_or(expected.lines().count().min(actual.lines().count()), |i| i);
        panic!(
            "{} differs from the output at line {}:\n  golden: {:?}\n  actual: {:?}\n\
             (if the change is intended: SPANCHECK_BLESS=1 cargo test --release --test it report::)",
            path.display(),
            line + 1,
            expected.lines().nth(line),
            actual.lines().nth(line)
        );
    }
}

fn tool(name: &str, arg: &str) {
    let ok = std::process::Command::new(name)
        .arg(arg)
        .output()
        .is_ok_and(|o| o.status.success() || !o.stderr.is_empty() || !o.stdout.is_empty());
    assert!(
        ok,
        "`{name}` is needed by the PDF tests and is not installed: .ci/run installs it \
         (typst: `cargo install --locked typst-cli`; pdftotext/pdfinfo: `apt-get install poppler-utils`)"
    );
}

#[test]
fn report_data_and_html_match_the_golden_files() {
    let out = tmp("report-golden");
    let (code, stdout, stderr) = assess(&out, "json,html", &[]);
    assert_eq!(
        code, 1,
        "S-19.4 fails at its proposed speed\n{stdout}{stderr}"
    );
    let html = read(&out.join("report.html"));
    // Self-contained: no external resource of any kind.
    for needle in [
        "<link",
        "<script",
        "src=\"http",
        "href=\"http",
        "@import",
        "url(",
    ] {
        assert!(
            !html.contains(needle),
            "HTML references an external resource: {needle}"
        );
    }
    // Two bridges × 9 figures (modes, displacement, acceleration, history, spectrum, impact,
    // levels, FTA, Sperling).
    assert_eq!(html.matches("<svg").count(), 18, "figures");
    assert_eq!(html.matches("<svg").count(), html.matches("</svg>").count());
    golden("report.html", &mask(&strip_svg(&html)));

    // The report data, as the library builds it from the results the CLI wrote.
    let results: spancheck::assess::AssessResults =
        serde_json::from_str(&read(&out.join("results.json"))).unwrap();
    let inv = spancheck::model::inventory::load(&repo(FIXTURE)).unwrap();
    let codes = spancheck::codes::load_dir(&repo("codes")).unwrap();
    let data = spancheck::report::build(&spancheck::report::Inputs {
        results: &results,
        inventory: &inv,
        codes: &codes,
        overrides: &spancheck::assess::Overrides::default(),
        signoff: &inv.signoff,
    })
    .unwrap();
    let json = serde_json::to_string_pretty(&data).unwrap() + "\n";
    // The library path and the CLI path give the same report (the HTML embeds the same text).
    assert!(html.contains("Worst case of each rule over the swept range"));
    golden("report-data.json", &mask(&json));
}

#[test]
fn hostile_strings_are_text_in_html_and_pdf_and_outputs_are_reproducible() {
    tool("typst", "--version");
    tool("pdftotext", "-v");
    let a = tmp("report-a");
    let b = tmp("report-b");
    let (code, _, err) = assess(&a, "json,html,pdf", &["--jobs", "1"]);
    assert_eq!(code, 1, "{err}");
    let (code, _, err) = assess(&b, "json,html,pdf", &["--jobs", "2"]);
    assert_eq!(code, 1, "{err}");
    for f in [
        "results.json",
        "report.html",
        "report-src/report-data.json",
        "report-src/report.typ",
    ] {
        assert_eq!(
            read(&a.join(f)),
            read(&b.join(f)),
            "{f} differs between runs"
        );
    }
    assert_eq!(
        std::fs::read(a.join("report.pdf")).unwrap(),
        std::fs::read(b.join("report.pdf")).unwrap(),
        "report.pdf differs between runs"
    );

    let html = read(&a.join("report.html"));
    assert!(!html.contains("<script>"), "raw script tag in HTML");
    assert!(html
        .contains("Girder &#60;script&#62;alert(&#34;x&#34;)&#60;/script&#62; &#38; &#39;q&#39;"));

    let pdf = a.join("report.pdf");
    let info = std::process::Command::new("pdfinfo")
        .arg(&pdf)
        .output()
        .unwrap();
    let info = String::from_utf8_lossy(&info.stdout);
    let pages: u32 = info
        .lines()
        .find_map(|l| l.strip_prefix("Pages:"))
        .and_then(|p| p.trim().parse().ok())
        .unwrap_or_else(|| panic!("no page count in pdfinfo output:\n{info}"));
    // Summary + 2 bridges of ~9 pages (tables and 9 figures) + sign-off/manifest.
    assert!((8..=40).contains(&pages), "{pages} pages");
    assert!(
        info.contains("CreationDate:") && info.contains("2025"),
        "{info}"
    );
    let text = std::process::Command::new("pdftotext")
        .args(["-layout"])
        .arg(&pdf)
        .arg("-")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&text.stdout);
    let flat: String = text.split_whitespace().collect::<Vec<_>>().join(" ");
    for needle in [
        "S-19.4",
        "S-31.9",
        "FAIL",
        "PASS",
        "Sign-off",
        "A. Engineer (test)",
    ] {
        assert!(flat.contains(needle), "PDF text lacks {needle:?}");
    }
    // The hostile name is printed literally (Typst did not interpret it).
    let literal = NASTY.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(
        flat.contains(&literal),
        "PDF text lacks the literal name {literal:?}"
    );
}

#[test]
fn missing_typst_fails_pdf_early_with_install_hint_and_html_still_works() {
    let out = tmp("report-notypst");
    let (code, _, err) = spancheck_env(
        &[
            "assess",
            FIXTURE,
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--format",
            "html,pdf",
        ],
        &[("SPANCHECK_TYPST", "/nonexistent/typst")],
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("cargo install --locked typst-cli"), "{err}");
    assert!(!out.join("results.json").exists(), "failed before any run");
    let (code, _, err) = spancheck_env(
        &[
            "assess",
            FIXTURE,
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--format",
            "html",
        ],
        &[("SPANCHECK_TYPST", "/nonexistent/typst")],
    );
    assert_eq!(code, 1, "{err}");
    assert!(out.join("report.html").exists());
    assert!(!out.join("report.pdf").exists());
}

#[test]
fn signoff_from_flags_overrides_the_inventory_and_bad_dates_are_located() {
    let out = tmp("report-signoff");
    let (code, _, err) = assess(
        &out,
        "json,html",
        &[
            "--checked-by",
            "C. Person,2026-12-05",
            "--approved-by",
            "D. Chief",
        ],
    );
    assert_eq!(code, 1, "{err}");
    let html = read(&out.join("report.html"));
    for s in [
        "A. Engineer (test)",
        "2026-12-01",
        "C. Person",
        "2026-12-05",
        "D. Chief",
    ] {
        assert!(html.contains(s), "sign-off lacks {s}");
    }
    let bad = tmp("report-baddate").join("inv.toml");
    std::fs::write(
        &bad,
        read(&repo(FIXTURE)).replace(
            "prepared_date = \"2026-12-01\"",
            "prepared_date = \"1 Dec 2026\"",
        ),
    )
    .unwrap();
    let (code, _, err) = spancheck(&["assess", bad.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("signoff.prepared_date") && err.contains("YYYY-MM-DD"),
        "{err}"
    );
    assert!(err.contains("inv.toml:"), "names the file and line: {err}");
}

#[test]
fn verify_passes_on_fresh_results_and_fails_after_one_byte_of_the_inventory_changes() {
    let dir = tmp("report-verify");
    let inv = dir.join("inv.toml");
    std::fs::copy(repo(FIXTURE), &inv).unwrap();
    let out = dir.join("out");
    let (code, _, err) = spancheck(&[
        "assess",
        inv.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--format",
        "json",
    ]);
    assert_eq!(code, 1, "{err}");
    let results = out.join("results.json");
    let (code, stdout, err) = spancheck(&["verify", results.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 0, "{stdout}{err}");
    assert!(stdout.contains("verified: inputs unchanged"), "{stdout}");
    let (code, stdout, err) = spancheck(&["verify", results.to_str().unwrap(), "--all", "--quiet"]);
    assert_eq!(code, 0, "{stdout}{err}");

    // A tampered number in the results is caught by the re-run and named by its field.
    let text = read(&results);
    let needle = "\"impact_factor\": 0.";
    let at = text.find(needle).expect("an impact factor") + needle.len();
    let digit = text.as_bytes()[at];
    let mut tampered = text.clone().into_bytes();
    tampered[at] = if digit == b'9' { b'8' } else { digit + 1 };
    let tampered_path = out.join("tampered.json");
    std::fs::write(&tampered_path, tampered).unwrap();
    let (code, stdout, _) = spancheck(&[
        "verify",
        tampered_path.to_str().unwrap(),
        "--all",
        "--quiet",
    ]);
    assert_eq!(code, 1, "{stdout}");
    assert!(stdout.contains("DIFFERS"), "{stdout}");

    // One byte of the inventory.
    let mut bytes = std::fs::read(&inv).unwrap();
    let last = bytes.len() - 1;
    bytes[last] = if bytes[last] == b'\n' { b' ' } else { b'\n' };
    std::fs::write(&inv, bytes).unwrap();
    let (code, stdout, _) = spancheck(&["verify", results.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 1, "{stdout}");
    assert!(
        stdout.contains("CHANGED input") && stdout.contains("inv.toml"),
        "{stdout}"
    );
}
