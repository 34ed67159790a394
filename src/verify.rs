//! `spancheck verify`: checks that a `results.json` still follows from its inputs — the
//! inventory and rule tables hash as the manifest records, and re-running runs of the grid
//! gives bit-identical rows (a sample by default, every run with `all`).
//!
//! The sample is deterministic: for every bridge the run with the largest midspan
//! displacement (the governing resonance) and the first run at the proposed speed, plus runs
//! evenly spaced through the whole grid up to the requested count.

use rayon::prelude::*;

use crate::assess::{self, AssessResults, RunResult};
use crate::error::{Error, Result};
use crate::model::inventory;

/// What verification found.
#[derive(Debug, Clone, Default)]
pub struct VerifyReport {
    /// Inputs whose hash changed (or that are unreadable).
    pub changed_inputs: Vec<String>,
    /// Runs re-run (bridge id, track, speed m/s, seed).
    pub rerun: Vec<(String, String, f64, Option<u64>)>,
    /// Differences found, one line each.
    pub differences: Vec<String>,
    /// The build differs from the one that wrote the results (informational).
    pub build_note: Option<String>,
}

impl VerifyReport {
    /// True when nothing differs.
    #[must_use]
    pub fn ok(&self) -> bool {
        self.changed_inputs.is_empty() && self.differences.is_empty()
    }
}

/// Picks the sample of `(bridge index, run index)` to re-run (see the module docs).
#[must_use]
pub fn sample(results: &AssessResults, count: usize) -> Vec<(usize, usize)> {
    let mut picks = Vec::new();
    for (bi, b) in results.bridges.iter().enumerate() {
        let max = b
            .runs
            .iter()
            .enumerate()
            .filter(|(_, r)| r.max_midspan_displacement_m.is_some())
            .max_by(|a, c| {
                a.1.max_midspan_displacement_m
                    .unwrap_or(0.0)
                    .total_cmp(&c.1.max_midspan_displacement_m.unwrap_or(0.0))
            })
            .map(|(i, _)| i);
        let proposed = b.proposed_speed_kmh / 3.6;
        let at_proposed = b
            .runs
            .iter()
            .position(|r| (r.speed_m_per_s - (proposed * 1000.0).round() / 1000.0).abs() < 1e-9);
        picks.extend(max.into_iter().chain(at_proposed).map(|ri| (bi, ri)));
    }
    let all: Vec<(usize, usize)> = results
        .bridges
        .iter()
        .enumerate()
        .flat_map(|(bi, b)| (0..b.runs.len()).map(move |ri| (bi, ri)))
        .collect();
    if count > picks.len() && !all.is_empty() {
        let extra = (count - picks.len()).min(all.len());
        for k in 0..extra {
            picks.push(all[k * all.len() / extra]);
        }
    }
    picks.sort_unstable();
    picks.dedup();
    picks
}

/// The paths at which two JSON values differ, as `path: stored X, re-run Y` (at most 5).
fn json_diff(path: &str, a: &serde_json::Value, b: &serde_json::Value, out: &mut Vec<String>) {
    use serde_json::Value;
    if out.len() >= 5 || a == b {
        return;
    }
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, va) in x {
                let vb = y.get(k).unwrap_or(&Value::Null);
                json_diff(&format!("{path}.{k}"), va, vb, out);
            }
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
            for (i, (va, vb)) in x.iter().zip(y).enumerate() {
                json_diff(&format!("{path}[{i}]"), va, vb, out);
            }
        }
        _ => out.push(format!(
            "{}: stored {a}, re-run {b}",
            path.trim_start_matches('.')
        )),
    }
}

fn describe(b: &str, r: &RunResult) -> String {
    format!(
        "{b} track {} at {} m/s{}",
        r.track,
        r.speed_m_per_s,
        r.seed.map_or(String::new(), |s| format!(" seed {s}"))
    )
}

/// Parses a `results.json` for verification: its `schema_version` must be this build's
/// ([`assess::SCHEMA_VERSION`]), and every number a re-run would use must be within its bound
/// ([`crate::shard::check_numbers`]).
///
/// # Errors
/// [`Error::Usage`] naming the file: not JSON, no or another `schema_version`, or not a
/// results file of this schema; [`Error::Bounds`] for a number out of bounds.
pub fn parse_results(path: &std::path::Path, text: &str) -> Result<AssessResults> {
    #[derive(serde::Deserialize)]
    struct Probe {
        schema_version: Option<serde_json::Value>,
    }
    let not = |why: String| {
        Error::Usage(format!(
            "{}: not a spancheck results file of schema {} ({why})",
            path.display(),
            assess::SCHEMA_VERSION
        ))
    };
    match serde_json::from_str::<Probe>(text) {
        Err(e) => return Err(not(e.to_string())),
        Ok(Probe {
            schema_version: None,
        }) => return Err(not("no schema_version".into())),
        Ok(Probe {
            schema_version: Some(v),
        }) if v.as_u64() != Some(u64::from(assess::SCHEMA_VERSION)) => {
            let shown = v.to_string();
            return Err(Error::Usage(format!(
                "{}: schema_version {}, this spancheck reads schema {}: verify it with the \
                 spancheck that wrote it",
                path.display(),
                if shown.len() > 64 {
                    crate::bounds::quote(&shown)
                } else {
                    shown
                },
                assess::SCHEMA_VERSION
            )));
        }
        Ok(_) => {}
    }
    let results: AssessResults = serde_json::from_str(text).map_err(|e| not(e.to_string()))?;
    let overrides = match &results.manifest {
        Some(m) => m.command_inputs()?.overrides,
        None => assess::Overrides::default(),
    };
    crate::shard::check_numbers(&overrides, &results)
        .map_err(|e| Error::Usage(format!("{}: {e}", path.display())))?;
    Ok(results)
}

/// Verifies `results`: re-hashes the inputs its manifest names and re-runs `count` runs (or
/// the whole assessment with `all`). `progress(done, total)` is called after each re-run.
///
/// # Errors
/// Results without a manifest, an inventory or rule tables that no longer load, or a re-run
/// that cannot be set up. Differences are not errors: they are in the report.
pub fn verify(
    results: &AssessResults,
    all: bool,
    count: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<VerifyReport> {
    let m = results.manifest.as_ref().ok_or_else(|| {
        Error::Usage(
            "the results have no manifest (written by spancheck before 0.1's schema 2?)".into(),
        )
    })?;
    let mut report = VerifyReport {
        changed_inputs: m.changed_inputs(),
        ..VerifyReport::default()
    };
    if m.git_revision != crate::manifest::GIT_REVISION
        || m.spancheck_version != env!("CARGO_PKG_VERSION")
    {
        report.build_note = Some(format!(
            "results written by spancheck {} ({}), verifying with {} ({})",
            m.spancheck_version,
            m.git_revision,
            env!("CARGO_PKG_VERSION"),
            crate::manifest::GIT_REVISION
        ));
    }
    if !report.changed_inputs.is_empty() {
        // Re-running on changed inputs would only report consequences of the change.
        return Ok(report);
    }
    let ci = m.command_inputs()?;
    let library = ci
        .trains_dir
        .as_deref()
        .map(crate::model::library::TrainLibrary::load_dir)
        .transpose()?;
    let inv = inventory::load_with_library(&ci.inventory, library.as_ref())?;
    let codes = crate::codes::load_dir(&ci.codes_dir)?;
    // Everything a re-run needs is refused now if it is out of bounds: the bridges and
    // tracks the stored runs name, their speeds by the crossing rule, and the whole
    // sweep's resources.
    let outline = assess::outline(&inv, &codes, &ci.overrides)?;
    crate::bounds::check_sweep(
        &inv,
        &outline,
        &ci.overrides,
        "the manifest's speed grid",
        crate::bounds::Concurrency::Sweep {
            threads: rayon::current_num_threads(),
        },
    )?;
    for b in &results.bridges {
        let Some(bridge) = inv.bridge(&b.id) else {
            return Err(Error::Usage(format!(
                "the results hold bridge {}, which {} does not",
                crate::bounds::quote(&b.id),
                ci.inventory.display()
            )));
        };
        for r in &b.runs {
            crate::bounds::check_crossing(
                &b.id,
                bridge.span_m,
                r.speed_m_per_s,
                inv.analysis.dt_s,
                "a stored run",
            )?;
        }
    }
    if all {
        let mut fresh = assess::assess(&inv, &codes, &ci.overrides, progress)?;
        fresh.manifest = results.manifest.clone();
        fresh.invalid_bridges = results.invalid_bridges.clone();
        for b in &results.bridges {
            for r in &b.runs {
                report
                    .rerun
                    .push((b.id.clone(), r.track.clone(), r.speed_m_per_s, r.seed));
            }
        }
        if fresh != *results {
            let a = serde_json::to_string_pretty(results).unwrap_or_default();
            let b = serde_json::to_string_pretty(&fresh).unwrap_or_default();
            let first = a
                .lines()
                .zip(b.lines())
                .enumerate()
                .find(|(_, (x, y))| x != y)
                .map_or_else(
                    || "the files differ in length".to_string(),
                    |(i, (x, y))| {
                        format!(
                            "first difference at line {}: stored {x:?}, re-run {y:?}",
                            i + 1
                        )
                    },
                );
            report
                .differences
                .push(format!("the re-run assessment differs: {first}"));
        }
        return Ok(report);
    }
    let picks = sample(results, count);
    let total = picks.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let outcomes: Vec<Result<Option<String>>> = picks
        .par_iter()
        .map(|&(bi, ri)| {
            let b = &results.bridges[bi];
            let stored = &b.runs[ri];
            let (fresh, _) = assess::rerun(
                &inv,
                &ci.overrides,
                &b.id,
                &stored.track,
                stored.speed_m_per_s,
                stored.seed,
            )?;
            let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress(n, total);
            Ok((fresh != *stored).then(|| {
                let mut diffs = Vec::new();
                json_diff(
                    "",
                    &serde_json::to_value(stored).unwrap_or_default(),
                    &serde_json::to_value(&fresh).unwrap_or_default(),
                    &mut diffs,
                );
                format!("{}: {}", describe(&b.id, stored), diffs.join("; "))
            }))
        })
        .collect();
    for (&(bi, ri), o) in picks.iter().zip(outcomes) {
        let b = &results.bridges[bi];
        let r = &b.runs[ri];
        report
            .rerun
            .push((b.id.clone(), r.track.clone(), r.speed_m_per_s, r.seed));
        if let Some(d) = o? {
            report.differences.push(d);
        }
    }
    Ok(report)
}
