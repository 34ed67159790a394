//! The verification catalogue behind `spancheck selftest`, and the sensitivity study.
//!
//! # Brief overview
//!
//! The catalogue is a fixed list of [`Case`]s. Each case runs the production code path (the FE
//! deck, the Newmark moving-force solver, the coupled train–track–bridge solver, the signal
//! metrics, the rule tables) on a problem with a known answer and returns [`Row`]s: the
//! reference value, the computed value, their difference and the tolerance it must meet. A
//! few cases check the analytical references themselves against the published numbers they
//! stand in for, so that every reference is anchored.
//!
//! Every reference value is either a closed form computed here (through
//! [`crate::analytical`], which nothing on the production path calls) or a published number
//! cited with its source and printed precision. The tolerances are the ones the verification
//! tests of `tests/it/` assert; each case's [`Case::about`] says why it is that size.
//!
//! [`run`] executes the whole catalogue in a few seconds (release build) and returns a
//! [`Report`]; [`Report::to_text`] and [`Report::to_markdown`] render it (the Markdown is
//! `docs/verification.md`, byte-for-byte reproducible: no timings, no dates, fixed number
//! formatting). Nothing here prints.
//!
//! [`sensitivity`] is the separate, slower study of how much the inputs the seed paper leaves
//! open move the headline results (`docs/sensitivity.md`). [`seed_study`] compares the results
//! of the full seed study (`assess` on `bridges/indian-railways.toml`) point by point with the
//! paper (`docs/seed-study.md`); it reads a `results.json` and runs nothing.
//!
//! ```no_run
//! use spancheck::verification::{self, Inputs};
//! use std::path::Path;
//!
//! let inventory = spancheck::model::inventory::load(Path::new("bridges/indian-railways.toml"))?;
//! let codes = spancheck::codes::load_dir(Path::new("codes"))?;
//! let report = verification::run(&Inputs { inventory: &inventory, codes: &codes })?;
//! assert!(report.all_passed());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod beam;
mod en1991;
mod interaction;
mod render;
mod rules;
pub mod seed_study;
pub mod sensitivity;
mod signal;

use thiserror::Error;

use crate::analytical::AnalyticalError;
use crate::codes::Codes;
use crate::model::{Bridge, Inventory, TrackClass, Train};
use crate::signal::SignalError;

pub use beam::{benchmark_1a_bridge, fryba_engine_and_exact, FRYBA_SPEEDS_M_PER_S, TABLE_1A};
pub use en1991::{
    beamdyn_bridge, beamdyn_d2_axles, BEAMDYN_FREQUENCIES_HZ, BEAMDYN_NODE_SPACING_M,
    BEAMDYN_STATIC_DEFLECTION_M, BEAMDYN_STATIC_MOMENT_N_M, HSLM_A_NOTE_ROWS, HSLM_SPEEDS_KMH,
};
pub use interaction::{
    vbi2d_engine, vbi2d_reference, winkler_static, yang_yau_engine, yang_yau_reference,
    Vbi2dVariant, WinklerStatic, VBI2D_SAMPLE_T_S, VBI2D_VARIANTS,
};
pub use render::REPORT_COMMAND;
pub use signal::WK_TABLE_3;

/// What the catalogue reads: the seed inventory (spans, track class R2, the LHB train) and the
/// rule tables whose golden examples it runs.
#[derive(Debug, Clone, Copy)]
pub struct Inputs<'a> {
    /// The seed-study inventory, `bridges/indian-railways.toml`.
    pub inventory: &'a Inventory,
    /// The rule tables, `codes/`.
    pub codes: &'a Codes,
}

/// How a difference is measured against its tolerance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ToleranceKind {
    /// `|computed − reference|`, in the row's unit.
    Absolute,
    /// `|computed − reference| / |reference|`.
    Relative,
}

/// The tolerance of one check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Absolute or relative.
    pub kind: ToleranceKind,
    /// Largest accepted difference (in the row's unit for [`ToleranceKind::Absolute`]).
    pub value: f64,
}

impl Tolerance {
    /// A relative tolerance.
    #[must_use]
    pub const fn rel(value: f64) -> Self {
        Self {
            kind: ToleranceKind::Relative,
            value,
        }
    }

    /// An absolute tolerance in the row's unit.
    #[must_use]
    pub const fn abs(value: f64) -> Self {
        Self {
            kind: ToleranceKind::Absolute,
            value,
        }
    }
}

/// One check: a reference value, the computed value and whether they agree.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Stable id, `<case id>/<check>` (e.g. `MF-SINGLE/v=80`).
    pub id: String,
    /// What is compared.
    pub title: String,
    /// Where the reference value comes from (short citation).
    pub source: String,
    /// The reference value, in `unit`.
    pub reference: f64,
    /// The value spancheck computed, in `unit`.
    pub computed: f64,
    /// Unit of both values (`-` for dimensionless).
    pub unit: String,
    /// The difference in the tolerance's kind: `|computed − reference|` in `unit`, or relative
    /// to `|reference|`.
    pub difference: f64,
    /// The tolerance.
    pub tolerance: Tolerance,
    /// `difference ≤ tolerance` (false for any non-finite value).
    pub passed: bool,
}

impl Row {
    /// Builds a row and evaluates it.
    #[must_use]
    pub fn new(
        id: String,
        title: String,
        source: &str,
        (reference, computed): (f64, f64),
        unit: &str,
        tolerance: Tolerance,
    ) -> Self {
        let abs = (computed - reference).abs();
        let difference = match tolerance.kind {
            ToleranceKind::Absolute => abs,
            ToleranceKind::Relative => abs / reference.abs(),
        };
        Self {
            id,
            title,
            source: source.to_owned(),
            reference,
            computed,
            unit: unit.to_owned(),
            difference,
            tolerance,
            passed: difference.is_finite() && difference <= tolerance.value,
        }
    }
}

/// What a case exercises.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Subject {
    /// The production path (FE, solvers, signal metrics) against a reference.
    Engine,
    /// An analytical reference against the published numbers it stands in for.
    Reference,
    /// The rule tables' golden examples.
    Rules,
}

impl Subject {
    /// Lower-case name, as printed.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Subject::Engine => "engine",
            Subject::Reference => "reference",
            Subject::Rules => "rules",
        }
    }
}

/// Signature of a case's computation.
type CaseFn = fn(&Inputs<'_>) -> Result<Vec<Row>, CaseError>;

/// One case of the catalogue: a problem with a known answer and the checks made on it.
#[derive(Clone, Copy)]
pub struct Case {
    /// Stable id (`FREQ`, `MF-SINGLE`, …).
    pub id: &'static str,
    /// One-line title.
    pub title: &'static str,
    /// What the case exercises.
    pub subject: Subject,
    /// Markdown paragraph for the manual: parameters, reference, why this tolerance, which
    /// test in `tests/it/` holds the fuller version.
    pub about: &'static str,
    compute: CaseFn,
}

impl std::fmt::Debug for Case {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Case")
            .field("id", &self.id)
            .field("subject", &self.subject)
            .finish_non_exhaustive()
    }
}

impl Case {
    /// Runs the case.
    ///
    /// # Errors
    /// [`VerificationError`] naming the case when an input is missing from the inventory or a
    /// computation fails (a failed *check* is a row with `passed == false`, not an error).
    pub fn run(&self, inputs: &Inputs<'_>) -> Result<Vec<Row>, VerificationError> {
        (self.compute)(inputs).map_err(|source| VerificationError {
            case: self.id,
            source: Box::new(source),
        })
    }
}

/// Why a case could not be computed.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum CaseError {
    /// The engine failed (diverged, invalid setting, factorisation).
    #[error(transparent)]
    Engine(#[from] crate::Error),
    /// An analytical reference rejected its parameters or failed to integrate.
    #[error("reference solution: {0}")]
    Reference(#[from] AnalyticalError),
    /// A signal metric failed.
    #[error("signal metric: {0}")]
    Signal(#[from] SignalError),
    /// The inventory lacks an entry the catalogue needs.
    #[error("the inventory has no {kind} {id:?} (the catalogue runs on the seed inventory, bridges/indian-railways.toml)")]
    MissingInput {
        /// `[[bridge]]`, `[[track]]`, `[[train]]`.
        kind: &'static str,
        /// The id looked for.
        id: &'static str,
    },
}

impl CaseError {
    /// True when the inputs (not the code) are at fault.
    #[must_use]
    pub fn is_input(&self) -> bool {
        matches!(self, CaseError::MissingInput { .. })
    }
}

/// A case that could not be computed.
#[derive(Debug, Error)]
#[error("selftest case {case}: {source}")]
pub struct VerificationError {
    /// The case id.
    pub case: &'static str,
    /// What went wrong (boxed: engine errors carry paths and messages).
    #[source]
    pub source: Box<CaseError>,
}

/// The rows of one case.
#[derive(Debug, Clone)]
pub struct CaseResult {
    /// The case.
    pub case: Case,
    /// Its checks, in a fixed order.
    pub rows: Vec<Row>,
}

/// The result of the whole catalogue, in catalogue order.
#[derive(Debug, Clone)]
pub struct Report {
    /// One entry per case.
    pub cases: Vec<CaseResult>,
}

impl Report {
    /// Every row, in order.
    pub fn rows(&self) -> impl Iterator<Item = &Row> {
        self.cases.iter().flat_map(|c| c.rows.iter())
    }

    /// Number of rows that passed and that failed.
    #[must_use]
    pub fn counts(&self) -> (usize, usize) {
        let passed = self.rows().filter(|r| r.passed).count();
        (passed, self.rows().count() - passed)
    }

    /// True when every row passed.
    #[must_use]
    pub fn all_passed(&self) -> bool {
        self.rows().all(|r| r.passed)
    }
}

/// The catalogue, in the order it runs and is printed.
#[must_use]
pub fn catalogue() -> &'static [Case] {
    CATALOGUE
}

/// A case by id.
#[must_use]
pub fn case(id: &str) -> Option<&'static Case> {
    CATALOGUE.iter().find(|c| c.id == id)
}

/// Runs every case of the catalogue, in order.
///
/// # Errors
/// The first case that could not be computed (see [`Case::run`]).
pub fn run(inputs: &Inputs<'_>) -> Result<Report, VerificationError> {
    let cases = CATALOGUE
        .iter()
        .map(|c| {
            Ok(CaseResult {
                case: *c,
                rows: c.run(inputs)?,
            })
        })
        .collect::<Result<Vec<_>, VerificationError>>()?;
    Ok(Report { cases })
}

static CATALOGUE: &[Case] = &[
    beam::FREQ,
    beam::STATIC,
    beam::MF_SINGLE,
    beam::MF_TABLE_1A,
    beam::MF_TRAIN,
    beam::REF_FRYBA,
    en1991::BEAMDYN,
    en1991::REF_BEAMDYN,
    en1991::HSLM_TABLE,
    en1991::HSLM_A1_MF,
    interaction::WINKLER,
    interaction::COACH_STATIC,
    interaction::YANG_YAU,
    interaction::REF_YANG_YAU,
    interaction::VBI2D,
    signal::SPERLING,
    signal::WK,
    rules::GOLDEN,
];

/// Things the cases of this module look up in the seed inventory.
pub(crate) fn bridge<'a>(inputs: &Inputs<'a>, id: &'static str) -> Result<&'a Bridge, CaseError> {
    inputs.inventory.bridge(id).ok_or(CaseError::MissingInput {
        kind: "[[bridge]]",
        id,
    })
}

pub(crate) fn track<'a>(
    inputs: &Inputs<'a>,
    id: &'static str,
) -> Result<&'a TrackClass, CaseError> {
    inputs.inventory.track(id).ok_or(CaseError::MissingInput {
        kind: "[[track]]",
        id,
    })
}

pub(crate) fn train<'a>(inputs: &Inputs<'a>, id: &'static str) -> Result<&'a Train, CaseError> {
    inputs.inventory.train(id).ok_or(CaseError::MissingInput {
        kind: "[[train]]",
        id,
    })
}

/// The seed span the engine cases run on (seed Table 3, row 6; benchmark 1a of benchmarks.md
/// §1.2 uses the same properties).
pub(crate) const SPAN_ID: &str = "IR-25.28";
/// The track class of the Winkler and coach cases (seed Table 4, R2).
pub(crate) const TRACK_ID: &str = "R2";
/// The seed train (ten LHB coaches, seed Table 1).
pub(crate) const TRAIN_ID: &str = "LHB-10";
