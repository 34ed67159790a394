//! Rule tables and the compliance engine.
//!
//! Limits live as data: one TOML table per code and edition in `codes/` (format in
//! `codes/README.md`). Each rule names the quantity it checks, its unit, its limit as a formula
//! of registered context variables, its comparison, its range of validity and applicability
//! selectors, its clause and a confidence tag, and carries golden examples.
//!
//! # Steps
//!
//! 1. [`load_dir`] reads every table and validates it: TOML types and unknown keys (with
//!    file:line, rule id and key), canonical units, registered variables and selectors, formula
//!    syntax (parsed by `evalexpr`), finiteness at a probe point and at every example, unique
//!    rule ids across files. Any problem is a [`CodesError`].
//! 2. [`Codes::evaluate`] takes a [`Context`] (span, speed, frequency, track type, zone...) and
//!    the [`Metrics`] of one run and returns an [`Assessment`]: one [`Verdict`] per rule, in file
//!    order then rule order, each `Pass`, `Fail` or `NotApplicable { reason }`, with value,
//!    limit, utilisation (see [`verdict::utilisation`]), clause and confidence.
//! 3. [`check_dir`] runs every golden example ([`CheckReport::exit_code`]: 0 all hold, 1 one
//!    fails); [`Codes::list`] lists the rules. [`run_check`] and [`run_list`] return the text
//!    and exit code of the `codes check` / `codes list` subcommands.
//!
//! # Example
//!
//! ```
//! use spancheck::codes::{load_str, Codes, Context, Metrics, Quantity};
//! use std::path::Path;
//!
//! let table = r#"
//! [code]
//! id = "DEMO"
//! title = "demo"
//! document = "Demo rules"
//! edition = "1"
//!
//! [[rule]]
//! id = "DEMO-CDA"
//! kind = "limit"
//! quantity = "impact_factor"
//! unit = "-"
//! compare = "<="
//! limit = "min(0.15 + 8.0/(6.0 + L_m), 1.0)"
//! clause = "1.1"
//! confidence = "V2"
//! description = "impact factor against a span formula"
//!
//! [[rule.example]]
//! inputs = { L_m = 19.4 }
//! expected = 0.465
//! tolerance = 5e-4
//! "#;
//! let set = load_str(Path::new("demo.toml"), table).unwrap();
//! let codes = Codes::from_sets(vec![set]).unwrap();
//! let context = Context::new().with_span_m(19.4).unwrap();
//! let metrics = Metrics::new().with_scalar(Quantity::ImpactFactor, 0.52);
//! let assessment = codes.evaluate(&context, &metrics);
//! assert!(assessment.verdicts[0].failed());
//! ```

pub mod check;
pub mod context;
pub mod error;
pub mod evaluate;
pub mod expr;
pub mod quantity;
pub mod registry;
pub mod rule;
pub mod table;
pub mod verdict;

pub use check::{
    check_codes, check_dir, run_check, run_list, CheckReport, CommandOutput, ExampleFailure,
    RuleList,
};
pub use context::{Context, MetricValue, Metrics, SpectrumBand};
pub use error::{CodesError, ContextError, Location, Problem};
pub use evaluate::evaluate_rule;
pub use quantity::{Confidence, Kind, Quantity};
pub use rule::{LimitSpec, LimitValue, Rule, RuleSet};
pub use table::{load_dir, load_file, load_str, Codes};
pub use verdict::{Assessment, NotApplicable, Status, Verdict};
