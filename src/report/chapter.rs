//! One bridge's chapter: the headline and the governing case, identification and inputs,
//! resonances, the verdict tables grouped by what they check, the runs that did not complete
//! normally (summarised here, listed in the appendix) and the figures ([`super::figures`]).
//!
//! # The governing case from today's results
//!
//! The results name the governing rule (the failing check with the largest utilisation at
//! the first failing speed, `src/assess.rs`) but not its numbers. [`governing_case`] reads
//! them from the verdict table of that speed (value, limit, utilisation; other failing rules
//! with the same utilisation are ties) and finds the run that supplied the value: the run at
//! that speed whose metric equals the enveloped value bit for bit (the envelope is a maximum,
//! or for the contact check a minimum, over track classes and seeds). Nothing is computed:
//! every number is one the results hold. When the results carry the governing case
//! themselves, this function is where it is read instead.

use std::collections::BTreeMap;

use serde::Serialize;

use super::{fixed, opt, sig, speed_text, Figure, Inputs, Item};
use crate::assess::{BridgeResult, RuleVerdict, RunResult};
use crate::codes::{Codes, Quantity};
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
    /// Its HTML page, relative to `report.html` (`bridges/<id>.html`).
    pub page: String,
    /// Headline: "PASS" / "FAIL".
    pub verdict: String,
    /// True when it passes.
    pub pass: bool,
    /// Headline sentence: verdict at the proposed speed, permissible speed and what sets it
    /// (rule, value, limit, clause, speed).
    pub headline: String,
    /// The governing case (none when every check passes over the whole swept range).
    pub governing: Option<GoverningCase>,
    /// The worst utilisation at the proposed speed (rule, value, limit, utilisation).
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
    /// The same runs one by one (the appendix lists them).
    pub runs: Vec<RunRow>,
    /// Verdicts at the proposed speed, grouped.
    pub at_proposed: Vec<VerdictGroup>,
    /// Worst verdict of each rule over the swept range (applicable rules only), grouped.
    pub worst: Vec<VerdictGroup>,
    /// Rules that applied at no swept speed, with the reason (listed once in the appendix).
    pub not_applicable: Vec<Item>,
    /// Figures in report order.
    pub figures: Vec<Figure>,
}

/// The case that sets the permissible speed, whole.
#[derive(Debug, Clone, Serialize)]
pub struct GoverningCase {
    /// Rule id.
    pub rule_id: String,
    /// The rule set (code id) it belongs to.
    pub rule_set: String,
    /// Document and edition.
    pub document: String,
    /// Clause.
    pub clause: String,
    /// Confidence of the rule's source (V2 / V1 / U).
    pub confidence: String,
    /// The quantity checked, with its unit.
    pub quantity: String,
    /// Value.
    pub value: String,
    /// How the value violates the limit (">", "<", "outside").
    pub relation: String,
    /// Limit.
    pub limit: String,
    /// Utilisation value/limit ("-" where the rule defines none).
    pub utilisation: String,
    /// Speed, m/s and km/h.
    pub speed: String,
    /// Track class of the run that supplied the value ("-" for a bridge property).
    pub track: String,
    /// Its irregularity seed ("-" without irregularity or for a bridge property).
    pub seed: String,
    /// Other rules failing at that speed with the same utilisation.
    pub ties: Vec<String>,
    /// What limits the permissible speed.
    pub limited_by: String,
    /// The case in one sentence.
    pub sentence: String,
    /// The case in short: rule, value against limit, speed (for lists of bridges).
    pub short: String,
    /// Statements on how far the number can be trusted: speed resolution, band over
    /// irregularity samples, solution check, wheel contact.
    pub checks: Vec<Item>,
}

/// A group of verdict rows (rules checking related quantities).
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
    /// "pass", "fail", "n/a".
    pub status: String,
    /// Reason when not applicable, or the speed of the worst case.
    pub note: String,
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

pub(crate) fn rule_clause(codes: &Codes, id: &str) -> (String, String) {
    match codes.rule(id) {
        Some(rule) => (
            format!("{} ({}) {}", rule.document, rule.edition, rule.clause),
            format!("{} ({})", rule.quantity.id(), rule.unit),
        ),
        None => match id {
            "SPANCHECK-RUN" => (
                "spancheck: every run completes (no divergence)".into(),
                "run status".into(),
            ),
            "SPANCHECK-CONTACT" => (
                "spancheck: every wheel keeps contact".into(),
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
        status: match v.status.as_str() {
            "not_applicable" => "n/a".into(),
            s => s.into(),
        },
        note: match (&v.reason, note.is_empty()) {
            (Some(r), _) => r.clone(),
            (None, false) => note,
            (None, true) => String::new(),
        },
    }
}

/// Table order of verdict rows: failures first, then passes, then rules that do not apply
/// (stable within each group, i.e. in rule-table order).
fn status_order(status: &str) -> u8 {
    match status {
        "fail" => 0,
        "pass" => 1,
        _ => 2,
    }
}

/// Status rank for "worst": fail > pass > n/a; then utilisation.
fn worse(a: &RuleVerdict, b: &RuleVerdict) -> bool {
    let rank = |v: &RuleVerdict| match v.status.as_str() {
        "fail" => 2,
        "pass" => 1,
        _ => 0,
    };
    (rank(a), a.utilisation.unwrap_or(f64::NEG_INFINITY))
        > (rank(b), b.utilisation.unwrap_or(f64::NEG_INFINITY))
}

/// The group of a rule, by the quantity it checks, with the group's title.
fn group_of(codes: &Codes, id: &str) -> (u8, &'static str) {
    match codes.rule(id).map(|r| r.quantity) {
        Some(Quantity::ImpactFactor | Quantity::DeckAcceleration | Quantity::F1) => {
            (0, "Deck: impact factor, acceleration, frequency")
        }
        Some(Quantity::CarbodyAcceleration | Quantity::SperlingWz) => (1, "Passenger comfort"),
        Some(
            Quantity::Iso2631Aw
            | Quantity::Gb10070Vlz
            | Quantity::FtaVdb
            | Quantity::FtaThirdOctaveVdb,
        ) => (
            2,
            "Vibration levels of the deck (environmental criteria applied to the deck)",
        ),
        None => (3, "Wheel contact and run completion (built-in checks)"),
    }
}

fn grouped(codes: &Codes, rows: Vec<VerdictRow>) -> Vec<VerdictGroup> {
    let mut groups: BTreeMap<u8, VerdictGroup> = BTreeMap::new();
    for r in rows {
        let (k, title) = group_of(codes, &r.rule_id);
        groups
            .entry(k)
            .or_insert_with(|| VerdictGroup {
                title: title.into(),
                rows: Vec::new(),
            })
            .rows
            .push(r);
    }
    groups.into_values().collect()
}

/// The value of a run that a rule on `q` checks, as the sweep enveloped it.
pub(crate) fn run_value(run: &RunResult, q: Quantity) -> Option<f64> {
    let m = run.metrics.as_ref();
    match q {
        Quantity::ImpactFactor => run.impact_factor,
        Quantity::DeckAcceleration => m.map(|m| m.deck_acceleration_filtered_m_per_s2),
        Quantity::CarbodyAcceleration => m.and_then(|m| m.max_carbody_acceleration_m_per_s2),
        Quantity::SperlingWz => m.and_then(|m| m.sperling_wz),
        Quantity::Iso2631Aw => m.map(|m| m.iso2631_aw_m_per_s2),
        Quantity::Gb10070Vlz => m.map(|m| m.gb10070_vlz_db),
        Quantity::FtaVdb => m.map(|m| m.fta_max_vdb),
        Quantity::FtaThirdOctaveVdb | Quantity::F1 => None,
    }
}

/// The run at `speed` that supplied the enveloped `value` of rule `id` (see the module doc);
/// `None` for a bridge property (f1) or a spectrum.
fn supplying_run<'a>(
    codes: &Codes,
    b: &'a BridgeResult,
    id: &str,
    speed: f64,
    value: Option<f64>,
) -> Option<&'a RunResult> {
    let at = b.runs.iter().filter(move |r| r.speed_m_per_s == speed);
    match id {
        "SPANCHECK-CONTACT" => at
            .filter(|r| r.status == "contact_lost")
            .find(|r| value.is_none() || r.min_contact_force_n == value),
        "SPANCHECK-RUN" => at
            .filter(|r| r.status == "diverged" || r.status == "failed")
            .next(),
        _ => {
            let q = codes.rule(id)?.quantity;
            let v = value?;
            at.filter(|r| run_value(r, q) == Some(v)).next()
        }
    }
}

/// The governing case of a bridge and the run behind it (see the module doc).
pub(crate) fn governing_case(
    inp: &Inputs<'_>,
    b: &BridgeResult,
) -> Option<(GoverningCase, Option<RunKey>)> {
    let codes = inp.codes;
    let id = b.governing_rule.as_deref()?;
    let first_fail = b
        .speeds
        .iter()
        .filter(|s| {
            b.permissible_speed_m_per_s
                .is_none_or(|p| s.speed_m_per_s > p)
        })
        .find(|s| !s.all_pass)?;
    let v = first_fail.verdicts.iter().find(|v| v.rule_id == id)?;
    let run = supplying_run(codes, b, id, first_fail.speed_m_per_s, v.value);
    let rule = codes.rule(id);
    let (document, clause) = match rule {
        Some(r) => (format!("{} ({})", r.document, r.edition), r.clause.clone()),
        None => (rule_clause(codes, id).0, String::new()),
    };
    let relation = match compare_of(codes, id) {
        "<=" => ">",
        ">=" => "<",
        "within" => "outside",
        _ => "vs",
    };
    let ties: Vec<String> = first_fail
        .verdicts
        .iter()
        .filter(|w| w.rule_id != id && w.status == "fail")
        .filter(|w| match (w.utilisation, v.utilisation) {
            (Some(a), Some(c)) => (a - c).abs() <= 1e-9 * c.abs(),
            _ => false,
        })
        .map(|w| w.rule_id.clone())
        .collect();
    let quantity = rule_clause(codes, id).1;
    let speed = speed_text(first_fail.speed_m_per_s);
    let track = run.map_or_else(|| "-".into(), |r| r.track.clone());
    let seed = run
        .and_then(|r| r.seed)
        .map_or_else(|| "-".into(), |s| s.to_string());
    let value = opt(v.value, sig);
    let limit = opt(v.limit, sig);
    let utilisation = opt(v.utilisation, |u| fixed(u, 3));
    let limited_by = match b.permissible_speed_m_per_s {
        Some(p) => format!(
            "a failure: {id} fails at the next swept speed above the permissible speed {}",
            speed_text(p)
        ),
        None => format!("a failure: {id} fails at the lowest swept speed"),
    };
    let reference = format!("{document} {clause}").trim().to_string();
    let mut sentence = format!(
        "{id} ({reference}): {quantity} {value} {relation} {limit}{} at {speed}",
        if v.utilisation.is_some() {
            format!(" (utilisation {utilisation})")
        } else {
            String::new()
        }
    );
    if let Some(r) = run {
        sentence += &format!(", track {}", r.track);
        if let Some(s) = r.seed {
            sentence += &format!(", seed {s}");
        }
    }
    if !ties.is_empty() {
        sentence += &format!("; tied with {}", ties.join(", "));
    }
    sentence.push('.');
    let short = format!("{id}: {quantity} {value} {relation} {limit} at {speed}");
    let checks = governing_checks(inp, b, first_fail.speed_m_per_s, run, id);
    Some((
        GoverningCase {
            rule_id: id.to_string(),
            rule_set: rule.map_or_else(|| "spancheck (built-in)".into(), |r| r.code.clone()),
            document,
            clause,
            confidence: rule.map_or_else(|| "-".into(), |r| r.confidence.tag().to_string()),
            quantity,
            value,
            relation: relation.into(),
            limit,
            utilisation,
            speed,
            track,
            seed,
            ties,
            limited_by,
            sentence,
            short,
            checks,
        },
        run.map(RunKey::of),
    ))
}

/// What the results say about how far the governing number can be trusted.
fn governing_checks(
    inp: &Inputs<'_>,
    b: &BridgeResult,
    speed: f64,
    run: Option<&RunResult>,
    id: &str,
) -> Vec<Item> {
    let settings = &inp.results.settings;
    let mut out = Vec::new();
    out.push(Item::new(
        "Speed resolution",
        match b.permissible_speed_m_per_s {
            Some(p) => format!(
                "the limit lies between the permissible speed {} and the failing {}: the \
                 permissible speed is the last passing swept speed, not the exact limit",
                speed_text(p),
                speed_text(speed)
            ),
            None => format!("fails at the lowest swept speed, {}", speed_text(speed)),
        },
    ));
    let seeds = settings.seeds.len();
    out.push(Item::new(
        "Irregularity samples",
        match (settings.irregularity_class, seeds, run) {
            (None, _, _) => "smooth rail: no irregularity".into(),
            (Some(_), 1, _) => format!(
                "one sample (seed {}): the value is that of one random realisation; these \
                 results give no band over samples",
                settings.seeds[0]
            ),
            (Some(_), n, Some(r)) => {
                let q = inp.codes.rule(id).map(|r| r.quantity);
                let vals: Vec<f64> = b
                    .runs
                    .iter()
                    .filter(|x| x.speed_m_per_s == speed && x.track == r.track)
                    .filter_map(|x| q.and_then(|q| run_value(x, q)))
                    .collect();
                if vals.len() > 1 {
                    let lo = vals.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    format!(
                        "{n} samples; the verdict uses their maximum; range over samples on \
                         track {}: {}–{}",
                        r.track,
                        sig(lo),
                        sig(hi)
                    )
                } else {
                    format!("{n} samples; the verdict uses their maximum")
                }
            }
            (Some(_), n, None) => format!("{n} samples; the verdict uses their maximum"),
        },
    ));
    out.push(Item::new(
        "Solution check",
        "not in these results: the governing run has not been repeated with half the time \
         step and half the element length",
    ));
    if let Some(r) = run.filter(|r| r.status == "contact_lost") {
        out.push(Item::new(
            "Wheel contact",
            format!(
                "this run lost wheel contact ({}): the linear bilateral contact model is not \
                 physical after the loss",
                loss_text(r)
            ),
        ));
    }
    out
}

fn loss_text(r: &RunResult) -> String {
    match (r.contact_loss_axle, r.contact_loss_time_s) {
        (Some(a), Some(t)) => format!("axle {} at t = {} s", a + 1, fixed(t, 3)),
        _ => "contact lost".into(),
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

fn headline(b: &BridgeResult, gov: Option<&GoverningCase>) -> String {
    let pass = b.verdict == "pass";
    let at = format!(
        "{} at the proposed {} km/h.",
        if pass { "Passes" } else { "Fails" },
        fixed(b.proposed_speed_kmh, 1)
    );
    match (b.permissible_speed_kmh, gov) {
        (Some(p), Some(g)) => format!(
            "{at} Maximum permissible speed {} km/h ({} m/s), set by {}",
            fixed(p, 1),
            fixed(p / 3.6, 2),
            g.sentence
        ),
        (Some(p), None) => format!(
            "{at} Every check passes over the whole swept range: the permissible speed, \
             {} km/h, is the end of the sweep, not a limit of the bridge.",
            fixed(p, 1)
        ),
        (None, Some(g)) => format!(
            "{at} No permissible speed: a check fails at the lowest swept speed, {}",
            g.sentence
        ),
        (None, None) => format!("{at} No permissible speed."),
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
    let pass = b.verdict == "pass";
    let gov = governing_case(inp, b);
    let headline = headline(b, gov.as_ref().map(|g| &g.0));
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
        inputs.push(it(
            "Damping ratio ζ (modes 1–2)",
            format!("{} %", sig(br.damping_ratio * 100.0)),
        ));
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
    let runs: Vec<RunRow> = b
        .runs
        .iter()
        .filter(|r| r.status != "ok")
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
    let mut at_proposed: Vec<VerdictRow> = b
        .at_proposed_speed
        .verdicts
        .iter()
        .map(|v| verdict_row(codes, v, String::new()))
        .collect();
    at_proposed.sort_by_key(|v| status_order(&v.status));
    let at_proposed_worst = b
        .at_proposed_speed
        .verdicts
        .iter()
        .filter(|v| v.utilisation.is_some())
        .max_by(|a, c| {
            a.utilisation
                .unwrap_or(f64::NEG_INFINITY)
                .total_cmp(&c.utilisation.unwrap_or(f64::NEG_INFINITY))
        })
        .map(|v| {
            let (clause, quantity) = rule_clause(codes, &v.rule_id);
            format!(
                "{} ({clause}): {quantity} {} against the limit {} {}, utilisation {}",
                v.rule_id,
                opt(v.value, sig),
                compare_text(compare_of(codes, &v.rule_id)),
                opt(v.limit, sig),
                opt(v.utilisation, |u| fixed(u, 3))
            )
        });
    let mut worst_of: BTreeMap<&str, (usize, &RuleVerdict, f64)> = BTreeMap::new();
    for sv in &b.speeds {
        for (i, v) in sv.verdicts.iter().enumerate() {
            match worst_of.get(v.rule_id.as_str()) {
                Some((_, w, _)) if !worse(v, w) => {}
                _ => {
                    let order = worst_of.get(v.rule_id.as_str()).map_or(i, |e| e.0);
                    worst_of.insert(&v.rule_id, (order, v, sv.speed_m_per_s));
                }
            }
        }
    }
    let mut worst: Vec<(usize, VerdictRow)> = worst_of
        .values()
        .map(|(order, v, speed)| {
            (
                *order,
                verdict_row(codes, v, format!("at {}", speed_text(*speed))),
            )
        })
        .collect();
    worst.sort_by_key(|(o, r)| (status_order(&r.status), *o));
    // A rule not applicable anywhere in the range is listed once (in the appendix), with its
    // reason; the tables keep the rules that were checked.
    let (worst, never): (Vec<VerdictRow>, Vec<VerdictRow>) = worst
        .into_iter()
        .map(|(_, r)| r)
        .partition(|r| r.status != "n/a");
    at_proposed.retain(|v| !never.iter().any(|n| n.rule_id == v.rule_id));
    let not_applicable = never
        .into_iter()
        .map(|r| Item {
            label: r.rule_id,
            value: r.note,
        })
        .collect();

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
        verdict: b.verdict.to_uppercase(),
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
        at_proposed: grouped(codes, at_proposed),
        worst: grouped(codes, worst),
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
