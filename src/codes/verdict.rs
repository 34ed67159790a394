//! Verdicts: the outcome of one rule for one run, and the assessment of all rules.

use std::fmt;

use super::quantity::{Confidence, Kind, Quantity};
use super::rule::{short, LimitValue, ValidRange};

/// Why a rule was not applied.
#[derive(Debug, Clone, PartialEq)]
pub enum NotApplicable {
    /// The rule needs a selector the context does not set.
    SelectorNotSet {
        /// Selector name.
        selector: String,
        /// Values the rule applies to.
        required: Vec<String>,
    },
    /// The context's selector value is not one the rule applies to.
    SelectorMismatch {
        /// Selector name.
        selector: String,
        /// Values the rule applies to.
        required: Vec<String>,
        /// The context's value.
        actual: String,
    },
    /// A variable needed for the limit or a validity range is not set.
    VariableNotSet {
        /// Variable name.
        variable: String,
        /// `"limit"` or `"validity range"`.
        needed_for: &'static str,
    },
    /// A context variable lies outside the rule's range of validity.
    OutOfRange {
        /// The range.
        range: ValidRange,
        /// The context value.
        value: f64,
    },
    /// The metric is not in [`Metrics`](super::Metrics).
    MetricNotProvided {
        /// The quantity.
        quantity: Quantity,
    },
    /// A scalar was given for a spectrum quantity, or the reverse.
    MetricKind {
        /// The quantity.
        quantity: Quantity,
        /// True when the rule needs a spectrum.
        expected_spectrum: bool,
    },
    /// The metric value is NaN or infinite (for a spectrum: some band is).
    MetricNotFinite {
        /// The quantity.
        quantity: Quantity,
    },
    /// No spectrum band lies inside the rule's frequency range.
    NoBandInRange {
        /// The frequency range.
        range: String,
    },
    /// The limit could not be evaluated at the context values.
    LimitUndefined {
        /// Why.
        cause: String,
    },
}

impl fmt::Display for NotApplicable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NotApplicable::SelectorNotSet { selector, required } => write!(
                f,
                "applies when {selector} = {}; context does not set {selector}",
                required.join("|")
            ),
            NotApplicable::SelectorMismatch {
                selector,
                required,
                actual,
            } => write!(
                f,
                "applies when {selector} = {} (context: {actual})",
                required.join("|")
            ),
            NotApplicable::VariableNotSet {
                variable,
                needed_for,
            } => write!(
                f,
                "context does not set {variable} (needed for the {needed_for})"
            ),
            NotApplicable::OutOfRange { range, value } => {
                let shown = format!("{} = {} {}", range.variable, short(*value), range.unit);
                let conf = range
                    .confidence
                    .map(|c| format!("; range confidence {c}"))
                    .unwrap_or_default();
                match &range.reason {
                    Some(reason) => write!(f, "{reason} ({shown}{conf})"),
                    None => write!(f, "valid for {range} ({shown}{conf})"),
                }
            }
            NotApplicable::MetricNotProvided { quantity } => {
                write!(f, "metric not provided ({quantity})")
            }
            NotApplicable::MetricKind {
                quantity,
                expected_spectrum,
            } => {
                let (want, got) = if *expected_spectrum {
                    ("a spectrum", "a scalar")
                } else {
                    ("a scalar", "a spectrum")
                };
                write!(f, "metric {quantity} is {got}; the rule needs {want}")
            }
            NotApplicable::MetricNotFinite { quantity } => {
                write!(f, "metric {quantity} is not finite")
            }
            NotApplicable::NoBandInRange { range } => {
                write!(f, "no spectrum band inside {range}")
            }
            NotApplicable::LimitUndefined { cause } => write!(f, "limit undefined ({cause})"),
        }
    }
}

/// The outcome of a rule.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    /// The value meets the limit.
    Pass,
    /// The value breaks the limit.
    Fail,
    /// The rule does not apply to this case; the reason says why.
    NotApplicable {
        /// Why.
        reason: NotApplicable,
    },
}

impl Status {
    /// Short word for tables: `pass`, `FAIL`, `n/a`.
    #[must_use]
    pub fn word(&self) -> &'static str {
        match self {
            Status::Pass => "pass",
            Status::Fail => "FAIL",
            Status::NotApplicable { .. } => "n/a",
        }
    }
}

/// One rule's verdict for one run.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// Rule id.
    pub rule_id: String,
    /// Code id of the rule's table.
    pub code: String,
    /// Document.
    pub document: String,
    /// Edition.
    pub edition: String,
    /// Clause.
    pub clause: String,
    /// What kind of limit the rule is.
    pub kind: Kind,
    /// Quantity.
    pub quantity: Quantity,
    /// Unit of value and limit.
    pub unit: String,
    /// Confidence of the limit.
    pub confidence: Confidence,
    /// Outcome.
    pub status: Status,
    /// The value compared (for a spectrum: the level in the worst band).
    pub value: Option<f64>,
    /// The limit it was compared with (for a spectrum: at the worst band).
    pub limit: Option<LimitValue>,
    /// Utilisation; greater than 1 exactly when the check fails (see [`utilisation`]).
    pub utilisation: Option<f64>,
    /// For a spectrum: centre frequency of the worst band.
    pub band_hz: Option<f64>,
    /// For a spectrum: how many bands were inside the rule's frequency range.
    pub bands_checked: usize,
    /// Labels of the rule's classification bands that contain the value.
    pub classification: Vec<String>,
}

impl Verdict {
    /// True for `Pass`.
    #[must_use]
    pub fn passed(&self) -> bool {
        self.status == Status::Pass
    }

    /// True for `Fail`.
    #[must_use]
    pub fn failed(&self) -> bool {
        self.status == Status::Fail
    }

    /// True unless `NotApplicable`.
    #[must_use]
    pub fn applicable(&self) -> bool {
        !matches!(self.status, Status::NotApplicable { .. })
    }
}

/// Utilisation of a limit by a value; `> 1` exactly when the check fails.
///
/// - `<= limit`: `value / limit` (for `limit > 0`);
/// - `>= limit`: `limit / value` (for `value > 0`);
/// - `within [low, high]`: `max(value / high, low / value)` (for `value > 0`, `high > 0`);
/// - decibel quantities (`dB`, `VdB`): the ratio of linear amplitudes, `10^((value − limit)/20)`
///   for `<=` (mirrored for `>=`, the larger of the two for `within`), so 6 dB over the limit
///   reads as 2.0.
///
/// Returns `None` where the ratio has no meaning (e.g. a zero or negative limit).
#[must_use]
pub fn utilisation(value: f64, limit: LimitValue, decibel: bool) -> Option<f64> {
    let ratio = |over: f64, under: f64| -> Option<f64> {
        if decibel {
            Some(10f64.powf((over - under) / 20.0))
        } else if under > 0.0 {
            Some(over / under)
        } else {
            None
        }
    };
    match limit {
        LimitValue::AtMost(l) => ratio(value, l),
        LimitValue::AtLeast(l) => ratio(l, value),
        LimitValue::Within { low, high } => match (ratio(value, high), ratio(low, value)) {
            (Some(a), Some(b)) => Some(a.max(b)),
            _ => None,
        },
    }
}

/// True when `value` meets `limit`.
#[must_use]
pub fn meets(value: f64, limit: LimitValue) -> bool {
    match limit {
        LimitValue::AtMost(l) => value <= l,
        LimitValue::AtLeast(l) => value >= l,
        LimitValue::Within { low, high } => low <= value && value <= high,
    }
}

/// All verdicts of one run, in file order then rule order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Assessment {
    /// The verdicts.
    pub verdicts: Vec<Verdict>,
}

impl Assessment {
    /// Number of `Pass` verdicts.
    #[must_use]
    pub fn passed(&self) -> usize {
        self.verdicts.iter().filter(|v| v.passed()).count()
    }

    /// Number of `Fail` verdicts.
    #[must_use]
    pub fn failed(&self) -> usize {
        self.verdicts.iter().filter(|v| v.failed()).count()
    }

    /// Number of `NotApplicable` verdicts.
    #[must_use]
    pub fn not_applicable(&self) -> usize {
        self.verdicts.len() - self.passed() - self.failed()
    }

    /// The verdict of a rule, by id.
    #[must_use]
    pub fn get(&self, rule_id: &str) -> Option<&Verdict> {
        self.verdicts.iter().find(|v| v.rule_id == rule_id)
    }

    /// Only the applicable verdicts (pass or fail).
    pub fn applicable(&self) -> impl Iterator<Item = &Verdict> {
        self.verdicts.iter().filter(|v| v.applicable())
    }
}

/// Renders rows as a left-aligned table with a header and a dashed rule.
pub(crate) fn render_table(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut widths: Vec<usize> = header.iter().map(|h| h.chars().count()).collect();
    for row in rows {
        for (w, cell) in widths.iter_mut().zip(row) {
            *w = (*w).max(cell.chars().count());
        }
    }
    let line = |cells: Vec<&str>| -> String {
        let n = cells.len();
        let mut s = String::new();
        for (i, (cell, w)) in cells.into_iter().zip(&widths).enumerate() {
            s.push_str(cell);
            if i + 1 < n {
                s.push_str(&" ".repeat(w - cell.chars().count() + 2));
            }
        }
        s.trim_end().to_owned()
    };
    let mut out = line(header.to_vec());
    out.push('\n');
    out.push_str(&line(
        widths
            .iter()
            .map(|w| "-".repeat(*w))
            .collect::<Vec<_>>()
            .iter()
            .map(String::as_str)
            .collect(),
    ));
    out.push('\n');
    for row in rows {
        out.push_str(&line(row.iter().map(String::as_str).collect()));
        out.push('\n');
    }
    out
}

impl fmt::Display for Assessment {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let rows: Vec<Vec<String>> = self
            .verdicts
            .iter()
            .map(|v| {
                let value = v.value.map(short).unwrap_or_default();
                let limit = v.limit.map(|l| l.to_string()).unwrap_or_default();
                let util = v.utilisation.map(|u| format!("{u:.3}")).unwrap_or_default();
                let note = match &v.status {
                    Status::NotApplicable { reason } => reason.to_string(),
                    _ => {
                        let mut parts = Vec::new();
                        if let Some(hz) = v.band_hz {
                            parts.push(format!(
                                "worst band {} Hz of {}",
                                short(hz),
                                v.bands_checked
                            ));
                        }
                        if !v.classification.is_empty() {
                            parts.push(v.classification.join("; "));
                        }
                        parts.join("; ")
                    }
                };
                vec![
                    v.rule_id.clone(),
                    v.status.word().to_owned(),
                    value,
                    limit,
                    util,
                    v.unit.clone(),
                    format!("{} {}", v.code, v.clause),
                    v.confidence.to_string(),
                    note,
                ]
            })
            .collect();
        f.write_str(&render_table(
            &[
                "rule", "status", "value", "limit", "util", "unit", "clause", "conf", "note",
            ],
            &rows,
        ))?;
        write!(
            f,
            "{} pass, {} fail, {} not applicable",
            self.passed(),
            self.failed(),
            self.not_applicable()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utilisation_exceeds_one_exactly_when_failing() {
        let cases = [
            (0.4, LimitValue::AtMost(0.5), false),
            (0.6, LimitValue::AtMost(0.5), false),
            (9.0, LimitValue::AtLeast(8.0), false),
            (7.0, LimitValue::AtLeast(8.0), false),
            (
                5.0,
                LimitValue::Within {
                    low: 4.0,
                    high: 10.0,
                },
                false,
            ),
            (
                3.0,
                LimitValue::Within {
                    low: 4.0,
                    high: 10.0,
                },
                false,
            ),
            (
                12.0,
                LimitValue::Within {
                    low: 4.0,
                    high: 10.0,
                },
                false,
            ),
            (78.0, LimitValue::AtMost(72.0), true),
            (70.0, LimitValue::AtMost(72.0), true),
        ];
        for (value, limit, db) in cases {
            let u = utilisation(value, limit, db).unwrap();
            assert_eq!(u > 1.0, !meets(value, limit), "{value} {limit}");
        }
    }

    #[test]
    fn decibel_utilisation_is_an_amplitude_ratio() {
        let u = utilisation(78.0, LimitValue::AtMost(72.0), true).unwrap();
        assert!((u - 10f64.powf(0.3)).abs() < 1e-12); // 6 dB over: about twice the amplitude
        assert!((utilisation(0.6, LimitValue::AtMost(0.5), false).unwrap() - 1.2).abs() < 1e-12);
        assert!(
            (utilisation(
                3.0,
                LimitValue::Within {
                    low: 4.0,
                    high: 10.0
                },
                false
            )
            .unwrap()
                - 4.0 / 3.0)
                .abs()
                < 1e-12
        );
        assert_eq!(utilisation(0.1, LimitValue::AtMost(0.0), false), None);
    }

    #[test]
    fn table_columns_align() {
        let t = render_table(
            &["a", "bb"],
            &[vec!["xxx".into(), "y".into()], vec!["z".into(), "w".into()]],
        );
        assert_eq!(t, "a    bb\n---  --\nxxx  y\nz    w\n");
    }
}
