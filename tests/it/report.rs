//! Reports (issues 7 and 26): golden report data and HTML for a small inventory, the report
//! read as a reader would — the HTML in headless Chromium, the PDF through poppler — the
//! figures' print size, dash arrays and file size, the `[report]` cover block, escaping of
//! hostile strings in both formats, byte-reproducibility, the missing-typst message, sign-off
//! input, and `spancheck verify`.
//!
//! Golden files live in `tests/golden/`; volatile fields (git revision) are masked and the SVG
//! figures are replaced by a placeholder in the HTML goldens (they are checked for count,
//! print size and structure instead). Regenerate after an intended change with
//! `SPANCHECK_BLESS=1 cargo test --release --test it report::` and review the diff.
//!
//! The PDF tests need the `typst` CLI and `pdftotext`/`pdfinfo`/`pdftohtml` (poppler-utils),
//! the browser tests Chromium (`/usr/bin/chromium` or `SPANCHECK_CHROMIUM`); `.ci/install-tools`
//! installs them. They fail — never skip — when one is missing.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common::{repo, spancheck, spancheck_env};

const FIXTURE: &str = "tests/fixtures/inventories/report.toml";
const NASTY: &str =
    r#"Girder <script>alert("x")</script> & 'q' #set text(red) *b* $x^2$ [l](u) @r"#;
/// The printed width of A4 in PDF points, and its height (ISO 216: 210 × 297 mm).
const A4_PT: (f64, f64) = (595.28, 841.89);
/// Largest HTML page of one bridge, bytes (issue 26's budget: 150 KB on the seed study).
const BRIDGE_PAGE_BUDGET: usize = 150 * 1024;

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

/// The inline SVGs of a page.
fn svgs(s: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut rest = s;
    while let Some(a) = rest.find("<svg") {
        let b = rest[a..].find("</svg>").expect("closed svg") + a + "</svg>".len();
        out.push(&rest[a..b]);
        rest = &rest[b..];
    }
    out
}

/// Replaces every inline `<svg …</svg>` by `<svg/>`.
fn strip_svg(s: &str) -> String {
    let mut out = s.to_string();
    for svg in svgs(s) {
        out = out.replacen(svg, "<svg/>", 1);
    }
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
    let ok = Command::new(name)
        .arg(arg)
        .output()
        .is_ok_and(|o| o.status.success() || !o.stderr.is_empty() || !o.stdout.is_empty());
    assert!(
        ok,
        "`{name}` is needed by the report tests and is not installed: .ci/install-tools installs \
         it (typst: `cargo install --locked typst-cli`; pdftotext/pdfinfo/pdftohtml: \
         `apt-get install poppler-utils`; chromium: `apt-get install chromium`)"
    );
}

fn chromium_program() -> String {
    std::env::var("SPANCHECK_CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into())
}

/// Runs headless Chromium on `page` with `args` (a fresh profile, no network services);
/// returns its stdout.
fn chromium(page: &Path, args: &[&str]) -> String {
    tool(&chromium_program(), "--version");
    let profile = tmp("chromium-profile");
    let out = Command::new(chromium_program())
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(args)
        .arg(format!("file://{}", page.display()))
        .output()
        .expect("chromium runs");
    let _ = std::fs::remove_dir_all(&profile);
    assert!(
        out.status.success(),
        "chromium failed on {}: {}",
        page.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn pdfinfo(pdf: &Path) -> String {
    tool("pdfinfo", "-v");
    let o = Command::new("pdfinfo").arg(pdf).output().unwrap();
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn pages(info: &str) -> u32 {
    info.lines()
        .find_map(|l| l.strip_prefix("Pages:"))
        .and_then(|p| p.trim().parse().ok())
        .unwrap_or_else(|| panic!("no page count in pdfinfo output:\n{info}"))
}

/// The page size "W x H pts" of pdfinfo.
fn page_size(info: &str) -> (f64, f64) {
    let l = info
        .lines()
        .find_map(|l| l.strip_prefix("Page size:"))
        .unwrap_or_else(|| panic!("no page size:\n{info}"));
    let mut it = l.split_whitespace();
    let w = it.next().and_then(|x| x.parse().ok()).unwrap();
    let _x = it.next();
    let h = it.next().and_then(|x| x.parse().ok()).unwrap();
    (w, h)
}

/// The text of pages `first..=last` (all with `None`), whitespace collapsed.
fn pdf_text(pdf: &Path, range: Option<(u32, u32)>) -> String {
    tool("pdftotext", "-v");
    let mut c = Command::new("pdftotext");
    if let Some((a, b)) = range {
        c.args(["-f", &a.to_string(), "-l", &b.to_string()]);
    }
    let o = c.arg(pdf).arg("-").output().unwrap();
    String::from_utf8_lossy(&o.stdout)
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

fn assert_a4(info: &str, what: &str) {
    let (w, h) = page_size(info);
    assert!(
        (w - A4_PT.0).abs() < 1.0 && (h - A4_PT.1).abs() < 1.0,
        "{what} is not A4: {w} × {h} pt"
    );
}

/// Every word of the PDF inside the page less `margin_pt` on each side (pdftotext -bbox).
fn assert_no_text_beyond_the_margins(pdf: &Path, margin_pt: f64) {
    let o = Command::new("pdftotext")
        .args(["-bbox"])
        .arg(pdf)
        .arg("-")
        .output()
        .unwrap();
    let html = String::from_utf8_lossy(&o.stdout);
    let (mut page_w, mut worst, mut n) = (A4_PT.0, (0.0_f64, String::new()), 0);
    for line in html.lines() {
        let attr = |name: &str| -> Option<f64> {
            let key = format!("{name}=\"");
            let i = line.find(&key)? + key.len();
            line[i..line[i..].find('"')? + i].parse().ok()
        };
        if line.trim_start().starts_with("<page") {
            page_w = attr("width").unwrap_or(page_w);
        } else if line.trim_start().starts_with("<word") {
            n += 1;
            let (x0, x1) = (attr("xMin").unwrap(), attr("xMax").unwrap());
            let over = (margin_pt - x0).max(x1 - (page_w - margin_pt));
            if over > worst.0 {
                worst = (over, line.trim().to_string());
            }
        }
    }
    assert!(n > 100, "{} words only", n);
    assert!(
        worst.0 <= 0.0,
        "{}: a word crosses the {margin_pt} pt margin by {:.1} pt: {}",
        pdf.display(),
        worst.0,
        worst.1
    );
}

/// The bookmarks (outline) of a PDF, as pdftohtml -xml lists them.
fn bookmarks(pdf: &Path) -> Vec<String> {
    tool("pdftohtml", "-v");
    let dir = tmp("pdf-outline");
    let xml = dir.join("out");
    let o = Command::new("pdftohtml")
        .args(["-xml", "-i", "-q", "-stdout"])
        .arg(pdf)
        .arg(&xml)
        .output()
        .unwrap();
    let s = String::from_utf8_lossy(&o.stdout);
    let mut out = Vec::new();
    let mut rest = s.as_ref();
    while let Some(i) = rest.find("<item") {
        rest = &rest[i..];
        let a = rest.find('>').unwrap() + 1;
        let b = rest.find("</item>").unwrap();
        out.push(rest[a..b].trim().to_string());
        rest = &rest[b..];
    }
    out
}

/// No page ends with a heading (a bookmark title) alone at its foot: the last line of text
/// above the footer of every page is not a heading.
fn assert_no_heading_alone_at_a_page_foot(pdf: &Path, headings: &[String]) {
    let n = pages(&pdfinfo(pdf));
    let flat = |s: &str| s.split_whitespace().collect::<Vec<_>>().join(" ");
    let headings: Vec<String> = headings
        .iter()
        .map(|h| flat(&h.replace("&amp;", "&")))
        .collect();
    for p in 1..=n {
        let o = Command::new("pdftotext")
            .args(["-layout", "-f", &p.to_string(), "-l", &p.to_string()])
            .arg(pdf)
            .arg("-")
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&o.stdout);
        let footer = format!("page {p} of {n}");
        let last = text
            .lines()
            .map(flat)
            .rfind(|l| !l.is_empty() && !l.contains(&footer))
            .unwrap_or_default();
        assert!(
            !headings.contains(&last),
            "{}: page {p} ends with the heading {last:?}",
            pdf.display()
        );
    }
}

fn bridge_pages(out: &Path) -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = std::fs::read_dir(out.join("bridges"))
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".html"))
        .map(|n| {
            let s = read(&out.join("bridges").join(&n));
            (n, s)
        })
        .collect();
    v.sort();
    v
}

/// Issue 26 on schema 3: every bridge's governing case, verdicts at the proposed and current
/// speeds, side-by-side decisions, bands and solution check reach the report from
/// `results.json` unchanged, out-of-scope rules are never shown as passes, and informative
/// rules are never in a governing group.
fn schema3_is_shown_whole(
    results: &spancheck::assess::AssessResults,
    data: &spancheck::report::ReportData,
    pages: &[(String, String)],
) {
    use spancheck::compliance::{Role, RuleStatus};
    for ((r, b), (name, page)) in results.bridges.iter().zip(&data.bridges).zip(pages) {
        let word = |v: spancheck::compliance::Verdict| match v {
            spancheck::compliance::Verdict::Pass => "PASS",
            spancheck::compliance::Verdict::Fail => "FAIL",
            spancheck::compliance::Verdict::OutOfScope => "OUT OF SCOPE",
        };
        assert_eq!(b.verdict, word(r.verdict), "{name}");
        assert_eq!(
            b.at_proposed.verdict,
            word(r.at_proposed_speed.verdict),
            "{name}"
        );
        assert_eq!(
            b.at_current.as_ref().map(|c| c.verdict.as_str()),
            r.at_current_speed.as_ref().map(|c| word(c.verdict)),
            "{name}"
        );
        // The governing case whole, on the page's first screen (the headline box).
        let gr = r.governing.as_ref().expect("a governing case");
        let g = b.governing.as_ref().unwrap();
        let head = &page[..page.find("<h3>Identification</h3>").unwrap()];
        for needle in [
            &gr.rule.rule_id,
            &gr.rule.rule_set,
            &gr.rule.document,
            &gr.rule.edition,
            &gr.rule.clause,
            &g.kind,
            &g.confidence,
            &g.utilisation,
            &g.speed,
            &g.limited_by,
        ] {
            assert!(
                head.contains(needle.as_str()),
                "{name}: {needle:?} not in the headline box"
            );
        }
        assert!(g.margin.contains(&format!(
            "permissible line speed {} km/h",
            r.permissible_speed_kmh
                .map_or("-".into(), |p| format!("{p:.1}"))
        )));
        assert!(g.margin.contains(&format!(
            "speed margin factor {}",
            results.settings.speed_margin_factor
        )));
        // Out of scope is never a pass; informative sets never sit in a governing group.
        let shown = |rule: &str| {
            b.at_proposed
                .groups
                .iter()
                .flat_map(|gr| gr.rows.iter().map(move |row| (gr.title.as_str(), row)))
                .find(|(_, row)| row.rule_id == rule)
        };
        let mut out_of_scope = 0;
        for v in &r.at_proposed_speed.verdicts.verdicts {
            let Some((title, row)) = shown(&v.rule_id) else {
                assert_eq!(
                    v.status,
                    RuleStatus::NotApplicable,
                    "{name}: {} missing",
                    v.rule_id
                );
                continue;
            };
            if v.status == RuleStatus::OutOfScope {
                out_of_scope += 1;
                assert_eq!(row.status, "out of scope", "{name}: {}", v.rule_id);
            }
            if v.role == Role::Informative {
                assert!(
                    title.starts_with("Informative rule sets"),
                    "{name}: {}",
                    v.rule_id
                );
            } else if v.rule_set != "SPANCHECK" {
                assert!(
                    title.starts_with("Governing rule sets"),
                    "{name}: {}",
                    v.rule_id
                );
            }
        }
        assert!(
            out_of_scope > 0 || name != "S-19.4.html",
            "the fixture's RDSO rule is out of its range at 180 km/h"
        );
        assert_eq!(b.side_by_side.len(), r.side_by_side.len(), "{name}");
        assert_eq!(b.screening.len(), r.screening.len(), "{name}");
        assert_eq!(b.solution_check.len(), r.solution_check.len(), "{name}");
        assert!(
            !r.solution_check.is_empty(),
            "{name}: the fixture runs the solution check"
        );
        let sc = &r.solution_check[0];
        assert!(page.contains("Solution check"), "{name}");
        assert!(g.checks.iter().any(|i| i.label == "Solution check"
            && i.value
                .contains(&format!("tolerance {} %", sc.tolerance * 100.0))));
        // The band of every quantity at the proposed speed, as stored.
        let at = r
            .speeds
            .iter()
            .find(|s| s.speed_m_per_s == r.at_proposed_speed.speed_m_per_s)
            .unwrap();
        let bands = b
            .bands_proposed
            .as_ref()
            .expect("bands at the proposed speed");
        assert_eq!(bands.rows.len(), at.quantities.len(), "{name}");
        assert_eq!(
            b.bands_governing
                .as_ref()
                .map(|t| t.rows.iter().filter(|r| r.governing).count()),
            gr.rule.quantity.map(|_| 1),
            "{name}: the governing speed is marked once"
        );
    }
}

/// The figures, tables and text a reader needs, in the golden files and beyond them.
#[test]
fn report_data_and_html_match_the_golden_files() {
    let out = tmp("report-golden");
    let (code, stdout, stderr) = assess(&out, "json,html", &[]);
    assert_eq!(
        code, 1,
        "a bridge fails at its proposed speed\n{stdout}{stderr}"
    );
    let summary = read(&out.join("report.html"));
    let pages = bridge_pages(&out);
    assert_eq!(
        pages.iter().map(|p| p.0.as_str()).collect::<Vec<_>>(),
        ["S-19.4.html", "S-31.9.html"]
    );
    // Self-contained: no external resource of any kind; one inline script on the summary page
    // (the table's filter and sort), none on the bridge pages.
    for (name, html) in
        std::iter::once(("report.html", &summary)).chain(pages.iter().map(|p| (p.0.as_str(), &p.1)))
    {
        for needle in [
            "<link",
            "<script src",
            "src=\"http",
            "href=\"http",
            "@import",
            "url(",
        ] {
            assert!(
                !html.contains(needle),
                "{name} references an external resource: {needle}"
            );
        }
        assert_eq!(html.matches("<svg").count(), html.matches("</svg>").count());
    }
    assert_eq!(summary.matches("<script>").count(), 1);
    assert!(pages.iter().all(|p| !p.1.contains("<script")));
    // The summary links every bridge page and holds no bridge detail: only the two figures
    // that compare the bridges.
    assert!(summary.contains(r#"href="bridges/S-19.4.html""#));
    assert!(summary.contains(r#"href="bridges/S-31.9.html""#));
    assert_eq!(svgs(&summary).len(), 2, "comparison figures only");
    assert!(!summary.contains("Worst case of each rule"));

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
    // The library path and the CLI path give the same pages.
    let html = spancheck::report::html::render(&data).unwrap();
    assert_eq!(html.summary, summary);
    for ((name, page), (path, rendered)) in pages.iter().zip(&html.bridges) {
        assert_eq!(format!("bridges/{name}"), *path);
        assert_eq!(rendered, page, "{name}");
    }
    for (b, (name, page)) in data.bridges.iter().zip(&pages) {
        assert_eq!(svgs(page).len(), b.figures.len(), "{name}");
        // Nine, and two more when the governing case and the proposed speed are different runs
        // (S-19.4 fails at its proposed speed, the lowest swept one).
        assert!(b.figures.len() >= 9, "{name}: {} figures", b.figures.len());
        assert!(page.contains("Worst case of each rule over the assessed speeds"));
    }
    // The failing bridge: its governing case whole in the headline, its restriction in the
    // summary; the cover from [report].
    // Which bridge fails is the physics' to say (S-31.9 with the model of 2026-12).
    let fi = results
        .bridges
        .iter()
        .position(|b| b.verdict == spancheck::compliance::Verdict::Fail)
        .expect("one bridge of the fixture fails");
    let sfail = &data.bridges[fi];
    let g = sfail
        .governing
        .as_ref()
        .expect("the failing bridge has a governing case");
    for needle in [&g.rule_id, &g.value, &g.limit, &g.clause, &g.speed] {
        assert!(
            sfail.headline.contains(needle.as_str()),
            "{needle} not in {}",
            sfail.headline
        );
    }
    let failing = results
        .bridges
        .iter()
        .filter(|b| b.verdict == spancheck::compliance::Verdict::Fail)
        .count();
    assert!(
        data.key_findings[0].starts_with(&format!("Of 2 bridges, {failing} fail")),
        "{:?}",
        data.key_findings
    );
    assert!(data.key_findings[1].contains(&g.rule_id));
    let rf = &results.bridges[fi];
    let expected = match rf.permissible_speed_kmh {
        Some(p) => format!(
            "{}: restrict the line speed over the bridge to at most {p:.1} km/h (the limit \
             speed {:.1} km/h",
            rf.id,
            rf.limit_speed_kmh.unwrap()
        ),
        None => format!("{}: the lowest assessed speed", rf.id),
    };
    assert!(
        data.recommendations[0].starts_with(&expected),
        "{:?}",
        data.recommendations
    );
    schema3_is_shown_whole(&results, &data, &pages);
    for field in [
        "SC-TEST-0001",
        "P02",
        "for checking",
        "Test Railway Authority",
    ] {
        assert!(
            data.cover.fields.iter().any(|i| i.value == field),
            "{field}"
        );
    }
    assert_eq!(
        data.cover.title,
        "Report fixture: dynamic assessment of two spans"
    );
    // Both spans are the seed paper's (Table 3 section, Table 1 coach): Tables 5–6 shown.
    let seed = data.basis.seed_paper.as_ref().expect("seed spans detected");
    assert_eq!(seed.table5.len(), 2);
    assert!(data
        .basis
        .caveats
        .iter()
        .any(|c| c.topic == "carbody pitch inertia"));
    golden("report.html", &mask(&strip_svg(&summary)));
    golden("bridge-S-19.4.html", &mask(&strip_svg(&pages[0].1)));
    let json = serde_json::to_string_pretty(&data).unwrap() + "\n";
    golden("report-data.json", &mask(&json));
}

/// Issue 26: figure text at least 8 pt at print size, dashed lines as single elements with a
/// dash array (plotters drew about 1,400 dash segments into one figure), limits distinct,
/// speed axes in km/h and m/s with the proposed and permissible speeds marked, and the pages
/// inside their size budget.
#[test]
fn figures_print_at_8_pt_with_real_dashes_and_pages_stay_small() {
    let out = tmp("report-figures");
    let (code, _, err) = assess(&out, "json,html", &[]);
    assert_eq!(code, 1, "{err}");
    let results: spancheck::assess::AssessResults =
        serde_json::from_str(&read(&out.join("results.json"))).unwrap();
    for (name, page) in bridge_pages(&out) {
        let proposed_kmh = results
            .bridges
            .iter()
            .find(|b| format!("{}.html", b.id) == name)
            .unwrap()
            .proposed_speed_kmh;
        assert!(
            page.len() <= BRIDGE_PAGE_BUDGET,
            "{name}: {} bytes",
            page.len()
        );
        let figs = svgs(&page);
        for (i, svg) in figs.iter().enumerate() {
            let pt = spancheck::report::plot::min_font_pt(svg).unwrap();
            assert!(pt >= 8.0, "{name} figure {}: text of {pt:.2} pt", i + 1);
            // No figure is made of hundreds of segments.
            let elements = svg.matches('<').count();
            assert!(
                elements < 400,
                "{name} figure {}: {elements} elements",
                i + 1
            );
            assert!(!svg.contains("<line") || svg.matches("<line").count() < 60);
        }
        // The speed charts: km/h on top, the proposed and the permissible speed marked.
        let speed_charts: Vec<&&str> = figs
            .iter()
            .filter(|s| s.contains("train speed v (m/s)"))
            .collect();
        assert!(speed_charts.len() >= 5, "{name}");
        for svg in &speed_charts {
            assert!(svg.contains("speed (km/h)"), "{name}: no km/h axis");
            assert!(
                svg.contains(&format!(">proposed {proposed_kmh:.0} km/h<")),
                "{name}: proposed speed not marked"
            );
        }
        // Limits: every limit line one element with a dash array, distinct pairs.
        let impact = figs
            .iter()
            .find(|s| s.contains("impact factor I (-)"))
            .unwrap();
        let dashes: Vec<&str> = impact
            .lines()
            .filter(|l| l.starts_with("<path") && l.contains("stroke-dasharray"))
            .collect();
        let mut pairs: Vec<(String, String)> = dashes
            .iter()
            .filter(|l| !l.contains("#646464") && !l.contains("#1B7A3A") && !l.contains("#8C8C8C"))
            .map(|l| {
                let get = |k: &str| {
                    l.split(k)
                        .nth(1)
                        .and_then(|r| r.split('"').nth(1))
                        .unwrap_or("")
                        .to_string()
                };
                (get("stroke="), get("stroke-dasharray="))
            })
            .collect();
        let n = pairs.len();
        pairs.sort();
        pairs.dedup();
        assert!(
            n >= 3,
            "{name}: {n} dashed limit lines in the impact-factor chart"
        );
        assert_eq!(pairs.len(), n - 1, "{name}: limit lines share colour and dash: {pairs:?} (the legend sample repeats the first)");
    }
    // The spectra are of the history with its mean removed: no 0 Hz bin sets their scale.
    let page = read(&out.join("bridges/S-31.9.html"));
    assert!(page.contains("spectrum — S-31.9"));
    assert!(page.contains("with its mean removed"));
    assert!(page.contains("at the governing case") || page.contains("largest resonance peak"));
    assert!(page.contains("at the proposed speed") || page.matches("time history at").count() == 1);
}

#[test]
fn hostile_strings_are_text_in_html_and_pdf_and_outputs_are_reproducible() {
    tool("typst", "--version");
    tool("pdftotext", "-v");
    let a = tmp("report-a");
    let b = tmp("report-b");
    // The inventory under a long path without spaces: the manifest prints it, and it must wrap
    // inside the margins like the SHA-256 column (which overran them).
    let long = tmp("report-inventory-kept-in-a-directory-whose-name-is-long-enough-to-overrun-")
        .join("report.toml");
    std::fs::copy(repo(FIXTURE), &long).unwrap();
    let run = |out: &Path, jobs: &str| {
        spancheck(&[
            "assess",
            long.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--format",
            "json,html,pdf-per-bridge",
            "--jobs",
            jobs,
        ])
    };
    let (code, _, err) = run(&a, "1");
    assert_eq!(code, 1, "{err}");
    let (code, _, err) = run(&b, "2");
    assert_eq!(code, 1, "{err}");
    for f in [
        "results.json",
        "report.html",
        "bridges/S-19.4.html",
        "bridges/S-31.9.html",
        "report-src/report-data.json",
        "report-src/report.typ",
    ] {
        assert_eq!(
            read(&a.join(f)),
            read(&b.join(f)),
            "{f} differs between runs"
        );
    }
    for f in ["report.pdf", "bridges/S-19.4.pdf", "bridges/S-31.9.pdf"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f} differs between runs"
        );
    }

    for f in ["report.html", "bridges/S-19.4.html"] {
        let html = read(&a.join(f));
        assert!(!html.contains("<script>alert"), "raw script tag in {f}");
        assert!(!html.contains("<b>&</b>"), "raw markup in {f}");
    }
    let html = read(&a.join("bridges/S-19.4.html"));
    assert!(html
        .contains("Girder &#60;script&#62;alert(&#34;x&#34;)&#60;/script&#62; &#38; &#39;q&#39;"));
    assert!(read(&a.join("report.html"))
        .contains("Line speed upgrade &#60;b&#62;&#38;&#60;/b&#62; &#39;test&#39;"));

    // The PDF as a reader gets it.
    let pdf = a.join("report.pdf");
    let info = pdfinfo(&pdf);
    assert_a4(&info, "report.pdf");
    let n = pages(&info);
    // Cover, contents, summary, basis (~6), 2 chapters of ~6–8 pages, appendices.
    assert!((14..=40).contains(&n), "{n} pages");
    assert!(
        info.contains("CreationDate:") && info.contains("2025"),
        "{info}"
    );
    let flat = pdf_text(&pdf, None);
    for needle in [
        "S-19.4",
        "S-31.9",
        "FAIL",
        "PASS",
        "Prepared by",
        "A. Engineer (test)",
        "SC-TEST-0001",
        "Executive summary",
        "Design basis",
        "Comparison with the seed paper",
        "Appendix B. Rules not applicable",
        &format!("page 1 of {n}"),
    ] {
        assert!(flat.contains(needle), "PDF text lacks {needle:?}");
    }
    // The hostile names are printed literally (Typst did not interpret them).
    for s in [NASTY, "Line speed upgrade <b>&</b> 'test'"] {
        let literal = s.split_whitespace().collect::<Vec<_>>().join(" ");
        assert!(
            flat.contains(&literal),
            "PDF text lacks the literal {literal:?}"
        );
    }
    // The first page names the failing bridge's governing rule with its value and limit.
    let data: serde_json::Value =
        serde_json::from_str(&read(&a.join("report-src/report-data.json"))).unwrap();
    let fi = data["bridges"]
        .as_array()
        .unwrap()
        .iter()
        .position(|b| b["verdict"].as_str().is_some_and(|v| v.contains("FAIL")))
        .unwrap_or(0);
    let g = &data["bridges"][fi]["governing"];
    let first = pdf_text(&pdf, Some((1, 1)));
    for k in ["rule_id", "value", "limit"] {
        let v = g[k].as_str().unwrap();
        assert!(
            first.contains(v),
            "first page lacks the governing {k} {v:?}: {first}"
        );
    }
    // Chapters are bookmarks; nothing runs past the margins (the SHA-256 column did).
    let marks = bookmarks(&pdf);
    for m in [
        "1. Executive summary",
        "3. Design basis",
        "3.6 Input caveats",
        "Appendix C. Reproducibility manifest",
    ] {
        assert!(
            marks.iter().any(|x| x == m),
            "no bookmark {m:?} in {marks:?}"
        );
    }
    assert!(marks.iter().any(|x| x.starts_with("S-19.4")), "{marks:?}");
    assert!(
        !marks.iter().any(|x| x == "Identification"),
        "table headings bookmarked: {marks:?}"
    );
    assert_no_text_beyond_the_margins(&pdf, 30.0);
    assert_no_heading_alone_at_a_page_foot(&pdf, &marks);
    // One PDF per bridge: its cover and chapter.
    for id in ["S-19.4", "S-31.9"] {
        let p = a.join(format!("bridges/{id}.pdf"));
        let info = pdfinfo(&p);
        assert_a4(&info, id);
        let first = pdf_text(&p, Some((1, 1)));
        assert!(first.contains(&format!("Bridge chapter: {id}")), "{first}");
        let all = pdf_text(&p, None);
        assert!(!all.contains(if id == "S-19.4" {
            "S-31.9 —"
        } else {
            "S-19.4 —"
        }));
    }
}

/// The HTML in a browser: A4 with page numbers when printed, and no text wider than its box
/// at the printed width (a script added to a copy of each page measures every element).
#[test]
fn html_prints_on_a4_with_page_numbers_and_nothing_overflows() {
    let out = tmp("report-browser");
    let (code, _, err) = assess(&out, "json,html", &[]);
    assert_eq!(code, 1, "{err}");
    for page in ["report.html", "bridges/S-19.4.html"] {
        let path = out.join(page);
        let pdf = out.join(format!("{}.pdf", page.replace('/', "-")));
        chromium(
            &path,
            &[
                "--no-pdf-header-footer",
                "--generate-pdf-document-outline",
                &format!("--print-to-pdf={}", pdf.display()),
            ],
        );
        let info = pdfinfo(&pdf);
        assert_a4(&info, page);
        let n = pages(&info);
        let text = pdf_text(&pdf, None);
        assert!(
            text.contains(&format!("page 1 of {n}")),
            "{page}: no page numbers"
        );
        assert!(text.contains(&format!("page {n} of {n}")), "{page}");
        // Printed (9.5 pt, two-column grids), every word stays inside the 15 mm margins, no
        // heading is left alone at a page foot, and the sections below the first screen
        // (laid out lazily on screen) are printed.
        assert_no_text_beyond_the_margins(&pdf, 40.0);
        let marks = bookmarks(&pdf);
        assert!(marks.len() > 5, "{page}: {marks:?}");
        assert_no_heading_alone_at_a_page_foot(&pdf, &marks);
        if page == "report.html" {
            assert!(text.contains("Appendix C. Reproducibility manifest"));
            assert!(text.contains("3.6 Input caveats"));
        }

        // Overflow: at the A4 text width (210 − 2 × 15 mm = 180 mm = 680 px at 96 px/in), no
        // element's content is wider than its box and the page does not scroll sideways.
        let probe = path.with_extension("probe.html");
        let script = r#"<script>window.addEventListener('load', function () {
  var bad = [];
  document.querySelectorAll('body *').forEach(function (e) {
    if (e.closest('svg') || e.tagName === 'SCRIPT') return;
    if (e.scrollWidth > e.clientWidth + 1 && e.clientWidth > 0 && getComputedStyle(e).overflowX === 'visible')
      bad.push(e.tagName + ':' + (e.textContent || '').trim().slice(0, 40));
  });
  if (document.documentElement.scrollWidth > window.innerWidth) bad.push('page scrolls sideways');
  document.body.setAttribute('data-overflow', bad.length ? bad.join(' | ') : 'none');
});</script></body>"#;
        std::fs::write(&probe, read(&path).replace("</body>", script)).unwrap();
        let dom = chromium(&probe, &["--window-size=680,1000", "--dump-dom"]);
        let verdict = dom
            .split("data-overflow=\"")
            .nth(1)
            .and_then(|r| r.split('"').next())
            .unwrap_or("probe did not run");
        assert_eq!(verdict, "none", "{page}: content wider than its box");
    }
}

#[test]
fn report_section_is_validated_with_file_line_and_key() {
    let src = read(&repo(FIXTURE));
    for (from, to, key) in [
        (
            "revision = \"P02\"",
            "revision = \"P02 issued for construction\"",
            "report.revision",
        ),
        (
            "status = \"for checking\"",
            "status = \"  \"",
            "report.status",
        ),
        (
            "client = \"Test Railway Authority\"",
            "client = \"Test\\nRailway\"",
            "report.client",
        ),
    ] {
        let bad = src.replace(from, to);
        assert_ne!(bad, src);
        let e = spancheck::model::inventory::parse(Path::new("inv.toml"), &bad)
            .err()
            .unwrap_or_else(|| panic!("{to} accepted"))
            .to_string();
        assert!(e.starts_with("inv.toml:"), "names the file and line: {e}");
        assert!(
            e.contains(key) && e.contains("expected one line of text"),
            "{e}"
        );
    }
    let bad = src.replace(
        "revision = \"P02\"",
        "revision = \"P02\"\nrevison = \"P03\"",
    );
    let e = spancheck::model::inventory::parse(Path::new("inv.toml"), &bad)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("unknown field `revison`"), "{e}");
    let inv = spancheck::model::inventory::parse(Path::new("inv.toml"), &src).unwrap();
    assert_eq!(inv.report.document_number.as_deref(), Some("SC-TEST-0001"));
    // Optional: an inventory without [report] has a blank one.
    assert_eq!(crate::common::seed_inventory().report, Default::default());
}

#[test]
fn missing_typst_fails_pdf_early_with_install_hint_and_html_still_works() {
    let out = tmp("report-notypst");
    for format in ["html,pdf", "html,pdf-per-bridge"] {
        let (code, _, err) = spancheck_env(
            &[
                "assess",
                FIXTURE,
                "--out",
                out.to_str().unwrap(),
                "--quiet",
                "--format",
                format,
            ],
            &[("SPANCHECK_TYPST", "/nonexistent/typst")],
        );
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("cargo install --locked typst-cli"), "{err}");
        assert!(!out.join("results.json").exists(), "failed before any run");
    }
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
    assert!(out.join("bridges/S-19.4.html").exists());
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
