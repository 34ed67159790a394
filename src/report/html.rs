//! The HTML report: one self-contained file (inline CSS and SVG, no network), rendered by
//! askama from `templates/report.html`. askama escapes every interpolated string; the only
//! unescaped content is the SVG figures, which plotters generates (and escapes text in).

use askama::Template;

use super::ReportData;
use crate::error::{Error, Result};

#[derive(Template)]
#[template(path = "report.html")]
struct Page<'a> {
    d: &'a ReportData,
}

/// Renders the report data as one HTML document.
///
/// # Errors
/// [`Error::Usage`] wrapping a template error (a bug; the template is compiled in).
pub fn render(d: &ReportData) -> Result<String> {
    Page { d }
        .render()
        .map(|s| s + "\n")
        .map_err(|e| Error::Usage(format!("HTML report template: {e}")))
}
