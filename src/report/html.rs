//! The HTML report: `report.html`, the summary of the whole inventory (cover, contents,
//! executive summary, inventory table, comparison figures, design basis, appendices), and
//! one page per bridge, `bridges/<id>.html`, with its chapter. Every page is self-contained:
//! inline CSS and SVG, and on the summary page a small inline script that filters, groups
//! and sorts the inventory table (no network, no external file; without the script the
//! table is shown grouped by line in chainage order). Rendered by askama from
//! `templates/report.html` and `templates/bridge.html` (which share `templates/_style.html`);
//! askama escapes every interpolated string, and the only unescaped content is the SVG
//! figures, which [`super::plot`] generates with its text escaped.
//!
//! Keeping the bridge detail off the summary page is what lets it scale: the summary of a
//! 200-bridge inventory holds 200 table rows and two figures, not 2,000 figures
//! (`docs/reports.md` gives the sizes and timings measured).

use askama::Template;

use super::{BridgeSection, ReportData};
use crate::error::{Error, Result};

#[derive(Template)]
#[template(path = "report.html")]
struct Summary<'a> {
    d: &'a ReportData,
}

#[derive(Template)]
#[template(path = "bridge.html")]
struct BridgePage<'a> {
    d: &'a ReportData,
    b: &'a BridgeSection,
}

/// The pages of the HTML report.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct HtmlReport {
    /// `report.html`.
    pub summary: String,
    /// Per bridge, in inventory order: its path relative to the report directory
    /// (`bridges/<id>.html`) and the page.
    pub bridges: Vec<(String, String)>,
}

fn template_error(e: &askama::Error) -> Error {
    Error::Usage(format!("HTML report template: {e}"))
}

/// Renders the report data as the summary page and one page per bridge.
///
/// # Errors
/// [`Error::Usage`] wrapping a template error (a bug; the templates are compiled in).
pub fn render(d: &ReportData) -> Result<HtmlReport> {
    let summary = Summary { d }
        .render()
        .map(|s| s + "\n")
        .map_err(|e| template_error(&e))?;
    let bridges = d
        .bridges
        .iter()
        .map(|b| {
            BridgePage { d, b }
                .render()
                .map(|s| (b.page.clone(), s + "\n"))
                .map_err(|e| template_error(&e))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(HtmlReport { summary, bridges })
}
