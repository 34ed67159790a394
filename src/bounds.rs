//! The bounds of every number that reaches the engine, from an inventory or from the command
//! line, and the resource estimate of a sweep or a run: checked before any work starts, so
//! that an absurd request is refused within seconds and in bounded memory (exit status 2)
//! instead of aborting on an allocation or running for hours.
//!
//! ## One table, one message
//! [`ALL`] lists every bound with its unit and the reason for it; `docs/limits.md` is that
//! table in prose (a test keeps the two in step). The inventory validation
//! ([`crate::model::inventory`]) and the command line (`--speeds`, `--dt`, `--speed`,
//! `--speed-kmh`, `--jobs`, `verify --sample`, `modes --count`, the speeds a `verify` or a
//! `merge` re-runs with) check through [`Bound::check`] and [`Bound::check_count`], whose message
//! is always `expected a finite number in [lo, hi] unit, got x` (`a whole number` for counts).
//! An inventory error puts it after `file:line:col: key:`, a command-line error after the
//! option (`--dt: …`).
//!
//! ## Derived checks ([`check_sweep`], [`check_run`])
//! * **Crossing rule**: a speed at which an axle crosses the span in fewer than
//!   [`MIN_CROSSING_STEPS`] time steps is refused (see there for why 50).
//! * **Assessed speeds**: every speed a bridge's sweep runs (grid, proposed and current speeds
//!   and their margin speeds) within [`SPEED_M_PER_S`].
//! * **Steps per run** ≤ [`MAX_STEPS_PER_RUN`], **work per run** (steps × structural DOFs)
//!   ≤ [`MAX_DOF_STEPS_PER_RUN`] and **work per sweep** ≤ [`MAX_DOF_STEPS_PER_SWEEP`]. The
//!   estimate follows `assess` as it runs: every seed, track and speed, the bisection probes,
//!   the solution check's dt/2 and h/2 re-runs, the time-step divisor k of
//!   [`crate::solver::time_step_for`] and the irregularity lead-in (`docs/limits.md`, "What
//!   the estimate counts").
//! * **Memory**: the estimated peak (see [`Estimate`] for the terms) ≤ [`MAX_MEMORY_BYTES`].
//!
//! The ceilings are constants, not a fraction of the machine's memory, so that the same inputs
//! are refused or accepted on every machine (a shard of an inventory refused whole fits them,
//! because a shard builds only its own bridges' structures).

use std::fmt;

use thiserror::Error;

use crate::assess::{Overrides, SweepOutline};
use crate::model::Inventory;

/// A documented range of one number.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bound {
    /// What it bounds (the inventory keys and options it applies to are listed in
    /// `docs/limits.md`).
    pub name: &'static str,
    /// Smallest allowed value.
    pub lo: f64,
    /// Largest allowed value.
    pub hi: f64,
    /// Unit, as printed after the range (empty for counts).
    pub unit: &'static str,
    /// A count (whole numbers only).
    pub whole: bool,
    /// Why the range is what it is.
    pub reason: &'static str,
}

/// A value outside its [`Bound`]: `expected a finite number in [lo, hi] unit, got x`. The
/// caller names the key or option.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("expected {expected}, got {got}")]
pub struct OutOfRange {
    /// What was expected (the range and unit).
    pub expected: String,
    /// The value given, as written (shortened if long).
    pub got: String,
}

impl Bound {
    /// `a finite number in [lo, hi] unit` / `a whole number in [lo, hi]`.
    #[must_use]
    pub fn expectation(&self) -> String {
        let kind = if self.whole {
            "a whole number"
        } else {
            "a finite number"
        };
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        format!("{kind} in [{}, {}]{unit}", number(self.lo), number(self.hi))
    }

    /// `x` if finite and within the range.
    ///
    /// # Errors
    /// [`OutOfRange`] otherwise (NaN and infinities included).
    pub fn check(&self, x: f64) -> Result<f64, OutOfRange> {
        if x.is_finite() && x >= self.lo && x <= self.hi && !(self.whole && x.fract() != 0.0) {
            Ok(x)
        } else {
            Err(OutOfRange {
                expected: self.expectation(),
                got: number(x),
            })
        }
    }

    /// `n` if within the range (for counts read as integers).
    ///
    /// # Errors
    /// [`OutOfRange`] otherwise.
    pub fn check_count(&self, n: i128) -> Result<usize, OutOfRange> {
        // Every bound's limits are far inside ±2⁵³, so the comparison in f64 is exact.
        #[allow(clippy::cast_precision_loss)]
        let x = n as f64;
        if x >= self.lo && x <= self.hi {
            Ok(usize::try_from(n).unwrap_or(usize::MAX))
        } else {
            Err(OutOfRange {
                expected: self.expectation(),
                got: n.to_string(),
            })
        }
    }

    /// [`Bound::check`] for a command-line option: the error names it.
    ///
    /// # Errors
    /// [`BoundsError::Option`].
    pub fn option(&self, option: &str, x: f64) -> Result<f64, BoundsError> {
        self.check(x).map_err(|e| BoundsError::Option {
            option: option.to_string(),
            problem: e,
        })
    }

    /// [`Bound::check_count`] for a command-line option.
    ///
    /// # Errors
    /// [`BoundsError::Option`].
    pub fn option_count(&self, option: &str, n: usize) -> Result<usize, BoundsError> {
        self.check_count(n as i128)
            .map_err(|e| BoundsError::Option {
                option: option.to_string(),
                problem: e,
            })
    }
}

/// A number as a message shows it: plain between 1e-4 and 1e15, else in exponent form (so
/// that 1e-300 is not printed with 300 zeros).
#[must_use]
pub fn number(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&x.abs()) {
        x.to_string()
    } else {
        format!("{x:e}")
    }
}

/// Train speed, m/s (`[sweep] speed_min_m_per_s`, `speed_max_m_per_s`, `--speeds` FROM and
/// TO, `simulate --speed`, the speeds `verify` and `merge` re-run).
pub const SPEED_M_PER_S: Bound = Bound {
    name: "speed",
    lo: 0.5,
    hi: 200.0,
    unit: "m/s",
    whole: false,
    reason: "200 m/s = 720 km/h is above the wheel-on-rail speed record (574.8 km/h, 2007; U); \
             below 0.5 m/s a crossing is quasi-static (the static reference covers it) and its \
             run length grows as 1/v",
};

/// Train speed, km/h (`proposed_speed_kmh`, `current_speed_kmh`, `simulate --speed-kmh`):
/// [`SPEED_M_PER_S`] in km/h.
pub const SPEED_KMH: Bound = Bound {
    name: "speed (km/h)",
    lo: 1.8,
    hi: 720.0,
    unit: "km/h",
    whole: false,
    reason: "the speed bound in km/h",
};

/// Step of the speed grid, m/s (`[sweep] speed_step_m_per_s`, `--speeds` STEP).
pub const SPEED_STEP_M_PER_S: Bound = Bound {
    name: "speed step",
    lo: 0.01,
    hi: 100.0,
    unit: "m/s",
    whole: false,
    reason: "a finer grid resolves nothing the resonance refinement (1 % of each predicted \
             resonance speed) does not",
};

/// Speeds of the grid FROM:TO:STEP, per bridge (before the proposed and refinement speeds).
pub const GRID_SPEEDS: Bound = Bound {
    name: "grid speeds",
    lo: 1.0,
    hi: 4000.0,
    unit: "",
    whole: true,
    reason: "a 0.05 m/s step over 0.5–200 m/s; the seed study has 55",
};

/// Time step, s (`[analysis] dt_s`, `simulate --dt`).
pub const DT_S: Bound = Bound {
    name: "time step",
    lo: 1e-6,
    hi: 0.05,
    unit: "s",
    whole: false,
    reason: "below 1 µs a 1.1 s record is over 10⁶ steps; 0.05 s is the integrator's bound \
             (Newmark::validate); accuracy is the crossing rule's business",
};

/// Elements of the beam the axles run on (span, plus both approaches when the inventory has
/// track classes), per bridge.
pub const ELEMENTS: Bound = Bound {
    name: "elements",
    lo: 2.0,
    hi: 10_000.0,
    unit: "",
    whole: true,
    reason: "the coupled solver's receptance table holds 32 B × nodes² (3.2 GB at 10,000 \
             elements); a 2,500 m running beam at 0.25 m, the finest mesh verified",
};

/// Coaches of one train, over all its entries.
pub const COACHES_PER_TRAIN: Bound = Bound {
    name: "coaches per train",
    lo: 1.0,
    hi: 100.0,
    unit: "",
    whole: true,
    reason: "a 100-coach train is 2.4 km and 400 axles; passenger trains run to about 26 \
             coaches (U). Per-step work and the histories grow with the coaches",
};

/// Axles of a train given as axle loads (`[[train]] axles = [...]`).
pub const AXLES_PER_TRAIN: Bound = Bound {
    name: "axles per train",
    lo: 1.0,
    hi: 2000.0,
    unit: "",
    whole: true,
    reason: "five times the 400 axles of a 100-coach train of four-axle coaches (the \
             coach bound); the moving-force run's work per step grows with the axles",
};

/// Trains of a sweep (`[sweep] trains = [...]`).
pub const TRAINS_PER_SWEEP: Bound = Bound {
    name: "trains per sweep",
    lo: 1.0,
    hi: 100.0,
    unit: "",
    whole: true,
    reason: "every train repeats the whole sweep; 100 is more than a line's rolling stock \
             classes (U)",
};

/// Irregularity seeds of a sweep (`[sweep] seeds`, as a count or the length of a list;
/// [`crate::model::inventory::MAX_SEEDS`]).
pub const SEEDS: Bound = Bound {
    name: "seeds",
    lo: 1.0,
    hi: 1000.0,
    unit: "",
    whole: true,
    reason: "every seed repeats every run (and every solution-check re-run), which the \
             resource estimate bounds; 1,000 realisations put a percentile or a \
             characteristic value within a few tenths of a percent of its limit",
};

/// `[assessment] speed_margin_factor`: the margin speed is the proposed (and the current)
/// speed times it, assessed like any other.
pub const SPEED_MARGIN_FACTOR: Bound = Bound {
    name: "speed margin factor",
    lo: 1.0,
    hi: 2.0,
    unit: "",
    whole: false,
    reason: "a factor on the line speed (EN 1991-2 6.4.6.2(1) checks to 1.2 × the maximum \
             line speed, V1); the margin speed itself must also lie in the speed bound",
};

/// `[assessment] speed_resolution_kmh`: bisection of the limit speed stops at it (or after
/// [`crate::assess::MAX_BISECTION_ROUNDS`] rounds).
pub const SPEED_RESOLUTION_KMH: Bound = Bound {
    name: "speed resolution",
    lo: 0.1,
    hi: 20.0,
    unit: "km/h",
    whole: false,
    reason: "below 0.1 km/h the rounds run out first (12 halvings of a 400 km/h bracket \
             reach 0.1 km/h); a permissible speed is posted in steps of 5 or 10 km/h (U)",
};

/// `[assessment] solution_check_tolerance`: the largest relative change of a governing
/// number under dt/2 and h/2.
pub const SOLUTION_CHECK_TOLERANCE: Bound = Bound {
    name: "solution check tolerance",
    lo: 1e-4,
    hi: 0.5,
    unit: "(relative change)",
    whole: false,
    reason: "below 1e-4 the rounding of the solver and the sampling of the peaks decide; a \
             change of 50 % is no longer a check",
};

/// Rule-set ids in one list (`[assessment]` or a bridge's `governing_rule_sets`,
/// `informative_rule_sets`, `--governing-rule-sets`, `--informative-rule-sets`).
pub const RULE_SETS: Bound = Bound {
    name: "rule sets per list",
    lo: 0.0,
    hi: 64.0,
    unit: "",
    whole: true,
    reason: "more than the tables of `codes/` (13); each id is 1–64 characters",
};

/// Files of the train library directory (`--trains DIR`, its `*.toml`).
pub const LIBRARY_FILES: Bound = Bound {
    name: "train library files",
    lo: 0.0,
    hi: 1000.0,
    unit: "",
    whole: true,
    reason: "every file is read and validated by every command that loads the library; \
             the shipped library has 2",
};

/// Size of one input file: the inventory and each train library file.
pub const INPUT_FILE_BYTES: Bound = Bound {
    name: "input file size",
    lo: 0.0,
    hi: 16_777_216.0,
    unit: "bytes",
    whole: true,
    reason: "16 MiB is a thousand times the seed inventory (10 kB) and ~100,000 bridges; \
             the whole file is read and parsed before validation",
};

/// Size of the train library directory's files together.
pub const LIBRARY_BYTES: Bound = Bound {
    name: "train library size",
    lo: 0.0,
    hi: 67_108_864.0,
    unit: "bytes",
    whole: true,
    reason: "64 MiB, the library is read whole by every command (the shipped one is 13 kB)",
};

/// Worker threads (`--jobs`).
pub const THREADS: Bound = Bound {
    name: "threads",
    lo: 1.0,
    hi: 1024.0,
    unit: "",
    whole: true,
    reason: "more than any one machine's cores; each thread reserves a stack and may hold a \
             run's histories",
};

/// Runs re-run by `verify --sample`.
pub const VERIFY_SAMPLE: Bound = Bound {
    name: "verify sample",
    lo: 0.0,
    hi: 100_000.0,
    unit: "",
    whole: true,
    reason: "more than the runs of any assessment it samples (the seed study has 2,100); \
             0 re-runs only the governing and proposed-speed runs",
};

/// Modes of `modes --count`.
pub const MODES: Bound = Bound {
    name: "modes",
    lo: 1.0,
    hi: 50.0,
    unit: "",
    whole: true,
    reason: "the engine reads modes 1–3; 50 reach 2,500·f1, far above every metric's band",
};

/// Every bound, in the order of `docs/limits.md`.
pub const ALL: [&Bound; 20] = [
    &SPEED_M_PER_S,
    &SPEED_KMH,
    &SPEED_STEP_M_PER_S,
    &GRID_SPEEDS,
    &DT_S,
    &ELEMENTS,
    &COACHES_PER_TRAIN,
    &AXLES_PER_TRAIN,
    &TRAINS_PER_SWEEP,
    &SEEDS,
    &SPEED_MARGIN_FACTOR,
    &SPEED_RESOLUTION_KMH,
    &SOLUTION_CHECK_TOLERANCE,
    &RULE_SETS,
    &LIBRARY_FILES,
    &INPUT_FILE_BYTES,
    &LIBRARY_BYTES,
    &THREADS,
    &VERIFY_SAMPLE,
    &MODES,
];

/// Fewest time steps in which an axle may cross the span. The record samples an axle's
/// position every `L/N`; near midspan the influence line of the midspan deflection is
/// `1 − 6ε² + 4ε³` of its peak at `ε` span lengths from the middle (from `δ = P·a·(3L² −
/// 4a²)/(48·EI)`), so the sampled quasi-static peak falls short by at most `1.5/N²` (ε ≤
/// 1/(2N)): 0.06 % at N = 50, a bias of 6e-4 on the impact factor. The seed spans at 1 ms
/// satisfy it up to 388 m/s. A crossing in one step reports no response and an impact factor
/// of −1 (issue 25).
pub const MIN_CROSSING_STEPS: f64 = 50.0;

/// Most time steps of one run. The seed study's longest run (2 m/s, 1 ms) has 166,000; this
/// allows it at a 30× finer step, or a 5 km crossing at 1 ms.
pub const MAX_STEPS_PER_RUN: usize = 5_000_000;

/// Most structural DOF × time steps of one run: 2 minutes at the benchmark's 0.012 µs per
/// DOF and step (5.5 µs per step at 444 DOFs, `docs/performance.md`), 9 minutes at the
/// 0.055 µs measured for a whole 2.4e6-step `simulate` with its metrics on the shared
/// machine. The 28-span viaduct of a later issue at 2 m/s needs ~3.4e9.
pub const MAX_DOF_STEPS_PER_RUN: f64 = 1e10;

/// Most structural DOF × time steps of a whole sweep (every run of every seed, track and
/// speed, the bisection probes and the solution check's re-runs): 33 hours on one thread at
/// the benchmark's 0.012 µs per DOF and step. The seed study needs ~1e11; a network beyond
/// the ceiling is sharded (`--shard K/N`: each shard is estimated alone).
pub const MAX_DOF_STEPS_PER_SWEEP: f64 = 1e13;

/// Ceiling of the estimated peak memory, bytes (8 GiB): within a 16 GB workstation with room
/// for the system. A larger inventory is sharded (`--shard`), a long run made coarser.
pub const MAX_MEMORY_BYTES: u64 = 8 << 30;

/// Bytes of the metrics' working memory per time step of a run: the frequency-domain
/// weighting filters hold zero-padded complex copies of one record (up to 4× its length,
/// 64 B per step each) and a few real ones. Measured: a 2-coach `simulate` of 2,419,700 steps
/// peaked at 981,368 kB resident, 405 B per step of which 120 are its histories; with this
/// constant the estimate is 440 B per step (`docs/limits.md`).
pub const METRICS_BYTES_PER_STEP: u64 = 320;

/// Why a request was refused before any work.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum BoundsError {
    /// A command-line value (or one read back from a results or partial file) is out of its
    /// bound.
    #[error("{option}: {problem}")]
    Option {
        /// The option (`--dt`, `--speeds FROM`, …) or field.
        option: String,
        /// What was expected and what was given.
        problem: OutOfRange,
    },
    /// A list given on the command line (or read back) is malformed: too long, an empty or
    /// overlong entry, an entry twice.
    #[error("{option}: {message}")]
    List {
        /// The option or field, with the entry's index where one is at fault.
        option: String,
        /// What is wrong.
        message: String,
    },
    /// The crossing rule ([`MIN_CROSSING_STEPS`]).
    #[error(
        "bridge {bridge}: at {speed_m_per_s} m/s ({origin}) an axle crosses the {span_m} m span \
         in {steps:.1} time steps of {dt_s} s; at least {MIN_CROSSING_STEPS} are needed \
         (speed ≤ {max_speed:.3} m/s at this time step, or a time step ≤ {max_dt:.3e} s at \
         this speed)"
    )]
    Crossing {
        /// Bridge id (quoted).
        bridge: String,
        /// Where the speed came from.
        origin: String,
        /// The speed.
        speed_m_per_s: f64,
        /// The span.
        span_m: f64,
        /// The time step.
        dt_s: f64,
        /// Steps per crossing.
        steps: f64,
        /// Largest speed the rule allows.
        max_speed: f64,
        /// Largest time step the rule allows.
        max_dt: f64,
    },
    /// The resource estimate exceeds a ceiling.
    #[error("refused before any run: {what}; the estimate: {estimate}")]
    Resources {
        /// Which ceiling, by how much, and what to change.
        what: String,
        /// The estimate.
        estimate: Box<Estimate>,
    },
}

/// The resource estimate of a sweep (or of one run).
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// Runs.
    pub runs: usize,
    /// The longest run: (bridge, track, speed m/s, steps).
    pub longest: (String, String, f64, usize),
    /// The largest run in DOF × steps: (bridge, track, DOFs, steps).
    pub heaviest: (String, String, usize, usize),
    /// Structural DOF × steps of every run together (the bisection probes and the solution
    /// check's re-runs counted at their longest).
    pub total_dof_steps: f64,
    /// Held through the sweep: the receptance tables (32 B × running-beam nodes²) and the
    /// banded matrices (M, C, K, the effective matrix, its factors and the fused M/C
    /// product, ten `n × 8` bands) of every (bridge, track) structure, and the irregularity
    /// profiles (40 B per 0.05 m sample), bytes.
    pub shared_bytes: u64,
    /// One run's histories (8 B × (steps + 1) × (3 + 6 per vehicle unit + one per deck node,
    /// the whole-deck acceleration record)) and metrics working memory
    /// ([`METRICS_BYTES_PER_STEP`]), the largest run, bytes.
    pub per_run_bytes: u64,
    /// The modal analysis of the largest deck (three `n × 4` bands and the Lanczos basis,
    /// 16 B × n × min(n, [`crate::fe::eigen::MAX_KRYLOV`])), bytes.
    pub modal_bytes: u64,
    /// Concurrent runs (threads, or 1).
    pub concurrent: usize,
    /// `shared + concurrent × max(per_run, modal)`, bytes.
    pub peak_bytes: u64,
}

impl fmt::Display for Estimate {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let gib = |b: u64| b as f64 / f64::from(1u32 << 30);
        write!(
            f,
            "{} runs, {:.2e} DOF·steps in all; longest {} steps (bridge {}, track {}, {} m/s); \
             heaviest {:.2e} DOF·steps ({} DOFs × {} steps, bridge {}, track {}); peak memory {:.2} GiB = {:.2} GiB held \
             through the sweep + {} × {:.2} GiB per run (modal analysis {:.2} GiB)",
            self.runs,
            self.total_dof_steps,
            self.longest.3,
            quote(&self.longest.0),
            quote(&self.longest.1),
            self.longest.2,
            self.heaviest.2 as f64 * self.heaviest.3 as f64,
            self.heaviest.2,
            self.heaviest.3,
            quote(&self.heaviest.0),
            quote(&self.heaviest.1),
            gib(self.peak_bytes),
            gib(self.shared_bytes),
            self.concurrent,
            gib(self.per_run_bytes),
            gib(self.modal_bytes),
        )
    }
}

/// How many runs of a sweep are held at once.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Concurrency {
    /// `assess` and `verify`: every (bridge, track) structure is held through the sweep, and
    /// `threads` runs go at once.
    Sweep {
        /// Worker threads.
        threads: usize,
    },
    /// `merge` (the reports' re-runs) and `simulate`: one structure and one run at a time.
    OneAtATime,
}

/// A string as it appears in a message: quoted, and cut to 64 characters with the length
/// stated, so that an error never echoes a megabyte-long value.
#[must_use]
pub fn quote(s: &str) -> String {
    const KEEP: usize = 64;
    let n = s.chars().count();
    if n <= KEEP {
        format!("{s:?}")
    } else {
        let head: String = s.chars().take(KEEP).collect();
        format!("{:?}… ({n} characters)", head)
    }
}

/// A list of ids as it appears in a message: at most 20, quoted with [`quote`].
#[must_use]
pub fn quote_list<'a>(ids: impl IntoIterator<Item = &'a str>) -> String {
    let ids: Vec<&str> = ids.into_iter().collect();
    let shown: Vec<String> = ids.iter().take(20).map(|s| quote(s)).collect();
    if ids.len() > 20 {
        format!("[{}, … {} more]", shown.join(", "), ids.len() - 20)
    } else {
        format!("[{}]", shown.join(", "))
    }
}

/// Checks a `FROM:TO:STEP` speed grid (`what` names where it came from, e.g. `--speeds`):
/// each part in its bound, FROM ≤ TO, and at most [`GRID_SPEEDS`] speeds.
///
/// # Errors
/// [`BoundsError::Option`] naming the part.
pub fn check_grid(what: &str, grid: (f64, f64, f64)) -> Result<(), BoundsError> {
    let (from, to, step) = grid;
    SPEED_M_PER_S.option(&format!("{what} FROM"), from)?;
    SPEED_M_PER_S.option(&format!("{what} TO"), to)?;
    SPEED_STEP_M_PER_S.option(&format!("{what} STEP"), step)?;
    if to < from {
        return Err(BoundsError::Option {
            option: format!("{what} TO"),
            problem: OutOfRange {
                expected: format!("a speed ≥ FROM ({from} m/s)"),
                got: number(to),
            },
        });
    }
    let count = grid_count(grid);
    GRID_SPEEDS
        .check_count(count as i128)
        .map_err(|e| BoundsError::Option {
            option: format!("{what} (FROM:TO:STEP {from}:{to}:{step})"),
            problem: OutOfRange {
                expected: format!("{} grid speeds", e.expected),
                got: e.got,
            },
        })?;
    Ok(())
}

/// Number of grid speeds of FROM:TO:STEP, as [`crate::assess::speed_list`] counts them.
#[must_use]
pub fn grid_count(grid: (f64, f64, f64)) -> usize {
    let (lo, hi, step) = grid;
    let n = ((hi - lo) / step + 1e-9).floor();
    if n.is_finite() && n >= 0.0 {
        (n as usize).saturating_add(1)
    } else {
        usize::MAX
    }
}

/// Checks a list of rule-set ids (an inventory's or a command line's): at most
/// [`RULE_SETS`] of them, each 1–64 characters, none twice. The error gives the index of the
/// offending id (None: the list) and the message, values cut with [`quote`].
///
/// # Errors
/// `(index, message)`.
pub fn check_rule_set_list<'a>(
    ids: impl IntoIterator<Item = &'a str>,
) -> Result<Vec<String>, (Option<usize>, String)> {
    let ids: Vec<&str> = ids.into_iter().collect();
    if let Err(e) = RULE_SETS.check_count(ids.len() as i128) {
        return Err((None, format!("the number of rule sets: {e}")));
    }
    let mut out: Vec<String> = Vec::with_capacity(ids.len());
    for (k, id) in ids.into_iter().enumerate() {
        if id.trim().is_empty() || id.chars().count() > 64 {
            return Err((
                Some(k),
                format!(
                    "expected rule-set ids (code ids or table file stems) of 1–64 characters, \
                     got {}",
                    quote(id)
                ),
            ));
        }
        if out.iter().any(|o| o == id) {
            return Err((Some(k), format!("rule set {} is listed twice", quote(id))));
        }
        out.push(id.to_string());
    }
    Ok(out)
}

/// [`check_rule_set_list`] for a command-line option (or a field read back from a results or
/// partial file): the error names it and the offending entry.
///
/// # Errors
/// [`BoundsError::List`].
pub fn rule_set_option(option: &str, ids: &[String]) -> Result<Vec<String>, BoundsError> {
    check_rule_set_list(ids.iter().map(String::as_str)).map_err(|(k, message)| BoundsError::List {
        option: match k {
            Some(k) => format!("{option}[{k}]"),
            None => option.to_string(),
        },
        message,
    })
}

/// The crossing rule for one bridge and speed.
///
/// # Errors
/// [`BoundsError::Crossing`].
pub fn check_crossing(
    bridge_id: &str,
    span_m: f64,
    speed_m_per_s: f64,
    dt_s: f64,
    origin: &str,
) -> Result<(), BoundsError> {
    let steps = span_m / (speed_m_per_s * dt_s);
    if steps >= MIN_CROSSING_STEPS {
        return Ok(());
    }
    Err(BoundsError::Crossing {
        bridge: quote(bridge_id),
        origin: origin.to_string(),
        speed_m_per_s,
        span_m,
        dt_s,
        steps,
        max_speed: span_m / (MIN_CROSSING_STEPS * dt_s),
        max_dt: span_m / (MIN_CROSSING_STEPS * speed_m_per_s),
    })
}

/// One structure of a sweep, as the estimate sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct StructureSize {
    /// Bridge id.
    pub bridge: String,
    /// Track class id or `none`.
    pub track: String,
    /// Span, m.
    pub span_m: f64,
    /// Length of the running beam, m.
    pub running_length_m: f64,
    /// Nodes of the running beam.
    pub running_nodes: usize,
    /// Structural DOFs.
    pub dofs: usize,
    /// Deck DOFs (the modal analysis).
    pub deck_dofs: usize,
    /// Deck nodes with a vertical DOF (the whole-deck record keeps an acceleration history
    /// of each).
    pub deck_nodes: usize,
    /// First natural frequency of the bare span, Hz.
    pub f1_hz: f64,
    /// The EN 1990 A2 deck filter's cut-off, Hz (the time-step rule).
    pub f_cut_hz: f64,
    /// The speeds run on it before bisection, m/s.
    pub speeds_m_per_s: Vec<f64>,
    /// Nodes of the running beam of the same structure at half the element length (the
    /// solution check's h/2 re-runs).
    pub fine_running_nodes: usize,
}

/// What the estimate needs of a sweep besides its structures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepSize {
    /// Time step, s: the upper bound `dt_max` of every run's step.
    pub dt_s: f64,
    /// Every run at `dt_s` (`[analysis] time_step = "fixed"`, and `simulate`); else the step
    /// of a run at speed v is `dt_s / k` ([`crate::solver::time_step_for`]).
    pub fixed_dt: bool,
    /// Shortest irregularity wavelength, m (None: smooth rail); enters the time-step rule.
    pub lambda_min_m: Option<f64>,
    /// First to last axle, m.
    pub axle_spread_m: f64,
    /// Whether the runs start their train on the lead-in of an irregular run (a coupled run
    /// over an irregularity; [`crate::solver::lead_in_m`], which grows with the speed): every
    /// run of such a sweep is that much longer.
    pub irregularity_lead_in: bool,
    /// Vehicle units with histories (coaches, or axles of the sprung-mass model; 0 for moving
    /// forces).
    pub units: usize,
    /// Whether the model builds the coupled system (and its receptance table).
    pub coupled: bool,
    /// Irregularity seeds per (track, speed); 0 for a smooth rail (one run).
    pub seeds: usize,
    /// Bisection rounds that may add a speed per bridge (each runs every track and seed):
    /// [`crate::assess::MAX_BISECTION_ROUNDS`] with refinement, else 0.
    pub bisection_rounds: usize,
    /// The solution check: up to [`SOLUTION_CHECK_CASES`] cases per bridge, each re-run for
    /// every seed with dt/2 (the divisor 2k, on the assessed structure) and with h/2 (the
    /// divisor k, on a structure of half the element length).
    pub solution_check: bool,
}

/// Most cases the solution check re-runs per bridge in one round: the governing case and the
/// worst case at the proposed speed (`check_cases` in `src/assess.rs`).
pub const SOLUTION_CHECK_CASES: usize = 2;

/// Most rounds of the solution check: a refined value can move the governing case to
/// another speed or track, which the next round checks (`assess`). Four rounds cover a
/// governing case that moves three times; the estimate counts every round.
pub const MAX_CHECK_ROUNDS: usize = 4;

/// The time-step divisor k of a run at `v` on `st` ([`crate::solver::time_step_for`]).
fn divisor(s: &SweepSize, st: &StructureSize, v: f64) -> u32 {
    if s.fixed_dt {
        1
    } else {
        crate::solver::time_step_for(s.dt_s, st.f_cut_hz, v, s.lambda_min_m).1
    }
}

/// The (speed, divisor) pairs whose runs bound every run on `st`: its listed speeds, and with
/// bisection, for every divisor the rule gives between the lowest and highest speed, a speed
/// at or below the lowest speed of that divisor (steps grow as the speed falls and as k
/// rises, so a run at any probe speed in the range is no longer than the pair's).
fn speed_cases(s: &SweepSize, st: &StructureSize) -> Vec<(f64, u32)> {
    let mut cases: Vec<(f64, u32)> = st
        .speeds_m_per_s
        .iter()
        .map(|&v| (v, divisor(s, st, v)))
        .collect();
    let lo = st
        .speeds_m_per_s
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let hi = st.speeds_m_per_s.iter().copied().fold(0.0, f64::max);
    if s.bisection_rounds > 0 && lo.is_finite() && hi > lo {
        let (k_lo, k_hi) = (divisor(s, st, lo), divisor(s, st, hi));
        for k in k_lo + 1..=k_hi {
            // Bisection for the lowest speed of divisor k: `a` stays below it (k(a) < k).
            let (mut a, mut b) = (lo, hi);
            for _ in 0..60 {
                let m = 0.5 * (a + b);
                if divisor(s, st, m) >= k {
                    b = m;
                } else {
                    a = m;
                }
            }
            cases.push((a, k));
        }
    }
    cases
}

/// The lead-in of a run at `v` on `st`, m ([`crate::solver::lead_in_m`]; the running beam
/// starts half its excess over the span before the entry bearing).
fn lead_of(s: &SweepSize, st: &StructureSize, v: f64) -> f64 {
    let x0 = -0.5 * (st.running_length_m - st.span_m).max(0.0);
    crate::solver::lead_in_m(true, s.irregularity_lead_in, x0, v)
}

/// Steps of a run at `v` with divisor `k` on `st`.
fn steps_of(s: &SweepSize, st: &StructureSize, v: f64, k: u32) -> usize {
    crate::solver::run_steps(
        (st.running_length_m + s.axle_spread_m + lead_of(s, st, v)) / v,
        st.f1_hz,
        s.dt_s / f64::from(k),
    )
}

/// Bytes of one run of `steps` steps: the midspan, vehicle and whole-deck histories and the
/// metrics' working memory.
fn run_bytes(s: &SweepSize, steps: usize, deck_nodes: usize) -> u64 {
    (steps as u64 + 1)
        .saturating_mul(8 * (3 + 6 * s.units as u64 + deck_nodes as u64) + METRICS_BYTES_PER_STEP)
}

/// Bytes a coupled system of a structure holds: its receptance table (32 B × running-beam
/// nodes²) and ten `n × 8` bands.
fn system_bytes(s: &SweepSize, running_nodes: usize, dofs: usize) -> u64 {
    let nn = running_nodes as u64;
    let table = if s.coupled { 32 * nn * nn } else { 0 };
    table + 10 * 8 * 8 * dofs as u64
}

/// Bytes of the modal analysis of a deck of `n` DOFs.
fn modal_bytes(n: usize) -> u64 {
    let n = n as u64;
    3 * 4 * 8 * n + 16 * n * n.min(crate::fe::eigen::MAX_KRYLOV as u64)
}

/// The resource estimate of a sweep over `structures` (see [`Estimate`] for the terms).
#[must_use]
pub fn estimate(s: &SweepSize, structures: &[StructureSize], conc: Concurrency) -> Estimate {
    let mut e = Estimate {
        runs: 0,
        longest: (String::new(), String::new(), 0.0, 0),
        heaviest: (String::new(), String::new(), 0, 0),
        total_dof_steps: 0.0,
        shared_bytes: 0,
        per_run_bytes: 0,
        modal_bytes: 0,
        concurrent: 1,
        peak_bytes: 0,
    };
    let seeds = s.seeds.max(1);
    let mut largest_structure = 0u64;
    // Per bridge: the solution check's extra systems, the largest over the bridge's tracks
    // (its cases are on at most SOLUTION_CHECK_CASES of them).
    let mut check_extra: Vec<(&str, u64, f64)> = Vec::new();
    for st in structures {
        let cases = speed_cases(s, st);
        let mut ks: Vec<u32> = cases.iter().map(|c| c.1).collect();
        ks.sort_unstable();
        ks.dedup();
        let systems = if s.coupled { ks.len().max(1) as u64 } else { 0 };
        let one_system = system_bytes(s, st.running_nodes, st.dofs);
        let profiles = if s.seeds > 0 {
            let v_max = st.speeds_m_per_s.iter().copied().fold(0.0, f64::max);
            let extent = st.running_length_m + lead_of(s, st, v_max) + 2.0 * s.axle_spread_m + 4.0;
            s.seeds as u64 * 40 * (extent / 0.05).ceil() as u64
        } else {
            0
        };
        let held = systems * one_system + 10 * 8 * 8 * st.dofs as u64 + profiles;
        e.shared_bytes = e.shared_bytes.saturating_add(held);
        largest_structure = largest_structure.max(held);
        e.modal_bytes = e.modal_bytes.max(modal_bytes(st.deck_dofs));
        e.runs += (st.speeds_m_per_s.len() + s.bisection_rounds) * seeds;

        // The listed speeds' runs, every seed.
        let dofs = st.dofs as f64;
        let listed = st.speeds_m_per_s.len();
        let work: f64 = cases[..listed]
            .iter()
            .map(|&(v, k)| dofs * steps_of(s, st, v, k) as f64)
            .sum();
        // (structure DOFs, deck nodes, speed, steps) of every run kind.
        let mut runs: Vec<(usize, usize, f64, usize)> = Vec::new();
        let (mut probe, mut check) = (0.0f64, 0.0f64);
        for &(v, k) in &cases {
            let base = steps_of(s, st, v, k);
            runs.push((st.dofs, st.deck_nodes, v, base));
            probe = probe.max(dofs * base as f64);
            if s.solution_check {
                // dt/2 and h/2, and at most once more each: dt/4 and h/4.
                let half_dt = steps_of(s, st, v, 2 * k);
                let quarter_dt = steps_of(s, st, v, 4 * k);
                runs.push((st.dofs, st.deck_nodes, v, half_dt));
                runs.push((2 * st.dofs, 2 * st.deck_nodes, v, base));
                runs.push((st.dofs, st.deck_nodes, v, quarter_dt));
                runs.push((4 * st.dofs, 4 * st.deck_nodes, v, base));
                check = check.max(dofs * (half_dt + quarter_dt) as f64 + 6.0 * dofs * base as f64);
            }
        }
        e.total_dof_steps += seeds as f64 * (work + s.bisection_rounds as f64 * probe);
        for (dofs, deck_nodes, v, steps) in runs {
            if steps > e.longest.3 {
                e.longest = (st.bridge.clone(), st.track.clone(), v, steps);
            }
            if steps as f64 * dofs as f64 > e.heaviest.2 as f64 * e.heaviest.3 as f64 {
                e.heaviest = (st.bridge.clone(), st.track.clone(), dofs, steps);
            }
            e.per_run_bytes = e.per_run_bytes.max(run_bytes(s, steps, deck_nodes));
        }
        if s.solution_check {
            e.modal_bytes = e.modal_bytes.max(modal_bytes(4 * st.deck_dofs));
            // dt/2 and dt/4 on this structure, h/2 and h/4: structures of twice and four
            // times the DOFs with their systems (the running beam gains the span's nodes once
            // and three times).
            let quarter_nodes = (3 * st.fine_running_nodes).saturating_sub(2 * st.running_nodes);
            let extra = SOLUTION_CHECK_CASES as u64
                * (2 * one_system
                    + system_bytes(s, st.fine_running_nodes, 2 * st.dofs)
                    + system_bytes(s, quarter_nodes, 4 * st.dofs)
                    + 10 * 8 * 8 * 6 * st.dofs as u64);
            match check_extra.iter_mut().find(|(b, _, _)| *b == st.bridge) {
                Some((_, x, w)) => {
                    *x = (*x).max(extra);
                    *w = w.max(check);
                }
                None => check_extra.push((&st.bridge, extra, check)),
            }
        }
    }
    if s.solution_check {
        // At most four refined runs per case and seed (dt/2, h/2, dt/4, h/4), in each of
        // at most MAX_CHECK_ROUNDS rounds.
        e.runs += check_extra.len() * SOLUTION_CHECK_CASES * MAX_CHECK_ROUNDS * seeds * 4;
        e.total_dof_steps += check_extra
            .iter()
            .map(|c| (SOLUTION_CHECK_CASES * MAX_CHECK_ROUNDS * seeds) as f64 * c.2)
            .sum::<f64>();
        let extra: u64 = check_extra.iter().map(|c| c.1).sum();
        e.shared_bytes = e.shared_bytes.saturating_add(extra);
        largest_structure += check_extra.iter().map(|c| c.1).max().unwrap_or(0);
    }
    e.concurrent = match conc {
        Concurrency::Sweep { threads } => threads.clamp(1, e.runs.max(1)),
        Concurrency::OneAtATime => {
            e.shared_bytes = largest_structure;
            1
        }
    };
    e.peak_bytes = e
        .shared_bytes
        .saturating_add((e.concurrent as u64).saturating_mul(e.per_run_bytes.max(e.modal_bytes)));
    e
}

impl Estimate {
    /// Checks the estimate against the ceilings.
    ///
    /// # Errors
    /// [`BoundsError::Resources`] naming the ceiling exceeded and what to change.
    pub fn check(self) -> Result<Estimate, BoundsError> {
        let what = if self.longest.3 > MAX_STEPS_PER_RUN {
            Some(format!(
                "a run of {} time steps exceeds the ceiling of {MAX_STEPS_PER_RUN} steps per run \
                 (a larger time step, a higher lowest speed, or shorter approaches)",
                self.longest.3
            ))
        } else if self.heaviest.2 as f64 * self.heaviest.3 as f64 > MAX_DOF_STEPS_PER_RUN {
            Some(format!(
                "a run of {:.2e} DOF·steps exceeds the ceiling of {MAX_DOF_STEPS_PER_RUN:e} \
                 (coarser elements, a larger time step or a higher lowest speed)",
                self.heaviest.2 as f64 * self.heaviest.3 as f64
            ))
        } else if self.total_dof_steps > MAX_DOF_STEPS_PER_SWEEP {
            Some(format!(
                "the sweep's {:.2e} DOF·steps exceed the ceiling of {MAX_DOF_STEPS_PER_SWEEP:e} \
                 (fewer seeds, speeds or tracks, or fewer bridges per run with --shard)",
                self.total_dof_steps
            ))
        } else if self.peak_bytes > MAX_MEMORY_BYTES {
            Some(format!(
                "the estimated peak memory of {:.2} GiB exceeds the ceiling of {} GiB (fewer \
                 threads with --jobs, fewer bridges per run with --shard, coarser elements, \
                 or a larger time step)",
                self.peak_bytes as f64 / f64::from(1u32 << 30),
                MAX_MEMORY_BYTES >> 30
            ))
        } else {
            None
        };
        match what {
            Some(what) => Err(BoundsError::Resources {
                what,
                estimate: Box::new(self),
            }),
            None => Ok(self),
        }
    }
}

/// The structures and sizes of a sweep [`crate::assess::assess`] would run, from its outline.
#[must_use]
pub fn sweep_sizes(
    inv: &Inventory,
    outline: &SweepOutline,
    overrides: &Overrides,
) -> (SweepSize, Vec<StructureSize>) {
    let sw = &inv.sweep;
    let tracks = overrides
        .tracks
        .clone()
        .unwrap_or_else(|| sw.tracks.clone());
    let train = crate::simulate::pick_train(inv, sw.train.as_deref()).ok();
    let coaches = train.map_or(0, |t| t.coaches.iter().map(|c| c.count).sum());
    let units = match sw.model.as_str() {
        "moving-force" => 0,
        "sprung-mass" => outline.axles,
        _ => coaches,
    };
    let coupled = sw.model != "moving-force";
    let irregular = outline.lambda_min_m.is_some();
    let size = SweepSize {
        dt_s: outline.dt_s,
        fixed_dt: outline.fixed_dt,
        lambda_min_m: outline.lambda_min_m,
        axle_spread_m: outline.axle_spread_m,
        irregularity_lead_in: coupled && irregular,
        units,
        coupled,
        seeds: if irregular { outline.seeds } else { 0 },
        bisection_rounds: if outline.refine {
            crate::assess::MAX_BISECTION_ROUNDS
        } else {
            0
        },
        solution_check: outline.solution_check,
    };
    let mut structures = Vec::new();
    for bo in &outline.bridges {
        let Some(b) = inv.bridge(&bo.id) else {
            continue;
        };
        let deck_nodes = crate::fe::running_nodes(b, false, 0.0);
        let fine = crate::model::Bridge {
            element_length_m: 0.5 * b.element_length_m,
            ..b.clone()
        };
        for (t, &(len, dofs)) in tracks.iter().zip(&bo.structures) {
            let with_track = inv.track(t).is_some();
            let approach = inv.analysis.approach_length_m;
            structures.push(StructureSize {
                bridge: b.id.clone(),
                track: t.clone(),
                span_m: b.span_m,
                running_length_m: len,
                running_nodes: crate::fe::running_nodes(b, with_track, approach),
                dofs,
                deck_dofs: 2 * deck_nodes - 2,
                deck_nodes: deck_nodes - 2,
                f1_hz: bo.f1_hz,
                f_cut_hz: bo.f_cut_hz,
                speeds_m_per_s: bo.speeds_m_per_s.clone(),
                fine_running_nodes: crate::fe::running_nodes(&fine, with_track, approach),
            });
        }
    }
    (size, structures)
}

/// Where a speed of a bridge's sweep comes from, for a message: the proposed or current
/// speed, either times `[assessment] speed_margin_factor`, or the grid.
fn speed_origin(inv: &Inventory, b: &crate::model::Bridge, v: f64, grid_origin: &str) -> String {
    let q = |x: f64| crate::compliance::quantise(x);
    let margin = inv.assessment.speed_margin_factor;
    let (proposed, pkey) = match b.proposed_speed_kmh {
        Some(p) => (Some(p), "the bridge's proposed_speed_kmh"),
        None => (inv.sweep.proposed_speed_kmh, "[sweep] proposed_speed_kmh"),
    };
    let mut named = Vec::new();
    if let Some(p) = proposed {
        named.push((p / 3.6, pkey.to_string()));
        named.push((
            p / 3.6 * margin,
            format!("{pkey} × [assessment] speed_margin_factor = {margin}"),
        ));
    }
    if let Some(c) = b.current_speed_kmh {
        named.push((c / 3.6, "the bridge's current_speed_kmh".to_string()));
        named.push((
            c / 3.6 * margin,
            format!("the bridge's current_speed_kmh × [assessment] speed_margin_factor = {margin}"),
        ));
    }
    named
        .into_iter()
        .find(|(x, _)| q(*x) == v)
        .map_or_else(|| grid_origin.to_string(), |(_, k)| k)
}

/// Every check of a sweep before its first run: every speed it assesses (the grid, the
/// proposed and current speeds and their margin speeds) within [`SPEED_M_PER_S`], the
/// crossing rule at each bridge's highest speed (at that speed's own time step;
/// `grid_origin` names where the grid came from, e.g. `--speeds TO` or
/// `[sweep] speed_max_m_per_s`), then the estimate against the ceilings.
///
/// # Errors
/// [`BoundsError::Option`], [`BoundsError::Crossing`] or [`BoundsError::Resources`].
pub fn check_sweep(
    inv: &Inventory,
    outline: &SweepOutline,
    overrides: &Overrides,
    grid_origin: &str,
    conc: Concurrency,
) -> Result<Estimate, BoundsError> {
    let (size, structures) = sweep_sizes(inv, outline, overrides);
    for bo in &outline.bridges {
        let Some(b) = inv.bridge(&bo.id) else {
            continue;
        };
        for &v in &bo.speeds_m_per_s {
            if let Err(problem) = SPEED_M_PER_S.check(v) {
                return Err(BoundsError::Option {
                    option: format!(
                        "bridge {}: the speed from {}",
                        quote(&b.id),
                        speed_origin(inv, b, v, grid_origin)
                    ),
                    problem,
                });
            }
        }
        let Some(&top) = bo.speeds_m_per_s.iter().max_by(|a, c| a.total_cmp(c)) else {
            continue;
        };
        let dt = match structures.iter().find(|s| s.bridge == b.id) {
            Some(st) => size.dt_s / f64::from(divisor(&size, st, top)),
            None => size.dt_s,
        };
        let origin = speed_origin(inv, b, top, grid_origin);
        check_crossing(&b.id, b.span_m, top, dt, &origin)?;
    }
    estimate(&size, &structures, conc).check()
}

/// The checks of one run (`simulate`): the crossing rule and the estimate.
///
/// # Errors
/// [`BoundsError::Crossing`] or [`BoundsError::Resources`].
pub fn check_run(
    size: &SweepSize,
    structure: &StructureSize,
    speed_origin: &str,
) -> Result<Estimate, BoundsError> {
    for &v in &structure.speeds_m_per_s {
        check_crossing(
            &structure.bridge,
            structure.span_m,
            v,
            size.dt_s / f64::from(divisor(size, structure, v)),
            speed_origin,
        )?;
    }
    estimate(
        size,
        std::slice::from_ref(structure),
        Concurrency::OneAtATime,
    )
    .check()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_message_shape_for_every_bound() {
        let e = DT_S.option("--dt", 0.0).unwrap_err();
        assert_eq!(
            e.to_string(),
            "--dt: expected a finite number in [1e-6, 0.05] s, got 0"
        );
        let e = SEEDS.check_count(1001).unwrap_err();
        assert_eq!(
            e.to_string(),
            "expected a whole number in [1, 1000], got 1001"
        );
        for x in [f64::NAN, f64::INFINITY, -f64::INFINITY, 1e300, -0.0] {
            assert!(SPEED_M_PER_S.check(x).is_err(), "{x}");
        }
        assert_eq!(SPEED_M_PER_S.check(0.5), Ok(0.5));
        assert!(THREADS.check(2.5).is_err());
    }

    #[test]
    fn long_strings_are_cut_in_messages() {
        let long = "x".repeat(1 << 20);
        let q = quote(&long);
        assert!(q.len() < 100 && q.ends_with("(1048576 characters)"), "{q}");
        assert_eq!(quote("B1"), "\"B1\"");
        let many: Vec<String> = (0..50).map(|i| format!("b{i}")).collect();
        let l = quote_list(many.iter().map(String::as_str));
        assert!(l.ends_with("… 30 more]"), "{l}");
    }

    #[test]
    fn grid_checks_each_part_and_the_count() {
        assert!(check_grid("--speeds", (2.0, 110.0, 2.0)).is_ok());
        let e = check_grid("--speeds", (1e-300, 110.0, 2.0)).unwrap_err();
        assert!(e.to_string().starts_with("--speeds FROM: expected"), "{e}");
        let e = check_grid("--speeds", (2.0, f64::INFINITY, 2.0)).unwrap_err();
        assert!(e.to_string().starts_with("--speeds TO:"), "{e}");
        let e = check_grid("--speeds", (2.0, 110.0, f64::NAN)).unwrap_err();
        assert!(e.to_string().contains("got NaN"), "{e}");
        let e = check_grid("--speeds", (0.5, 200.0, 0.01)).unwrap_err();
        assert!(e.to_string().contains("19951"), "{e}");
        let e = check_grid("--speeds", (100.0, 50.0, 1.0)).unwrap_err();
        assert!(e.to_string().contains("≥ FROM"), "{e}");
    }

    #[test]
    fn crossing_rule_at_its_boundary() {
        // 19.4 m at 1 ms: 388 m/s allowed.
        assert!(check_crossing("B", 19.4, 200.0, 1e-3, "x").is_ok());
        assert!(check_crossing("B", 19.4, 380.0, 1e-3, "x").is_ok());
        assert!(check_crossing("B", 19.4, 400.0, 1e-3, "x").is_err());
        let e = check_crossing("B", 19.4, 200.0, 0.05, "--speed").unwrap_err();
        assert!(e.to_string().contains("in 1.9 time steps"), "{e}");
    }
}
