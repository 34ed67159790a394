//! `codes impact`: what a change of the rule tables does to the bridges of a finished
//! assessment, without simulating again.
//!
//! The stored runs of a `results.json` (their metrics, the characteristic values at every
//! assessed speed as the solution check left them, the frequencies and static references) are
//! re-decided against another set of tables by [`crate::assess::reassess`] — the function
//! `assess` itself decides through, so the same decision logic gives both sides. Per bridge the
//! outcome before (as stored) and after is compared: the verdict at the proposed (and current)
//! speed, the permissible speed and the governing case. A bridge is **worse** when its verdict
//! at the proposed speed drops (pass → out of scope → fail) or its permissible speed falls
//! (or vanishes); **better** the other way round; **changed** when only the governing case
//! moved.
//!
//! Nothing is run, so the limit can only be placed among the stored speeds: `assess` bisects
//! the limit to `[assessment] speed_resolution_kmh` with extra runs (those rows are stored and
//! used), but where the new tables move the limit between two stored speeds farther apart than
//! that, the permissible speed after is the conservative one (from the last passing stored
//! speed) and the bracket is reported ([`Bracket`]); `assess` must be re-run for the exact limit.
//!
//! The tables are compared by their SHA-256 (the manifest holds those the results were
//! computed from) and, where the old tables are at hand (`--baseline DIR`, or the manifest's
//! own paths while their hashes still match), by a structured diff of every rule: kind,
//! quantity, unit, comparison and limit formula, validity ranges, selectors, bands, clause,
//! edition, confidence, and the table's constants. Comments and formatting are not part of a
//! rule: an edited comment changes the hash and nothing else.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::assess::{AssessResults, BridgeResult, Governing};
use crate::codes::{Codes, Quantity, Rule, RuleSet};
use crate::compliance::{LimitedBy, Verdict};
use crate::error::{Error, Result};
use crate::manifest::sha256_file;
use crate::model::Inventory;

/// A bridge's outcome under one set of tables.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// Verdict at the proposed speed.
    pub verdict: Verdict,
    /// Verdict at the current speed, where the bridge states one.
    pub verdict_at_current: Option<Verdict>,
    /// Permissible line speed, km/h.
    pub permissible_speed_kmh: Option<f64>,
    /// What set the limit.
    pub limited_by: LimitedBy,
    /// The governing rule (id).
    pub governing_rule_id: Option<String>,
    /// Its clause.
    pub governing_clause: Option<String>,
    /// The speed of the governing case, km/h.
    pub governing_speed_kmh: Option<f64>,
    /// Its utilisation.
    pub governing_utilisation: Option<f64>,
}

impl Outcome {
    /// The outcome stored in (or re-decided into) a bridge result.
    #[must_use]
    pub fn of(b: &BridgeResult) -> Outcome {
        let g: Option<&Governing> = b.governing.as_ref();
        Outcome {
            verdict: b.verdict,
            verdict_at_current: b.at_current_speed.as_ref().map(|c| c.verdict),
            permissible_speed_kmh: b.permissible_speed_kmh,
            limited_by: b.permissible_speed_limited_by,
            governing_rule_id: g.map(|g| g.rule.rule_id.clone()),
            governing_clause: g.map(|g| g.rule.clause.clone()),
            governing_speed_kmh: g.map(|g| g.speed_kmh),
            governing_utilisation: g.and_then(|g| g.rule.utilisation),
        }
    }
}

/// How a bridge's outcome changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Change {
    /// The verdict at the proposed speed drops, or the permissible speed falls.
    Worse,
    /// The verdict rises, or the permissible speed rises (and nothing got worse).
    Better,
    /// Only the governing case (rule, speed, cause) moved.
    Changed,
}

/// The stored speeds between which a new limit lies when they are farther apart than the
/// assessment's bisection resolution (impact runs nothing, so it does not narrow them).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Bracket {
    /// Last passing stored speed, km/h.
    pub last_pass_kmh: f64,
    /// First non-passing stored speed, km/h.
    pub first_non_pass_kmh: f64,
    /// The resolution `assess` bisects to, km/h.
    pub resolution_kmh: f64,
}

/// One bridge whose outcome changes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BridgeImpact {
    /// Bridge id.
    pub id: String,
    /// Proposed speed, km/h.
    pub proposed_speed_kmh: f64,
    /// As stored.
    pub before: Outcome,
    /// Under the new tables.
    pub after: Outcome,
    /// Worse, better or changed.
    pub change: Change,
    /// Where the new limit lies between stored speeds (not bisected).
    pub bracket: Option<Bracket>,
}

/// What happened to one table file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TableStatus {
    /// Same bytes.
    Unchanged,
    /// Different bytes.
    Changed,
    /// In the new tables only.
    Added,
    /// In the results' manifest only.
    Removed,
}

/// One field of a rule (or a table constant) before and after.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FieldChange {
    /// `kind`, `quantity`, `unit`, `limit`, `valid`, `when`, `bands`, `clause`, `edition`,
    /// `confidence`, or `constant NAME`.
    pub field: String,
    /// Before (`None`: absent).
    pub before: Option<String>,
    /// After (`None`: absent).
    pub after: Option<String>,
}

/// How a rule changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RuleStatusChange {
    /// New rule.
    Added,
    /// Rule no longer in the table.
    Removed,
    /// A field changed.
    Changed,
}

/// One rule that changed.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RuleChange {
    /// Rule id.
    pub rule_id: String,
    /// Added, removed or changed.
    pub change: RuleStatusChange,
    /// The fields that differ (for a changed rule).
    pub fields: Vec<FieldChange>,
}

/// One table file, by its hashes and its rules.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TableChange {
    /// File name.
    pub file: String,
    /// Code id (of the new table, else of the old).
    pub code_id: Option<String>,
    /// Status by hash.
    pub status: TableStatus,
    /// SHA-256 the results were computed from.
    pub sha256_before: Option<String>,
    /// SHA-256 of the new table.
    pub sha256_after: Option<String>,
    /// Whether the old table was at hand to diff rule by rule (`false`: hashes only).
    pub diffed: bool,
    /// The constants and rules that changed (empty for an unchanged table, or a change of
    /// comments or formatting only).
    pub constants: Vec<FieldChange>,
    /// Rules that changed.
    pub rules: Vec<RuleChange>,
}

/// The impact of a table change on an assessment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ImpactReport {
    /// Bridges re-decided.
    pub bridges_assessed: usize,
    /// Bridges worse.
    pub worse: usize,
    /// Bridges better.
    pub better: usize,
    /// Bridges with another governing case only (rule, speed or cause of the limit).
    pub changed: usize,
    /// Every bridge whose outcome changes, in results order.
    pub bridges: Vec<BridgeImpact>,
    /// Every table of the manifest and the new directory, by hash and rule diff.
    pub tables: Vec<TableChange>,
    /// Where the old tables for the rule diff came from.
    pub baseline: String,
    /// What impact cannot say (limits between stored speeds; tables it could not diff).
    pub notes: Vec<String>,
}

impl ImpactReport {
    /// Whether any bridge got worse.
    #[must_use]
    pub fn any_worse(&self) -> bool {
        self.worse > 0
    }
}

/// Old tables for the rule diff: every table of `dir` (`--baseline`), or, without one, every
/// table named by the results' manifest whose file still has the hash the manifest records.
/// Returns the sets and a description of where they came from.
///
/// # Errors
/// A table of `dir` that does not load.
pub fn baseline(results: &AssessResults, dir: Option<&Path>) -> Result<(Vec<RuleSet>, String)> {
    if let Some(dir) = dir {
        let codes = crate::codes::load_dir(dir)?;
        return Ok((codes.sets, format!("--baseline {}", dir.display())));
    }
    let Some(m) = &results.manifest else {
        return Ok((Vec::new(), "none (the results have no manifest)".into()));
    };
    let mut sets = Vec::new();
    for t in &m.rule_tables {
        let path = PathBuf::from(&t.path);
        if sha256_file(&path).is_ok_and(|h| h == t.sha256) {
            if let Ok(set) = crate::codes::load_file(&path) {
                sets.push(set);
            }
        }
    }
    Ok((
        sets,
        "the manifest's table files whose hash still matches".into(),
    ))
}

/// Re-decides `results` against `codes` and compares (see the module docs). `inv` is the
/// inventory the results were computed from (the caller checks its hash); `old` are the old
/// tables at hand for the rule diff ([`baseline`]).
///
/// # Errors
/// [`Error::Usage`] when the results were written by another schema, when a rule of the new
/// tables needs a metric the stored runs do not carry (naming it and the rule: `assess` must be
/// re-run), or any error of [`crate::assess::reassess`].
pub fn impact(
    results: &AssessResults,
    inv: &Inventory,
    codes: &Codes,
    old: &[RuleSet],
    baseline_source: String,
) -> Result<ImpactReport> {
    if results.schema_version != crate::assess::SCHEMA_VERSION {
        return Err(Error::Usage(format!(
            "the results have schema {}, this spancheck reads schema {}: re-run `spancheck \
             assess`",
            results.schema_version,
            crate::assess::SCHEMA_VERSION
        )));
    }
    let after = crate::assess::reassess(results, inv, codes)?;
    check_metrics(results, &after, codes)?;
    let resolution = results.settings.speed_resolution_kmh;
    let mut bridges = Vec::new();
    let mut notes = Vec::new();
    for (b, a) in results.bridges.iter().zip(&after) {
        let (before, now) = (Outcome::of(b), Outcome::of(a));
        let bracket = match (a.limit_resolution_kmh, a.limit_speed_kmh) {
            (Some(gap), Some(lo))
                if results.settings.resonance_refinement
                    && gap > resolution * (1.0 + 1e-9)
                    && a.limit_speed_kmh != b.limit_speed_kmh =>
            {
                Some(Bracket {
                    last_pass_kmh: lo,
                    first_non_pass_kmh: lo + gap,
                    resolution_kmh: resolution,
                })
            }
            _ => None,
        };
        if let Some(k) = &bracket {
            notes.push(format!(
                "{}: the new limit lies between the stored speeds {:.1} and {:.1} km/h, farther \
                 apart than the {:.1} km/h assess bisects to; the permissible speed shown is \
                 from {:.1} km/h (impact runs nothing: re-run `spancheck assess` for the exact \
                 limit)",
                b.id, k.last_pass_kmh, k.first_non_pass_kmh, resolution, k.last_pass_kmh
            ));
        }
        if let Some(change) = compare(&before, &now) {
            bridges.push(BridgeImpact {
                id: b.id.clone(),
                proposed_speed_kmh: b.proposed_speed_kmh,
                before,
                after: now,
                change,
                bracket,
            });
        }
    }
    let tables = table_changes(results, codes, old)?;
    for t in tables.iter().filter(|t| !t.diffed) {
        notes.push(format!(
            "{}: changed, but the table the results were computed from is not at hand (pass \
             --baseline DIR with the old tables for a rule-by-rule diff)",
            t.file
        ));
    }
    let count = |c: Change| bridges.iter().filter(|b| b.change == c).count();
    Ok(ImpactReport {
        bridges_assessed: results.bridges.len(),
        worse: count(Change::Worse),
        better: count(Change::Better),
        changed: count(Change::Changed),
        bridges,
        tables,
        baseline: baseline_source,
        notes,
    })
}

/// Rank of a verdict: fail < out of scope < pass.
fn rank(v: Verdict) -> u8 {
    match v {
        Verdict::Fail => 0,
        Verdict::OutOfScope => 1,
        Verdict::Pass => 2,
    }
}

/// How `after` differs from `before`, or `None` when it does not.
fn compare(before: &Outcome, after: &Outcome) -> Option<Change> {
    // The utilisation of the governing rule moves with any limit; it is shown, but the outcome
    // is the verdicts, the permissible speed and where and by what rule the limit ends.
    let key = |o: &Outcome| {
        (
            o.verdict,
            o.verdict_at_current,
            o.permissible_speed_kmh.map(f64::to_bits),
            o.limited_by,
            o.governing_rule_id.clone(),
            o.governing_speed_kmh.map(f64::to_bits),
        )
    };
    if key(before) == key(after) {
        return None;
    }
    let speed = |o: &Outcome| o.permissible_speed_kmh.unwrap_or(f64::NEG_INFINITY);
    let worse = rank(after.verdict) < rank(before.verdict) || speed(after) < speed(before);
    let better = rank(after.verdict) > rank(before.verdict) || speed(after) > speed(before);
    Some(if worse {
        Change::Worse
    } else if better {
        Change::Better
    } else {
        Change::Changed
    })
}

/// A rule of the new tables that applies to a bridge and needs a quantity its stored runs do
/// not carry at any speed, where the old assessment had no rule on that quantity either: the
/// assessment did not compute it, so the stored runs cannot answer the new rule.
fn check_metrics(results: &AssessResults, after: &[BridgeResult], codes: &Codes) -> Result<()> {
    let mut missing: Vec<String> = Vec::new();
    for (b, a) in results.bridges.iter().zip(after) {
        if !b.runs.iter().any(crate::assess::RunResult::credible) {
            continue; // nothing credible: the built-in checks decide, before and after
        }
        let stored = |q: Quantity| {
            b.speeds.iter().any(|s| {
                s.quantities.iter().any(|c| c.quantity == q)
                    || s.verdicts.iter().any(|v| v.quantity == Some(q))
            })
        };
        let mut seen: Vec<&str> = Vec::new();
        for v in a.speeds.iter().flat_map(|s| &s.verdicts) {
            let Some(q) = v.quantity else { continue };
            if q == Quantity::F1
                || q.is_spectrum()
                || v.status == crate::compliance::RuleStatus::NotApplicable
                || stored(q)
                || seen.contains(&v.rule_id.as_str())
            {
                continue;
            }
            seen.push(&v.rule_id);
            let file = codes
                .rule(&v.rule_id)
                .map_or_else(String::new, |r| format!(" ({})", r.file.display()));
            missing.push(format!(
                "bridge {:?}: rule {}{file} needs `{q}`, which the stored runs do not carry",
                b.id, v.rule_id
            ));
        }
    }
    if missing.is_empty() {
        return Ok(());
    }
    Err(Error::Usage(format!(
        "the results lack a metric the new tables need: {}; the assessment that wrote them did \
         not compute it, so `spancheck assess` must be re-run with these tables",
        missing.join("; ")
    )))
}

/// The file name of a path, as text.
fn file_name(p: &Path) -> String {
    p.file_name().map_or_else(
        || p.display().to_string(),
        |f| f.to_string_lossy().into_owned(),
    )
}

/// Tables by hash (the manifest's against the new directory's) and rule by rule where the old
/// table is at hand.
fn table_changes(
    results: &AssessResults,
    codes: &Codes,
    old: &[RuleSet],
) -> Result<Vec<TableChange>> {
    let manifest: Vec<(String, String)> = results
        .manifest
        .as_ref()
        .map(|m| {
            m.rule_tables
                .iter()
                .map(|t| (file_name(Path::new(&t.path)), t.sha256.clone()))
                .collect()
        })
        .unwrap_or_default();
    let applied = |id: &str| {
        results.bridges.iter().any(|b| {
            b.jurisdiction.governing_rule_sets.iter().any(|s| s == id)
                || b.jurisdiction.informative_rule_sets.iter().any(|s| s == id)
        })
    };
    let mut out = Vec::new();
    let mut names: Vec<String> = manifest.iter().map(|(f, _)| f.clone()).collect();
    for s in codes.sets.iter().filter(|s| applied(&s.code.id)) {
        let f = file_name(&s.file);
        if !names.contains(&f) {
            names.push(f);
        }
    }
    names.sort();
    for name in names {
        let before = manifest
            .iter()
            .find(|(f, _)| *f == name)
            .map(|m| m.1.clone());
        let new = codes.sets.iter().find(|s| file_name(&s.file) == name);
        let after = new.map(|s| sha256_file(&s.file)).transpose()?;
        let status = match (&before, &after) {
            (Some(b), Some(a)) if a == b => TableStatus::Unchanged,
            (Some(_), Some(_)) => TableStatus::Changed,
            (None, _) => TableStatus::Added,
            (_, None) => TableStatus::Removed,
        };
        let old_set = old.iter().find(|s| file_name(&s.file) == name);
        let (diffed, constants, rules) = match status {
            TableStatus::Unchanged => (true, Vec::new(), Vec::new()),
            _ => match (old_set, new) {
                (Some(o), Some(n)) => (true, constant_changes(o, n), rule_changes(o, n)),
                (None, Some(n)) if status == TableStatus::Added => {
                    (true, Vec::new(), rule_changes(&empty_like(n), n))
                }
                (Some(o), None) => (true, Vec::new(), rule_changes(o, &empty_like(o))),
                _ => (false, Vec::new(), Vec::new()),
            },
        };
        out.push(TableChange {
            code_id: new.or(old_set).map(|s| s.code.id.clone()),
            file: name,
            status,
            sha256_before: before,
            sha256_after: after,
            diffed,
            constants,
            rules,
        });
    }
    Ok(out)
}

/// A table like `s` without constants or rules.
fn empty_like(s: &RuleSet) -> RuleSet {
    RuleSet {
        code: s.code.clone(),
        file: s.file.clone(),
        constants: Vec::new(),
        rules: Vec::new(),
    }
}

/// The constants of two versions of a table that differ (value or unit).
fn constant_changes(old: &RuleSet, new: &RuleSet) -> Vec<FieldChange> {
    let text = |s: &RuleSet, name: &str| {
        s.constants
            .iter()
            .find(|c| c.name == name)
            .map(|c| format!("{} {}", crate::codes::rule::short(c.value), c.unit))
    };
    let mut names: Vec<&str> = old.constants.iter().map(|c| c.name.as_str()).collect();
    for c in &new.constants {
        if !names.contains(&c.name.as_str()) {
            names.push(&c.name);
        }
    }
    names
        .into_iter()
        .filter_map(|n| {
            let (b, a) = (text(old, n), text(new, n));
            (b != a).then(|| FieldChange {
                field: format!("constant {n}"),
                before: b,
                after: a,
            })
        })
        .collect()
}

/// The decision-relevant and citation fields of a rule, as text.
fn fields(r: &Rule) -> Vec<(&'static str, String)> {
    let valid: Vec<String> = r
        .valid
        .iter()
        .map(|v| {
            format!(
                "{} in [{}, {}] {}",
                v.variable,
                v.min
                    .map_or_else(|| "-inf".into(), crate::codes::rule::short),
                v.max
                    .map_or_else(|| "inf".into(), crate::codes::rule::short),
                v.unit
            )
        })
        .collect();
    let when: Vec<String> = r
        .when
        .iter()
        .map(|c| format!("{} in {:?}", c.selector, c.values))
        .collect();
    let bands: Vec<String> = r
        .bands
        .iter()
        .map(|b| {
            format!(
                "{}: [{}, {})",
                b.label,
                b.low
                    .map_or_else(|| "-inf".into(), crate::codes::rule::short),
                b.high
                    .map_or_else(|| "inf".into(), crate::codes::rule::short)
            )
        })
        .collect();
    vec![
        ("kind", r.kind.to_string()),
        ("quantity", r.quantity.to_string()),
        ("unit", r.unit.clone()),
        ("limit", r.limit.to_string()),
        ("valid", valid.join("; ")),
        ("when", when.join("; ")),
        ("bands", bands.join("; ")),
        ("clause", r.clause.clone()),
        ("edition", r.edition.clone()),
        ("confidence", r.confidence.tag().to_string()),
    ]
}

/// The rules of two versions of a table that were added, removed or changed, in the order of
/// the old table, then the new rules.
fn rule_changes(old: &RuleSet, new: &RuleSet) -> Vec<RuleChange> {
    let mut out = Vec::new();
    for o in &old.rules {
        match new.rules.iter().find(|n| n.id == o.id) {
            None => out.push(RuleChange {
                rule_id: o.id.clone(),
                change: RuleStatusChange::Removed,
                fields: Vec::new(),
            }),
            Some(n) => {
                let changed: Vec<FieldChange> = fields(o)
                    .into_iter()
                    .zip(fields(n))
                    .filter(|(a, b)| a.1 != b.1)
                    .map(|(a, b)| FieldChange {
                        field: a.0.to_string(),
                        before: Some(a.1),
                        after: Some(b.1),
                    })
                    .collect();
                if !changed.is_empty() {
                    out.push(RuleChange {
                        rule_id: o.id.clone(),
                        change: RuleStatusChange::Changed,
                        fields: changed,
                    });
                }
            }
        }
    }
    for n in new
        .rules
        .iter()
        .filter(|n| !old.rules.iter().any(|o| o.id == n.id))
    {
        out.push(RuleChange {
            rule_id: n.id.clone(),
            change: RuleStatusChange::Added,
            fields: fields(n)
                .into_iter()
                .filter(|f| !f.1.is_empty())
                .map(|(k, v)| FieldChange {
                    field: k.to_string(),
                    before: None,
                    after: Some(v),
                })
                .collect(),
        });
    }
    out
}
