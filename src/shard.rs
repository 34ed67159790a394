//! Sharding an assessment over many machines, and merging the pieces back into the results a
//! single-machine run gives.
//!
//! spancheck schedules nothing itself. An existing engine — a Slurm job array, a Kubernetes
//! Indexed Job, GNU parallel over ssh — starts `spancheck assess --shard K/N` N times on
//! shared storage, then `spancheck merge` once (`docs/scale-out.md`). This module holds what
//! those two commands need; it prints nothing.
//!
//! ## Steps
//! 1. [`ShardSpec::parse`] reads `K/N`, or `auto/N` with K from the engine's environment.
//! 2. [`plan`] estimates each bridge's cost with a [`CostModel`] over the
//!    [`SweepOutline`] and assigns bridges to shards, longest first, each to the currently
//!    lightest shard ([`assign`]). The assignment depends only on the inventory, the sweep
//!    settings and this build, so every shard computes the same one without talking to the
//!    others.
//! 3. Each shard assesses its bridges and writes a [`Partial`]: its results plus the shard
//!    number, the bridges it holds, the assignment rule, the sweep overrides and the
//!    manifest (inventory and rule-table SHA-256).
//! 4. [`read_partials`], [`check_set`], [`locate_inputs`] and [`merge`] refuse anything but a
//!    complete, consistent, current set and concatenate the bridges in inventory order.
//!
//! ## Why the merge is exact
//! A bridge's result depends only on that bridge and the sweep settings: its structures,
//! irregularity profiles, runs and verdicts are built per bridge ([`crate::assess`]), and the
//! runs are collected in grid order whatever the thread count. Floats survive the partial file
//! exactly (serde_json's `float_roundtrip`). So the merged [`AssessResults`], written by the
//! same code, is byte for byte the single-machine one — as long as the shards' manifests agree,
//! which [`check_set`] enforces (dates excepted; the merged date is the latest shard's, see
//! [`merge`]).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::assess::{AssessResults, BridgeOutline, BridgeResult, Overrides, SweepOutline};
use crate::manifest::{sha256_file, HashedFile};
use crate::model::Inventory;

/// Version of the partial-file layout ([`Partial`]).
pub const PARTIAL_SCHEMA_VERSION: u32 = 1;

/// Name of the rule that assigns bridges to shards: longest-processing-time-first over the
/// [`CostModel::MEASURED`] estimate. Changing the rule or the model's constants changes which
/// bridge goes where, so it changes this name too, and partial files of different rules are
/// never merged.
pub const ASSIGNMENT_RULE: &str = "lpt-v1";

/// Environment variable of a Slurm job-array task (`sbatch --array=1-N`).
pub const SLURM_ENV: &str = "SLURM_ARRAY_TASK_ID";
/// Environment variable of a Kubernetes Indexed Job pod (0-based).
pub const KUBERNETES_ENV: &str = "JOB_COMPLETION_INDEX";

/// Why a shard request or a set of partial files was refused.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ShardError {
    /// `--shard` is malformed or out of range.
    #[error("--shard {given}: {message}")]
    Spec {
        /// What was given.
        given: String,
        /// What is wrong and what is expected.
        message: String,
    },
    /// A file or directory could not be read.
    #[error("failed to {action} {}", .path.display())]
    Io {
        /// "read", "list", …
        action: &'static str,
        /// The file or directory.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// None of the directories holds a partial file.
    #[error("no partial results (results.shard-K-of-N.json) in {}", list_paths(.dirs))]
    NoPartials {
        /// The directories searched.
        dirs: Vec<PathBuf>,
    },
    /// A partial file does not parse: truncated (a crash while it was written by something
    /// other than spancheck's atomic writer) or not a partial file at all.
    #[error("{}: not a complete partial results file ({cause}); re-run that shard", .path.display())]
    Unreadable {
        /// The file.
        path: PathBuf,
        /// The parser's message.
        cause: String,
    },
    /// A partial file of another layout version.
    #[error(
        "{}: partial_schema_version {found}, this spancheck reads {PARTIAL_SCHEMA_VERSION}; \
         re-run the shards with this build",
        .path.display()
    )]
    Version {
        /// The file.
        path: PathBuf,
        /// Its version.
        found: u32,
    },
    /// A partial file whose results are of a schema this build does not read.
    #[error(
        "{}: results.schema_version {found}, this spancheck reads {}; re-run the shards with \
         this build",
        .path.display(),
        crate::assess::SCHEMA_VERSION
    )]
    ResultsVersion {
        /// The file.
        path: PathBuf,
        /// Its results' schema version.
        found: u32,
    },
    /// A number the merge would re-run with (for the reports) is out of its bound.
    #[error("{}: {problem}", .path.display())]
    Bounds {
        /// The file.
        path: PathBuf,
        /// Which number and its bound.
        problem: Box<crate::bounds::BoundsError>,
    },
    /// The file name and the contents disagree about which shard it is.
    #[error(
        "{}: the name says shard {name_index} of {name_count}, the contents shard {index} of \
         {count}; was it renamed?",
        .path.display()
    )]
    NameMismatch {
        /// The file.
        path: PathBuf,
        /// K of the name.
        name_index: usize,
        /// N of the name.
        name_count: usize,
        /// K of the contents.
        index: usize,
        /// N of the contents.
        count: usize,
    },
    /// A partial file contradicts itself.
    #[error("{}: {message}", .path.display())]
    Inconsistent {
        /// The file.
        path: PathBuf,
        /// What disagrees.
        message: String,
    },
    /// Two partial files come from different runs: different inputs, settings, shard count or
    /// build.
    #[error(
        "{}: {field} is {found}, but {} has {expected}: the partial files come from different \
         runs; remove the stale one or re-run its shard",
        .path.display(), .reference.display()
    )]
    Mismatch {
        /// The file that differs.
        path: PathBuf,
        /// Dotted key of the first difference, e.g. `results.settings.speed_max_m_per_s`.
        field: String,
        /// Its value there (JSON).
        found: String,
        /// The file it was compared with.
        reference: PathBuf,
        /// The value there (JSON).
        expected: String,
    },
    /// The same shard appears more than once.
    #[error("shard {index} of {count} is given more than once: {}", list_paths(.paths))]
    DuplicateShard {
        /// K.
        index: usize,
        /// N.
        count: usize,
        /// Every file holding it.
        paths: Vec<PathBuf>,
    },
    /// Shards are missing.
    #[error(
        "missing {}: not in the directories given (not run yet, or it crashed before writing \
         its partial file)",
        .missing.iter().map(|k| Partial::file_name(*k, *.count)).collect::<Vec<_>>().join(", ")
    )]
    MissingShards {
        /// N.
        count: usize,
        /// The missing K.
        missing: Vec<usize>,
    },
    /// An input of the shards has changed since they ran.
    #[error(
        "{} changed since the shards ran: its SHA-256 is now {now}, the partial files record \
         {recorded} for {recorded_path}; re-run the shards on the current file",
        .path.display()
    )]
    Stale {
        /// The file as read now.
        path: PathBuf,
        /// The path the shards recorded.
        recorded_path: String,
        /// The SHA-256 they recorded.
        recorded: String,
        /// The SHA-256 now.
        now: String,
    },
    /// The partial files do not hold every bridge of the inventory exactly once.
    #[error("the partial files do not cover {} exactly once: {}", .inventory.display(), coverage(.missing, .duplicated, .unknown))]
    Coverage {
        /// The inventory.
        inventory: PathBuf,
        /// Bridges no partial holds.
        missing: Vec<String>,
        /// Bridges held by more than one partial, with the files.
        duplicated: Vec<(String, Vec<PathBuf>)>,
        /// Bridges held that the inventory does not list.
        unknown: Vec<String>,
    },
}

fn list_paths(p: &[PathBuf]) -> String {
    p.iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

fn coverage(
    missing: &[String],
    duplicated: &[(String, Vec<PathBuf>)],
    unknown: &[String],
) -> String {
    let mut parts = Vec::new();
    if !missing.is_empty() {
        parts.push(format!("missing {}", missing.join(", ")));
    }
    for (id, files) in duplicated {
        parts.push(format!("{id} is held by {}", list_paths(files)));
    }
    if !unknown.is_empty() {
        parts.push(format!("not in the inventory: {}", unknown.join(", ")));
    }
    parts.join("; ")
}

/// Which shard to run: K of N, K from 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ShardSpec {
    /// K, 1 ≤ K ≤ N.
    pub index: usize,
    /// N ≥ 1.
    pub count: usize,
}

impl ShardSpec {
    /// Parses `K/N`, or `auto/N` with K from `SLURM_ARRAY_TASK_ID` (taken as K, so submit
    /// the array as `--array=1-N`) or else `JOB_COMPLETION_INDEX` (0-based, so K is it plus
    /// one). `env` looks a variable up (`|k| std::env::var(k).ok()`).
    ///
    /// # Errors
    /// [`ShardError::Spec`] for anything but 1 ≤ K ≤ N, naming where K came from.
    pub fn parse(
        text: &str,
        env: &dyn Fn(&str) -> Option<String>,
    ) -> Result<ShardSpec, ShardError> {
        let bad = |message: String| ShardError::Spec {
            given: text.to_string(),
            message,
        };
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| bad("expected K/N (K from 1) or auto/N".into()))?;
        let count: usize = n
            .trim()
            .parse()
            .ok()
            .filter(|&n| n >= 1)
            .ok_or_else(|| bad(format!("N must be a whole number ≥ 1, got {n:?}")))?;
        let (index, from) = if k.trim() == "auto" {
            let (raw, var, offset) = if let Some(v) = env(SLURM_ENV) {
                (v, SLURM_ENV, 0)
            } else if let Some(v) = env(KUBERNETES_ENV) {
                (v, KUBERNETES_ENV, 1)
            } else {
                return Err(bad(format!(
                    "auto needs {SLURM_ENV} (Slurm job array) or {KUBERNETES_ENV} \
                     (Kubernetes Indexed Job); neither is set"
                )));
            };
            let i: usize = raw
                .trim()
                .parse()
                .map_err(|_| bad(format!("{var}={raw:?} is not a whole number")))?;
            (i + offset, format!(" (from {var}={raw})"))
        } else {
            let i = k
                .trim()
                .parse()
                .map_err(|_| bad(format!("K must be a whole number or auto, got {k:?}")))?;
            (i, String::new())
        };
        if index == 0 || index > count {
            let hint = if from.contains(SLURM_ENV) {
                "; submit the array as --array=1-N"
            } else {
                ""
            };
            return Err(bad(format!(
                "K{from} must be in 1..={count}, got {index}{hint}"
            )));
        }
        Ok(ShardSpec { index, count })
    }
}

/// Estimated run time of a sweep: every run costs its time steps times a per-step cost that
/// grows with the structure's degrees of freedom. Fitted to timings on this project's 2-core
/// machine (`docs/scale-out.md`, "Cost model"); only ratios matter for balancing, the absolute
/// seconds size the job.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostModel {
    /// Seconds per time step that do not depend on the structure (wheels, vehicles, metrics).
    pub step_s: f64,
    /// Seconds per time step and structural degree of freedom (banded solves and products).
    pub step_dof_s: f64,
}

impl CostModel {
    /// The constants measured for `docs/scale-out.md`: CPU seconds of the 14 bridges of
    /// `bridges/illustrative-network.toml` one at a time, three speed sets, one thread,
    /// release build, LHB-8 train on track R2; least squares in relative error (rms 14 %).
    pub const MEASURED: CostModel = CostModel {
        step_s: 10.4e-6,
        step_dof_s: 0.063e-6,
    };

    /// Time steps of one run over a running beam of `beam_length_m` at `speed_m_per_s`, as
    /// the solver counts them ([`crate::solver::run_steps`]).
    #[must_use]
    pub fn steps(
        o: &SweepOutline,
        b: &BridgeOutline,
        beam_length_m: f64,
        speed_m_per_s: f64,
    ) -> usize {
        crate::solver::run_steps(
            (beam_length_m + o.axle_spread_m) / speed_m_per_s,
            b.f1_hz,
            o.dt_s,
        )
    }

    /// Estimated seconds of one run of `steps` time steps on a structure of `dofs` degrees of
    /// freedom, on one thread.
    #[must_use]
    pub fn run_s(&self, steps: usize, dofs: usize) -> f64 {
        steps as f64 * (self.step_s + self.step_dof_s * dofs as f64)
    }

    /// Estimated seconds of one bridge's sweep on one thread.
    #[must_use]
    pub fn bridge_s(&self, o: &SweepOutline, b: &BridgeOutline) -> f64 {
        let mut t = 0.0;
        for &(length, dofs) in &b.structures {
            for &v in &b.speeds_m_per_s {
                t += self.run_s(Self::steps(o, b, length, v), dofs);
            }
        }
        t * o.seeds as f64
    }
}

/// One shard's share of the inventory.
#[derive(Debug, Clone, PartialEq)]
pub struct ShardPlan {
    /// Its bridges, inventory order.
    pub bridges: Vec<String>,
    /// Estimated seconds on one thread ([`CostModel`]).
    pub estimated_cost_s: f64,
}

/// Assigns items of integer `weights` to `count` bins: heaviest first (ties: lower index first),
/// each to the currently lightest bin (ties: lower bin). Returns the bin of each item. Integer
/// weights keep the sums exact, so the result is the same on every machine.
///
/// This is Graham's LPT rule: the heaviest bin is at most 4/3 − 1/(3·count) times the optimum.
#[must_use]
pub fn assign(weights: &[u64], count: usize) -> Vec<usize> {
    let count = count.max(1);
    let mut order: Vec<usize> = (0..weights.len()).collect();
    order.sort_by(|&a, &b| weights[b].cmp(&weights[a]).then(a.cmp(&b)));
    let mut load = vec![0u64; count];
    let mut bin = vec![0; weights.len()];
    for i in order {
        let k = (0..count).min_by_key(|&k| (load[k], k)).unwrap_or(0);
        load[k] += weights[i];
        bin[i] = k;
    }
    bin
}

/// Splits a sweep into `count` shards balanced by `model` (see the module docs); element
/// K − 1 is shard K. A shard may be empty when there are more shards than bridges.
#[must_use]
pub fn plan(outline: &SweepOutline, count: usize, model: &CostModel) -> Vec<ShardPlan> {
    let costs: Vec<f64> = outline
        .bridges
        .iter()
        .map(|b| model.bridge_s(outline, b))
        .collect();
    // Microseconds: fine enough to order any two real bridges, coarse enough to be exact.
    let weights: Vec<u64> = costs.iter().map(|c| (c * 1e6).round() as u64).collect();
    let bins = assign(&weights, count);
    let mut plans = vec![
        ShardPlan {
            bridges: Vec::new(),
            estimated_cost_s: 0.0,
        };
        count.max(1)
    ];
    for ((b, &k), c) in outline.bridges.iter().zip(&bins).zip(&costs) {
        plans[k].bridges.push(b.id.clone());
        plans[k].estimated_cost_s += c;
    }
    plans
}

/// Which shard a partial file is and what it holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardInfo {
    /// K.
    pub index: usize,
    /// N.
    pub count: usize,
    /// [`ASSIGNMENT_RULE`] of the build that wrote it.
    pub assignment: String,
    /// The bridges it holds, inventory order.
    pub bridges: Vec<String>,
    /// Estimated seconds on one thread ([`CostModel::MEASURED`]).
    pub estimated_cost_s: f64,
    /// Measured wall time of the shard's assessment, s.
    pub elapsed_s: f64,
    /// Worker threads it ran with.
    pub threads: usize,
}

/// A shard's partial results file, `results.shard-K-of-N.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Partial {
    /// [`PARTIAL_SCHEMA_VERSION`].
    pub partial_schema_version: u32,
    /// Which shard.
    pub shard: ShardInfo,
    /// The rule-table directory as given (the manifest hashes the tables in it).
    pub codes_dir: String,
    /// The sweep overrides of the command line.
    pub overrides: Overrides,
    /// The results of its bridges, with the manifest (inventory and rule-table SHA-256) and
    /// the settings.
    pub results: AssessResults,
}

#[derive(Deserialize)]
struct VersionProbe {
    partial_schema_version: Option<u32>,
    results: Option<ResultsProbe>,
}

#[derive(Deserialize)]
struct ResultsProbe {
    schema_version: Option<u32>,
}

impl Partial {
    /// `results.shard-K-of-N.json`.
    #[must_use]
    pub fn file_name(index: usize, count: usize) -> String {
        format!("results.shard-{index}-of-{count}.json")
    }

    /// K and N of a partial file's name; `None` for any other name (temporary files
    /// included).
    #[must_use]
    pub fn parse_file_name(name: &str) -> Option<(usize, usize)> {
        let (k, n) = name
            .strip_prefix("results.shard-")?
            .strip_suffix(".json")?
            .split_once("-of-")?;
        let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
        if !(digits(k) && digits(n)) {
            return None;
        }
        Some((k.parse().ok()?, n.parse().ok()?))
    }

    /// Reads and parses one partial file.
    ///
    /// # Errors
    /// [`ShardError::Io`], [`ShardError::Unreadable`] (truncated or malformed) or
    /// [`ShardError::Version`].
    pub fn read(path: &Path) -> Result<Partial, ShardError> {
        let text = std::fs::read_to_string(path).map_err(|source| ShardError::Io {
            action: "read",
            path: path.to_owned(),
            source,
        })?;
        match serde_json::from_str::<Partial>(&text) {
            Ok(p) if p.partial_schema_version != PARTIAL_SCHEMA_VERSION => {
                Err(ShardError::Version {
                    path: path.to_owned(),
                    found: p.partial_schema_version,
                })
            }
            Ok(p) if p.results.schema_version != crate::assess::SCHEMA_VERSION => {
                Err(ShardError::ResultsVersion {
                    path: path.to_owned(),
                    found: p.results.schema_version,
                })
            }
            Ok(p) => {
                check_numbers(&p.overrides, &p.results).map_err(|problem| ShardError::Bounds {
                    path: path.to_owned(),
                    problem: Box::new(problem),
                })?;
                Ok(p)
            }
            Err(e) => Err(match serde_json::from_str::<VersionProbe>(&text) {
                Ok(VersionProbe {
                    partial_schema_version: Some(v),
                    ..
                }) if v != PARTIAL_SCHEMA_VERSION => ShardError::Version {
                    path: path.to_owned(),
                    found: v,
                },
                Ok(VersionProbe {
                    results:
                        Some(ResultsProbe {
                            schema_version: Some(v),
                        }),
                    ..
                }) if v != crate::assess::SCHEMA_VERSION => ShardError::ResultsVersion {
                    path: path.to_owned(),
                    found: v,
                },
                _ => ShardError::Unreadable {
                    path: path.to_owned(),
                    cause: if e.is_eof() {
                        format!("truncated: {e}")
                    } else {
                        e.to_string()
                    },
                },
            }),
        }
    }
}

/// Checks the numbers a re-run of these results would use (by `verify`, or by the reports of
/// a `merge`): the speed grid of the overrides and the speed of every stored run, against
/// [`crate::bounds`].
///
/// # Errors
/// [`crate::bounds::BoundsError::Option`] naming the field.
pub fn check_numbers(
    overrides: &Overrides,
    results: &AssessResults,
) -> Result<(), crate::bounds::BoundsError> {
    if let Some(g) = overrides.speeds_m_per_s {
        crate::bounds::check_grid("overrides.speeds_m_per_s", g)?;
    }
    for (field, list) in [
        (
            "overrides.governing_rule_sets",
            &overrides.governing_rule_sets,
        ),
        (
            "overrides.informative_rule_sets",
            &overrides.informative_rule_sets,
        ),
    ] {
        if let Some(l) = list {
            crate::bounds::rule_set_option(field, l)?;
        }
    }
    for (bi, b) in results.bridges.iter().enumerate() {
        for (ri, r) in b.runs.iter().enumerate() {
            crate::bounds::SPEED_M_PER_S.option(
                &format!("results.bridges[{bi}].runs[{ri}].speed_m_per_s"),
                r.speed_m_per_s,
            )?;
        }
    }
    Ok(())
}

/// Reads every partial file (`results.shard-K-of-N.json`) of the directories, each directory
/// once, in name order. Other files — temporary files of a shard still writing, CSVs, a
/// `results.json` — are ignored.
///
/// # Errors
/// A directory or file cannot be read or parsed, or no directory holds a partial file.
pub fn read_partials(dirs: &[PathBuf]) -> Result<Vec<(PathBuf, Partial)>, ShardError> {
    let mut seen = Vec::new();
    let mut out = Vec::new();
    for dir in dirs {
        let io = |source| ShardError::Io {
            action: "list",
            path: dir.clone(),
            source,
        };
        let canonical = dir.canonicalize().map_err(io)?;
        if seen.contains(&canonical) {
            continue;
        }
        seen.push(canonical);
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .map_err(io)?
            .filter_map(|e| e.ok()?.file_name().into_string().ok())
            .filter(|n| Partial::parse_file_name(n).is_some())
            .collect();
        names.sort();
        for n in names {
            let path = dir.join(n);
            let p = Partial::read(&path)?;
            out.push((path, p));
        }
    }
    if out.is_empty() {
        return Err(ShardError::NoPartials {
            dirs: dirs.to_vec(),
        });
    }
    Ok(out)
}

/// What every partial file of one run must agree on: everything but which shard it is, what
/// it holds, its timings and the date.
fn header(p: &Partial) -> serde_json::Value {
    let r = &p.results;
    let manifest = r.manifest.as_ref().map(|m| {
        serde_json::json!({
            "spancheck_version": m.spancheck_version,
            "git_revision": m.git_revision,
            "command": m.command,
            "inventory": m.inventory,
            "rule_tables": m.rule_tables,
            "train_library": m.train_library,
        })
    });
    serde_json::json!({
        "shard": { "count": p.shard.count, "assignment": p.shard.assignment },
        "codes_dir": p.codes_dir,
        "overrides": p.overrides,
        "results": {
            "schema_version": r.schema_version,
            "spancheck_version": r.spancheck_version,
            "inventory_name": r.inventory_name,
            "settings": r.settings,
            "invalid_bridges": r.invalid_bridges,
            "manifest": manifest,
        },
    })
}

/// The first difference between two JSON values: (dotted key, value in `a`, value in `b`).
fn first_difference(
    a: &serde_json::Value,
    b: &serde_json::Value,
    key: &str,
) -> Option<(String, String, String)> {
    use serde_json::Value;
    let join = |k: &str| {
        if key.is_empty() {
            k.to_string()
        } else {
            format!("{key}.{k}")
        }
    };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, va) in x {
                let d = match y.get(k) {
                    Some(vb) => first_difference(va, vb, &join(k)),
                    None => {
                        (va != &Value::Null).then(|| (join(k), va.to_string(), "nothing".into()))
                    }
                };
                if d.is_some() {
                    return d;
                }
            }
            y.keys()
                .find(|k| !x.contains_key(*k))
                .map(|k| (join(k), "nothing".into(), y[k].to_string()))
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (va, vb))| first_difference(va, vb, &format!("{key}[{i}]"))),
        _ if a == b => None,
        _ => {
            let short = |v: &Value| {
                let s = v.to_string();
                if s.chars().count() > 160 {
                    s.chars().take(160).collect::<String>() + "…"
                } else {
                    s
                }
            };
            Some((key.to_string(), short(a), short(b)))
        }
    }
}

/// Checks that a set of partial files is one complete run: each file is the shard its name
/// says and holds what it says; all agree on the inputs, settings, shard count, assignment
/// rule and build; and every shard 1…N is present exactly once.
///
/// # Errors
/// [`ShardError::NameMismatch`], [`ShardError::Inconsistent`], [`ShardError::Mismatch`] (naming
/// both files and the first differing key), [`ShardError::DuplicateShard`],
/// [`ShardError::MissingShards`].
pub fn check_set(parts: &[(PathBuf, Partial)]) -> Result<(), ShardError> {
    for (path, p) in parts {
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if let Some((k, n)) = Partial::parse_file_name(name) {
            if (k, n) != (p.shard.index, p.shard.count) {
                return Err(ShardError::NameMismatch {
                    path: path.clone(),
                    name_index: k,
                    name_count: n,
                    index: p.shard.index,
                    count: p.shard.count,
                });
            }
        }
        let held: Vec<&str> = p.results.bridges.iter().map(|b| b.id.as_str()).collect();
        if held
            != p.shard
                .bridges
                .iter()
                .map(String::as_str)
                .collect::<Vec<_>>()
        {
            return Err(ShardError::Inconsistent {
                path: path.clone(),
                message: format!(
                    "shard.bridges lists {:?} but the results hold {held:?}",
                    p.shard.bridges
                ),
            });
        }
        if p.results.manifest.is_none() {
            return Err(ShardError::Inconsistent {
                path: path.clone(),
                message: "results.manifest is missing (not written by `spancheck assess --shard`)"
                    .into(),
            });
        }
    }
    let Some((ref_path, reference)) = parts.first() else {
        return Ok(());
    };
    let expected = header(reference);
    for (path, p) in &parts[1..] {
        if let Some((field, found, want)) = first_difference(&header(p), &expected, "") {
            return Err(ShardError::Mismatch {
                path: path.clone(),
                field,
                found,
                reference: ref_path.clone(),
                expected: want,
            });
        }
    }
    let count = reference.shard.count;
    let mut holders: BTreeMap<usize, Vec<PathBuf>> = BTreeMap::new();
    for (path, p) in parts {
        holders.entry(p.shard.index).or_default().push(path.clone());
    }
    if let Some((&index, paths)) = holders.iter().find(|(_, v)| v.len() > 1) {
        return Err(ShardError::DuplicateShard {
            index,
            count,
            paths: paths.clone(),
        });
    }
    let missing: Vec<usize> = (1..=count).filter(|k| !holders.contains_key(k)).collect();
    if !missing.is_empty() {
        return Err(ShardError::MissingShards { count, missing });
    }
    Ok(())
}

/// Where merge finds the shards' inputs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Inputs {
    /// The inventory.
    pub inventory: PathBuf,
    /// The rule-table directory.
    pub codes_dir: PathBuf,
    /// The train library directory, when the assessment used library trains (the
    /// manifest command's `--trains`).
    pub trains_dir: Option<PathBuf>,
}

fn check_hash(recorded: &HashedFile, path: &Path) -> Result<(), ShardError> {
    let now = sha256_file(path).map_err(|e| match e {
        crate::Error::Io { action, source, .. } => ShardError::Io {
            action,
            path: path.to_owned(),
            source,
        },
        other => ShardError::Inconsistent {
            path: path.to_owned(),
            message: other.to_string(),
        },
    })?;
    if now == recorded.sha256 {
        Ok(())
    } else {
        Err(ShardError::Stale {
            path: path.to_owned(),
            recorded_path: recorded.path.clone(),
            recorded: recorded.sha256.clone(),
            now,
        })
    }
}

/// Locates the inventory and rule tables a (checked) set of partial files was computed from —
/// at the recorded paths, or at `inventory` / in `codes_dir` when given — and checks that each
/// still has the recorded SHA-256.
///
/// # Errors
/// [`ShardError::Io`] when a file cannot be read, [`ShardError::Stale`] when one changed.
pub fn locate_inputs(
    p: &Partial,
    inventory: Option<&Path>,
    codes_dir: Option<&Path>,
) -> Result<Inputs, ShardError> {
    let Some(m) = p.results.manifest.as_ref() else {
        return Err(ShardError::Inconsistent {
            path: PathBuf::from(Partial::file_name(p.shard.index, p.shard.count)),
            message: "results.manifest is missing".into(),
        });
    };
    let inv = inventory.map_or_else(|| PathBuf::from(&m.inventory.path), Path::to_path_buf);
    check_hash(&m.inventory, &inv)?;
    let recorded_dir = Path::new(&p.codes_dir);
    for t in &m.rule_tables {
        let recorded = Path::new(&t.path);
        let path = match codes_dir {
            Some(d) => d.join(
                recorded
                    .strip_prefix(recorded_dir)
                    .ok()
                    .or_else(|| recorded.file_name().map(Path::new))
                    .unwrap_or(recorded),
            ),
            None => recorded.to_path_buf(),
        };
        check_hash(t, &path)?;
    }
    for t in &m.train_library {
        check_hash(t, Path::new(&t.path))?;
    }
    let trains_dir = m
        .command_inputs()
        .map_err(|e| ShardError::Inconsistent {
            path: PathBuf::from(Partial::file_name(p.shard.index, p.shard.count)),
            message: e.to_string(),
        })?
        .trains_dir;
    Ok(Inputs {
        inventory: inv,
        codes_dir: codes_dir.map_or_else(|| recorded_dir.to_path_buf(), Path::to_path_buf),
        trains_dir,
    })
}

/// Merges a set of partial files that passed [`check_set`] into the results of the whole
/// inventory `inv` (loaded from the inputs [`locate_inputs`] checked): bridges in inventory
/// order, pass/fail counts recomputed, everything else from the partial files, which agree on
/// it. The manifest's date is the latest shard's — the time the last piece was finished, as a
/// single run's date is the time it finished; with `SOURCE_DATE_EPOCH` every shard has the
/// same.
///
/// # Errors
/// [`ShardError::Coverage`] unless every bridge of `inv` is held by exactly one partial file.
pub fn merge(parts: Vec<(PathBuf, Partial)>, inv: &Inventory) -> Result<AssessResults, ShardError> {
    let mut holders: BTreeMap<&str, Vec<PathBuf>> = BTreeMap::new();
    for (path, p) in &parts {
        for id in &p.shard.bridges {
            holders.entry(id).or_default().push(path.clone());
        }
    }
    let missing: Vec<String> = inv
        .bridges
        .iter()
        .filter(|b| !holders.contains_key(b.id.as_str()))
        .map(|b| b.id.clone())
        .collect();
    let duplicated: Vec<(String, Vec<PathBuf>)> = holders
        .iter()
        .filter(|(_, v)| v.len() > 1)
        .map(|(id, v)| ((*id).to_string(), v.clone()))
        .collect();
    let unknown: Vec<String> = holders
        .keys()
        .filter(|id| inv.bridge(id).is_none())
        .map(|id| (*id).to_string())
        .collect();
    if !(missing.is_empty() && duplicated.is_empty() && unknown.is_empty()) {
        return Err(ShardError::Coverage {
            inventory: inv.path.clone(),
            missing,
            duplicated,
            unknown,
        });
    }
    let mut latest: Option<(String, String)> = None;
    let mut by_id: BTreeMap<String, BridgeResult> = BTreeMap::new();
    let mut template = None;
    for (_, p) in parts {
        let mut r = p.results;
        if let Some(m) = &r.manifest {
            if latest.as_ref().is_none_or(|(d, _)| m.date > *d) {
                latest = Some((m.date.clone(), m.date_source.clone()));
            }
        }
        for b in std::mem::take(&mut r.bridges) {
            by_id.insert(b.id.clone(), b);
        }
        template.get_or_insert(r);
    }
    let Some(mut results) = template else {
        return Err(ShardError::NoPartials { dirs: Vec::new() });
    };
    results.bridges = inv
        .bridges
        .iter()
        .filter_map(|b| by_id.remove(&b.id))
        .collect();
    let count =
        |v: crate::compliance::Verdict| results.bridges.iter().filter(|b| b.verdict == v).count();
    results.bridges_passed = count(crate::compliance::Verdict::Pass);
    results.bridges_failed = count(crate::compliance::Verdict::Fail);
    results.bridges_out_of_scope = count(crate::compliance::Verdict::OutOfScope);
    if let (Some(m), Some((date, source))) = (results.manifest.as_mut(), latest) {
        m.date = date;
        m.date_source = source;
    }
    Ok(results)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |k| {
            vars.iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| (*v).to_string())
        }
    }

    #[test]
    fn shard_spec_explicit_and_from_the_engines() {
        let none = env(&[]);
        assert_eq!(
            ShardSpec::parse("2/4", &none).unwrap(),
            ShardSpec { index: 2, count: 4 }
        );
        let slurm = env(&[(SLURM_ENV, "3"), (KUBERNETES_ENV, "0")]);
        assert_eq!(ShardSpec::parse("auto/4", &slurm).unwrap().index, 3);
        let k8s = env(&[(KUBERNETES_ENV, "0")]);
        assert_eq!(ShardSpec::parse("auto/4", &k8s).unwrap().index, 1);
        let k8s_last = env(&[(KUBERNETES_ENV, "3")]);
        assert_eq!(ShardSpec::parse("auto/4", &k8s_last).unwrap().index, 4);
        for (text, vars, needle) in [
            ("0/4", &[][..], "must be in 1..=4, got 0"),
            ("5/4", &[][..], "must be in 1..=4, got 5"),
            ("2/0", &[][..], "N must be a whole number ≥ 1"),
            ("2", &[][..], "expected K/N"),
            ("x/4", &[][..], "K must be a whole number or auto"),
            ("auto/4", &[][..], "neither is set"),
            (
                "auto/4",
                &[(SLURM_ENV, "0")][..],
                "(from SLURM_ARRAY_TASK_ID=0) must be in 1..=4, got 0; submit the array as --array=1-N",
            ),
            ("auto/4", &[(KUBERNETES_ENV, "4")][..], "got 5"),
            ("auto/4", &[(SLURM_ENV, "a")][..], "is not a whole number"),
        ] {
            let e = ShardSpec::parse(text, &env(vars)).unwrap_err().to_string();
            assert!(e.contains(needle) && e.starts_with(&format!("--shard {text}")), "{text}: {e}");
        }
    }

    #[test]
    fn partial_file_names() {
        assert_eq!(Partial::file_name(3, 12), "results.shard-3-of-12.json");
        assert_eq!(
            Partial::parse_file_name("results.shard-3-of-12.json"),
            Some((3, 12))
        );
        for other in [
            "results.shard-3-of-12.json.tmp",
            "results.json",
            "results.shard--of-12.json",
            "results.shard-3-of-+1.json",
            "IL-S08.csv",
        ] {
            assert_eq!(Partial::parse_file_name(other), None, "{other}");
        }
    }

    #[test]
    fn lpt_assigns_every_item_once_heaviest_first_and_balances() {
        let w = [5, 9, 1, 9, 3, 7, 2, 2];
        let bins = assign(&w, 3);
        assert_eq!(bins.len(), w.len());
        // 9 (index 1) → bin 0, 9 (index 3) → bin 1, 7 → bin 2, 5 → bin 2, 3 → bin 0, 2 → bin
        // 1, 2 → bin 1, 1 → bin 0: loads 13, 13, 12.
        assert_eq!(bins, [2, 0, 0, 1, 0, 2, 1, 1]);
        let mut load = [0u64; 3];
        for (i, &k) in bins.iter().enumerate() {
            load[k] += w[i];
        }
        let (max, min) = (*load.iter().max().unwrap(), *load.iter().min().unwrap());
        assert!(max - min <= 9, "{load:?}");
        assert_eq!(load.iter().sum::<u64>(), w.iter().sum::<u64>());
        // Deterministic, and more bins than items leaves bins empty rather than failing.
        assert_eq!(assign(&w, 3), bins);
        let many = assign(&w, 20);
        let mut used = many.clone();
        used.sort_unstable();
        used.dedup();
        assert_eq!(used.len(), w.len());
        assert!(assign(&[], 4).is_empty());
    }

    #[test]
    fn first_difference_names_the_key() {
        let a = serde_json::json!({"x": {"y": [1, 2.5], "z": "a"}, "w": null});
        let b = serde_json::json!({"x": {"y": [1, 3.0], "z": "a"}});
        assert_eq!(
            first_difference(&a, &b, ""),
            Some(("x.y[1]".into(), "2.5".into(), "3.0".into()))
        );
        assert_eq!(first_difference(&a, &a, ""), None);
    }
}
