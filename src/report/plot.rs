//! SVG line charts for the reports (plotters' SVG backend, no fonts needed: text is left to
//! the viewer, sized by plotters' estimate).
//!
//! One chart type serves every figure: curves (one per track class, or one per quantity),
//! dashed limit curves, and labelled vertical markers (resonance speeds). Output is a pure
//! function of the input, so the reports are byte-reproducible.

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Okabe–Ito colour-blind-safe palette: curves take these in order.
const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(230, 159, 0),
    RGBColor(0, 0, 0),
];
/// Limit curves: dark red, dashed.
const LIMIT: RGBColor = RGBColor(170, 20, 20);
/// Marker lines (resonance speeds): grey, dotted.
const MARKER: RGBColor = RGBColor(120, 120, 120);

/// How a curve is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// Solid line with small dots at the points.
    LineDots,
    /// Solid line only (time histories, spectra).
    Line,
    /// A limit: dashed, in the limit colour family.
    Limit,
    /// A reference line that is not checked (e.g. a zone not declared): thin, grey, dotted;
    /// only the first of them gets a legend entry.
    Reference,
}

/// One curve.
#[derive(Debug, Clone)]
pub struct Curve {
    /// Legend text.
    pub label: String,
    /// Points (x, y); non-finite points are skipped.
    pub points: Vec<(f64, f64)>,
    /// Drawing style.
    pub style: Style,
}

/// A vertical marker line with a short label at its top.
#[derive(Debug, Clone)]
pub struct Marker {
    /// x position.
    pub x: f64,
    /// Label (e.g. "n=2").
    pub label: String,
}

/// A chart.
#[derive(Debug, Clone)]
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
    /// Logarithmic x axis (1/3-octave spectra).
    pub log_x: bool,
    /// Start the y axis at zero (magnitudes) rather than at the data minimum (levels, dB).
    pub y_from_zero: bool,
}

/// Size of every chart, px: plot on the left, legend column on the right.
const SIZE: (u32, u32) = (900, 380);
/// Width of the legend column, px.
const LEGEND_W: u32 = 250;

impl Chart {
    /// Renders the chart as a standalone SVG document. A chart without finite points renders
    /// as a frame with "no data".
    #[must_use]
    pub fn to_svg(&self) -> String {
        let mut buf = String::new();
        {
            let root = SVGBackend::with_string(&mut buf, SIZE).into_drawing_area();
            // Drawing into a string cannot fail except on a plotters bug; an unreadable chart
            // is then visible in the report rather than a crash of the assessment.
            let _ = root.fill(&WHITE);
            let (plot, legend) = root.split_horizontally(SIZE.0 - LEGEND_W);
            let _ = self.draw(&plot);
            let _ = self.legend(&legend);
            let _ = root.present();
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
        let pad = if y1 > y0 { 0.06 * (y1 - y0) } else { 1.0 };
        let y0p = if self.y_from_zero && y0 >= 0.0 {
            0.0
        } else {
            y0 - pad
        };
        Some(((x0, x1), (y0p, y1 + pad)))
    }

    /// The legend column: one entry per drawn curve (one for all reference lines).
    fn legend(
        &self,
        area: &DrawingArea<SVGBackend<'_>, Shift>,
    ) -> Result<(), Box<dyn std::error::Error>> {
        let mut y = 40;
        let mut seen_reference = false;
        for (c, colour) in self.curves.iter().zip(self.colours()) {
            if c.points
                .iter()
                .all(|(x, v)| !x.is_finite() || !v.is_finite())
            {
                continue;
            }
            if c.style == Style::Reference {
                if seen_reference {
                    continue;
                }
                seen_reference = true;
            }
            let label = if c.style == Style::Reference {
                "not applicable (reference)".to_string()
            } else {
                c.label.clone()
            };
            let stroke = colour.stroke_width(if c.style == Style::Reference { 1 } else { 2 });
            if c.style == Style::Line || c.style == Style::LineDots {
                area.draw(&PathElement::new(vec![(6, y), (30, y)], stroke))?;
            } else {
                for k in 0..3 {
                    area.draw(&PathElement::new(
                        vec![(6 + 9 * k, y), (12 + 9 * k, y)],
                        stroke,
                    ))?;
                }
            }
            // Long labels wrap onto a second line rather than run off the figure.
            let font = ("sans-serif", 12).into_font();
            let (first, rest) = split_label(&label, 30);
            area.draw(&Text::new(first, (36, y - 6), font.clone()))?;
            if let Some(rest) = rest {
                y += 14;
                area.draw(&Text::new(rest, (36, y - 6), font))?;
            }
            y += 20;
            if y > i32::try_from(SIZE.1).unwrap_or(i32::MAX) - 10 {
                break;
            }
        }
        Ok(())
    }

    /// The colour of every curve, in order.
    fn colours(&self) -> Vec<RGBColor> {
        let (mut d, mut l) = (0, 0);
        self.curves
            .iter()
            .map(|c| match c.style {
                Style::Line | Style::LineDots => {
                    d += 1;
                    PALETTE[(d - 1) % PALETTE.len()]
                }
                Style::Limit => {
                    l += 1;
                    limit_colour(l - 1)
                }
                Style::Reference => MARKER,
            })
            .collect()
    }

    fn draw(
        &self,
        root: &DrawingArea<SVGBackend<'_>, Shift>,
    ) -> Result<(), Box<dyn std::error::Error>> {
        let Some(((x0, x1), (y0, y1))) = self.ranges() else {
            root.draw(&Text::new(
                format!("{}: no data", self.title),
                (20, 20),
                ("sans-serif", 16).into_font(),
            ))?;
            return Ok(());
        };
        let mut b = ChartBuilder::on(root);
        b.caption(&self.title, ("sans-serif", 17))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(64);
        if self.log_x {
            let chart = b.build_cartesian_2d((x0..x1).log_scale(), y0..y1)?;
            self.finish(chart)
        } else {
            let chart = b.build_cartesian_2d(x0..x1, y0..y1)?;
            self.finish(chart)
        }
    }

    fn finish<'a, X>(
        &self,
        mut chart: ChartContext<
            'a,
            SVGBackend<'a>,
            Cartesian2d<X, plotters::coord::types::RangedCoordf64>,
        >,
    ) -> Result<(), Box<dyn std::error::Error>>
    where
        X: Ranged<ValueType = f64> + ValueFormatter<f64>,
        X: AsRangedCoord<CoordDescType = X, Value = f64>,
    {
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .light_line_style(RGBColor(246, 246, 246))
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 14))
            .x_labels(10)
            .y_labels(8)
            .y_label_formatter(&|y| tick(*y))
            .x_label_formatter(&|x| tick(*x))
            .draw()?;
        let (ylo, yhi) = {
            let r = chart.y_range();
            (r.start, r.end)
        };
        for m in &self.markers {
            chart.draw_series(DashedLineSeries::new(
                [(m.x, ylo), (m.x, yhi)],
                2,
                4,
                MARKER.stroke_width(1),
            ))?;
            chart.draw_series(std::iter::once(Text::new(
                m.label.clone(),
                (m.x, yhi),
                ("sans-serif", 11).into_font().color(&MARKER),
            )))?;
        }
        let mut limit_i = 0;
        for (c, colour) in self.curves.iter().zip(self.colours()) {
            let pts: Vec<(f64, f64)> = c
                .points
                .iter()
                .copied()
                .filter(|(x, y)| x.is_finite() && y.is_finite() && (!self.log_x || *x > 0.0))
                .collect();
            if pts.is_empty() {
                continue;
            }
            match c.style {
                Style::Limit => {
                    // Several limits on one chart: vary the dash too, not only the colour.
                    let (size, gap) = [(8, 4), (3, 3), (12, 4), (6, 2)][limit_i % 4];
                    limit_i += 1;
                    chart.draw_series(DashedLineSeries::new(
                        pts,
                        size,
                        gap,
                        colour.stroke_width(2),
                    ))?;
                }
                Style::Reference => {
                    chart.draw_series(DashedLineSeries::new(pts, 2, 3, colour.stroke_width(1)))?;
                }
                Style::Line | Style::LineDots => {
                    chart.draw_series(LineSeries::new(
                        pts.iter().copied(),
                        colour.stroke_width(2),
                    ))?;
                    // Dots mark the swept speeds; on a dense sweep they would only thicken the
                    // line and hide the curves beneath.
                    if c.style == Style::LineDots && pts.len() <= 40 {
                        chart
                            .draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
                    }
                }
            }
        }
        Ok(())
    }
}

fn limit_colour(i: usize) -> RGBColor {
    [
        LIMIT,
        RGBColor(120, 60, 0),
        RGBColor(90, 0, 110),
        RGBColor(225, 110, 90),
        RGBColor(0, 90, 90),
        RGBColor(150, 150, 0),
        RGBColor(60, 60, 160),
        RGBColor(200, 0, 120),
    ][i % 8]
}

/// Splits a legend label at a word boundary near `width` characters.
fn split_label(s: &str, width: usize) -> (String, Option<String>) {
    if s.chars().count() <= width {
        return (s.to_string(), None);
    }
    let cut = s
        .char_indices()
        .take_while(|(i, _)| *i <= width)
        .filter(|(_, c)| *c == ' ' || *c == '-' || *c == ',')
        .map(|(i, _)| i)
        .last()
        .unwrap_or_else(|| s.char_indices().nth(width).map_or(s.len(), |(i, _)| i));
    let (a, b) = s.split_at(cut);
    (a.trim_end().to_string(), Some(b.trim_start().to_string()))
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
                    label: "limit".into(),
                    points: vec![(1.0, 2.5), (4.0, 2.5)],
                    style: Style::Limit,
                },
            ],
            markers: vec![Marker {
                x: 2.5,
                label: "n=1".into(),
            }],
            log_x,
            y_from_zero: true,
        }
    }

    #[test]
    fn renders_escaped_deterministic_svg() {
        let a = chart(false).to_svg();
        assert!(a.starts_with("<svg"), "{}", &a[..60.min(a.len())]);
        assert!(a.contains("t &lt;&amp;&gt;"), "title escaped");
        assert!(!a.contains("<&>"));
        assert!(a.contains("speed v (m/s)"));
        assert_eq!(a, chart(false).to_svg());
        assert!(chart(true).to_svg().contains("<svg"));
    }

    #[test]
    fn empty_chart_says_no_data() {
        let mut c = chart(false);
        c.curves.clear();
        assert!(c.to_svg().contains("no data"));
    }
}
