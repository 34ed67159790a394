//! One bridge's chapter: the headline and the governing case, identification and inputs,
//! resonances, the verdicts at the proposed and the current speed grouped by governing or
//! informative rule set and by rule kind, the decisions side by side, the screening notes, the
//! characteristic values over the irregularity seeds with their bands, the solution check, the
//! runs that did not complete normally (summarised here, listed in the appendix) and the figures
//! ([`super::figures`]).
//!
//! # Numbers only from the results
//!
//! Every number of a chapter is one `results.json` (schema 3) holds: the governing case is the
//! bridge's `governing` object as the compliance decision wrote it (rule, kind, document,
//! edition, clause, confidence, value, limit, utilisation, speed, track, seed, ties; see
//! `docs/assessment.md` §6), the verdicts are `at_proposed_speed` and `at_current_speed`, the
//! bands are `speeds[].quantities`, the solution check is `solution_check`. The rule tables
//! are read for the clause and quantity text of the verdict tables only. Nothing is computed
//! here beyond unit conversion (m/s to km/h, ratios to %) and the selection of rows.

use std::collections::BTreeMap;

use serde::Serialize;

use super::{fixed, opt, sig, Figure, Inputs, Item};
use crate::assess::{
    BridgeResult, Governing, GoverningRule, RunResult, SolutionCheck, SpeedVerdict,
};
use crate::codes::{Codes, Kind, Quantity};
use crate::compliance::{LimitedBy, Role, RuleStatus, RuleVerdict, Verdict, BUILTIN_RULE_SET};
use crate::error::Result;

/// One bridge's chapter.
#[derive(Debug, Clone, Serialize)]
pub struct BridgeSection {
    /// Anchor (`b1`, …).
    pub anchor: String,
    /// Id.
    pub id: String,
    /// Chapter title: id and name.
    pub title: String,
    /// Its HTML page, relative to `report.html`.
    pub page: String,
    /// Headline: "PASS", "FAIL" or "OUT OF SCOPE" (the verdict at the proposed speed).
    pub verdict: String,
    /// CSS / colour class of the verdict: `pass`, `fail`, `oos`.
    pub verdict_class: String,
    /// True when it passes.
    pub pass: bool,
    /// Headline sentence: verdict at the proposed speed, permissible speed and what sets it.
    pub headline: String,
    /// The governing case (none when nothing governs, e.g. no governing rule applies).
    pub governing: Option<GoverningCase>,
    /// The worst utilisation up to margin × the proposed speed, in one sentence.
    pub at_proposed_worst: Option<String>,
    /// Identification rows.
    pub identification: Vec<Item>,
    /// Input rows.
    pub inputs: Vec<Item>,
    /// Natural frequencies, Hz.
    pub frequencies: Vec<Item>,
    /// Predicted resonance speeds.
    pub predicted: Vec<ResonanceRow>,
    /// Observed resonance peaks.
    pub observed: Vec<ResonanceRow>,
    /// The runs that did not complete normally, summarised per track class.
    pub problems: Vec<Item>,
    /// The same runs one by one (the appendix lists them): every run that diverged or
    /// failed, and those that lost contact at a speed the verdict rests on (up to the margin ×
    /// the proposed speed, or the governing speed).
    pub runs: Vec<RunRow>,
    /// How many runs lost contact at the other speeds (counted in `problems`, listed in the
    /// bridge's CSV), and above which speed, km/h; `None` when every run is listed.
    pub runs_beyond: Option<RunsBeyond>,
    /// The jurisdiction of this bridge (governing and informative sets, comfort, environment).
    pub jurisdiction: Vec<Item>,
    /// The verdict at the proposed speed.
    pub at_proposed: LineSpeedVerdict,
    /// The verdict at the current speed, where the bridge states one.
    pub at_current: Option<LineSpeedVerdict>,
    /// Worst verdict of each rule over the assessed speeds (applicable rules only), grouped.
    pub worst: Vec<VerdictGroup>,
    /// The decisions beside the verdict (informative sets; comfort and environmental rules
    /// where they do not govern).
    pub side_by_side: Vec<SideRow>,
    /// Screening rules of the governing sets at the proposed speed.
    pub screening: Vec<ScreeningRow>,
    /// Characteristic values over the seeds: the governing quantity at every assessed speed.
    pub bands_governing: Option<BandTable>,
    /// Characteristic values over the seeds: every quantity at the proposed speed.
    pub bands_proposed: Option<BandTable>,
    /// The solution check (dt/2, h/2) of the governing and the proposed-speed case.
    pub solution_check: Vec<SolutionRow>,
    /// Rules that applied at no assessed speed, with the reason (listed once in the appendix).
    pub not_applicable: Vec<Item>,
    /// Figures in report order.
    pub figures: Vec<Figure>,
}

/// The case that sets the permissible speed, whole (from `results.json` `governing`).
#[derive(Debug, Clone, Serialize)]
pub struct GoverningCase {
    /// Rule id.
    pub rule_id: String,
    /// The rule set (code id) it belongs to.
    pub rule_set: String,
    /// Its kind (`limit`, `comfort`, …).
    pub kind: String,
    /// Document.
    pub document: String,
    /// Edition.
    pub edition: String,
    /// Clause.
    pub clause: String,
    /// Confidence of the rule's source (V2 / V1 / U; "-" for a built-in check).
    pub confidence: String,
    /// The quantity checked, with its unit.
    pub quantity: String,
    /// Value (the characteristic value over seeds), with its unit.
    pub value: String,
    /// How the value stands to the limit (">", "≤", "outside the range", …).
    pub relation: String,
    /// Limit, with its unit.
    pub limit: String,
    /// Utilisation value/limit ("-" where the rule defines none).
    pub utilisation: String,
    /// Speed, km/h and m/s.
    pub speed: String,
    /// Track class of the worst run ("-" for a bridge property).
    pub track: String,
    /// Its irregularity seed ("-" without irregularity).
    pub seed: String,
    /// Rules tied with it, each in short.
    pub ties: Vec<String>,
    /// `failure`, `validity`, `end_of_sweep`.
    pub cause: String,
    /// What limits the permissible speed, in words.
    pub limited_by: String,
    /// The margin factor and the limit speed against the permissible line speed, in words.
    pub margin: String,
    /// True when the solution check did not converge and the refined value is the one used.
    pub refined: bool,
    /// The case in one sentence.
    pub sentence: String,
    /// The case in short: rule, value against limit, speed (for lists of bridges).
    pub short: String,
    /// Statements on how far the number can be trusted: speed resolution, band over
    /// irregularity samples, solution check, wheel contact.
    pub checks: Vec<Item>,
}

/// The verdict at one line speed (proposed or current).
#[derive(Debug, Clone, Serialize)]
pub struct LineSpeedVerdict {
    /// "at the proposed speed" / "at the current speed".
    pub which: String,
    /// The line speed, km/h and m/s.
    pub speed: String,
    /// "PASS", "FAIL", "OUT OF SCOPE".
    pub verdict: String,
    /// `pass`, `fail`, `oos`.
    pub verdict_class: String,
    /// What was checked: the speeds up to margin × the line speed.
    pub checked: String,
    /// The governing rule with the largest utilisation up to margin × the line speed.
    pub worst: Option<String>,
    /// Every rule at the line speed itself, grouped.
    pub groups: Vec<VerdictGroup>,
}

/// A group of verdict rows (governing or informative sets, one rule kind).
#[derive(Debug, Clone, Serialize)]
pub struct VerdictGroup {
    /// Group title.
    pub title: String,
    /// The rows, failures first.
    pub rows: Vec<VerdictRow>,
}

/// One row of a verdict table.
#[derive(Debug, Clone, Serialize)]
pub struct VerdictRow {
    /// Rule id.
    pub rule_id: String,
    /// Document and clause.
    pub clause: String,
    /// What is checked (quantity and unit).
    pub quantity: String,
    /// Value.
    pub value: String,
    /// Limit (with comparison).
    pub limit: String,
    /// Utilisation value/limit.
    pub utilisation: String,
    /// "pass", "fail", "out of scope", "n/a".
    pub status: String,
    /// Reason when not applicable or out of scope, or the speed of the worst case.
    pub note: String,
}

/// One decision beside the verdict.
#[derive(Debug, Clone, Serialize)]
pub struct SideRow {
    /// The rule set, or `comfort` / `environmental`.
    pub basis: String,
    /// Limit speed under these rules, km/h.
    pub limit_kmh: String,
    /// Permissible line speed under these rules, km/h.
    pub permissible_kmh: String,
    /// What set the limit, in words.
    pub limited_by: String,
    /// Verdict at the proposed speed under these rules.
    pub verdict: String,
    /// Their governing case in short.
    pub governing: String,
}

/// One screening note.
#[derive(Debug, Clone, Serialize)]
pub struct ScreeningRow {
    /// Rule id.
    pub rule_id: String,
    /// Rule set.
    pub rule_set: String,
    /// Clause.
    pub clause: String,
    /// "further analysis required", "not required", "outside its range".
    pub outcome: String,
    /// Value against limit.
    pub value: String,
    /// What the outcome means.
    pub meaning: String,
}

/// Characteristic values over the irregularity seeds with their bands.
#[derive(Debug, Clone, Serialize)]
pub struct BandTable {
    /// Table title.
    pub title: String,
    /// Rows.
    pub rows: Vec<BandRow>,
}

/// One characteristic value and the band of the samples behind it.
#[derive(Debug, Clone, Serialize)]
pub struct BandRow {
    /// Speed, km/h.
    pub speed_kmh: String,
    /// Speed, m/s.
    pub speed_m_per_s: String,
    /// Quantity and unit.
    pub quantity: String,
    /// The characteristic value.
    pub value: String,
    /// Track class that sets it.
    pub track: String,
    /// Seed of the largest sample ("-" on smooth rail).
    pub seed: String,
    /// Number of samples.
    pub n: String,
    /// Smallest sample.
    pub min: String,
    /// Largest sample.
    pub max: String,
    /// Mean.
    pub mean: String,
    /// Sample standard deviation.
    pub sd: String,
    /// True for the speed of the governing case.
    pub governing: bool,
}

/// One solution check.
#[derive(Debug, Clone, Serialize)]
pub struct SolutionRow {
    /// `governing` or `proposed`.
    pub case: String,
    /// Speed, track class.
    pub at: String,
    /// Quantity and unit.
    pub quantity: String,
    /// Δt and element length of the assessed runs.
    pub resolution: String,
    /// The assessed value.
    pub base: String,
    /// The value with dt/2 and its relative change, %.
    pub half_dt: String,
    /// The value with h/2 and its relative change, %.
    pub half_h: String,
    /// Relative change with dt/2, %.
    pub change_dt: String,
    /// Relative change with h/2, %.
    pub change_h: String,
    /// The second refinement where one was run (dt/4 against dt/2, h/4 against h/2), or "-".
    pub finer: String,
    /// Tolerance, %.
    pub tolerance: String,
    /// "converged: the assessed value is used" or "not converged: the h/2 value … is used".
    pub outcome: String,
    /// True when converged.
    pub converged: bool,
}

/// One resonance row.
#[derive(Debug, Clone, Serialize)]
pub struct ResonanceRow {
    /// Harmonic n (or "-" when unmatched).
    pub n: String,
    /// Track class (observed) or "" (predicted).
    pub track: String,
    /// Speed, m/s.
    pub speed_m_per_s: String,
    /// Speed, km/h.
    pub speed_kmh: String,
    /// Speed parameter S1 = v/(2·f1·L).
    pub s1: String,
    /// Max midspan displacement at that speed, mm (observed only).
    pub displacement_mm: String,
}

/// The runs that lost contact at speeds no verdict rests on (not listed one by one).
#[derive(Debug, Clone, Serialize)]
pub struct RunsBeyond {
    /// Number of runs not listed.
    pub count: usize,
    /// The speed up to which every run is listed, km/h.
    pub above_kmh: String,
}

/// A run that did not complete normally.
#[derive(Debug, Clone, Serialize)]
pub struct RunRow {
    /// Track class.
    pub track: String,
    /// Speed, m/s.
    pub speed_m_per_s: String,
    /// Speed, km/h.
    pub speed_kmh: String,
    /// Irregularity seed ("-" without).
    pub seed: String,
    /// `contact_lost`, `diverged`, `failed`.
    pub status: String,
    /// Axle and time of the loss of contact, or the error.
    pub detail: String,
}

/// The run a figure re-runs: track, seed, speed.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RunKey {
    pub track: String,
    pub seed: Option<u64>,
    pub speed_m_per_s: f64,
}

impl RunKey {
    fn of(r: &RunResult) -> RunKey {
        RunKey {
            track: r.track.clone(),
            seed: r.seed,
            speed_m_per_s: r.speed_m_per_s,
        }
    }
}

/// "PASS", "FAIL", "OUT OF SCOPE".
pub(crate) fn verdict_word(v: Verdict) -> &'static str {
    match v {
        Verdict::Pass => "PASS",
        Verdict::Fail => "FAIL",
        Verdict::OutOfScope => "OUT OF SCOPE",
    }
}

/// The colour class of a verdict.
pub(crate) fn verdict_class(v: Verdict) -> &'static str {
    match v {
        Verdict::Pass => "pass",
        Verdict::Fail => "fail",
        Verdict::OutOfScope => "oos",
    }
}

/// What set the limit speed, in words.
pub(crate) fn limited_by_words(l: LimitedBy) -> &'static str {
    match l {
        LimitedBy::Failure => "a failure of a governing rule",
        LimitedBy::Validity => "the end of a governing rule's range of validity",
        LimitedBy::EndOfSweep => "the end of the sweep (every assessed speed passes)",
    }
}

/// "96.0 km/h (26.67 m/s)".
pub(crate) fn kmh_text(v_m_per_s: f64) -> String {
    format!(
        "{} km/h ({} m/s)",
        fixed(v_m_per_s * 3.6, 1),
        fixed(v_m_per_s, 2)
    )
}

pub(crate) fn rule_clause(codes: &Codes, id: &str) -> (String, String) {
    match codes.rule(id) {
        Some(rule) => (
            format!("{} ({}) {}", rule.document, rule.edition, rule.clause),
            format!("{} ({})", rule.quantity.id(), unit_text(&rule.unit)),
        ),
        None => match id {
            "SPANCHECK-RUN" => (
                "spancheck: every run completes (no divergence)".into(),
                "run status".into(),
            ),
            "SPANCHECK-CONTACT" => (
                "spancheck: every wheel keeps contact on the bridge and its transitions".into(),
                "min contact force (N)".into(),
            ),
            _ => (String::new(), String::new()),
        },
    }
}

fn compare_of(codes: &Codes, id: &str) -> &'static str {
    match id {
        "SPANCHECK-CONTACT" => ">=",
        "SPANCHECK-RUN" => "<=",
        _ => codes.rule(id).map_or("", |r| r.limit.compare()),
    }
}

/// The comparison as printed before a limit: "≤", "≥", or for a range "bound" (the verdict
/// holds the bound nearer the value).
fn compare_text(compare: &str) -> &'static str {
    match compare {
        "<=" => "≤",
        ">=" => "≥",
        "within" => "bound",
        _ => "",
    }
}

fn status_word(s: RuleStatus) -> &'static str {
    match s {
        RuleStatus::Pass => "pass",
        RuleStatus::Fail => "fail",
        RuleStatus::OutOfScope => "out of scope",
        RuleStatus::NotApplicable => "n/a",
    }
}

fn verdict_row(codes: &Codes, v: &RuleVerdict, note: String) -> VerdictRow {
    let (clause, quantity) = rule_clause(codes, &v.rule_id);
    let compare = compare_text(compare_of(codes, &v.rule_id));
    VerdictRow {
        rule_id: v.rule_id.clone(),
        clause,
        quantity,
        value: opt(v.value, sig),
        limit: opt(v.limit, |l| {
            format!("{compare} {}", sig(l)).trim().to_string()
        }),
        utilisation: opt(v.utilisation, |u| fixed(u, 3)),
        status: status_word(v.status).into(),
        note: match (&v.reason, note.is_empty()) {
            (Some(r), true) => r.clone(),
            (Some(r), false) => format!("{note}; {r}"),
            (None, _) => note,
        },
    }
}

/// Table order of verdict rows: failures first, then out of scope, passes, then rules that do
/// not apply (stable within each group, i.e. in rule-table order).
fn status_order(status: &str) -> u8 {
    match status {
        "fail" => 0,
        "out of scope" => 1,
        "pass" => 2,
        _ => 3,
    }
}

/// Status rank for "worst": fail > pass > out of scope > n/a; then utilisation.
fn worse(a: &RuleVerdict, b: &RuleVerdict) -> bool {
    let rank = |v: &RuleVerdict| match v.status {
        RuleStatus::Fail => 3,
        RuleStatus::Pass => 2,
        RuleStatus::OutOfScope => 1,
        RuleStatus::NotApplicable => 0,
    };
    (rank(a), a.utilisation.unwrap_or(f64::NEG_INFINITY))
        > (rank(b), b.utilisation.unwrap_or(f64::NEG_INFINITY))
}

/// The group of a verdict: governing or informative set, then kind; with the group's title,
/// which says whether the rules of the group can set the verdict of this bridge.
fn group_of(b: &BridgeResult, v: &RuleVerdict) -> (u8, String) {
    let j = &b.jurisdiction;
    let kind_order = |k: Kind| Kind::ALL.iter().position(|x| *x == k).unwrap_or(0) as u8;
    if v.rule_set == BUILTIN_RULE_SET {
        return (
            0,
            "Built-in checks of the model (governing limits on every bridge)".into(),
        );
    }
    match v.role {
        Role::Governing => {
            let what = match v.kind {
                Kind::Limit => {
                    "limit (safety or serviceability): a failure fails the bridge".into()
                }
                Kind::Comfort => match &j.comfort_level {
                    Some(l) if j.policy.comfort_governs => {
                        format!("comfort: governs (comfort level \"{l}\" asked)")
                    }
                    _ => "comfort: reported only (the inventory asks no comfort level)".into(),
                },
                Kind::Environmental => {
                    if j.policy.environmental_governs {
                        format!(
                            "environmental: governs (receptor basis: {})",
                            j.environmental_receptor_basis.as_deref().unwrap_or("-")
                        )
                    } else {
                        "environmental: reported only (the inventory does not let environmental \
                         criteria govern)"
                            .to_string()
                    }
                }
                Kind::Screening => {
                    "screening: whether a further analysis is needed, never a failure".into()
                }
                Kind::Informative => "informative: never a failure".into(),
            };
            (
                1 + kind_order(v.kind),
                format!("Governing rule sets · {what}"),
            )
        }
        Role::Informative => (
            10 + kind_order(v.kind),
            format!(
                "Informative rule sets (comparison only, never the verdict) · {}",
                v.kind.id()
            ),
        ),
    }
}

fn grouped(rows: Vec<(u8, String, VerdictRow)>) -> Vec<VerdictGroup> {
    let mut groups: BTreeMap<u8, VerdictGroup> = BTreeMap::new();
    for (k, title, r) in rows {
        groups
            .entry(k)
            .or_insert_with(|| VerdictGroup {
                title,
                rows: Vec::new(),
            })
            .rows
            .push(r);
    }
    groups.into_values().collect()
}

/// A range of validity: "≤ 160 km/h", "≥ 20 m", "5–40 m".
fn range_text(sc: &crate::compliance::ScopeLimit) -> String {
    match (sc.min, sc.max) {
        (Some(a), Some(b)) => format!("{}–{} {}", sig(a), sig(b), sc.unit),
        (None, Some(b)) => format!("≤ {} {}", sig(b), sc.unit),
        (Some(a), None) => format!("≥ {} {}", sig(a), sc.unit),
        (None, None) => "-".into(),
    }
}

/// " unit" for a value, or "" for a dimensionless one, as a reader writes it ([`unit_text`]).
fn unit_suffix(u: Option<&str>) -> String {
    u.filter(|u| !u.is_empty() && *u != "-")
        .map_or(String::new(), |u| format!(" {}", unit_text(u)))
}

/// A unit as the report prints it: the tables' and the results' ASCII powers (`m/s^2`,
/// `m^3`) as superscripts (`m/s²`); other powers (`m/s^1.75`) stay as written.
pub(crate) fn unit_text(u: &str) -> String {
    let mut out = String::with_capacity(u.len());
    let mut chars = u.chars().peekable();
    while let Some(c) = chars.next() {
        if c == '^' {
            let mut digits = String::new();
            while let Some(d) = chars
                .peek()
                .copied()
                .filter(|d| d.is_ascii_digit() || *d == '-' || *d == '.')
            {
                digits.push(d);
                chars.next();
            }
            match digits.as_str() {
                "2" => out.push('²'),
                "3" => out.push('³'),
                "4" => out.push('⁴'),
                "-1" => out.push_str("⁻¹"),
                "-2" => out.push_str("⁻²"),
                _ => {
                    out.push('^');
                    out.push_str(&digits);
                }
            }
        } else {
            out.push(c);
        }
    }
    out
}

/// A governing rule in short: "ID (set): value > limit unit, utilisation u".
pub(crate) fn rule_short(r: &GoverningRule, cause: LimitedBy) -> String {
    let unit = unit_suffix(r.unit.as_deref());
    if cause == LimitedBy::Validity {
        return format!(
            "{} ({}): outside its range of validity{}",
            r.rule_id,
            r.rule_set,
            r.scope.as_ref().map_or(String::new(), |sc| format!(
                " ({} = {} {}, valid {})",
                sc.variable,
                sig(sc.value),
                sc.unit,
                range_text(sc)
            ))
        );
    }
    let (rel, _) = relation(r, cause);
    match (r.value, r.limit) {
        (Some(v), Some(l)) => format!(
            "{} ({}): {}{unit} {rel} {}{unit}{}",
            r.rule_id,
            r.rule_set,
            sig(v),
            sig(l),
            r.utilisation
                .map_or(String::new(), |u| format!(", utilisation {}", fixed(u, 3)))
        ),
        _ => format!(
            "{} ({}){}",
            r.rule_id,
            r.rule_set,
            r.reason
                .as_ref()
                .map_or(String::new(), |x| format!(": {x}"))
        ),
    }
}

/// How the value stands to the limit, and the same in words.
fn relation(r: &GoverningRule, cause: LimitedBy) -> (&'static str, &'static str) {
    let fails = cause == LimitedBy::Failure || r.utilisation.is_some_and(|u| u > 1.0);
    match (r.compare.as_deref(), fails) {
        (Some(">="), true) => ("<", "below"),
        (Some(">="), false) => ("≥", "at or above"),
        (Some("within"), true) => ("outside", "outside"),
        (Some("within"), false) => ("within", "within"),
        (_, true) => (">", "above"),
        (_, false) => ("≤", "at or below"),
    }
}

/// The governing case in one line (rule, source, value against limit, speed, track, seed,
/// ties) — for `governing` and `at_*_speed.worst`.
#[must_use]
pub fn governing_text(g: &Governing) -> String {
    let r = &g.rule;
    let at = format!(
        "at {}{}{}",
        kmh_text(g.speed_m_per_s),
        r.track
            .as_ref()
            .map_or(String::new(), |t| format!(", track {t}")),
        r.seed.map_or(String::new(), |s| format!(", seed {s}"))
    );
    let source = format!("{} ({}) {}", r.document, r.edition, r.clause)
        .trim()
        .to_string();
    let ties = if g.tied_with.is_empty() {
        String::new()
    } else {
        format!(
            "; tied with {}",
            g.tied_with
                .iter()
                .map(|t| rule_short(t, g.cause))
                .collect::<Vec<_>>()
                .join("; ")
        )
    };
    let unit = unit_suffix(r.unit.as_deref());
    let what = match g.cause {
        LimitedBy::Validity => format!(
            "outside its range of validity{}{}",
            r.scope.as_ref().map_or(String::new(), |sc| format!(
                " ({} = {} {}, valid {})",
                sc.variable,
                sig(sc.value),
                sc.unit,
                range_text(sc)
            )),
            r.reason
                .as_ref()
                .map_or(String::new(), |x| format!(": {x}"))
        ),
        _ => match (r.value, r.limit) {
            (Some(v), Some(l)) => format!(
                "{}{unit} {} {}{unit}{}",
                sig(v),
                relation(r, g.cause).0,
                sig(l),
                r.utilisation
                    .map_or(String::new(), |u| format!(", utilisation {}", fixed(u, 3)))
            ),
            _ => r.reason.clone().unwrap_or_default(),
        },
    };
    format!(
        "{} ({}, {}; {source}): {what} {at}{ties}",
        r.rule_id,
        r.rule_set,
        r.kind.id()
    )
}

/// The governing case of a bridge and the run behind it (see the module doc).
pub(crate) fn governing_case(
    inp: &Inputs<'_>,
    b: &BridgeResult,
) -> Option<(GoverningCase, Option<RunKey>)> {
    let g = b.governing.as_ref()?;
    let r = &g.rule;
    let margin_factor = inp.results.settings.speed_margin_factor;
    let unit = unit_suffix(r.unit.as_deref());
    let quantity = match r.quantity {
        Some(q) => format!(
            "{} ({})",
            q.id(),
            unit_text(r.unit.as_deref().unwrap_or(q.unit()))
        ),
        None => rule_clause(inp.codes, &r.rule_id).1,
    };
    let (relation, _) = relation(r, g.cause);
    let (value, relation, limit) = match g.cause {
        LimitedBy::Validity => match &r.scope {
            Some(sc) => (
                format!("{} = {} {}", sc.variable, sig(sc.value), sc.unit),
                "outside the range of validity".to_string(),
                range_text(sc),
            ),
            None => (
                opt(r.value, sig),
                "outside the range of validity".into(),
                opt(r.limit, sig),
            ),
        },
        _ => (
            opt(r.value, |v| format!("{}{unit}", sig(v))),
            relation.to_string(),
            opt(r.limit, |l| format!("{}{unit}", sig(l))),
        ),
    };
    let refined = b
        .solution_check
        .iter()
        .any(|c| c.case == "governing" && !c.converged);
    let limit_speed = b.limit_speed_kmh;
    let margin = format!(
        "speed margin factor {} (EN 1991-2 §6.4.6.2(1)): limit speed {} km/h{}, permissible line \
         speed {} km/h = limit speed / {}",
        sig(margin_factor),
        opt(limit_speed, |v| fixed(v, 1)),
        match b.limit_resolution_kmh {
            Some(0.0) => " (exact: the edge of a validity range)".to_string(),
            Some(x) => format!(" (known to {} km/h)", sig(x)),
            None => String::new(),
        },
        opt(b.permissible_speed_kmh, |v| fixed(v, 1)),
        sig(margin_factor)
    );
    let limited_by = limited_by_words(b.permissible_speed_limited_by).to_string();
    let sentence = format!("{}.", governing_text(g));
    let short = format!(
        "{} at {} km/h",
        rule_short(r, g.cause),
        fixed(g.speed_kmh, 1)
    );
    let checks = governing_checks(inp, b, g);
    let key = r.track.as_ref().map(|t| RunKey {
        track: t.clone(),
        seed: r.seed,
        speed_m_per_s: g.speed_m_per_s,
    });
    // The figure re-runs a run the sweep holds; a validity limit's speed may be the exact edge.
    let key = key.filter(|k| {
        b.runs
            .iter()
            .any(|x| x.track == k.track && x.seed == k.seed && x.speed_m_per_s == k.speed_m_per_s)
    });
    Some((
        GoverningCase {
            rule_id: r.rule_id.clone(),
            rule_set: r.rule_set.clone(),
            kind: r.kind.id().into(),
            document: r.document.clone(),
            edition: r.edition.clone(),
            clause: r.clause.clone(),
            confidence: r
                .confidence
                .map_or_else(|| "-".into(), |c| c.tag().to_string()),
            quantity,
            value,
            relation,
            limit,
            utilisation: opt(r.utilisation, |u| fixed(u, 3)),
            speed: kmh_text(g.speed_m_per_s),
            track: r.track.clone().unwrap_or_else(|| "-".into()),
            seed: r.seed.map_or_else(|| "-".into(), |s| s.to_string()),
            ties: g.tied_with.iter().map(|t| rule_short(t, g.cause)).collect(),
            cause: match g.cause {
                LimitedBy::Failure => "failure",
                LimitedBy::Validity => "validity",
                LimitedBy::EndOfSweep => "end_of_sweep",
            }
            .into(),
            limited_by,
            margin,
            refined,
            sentence,
            short,
            checks,
        },
        key,
    ))
}

/// The characteristic value of `q` at the assessed speed `v`, if the results carry it.
fn quantity_at(
    b: &BridgeResult,
    v: f64,
    q: Quantity,
) -> Option<&crate::compliance::CharacteristicValue> {
    b.speeds
        .iter()
        .find(|s| s.speed_m_per_s == v)?
        .quantities
        .iter()
        .find(|c| c.quantity == q)
}

/// The second refinements of a check, "dt/4 x (±y % on dt/2)" and the like, or `None`.
fn finer_text(c: &SolutionCheck, pct: impl Fn(Option<f64>) -> String) -> Option<String> {
    let parts: Vec<String> = [
        ("dt/4", "dt/2", c.quarter_dt, c.relative_change_dt_quarter),
        ("h/4", "h/2", c.quarter_h, c.relative_change_h_quarter),
    ]
    .into_iter()
    .filter_map(|(name, from, x, r)| {
        x.map(|x| format!("{} ({name}, {} on {from})", sig(x), pct(r)))
    })
    .collect();
    (!parts.is_empty()).then(|| parts.join(", "))
}

/// Whether the value used is settled, in words, for a check that did not converge at the
/// first refinement.
fn settled_text(c: &SolutionCheck) -> &'static str {
    if c.settled() {
        "the second refinement changed it by no more than the tolerance"
    } else {
        "NOT settled by the second refinement either: treat the verdict as undecided"
    }
}

fn solution_text(c: &SolutionCheck) -> String {
    let pct = |x: Option<f64>| opt(x, |x| format!("{:+.2} %", x * 100.0));
    let finer = finer_text(c, pct).map_or(String::new(), |f| format!("; then {f}"));
    format!(
        "{} re-run with dt/2 and h/2 (dt {} s, h {} m): {} → {} (dt/2, {}), {} (h/2, {}){finer}; \
         tolerance {} %: {}",
        c.quantity.id(),
        sig(c.dt_s),
        sig(c.element_length_m),
        sig(c.base),
        opt(c.half_dt, sig),
        pct(c.relative_change_dt),
        opt(c.half_h, sig),
        pct(c.relative_change_h),
        sig(c.tolerance * 100.0),
        if c.converged {
            "converged, the assessed value is used".to_string()
        } else {
            format!(
                "NOT converged: the refined value {} ({}) is used in the verdict; {}",
                sig(c.used_value),
                used_label(&c.used),
                settled_text(c)
            )
        }
    )
}

/// What the results say about how far the governing number can be trusted.
fn governing_checks(inp: &Inputs<'_>, b: &BridgeResult, g: &Governing) -> Vec<Item> {
    let settings = &inp.results.settings;
    let mut out = Vec::new();
    out.push(Item::new(
        "Speed resolution",
        match (b.limit_resolution_kmh, b.limit_speed_kmh) {
            (Some(0.0), Some(l)) => format!(
                "the limit speed {} km/h is exact: the edge of a governing rule's range of \
                 validity was assessed",
                fixed(l, 1)
            ),
            (Some(x), Some(l)) => format!(
                "the limit speed {} km/h is the last passing assessed speed; the first \
                 non-passing one is at most {} km/h above it (bisection)",
                fixed(l, 1),
                sig(x)
            ),
            (None, Some(l)) => format!(
                "the limit speed {} km/h is the highest assessed speed: no faster speed was \
                 assessed",
                fixed(l, 1)
            ),
            (_, None) => "the lowest assessed speed does not pass: there is no limit speed".into(),
        },
    ));
    let band = r_band(b, g);
    out.push(Item::new(
        "Irregularity samples",
        match (settings.irregularity_class, band) {
            (None, _) => "smooth rail: no irregularity, one run per speed and track".into(),
            (Some(_), Some(c)) => format!(
                "{} = {} over {} of track {} (min {}, max {}, mean {}, sd {}); the \
                 largest sample is seed {}",
                settings.seed_statistic.word(),
                sig(c.value),
                if c.band.n == 1 {
                    "1 seed".to_string()
                } else {
                    format!("{} seeds", c.band.n)
                },
                c.track,
                sig(c.band.min),
                sig(c.band.max),
                sig(c.band.mean),
                sig(c.band.sd),
                c.seed.map_or_else(|| "-".into(), |s| s.to_string())
            ),
            (Some(_), None) => format!(
                "{} seeds, statistic {}; no band for this case in the results",
                settings.seeds.len(),
                settings.seed_statistic.word()
            ),
        },
    ));
    let check = b.solution_check.iter().find(|c| c.case == "governing");
    out.push(Item::new(
        "Solution check",
        match check {
            Some(c) => solution_text(c),
            None => "not in these results (solution_check = false, or nothing numerical \
                     governs)"
                .into(),
        },
    ));
    if g.rule.rule_id == "SPANCHECK-CONTACT" {
        out.push(Item::new(
            "Wheel contact",
            "a wheel lost contact on the bridge or its transitions: the linear bilateral \
             contact model is not physical after the loss, so these runs supply no number to \
             any value or curve",
        ));
    }
    out
}

/// The band of the governing value, where the results carry it.
fn r_band<'a>(
    b: &'a BridgeResult,
    g: &Governing,
) -> Option<&'a crate::compliance::CharacteristicValue> {
    quantity_at(b, g.speed_m_per_s, g.rule.quantity?)
}

fn loss_text(r: &RunResult) -> String {
    let place = r
        .contact_loss_x_m
        .map_or(String::new(), |x| format!(", x = {} m", fixed(x, 1)));
    let on = if r.contact_lost_on_bridge {
        " on the bridge"
    } else {
        " off the bridge"
    };
    match (r.contact_loss_axle, r.contact_loss_time_s) {
        (Some(a), Some(t)) => format!("axle {} at t = {} s{place}{on}", a + 1, fixed(t, 3)),
        _ => format!("contact lost{on}"),
    }
}

/// The verdict at a line speed.
fn line_speed_verdict(
    codes: &Codes,
    b: &BridgeResult,
    sv: &SpeedVerdict,
    which: &str,
    margin: f64,
    never: &[String],
) -> LineSpeedVerdict {
    let mut rows: Vec<(u8, String, VerdictRow)> = sv
        .verdicts
        .verdicts
        .iter()
        .filter(|v| !never.contains(&v.rule_id))
        .map(|v| {
            let (k, t) = group_of(b, v);
            (k, t, verdict_row(codes, v, String::new()))
        })
        .collect();
    rows.sort_by_key(|(k, _, r)| (*k, status_order(&r.status)));
    LineSpeedVerdict {
        which: which.into(),
        speed: kmh_text(sv.speed_m_per_s),
        verdict: verdict_word(sv.verdict).into(),
        verdict_class: verdict_class(sv.verdict).into(),
        checked: format!(
            "every assessed speed up to {} × the line speed = {}",
            sig(margin),
            kmh_text(sv.checked_up_to_m_per_s)
        ),
        worst: sv.worst.as_ref().map(governing_text),
        groups: grouped(rows),
    }
}

fn band_row(speed: f64, c: &crate::compliance::CharacteristicValue, governing: bool) -> BandRow {
    BandRow {
        speed_kmh: fixed(speed * 3.6, 1),
        speed_m_per_s: fixed(speed, 2),
        quantity: format!("{} ({})", c.quantity.id(), unit_text(c.quantity.unit())),
        value: sig(c.value),
        track: c.track.clone(),
        seed: c.seed.map_or_else(|| "-".into(), |s| s.to_string()),
        n: c.band.n.to_string(),
        min: sig(c.band.min),
        max: sig(c.band.max),
        mean: sig(c.band.mean),
        sd: sig(c.band.sd),
        governing,
    }
}

fn solution_row(c: &SolutionCheck) -> SolutionRow {
    let pct = |x: Option<f64>| opt(x, |x| format!("{:+.2}", x * 100.0));
    SolutionRow {
        case: c.case.clone(),
        at: format!("{}, track {}", kmh_text(c.speed_m_per_s), c.track),
        quantity: format!("{} ({})", c.quantity.id(), unit_text(c.quantity.unit())),
        resolution: format!("dt {} s, h {} m", sig(c.dt_s), sig(c.element_length_m)),
        base: sig(c.base),
        half_dt: format!("{} ({} %)", opt(c.half_dt, sig), pct(c.relative_change_dt)),
        half_h: format!("{} ({} %)", opt(c.half_h, sig), pct(c.relative_change_h)),
        change_dt: pct(c.relative_change_dt),
        change_h: pct(c.relative_change_h),
        finer: finer_text(c, |x| format!("{} %", pct(x))).unwrap_or_else(|| "-".into()),
        tolerance: sig(c.tolerance * 100.0),
        outcome: if c.converged {
            "converged".into()
        } else {
            format!(
                "NOT converged: the {} value {} is used; {}",
                used_label(&c.used),
                sig(c.used_value),
                if c.settled() {
                    "settled at the second refinement"
                } else {
                    "NOT settled at the second refinement"
                }
            )
        },
        converged: c.converged,
    }
}

/// The model against the measured first frequency, before and after calibration.
fn calibration_text(c: &crate::model::Calibration, br: &crate::model::Bridge) -> String {
    use crate::model::CalibrationMethod;
    let gap = |f: f64| {
        let pct = (f / c.measured_frequency_hz - 1.0) * 100.0;
        // A gap that rounds to zero prints as +0.0, not −0.0.
        format!("{:+.1} %", if pct.abs() < 0.05 { 0.0 } else { pct })
    };
    let mut t = format!(
        "measured f1 {} Hz; the model as given {} Hz ({} against the measurement)",
        sig(c.measured_frequency_hz),
        sig(c.given_frequency_hz),
        gap(c.given_frequency_hz)
    );
    let after = br.first_frequency_hz();
    match c.method {
        CalibrationMethod::None => {
            t.push_str("; calibrate = none: the model is used as given");
        }
        CalibrationMethod::Mass => t.push_str(&format!(
            "; calibrate = mass: mass per length × {} ({} → {} kg/m), model f1 now {} Hz ({})",
            fixed(c.factor, 4),
            sig(c.given_mass_per_length_kg_per_m),
            sig(br.mass_per_length_kg_per_m),
            sig(after),
            gap(after)
        )),
        CalibrationMethod::Stiffness => t.push_str(&format!(
            "; calibrate = stiffness: Young's modulus × {} ({} → {} GPa), model f1 now {} Hz ({})",
            fixed(c.factor, 4),
            sig(c.given_youngs_modulus_pa / 1e9),
            sig(br.youngs_modulus_pa / 1e9),
            sig(after),
            gap(after)
        )),
    }
    if let Some(z) = c.measured_damping_ratio {
        t.push_str(&if c.method == CalibrationMethod::None {
            format!(
                "; measured damping ratio {} % (the model keeps {} %)",
                sig(z * 100.0),
                sig(c.given_damping_ratio * 100.0)
            )
        } else {
            format!(
                "; damping ratio {} % as given → {} % measured",
                sig(c.given_damping_ratio * 100.0),
                sig(z * 100.0)
            )
        });
    }
    t
}

/// "dt/2", "h/2" or the word as stored.
fn used_label(used: &str) -> &str {
    match used {
        "half_dt" => "dt/2",
        "half_h" => "h/2",
        "quarter_dt" => "dt/4",
        "quarter_h" => "h/4",
        u => u,
    }
}

/// The proposed-speed run the time-history figure shows: the governing run's track and seed
/// where the sweep has it at that speed, else the run with the largest midspan displacement
/// there (completed runs first).
pub(crate) fn proposed_run(b: &BridgeResult, gov: Option<&RunKey>) -> Option<RunKey> {
    let v = b.at_proposed_speed.speed_m_per_s;
    let at: Vec<&RunResult> = b.runs.iter().filter(|r| r.speed_m_per_s == v).collect();
    if let Some(g) = gov {
        if let Some(r) = at.iter().find(|r| r.track == g.track && r.seed == g.seed) {
            return Some(RunKey::of(r));
        }
    }
    at.iter()
        .max_by(|a, c| {
            (a.status == "ok").cmp(&(c.status == "ok")).then(
                a.max_midspan_displacement_m
                    .unwrap_or(f64::NEG_INFINITY)
                    .total_cmp(&c.max_midspan_displacement_m.unwrap_or(f64::NEG_INFINITY)),
            )
        })
        .map(|r| RunKey::of(r))
}

/// Without a governing case: the governing resonance run, i.e. the observed peak with the
/// largest midspan displacement, else the completed run with the largest displacement.
pub(crate) fn resonance_run(b: &BridgeResult) -> Option<RunKey> {
    let best = |a: &&RunResult, c: &&RunResult| {
        a.max_midspan_displacement_m
            .unwrap_or(f64::NEG_INFINITY)
            .total_cmp(&c.max_midspan_displacement_m.unwrap_or(f64::NEG_INFINITY))
    };
    let peak = b.observed_resonances.iter().max_by(|a, c| {
        a.max_midspan_displacement_m
            .total_cmp(&c.max_midspan_displacement_m)
    });
    match peak {
        Some(p) => b
            .runs
            .iter()
            .filter(|r| r.track == p.track && r.speed_m_per_s == p.speed_m_per_s)
            .max_by(best),
        None => b.runs.iter().filter(|r| r.status == "ok").max_by(best),
    }
    .map(RunKey::of)
}

fn headline(b: &BridgeResult, margin: f64, gov: Option<&GoverningCase>) -> String {
    let at = format!(
        "{} at the proposed {} km/h (every assessed speed up to {} × {} = {} km/h checked).",
        match b.verdict {
            Verdict::Pass => "Passes",
            Verdict::Fail => "Fails",
            Verdict::OutOfScope => "Cannot be certified (out of scope)",
        },
        fixed(b.proposed_speed_kmh, 1),
        sig(margin),
        fixed(b.proposed_speed_kmh, 1),
        fixed(b.at_proposed_speed.checked_up_to_m_per_s * 3.6, 1)
    );
    let limit = match (b.permissible_speed_kmh, b.limit_speed_kmh) {
        (Some(p), Some(l)) => format!(
            " Permissible line speed {} km/h ({} m/s): the limit speed {} km/h over the margin \
             {}, limited by {}.",
            fixed(p, 1),
            fixed(p / 3.6, 2),
            fixed(l, 1),
            sig(margin),
            limited_by_words(b.permissible_speed_limited_by)
        ),
        _ => " No permissible speed: the lowest assessed speed does not pass.".to_string(),
    };
    match gov {
        Some(g) => format!("{at}{limit} Governing: {}", g.sentence),
        None => format!("{at}{limit}"),
    }
}

#[allow(clippy::too_many_lines)]
pub(crate) fn bridge_section(
    inp: &Inputs<'_>,
    b: &BridgeResult,
    anchor: String,
) -> Result<BridgeSection> {
    let codes = inp.codes;
    let inv = inp.inventory;
    let settings = &inp.results.settings;
    let tracks = &settings.tracks;
    let bridge = inv.bridge(&b.id);
    let f1 = b.frequencies_hz[0];
    let pass = b.verdict == Verdict::Pass;
    let margin = settings.speed_margin_factor;
    let gov = governing_case(inp, b);
    let headline = headline(b, margin, gov.as_ref().map(|g| &g.0));
    let it = Item::new;
    let mut identification = vec![it("Id", b.id.clone())];
    if let Some(n) = &b.name {
        identification.push(it("Name", n.clone()));
    }
    if let Some(l) = &b.line {
        identification.push(it("Line", l.clone()));
    }
    if let Some(c) = b.chainage_km {
        identification.push(it("Chainage (km)", fixed(c, 3)));
    }
    let mut inputs = vec![it("Span L (m)", fixed(b.span_m, 2))];
    if let Some(br) = bridge {
        inputs.push(it(
            "Young's modulus E (GPa)",
            sig(br.youngs_modulus_pa / 1e9),
        ));
        inputs.push(it("Second moment of area I (m⁴)", sig(br.second_moment_m4)));
        inputs.push(it(
            "Flexural rigidity EI (N·m²)",
            format!("{:.4e}", br.flexural_rigidity_n_m2()),
        ));
        inputs.push(it(
            "Mass per length m (kg/m)",
            sig(br.mass_per_length_kg_per_m),
        ));
        inputs.push(match br.en1991_2_bridge_type {
            None => it(
                "Damping ratio ζ (modes 1–2)",
                format!("{} %", sig(br.damping_ratio * 100.0)),
            ),
            Some(t) => it(
                "Damping ratio ζ (f1 and the deck filter's cut-off)",
                format!(
                    "{} % — EN 1991-2 Table 6.6 lower bound for {} at L = {} m{}; the same ζ at \
                     f1 and at the highest frequency considered, less between (Rayleigh)",
                    sig(br.damping_ratio * 100.0),
                    t.name().replace('_', " "),
                    fixed(br.span_m, 2),
                    if br.en1991_2_additional_damping_ratio > 0.0 {
                        format!(
                            ", including Δζ = {} % (Fig. 6.15, moving forces)",
                            sig(br.en1991_2_additional_damping_ratio * 100.0)
                        )
                    } else {
                        String::new()
                    }
                ),
            ),
        });
        if let Some(c) = &br.calibration {
            inputs.push(it(
                "Calibration to the measured f1",
                calibration_text(c, br),
            ));
        }
        inputs.push(it("Element length (m)", sig(br.element_length_m)));
        inputs.push(it("Track type", br.site.track_type.clone()));
    }
    inputs.push(it("Track classes", tracks.join(", ")));
    if let Some(t) = inv.train(&settings.train) {
        let layout = t.layout(&inv.vehicles);
        let load: f64 = layout.axles.iter().map(|a| a.load_n).sum();
        inputs.push(it(
            "Train",
            format!(
                "{} — {} coaches, {} axles, length {} m, total static load {} kN",
                t.name.clone().unwrap_or_else(|| t.id.clone()),
                layout.coaches.len(),
                layout.axles.len(),
                fixed(layout.length_m, 2),
                fixed(load / 1e3, 1)
            ),
        ));
    }
    inputs.push(it(
        "Speeds assessed",
        format!(
            "{} speeds, {}–{} m/s",
            b.speeds.len(),
            opt(b.speeds.first().map(|s| s.speed_m_per_s), sig),
            opt(b.speeds.last().map(|s| s.speed_m_per_s), sig)
        ),
    ));
    if let Some(c) = b.current_speed_kmh {
        inputs.push(it("Current line speed (km/h)", fixed(c, 1)));
    }
    inputs.push(it("Proposed speed (km/h)", fixed(b.proposed_speed_kmh, 1)));
    if !b.static_midspan_displacement_m.is_empty() {
        inputs.push(Item::new(
            "Static midspan deflection under the train (mm)",
            b.static_midspan_displacement_m
                .iter()
                .map(|(t, d)| format!("{t} {}", fixed(d * 1e3, 3)))
                .collect::<Vec<_>>()
                .join(", "),
        ));
    }
    let frequencies = b
        .frequencies_hz
        .iter()
        .enumerate()
        .map(|(i, f)| Item::new(format!("f{} (Hz)", i + 1), fixed(*f, 3)))
        .collect();
    let predicted = b
        .predicted_resonances
        .iter()
        .map(|p| ResonanceRow {
            n: p.n.to_string(),
            track: String::new(),
            speed_m_per_s: fixed(p.speed_m_per_s, 2),
            speed_kmh: fixed(p.speed_m_per_s * 3.6, 1),
            s1: fixed(p.s1, 4),
            displacement_mm: String::new(),
        })
        .collect();
    let observed = b
        .observed_resonances
        .iter()
        .map(|o| ResonanceRow {
            n: o.matched_n.map_or_else(|| "-".into(), |n| n.to_string()),
            track: o.track.clone(),
            speed_m_per_s: fixed(o.speed_m_per_s, 2),
            speed_kmh: fixed(o.speed_m_per_s * 3.6, 1),
            s1: fixed(o.speed_m_per_s / (2.0 * f1 * b.span_m), 4),
            displacement_mm: fixed(o.max_midspan_displacement_m * 1e3, 3),
        })
        .collect();
    // The speeds the verdict rests on: up to the margin × the proposed speed, and the
    // governing case's own (it may lie above them).
    let checked = b.at_proposed_speed.checked_up_to_m_per_s;
    let gov_speed = b.governing.as_ref().map(|g| g.speed_m_per_s);
    let bears = |v: f64| v <= checked * (1.0 + 1e-9) || Some(v) == gov_speed;
    let listed =
        |r: &&RunResult| r.status != "ok" && (r.status != "contact_lost" || bears(r.speed_m_per_s));
    let beyond = b
        .runs
        .iter()
        .filter(|r| r.status == "contact_lost" && !bears(r.speed_m_per_s))
        .count();
    let runs_beyond = (beyond > 0).then(|| RunsBeyond {
        count: beyond,
        above_kmh: fixed(checked * 3.6, 1),
    });
    let runs: Vec<RunRow> = b
        .runs
        .iter()
        .filter(listed)
        .map(|r| RunRow {
            track: r.track.clone(),
            speed_m_per_s: fixed(r.speed_m_per_s, 2),
            speed_kmh: fixed(r.speed_m_per_s * 3.6, 1),
            seed: r.seed.map_or_else(|| "-".into(), |s| s.to_string()),
            status: r.status.clone(),
            detail: if r.status == "contact_lost" {
                loss_text(r)
            } else {
                r.error.clone().unwrap_or_default()
            },
        })
        .collect();
    let problems = problems_summary(b, tracks);
    // Worst verdict of each rule over the assessed speeds, and where it went out of scope.
    let mut worst_of: BTreeMap<&str, (usize, &RuleVerdict, f64)> = BTreeMap::new();
    let mut out_of_scope: BTreeMap<&str, (usize, f64)> = BTreeMap::new();
    for sv in &b.speeds {
        for (i, v) in sv.verdicts.iter().enumerate() {
            if v.status == RuleStatus::OutOfScope {
                let e = out_of_scope
                    .entry(v.rule_id.as_str())
                    .or_insert((0, sv.speed_m_per_s));
                e.0 += 1;
            }
            match worst_of.get(v.rule_id.as_str()) {
                Some((_, w, _)) if !worse(v, w) => {}
                _ => {
                    let order = worst_of.get(v.rule_id.as_str()).map_or(i, |e| e.0);
                    worst_of.insert(&v.rule_id, (order, v, sv.speed_m_per_s));
                }
            }
        }
    }
    let mut worst: Vec<(u8, usize, String, VerdictRow)> = worst_of
        .values()
        .map(|(order, v, speed)| {
            let (k, title) = group_of(b, v);
            let mut note = format!("at {}", kmh_text(*speed));
            if v.status != RuleStatus::OutOfScope {
                if let Some((n, from)) = out_of_scope.get(v.rule_id.as_str()) {
                    note += &format!(
                        "; out of scope at {n} assessed speed{} from {} km/h",
                        if *n == 1 { "" } else { "s" },
                        fixed(from * 3.6, 1)
                    );
                }
            }
            (k, *order, title, verdict_row(codes, v, note))
        })
        .collect();
    worst.sort_by_key(|(k, o, _, r)| (*k, status_order(&r.status), *o));
    // A rule not applicable anywhere in the range is listed once (in the appendix), with its
    // reason; the tables keep the rules that were checked.
    let (worst, never): (Vec<_>, Vec<_>) = worst
        .into_iter()
        .partition(|(_, _, _, r)| r.status != "n/a");
    let never_ids: Vec<String> = never.iter().map(|(_, _, _, r)| r.rule_id.clone()).collect();
    let not_applicable = never
        .into_iter()
        .map(|(_, _, _, r)| Item {
            label: r.rule_id,
            value: r.note,
        })
        .collect();
    let worst = grouped(worst.into_iter().map(|(k, _, t, r)| (k, t, r)).collect());
    let at_proposed = line_speed_verdict(
        codes,
        b,
        &b.at_proposed_speed,
        "at the proposed speed",
        margin,
        &never_ids,
    );
    let at_current = b
        .at_current_speed
        .as_ref()
        .map(|sv| line_speed_verdict(codes, b, sv, "at the current speed", margin, &never_ids));
    let at_proposed_worst = b.at_proposed_speed.worst.as_ref().map(governing_text);
    let jurisdiction = {
        let j = &b.jurisdiction;
        let list = |v: &[String]| {
            if v.is_empty() {
                "none".to_string()
            } else {
                v.join(", ")
            }
        };
        vec![
            it("Governing rule sets", list(&j.governing_rule_sets)),
            it(
                "Informative rule sets (comparison only)",
                list(&j.informative_rule_sets),
            ),
            it(
                "Comfort level",
                match &j.comfort_level {
                    Some(l) => format!("{l}: comfort rules of the governing sets govern"),
                    None => {
                        "none asked: comfort rules are reported and never fail the bridge".into()
                    }
                },
            ),
            it(
                "Environmental criteria",
                if j.policy.environmental_governs {
                    format!(
                        "govern; receptor basis: {}",
                        j.environmental_receptor_basis.as_deref().unwrap_or("-")
                    )
                } else {
                    "reported beside the verdict; they do not govern".into()
                },
            ),
        ]
    };
    let side_by_side = b
        .side_by_side
        .iter()
        .map(|d| SideRow {
            basis: d.basis.clone(),
            limit_kmh: opt(d.limit_speed_m_per_s, |v| fixed(v * 3.6, 1)),
            permissible_kmh: opt(d.permissible_speed_m_per_s, |v| fixed(v * 3.6, 1)),
            limited_by: match d.limited_by {
                LimitedBy::Failure => "failure",
                LimitedBy::Validity => "end of validity",
                LimitedBy::EndOfSweep => "end of sweep",
            }
            .into(),
            verdict: verdict_word(d.verdict_at_proposed).into(),
            governing: d.governing.as_ref().map_or_else(
                || "-".into(),
                |g| {
                    format!(
                        "{} at {} km/h",
                        rule_short(&g.rule, g.cause),
                        fixed(g.speed_kmh, 1)
                    )
                },
            ),
        })
        .collect();
    let screening = b
        .screening
        .iter()
        .map(|n| ScreeningRow {
            rule_id: n.rule_id.clone(),
            rule_set: n.rule_set.clone(),
            clause: n.clause.clone(),
            outcome: match n.further_analysis_required {
                Some(true) => "further analysis required",
                Some(false) => "no further analysis required",
                None => "outside its range: does not decide",
            }
            .into(),
            value: match (n.value, n.limit) {
                (Some(v), Some(l)) => format!("{} vs {}", sig(v), sig(l)),
                (Some(v), None) => sig(v),
                _ => "-".into(),
            },
            meaning: n.meaning.clone(),
        })
        .collect();
    let gov_quantity = b.governing.as_ref().and_then(|g| g.rule.quantity);
    let above = b.speeds.iter().filter(|s| !bears(s.speed_m_per_s)).count();
    let bands_governing = gov_quantity.and_then(|q| {
        let rows: Vec<BandRow> = b
            .speeds
            .iter()
            .filter(|s| bears(s.speed_m_per_s))
            .filter_map(|s| {
                s.quantities
                    .iter()
                    .find(|c| c.quantity == q)
                    .map(|c| band_row(s.speed_m_per_s, c, Some(s.speed_m_per_s) == gov_speed))
            })
            .collect();
        (!rows.is_empty()).then(|| BandTable {
            title: format!(
                "Governing quantity {} ({}) at every assessed speed up to {} × the proposed \
                 speed, {}, and at the governing speed: the characteristic value ({}) over the \
                 seeds of the track class that sets it, and the band of those samples{}",
                q.id(),
                unit_text(q.unit()),
                sig(settings.speed_margin_factor),
                kmh_text(checked),
                settings.seed_statistic.word(),
                if above > 0 {
                    format!(
                        " ({above} speeds above it, on which no verdict rests: results.json, \
                         speeds[].quantities)"
                    )
                } else {
                    String::new()
                }
            ),
            rows,
        })
    });
    let bands_proposed = b
        .speeds
        .iter()
        .find(|s| s.speed_m_per_s == b.at_proposed_speed.speed_m_per_s)
        .filter(|s| !s.quantities.is_empty())
        .map(|s| BandTable {
            title: format!(
                "Every quantity at the proposed speed {}: characteristic value ({}) and band",
                kmh_text(s.speed_m_per_s),
                settings.seed_statistic.word()
            ),
            rows: s
                .quantities
                .iter()
                .map(|c| band_row(s.speed_m_per_s, c, false))
                .collect(),
        });
    let solution_check = b.solution_check.iter().map(solution_row).collect();

    let gov_run = gov.as_ref().and_then(|g| g.1.clone());
    let figures = super::figures::bridge_figures(inp, b, &anchor, gov_run.as_ref())?;
    let title = match &b.name {
        Some(n) => format!("{} — {n}", b.id),
        None => b.id.clone(),
    };
    Ok(BridgeSection {
        anchor,
        id: b.id.clone(),
        title,
        page: super::bridge_page(&b.id),
        verdict: verdict_word(b.verdict).into(),
        verdict_class: verdict_class(b.verdict).into(),
        pass,
        headline,
        governing: gov.map(|g| g.0),
        at_proposed_worst,
        identification,
        inputs,
        frequencies,
        predicted,
        observed,
        problems,
        runs,
        runs_beyond,
        jurisdiction,
        at_proposed,
        at_current,
        worst,
        side_by_side,
        screening,
        bands_governing,
        bands_proposed,
        solution_check,
        not_applicable,
        figures,
    })
}

/// Per track class, the runs that did not complete normally in one line.
fn problems_summary(b: &BridgeResult, tracks: &[String]) -> Vec<Item> {
    let mut out = Vec::new();
    for t in tracks {
        let all: Vec<&RunResult> = b.runs.iter().filter(|r| &r.track == t).collect();
        let mut by_status: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
        for r in all.iter().filter(|r| r.status != "ok") {
            by_status
                .entry(r.status.as_str())
                .or_default()
                .push(r.speed_m_per_s);
        }
        if by_status.is_empty() {
            continue;
        }
        let text = by_status
            .iter()
            .map(|(status, speeds)| {
                let lo = speeds.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = speeds.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let what = match *status {
                    "contact_lost" => "wheel contact lost",
                    "diverged" => "diverged",
                    _ => "failed",
                };
                format!(
                    "{what} in {} of {} runs, between {} and {} m/s ({}–{} km/h)",
                    speeds.len(),
                    all.len(),
                    fixed(lo, 2),
                    fixed(hi, 2),
                    fixed(lo * 3.6, 1),
                    fixed(hi * 3.6, 1)
                )
            })
            .collect::<Vec<_>>()
            .join("; ");
        out.push(Item::new(format!("Track {t}"), text));
    }
    out
}
#[cfg(test)]
pub(crate) mod tests {
    //! The governing case and the solution check as the chapter writes them, on hand-made
    //! schema-3 records (the numbers are arbitrary; what is checked is that each number of the
    //! record reaches the text unchanged, with its unit, relation and flag).
    use super::*;
    use crate::codes::Confidence;
    use crate::compliance::ScopeLimit;

    #[test]
    fn units_print_their_powers_as_superscripts() {
        assert_eq!(unit_text("m/s^2"), "m/s²");
        assert_eq!(unit_text("N/m^2"), "N/m²");
        assert_eq!(unit_text("m^4"), "m⁴");
        assert_eq!(unit_text("m/s^1.75"), "m/s^1.75");
        assert_eq!(unit_text("dB re 1e-6 m/s^2"), "dB re 1e-6 m/s²");
        assert_eq!(unit_text("-"), "-");
        assert_eq!(unit_suffix(Some("m/s^2")), " m/s²");
        assert_eq!(unit_suffix(Some("-")), "");
    }

    /// A hand-made EN 1990 A2 deck-acceleration rule record (also used by the summary's
    /// tests).
    pub(crate) fn rule(id: &str, value: f64, limit: f64) -> GoverningRule {
        GoverningRule {
            rule_id: id.into(),
            rule_set: "EN1990-A2".into(),
            kind: Kind::Limit,
            document: "EN 1990 Annex A2".into(),
            edition: "2002/A1:2005".into(),
            clause: "A2.4.4.2.1".into(),
            confidence: Some(Confidence::V2),
            quantity: Some(Quantity::DeckAcceleration),
            unit: Some("m/s^2".into()),
            compare: Some("<=".into()),
            value: Some(value),
            limit: Some(limit),
            utilisation: Some(value / limit),
            track: Some("R2".into()),
            seed: Some(4),
            reason: None,
            scope: None,
        }
    }

    #[test]
    fn a_failure_names_value_limit_speed_track_seed_and_every_tie() {
        let g = Governing {
            cause: LimitedBy::Failure,
            speed_m_per_s: 61.14,
            speed_kmh: 61.14 * 3.6,
            rule: rule("A", 4.2, 3.5),
            tied_with: vec![rule("B", 4.2, 3.5)],
        };
        let t = governing_text(&g);
        for needle in [
            "A (EN1990-A2, limit; EN 1990 Annex A2 (2002/A1:2005) A2.4.4.2.1)",
            "4.2 m/s² > 3.5 m/s²",
            "utilisation 1.200",
            "at 220.1 km/h (61.14 m/s), track R2, seed 4",
            "tied with B (EN1990-A2): 4.2 m/s² > 3.5 m/s²",
        ] {
            assert!(t.contains(needle), "{needle:?} not in {t:?}");
        }
        // Passing at the end of the sweep: the relation turns round.
        let end = Governing {
            cause: LimitedBy::EndOfSweep,
            rule: rule("A", 2.8, 3.5),
            tied_with: Vec::new(),
            ..g
        };
        assert!(governing_text(&end).contains("2.8 m/s² ≤ 3.5 m/s²"));
    }

    #[test]
    fn a_validity_limit_names_the_range_that_ended() {
        let mut r = rule("RDSO-CDA", 170.0, 160.0);
        r.utilisation = None;
        r.scope = Some(ScopeLimit {
            variable: "v_kmh".into(),
            unit: "km/h".into(),
            value: 170.0,
            min: None,
            max: Some(160.0),
        });
        let g = Governing {
            cause: LimitedBy::Validity,
            speed_m_per_s: 160.0 / 3.6,
            speed_kmh: 160.0,
            rule: r,
            tied_with: Vec::new(),
        };
        let t = governing_text(&g);
        assert!(
            t.contains("outside its range of validity (v_kmh = 170 km/h, valid ≤ 160 km/h)"),
            "{t}"
        );
        assert!(!t.contains(" > "), "a validity limit is not a failure: {t}");
    }

    fn check(converged: bool, used: &str) -> SolutionCheck {
        SolutionCheck {
            case: "governing".into(),
            speed_m_per_s: 50.0,
            track: "R2".into(),
            quantity: Quantity::DeckAcceleration,
            dt_s: 5e-4,
            element_length_m: 0.5,
            base: 2.0,
            half_dt: Some(2.01),
            half_h: Some(2.1),
            relative_change_dt: Some(0.005),
            relative_change_h: Some(0.05),
            quarter_dt: None,
            quarter_h: (!converged).then_some(2.11),
            relative_change_dt_quarter: None,
            relative_change_h_quarter: (!converged).then_some(0.11 / 21.0),
            tolerance: 0.02,
            converged,
            refined_converged: true,
            used: used.into(),
            used_value: if converged { 2.0 } else { 2.11 },
            runs: Vec::new(),
        }
    }

    /// The bridge page's calibration row: the measurement, the model before and after, the
    /// factor and the damping, from a bridge calibrated as the inventory loader does it.
    #[test]
    fn the_calibration_row_shows_the_model_before_and_after() {
        use crate::model::{Calibration, CalibrationMethod};
        let inv = crate::model::inventory::parse(
            std::path::Path::new("x.toml"),
            "[[bridge]]\nid = \"B\"\nspan_m = 19.4\nyoungs_modulus_pa = 31.6e9\n\
             second_moment_m4 = 1.198\nmass_per_length_kg_per_m = 6498\ndamping_ratio = 0.02\n",
        )
        .unwrap();
        let mut b = inv.bridges[0].clone();
        Calibration::apply(&mut b, 9.38, Some(0.015), CalibrationMethod::Mass);
        let t = calibration_text(b.calibration.as_ref().unwrap(), &b);
        assert!(
            t.starts_with("measured f1 9.38 Hz; the model as given 10.07 Hz (+7.4 %"),
            "{t}"
        );
        assert!(
            t.contains("calibrate = mass: mass per length × 1.1534 (6498 → 7495 kg/m)"),
            "{t}"
        );
        assert!(t.contains("model f1 now 9.38 Hz (+0.0 %)"), "{t}");
        assert!(
            t.ends_with("damping ratio 2 % as given → 1.5 % measured"),
            "{t}"
        );
        let mut kept = inv.bridges[0].clone();
        Calibration::apply(&mut kept, 9.38, None, CalibrationMethod::None);
        let t = calibration_text(kept.calibration.as_ref().unwrap(), &kept);
        assert!(
            t.ends_with("calibrate = none: the model is used as given"),
            "{t}"
        );
    }

    #[test]
    fn the_solution_check_flags_a_refined_value() {
        let r = solution_row(&check(false, "quarter_h"));
        assert!(!r.converged);
        assert_eq!(
            r.outcome,
            "NOT converged: the h/4 value 2.11 is used; settled at the second refinement"
        );
        assert_eq!(r.half_dt, "2.01 (+0.50 %)");
        assert_eq!(r.half_h, "2.1 (+5.00 %)");
        assert_eq!(r.finer, "2.11 (h/4, +0.52 % on h/2)");
        assert_eq!(r.tolerance, "2");
        let text = solution_text(&check(false, "quarter_h"));
        assert!(text.contains("then 2.11 (h/4, +0.52 % on h/2)"), "{text}");
        assert!(
            text.contains("NOT converged: the refined value 2.11 (h/4) is used in the verdict; the second refinement changed it by no more than the tolerance"),
            "{text}"
        );
        let mut unsettled = check(false, "quarter_h");
        unsettled.refined_converged = false;
        assert!(solution_row(&unsettled)
            .outcome
            .ends_with("NOT settled at the second refinement"));
        assert!(solution_text(&unsettled).contains("treat the verdict as undecided"));
        let ok = solution_row(&check(true, "base"));
        assert!(ok.converged);
        assert_eq!(ok.outcome, "converged");
        assert_eq!(ok.finer, "-");
    }
}
