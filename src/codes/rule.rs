//! Loaded, validated rules.

use std::collections::BTreeMap;
use std::fmt;
use std::path::PathBuf;

use super::expr::{format_number, EvalError, Formula};
use super::quantity::{Confidence, Kind, Quantity};

/// The code a table file describes (its `[code]` header).
#[derive(Debug, Clone, PartialEq)]
pub struct CodeInfo {
    /// Short id used to select the rule set, e.g. `RDSO`.
    pub id: String,
    /// Human title.
    pub title: String,
    /// Default document of the file's rules.
    pub document: String,
    /// Default edition of the file's rules.
    pub edition: String,
}

/// A per-file named constant usable in formulas.
#[derive(Debug, Clone, PartialEq)]
pub struct Constant {
    /// Name used in formulas.
    pub name: String,
    /// Value.
    pub value: f64,
    /// Unit.
    pub unit: String,
    /// What it is and where it comes from.
    pub description: String,
}

/// How a value is compared with its limit, with the limit formulas.
#[derive(Debug, Clone, PartialEq)]
pub enum LimitSpec {
    /// Pass when value ≤ limit.
    AtMost(Formula),
    /// Pass when value ≥ limit.
    AtLeast(Formula),
    /// Pass when low ≤ value ≤ high.
    Within {
        /// Lower bound.
        low: Formula,
        /// Upper bound.
        high: Formula,
    },
}

impl LimitSpec {
    /// The formulas, with their table keys.
    #[must_use]
    pub fn formulas(&self) -> Vec<(&'static str, &Formula)> {
        match self {
            LimitSpec::AtMost(f) | LimitSpec::AtLeast(f) => vec![("limit", f)],
            LimitSpec::Within { low, high } => vec![("low", low), ("high", high)],
        }
    }

    /// The comparison keyword as written in tables (`<=`, `>=`, `within`).
    #[must_use]
    pub fn compare(&self) -> &'static str {
        match self {
            LimitSpec::AtMost(_) => "<=",
            LimitSpec::AtLeast(_) => ">=",
            LimitSpec::Within { .. } => "within",
        }
    }
}

impl fmt::Display for LimitSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LimitSpec::AtMost(x) => write!(f, "<= {x}"),
            LimitSpec::AtLeast(x) => write!(f, ">= {x}"),
            LimitSpec::Within { low, high } => write!(f, "within [{low}, {high}]"),
        }
    }
}

/// A limit evaluated at given inputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LimitValue {
    /// value ≤ this.
    AtMost(f64),
    /// value ≥ this.
    AtLeast(f64),
    /// low ≤ value ≤ high.
    Within {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
}

impl LimitValue {
    /// The bound values: one for `AtMost`/`AtLeast`, two for `Within`.
    #[must_use]
    pub fn bounds(&self) -> Vec<f64> {
        match *self {
            LimitValue::AtMost(x) | LimitValue::AtLeast(x) => vec![x],
            LimitValue::Within { low, high } => vec![low, high],
        }
    }
}

impl fmt::Display for LimitValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            LimitValue::AtMost(x) => write!(f, "<= {}", short(x)),
            LimitValue::AtLeast(x) => write!(f, ">= {}", short(x)),
            LimitValue::Within { low, high } => write!(f, "[{}, {}]", short(low), short(high)),
        }
    }
}

/// Four significant digits, for reports.
#[must_use]
pub fn short(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let digits = 4 - 1 - x.abs().log10().floor() as i32;
    if digits <= 0 {
        format!("{x:.0}")
    } else {
        let s = format!("{x:.*}", digits as usize);
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_owned()
        } else {
            s
        }
    }
}

/// A categorical applicability condition: the context's selector must take one of `values`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Condition {
    /// Selector name.
    pub selector: String,
    /// Accepted values.
    pub values: Vec<String>,
}

/// A range of validity on one context variable. Outside it the rule is not applicable.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidRange {
    /// Variable name.
    pub variable: String,
    /// Unit of the variable (from the registry).
    pub unit: String,
    /// Inclusive lower bound.
    pub min: Option<f64>,
    /// Inclusive upper bound.
    pub max: Option<f64>,
    /// Why the range exists, in words (used in the not-applicable reason).
    pub reason: Option<String>,
    /// Confidence of the range itself, when it differs from the rule's.
    pub confidence: Option<Confidence>,
}

impl ValidRange {
    /// True when `x` lies inside the range (bounds inclusive).
    #[must_use]
    pub fn contains(&self, x: f64) -> bool {
        self.min.is_none_or(|m| x >= m) && self.max.is_none_or(|m| x <= m)
    }

    /// Clamps `x` into the range.
    #[must_use]
    pub fn clamp(&self, x: f64) -> f64 {
        let x = self.min.map_or(x, |m| x.max(m));
        self.max.map_or(x, |m| x.min(m))
    }
}

impl fmt::Display for ValidRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let u = &self.unit;
        let v = &self.variable;
        match (self.min, self.max) {
            (Some(a), Some(b)) => write!(f, "{} {u} <= {v} <= {} {u}", short(a), short(b)),
            (Some(a), None) => write!(f, "{v} >= {} {u}", short(a)),
            (None, Some(b)) => write!(f, "{v} <= {} {u}", short(b)),
            (None, None) => write!(f, "any {v}"),
        }
    }
}

/// A classification band: the verdict lists the labels of all bands that contain the value.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    /// Inclusive lower bound (none: unbounded).
    pub low: Option<f64>,
    /// Exclusive upper bound (none: unbounded).
    pub high: Option<f64>,
    /// The label, e.g. "clearly noticeable".
    pub label: String,
}

impl Band {
    /// True when `low ≤ x < high`.
    #[must_use]
    pub fn contains(&self, x: f64) -> bool {
        self.low.is_none_or(|l| x >= l) && self.high.is_none_or(|h| x < h)
    }
}

/// A golden example: the limit at the given inputs must equal `expected` within `tolerance`.
#[derive(Debug, Clone, PartialEq)]
pub struct Example {
    /// Variable values.
    pub inputs: BTreeMap<String, f64>,
    /// Expected limit.
    pub expected: LimitValue,
    /// Absolute tolerance.
    pub tolerance: f64,
    /// Where the expected value comes from.
    pub source: Option<String>,
    /// 1-based line of the `[[rule.example]]` entry.
    pub line: usize,
}

/// A published value the rule deliberately does not reproduce, with the explanation.
#[derive(Debug, Clone, PartialEq)]
pub struct Discrepancy {
    /// Where the value was published.
    pub source: String,
    /// Inputs of the published value.
    pub inputs: BTreeMap<String, f64>,
    /// The published value.
    pub reported: f64,
    /// Why the rule does not match it.
    pub explanation: String,
}

/// One validated rule.
#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    /// Unique id across all tables.
    pub id: String,
    /// Id of the code (file) the rule belongs to.
    pub code: String,
    /// The table file.
    pub file: PathBuf,
    /// 1-based line of the `[[rule]]` entry.
    pub line: usize,
    /// What kind of limit the rule is (what its failure means for the bridge).
    pub kind: Kind,
    /// Quantity checked.
    pub quantity: Quantity,
    /// Unit (equal to the quantity's canonical unit).
    pub unit: String,
    /// Comparison and limit formulas.
    pub limit: LimitSpec,
    /// Document.
    pub document: String,
    /// Edition.
    pub edition: String,
    /// Clause, article or table.
    pub clause: String,
    /// Confidence of the limit.
    pub confidence: Confidence,
    /// What it checks and why.
    pub description: String,
    /// Further notes.
    pub notes: Option<String>,
    /// Categorical applicability conditions (all must hold).
    pub when: Vec<Condition>,
    /// Ranges of validity (all must hold).
    pub valid: Vec<ValidRange>,
    /// Classification bands.
    pub bands: Vec<Band>,
    /// Golden examples.
    pub examples: Vec<Example>,
    /// Known discrepancies with published values.
    pub discrepancies: Vec<Discrepancy>,
    pub(crate) constants: BTreeMap<String, f64>,
}

impl Rule {
    /// Evaluates the limit at the given variable values (the file's constants are added).
    pub fn limit_at(&self, inputs: &BTreeMap<String, f64>) -> Result<LimitValue, EvalError> {
        let mut values = self.constants.clone();
        values.extend(inputs.iter().map(|(k, v)| (k.clone(), *v)));
        Ok(match &self.limit {
            LimitSpec::AtMost(f) => LimitValue::AtMost(f.eval(&values)?),
            LimitSpec::AtLeast(f) => LimitValue::AtLeast(f.eval(&values)?),
            LimitSpec::Within { low, high } => LimitValue::Within {
                low: low.eval(&values)?,
                high: high.eval(&values)?,
            },
        })
    }

    /// Context variables the limit formulas read (constants excluded), sorted.
    #[must_use]
    pub fn formula_variables(&self) -> Vec<String> {
        let mut names: Vec<String> = self
            .limit
            .formulas()
            .iter()
            .flat_map(|(_, f)| f.variables().iter().cloned())
            .filter(|n| !self.constants.contains_key(n))
            .collect();
        names.sort();
        names.dedup();
        names
    }
}

/// Formats inputs as `L_m = 19.4, v_kmh = 200`.
#[must_use]
pub fn format_inputs(inputs: &BTreeMap<String, f64>) -> String {
    if inputs.is_empty() {
        return "(no inputs)".to_owned();
    }
    inputs
        .iter()
        .map(|(k, v)| format!("{k} = {}", format_number(*v)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The rules of one table file.
#[derive(Debug, Clone, PartialEq)]
pub struct RuleSet {
    /// The `[code]` header.
    pub code: CodeInfo,
    /// The file.
    pub file: PathBuf,
    /// Per-file constants.
    pub constants: Vec<Constant>,
    /// Rules in file order.
    pub rules: Vec<Rule>,
}
