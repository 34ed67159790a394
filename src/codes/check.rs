//! `codes check` and `codes list` as library functions.
//!
//! [`check_dir`] loads every table (which validates schema, units, variables, selectors and
//! formulas) and then runs every golden example. A malformed table is the `Err`; a golden
//! example that does not hold is a failure inside the [`CheckReport`].

use std::fmt;
use std::path::{Path, PathBuf};

use super::error::CodesError;
use super::quantity::{Confidence, Kind, Quantity};
use super::rule::{format_inputs, short, LimitValue};
use super::table::{load_dir, Codes};
use super::verdict::render_table;

/// A golden example whose limit differs from the expected value by more than its tolerance.
#[derive(Debug, Clone, PartialEq)]
pub struct ExampleFailure {
    /// The table file.
    pub file: PathBuf,
    /// 1-based line of the example.
    pub line: usize,
    /// Rule id.
    pub rule_id: String,
    /// Example inputs, formatted (`L_m = 19.4`).
    pub inputs: String,
    /// Expected limit.
    pub expected: LimitValue,
    /// Computed limit.
    pub got: LimitValue,
    /// Largest absolute difference over the bounds.
    pub difference: f64,
    /// Tolerance.
    pub tolerance: f64,
}

/// A recorded discrepancy: a published value the rule deliberately does not reproduce.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscrepancyNote {
    /// Rule id.
    pub rule_id: String,
    /// Where the value was published.
    pub source: String,
    /// Inputs, formatted.
    pub inputs: String,
    /// The published value.
    pub reported: f64,
    /// What the rule gives there.
    pub computed: LimitValue,
    /// Why they differ.
    pub explanation: String,
}

/// The result of checking a directory of tables.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckReport {
    /// The directory checked.
    pub dir: PathBuf,
    /// Tables checked.
    pub files: usize,
    /// Rules checked.
    pub rules: usize,
    /// Golden examples run.
    pub examples: usize,
    /// Examples that did not hold.
    pub failures: Vec<ExampleFailure>,
    /// Known discrepancies, for information (they do not fail the check).
    pub discrepancies: Vec<DiscrepancyNote>,
}

impl CheckReport {
    /// 0 when every golden example holds, 1 when at least one fails.
    ///
    /// A malformed table never reaches a report: it is the `Err` of [`check_dir`], which a CLI
    /// maps to 2.
    #[must_use]
    pub fn exit_code(&self) -> i32 {
        i32::from(!self.failures.is_empty())
    }
}

impl fmt::Display for CheckReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for x in &self.failures {
            writeln!(
                f,
                "{}:{}: rule {}: example at {} expected {}, got {} (difference {:.3e} > tolerance {:.3e})",
                x.file.display(),
                x.line,
                x.rule_id,
                x.inputs,
                bounds(x.expected),
                bounds(x.got),
                x.difference,
                x.tolerance
            )?;
        }
        for d in &self.discrepancies {
            writeln!(
                f,
                "note: rule {}: known discrepancy at {}: {} reports {}, rule gives {} ({})",
                d.rule_id,
                d.inputs,
                d.source,
                short(d.reported),
                bounds_short(d.computed),
                d.explanation
            )?;
        }
        let verdict = if self.failures.is_empty() {
            "all examples hold".to_owned()
        } else {
            format!("{} example(s) FAILED", self.failures.len())
        };
        write!(
            f,
            "checked {} files, {} rules, {} examples in {}: {verdict}",
            self.files,
            self.rules,
            self.examples,
            self.dir.display()
        )
    }
}

fn bounds(l: LimitValue) -> String {
    match l {
        LimitValue::AtMost(x) | LimitValue::AtLeast(x) => format!("{x}"),
        LimitValue::Within { low, high } => format!("[{low}, {high}]"),
    }
}

fn bounds_short(l: LimitValue) -> String {
    match l {
        LimitValue::AtMost(x) | LimitValue::AtLeast(x) => short(x),
        LimitValue::Within { low, high } => format!("[{}, {}]", short(low), short(high)),
    }
}

/// Loads and validates every table in `dir`, then runs every golden example.
pub fn check_dir(dir: &Path) -> Result<CheckReport, CodesError> {
    let codes = load_dir(dir)?;
    Ok(check_codes(&codes, dir))
}

/// Runs every golden example of already-loaded tables.
#[must_use]
pub fn check_codes(codes: &Codes, dir: &Path) -> CheckReport {
    let mut report = CheckReport {
        dir: dir.to_owned(),
        files: codes.sets.len(),
        rules: 0,
        examples: 0,
        failures: Vec::new(),
        discrepancies: Vec::new(),
    };
    for rule in codes.rules() {
        report.rules += 1;
        for ex in &rule.examples {
            report.examples += 1;
            // Loading already evaluated every example, so this cannot fail; stay total anyway.
            let got = rule.limit_at(&ex.inputs);
            let (got, difference) = match got {
                Ok(got) => {
                    let d = ex
                        .expected
                        .bounds()
                        .iter()
                        .zip(got.bounds())
                        .map(|(e, g)| (e - g).abs())
                        .fold(0.0, f64::max);
                    (got, d)
                }
                Err(_) => (ex.expected, f64::INFINITY),
            };
            if difference > ex.tolerance || difference.is_nan() {
                report.failures.push(ExampleFailure {
                    file: rule.file.clone(),
                    line: ex.line,
                    rule_id: rule.id.clone(),
                    inputs: format_inputs(&ex.inputs),
                    expected: ex.expected,
                    got,
                    difference,
                    tolerance: ex.tolerance,
                });
            }
        }
        for d in &rule.discrepancies {
            if let Ok(computed) = rule.limit_at(&d.inputs) {
                report.discrepancies.push(DiscrepancyNote {
                    rule_id: rule.id.clone(),
                    source: d.source.clone(),
                    inputs: format_inputs(&d.inputs),
                    reported: d.reported,
                    computed,
                    explanation: d.explanation.clone(),
                });
            }
        }
    }
    report
}

/// One line of `codes list`.
#[derive(Debug, Clone, PartialEq)]
pub struct ListEntry {
    /// Rule id.
    pub id: String,
    /// Code id.
    pub code: String,
    /// Document.
    pub document: String,
    /// Edition.
    pub edition: String,
    /// Clause.
    pub clause: String,
    /// What kind of limit it is.
    pub kind: Kind,
    /// Quantity.
    pub quantity: Quantity,
    /// Unit.
    pub unit: String,
    /// Comparison and limit, e.g. `<= min(0.15 + 8.0/(6.0 + L_m), 1.0)`.
    pub limit: String,
    /// Confidence.
    pub confidence: Confidence,
    /// Number of golden examples.
    pub examples: usize,
}

/// Every rule, for `codes list`; `Display` renders an aligned table.
#[derive(Debug, Clone, PartialEq)]
pub struct RuleList {
    /// Entries in file order then rule order.
    pub entries: Vec<ListEntry>,
}

impl Codes {
    /// The `codes list` data.
    #[must_use]
    pub fn list(&self) -> RuleList {
        RuleList {
            entries: self
                .rules()
                .map(|r| ListEntry {
                    id: r.id.clone(),
                    code: r.code.clone(),
                    document: r.document.clone(),
                    edition: r.edition.clone(),
                    clause: r.clause.clone(),
                    kind: r.kind,
                    quantity: r.quantity,
                    unit: r.unit.clone(),
                    limit: r.limit.to_string(),
                    confidence: r.confidence,
                    examples: r.examples.len(),
                })
                .collect(),
        }
    }
}

impl fmt::Display for RuleList {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let rows: Vec<Vec<String>> = self
            .entries
            .iter()
            .map(|e| {
                vec![
                    e.id.clone(),
                    e.document.clone(),
                    e.edition.clone(),
                    e.clause.clone(),
                    e.kind.to_string(),
                    e.quantity.to_string(),
                    e.unit.clone(),
                    e.confidence.to_string(),
                ]
            })
            .collect();
        f.write_str(&render_table(
            &[
                "id", "document", "edition", "clause", "kind", "quantity", "unit", "conf",
            ],
            &rows,
        ))?;
        write!(f, "{} rules", self.entries.len())
    }
}

/// What a CLI subcommand prints and the exit code it returns.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CommandOutput {
    /// Text for standard output (ends with a newline when non-empty).
    pub stdout: String,
    /// Text for standard error (ends with a newline when non-empty).
    pub stderr: String,
    /// 0 all good, 1 a check failed, 2 bad input (malformed table, unreadable directory).
    pub exit_code: i32,
}

fn error_output(e: &CodesError) -> CommandOutput {
    CommandOutput {
        stdout: String::new(),
        stderr: format!("error: {e}\n"),
        exit_code: 2,
    }
}

/// `spancheck codes check [DIR]`.
#[must_use]
pub fn run_check(dir: &Path) -> CommandOutput {
    match check_dir(dir) {
        Ok(report) => CommandOutput {
            stdout: format!("{report}\n"),
            stderr: String::new(),
            exit_code: report.exit_code(),
        },
        Err(e) => error_output(&e),
    }
}

/// `spancheck codes list [DIR]`.
#[must_use]
pub fn run_list(dir: &Path) -> CommandOutput {
    match load_dir(dir) {
        Ok(codes) => CommandOutput {
            stdout: format!("{}\n", codes.list()),
            stderr: String::new(),
            exit_code: 0,
        },
        Err(e) => error_output(&e),
    }
}
