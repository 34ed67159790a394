//! Typed errors. Every load error names the file, and where it can the line, rule id and key.

use std::fmt;
use std::path::PathBuf;

use super::expr::{EvalError, FormulaError};

/// A position in a rule table: `file:line:column` (line and column are 1-based).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// The table file, as it was given to the loader.
    pub file: PathBuf,
    /// 1-based line, when known.
    pub line: Option<u32>,
    /// 1-based column, when known.
    pub column: Option<u32>,
}

impl Location {
    /// A location from a byte offset into the file's text.
    #[must_use]
    pub fn at_offset(file: PathBuf, text: &str, offset: usize) -> Location {
        let offset = offset.min(text.len());
        let before = &text.as_bytes()[..offset];
        let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
        let line_start = before
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |i| i + 1);
        let column = text[line_start..offset].chars().count() + 1;
        Location {
            file,
            line: Some(u32::try_from(line).unwrap_or(u32::MAX)),
            column: Some(u32::try_from(column).unwrap_or(u32::MAX)),
        }
    }

    /// A location that names only the file.
    #[must_use]
    pub fn file(file: PathBuf) -> Location {
        Location {
            file,
            line: None,
            column: None,
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(column) = self.column {
                write!(f, ":{column}")?;
            }
        }
        Ok(())
    }
}

/// What is wrong with a rule or a file header, beyond TOML syntax and types.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Problem {
    /// The formula failed to parse or lint.
    #[error(transparent)]
    Formula(#[from] FormulaError),
    /// A formula, validity range or example names a variable outside the registry and constants.
    #[error("unknown variable `{name}` (known: {known})")]
    UnknownVariable {
        /// The name used.
        name: String,
        /// Known names.
        known: String,
    },
    /// `f_hz` used outside a spectrum rule.
    #[error("variable `{0}` is defined only per band of a spectrum quantity")]
    PerBandVariable(String),
    /// A rule without a `unit`.
    #[error("missing unit (the canonical unit of {quantity} is \"{canonical}\")")]
    MissingUnit {
        /// The rule's quantity.
        quantity: String,
        /// Its canonical unit.
        canonical: String,
    },
    /// A unit that is not the quantity's canonical unit.
    #[error("unit \"{unit}\" does not match quantity {quantity} (canonical unit \"{canonical}\")")]
    UnitMismatch {
        /// The unit written.
        unit: String,
        /// The rule's quantity.
        quantity: String,
        /// Its canonical unit.
        canonical: String,
    },
    /// A constant without a unit.
    #[error("constant `{0}` has no unit")]
    ConstantWithoutUnit(String),
    /// A limit that does not evaluate to a finite number.
    #[error("limit does not evaluate to a finite number at {at} ({cause})")]
    NotFinite {
        /// The inputs, e.g. `L_m = 19.4`.
        at: String,
        /// Why.
        cause: EvalError,
    },
    /// An example or discrepancy that does not give a value to every formula variable.
    #[error("inputs do not set `{0}`, which the limit formula uses")]
    MissingInput(String),
    /// A `when` selector outside the registry.
    #[error("unknown selector `{name}` (known: {known})")]
    UnknownSelector {
        /// The name used.
        name: String,
        /// Known selectors.
        known: String,
    },
    /// A selector value that the selector does not allow.
    #[error("selector {selector} has no value \"{value}\" (allowed: {allowed})")]
    UnknownSelectorValue {
        /// The selector.
        selector: String,
        /// The value written.
        value: String,
        /// Allowed values.
        allowed: String,
    },
    /// Anything else, stated in words.
    #[error("{0}")]
    Invalid(String),
}

/// An error loading or validating rule tables.
#[derive(Debug, thiserror::Error)]
pub enum CodesError {
    /// A file or directory could not be read.
    #[error("failed to read {} ({source})", path.display())]
    Io {
        /// The path.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A directory holds no `*.toml` table.
    #[error("no rule tables (*.toml) in {}", dir.display())]
    NoTables {
        /// The directory.
        dir: PathBuf,
    },
    /// TOML syntax, a wrong type, a missing field or an unknown key.
    #[error("{location}: {}failed to parse TOML ({message})", scope(rule.as_deref(), key.as_deref()))]
    Toml {
        /// Where.
        location: Location,
        /// The rule id, when the error is inside a rule that has one.
        rule: Option<String>,
        /// The key path inside the rule or file, when known (e.g. `example[1].expected`).
        key: Option<String>,
        /// The TOML/serde message.
        message: String,
    },
    /// A semantic error in a rule.
    #[error("{location}: rule {rule}: {key}: {problem}")]
    Rule {
        /// Where.
        location: Location,
        /// The rule id.
        rule: String,
        /// The key, e.g. `limit` or `example[2]`.
        key: String,
        /// What is wrong.
        problem: Box<Problem>,
    },
    /// A semantic error outside any rule (the `[code]` header, `[constants]`).
    #[error("{location}: {key}: {problem}")]
    File {
        /// Where.
        location: Location,
        /// The key.
        key: String,
        /// What is wrong.
        problem: Box<Problem>,
    },
    /// The same rule id twice, in one file or across files.
    #[error("{location}: duplicate rule id {id} (first defined at {first})")]
    DuplicateId {
        /// The id.
        id: String,
        /// The second definition.
        location: Location,
        /// The first definition.
        first: Location,
    },
    /// Two files declare the same code id.
    #[error("{location}: duplicate code id {id} (first declared at {first})")]
    DuplicateCode {
        /// The code id.
        id: String,
        /// The second declaration.
        location: Location,
        /// The first declaration.
        first: Location,
    },
    /// A selection names a code id that is not loaded.
    #[error("unknown code id {id} (loaded: {loaded})")]
    UnknownCode {
        /// The id asked for.
        id: String,
        /// The loaded code ids.
        loaded: String,
    },
}

fn scope(rule: Option<&str>, key: Option<&str>) -> String {
    let mut s = String::new();
    if let Some(rule) = rule {
        s.push_str("rule ");
        s.push_str(rule);
        s.push_str(": ");
    }
    if let Some(key) = key {
        s.push_str(key);
        s.push_str(": ");
    }
    s
}

/// An invalid value given to a [`Context`](super::Context).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ContextError {
    /// Not a registry variable.
    #[error("unknown context variable `{name}` (known: {known})")]
    UnknownVariable {
        /// The name.
        name: String,
        /// Known names.
        known: String,
    },
    /// A per-band variable (`f_hz`), which only the engine sets.
    #[error("variable `{0}` is set per spectrum band by the engine, not by the context")]
    PerBandVariable(String),
    /// NaN or infinite.
    #[error("context variable `{name}` must be finite (got {value})")]
    NotFinite {
        /// The name.
        name: String,
        /// The value.
        value: f64,
    },
    /// Not a registry selector.
    #[error("unknown selector `{name}` (known: {known})")]
    UnknownSelector {
        /// The name.
        name: String,
        /// Known selectors.
        known: String,
    },
    /// A value the selector does not allow.
    #[error("selector {selector} has no value \"{value}\" (allowed: {allowed})")]
    UnknownSelectorValue {
        /// The selector.
        selector: String,
        /// The value.
        value: String,
        /// Allowed values.
        allowed: String,
    },
}
