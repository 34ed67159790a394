//! SVG line charts for the reports and the generated docs.
//!
//! plotters (its SVG backend; no fonts needed: text is left to the viewer) draws the frame —
//! axes, ticks, grid, title, legend text — and the solid curves. What plotters does not draw
//! well is written here as SVG elements appended to its output, in the chart's pixel
//! coordinates ([`ChartContext::backend_coord`]):
//!
//! * **Dashed and dotted lines** (limits, reference lines, vertical markers) as one
//!   `<polyline>` each with a `stroke-dasharray`. plotters' `DashedLineSeries` emits one
//!   element per dash: about 1,400 elements in one figure of the seed report, 94 % of a
//!   0.5 MB page (issue 26).
//! * **Labels on the plot**: each limit line is labelled at its right end, each vertical
//!   marker (resonance n, proposed and permissible speed, an event time) at the top of the
//!   plot, and labels that would overprint each other are moved apart.
//! * **Rug marks**: a `×` along the bottom edge of the plot at every x where a series has no
//!   value because its run lost wheel contact (or failed): such runs are drawn as such, never
//!   as points on a curve.
//!
//! A curve's non-finite y breaks the line there (a gap, not a straight line over it).
//!
//! **Print size.** Every chart is [`SIZE`] px and the reports print it at the full text width
//! ([`PRINT_WIDTH_PT`], the A4 text width of `templates/report.typ`; the HTML's printed text
//! column is wider), so 1 px prints as at least 0.685 pt. Every text is at least
//! [`MIN_FONT_PX`] px, i.e. at least 8 pt in print ([`min_font_pt`] checks a finished SVG;
//! `tests/it/report.rs` checks every figure of a report with it).
//!
//! Output is a pure function of the input (integer pixel coordinates, fixed formatting), so
//! the reports are byte-reproducible.

use std::fmt::Write as _;

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Okabe–Ito colour-blind-safe palette: data curves take these in order.
const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(230, 159, 0),
    RGBColor(0, 0, 0),
];
/// Limit lines: each takes the next colour *and* the next dash pattern, so that two limits
/// never share both (eight distinct pairs; colours from dark reds, browns and purples, apart
/// from the data palette).
const LIMIT_COLOURS: [&str; 8] = [
    "#AA1414", "#7A3C00", "#5A006E", "#E16E5A", "#005A5A", "#8C8C00", "#3C3CA0", "#C80078",
];
/// Dash patterns of the limit lines (px on, px off, …), in the order the colours are taken.
const LIMIT_DASHES: [&str; 8] = [
    "9 4",
    "3 3",
    "14 4 3 4",
    "6 2",
    "2 5",
    "10 3 2 3 2 3",
    "18 5",
    "5 2 1 2",
];
/// Reference lines (not checked): grey, finely dotted.
const REFERENCE: &str = "#8C8C8C";
/// Resonance markers: grey, dotted.
const RESONANCE: &str = "#646464";
/// Proposed-speed marker: black, solid.
const PROPOSED: &str = "#1D1D1F";
/// Permissible-speed marker: green, dash-dot.
const PERMISSIBLE: &str = "#1B7A3A";
/// Event markers (e.g. the time a wheel lost contact): red, dashed.
const EVENT: &str = "#B3261E";

/// Size of every chart, px: plot on the left, legend column on the right.
pub const SIZE: (u32, u32) = (720, 400);
/// Width of the legend column, px.
const LEGEND_W: u32 = 178;
/// Smallest font of any text in a chart, px (as written in the SVG).
pub const MIN_FONT_PX: f64 = 12.0;
/// The width a chart is printed at in the PDF report, pt: the text width of A4 with the
/// 1.8 cm side margins of `templates/report.typ` (595.28 − 2 × 51.02).
pub const PRINT_WIDTH_PT: f64 = 493.2;

/// plotters writes `font-size` as the requested size, rounded to a whole number, divided by
/// 1.24 (plotters-svg 0.3, `draw_text`); this gives the size to request for at least `px` in
/// the SVG.
fn font(px: f64) -> f64 {
    (px * 1.24).ceil()
}

/// How a curve is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// Solid line with small dots at the points (at most 40 points).
    LineDots,
    /// Solid line only (time histories, spectra, dense sweeps).
    Line,
    /// Dots only, no line (one value per bridge).
    Points,
    /// A limit: dashed, each limit with its own colour and dash, labelled at its right end.
    Limit,
    /// A reference line that is not checked (e.g. a zone not declared): thin, grey, dotted;
    /// only the first of them gets a legend entry.
    Reference,
}

/// One curve.
#[derive(Debug, Clone)]
pub struct Curve {
    /// Legend text (limits: the label written on the plot).
    pub label: String,
    /// Points (x, y); a non-finite x skips the point, a non-finite y breaks the line.
    pub points: Vec<(f64, f64)>,
    /// Drawing style.
    pub style: Style,
}

/// What a vertical marker stands for (its colour, dash and weight).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MarkerKind {
    /// A predicted or observed resonance, or a frequency of interest: grey, dotted.
    #[default]
    Resonance,
    /// The proposed speed: black, solid.
    Proposed,
    /// The permissible speed: green, dash-dot.
    Permissible,
    /// An event (e.g. loss of wheel contact in a time history): red, dashed.
    Event,
}

/// A vertical marker line with a short label at the top of the plot.
#[derive(Debug, Clone)]
pub struct Marker {
    /// x position.
    pub x: f64,
    /// Label (e.g. "n=2").
    pub label: String,
    /// What it marks.
    pub kind: MarkerKind,
}

/// A row of marks along the bottom edge of the plot where a series has no value (its run lost
/// wheel contact or failed): a `×` at a single x, a bar with a `×` at each end over a range
/// of consecutive x without a value.
#[derive(Debug, Clone)]
pub struct Rug {
    /// Index of the curve whose colour the marks take (a data curve), or `None` for black.
    pub curve: Option<usize>,
    /// The ranges (first x, last x); equal ends for a single x.
    pub spans: Vec<(f64, f64)>,
}

impl Rug {
    /// The ranges of consecutive x of `xs` (sorted, as sampled along the curve) that lack a
    /// value, given the x that have one: x of `missing` not separated by any x of `present`.
    #[must_use]
    pub fn from_missing(missing: &[f64], present: &[f64]) -> Vec<(f64, f64)> {
        let mut spans: Vec<(f64, f64)> = Vec::new();
        for &x in missing {
            match spans.last_mut() {
                Some(s) if !present.iter().any(|p| *p > s.1 && *p < x) => s.1 = x,
                _ => spans.push((x, x)),
            }
        }
        spans
    }
}

/// A chart.
#[derive(Debug, Clone, Default)]
pub struct Chart {
    /// Title above the plot.
    pub title: String,
    /// x-axis label, with unit.
    pub x_label: String,
    /// y-axis label, with unit.
    pub y_label: String,
    /// Curves, drawn in order; data curves take the palette in order, limits are dashed.
    pub curves: Vec<Curve>,
    /// Vertical markers.
    pub markers: Vec<Marker>,
    /// Rows of rug marks (x without a value), one row per series.
    pub rugs: Vec<Rug>,
    /// Legend text of the rug marks (e.g. "× run lost wheel contact: no value").
    pub rug_label: String,
    /// Logarithmic x axis (1/3-octave spectra).
    pub log_x: bool,
    /// Start the y axis at zero (magnitudes) rather than at the data minimum (levels, dB).
    pub y_from_zero: bool,
    /// The x axis is a speed in m/s: a second axis on top gives it in km/h.
    pub x_kmh: bool,
    /// Legend text of the grey dotted markers (default: "resonance n (v = f1·Lc/n)").
    pub grey_label: String,
}

/// SVG elements added to plotters' output: lines (paths), then texts with a halo and plain
/// texts, each kind in one `<g>` that carries the attributes they share.
#[derive(Default)]
struct Extra {
    lines: String,
    halo: String,
    plain: String,
}

/// Appends `v` to a path's data, with a separating space unless the sign separates it.
fn push_num(d: &mut String, v: i32) {
    if v >= 0 && !d.is_empty() && !d.ends_with(['M', 'l', 'm']) {
        d.push(' ');
    }
    let _ = write!(d, "{v}");
}

impl Extra {
    /// A line through `pts` as one `<path>` with relative steps (`l dx dy …`: about half the
    /// size of a `<polyline>`'s absolute points).
    fn polyline(&mut self, pts: &[(i32, i32)], colour: &str, width: f64, dash: Option<&str>) {
        if pts.len() < 2 {
            return;
        }
        let mut d = String::from("M");
        push_num(&mut d, pts[0].0);
        push_num(&mut d, pts[0].1);
        d.push('l');
        for w in pts.windows(2) {
            push_num(&mut d, w[1].0 - w[0].0);
            push_num(&mut d, w[1].1 - w[0].1);
        }
        let _ = write!(
            self.lines,
            r#"<path fill="none" stroke="{colour}" stroke-width="{width}""#
        );
        if let Some(dash) = dash {
            let _ = write!(self.lines, r#" stroke-dasharray="{dash}""#);
        }
        let _ = writeln!(self.lines, r#" d="{d}"/>"#);
    }

    /// Text with a white halo (legible over grid and curves); `anchor` is start/middle/end.
    fn text(&mut self, x: i32, y: i32, s: &str, colour: &str, anchor: &str) {
        let _ = write!(
            self.halo,
            r#"<text x="{x}" y="{y}" fill="{colour}" text-anchor="{anchor}">"#
        );
        escape_into(&mut self.halo, s);
        self.halo.push_str("</text>\n");
    }

    /// Plain text (legend entries), anchored at its start.
    fn plain_text(&mut self, x: i32, y: i32, s: &str) {
        let _ = write!(self.plain, r#"<text x="{x}" y="{y}">"#);
        escape_into(&mut self.plain, s);
        self.plain.push_str("</text>\n");
    }

    fn finish(self) -> String {
        let mut out = self.lines;
        if !self.halo.is_empty() {
            let _ = write!(
                out,
                "<g font-family=\"sans-serif\" font-size=\"{MIN_FONT_PX}\" stroke=\"#FFFFFF\" \
                 stroke-width=\"3\" paint-order=\"stroke\">\n{}</g>\n",
                self.halo
            );
        }
        if !self.plain.is_empty() {
            let _ = write!(
                out,
                "<g font-family=\"sans-serif\" font-size=\"{MIN_FONT_PX}\" fill=\"#1D1D1F\">\n{}</g>\n",
                self.plain
            );
        }
        out
    }
}

fn escape_into(buf: &mut String, s: &str) {
    for c in s.chars() {
        match c {
            '<' => buf.push_str("&lt;"),
            '>' => buf.push_str("&gt;"),
            '&' => buf.push_str("&amp;"),
            '"' => buf.push_str("&quot;"),
            '\'' => buf.push_str("&apos;"),
            c => buf.push(c),
        }
    }
}

/// Estimated width of a label in px at [`MIN_FONT_PX`] (0.6 em a character: generous for the
/// proportional fonts viewers use, so that labels moved apart by it do not touch).
fn text_w(s: &str) -> i32 {
    let n = i32::try_from(s.chars().count()).unwrap_or(i32::MAX / 8);
    n * 72 / 10
}

const LINE_H: i32 = 14;

/// The colour and dash of the `i`-th limit line.
fn limit_style(i: usize) -> (&'static str, &'static str) {
    (
        LIMIT_COLOURS[i % LIMIT_COLOURS.len()],
        LIMIT_DASHES[i % LIMIT_DASHES.len()],
    )
}

fn marker_style(k: MarkerKind) -> (&'static str, f64, Option<&'static str>) {
    match k {
        MarkerKind::Resonance => (RESONANCE, 1.0, Some("2 3")),
        MarkerKind::Proposed => (PROPOSED, 1.5, None),
        MarkerKind::Permissible => (PERMISSIBLE, 1.5, Some("8 3 2 3")),
        MarkerKind::Event => (EVENT, 1.5, Some("5 3")),
    }
}

fn hex(c: RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

/// Splits points into runs of finite points (a non-finite y ends a run); non-finite x and, on
/// a log axis, x ≤ 0 are dropped.
fn segments(points: &[(f64, f64)], log_x: bool) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for &(x, y) in points {
        if !x.is_finite() || (log_x && x <= 0.0) {
            continue;
        }
        if y.is_finite() {
            if let Some(last) = out.last_mut() {
                last.push((x, y));
            }
        } else if out.last().is_some_and(|l| !l.is_empty()) {
            out.push(Vec::new());
        }
    }
    out.retain(|s| !s.is_empty());
    out
}

/// Removes points that lie on the straight line between their neighbours in pixel space
/// (after rounding): a horizontal limit over a hundred swept speeds becomes two points.
fn simplify(pts: Vec<(i32, i32)>) -> Vec<(i32, i32)> {
    let mut out: Vec<(i32, i32)> = Vec::with_capacity(pts.len());
    for p in pts {
        if out.last() == Some(&p) {
            continue;
        }
        if out.len() >= 2 {
            let a = out[out.len() - 2];
            let b = out[out.len() - 1];
            let cross = i64::from(b.0 - a.0) * i64::from(p.1 - a.1)
                - i64::from(b.1 - a.1) * i64::from(p.0 - a.0);
            let forward = (b.0 - a.0) * (p.0 - b.0) >= 0 && (b.1 - a.1) * (p.1 - b.1) >= 0;
            if cross == 0 && forward {
                out.pop();
            }
        }
        out.push(p);
    }
    out
}

/// Reduces a dense series (a time history) to at most about `2·buckets` points: the minimum
/// and the maximum of every one of `buckets` equal slices of x, in x order. Drawn at the
/// chart's width this is the same picture as every sample (each pixel column spans its
/// samples' range), at a fraction of the size.
#[must_use]
pub fn decimate(points: &[(f64, f64)], buckets: usize) -> Vec<(f64, f64)> {
    if points.len() <= 2 * buckets || buckets == 0 {
        return points.to_vec();
    }
    let per = points.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets + 2);
    for chunk in points.chunks(per) {
        let (mut lo, mut hi) = (0, 0);
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[lo].1 {
                lo = i;
            }
            if p.1 > chunk[hi].1 {
                hi = i;
            }
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push(chunk[a]);
        if b != a {
            out.push(chunk[b]);
        }
    }
    out
}

impl Chart {
    /// Renders the chart as a standalone SVG document. A chart without finite points renders
    /// as a frame with "no data".
    #[must_use]
    pub fn to_svg(&self) -> String {
        let mut buf = String::new();
        let mut extra = Extra::default();
        {
            let root = SVGBackend::with_string(&mut buf, SIZE).into_drawing_area();
            // Drawing into a string cannot fail except on a plotters bug; an unreadable chart
            // is then visible in the report rather than a crash of the assessment.
            let _ = root.fill(&WHITE);
            let (plot, legend) = root.split_horizontally(SIZE.0 - LEGEND_W);
            let _ = self.draw(&plot, &mut extra);
            self.legend(&legend, &mut extra);
            let _ = root.present();
        }
        let mut buf = compact(&buf);
        let extra = extra.finish();
        match buf.rfind("</svg>") {
            Some(end) => buf.insert_str(end, &extra),
            None => buf.push_str(&extra),
        }
        buf
    }

    fn ranges(&self) -> Option<((f64, f64), (f64, f64))> {
        let pts = self
            .curves
            .iter()
            .flat_map(|c| c.points.iter())
            .filter(|(x, y)| x.is_finite() && y.is_finite() && (!self.log_x || *x > 0.0));
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        let mut any = false;
        for &(x, y) in pts {
            any = true;
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        // The rugs and markers stand on the x axis: keep them inside it.
        for x in self
            .rugs
            .iter()
            .flat_map(|r| r.spans.iter().flat_map(|s| [s.0, s.1]))
            .chain(
                self.markers
                    .iter()
                    .filter(|m| m.kind != MarkerKind::Resonance)
                    .map(|m| m.x),
            )
        {
            if any && x.is_finite() && (!self.log_x || x > 0.0) {
                x0 = x0.min(x);
                x1 = x1.max(x);
            }
        }
        if !any {
            return None;
        }
        if self.y_from_zero {
            y0 = y0.min(0.0);
            y1 = y1.max(0.0);
        }
        if x1 <= x0 {
            x1 = x0 + 1.0;
        }
        if self.curves.iter().any(|c| c.style == Style::Points) {
            let pad = 0.04 * (x1 - x0);
            x0 -= pad;
            x1 += pad;
        }
        // Headroom above the data for the marker labels, below it for the rug marks.
        let span = if y1 > y0 { y1 - y0 } else { 1.0 };
        let rows = self
            .marker_rows()
            .iter()
            .copied()
            .max()
            .map_or(0, |r| r + 1);
        let top = 0.06 + 0.07 * f64::from(u8::try_from(rows.min(4)).unwrap_or(4));
        let bottom = if self.rugs.iter().any(|r| !r.spans.is_empty()) {
            0.05 + 0.035 * f64::from(u8::try_from(self.rugs.len().min(8)).unwrap_or(8))
        } else {
            0.06
        };
        let y0p = if self.y_from_zero && y0 >= 0.0 && bottom <= 0.06 {
            0.0
        } else {
            y0 - bottom * span
        };
        Some(((x0, x1), (y0p, y1 + top * span)))
    }

    /// The smallest finite y of the curves.
    fn data_min_y(&self) -> f64 {
        self.curves
            .iter()
            .flat_map(|c| c.points.iter().map(|p| p.1))
            .filter(|y| y.is_finite())
            .fold(f64::INFINITY, f64::min)
    }

    /// The label row (0 = top) of every marker, in marker order: a label goes to the first
    /// row where it does not run into the label before it (markers sorted by x).
    fn marker_rows(&self) -> Vec<usize> {
        // Without the pixel mapping, place by the x fraction of a nominal plot width.
        let Some((x0, x1)) = self.x_extent() else {
            return vec![0; self.markers.len()];
        };
        let w = f64::from(SIZE.0 - LEGEND_W - 90);
        let px = |x: f64| {
            let f = if self.log_x {
                (x.ln() - x0.ln()) / (x1.ln() - x0.ln())
            } else {
                (x - x0) / (x1 - x0)
            };
            (f * w).round() as i32
        };
        place_rows(
            &self
                .markers
                .iter()
                .map(|m| (px(m.x), text_w(&m.label)))
                .collect::<Vec<_>>(),
        )
    }

    fn x_extent(&self) -> Option<(f64, f64)> {
        let xs = self
            .curves
            .iter()
            .flat_map(|c| c.points.iter().map(|p| p.0))
            .filter(|x| x.is_finite() && (!self.log_x || *x > 0.0));
        let (mut lo, mut hi, mut any) = (f64::MAX, f64::MIN, false);
        for x in xs {
            any = true;
            lo = lo.min(x);
            hi = hi.max(x);
        }
        (any && hi > lo).then_some((lo, hi))
    }

    /// The legend column: one entry per data curve, one for all reference lines, one per
    /// marker kind shown, one for the rug marks; limits are labelled on the plot itself.
    fn legend(&self, area: &DrawingArea<SVGBackend<'_>, Shift>, extra: &mut Extra) {
        let (ox, oy) = (area.get_base_pixel().0 + 4, area.get_base_pixel().1 + 44);
        let mut y = oy;
        let bottom = i32::try_from(SIZE.1).unwrap_or(i32::MAX) - 10;
        // (label, colour, width, dash, sample: 0 line, 1 rug cross, 2 dot)
        let mut entries: Vec<(String, String, f64, Option<&str>, u8)> = Vec::new();
        let mut seen_reference = false;
        for (c, colour) in self.curves.iter().zip(self.colours()) {
            if c.points
                .iter()
                .all(|(x, v)| !x.is_finite() || !v.is_finite())
            {
                continue;
            }
            match c.style {
                Style::Line | Style::LineDots => {
                    entries.push((c.label.clone(), colour, 2.0, None, 0));
                }
                Style::Points => entries.push((c.label.clone(), colour, 2.0, None, 2)),
                Style::Reference if !seen_reference => {
                    seen_reference = true;
                    entries.push((
                        "grey dotted: not applicable (reference only)".into(),
                        REFERENCE.into(),
                        1.0,
                        Some("2 3"),
                        0,
                    ));
                }
                Style::Reference | Style::Limit => {}
            }
        }
        if self.curves.iter().any(|c| c.style == Style::Limit) {
            entries.push((
                "dashed: limits (labelled on the plot)".into(),
                LIMIT_COLOURS[0].into(),
                2.0,
                Some(LIMIT_DASHES[0]),
                0,
            ));
        }
        for kind in [
            MarkerKind::Proposed,
            MarkerKind::Permissible,
            MarkerKind::Resonance,
            MarkerKind::Event,
        ] {
            if let Some(m) = self.markers.iter().find(|m| m.kind == kind) {
                let (c, w, d) = marker_style(kind);
                let text = match kind {
                    MarkerKind::Proposed => "proposed speed".to_string(),
                    MarkerKind::Permissible => "permissible speed".to_string(),
                    MarkerKind::Resonance if !self.grey_label.is_empty() => self.grey_label.clone(),
                    MarkerKind::Resonance => "resonance n (v = f1·Lc/n)".to_string(),
                    MarkerKind::Event => m.label.clone(),
                };
                entries.push((text, c.into(), w, d, 0));
            }
        }
        if self.rugs.iter().any(|r| !r.spans.is_empty()) {
            entries.push((self.rug_label.clone(), "#000000".into(), 1.5, None, 1));
        }
        for (label, colour, width, dash, sample) in entries {
            match sample {
                1 => extra.lines.push_str(&cross_path(&[(ox + 13, y)], &colour)),
                2 => {
                    let _ = writeln!(
                        extra.lines,
                        r#"<circle cx="{}" cy="{y}" r="4" fill="{colour}"/>"#,
                        ox + 13
                    );
                }
                _ => extra.polyline(&[(ox, y), (ox + 26, y)], &colour, width, dash),
            }
            let lines = wrap(&label, 21);
            for (k, l) in lines.iter().enumerate() {
                let ty = y + 4 + i32::try_from(k).unwrap_or(0) * LINE_H;
                extra.plain_text(ox + 32, ty, l);
            }
            y += 8 + LINE_H * i32::try_from(lines.len()).unwrap_or(1);
            if y > bottom {
                break;
            }
        }
    }

    /// The colour of every curve, in order (limits: their own series).
    fn colours(&self) -> Vec<String> {
        let (mut d, mut l) = (0, 0);
        self.curves
            .iter()
            .map(|c| match c.style {
                Style::Line | Style::LineDots | Style::Points => {
                    d += 1;
                    hex(PALETTE[(d - 1) % PALETTE.len()])
                }
                Style::Limit => {
                    l += 1;
                    limit_style(l - 1).0.to_string()
                }
                Style::Reference => REFERENCE.to_string(),
            })
            .collect()
    }

    fn draw(
        &self,
        root: &DrawingArea<SVGBackend<'_>, Shift>,
        extra: &mut Extra,
    ) -> Result<(), Box<dyn std::error::Error>> {
        let Some(((x0, x1), (y0, y1))) = self.ranges() else {
            root.draw(&Text::new(
                format!("{}: no data", self.title),
                (20, 24),
                ("sans-serif", font(14.0)).into_font(),
            ))?;
            return Ok(());
        };
        let mut b = ChartBuilder::on(root);
        b.caption(&self.title, ("sans-serif", font(14.0)))
            .margin(8)
            .margin_right(14)
            .x_label_area_size(44)
            .y_label_area_size(66);
        if self.x_kmh && !self.log_x {
            b.top_x_label_area_size(40);
        }
        if self.log_x {
            let mut chart = b.build_cartesian_2d((x0..x1).log_scale(), y0..y1)?;
            self.finish(&mut chart, extra)
        } else if self.x_kmh {
            let mut chart = b
                .build_cartesian_2d(x0..x1, y0..y1)?
                .set_secondary_coord(x0 * 3.6..x1 * 3.6, y0..y1);
            chart
                .configure_secondary_axes()
                .x_desc("speed (km/h)")
                .label_style(("sans-serif", font(MIN_FONT_PX)))
                .axis_desc_style(("sans-serif", font(13.0)))
                .x_labels(8)
                .x_label_formatter(&|x| tick(*x))
                .draw()?;
            self.finish(&mut chart, extra)
        } else {
            let mut chart = b.build_cartesian_2d(x0..x1, y0..y1)?;
            self.finish(&mut chart, extra)
        }
    }

    #[allow(clippy::too_many_lines)]
    fn finish<'a, X>(
        &self,
        chart: &mut ChartContext<
            'a,
            SVGBackend<'a>,
            Cartesian2d<X, plotters::coord::types::RangedCoordf64>,
        >,
        extra: &mut Extra,
    ) -> Result<(), Box<dyn std::error::Error>>
    where
        X: Ranged<ValueType = f64> + ValueFormatter<f64>,
        X: AsRangedCoord<CoordDescType = X, Value = f64>,
    {
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .light_line_style(RGBColor(244, 244, 244))
            .bold_line_style(RGBColor(222, 222, 222))
            .label_style(("sans-serif", font(MIN_FONT_PX)))
            .axis_desc_style(("sans-serif", font(13.0)))
            .x_labels(8)
            .y_labels(7)
            .max_light_lines(0)
            // Below a zero the data never reach (room for the rug marks) no value is labelled.
            .y_label_formatter(&|y| {
                if *y < 0.0 && self.y_from_zero && self.data_min_y() >= 0.0 {
                    String::new()
                } else {
                    tick(*y)
                }
            })
            .x_label_formatter(&|x| tick(*x))
            .draw()?;
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        let (top, bottom, right) = (yr.start, yr.end, xr.end);
        let ylo = chart.y_range().start;
        let yhi = chart.y_range().end;
        let (xlo, xhi) = {
            let r = chart.x_range();
            (r.start, r.end)
        };
        let map = PxMap {
            x: (xlo, xhi),
            y: (ylo, yhi),
            xp: (xr.start, xr.end),
            yp: (yr.start, yr.end),
            log_x: self.log_x,
        };
        let px = |p: &(f64, f64)| map.at(*p);

        // Vertical markers with their labels in rows at the top of the plot; every label's
        // box is kept so that the limit labels below can avoid it.
        let (left, _) = (xr.start, xr.end);
        let mut boxes: Vec<(i32, i32, i32, i32)> = Vec::new();
        let rows = self.marker_rows();
        for (m, row) in self.markers.iter().zip(&rows) {
            if !m.x.is_finite() || (self.log_x && m.x <= 0.0) {
                continue;
            }
            let (c, w, d) = marker_style(m.kind);
            let a = px(&(m.x, ylo));
            let b = px(&(m.x, yhi));
            extra.polyline(&[a, b], c, w, d);
            let ty = top + LINE_H + i32::try_from(*row).unwrap_or(0) * LINE_H;
            let tw = text_w(&m.label);
            let (anchor, x0) = if a.0 + tw / 2 > right - 2 {
                ("end", a.0 - 2 - tw)
            } else if a.0 - tw / 2 < left + 2 {
                ("start", a.0 + 2)
            } else {
                ("middle", a.0 - tw / 2)
            };
            let tx = match anchor {
                "end" => a.0 - 2,
                "start" => a.0 + 2,
                _ => a.0,
            };
            extra.text(tx, ty, &m.label, c, anchor);
            boxes.push((x0, ty - 11, x0 + tw, ty + 3));
        }

        // Curves.
        let colours = self.colours();
        let mut limit_i = 0;
        let mut labels: Vec<(i32, i32, String, String)> = Vec::new();
        for (c, colour) in self.curves.iter().zip(&colours) {
            let segs = segments(&c.points, self.log_x);
            if segs.is_empty() {
                continue;
            }
            match c.style {
                Style::Limit => {
                    let (_, dash) = limit_style(limit_i);
                    limit_i += 1;
                    for s in &segs {
                        let pts = simplify(s.iter().map(&px).collect());
                        extra.polyline(&pts, colour, 2.0, Some(dash));
                    }
                    if let Some(end) = segs.last().and_then(|s| s.last()) {
                        let (x, y) = px(end);
                        labels.push((x, y, c.label.clone(), colour.clone()));
                    }
                }
                Style::Reference => {
                    for s in &segs {
                        let pts = simplify(s.iter().map(&px).collect());
                        extra.polyline(&pts, colour, 1.0, Some("2 3"));
                    }
                }
                Style::Points => {
                    let rgb = parse_hex(colour);
                    chart.draw_series(
                        segs.iter()
                            .flatten()
                            .map(|&p| Circle::new(p, 4, rgb.filled())),
                    )?;
                }
                Style::Line | Style::LineDots => {
                    let rgb = parse_hex(colour);
                    // Drawn here rather than by plotters: points that fall on the same pixel or
                    // on a straight line in pixels are dropped (a third of the size).
                    for s in &segs {
                        let pts = simplify(s.iter().map(&px).collect());
                        extra.polyline(&pts, colour, 2.0, None);
                    }
                    // Dots mark the swept speeds; on a dense sweep they would only thicken the
                    // line and hide the curves beneath.
                    let n: usize = segs.iter().map(Vec::len).sum();
                    if c.style == Style::LineDots && n <= 40 {
                        chart.draw_series(
                            segs.iter()
                                .flatten()
                                .map(|&p| Circle::new(p, 3, rgb.filled())),
                        )?;
                    }
                }
            }
        }

        // Limit labels at the right end of their lines: above the line if that is free, else
        // below it, else further away, never over another label.
        labels.sort_by_key(|l| (l.1, l.0));
        for (x, y, text, colour) in &labels {
            let x = (*x).min(right - 2);
            let w = text_w(text);
            let free = |ty: i32| {
                let b = (x - w, ty - 11, x, ty + 3);
                ty - 11 >= top
                    && ty + 3 <= bottom
                    && !boxes
                        .iter()
                        .any(|o| b.0 < o.2 && o.0 < b.2 && b.1 < o.3 && o.1 < b.3)
            };
            let ty = [y - 4, y + 14, y - 18, y + 28, y - 32, y + 42]
                .into_iter()
                .find(|t| free(*t))
                .unwrap_or((y - 4).clamp(top + LINE_H, bottom - 4));
            extra.text(x, ty, text, colour, "end");
            boxes.push((x - w, ty - 11, x, ty + 3));
        }

        // Rug marks: one row per series along the bottom edge.
        for (k, rug) in self.rugs.iter().enumerate() {
            let colour = rug
                .curve
                .and_then(|i| colours.get(i).cloned())
                .unwrap_or_else(|| "#000000".into());
            let row_y = bottom - 6 - i32::try_from(k).unwrap_or(0) * 9;
            let x_of = |x: f64| px(&(x, ylo)).0;
            let spans: Vec<(i32, i32)> = rug
                .spans
                .iter()
                .filter(|s| s.0.is_finite() && s.1.is_finite() && (!self.log_x || s.0 > 0.0))
                .map(|s| (x_of(s.0), x_of(s.1)))
                .collect();
            let ends: Vec<(i32, i32)> = spans
                .iter()
                .flat_map(|&(a, b)| {
                    if b - a >= 4 {
                        vec![(a, row_y), (b, row_y)]
                    } else {
                        vec![((a + b) / 2, row_y)]
                    }
                })
                .collect();
            if !ends.is_empty() {
                extra.lines.push_str(&cross_path(&ends, &colour));
            }
            for &(a, b) in spans.iter().filter(|(a, b)| b - a >= 4) {
                extra.polyline(&[(a, row_y), (b, row_y)], &colour, 1.5, None);
            }
        }
        Ok(())
    }
}

/// Shortens plotters' SVG without changing what it draws: `opacity="1"` and
/// `fill="#000000"` are SVG's defaults and `font-family="sans-serif"` moves to one `<g>`
/// around the whole content; font sizes (plotters writes e.g. `12.096774193548388`) are
/// rounded up to 0.01 px.
fn compact(svg: &str) -> String {
    let mut s = svg
        .replace(r#" opacity="1""#, "")
        .replace(r##" fill="#000000""##, "")
        .replace(r#" font-family="sans-serif""#, "");
    let mut out = String::with_capacity(s.len());
    let key = "font-size=\"";
    while let Some(i) = s.find(key) {
        out.push_str(&s[..i + key.len()]);
        s = s.split_off(i + key.len());
        let end = s.find('"').unwrap_or(0);
        match s[..end].parse::<f64>() {
            Ok(v) => {
                let _ = write!(out, "{}", (v * 100.0).ceil() / 100.0);
            }
            Err(_) => out.push_str(&s[..end]),
        }
        s = s.split_off(end);
    }
    out.push_str(&s);
    if let (Some(open), Some(close)) = (out.find("<svg"), out.rfind("</svg>")) {
        if let Some(gt) = out[open..].find('>') {
            out.insert_str(close, "</g>\n");
            out.insert_str(open + gt + 1, "\n<g font-family=\"sans-serif\">");
        }
    }
    out
}

/// Data to pixel coordinates of the plot area (as plotters maps them, to within a pixel).
struct PxMap {
    x: (f64, f64),
    y: (f64, f64),
    xp: (i32, i32),
    yp: (i32, i32),
    log_x: bool,
}

impl PxMap {
    fn at(&self, (x, y): (f64, f64)) -> (i32, i32) {
        let fx = if self.log_x {
            (x.ln() - self.x.0.ln()) / (self.x.1.ln() - self.x.0.ln())
        } else {
            (x - self.x.0) / (self.x.1 - self.x.0)
        };
        let fy = (y - self.y.0) / (self.y.1 - self.y.0);
        let lerp = |a: i32, b: i32, f: f64| {
            let v = f64::from(a) + f * f64::from(b - a);
            // Clamped to a little outside the plot: an out-of-range point stays drawable.
            v.clamp(-1e4, 1e4).round() as i32
        };
        (
            lerp(self.xp.0, self.xp.1, fx),
            lerp(self.yp.1, self.yp.0, fy),
        )
    }
}

/// One `<path>` of `×` marks centred on `pts`.
fn cross_path(pts: &[(i32, i32)], colour: &str) -> String {
    let mut d = String::new();
    for (x, y) in pts {
        let _ = write!(d, "M{} {}l6 6m0-6l-6 6", x - 3, y - 3);
    }
    format!(r#"<path fill="none" stroke="{colour}" stroke-width="1.5" d="{d}"/>"#) + "\n"
}

fn parse_hex(s: &str) -> RGBColor {
    let v = |i: usize| u8::from_str_radix(s.get(i..i + 2).unwrap_or("00"), 16).unwrap_or(0);
    RGBColor(v(1), v(3), v(5))
}

/// Label rows for items at pixel x with width w, in the given order sorted by x: each goes
/// to the first row whose last label ends (plus a gap) before this one starts.
fn place_rows(items: &[(i32, i32)]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..items.len()).collect();
    order.sort_by_key(|&i| (items[i].0, i));
    let mut row_end: Vec<i32> = Vec::new();
    let mut rows = vec![0; items.len()];
    for i in order {
        let (x, w) = items[i];
        let start = x - w / 2;
        let row = row_end
            .iter()
            .position(|&e| e + 6 <= start)
            .unwrap_or(row_end.len());
        if row == row_end.len() {
            row_end.push(x + w / 2);
        } else {
            row_end[row] = x + w / 2;
        }
        rows[i] = row;
    }
    rows
}

/// Splits a legend label into lines of at most about `width` characters at word boundaries.
fn wrap(s: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut cur = String::new();
    for word in s.split(' ') {
        if !cur.is_empty() && cur.chars().count() + 1 + word.chars().count() > width {
            lines.push(std::mem::take(&mut cur));
        }
        if !cur.is_empty() {
            cur.push(' ');
        }
        cur.push_str(word);
    }
    if !cur.is_empty() {
        lines.push(cur);
    }
    lines.truncate(3);
    lines
}

/// Tick labels: at most 4 significant digits, no trailing zeros, scientific for tiny values.
fn tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e6).contains(&a) {
        return format!("{v:.1e}");
    }
    let s = crate::codes::rule::short(v);
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// The smallest font size of a chart's text in print, pt: the smallest `font-size` in the
/// SVG scaled from the chart's width to [`PRINT_WIDTH_PT`]. `None` for an SVG without text or
/// width.
#[must_use]
pub fn min_font_pt(svg: &str) -> Option<f64> {
    let width: f64 = attr(svg, "width")?.parse().ok()?;
    let mut min = f64::INFINITY;
    let mut rest = svg;
    while let Some(i) = rest.find("font-size=\"") {
        rest = &rest[i + 11..];
        let end = rest.find('"')?;
        if let Ok(v) = rest[..end].parse::<f64>() {
            min = min.min(v);
        }
    }
    min.is_finite().then(|| min * PRINT_WIDTH_PT / width)
}

fn attr<'a>(svg: &'a str, name: &str) -> Option<&'a str> {
    let start = svg.find("<svg")?;
    let head = &svg[start..start + svg[start..].find('>')?];
    let key = format!(" {name}=\"");
    let i = head.find(&key)? + key.len();
    let end = head[i..].find('"')?;
    Some(&head[i..i + end])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chart(log_x: bool) -> Chart {
        Chart {
            title: "t <&> \"q\"".into(),
            x_label: "speed v (m/s)".into(),
            y_label: "y (mm)".into(),
            curves: vec![
                Curve {
                    label: "R1".into(),
                    points: vec![(1.0, 1.0), (2.0, 3.0), (3.0, f64::NAN), (4.0, 2.0)],
                    style: Style::LineDots,
                },
                Curve {
                    label: "limit <A>".into(),
                    points: (1..=40).map(|i| (f64::from(i) / 10.0, 2.5)).collect(),
                    style: Style::Limit,
                },
                Curve {
                    label: "limit B".into(),
                    points: vec![(1.0, 2.6), (4.0, 2.6)],
                    style: Style::Limit,
                },
            ],
            markers: vec![
                Marker {
                    x: 2.5,
                    label: "n=1".into(),
                    kind: MarkerKind::Resonance,
                },
                Marker {
                    x: 2.55,
                    label: "proposed 9 km/h".into(),
                    kind: MarkerKind::Proposed,
                },
            ],
            rugs: vec![Rug {
                curve: Some(0),
                spans: vec![(3.0, 3.0)],
            }],
            rug_label: "× no value".into(),
            log_x,
            y_from_zero: true,
            x_kmh: !log_x,
            grey_label: String::new(),
        }
    }

    #[test]
    fn renders_escaped_deterministic_svg() {
        let a = chart(false).to_svg();
        assert!(a.starts_with("<svg"), "{}", &a[..60.min(a.len())]);
        assert!(a.contains("t &lt;&amp;&gt;"), "title escaped");
        assert!(a.contains("limit &lt;A&gt;"), "limit label escaped");
        assert!(!a.contains("<&>") && !a.contains("<A>"));
        assert!(a.contains("speed v (m/s)") && a.contains("speed (km/h)"));
        assert_eq!(a, chart(false).to_svg());
        assert!(chart(true).to_svg().contains("<svg"));
        assert!(a.trim_end().ends_with("</svg>"));
    }

    /// Dashed lines are single elements with a dash array (not one element per dash), two
    /// limits differ in colour and in dash, and a horizontal limit over 40 points is drawn
    /// with two.
    #[test]
    fn dashed_lines_are_one_element_with_a_dash_array() {
        let a = chart(false).to_svg();
        let dashed: Vec<&str> = a
            .lines()
            .filter(|l| l.contains("stroke-dasharray"))
            .collect();
        let limits: Vec<&&str> = dashed
            .iter()
            .filter(|l| l.contains(LIMIT_COLOURS[0]) || l.contains(LIMIT_COLOURS[1]))
            .filter(|l| l.starts_with("<path"))
            .collect();
        // Two limit lines on the plot and one limit sample in the legend.
        assert_eq!(limits.len(), 3, "{dashed:#?}");
        assert!(limits[0].contains(LIMIT_DASHES[0]) && limits[1].contains(LIMIT_DASHES[1]));
        // The 40-point horizontal limit is one step: "M x y l dx 0".
        let d = limits[0].split("d=\"").nth(1).unwrap();
        let steps = d.split('l').nth(1).unwrap().trim_end_matches("\"/>");
        assert_eq!(
            steps.split([' ', '-']).filter(|x| !x.is_empty()).count(),
            2,
            "{d}"
        );
        assert!(a.len() < 20_000, "{} bytes", a.len());
    }

    /// Labels that would overprint are put on different rows; the NaN breaks the line.
    #[test]
    fn close_marker_labels_take_different_rows_and_nan_breaks_the_curve() {
        let c = chart(false);
        let rows = c.marker_rows();
        assert_ne!(rows[0], rows[1], "{rows:?}");
        assert_eq!(segments(&c.curves[0].points, false).len(), 2);
        assert_eq!(place_rows(&[(0, 10), (100, 10), (104, 10)]), vec![0, 0, 1]);
    }

    #[test]
    fn every_text_is_at_least_8_pt_in_print() {
        for c in [chart(false), chart(true)] {
            let pt = min_font_pt(&c.to_svg()).unwrap();
            assert!(pt >= 8.0, "{pt} pt");
        }
    }

    #[test]
    fn decimation_keeps_the_extremes_of_every_slice() {
        let pts: Vec<(f64, f64)> = (0..10_000)
            .map(|i| {
                let t = f64::from(i) * 1e-3;
                (t, (t * 37.0).sin() + if i == 5_555 { 3.0 } else { 0.0 })
            })
            .collect();
        let d = decimate(&pts, 500);
        assert!(d.len() <= 1_002, "{}", d.len());
        let max = |p: &[(f64, f64)]| p.iter().map(|q| q.1).fold(f64::MIN, f64::max);
        let min = |p: &[(f64, f64)]| p.iter().map(|q| q.1).fold(f64::MAX, f64::min);
        assert_eq!(max(&d), max(&pts));
        assert_eq!(min(&d), min(&pts));
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0), "x order");
    }

    /// Consecutive speeds without a value make one bar; a speed with a value between them
    /// splits it.
    #[test]
    fn rug_spans_join_consecutive_missing_speeds() {
        let present = [2.0, 4.0, 10.0];
        let missing = [6.0, 7.0, 8.0, 12.0];
        assert_eq!(
            Rug::from_missing(&missing, &present),
            vec![(6.0, 8.0), (12.0, 12.0)]
        );
        assert_eq!(
            Rug::from_missing(&[6.0, 11.0], &present),
            vec![(6.0, 6.0), (11.0, 11.0)]
        );
        assert!(Rug::from_missing(&[], &present).is_empty());
    }

    /// A path's data are relative steps, with a space only where the sign does not separate
    /// two numbers.
    #[test]
    fn paths_are_relative_and_compact() {
        let mut e = Extra::default();
        e.polyline(&[(10, 20), (15, 18), (15, 30)], "#000000", 1.0, Some("3 3"));
        assert!(
            e.lines
                .contains(r#"stroke-dasharray="3 3" d="M10 20l5-2 0 12""#),
            "{}",
            e.lines
        );
    }

    #[test]
    fn empty_chart_says_no_data() {
        let mut c = chart(false);
        c.curves.clear();
        assert!(c.to_svg().contains("no data"));
    }
}
