//! Assessment reports: the report data (one structure every renderer reads), the figures, the
//! HTML report (askama, [`html`]) and the PDF report (a Typst document compiled by the `typst`
//! CLI, [`pdf`]).
//!
//! # Structure (issue 26: the report a consultant would hand in)
//!
//! [`ReportData`] is laid out as the document is read:
//!
//! 1. **Cover** ([`Cover`]): title, project, client, document number, revision, status and
//!    date from the inventory's `[report]`, and the prepared / checked / approved block from
//!    `[signoff]` (or the command line).
//! 2. **Executive summary** ([`summary`]): sentences generated from the results — which
//!    bridges fail at their proposed speed, the speed each can take and what governs it, the
//!    recommended speed restrictions — and the inventory table (one row per bridge, by line
//!    and chainage) with the figures that compare the bridges.
//! 3. **Design basis** ([`basis`]): the rule sets applied with their editions, how a verdict
//!    and the permissible speed are decided, the sweep, the model with its assumptions and
//!    limitations, the input tables (bridges, vehicles, trains, track) and the input caveats
//!    found in the data; for spans of the seed paper, the comparison with its Tables 5–6.
//! 4. **One chapter per bridge** ([`chapter`], [`figures`]): the governing case whole (rule,
//!    rule set, document and clause, value, limit, utilisation, speed, track, seed, ties),
//!    the verdict tables grouped by what they check, resonances and the figures.
//! 5. **Appendices** ([`Appendix`]): the runs that did not complete normally, the rules that
//!    apply to no swept speed (listed once for the inventory), the reproducibility manifest.
//!
//! The items the verdict-semantics and response-credibility work will add to the results
//! (rule kinds, governing and informative rule sets, the speed margin, the band over
//! irregularity seeds, the solution check of the governing run) each have their place here
//! already: [`GoverningCase::checks`], [`DesignBasis::decision`], [`VerdictGroup`] (grouped by
//! the quantity checked until rules carry a kind). Until the results carry them, the report
//! says that they are not available; it never fills them with numbers of its own.
//!
//! # Where the numbers come from
//!
//! [`ReportData`] is built from a finished assessment ([`crate::assess::AssessResults`]) plus
//! what the results do not hold: the rule texts (document, clause, confidence) from the rule
//! tables, the section, vehicle and track properties from the inventory, and — for the
//! time-history figures — re-runs of the governing and the proposed-speed case
//! ([`crate::assess::rerun`]), which reproduce the stored runs exactly. Every number is
//! formatted here, at reporting precision, so the HTML, the PDF and the golden tests see the
//! same text; no user string reaches Typst source (the template reads `report-data.json`)
//! and askama escapes every string in the HTML. The bridges are built in parallel (rayon)
//! and collected in inventory order, so the data do not depend on the number of threads.

pub mod basis;
pub mod chapter;
pub mod figures;
pub mod html;
pub mod pdf;
pub mod plot;
pub mod summary;
pub mod upgrade;

use rayon::prelude::*;
use serde::Serialize;

use crate::assess::{AssessResults, Overrides};
use crate::codes::Codes;
use crate::error::Result;
use crate::model::{Inventory, Signoff};

pub use basis::{
    Caveat, CodeRow, DesignBasis, SeedComparison, Table5Row, Table6Row, TrackRow, TrainRow,
};
pub use chapter::{
    governing_text, BandRow, BandTable, BridgeSection, GoverningCase, LineSpeedVerdict,
    ResonanceRow, RunRow, ScreeningRow, SideRow, SolutionRow, VerdictGroup, VerdictRow,
};
pub use summary::SummaryRow;

/// Everything a report shows.
#[derive(Debug, Clone, Serialize)]
pub struct ReportData {
    /// The cover.
    pub cover: Cover,
    /// The sign-off block (on the cover).
    pub signoff: Vec<SignoffRow>,
    /// Key findings for the cover: the count of passing and failing bridges and the
    /// governing cases of the failing bridges (worst first; or, when all pass, of the bridge
    /// with the smallest margin), at most [`summary::MAX_NAMED`].
    pub key_findings: Vec<String>,
    /// Executive summary: sentences generated from the results.
    pub executive_summary: Vec<String>,
    /// Recommended speed restrictions, one sentence per bridge that needs one.
    pub recommendations: Vec<String>,
    /// Bridges assessed.
    pub bridges_total: usize,
    /// Bridges passing at their proposed speed.
    pub bridges_passed: usize,
    /// Bridges failing at their proposed speed.
    pub bridges_failed: usize,
    /// Bridges whose proposed speed the governing rules cannot certify.
    pub bridges_out_of_scope: usize,
    /// Bridges set aside as invalid (`--keep-going`).
    pub invalid_bridges: Vec<String>,
    /// The lines of the inventory, in order of first appearance ("" for bridges without one).
    pub lines: Vec<String>,
    /// One row per bridge, by line and chainage.
    pub summary: Vec<SummaryRow>,
    /// Figures comparing the bridges of the inventory.
    pub comparison: Vec<Figure>,
    /// The design basis.
    pub basis: DesignBasis,
    /// One chapter per bridge, inventory order.
    pub bridges: Vec<BridgeSection>,
    /// The appendices.
    pub appendix: Appendix,
    /// The upgrade delta of the bridges with a current speed ([`upgrade::rows`]).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub upgrade: Vec<upgrade::UpgradeRow>,
}

/// The cover sheet.
#[derive(Debug, Clone, Serialize)]
pub struct Cover {
    /// Report title (`[report] title`, else "Dynamic assessment — " and the inventory name).
    pub title: String,
    /// What the report is, in one line.
    pub subtitle: String,
    /// Project, client, document number, revision, status and date, in that order (an absent
    /// value is blank, to be filled in by hand).
    pub fields: Vec<Item>,
    /// Inventory description, if any.
    pub description: Option<String>,
    /// Date of the assessment (RFC 3339 date part).
    pub date: String,
    /// The program and build that produced the results.
    pub produced_by: String,
}

/// One line of the sign-off block (blank name/date: sign by hand).
#[derive(Debug, Clone, Serialize)]
pub struct SignoffRow {
    /// "Prepared by", "Checked by", "Approved by".
    pub role: String,
    /// Name, or empty.
    pub name: String,
    /// Date, or empty.
    pub date: String,
}

/// A labelled value.
#[derive(Debug, Clone, Serialize, PartialEq, Eq)]
pub struct Item {
    /// Label with unit.
    pub label: String,
    /// Value.
    pub value: String,
}

impl Item {
    pub(crate) fn new(label: impl Into<String>, value: impl Into<String>) -> Item {
        Item {
            label: label.into(),
            value: value.into(),
        }
    }
}

/// A figure: the SVG and the file it is written to for the PDF.
#[derive(Debug, Clone, Serialize)]
pub struct Figure {
    /// Caption.
    pub caption: String,
    /// File name under the report's asset directory.
    pub file: String,
    /// The SVG document (not serialised into the data file; the PDF reads `file`).
    #[serde(skip)]
    pub svg: String,
}

/// The appendices: bulky data, listed once.
#[derive(Debug, Clone, Serialize)]
pub struct Appendix {
    /// Per bridge, the runs that did not complete normally (lost wheel contact, diverged,
    /// failed); bridges without such runs are left out.
    pub runs: Vec<RunsBlock>,
    /// Rules that apply at no swept speed, each once with its reason and the bridges it
    /// concerns.
    pub not_applicable: Vec<NotApplicableRow>,
    /// The reproducibility manifest (version, git revision, command, date).
    pub manifest: Vec<Item>,
    /// Hashed input files (label: path, value: SHA-256).
    pub inputs: Vec<Item>,
}

/// The runs of one bridge that did not complete normally.
#[derive(Debug, Clone, Serialize)]
pub struct RunsBlock {
    /// Bridge id.
    pub id: String,
    /// Anchor of its chapter.
    pub anchor: String,
    /// Its HTML page (relative to `report.html`).
    pub page: String,
    /// The runs listed one by one (those at the speeds the verdict rests on).
    pub rows: Vec<RunRow>,
    /// The runs that lost contact at other speeds, counted only.
    pub beyond: Option<chapter::RunsBeyond>,
}

/// A rule that applies at no swept speed.
#[derive(Debug, Clone, Serialize)]
pub struct NotApplicableRow {
    /// Rule id.
    pub rule_id: String,
    /// Why it does not apply.
    pub reason: String,
    /// The bridges concerned ("all bridges" when every one).
    pub bridges: String,
}

/// Input to [`build`].
pub struct Inputs<'a> {
    /// The assessment.
    pub results: &'a AssessResults,
    /// Its inventory (section properties, site conditions).
    pub inventory: &'a Inventory,
    /// Its rule tables (clauses, descriptions, FTA curves).
    pub codes: &'a Codes,
    /// The overrides it ran with (for the re-runs of the time histories).
    pub overrides: &'a Overrides,
    /// Sign-off (inventory `[signoff]` merged with command-line flags).
    pub signoff: &'a Signoff,
}

/// Significant-digit formatting for reports (4 significant digits); values of a million and
/// more or below 0.001 in scientific notation ("2.133e8", "3.217e-5").
pub(crate) fn sig(x: f64) -> String {
    if !x.is_finite() {
        return "-".into();
    }
    let a = x.abs();
    if a != 0.0 && !(1e-3..1e6).contains(&a) {
        let s = format!("{x:.3e}");
        match s.split_once('e') {
            Some((m, e)) => {
                let m = if m.contains('.') {
                    m.trim_end_matches('0').trim_end_matches('.')
                } else {
                    m
                };
                format!("{m}e{e}")
            }
            None => s,
        }
    } else {
        crate::codes::rule::short(x)
    }
}

/// Fixed decimals; a value that rounds to zero is written without a sign.
pub(crate) fn fixed(x: f64, d: usize) -> String {
    if x.is_finite() {
        let s = format!("{x:.d$}");
        if s.trim_start_matches('-')
            .chars()
            .all(|c| c == '0' || c == '.')
        {
            s.trim_start_matches('-').to_string()
        } else {
            s
        }
    } else {
        "-".into()
    }
}

pub(crate) fn opt(x: Option<f64>, f: impl Fn(f64) -> String) -> String {
    x.map_or_else(|| "-".into(), f)
}

/// A speed in m/s as "61.14 m/s (220.1 km/h)".
pub(crate) fn speed_text(v_m_per_s: f64) -> String {
    format!(
        "{} m/s ({} km/h)",
        fixed(v_m_per_s, 2),
        fixed(v_m_per_s * 3.6, 1)
    )
}

/// The HTML page of a bridge, relative to `report.html`.
#[must_use]
pub fn bridge_page(id: &str) -> String {
    format!("bridges/{id}.html")
}

/// Builds the report data, re-running the governing and the proposed-speed case of every
/// bridge for its time histories (in parallel; the result does not depend on the thread
/// count).
///
/// # Errors
/// A re-run that cannot be set up (inconsistent inputs); a diverged re-run is not an error
/// (its figure says "no data").
pub fn build(inp: &Inputs<'_>) -> Result<ReportData> {
    let r = inp.results;
    let bridges = r
        .bridges
        .par_iter()
        .enumerate()
        .map(|(i, b)| chapter::bridge_section(inp, b, format!("b{}", i + 1)))
        .collect::<Result<Vec<BridgeSection>>>()?;
    let basis = basis::design_basis(inp);
    let (executive_summary, recommendations) = summary::executive_summary(inp, &bridges, &basis);
    let key_findings = summary::key_findings(r, &bridges);
    let (summary_rows, lines) = summary::rows(r, &bridges);
    let comparison = figures::comparison(inp);
    let appendix = appendix(inp, &bridges);
    let cover = cover(inp);
    let row = |role: &str, e: &crate::model::SignoffEntry| SignoffRow {
        role: role.into(),
        name: e.name.clone().unwrap_or_default(),
        date: e.date.clone().unwrap_or_default(),
    };
    Ok(ReportData {
        cover,
        signoff: vec![
            row("Prepared by", &inp.signoff.prepared),
            row("Checked by", &inp.signoff.checked),
            row("Approved by", &inp.signoff.approved),
        ],
        key_findings,
        executive_summary,
        recommendations,
        bridges_total: r.bridges.len(),
        bridges_passed: r.bridges_passed,
        bridges_failed: r.bridges_failed,
        bridges_out_of_scope: r.bridges_out_of_scope,
        invalid_bridges: r.invalid_bridges.clone(),
        lines,
        summary: summary_rows,
        comparison,
        basis,
        upgrade: upgrade::rows(
            r,
            &bridges.iter().map(|b| b.anchor.clone()).collect::<Vec<_>>(),
        ),
        bridges,
        appendix,
    })
}

fn cover(inp: &Inputs<'_>) -> Cover {
    let r = inp.results;
    let meta = &inp.inventory.report;
    let name = r
        .inventory_name
        .clone()
        .unwrap_or_else(|| inp.inventory.path.display().to_string());
    let date = r
        .manifest
        .as_ref()
        .map(|m| m.date.get(..10).unwrap_or(&m.date).to_string())
        .unwrap_or_default();
    let field = |label: &str, v: &Option<String>| Item::new(label, v.clone().unwrap_or_default());
    let n = r.bridges.len();
    Cover {
        title: meta
            .title
            .clone()
            .unwrap_or_else(|| format!("Dynamic assessment — {name}")),
        subtitle: format!(
            "Dynamic assessment of {n} existing bridge{} for higher train speeds: coupled \
             train–track–bridge analysis over a speed sweep, checked against the rule sets listed \
             in the design basis ({name})",
            if n == 1 { "" } else { "s" }
        ),
        fields: vec![
            field("Project", &meta.project),
            field("Client", &meta.client),
            field("Document number", &meta.document_number),
            field("Revision", &meta.revision),
            field("Status", &meta.status),
            Item::new("Date", date.clone()),
        ],
        description: inp.inventory.description.clone(),
        date,
        produced_by: match &r.manifest {
            Some(m) => format!(
                "spancheck {} (git revision {})",
                m.spancheck_version, m.git_revision
            ),
            None => format!("spancheck {}", r.spancheck_version),
        },
    }
}

fn appendix(inp: &Inputs<'_>, bridges: &[BridgeSection]) -> Appendix {
    let r = inp.results;
    let runs = bridges
        .iter()
        .filter(|b| !b.runs.is_empty() || b.runs_beyond.is_some())
        .map(|b| RunsBlock {
            id: b.id.clone(),
            anchor: b.anchor.clone(),
            page: b.page.clone(),
            rows: b.runs.clone(),
            beyond: b.runs_beyond.clone(),
        })
        .collect();
    // Each (rule, reason) once, with the bridges it concerns, in rule-table order.
    let mut na: Vec<(String, String, Vec<String>)> = Vec::new();
    for b in bridges {
        for i in &b.not_applicable {
            match na
                .iter_mut()
                .find(|(id, reason, _)| *id == i.label && *reason == i.value)
            {
                Some(e) => e.2.push(b.id.clone()),
                None => na.push((i.label.clone(), i.value.clone(), vec![b.id.clone()])),
            }
        }
    }
    let order = |id: &str| {
        inp.codes
            .rules()
            .position(|r| r.id == id)
            .unwrap_or(usize::MAX)
    };
    na.sort_by_key(|(id, _, _)| order(id));
    let not_applicable = na
        .into_iter()
        .map(|(rule_id, reason, ids)| NotApplicableRow {
            rule_id,
            reason,
            bridges: if ids.len() == bridges.len() && bridges.len() > 1 {
                "all bridges".into()
            } else {
                ids.join(", ")
            },
        })
        .collect();
    let (manifest, inputs) = match &r.manifest {
        Some(m) => (
            vec![
                Item::new("spancheck version", m.spancheck_version.clone()),
                Item::new("Git revision", m.git_revision.clone()),
                Item::new("Command", m.command.join(" ")),
                Item::new("Date", format!("{} (from {})", m.date, m.date_source)),
            ],
            std::iter::once(&m.inventory)
                .chain(&m.rule_tables)
                .chain(&m.train_library)
                .map(|f| Item::new(f.path.clone(), f.sha256.clone()))
                .collect(),
        ),
        None => (Vec::new(), Vec::new()),
    };
    Appendix {
        runs,
        not_applicable,
        manifest,
        inputs,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_formatted_at_reporting_precision() {
        assert_eq!(sig(0.273_738), "0.2737");
        assert_eq!(sig(56_932.0), "56932");
        assert_eq!(sig(2_242_560.0), "2.243e6");
        assert_eq!(sig(213_333_333.3), "2.133e8");
        assert_eq!(sig(3.217e-5), "3.217e-5");
        assert_eq!(sig(-3_703.5), "-3704");
        assert_eq!(sig(0.0), "0");
        assert_eq!(sig(f64::NAN), "-");
        assert_eq!(fixed(-0.0004, 3), "0.000");
        assert_eq!(speed_text(61.138), "61.14 m/s (220.1 km/h)");
    }
}
