//! `spancheck codes impact`: the stored runs of a results.json re-decided against another set
//! of rule tables ([`spancheck::impact`]), printed as a table or JSON; and the upgrade block of
//! the `assess` summary.

use std::path::PathBuf;

use clap::Args;

use spancheck::assess::AssessResults;
use spancheck::compliance::Verdict;
use spancheck::impact::{Change, ImpactReport, Outcome, RuleStatusChange, TableStatus};
use spancheck::Error;

use super::{emit, EXIT_FAIL, EXIT_OK};

#[derive(Debug, Args)]
pub(crate) struct ImpactArgs {
    /// The results file written by `spancheck assess` (or `merge`).
    results: PathBuf,
    /// Directory of the new rule tables.
    #[arg(long, default_value = "codes")]
    codes: PathBuf,
    /// Directory of the tables the results were computed from, for the rule-by-rule diff
    /// (default: the manifest's table files, where their hash still matches).
    #[arg(long, value_name = "DIR")]
    baseline: Option<PathBuf>,
    /// The inventory the results were computed from (default: the manifest's path); its
    /// SHA-256 must match the manifest's.
    #[arg(long, value_name = "FILE")]
    inventory: Option<PathBuf>,
    /// Directory of the train library (default: trains/ where it exists).
    #[arg(long, value_name = "DIR")]
    trains: Option<PathBuf>,
    /// Print the impact as JSON.
    #[arg(long)]
    json: bool,
}

pub(crate) fn cmd_impact(a: &ImpactArgs) -> anyhow::Result<u8> {
    let text = std::fs::read_to_string(&a.results).map_err(|source| Error::Io {
        action: "read",
        path: a.results.clone(),
        source,
    })?;
    let results: AssessResults = serde_json::from_str(&text).map_err(|e| {
        Error::Usage(format!(
            "{}: not a spancheck results file (schema {}): {e}",
            a.results.display(),
            spancheck::assess::SCHEMA_VERSION
        ))
    })?;
    let inventory = match (&a.inventory, &results.manifest) {
        (Some(p), _) => p.clone(),
        (None, Some(m)) => PathBuf::from(&m.inventory.path),
        (None, None) => {
            return Err(Error::Usage(format!(
                "{}: the results have no manifest naming their inventory: pass --inventory FILE",
                a.results.display()
            ))
            .into())
        }
    };
    if let Some(m) = &results.manifest {
        let now = spancheck::manifest::sha256_file(&inventory)?;
        if now != m.inventory.sha256 {
            return Err(Error::Usage(format!(
                "{}: the inventory has changed since {} was written (SHA-256 {} there, {} now): \
                 codes impact re-decides the stored runs of the same bridges, so pass the \
                 inventory they were computed from (--inventory FILE) or re-run `spancheck assess`",
                inventory.display(),
                a.results.display(),
                short(&m.inventory.sha256),
                short(&now)
            ))
            .into());
        }
    }
    let library = spancheck::model::library::load_for_command(a.trains.as_deref())?;
    let inv = spancheck::model::inventory::load_with_library(&inventory, library.as_ref())?;
    let codes = spancheck::codes::load_dir(&a.codes).map_err(Error::from)?;
    let (old, source) = spancheck::impact::baseline(&results, a.baseline.as_deref())?;
    let report = spancheck::impact::impact(&results, &inv, &codes, &old, source)?;
    if a.json {
        emit(&(serde_json::to_string_pretty(&report)? + "\n"))?;
    } else {
        emit(&render(&report, a))?;
    }
    Ok(if report.any_worse() {
        EXIT_FAIL
    } else {
        EXIT_OK
    })
}

/// The first 12 hex digits of a hash.
fn short(h: &str) -> &str {
    &h[..h.len().min(12)]
}

fn verdict(v: Verdict) -> &'static str {
    match v {
        Verdict::Pass => "PASS",
        Verdict::Fail => "FAIL",
        Verdict::OutOfScope => "OUT OF SCOPE",
    }
}

fn kmh(v: Option<f64>) -> String {
    v.map_or_else(|| "none".to_string(), |x| format!("{x:.1}"))
}

fn case(o: &Outcome) -> String {
    match (&o.governing_rule_id, o.governing_speed_kmh) {
        (Some(r), Some(v)) => format!("{r} @ {v:.1}"),
        _ => "-".to_string(),
    }
}

fn render(r: &ImpactReport, a: &ImpactArgs) -> String {
    let mut s = format!(
        "codes impact: {} bridges of {} re-decided against the tables of {} (stored runs, no \
         simulation)\n",
        r.bridges_assessed,
        a.results.display(),
        a.codes.display()
    );
    let unchanged = r
        .tables
        .iter()
        .filter(|t| t.status == TableStatus::Unchanged)
        .count();
    s += &format!(
        "tables: {} unchanged, {} changed by SHA-256 (rules diffed against {})\n",
        unchanged,
        r.tables.len() - unchanged,
        r.baseline
    );
    for t in r
        .tables
        .iter()
        .filter(|t| t.status != TableStatus::Unchanged)
    {
        s += &format!(
            "  {} [{}] {}: {} -> {}\n",
            t.file,
            t.code_id.as_deref().unwrap_or("-"),
            match t.status {
                TableStatus::Unchanged => "unchanged",
                TableStatus::Changed => "changed",
                TableStatus::Added => "added",
                TableStatus::Removed => "removed",
            },
            t.sha256_before.as_deref().map_or("-", short),
            t.sha256_after.as_deref().map_or("-", short),
        );
        if t.diffed && t.rules.is_empty() && t.constants.is_empty() {
            s += "    no rule or constant changed (comments or formatting only)\n";
        }
        for c in &t.constants {
            s += &format!(
                "    {}: {} -> {}\n",
                c.field,
                c.before.as_deref().unwrap_or("-"),
                c.after.as_deref().unwrap_or("-")
            );
        }
        for rc in &t.rules {
            let word = match rc.change {
                RuleStatusChange::Added => "added",
                RuleStatusChange::Removed => "removed",
                RuleStatusChange::Changed => "changed",
            };
            s += &format!("    rule {} {word}\n", rc.rule_id);
            for f in &rc.fields {
                s += &format!(
                    "      {}: {} -> {}\n",
                    f.field,
                    f.before.as_deref().unwrap_or("-"),
                    f.after.as_deref().unwrap_or("-")
                );
            }
        }
    }
    if r.bridges.is_empty() {
        s += "no bridge changes its outcome\n";
    } else {
        s += &format!(
            "{:<14} {:<8} {:>9} {:<29} {:<29} {:<21} {}\n",
            "bridge",
            "change",
            "prop km/h",
            "verdict at proposed",
            "verdict at current",
            "permissible km/h",
            "governing (rule @ km/h)"
        );
        for b in &r.bridges {
            let cur = match (b.before.verdict_at_current, b.after.verdict_at_current) {
                (Some(x), Some(y)) => format!("{} -> {}", verdict(x), verdict(y)),
                _ => "-".to_string(),
            };
            s += &format!(
                "{:<14} {:<8} {:>9.1} {:<29} {:<29} {:<21} {} -> {}\n",
                b.id,
                match b.change {
                    Change::Worse => "WORSE",
                    Change::Better => "better",
                    Change::Changed => "changed",
                },
                b.proposed_speed_kmh,
                format!(
                    "{} -> {}",
                    verdict(b.before.verdict),
                    verdict(b.after.verdict)
                ),
                cur,
                format!(
                    "{} -> {}",
                    kmh(b.before.permissible_speed_kmh),
                    kmh(b.after.permissible_speed_kmh)
                ),
                case(&b.before),
                case(&b.after),
            );
        }
    }
    for n in &r.notes {
        s += &format!("note: {n}\n");
    }
    s += &format!(
        "{} bridges: {} worse, {} better, {} with another governing case only, {} unchanged\n",
        r.bridges_assessed,
        r.worse,
        r.better,
        r.changed,
        r.bridges_assessed - r.bridges.len()
    );
    s
}

/// The upgrade block of the `assess` and `merge` summary: the bridges that need a speed
/// restriction or an intervention for the upgrade, with the speed each can take (as
/// `upgrade.csv`).
pub(crate) fn upgrade_table(r: &AssessResults) -> String {
    let rows: Vec<_> = r
        .bridges
        .iter()
        .filter(|b| b.verdict != Verdict::Pass)
        .collect();
    if rows.is_empty() || r.bridges.iter().all(|b| b.current_speed_kmh.is_none()) {
        return String::new();
    }
    let mut s = format!(
        "upgrade (upgrade.csv): bridges that need a speed restriction or an intervention: {}\n",
        rows.len()
    );
    for b in rows {
        let action = b.upgrade_action();
        let flips: Vec<String> = b
            .upgrade
            .iter()
            .flat_map(|u| &u.flips)
            .map(|f| format!("{} at {:.1} km/h", f.rule_id, f.speed_kmh))
            .collect();
        s += &format!(
            "  {}: {} (current {} km/h {}, proposed {:.1} km/h {}); can take {} km/h{}\n",
            b.id,
            action.word(),
            kmh(b.current_speed_kmh),
            b.at_current_speed
                .as_ref()
                .map_or("-", |c| verdict(c.verdict)),
            b.proposed_speed_kmh,
            verdict(b.verdict),
            kmh(b.speed_it_can_take_kmh()),
            if flips.is_empty() {
                String::new()
            } else {
                format!("; flips: {}", flips.join(", "))
            }
        );
    }
    s
}
