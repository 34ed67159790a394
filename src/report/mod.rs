//! Assessment reports: the report data (one structure both renderers read), the figures, the
//! HTML report (askama, [`html`]) and the PDF report (a Typst document compiled by the `typst`
//! CLI, [`pdf`]).
//!
//! [`ReportData`] is built from a finished assessment ([`crate::assess::AssessResults`]) plus
//! what the results do not hold: the rule texts (document, clause, description) from the rule
//! tables, the section properties from the inventory, and — for the time-history figure — one
//! re-run of the governing resonance case ([`crate::assess::rerun`]), which reproduces the
//! stored run exactly. Every number is formatted here, at reporting precision, so the HTML, the
//! PDF and the golden tests see the same text; no user string reaches Typst source (the
//! template reads `report-data.json`) and askama escapes every string in the HTML.

pub mod html;
pub mod pdf;
pub mod plot;
pub mod upgrade;

use std::collections::BTreeMap;

use serde::Serialize;

use crate::assess::{AssessResults, BridgeResult, Governing, Overrides, RuleVerdict, RunResult};
use crate::codes::{Codes, Quantity};
use crate::compliance::{LimitedBy, RuleStatus, Verdict};
use crate::error::Result;
use crate::fe::modes;
use crate::model::{Inventory, Signoff};
use crate::signal::spectrum::{amplitude_spectrum, Window};
use plot::{Chart, Curve, Marker, Style};

/// Everything a report shows.
#[derive(Debug, Clone, Serialize)]
pub struct ReportData {
    /// Report title.
    pub title: String,
    /// Inventory description, if any.
    pub description: Option<String>,
    /// Date of the assessment (RFC 3339 date part).
    pub date: String,
    /// Counts for the summary line.
    pub bridges_passed: usize,
    /// Bridges failing at their proposed speed.
    pub bridges_failed: usize,
    /// Bridges set aside as invalid (`--keep-going`).
    pub invalid_bridges: Vec<String>,
    /// One row per bridge, worst first.
    pub summary: Vec<SummaryRow>,
    /// One section per bridge, inventory order.
    pub bridges: Vec<BridgeSection>,
    /// Sweep settings as rows (label, value).
    pub settings: Vec<(String, String)>,
    /// The reproducibility manifest as rows (label, value).
    pub manifest: Vec<(String, String)>,
    /// Hashed input files (path, SHA-256).
    pub inputs: Vec<(String, String)>,
    /// The sign-off block.
    pub signoff: Vec<SignoffRow>,
    /// The upgrade delta of the bridges with a current speed ([`upgrade::rows`]).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub upgrade: Vec<upgrade::UpgradeRow>,
}

/// One line of the sign-off block (blank name/date: sign by hand).
#[derive(Debug, Clone, Serialize)]
pub struct SignoffRow {
    /// "Prepared by", "Checked by", "Approved by".
    pub role: String,
    /// Name, or empty.
    pub name: String,
    /// Date, or empty.
    pub date: String,
}

/// One row of the inventory summary.
#[derive(Debug, Clone, Serialize)]
pub struct SummaryRow {
    /// Anchor of the bridge's section (`b1`, `b2`, …).
    pub anchor: String,
    /// Bridge id.
    pub id: String,
    /// Bridge name.
    pub name: String,
    /// Span, m.
    pub span_m: String,
    /// f1, Hz.
    pub f1_hz: String,
    /// Proposed speed, km/h.
    pub proposed_kmh: String,
    /// Maximum permissible speed, km/h ("none" when it fails at the lowest speed).
    pub permissible_kmh: String,
    /// Governing rule.
    pub governing_rule: String,
    /// "PASS" / "FAIL".
    pub verdict: String,
    /// True when it passes.
    pub pass: bool,
}

/// A labelled value.
#[derive(Debug, Clone, Serialize)]
pub struct Item {
    /// Label with unit.
    pub label: String,
    /// Value.
    pub value: String,
}

/// A figure: the SVG and the file it is written to for the PDF.
#[derive(Debug, Clone, Serialize)]
pub struct Figure {
    /// Caption.
    pub caption: String,
    /// File name under the report's asset directory.
    pub file: String,
    /// The SVG document (not serialised into the data file; the PDF reads `file`).
    #[serde(skip)]
    pub svg: String,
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

/// One bridge's section.
#[derive(Debug, Clone, Serialize)]
pub struct BridgeSection {
    /// Anchor (`b1`, …).
    pub anchor: String,
    /// Id.
    pub id: String,
    /// Headline: "PASS" / "FAIL".
    pub verdict: String,
    /// True when it passes.
    pub pass: bool,
    /// Headline sentence on the permissible speed and the governing rule.
    pub headline: String,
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
    /// Runs that diverged, failed or lost contact (speed, track, status, detail).
    pub problems: Vec<Item>,
    /// Verdicts at the proposed speed.
    pub at_proposed: Vec<VerdictRow>,
    /// Worst verdict of each rule over the swept range (applicable rules only).
    pub worst: Vec<VerdictRow>,
    /// Rules that applied at no swept speed, with the reason (one line each, instead of rows
    /// of dashes in the tables).
    pub not_applicable: Vec<Item>,
    /// Figures in report order.
    pub figures: Vec<Figure>,
}

/// Input to [`build`].
pub struct Inputs<'a> {
    /// The assessment.
    pub results: &'a AssessResults,
    /// Its inventory (section properties, site conditions).
    pub inventory: &'a Inventory,
    /// Its rule tables (clauses, descriptions, FTA curves).
    pub codes: &'a Codes,
    /// The overrides it ran with (for the re-run of the governing case).
    pub overrides: &'a Overrides,
    /// Sign-off (inventory `[signoff]` merged with command-line flags).
    pub signoff: &'a Signoff,
}

/// Significant-digit formatting for reports (4 significant digits).
fn sig(x: f64) -> String {
    if x.is_finite() {
        crate::codes::rule::short(x)
    } else {
        "-".into()
    }
}

fn fixed(x: f64, d: usize) -> String {
    if x.is_finite() {
        let s = format!("{x:.d$}");
        if s.trim_start_matches('-')
            .chars()
            .all(|c| c == '0' || c == '.')
        {
            s.trim_start_matches('-').to_string()
        } else {
            s
        }
    } else {
        "-".into()
    }
}

fn opt(x: Option<f64>, f: impl Fn(f64) -> String) -> String {
    x.map_or_else(|| "-".into(), f)
}

/// Builds the report data, re-running the governing resonance case of every bridge for its
/// time history.
///
/// # Errors
/// A re-run that cannot be set up (inconsistent inputs); a diverged re-run is not an error
/// (its figure says "no data").
pub fn build(inp: &Inputs<'_>) -> Result<ReportData> {
    let r = inp.results;
    let mut bridges = Vec::with_capacity(r.bridges.len());
    for (i, b) in r.bridges.iter().enumerate() {
        bridges.push(bridge_section(inp, b, format!("b{}", i + 1))?);
    }
    let mut summary: Vec<SummaryRow> = r
        .bridges
        .iter()
        .zip(&bridges)
        .map(|(b, s)| SummaryRow {
            anchor: s.anchor.clone(),
            id: b.id.clone(),
            name: b.name.clone().unwrap_or_default(),
            span_m: fixed(b.span_m, 2),
            f1_hz: fixed(b.frequencies_hz[0], 3),
            proposed_kmh: fixed(b.proposed_speed_kmh, 1),
            permissible_kmh: opt(b.permissible_speed_kmh, |v| fixed(v, 1)),
            governing_rule: b
                .governing
                .as_ref()
                .map_or_else(|| "-".into(), governing_text),
            verdict: verdict_word(b.verdict).into(),
            pass: b.verdict == Verdict::Pass,
        })
        .collect();
    // Worst first: failing bridges, then by the margin of the permissible over the proposed
    // speed (no permissible speed is the worst), then by id.
    let margin = |b: &BridgeResult| {
        b.permissible_speed_kmh
            .map_or(f64::NEG_INFINITY, |p| p - b.proposed_speed_kmh)
    };
    let order: BTreeMap<&str, f64> = r
        .bridges
        .iter()
        .map(|b| (b.id.as_str(), margin(b)))
        .collect();
    summary.sort_by(|a, b| {
        a.pass
            .cmp(&b.pass)
            .then(order[a.id.as_str()].total_cmp(&order[b.id.as_str()]))
            .then(a.id.cmp(&b.id))
    });
    let s = &r.settings;
    let mut settings = vec![
        (
            "Speed grid".into(),
            format!(
                "{}–{} m/s in steps of {} m/s ({}–{} km/h){}",
                sig(s.speed_min_m_per_s),
                sig(s.speed_max_m_per_s),
                sig(s.speed_step_m_per_s),
                fixed(s.speed_min_m_per_s * 3.6, 1),
                fixed(s.speed_max_m_per_s * 3.6, 1),
                if s.resonance_refinement {
                    ", refined ±3 % around each predicted resonance speed"
                } else {
                    ""
                }
            ),
        ),
        ("Track classes".into(), s.tracks.join(", ")),
        ("Train".into(), s.train.clone()),
        ("Vehicle model".into(), s.model.clone()),
        (
            "Irregularity".into(),
            match s.irregularity_class {
                Some(c) => format!(
                    "FRA class {c}, seeds {}",
                    s.seeds
                        .iter()
                        .map(ToString::to_string)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                None => "none (smooth rail)".into(),
            },
        ),
        (
            "Governing rule sets".into(),
            s.governing_rule_sets.join(", "),
        ),
        (
            "Informative rule sets".into(),
            s.informative_rule_sets.join(", "),
        ),
        (
            "Speed margin".into(),
            format!(
                "every speed up to {} × the line speed must pass (EN 1991-2 §6.4.6.2(1)); limit \
                 speed bisected to {} km/h",
                sig(s.speed_margin_factor),
                sig(s.speed_resolution_kmh)
            ),
        ),
        (
            "Statistic over seeds".into(),
            if s.irregularity_class.is_some() {
                format!("{} (see docs/assessment.md)", s.seed_statistic.word())
            } else {
                "none (smooth rail)".into()
            },
        ),
        (
            "Time integration".into(),
            format!(
                "Newmark β = {}, γ = {}, Δt = {} s",
                sig(s.newmark_beta),
                sig(s.newmark_gamma),
                sig(s.dt_s)
            ),
        ),
        (
            "Approach length".into(),
            format!("{} m", sig(s.approach_length_m)),
        ),
    ];
    settings.retain(|(_, v)| !v.is_empty());
    let (manifest, inputs, date) = match &r.manifest {
        Some(m) => (
            vec![
                ("spancheck version".into(), m.spancheck_version.clone()),
                ("Git revision".into(), m.git_revision.clone()),
                ("Command".into(), m.command.join(" ")),
                (
                    "Date".into(),
                    format!("{} (from {})", m.date, m.date_source),
                ),
            ],
            std::iter::once(&m.inventory)
                .chain(&m.rule_tables)
                .map(|f| (f.path.clone(), f.sha256.clone()))
                .collect(),
            m.date.get(..10).unwrap_or(&m.date).to_string(),
        ),
        None => (Vec::new(), Vec::new(), String::new()),
    };
    let row = |role: &str, e: &crate::model::SignoffEntry| SignoffRow {
        role: role.into(),
        name: e.name.clone().unwrap_or_default(),
        date: e.date.clone().unwrap_or_default(),
    };
    Ok(ReportData {
        title: format!(
            "Dynamic assessment — {}",
            r.inventory_name
                .clone()
                .unwrap_or_else(|| inp.inventory.path.display().to_string())
        ),
        description: inp.inventory.description.clone(),
        date,
        bridges_passed: r.bridges_passed,
        bridges_failed: r.bridges_failed,
        invalid_bridges: r.invalid_bridges.clone(),
        summary,
        upgrade: upgrade::rows(
            r,
            &bridges.iter().map(|b| b.anchor.clone()).collect::<Vec<_>>(),
        ),
        bridges,
        settings,
        manifest,
        inputs,
        signoff: vec![
            row("Prepared by", &inp.signoff.prepared),
            row("Checked by", &inp.signoff.checked),
            row("Approved by", &inp.signoff.approved),
        ],
    })
}

fn rule_clause(codes: &Codes, id: &str) -> (String, String) {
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

fn verdict_row(codes: &Codes, v: &RuleVerdict, note: String) -> VerdictRow {
    let (clause, quantity) = rule_clause(codes, &v.rule_id);
    let compare = codes.rule(&v.rule_id).map_or("", |r| r.limit.compare());
    VerdictRow {
        rule_id: v.rule_id.clone(),
        clause,
        quantity,
        value: opt(v.value, sig),
        limit: opt(v.limit, |l| {
            format!("{compare} {}", sig(l)).trim().to_string()
        }),
        utilisation: opt(v.utilisation, |u| fixed(u, 3)),
        status: match v.status {
            RuleStatus::Pass => "pass",
            RuleStatus::Fail => "fail",
            RuleStatus::OutOfScope => "out of scope",
            RuleStatus::NotApplicable => "n/a",
        }
        .into(),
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
    let rank = |v: &RuleVerdict| match v.status {
        RuleStatus::Fail => 2,
        RuleStatus::Pass => 1,
        RuleStatus::OutOfScope | RuleStatus::NotApplicable => 0,
    };
    (rank(a), a.utilisation.unwrap_or(f64::NEG_INFINITY))
        > (rank(b), b.utilisation.unwrap_or(f64::NEG_INFINITY))
}

fn metric_of(run: &RunResult, key: &str) -> Option<f64> {
    let m = run.metrics.as_ref();
    match key {
        "max_midspan_displacement_m" => run.max_midspan_displacement_m,
        "impact_factor" => run.impact_factor,
        "max_deck_acceleration_m_per_s2" => run.max_deck_acceleration_m_per_s2,
        "deck_acceleration_filtered_m_per_s2" => m.map(|m| m.deck_acceleration_filtered_m_per_s2),
        "sperling_wz" => m.and_then(|m| m.sperling_wz),
        "iso2631_wk_level_db" => m.and_then(|m| m.iso2631_wk_level_db),
        "gb10070_vlz_db" => m.map(|m| m.gb10070_vlz_db),
        "max_carbody_acceleration_m_per_s2" => m.and_then(|m| m.max_carbody_acceleration_m_per_s2),
        _ => None,
    }
}

/// Curves of a metric versus speed, one per track class, enveloped over seeds (maximum), in
/// the metric's unit times `scale`.
fn per_track(b: &BridgeResult, tracks: &[String], key: &str, scale: f64) -> Vec<Curve> {
    tracks
        .iter()
        .map(|t| {
            let mut by_speed: BTreeMap<u64, (f64, f64)> = BTreeMap::new();
            for run in b.runs.iter().filter(|r| &r.track == t) {
                if let Some(y) = metric_of(run, key) {
                    let e = by_speed
                        .entry(run.speed_m_per_s.to_bits())
                        .or_insert((run.speed_m_per_s, f64::NEG_INFINITY));
                    e.1 = e.1.max(y * scale);
                }
            }
            let mut points: Vec<(f64, f64)> = by_speed.into_values().collect();
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            Curve {
                label: format!("track {t}"),
                points,
                style: Style::LineDots,
            }
        })
        .collect()
}

/// A metric versus speed, enveloped (maximum) over track classes and seeds.
fn envelope(b: &BridgeResult, key: &str, label: &str) -> Curve {
    let mut by_speed: BTreeMap<u64, (f64, f64)> = BTreeMap::new();
    for run in &b.runs {
        if let Some(y) = metric_of(run, key) {
            let e = by_speed
                .entry(run.speed_m_per_s.to_bits())
                .or_insert((run.speed_m_per_s, f64::NEG_INFINITY));
            e.1 = e.1.max(y);
        }
    }
    let mut points: Vec<(f64, f64)> = by_speed.into_values().collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    Curve {
        label: label.into(),
        points,
        style: Style::LineDots,
    }
}

/// Limit curves of every applied rule checking `q`: the limit at each swept speed where the
/// rule applied.
fn limit_curves(codes: &Codes, b: &BridgeResult, q: &[Quantity]) -> Vec<Curve> {
    let mut curves: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    for sv in &b.speeds {
        for v in &sv.verdicts {
            let Some(rule) = codes.rule(&v.rule_id) else {
                continue;
            };
            if !q.contains(&rule.quantity) || rule.quantity.is_spectrum() {
                continue;
            }
            if let Some(l) = v.limit {
                curves
                    .entry(v.rule_id.clone())
                    .or_default()
                    .push((sv.speed_m_per_s, l));
            }
        }
    }
    curves
        .into_iter()
        .map(|(id, points)| Curve {
            label: format!("limit {id}"),
            points,
            style: Style::Limit,
        })
        .collect()
}

fn resonance_markers(b: &BridgeResult) -> Vec<Marker> {
    b.predicted_resonances
        .iter()
        .filter(|p| p.n <= 4)
        .map(|p| Marker {
            x: p.speed_m_per_s,
            label: format!("n={}", p.n),
        })
        .collect()
}

#[allow(clippy::too_many_lines)]
fn bridge_section(inp: &Inputs<'_>, b: &BridgeResult, anchor: String) -> Result<BridgeSection> {
    let codes = inp.codes;
    let inv = inp.inventory;
    let settings = &inp.results.settings;
    let tracks = &settings.tracks;
    let bridge = inv.bridge(&b.id);
    let f1 = b.frequencies_hz[0];
    let pass = b.verdict == Verdict::Pass;
    let margin = settings.speed_margin_factor;
    let limited = match b.permissible_speed_limited_by {
        LimitedBy::Failure => "a failure",
        LimitedBy::Validity => "the end of a governing rule's range of validity",
        LimitedBy::EndOfSweep => "the end of the sweep",
    };
    let headline =
        format!(
        "{} at the proposed {} km/h (checked up to {} × {} = {} km/h). Permissible line speed {} \
         (limit speed {} km/h over the margin {}; limited by {limited}). Governing: {}.",
        verdict_word(b.verdict),
        fixed(b.proposed_speed_kmh, 1),
        sig(margin),
        fixed(b.proposed_speed_kmh, 1),
        fixed(b.at_proposed_speed.checked_up_to_m_per_s * 3.6, 1),
        b.permissible_speed_kmh
            .map_or_else(|| "none".to_string(), |p| format!("{} km/h", fixed(p, 1))),
        b.limit_speed_kmh.map_or_else(|| "-".to_string(), |v| fixed(v, 1)),
        sig(margin),
        b.governing.as_ref().map_or_else(|| "-".to_string(), governing_text),
    );
    let it = |label: &str, value: String| Item {
        label: label.into(),
        value,
    };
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
    for (t, d) in &b.static_midspan_displacement_m {
        inputs.push(it(
            &format!("Static midspan deflection, track {t} (mm)"),
            fixed(d * 1e3, 3),
        ));
    }
    let frequencies = b
        .frequencies_hz
        .iter()
        .enumerate()
        .map(|(i, f)| it(&format!("f{} (Hz)", i + 1), fixed(*f, 3)))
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
    let problems = b
        .runs
        .iter()
        .filter(|r| r.status != "ok")
        .map(|r| Item {
            label: format!(
                "{} m/s ({} km/h), track {}{}",
                fixed(r.speed_m_per_s, 2),
                fixed(r.speed_m_per_s * 3.6, 1),
                r.track,
                r.seed.map_or(String::new(), |s| format!(", seed {s}"))
            ),
            value: match (
                r.status.as_str(),
                r.contact_loss_time_s,
                r.contact_loss_axle,
            ) {
                ("contact_lost", Some(t), Some(a)) => {
                    format!("contact lost: axle {} at t = {} s", a + 1, fixed(t, 3))
                }
                (s, _, _) => format!("{s}: {}", r.error.clone().unwrap_or_default()),
            },
        })
        .collect();
    let mut at_proposed: Vec<VerdictRow> = b
        .at_proposed_speed
        .verdicts
        .verdicts
        .iter()
        .map(|v| verdict_row(codes, v, String::new()))
        .collect();
    at_proposed.sort_by_key(|v| status_order(&v.status));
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
                verdict_row(
                    codes,
                    v,
                    format!(
                        "at {} m/s ({} km/h)",
                        fixed(*speed, 2),
                        fixed(speed * 3.6, 1)
                    ),
                ),
            )
        })
        .collect();
    worst.sort_by_key(|(o, r)| (status_order(&r.status), *o));
    // A rule not applicable anywhere in the range is listed once, with its reason; the tables
    // keep the rules that were checked.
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

    let figures = figures(inp, b, &anchor)?;
    Ok(BridgeSection {
        anchor,
        id: b.id.clone(),
        verdict: verdict_word(b.verdict).into(),
        pass,
        headline,
        identification,
        inputs,
        frequencies,
        predicted,
        observed,
        problems,
        at_proposed,
        worst,
        not_applicable,
        figures,
    })
}

/// PASS, FAIL or OUT OF SCOPE.
fn verdict_word(v: Verdict) -> &'static str {
    match v {
        Verdict::Pass => "PASS",
        Verdict::Fail => "FAIL",
        Verdict::OutOfScope => "OUT OF SCOPE",
    }
}

/// The governing case in one line: rule, document and clause, value against limit, speed,
/// track and seed (or the range of validity that ended).
#[must_use]
pub fn governing_text(g: &Governing) -> String {
    let r = &g.rule;
    let unit = r
        .unit
        .as_deref()
        .filter(|u| *u != "-")
        .map_or(String::new(), |u| format!(" {u}"));
    let at = format!(
        "at {} km/h ({} m/s){}{}",
        fixed(g.speed_kmh, 1),
        fixed(g.speed_m_per_s, 2),
        r.track
            .as_ref()
            .map_or(String::new(), |t| format!(", track {t}")),
        r.seed.map_or(String::new(), |s| format!(", seed {s}"))
    );
    let source = format!("{} {} {}", r.document, r.edition, r.clause);
    let ties = if g.tied_with.is_empty() {
        String::new()
    } else {
        format!(
            " (tied with {})",
            g.tied_with
                .iter()
                .map(|t| t.rule_id.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    match g.cause {
        LimitedBy::Validity => {
            let range = r.scope.as_ref().map_or(String::new(), |sc| {
                let bound = match (sc.min, sc.max) {
                    (_, Some(m)) if sc.value > m => format!("above {} {}", sig(m), sc.unit),
                    (Some(m), _) => format!("below {} {}", sig(m), sc.unit),
                    _ => String::new(),
                };
                format!(" {bound}")
            });
            format!(
                "{} ({source}) is outside its range of validity{range} {at}: {}{ties}",
                r.rule_id,
                r.reason.clone().unwrap_or_default()
            )
        }
        _ if r.rule_set == crate::compliance::BUILTIN_RULE_SET => format!(
            "{} ({}): {} {at}{ties}",
            r.rule_id,
            r.document,
            r.reason.clone().unwrap_or_else(|| match r.value {
                Some(v) => format!("smallest contact force {}{unit}", sig(v)),
                None => String::new(),
            })
        ),
        _ => {
            let fails = g.cause == LimitedBy::Failure;
            let cmp = match (r.value, r.limit, r.compare.as_deref()) {
                (Some(v), Some(l), Some(">=")) => {
                    format!(
                        "{}{unit} {} {}{unit}",
                        sig(v),
                        if fails { "<" } else { "≥" },
                        sig(l)
                    )
                }
                (Some(v), Some(l), _) => {
                    format!(
                        "{}{unit} {} {}{unit}",
                        sig(v),
                        if fails { ">" } else { "≤" },
                        sig(l)
                    )
                }
                _ => r.reason.clone().unwrap_or_default(),
            };
            format!(
                "{} ({source}): {cmp}{} {at}{ties}",
                r.rule_id,
                r.utilisation
                    .map_or(String::new(), |u| format!(", utilisation {}", fixed(u, 3)))
            )
        }
    }
}

/// The governing resonance run: the observed peak with the largest midspan displacement, else
/// the run with the largest displacement overall.
fn governing_run(b: &BridgeResult) -> Option<&RunResult> {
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
}

#[allow(clippy::too_many_lines)]
fn figures(inp: &Inputs<'_>, b: &BridgeResult, anchor: &str) -> Result<Vec<Figure>> {
    let codes = inp.codes;
    let tracks = &inp.results.settings.tracks;
    let speed = "train speed v (m/s)".to_string();
    let markers = resonance_markers(b);
    let mut figs = Vec::new();
    let mut push = |name: &str, caption: String, chart: &Chart| {
        figs.push(Figure {
            caption,
            file: format!("{anchor}-{name}.svg"),
            svg: chart.to_svg(),
        });
    };
    // Mode shapes.
    if let Some(br) = inp.inventory.bridge(&b.id) {
        let m = modes::bridge_modes(br, 3)?;
        let curves = m
            .shapes
            .iter()
            .zip(&m.frequencies_hz)
            .enumerate()
            .map(|(i, (s, f))| Curve {
                label: format!("mode {} ({} Hz)", i + 1, fixed(*f, 2)),
                points: m.x_m.iter().copied().zip(s.iter().copied()).collect(),
                style: Style::Line,
            })
            .collect();
        push(
            "modes",
            "Bending mode shapes of the bare span (normalised to a maximum of 1).".into(),
            &Chart {
                title: format!("{} — mode shapes", b.id),
                x_label: "position along the span x (m)".into(),
                y_label: "normalised deflection (-)".into(),
                curves,
                markers: Vec::new(),
                log_x: false,
                y_from_zero: false,
            },
        );
    }
    // Seed Fig. 8.
    push(
        "displacement",
        "Maximum midspan displacement versus speed, one curve per track class; dotted lines: predicted resonance speeds f1·Lc/n (seed Fig. 8a).".into(),
        &Chart {
            title: format!("{} — maximum midspan displacement", b.id),
            x_label: speed.clone(),
            y_label: "max midspan displacement (mm)".into(),
            curves: per_track(b, tracks, "max_midspan_displacement_m", 1e3),
            markers: markers.clone(),
            log_x: false,
            y_from_zero: true,
        },
    );
    let mut acc = per_track(b, tracks, "deck_acceleration_filtered_m_per_s2", 1.0);
    acc.extend(limit_curves(codes, b, &[Quantity::DeckAcceleration]));
    push(
        "acceleration",
        "Deck midspan acceleration (EN 1990 A2 filtered peak) versus speed, with the applied deck-acceleration limits (seed Fig. 8b).".into(),
        &Chart {
            title: format!("{} — deck acceleration", b.id),
            x_label: speed.clone(),
            y_label: "deck acceleration (m/s²)".into(),
            curves: acc,
            markers: markers.clone(),
            log_x: false,
            y_from_zero: true,
        },
    );
    // Seed Fig. 9: time history and spectrum at the governing resonance speed.
    if let Some(run) = governing_run(b) {
        let (_, resp) = crate::assess::rerun(
            inp.inventory,
            inp.overrides,
            &b.id,
            &run.track,
            run.speed_m_per_s,
            run.seed,
        )?;
        let title = format!(
            "{} at {} m/s ({} km/h), track {}",
            b.id,
            fixed(run.speed_m_per_s, 2),
            fixed(run.speed_m_per_s * 3.6, 1),
            run.track
        );
        let (history, spectrum) = match &resp {
            Some(r) => {
                let dt = r.dt_s;
                // At most ~4,000 points per curve: every k-th sample keeps the figure small.
                let k = (r.midspan_displacement_m.len() / 4000).max(1);
                let h: Vec<(f64, f64)> = r
                    .midspan_displacement_m
                    .iter()
                    .enumerate()
                    .step_by(k)
                    .map(|(i, d)| (i as f64 * dt, d * 1e3))
                    .collect();
                let s = amplitude_spectrum(&r.midspan_displacement_m, dt, Window::Hann)
                    .map(|s| {
                        s.frequency_hz
                            .iter()
                            .zip(&s.amplitude)
                            .filter(|(f, _)| **f > 0.0 && **f <= 40.0)
                            .map(|(f, a)| (*f, a * 1e3))
                            .collect::<Vec<_>>()
                    })
                    .unwrap_or_default();
                (h, s)
            }
            None => (Vec::new(), Vec::new()),
        };
        push(
            "history",
            format!("Midspan displacement time history at the governing resonance speed ({title}) (seed Fig. 9a)."),
            &Chart {
                title: format!("midspan displacement — {title}"),
                x_label: "time t (s)".into(),
                y_label: "midspan displacement (mm)".into(),
                curves: vec![Curve {
                    label: "deck midspan".into(),
                    points: history,
                    style: Style::Line,
                }],
                markers: Vec::new(),
                log_x: false,
                y_from_zero: false,
            },
        );
        let lc = inp
            .inventory
            .train(&inp.results.settings.train)
            .map(|t| t.characteristic_length_m(&inp.inventory.vehicles));
        let mut spec_markers = vec![Marker {
            x: b.frequencies_hz[0],
            label: "f1".into(),
        }];
        if let Some(lc) = lc {
            for n in 1..=3u32 {
                let f = f64::from(n) * run.speed_m_per_s / lc;
                if f <= 40.0 {
                    spec_markers.push(Marker {
                        x: f,
                        label: format!("{n}·v/Lc"),
                    });
                }
            }
        }
        push(
            "spectrum",
            "Amplitude spectrum (Hann window) of that time history; dotted: f1 and the dominant frequencies n·v/Lc (seed Fig. 9b).".into(),
            &Chart {
                title: format!("spectrum — {title}"),
                x_label: "frequency (Hz)".into(),
                y_label: "amplitude (mm)".into(),
                curves: vec![Curve {
                    label: "deck midspan".into(),
                    points: spectrum,
                    style: Style::Line,
                }],
                markers: spec_markers,
                log_x: false,
                y_from_zero: true,
            },
        );
    }
    // Seed Fig. 10.
    let mut imp = per_track(b, tracks, "impact_factor", 1.0);
    imp.extend(limit_curves(codes, b, &[Quantity::ImpactFactor]));
    push(
        "impact",
        "Impact factor I = (d_dyn − d_sta)/d_sta versus speed against the applied code limits (RDSO, AASHTO, AREMA, Iranian…) (seed Fig. 10).".into(),
        &Chart {
            title: format!("{} — impact factor", b.id),
            x_label: speed.clone(),
            y_label: "impact factor I (-)".into(),
            curves: imp,
            markers: markers.clone(),
            log_x: false,
            y_from_zero: true,
        },
    );
    // Seed Fig. 11: vibration levels and the FTA spectrum.
    let mut lev = vec![
        envelope(
            b,
            "iso2631_wk_level_db",
            "ISO 2631-1 Wk level (max over tracks)",
        ),
        envelope(b, "gb10070_vlz_db", "GB 10070 VLz (max over tracks)"),
    ];
    lev.extend(limit_curves(codes, b, &[Quantity::Gb10070Vlz]));
    let refs = zone_limits(codes, b);
    let ref_text = if refs.is_empty() {
        String::new()
    } else {
        format!(
            " Grey dotted, for reference only (zones not declared for this bridge, not checked): {}.",
            refs.iter().map(|c| c.label.as_str()).collect::<Vec<_>>().join(", ")
        )
    };
    lev.extend(refs);
    push(
        "levels",
        format!("Deck vibration level versus speed: ISO 2631-1 Wk-weighted level and GB 10070 VLz (dB re 1e-6 m/s²) against the applied GB 10070 zone limit (seed Fig. 11a).{ref_text}"),
        &Chart {
            title: format!("{} — vibration level", b.id),
            x_label: speed.clone(),
            y_label: "level (dB re 1e-6 m/s²)".into(),
            curves: lev,
            markers: Vec::new(),
            log_x: false,
            y_from_zero: false,
        },
    );
    if let Some((run, bands)) = b
        .runs
        .iter()
        .filter_map(|r| r.metrics.as_ref().map(|m| (r, m)))
        .max_by(|a, c| a.1.fta_max_vdb.total_cmp(&c.1.fta_max_vdb))
        .map(|(r, m)| (r, &m.fta_third_octave_vdb))
    {
        let mut curves = vec![Curve {
            label: format!(
                "deck, {} m/s, track {}",
                fixed(run.speed_m_per_s, 2),
                run.track
            ),
            points: bands.clone(),
            style: Style::LineDots,
        }];
        curves.extend(fta_curves(codes, bands));
        push(
            "fta",
            "FTA 1/3-octave RMS velocity spectrum of the deck at the speed of the highest FTA level, against the FTA detailed-analysis criterion curves (seed Fig. 11b).".into(),
            &Chart {
                title: format!("{} — FTA 1/3-octave velocity spectrum", b.id),
                x_label: "1/3-octave band centre (Hz)".into(),
                y_label: "velocity level (VdB re 1 µin/s)".into(),
                curves,
                markers: Vec::new(),
                log_x: true,
                y_from_zero: false,
            },
        );
    }
    // Seed Fig. 12.
    let mut wz = per_track(b, tracks, "sperling_wz", 1.0);
    wz.extend(limit_curves(codes, b, &[Quantity::SperlingWz]));
    push(
        "sperling",
        "Sperling ride index Wz (worst coach, vertical) versus speed against the applied limits; comfort scale: Wz < 1 just noticeable, 2 clearly noticeable, 2.5 more pronounced but not unpleasant, 3 strong, irregular but tolerable, 3.25 very irregular, 3.5 extremely irregular, unpleasant (seed Fig. 12).".into(),
        &Chart {
            title: format!("{} — Sperling ride index", b.id),
            x_label: speed,
            y_label: "Sperling Wz (-)".into(),
            curves: wz,
            markers,
            log_x: false,
            y_from_zero: true,
        },
    );
    Ok(figs)
}

/// GB 10070 zone limits that were not applied (zone not declared): constant limits drawn for
/// reference over the swept range.
fn zone_limits(codes: &Codes, b: &BridgeResult) -> Vec<Curve> {
    let applied: Vec<&str> = b
        .speeds
        .iter()
        .flat_map(|s| s.verdicts.iter())
        .filter(|v| v.limit.is_some())
        .map(|v| v.rule_id.as_str())
        .collect();
    let (Some(lo), Some(hi)) = (b.speeds.first(), b.speeds.last()) else {
        return Vec::new();
    };
    codes
        .rules()
        .filter(|r| r.quantity == Quantity::Gb10070Vlz && !applied.contains(&r.id.as_str()))
        .filter(|r| r.formula_variables().is_empty())
        .filter_map(|r| {
            let l = r.limit_at(&BTreeMap::new()).ok()?.bounds()[0];
            Some(Curve {
                label: format!("{} {} dB", r.id, sig(l)),
                points: vec![(lo.speed_m_per_s, l), (hi.speed_m_per_s, l)],
                style: Style::Reference,
            })
        })
        .collect()
}

/// FTA detailed-analysis criterion curves at the band centres inside each rule's valid range.
fn fta_curves(codes: &Codes, bands: &[(f64, f64)]) -> Vec<Curve> {
    codes
        .rules()
        .filter(|r| r.quantity == Quantity::FtaThirdOctaveVdb)
        .map(|r| {
            let points = bands
                .iter()
                .filter(|(f, _)| {
                    r.valid
                        .iter()
                        .filter(|v| v.variable == "f_hz")
                        .all(|v| v.contains(*f))
                })
                .filter_map(|&(f, _)| {
                    let inputs = BTreeMap::from([("f_hz".to_string(), f)]);
                    Some((f, r.limit_at(&inputs).ok()?.bounds()[0]))
                })
                .collect();
            Curve {
                label: r.id.clone(),
                points,
                style: Style::Limit,
            }
        })
        .collect()
}
