//! The design basis: what was applied and assumed, and what the inputs hold that a signer
//! must know.
//!
//! * The rule sets applied, with document, edition, number of rules and their confidence
//!   tags; and how a verdict and the permissible speed are decided from them
//!   ([`DesignBasis::decision`], stated from what the results record).
//! * The sweep, the model with its assumptions and limitations (`docs/model.md`, §§ cited).
//! * Input tables: bridges, vehicles, trains, track classes, as the inventory gives them.
//! * **Input caveats found in the data** ([`caveats`]): each is a test on the inputs or the
//!   results, never a sentence typed for one inventory — an implausible carbody pitch
//!   inertia, a span of the seed paper whose f1 differs from the paper's, a single
//!   irregularity sample, runs that lost wheel contact, a rule whose validity ends inside the
//!   sweep, a governing rule of confidence U.
//! * **The seed paper's Tables 5–6** for spans that are the paper's ([`seed_comparison`]):
//!   detected by span, E, I and mass per length equal to a row of its Table 3 and the
//!   train's coach equal to its Table 1 (within 0.1 %,
//!   [`crate::verification::seed_study::paper_span_of`]), never by name.

use serde::Serialize;

use super::{fixed, opt, sig, speed_text, Inputs, Item};
use crate::model::{TrackFoundationBasis, Vehicle};
use crate::verification::seed_study::{
    is_paper_coach, paper_span_of, IMPACT_CODES, PAPER_HARMONIC,
};

/// The design basis.
#[derive(Debug, Clone, Serialize)]
pub struct DesignBasis {
    /// The rule sets applied.
    pub codes: Vec<CodeRow>,
    /// How a verdict and the permissible speed are decided, one statement each.
    pub decision: Vec<String>,
    /// The sweep and solver settings.
    pub settings: Vec<Item>,
    /// The model, one row per part.
    pub model: Vec<Item>,
    /// Assumptions.
    pub assumptions: Vec<String>,
    /// Limitations.
    pub limitations: Vec<String>,
    /// The bridges as entered.
    pub bridges: Vec<BridgeRow>,
    /// The vehicles of the assessed train.
    pub vehicles: Vec<VehicleTable>,
    /// The assessed train.
    pub trains: Vec<TrainRow>,
    /// The assessed track classes.
    pub tracks: Vec<TrackRow>,
    /// Input caveats found in the data.
    pub caveats: Vec<Caveat>,
    /// The comparison with the seed paper's Tables 5–6, for its spans.
    pub seed_paper: Option<SeedComparison>,
}

/// One rule set applied.
#[derive(Debug, Clone, Serialize)]
pub struct CodeRow {
    /// Code id (as in `--rule-sets`).
    pub id: String,
    /// Title.
    pub title: String,
    /// Document.
    pub document: String,
    /// Edition.
    pub edition: String,
    /// Its role in the verdict.
    pub role: String,
    /// Number of rules.
    pub rules: String,
    /// Rules per confidence tag, e.g. "V2 3, U 1".
    pub confidence: String,
}

/// One bridge as entered.
#[derive(Debug, Clone, Serialize)]
pub struct BridgeRow {
    /// Id.
    pub id: String,
    /// Line and chainage.
    pub location: String,
    /// Span, m.
    pub span_m: String,
    /// E, GPa.
    pub e_gpa: String,
    /// I, m⁴.
    pub i_m4: String,
    /// Mass per length, kg/m.
    pub mass_kg_per_m: String,
    /// Damping ratio, %.
    pub damping_pct: String,
    /// Element length, m.
    pub element_m: String,
    /// f1 / f2 / f3 of the bare span, Hz.
    pub frequencies_hz: String,
    /// Track type.
    pub track_type: String,
    /// Current / proposed speed, km/h.
    pub speeds_kmh: String,
}

/// A vehicle's parameters.
#[derive(Debug, Clone, Serialize)]
pub struct VehicleTable {
    /// Id and name.
    pub title: String,
    /// Parameters with units.
    pub rows: Vec<Item>,
}

/// A train.
#[derive(Debug, Clone, Serialize)]
pub struct TrainRow {
    /// Id.
    pub id: String,
    /// Name.
    pub name: String,
    /// Coaches, front first ("10 × LHB").
    pub composition: String,
    /// Axles.
    pub axles: String,
    /// Length over couplers, m.
    pub length_m: String,
    /// Total static load, kN.
    pub load_kn: String,
    /// Characteristic length Lc, m.
    pub lc_m: String,
}

/// A track class.
#[derive(Debug, Clone, Serialize)]
pub struct TrackRow {
    /// Id.
    pub id: String,
    /// Name.
    pub name: String,
    /// Rail section.
    pub rail: String,
    /// Foundation as entered (per rail).
    pub foundation: String,
    /// Foundation under the modelled beam (all rails), per metre.
    pub beam: String,
}

/// An input caveat.
#[derive(Debug, Clone, Serialize)]
pub struct Caveat {
    /// Its kind, in a few words (the executive summary lists these).
    pub topic: String,
    /// What it concerns.
    pub subject: String,
    /// What the data show and what it means.
    pub text: String,
}

/// The seed paper's Tables 5–6 against this assessment, for its spans.
#[derive(Debug, Clone, Serialize)]
pub struct SeedComparison {
    /// How the paper's spans were recognised.
    pub detection: String,
    /// Table 5 rows.
    pub table5: Vec<Table5Row>,
    /// Table 6 columns: code, its equation in the paper and its rule id.
    pub table6_codes: Vec<String>,
    /// Table 6 rows.
    pub table6: Vec<Table6Row>,
    /// Notes on the comparison.
    pub notes: Vec<String>,
}

/// One span of Table 5.
#[derive(Debug, Clone, Serialize)]
pub struct Table5Row {
    /// Bridge id.
    pub bridge: String,
    /// Span, m.
    pub span_m: String,
    /// f1 here / in the paper, Hz, and the difference.
    pub f1_hz: String,
    /// The paper's f1, Hz.
    pub f1_paper_hz: String,
    /// Difference, %.
    pub f1_diff: String,
    /// v = f1·Lc/4 here, m/s.
    pub v4_m_per_s: String,
    /// The paper's resonance speed, m/s.
    pub v4_paper_m_per_s: String,
    /// S1 = v/(2·f1·L) at v4 here (= Lc/(8L)).
    pub s1: String,
    /// The paper's S1.
    pub s1_paper: String,
    /// The resonances the sweep observed (speed, n).
    pub observed: String,
}

/// One span of Table 6.
#[derive(Debug, Clone, Serialize)]
pub struct Table6Row {
    /// Bridge id.
    pub bridge: String,
    /// Span, m.
    pub span_m: String,
    /// Per code of [`SeedComparison::table6_codes`]: the impact factor from the rule tables at
    /// the span, with the paper's Table 6 value in parentheses.
    pub codes: Vec<String>,
    /// The largest impact factor of the sweep over completed runs (speed, track).
    pub max_sweep: String,
}

/// A carbody pitch inertia below this fraction of m·L²/12 (a uniform carbody of the same
/// mass and length) is flagged: its radius of gyration would be under half a uniform
/// body's. Engineering judgement (confidence U), chosen to catch unit or transcription
/// errors, not to grade real vehicles.
pub const PITCH_INERTIA_LOW: f64 = 0.25;
/// Above m·L²/4 a body's mass would lie beyond its own ends (radius of gyration > L/2):
/// impossible, flagged (elementary mechanics).
pub const PITCH_INERTIA_HIGH: f64 = 3.0;

pub(crate) fn design_basis(inp: &Inputs<'_>) -> DesignBasis {
    DesignBasis {
        codes: codes(inp),
        decision: decision(inp),
        settings: settings(inp),
        model: model(inp),
        assumptions: ASSUMPTIONS.iter().map(|s| (*s).to_string()).collect(),
        limitations: LIMITATIONS.iter().map(|s| (*s).to_string()).collect(),
        bridges: bridge_rows(inp),
        vehicles: vehicles(inp),
        trains: trains(inp),
        tracks: tracks(inp),
        caveats: caveats(inp),
        seed_paper: seed_comparison(inp),
    }
}

fn codes(inp: &Inputs<'_>) -> Vec<CodeRow> {
    let r = inp.results;
    // The inventory's sets and any a bridge names for itself.
    let role = |id: &str| {
        let gov = r.settings.governing_rule_sets.iter().any(|x| x == id)
            || r.bridges
                .iter()
                .any(|b| b.jurisdiction.governing_rule_sets.iter().any(|x| x == id));
        let inf = r.settings.informative_rule_sets.iter().any(|x| x == id)
            || r.bridges
                .iter()
                .any(|b| b.jurisdiction.informative_rule_sets.iter().any(|x| x == id));
        match (gov, inf) {
            (true, false) => Some("governs"),
            (false, true) => Some("informative (comparison only)"),
            (true, true) => Some("governs on some bridges, informative on others"),
            (false, false) => None,
        }
    };
    let mut rows: Vec<(u8, CodeRow)> = inp
        .codes
        .sets
        .iter()
        .filter_map(|s| {
            let role = role(&s.code.id)?;
            let count = |tag: &str| s.rules.iter().filter(|r| r.confidence.tag() == tag).count();
            let kinds: Vec<String> = crate::codes::Kind::ALL
                .iter()
                .filter_map(|k| {
                    let n = s.rules.iter().filter(|r| r.kind == *k).count();
                    (n > 0).then(|| format!("{} {n}", k.id()))
                })
                .collect();
            Some((
                u8::from(!role.starts_with("governs")),
                CodeRow {
                    id: s.code.id.clone(),
                    title: s.code.title.clone(),
                    document: s.code.document.clone(),
                    edition: s.code.edition.clone(),
                    role: role.into(),
                    rules: format!("{} ({})", s.rules.len(), kinds.join(", ")),
                    confidence: ["V2", "V1", "U"]
                        .iter()
                        .filter(|t| count(t) > 0)
                        .map(|t| format!("{t} {}", count(t)))
                        .collect::<Vec<_>>()
                        .join(", "),
                },
            ))
        })
        .collect();
    rows.sort_by_key(|(k, _)| *k);
    rows.into_iter().map(|(_, c)| c).collect()
}

/// How these results decide (`src/compliance/`, `docs/assessment.md`, schema 3 of
/// `results.json`), with this assessment's numbers.
fn decision(inp: &Inputs<'_>) -> Vec<String> {
    let s = &inp.results.settings;
    let margin = sig(s.speed_margin_factor);
    let stat = if s.irregularity_class.is_some() {
        format!(
            "At every assessed speed each quantity is reduced over the {} irregularity seeds of \
             each track class to a characteristic value ({}; EN 1990 Annex D Table D1 by \
             default: mean + k_n·s), and the largest over the track classes is the value the \
             rules see; its band (n, min, max, mean, sd) is reported with it.",
            s.seeds.len(),
            s.seed_statistic.word()
        )
    } else {
        "On smooth rail each quantity is the largest over the track classes.".to_string()
    };
    vec![
        "Each rule has a kind. A limit (safety or serviceability) of a governing rule set \
         fails the bridge; a comfort rule only where the inventory asks a comfort level; an \
         environmental rule only where the inventory lets environmental criteria govern and \
         names the receptor basis; a screening rule says whether further analysis is needed \
         and never fails a bridge; an informative rule never does (docs/assessment.md §1)."
            .into(),
        "Governing rule sets set the verdict; informative rule sets are evaluated and shown \
         side by side and never set the permissible speed or the exit status (§2)."
            .into(),
        "A governed quantity whose governing rules are all outside their range of validity at \
         a speed is out of scope there, never a pass (§3)."
            .into(),
        stat,
        "Two built-in governing limits apply at every speed: every run completes \
         (SPANCHECK-RUN) and every wheel keeps contact on the bridge and its transitions \
         (SPANCHECK-CONTACT); a run that lost contact supplies no number to any value or \
         curve (§5)."
            .into(),
        format!(
            "The limit speed is the highest assessed speed up to which every assessed speed \
             passes, bisected between the last passing and the first non-passing speed to {} \
             km/h; what ended it (a failure, the end of a rule's validity, the end of the \
             sweep) is stated per bridge (§4).",
            sig(s.speed_resolution_kmh)
        ),
        format!(
            "Speed margin {margin} (EN 1991-2 §6.4.6.2(1)): a line speed V is permissible only \
             if every assessed speed up to {margin} × V passes. The permissible line speed is \
             the limit speed / {margin}; the verdict at the proposed (and the current) speed is \
             pass exactly when {margin} × V is at most the limit speed, fail when a governing \
             rule fails below it, else out of scope (§4)."
        ),
        "The governing case is the governing rule with the largest utilisation at the first \
         failing speed, the rule whose validity ended, or at the end of the sweep the rule \
         closest to its limit; tied rules are all listed (§6). Its case is re-run with half \
         the time step and half the element length (the solution check); where a value moves \
         by more than the tolerance the refined value is used and the case is flagged."
            .into(),
    ]
}

fn settings(inp: &Inputs<'_>) -> Vec<Item> {
    let s = &inp.results.settings;
    let mut v = vec![
        Item::new(
            "Speed grid",
            format!(
                "{}–{} m/s in steps of {} m/s ({}–{} km/h){}; plus each bridge's proposed speed",
                sig(s.speed_min_m_per_s),
                sig(s.speed_max_m_per_s),
                sig(s.speed_step_m_per_s),
                fixed(s.speed_min_m_per_s * 3.6, 1),
                fixed(s.speed_max_m_per_s * 3.6, 1),
                if s.resonance_refinement {
                    ", refined in 1 % steps over ±3 % around each predicted resonance speed"
                } else {
                    ""
                }
            ),
        ),
        Item::new("Track classes", s.tracks.join(", ")),
        Item::new("Train", s.train.clone()),
        Item::new("Vehicle model", s.model.clone()),
        Item::new(
            "Irregularity",
            match s.irregularity_class {
                Some(c) => format!(
                    "FRA class {c}, {} sample{} (seed{} {})",
                    s.seeds.len(),
                    if s.seeds.len() == 1 { "" } else { "s" },
                    if s.seeds.len() == 1 { "" } else { "s" },
                    s.seeds
                        .iter()
                        .map(ToString::to_string)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                None => "none (smooth rail)".into(),
            },
        ),
        Item::new(
            "Statistic over irregularity samples",
            if s.irregularity_class.is_some() {
                format!(
                    "{} over {} seed{} per speed and track class",
                    s.seed_statistic.word(),
                    s.seeds.len(),
                    if s.seeds.len() == 1 { "" } else { "s" }
                )
            } else {
                "none (smooth rail)".into()
            },
        ),
        Item::new(
            "Speed margin",
            format!(
                "{} × the line speed (EN 1991-2 §6.4.6.2(1)); limit speed bisected to {} km/h",
                sig(s.speed_margin_factor),
                sig(s.speed_resolution_kmh)
            ),
        ),
        Item::new("Governing rule sets", s.governing_rule_sets.join(", ")),
        Item::new(
            "Informative rule sets (comparison only)",
            s.informative_rule_sets.join(", "),
        ),
        Item::new(
            "Solution check",
            match inp
                .results
                .bridges
                .iter()
                .find_map(|b| b.solution_check.first())
            {
                Some(c) => format!(
                    "governing and proposed-speed cases re-run with dt/2 and h/2, and once more \
                     (dt/4 or h/4) in a direction that moved the value beyond the tolerance; \
                     tolerance {} % on each relative change",
                    sig(c.tolerance * 100.0)
                ),
                None => "not in these results".into(),
            },
        ),
        Item::new(
            "Comfort window",
            format!(
                "each coach while it is on the bridge ± {} m (comfort_window_extension_m); the \
                 worst coach is reported",
                sig(crate::metrics::COMFORT_WINDOW_EXTENSION_M)
            ),
        ),
        Item::new(
            "Wheel-unloading window",
            format!(
                "each wheelset while it is on the bridge or within {} m of a bearing (the \
                 transitions); the plain track beyond is a track finding, not the bridge's",
                sig(crate::solver::record::BRIDGE_TRANSITION_M)
            ),
        ),
        Item::new("Time integration", {
            let dts = inp
                .results
                .bridges
                .iter()
                .flat_map(|b| b.runs.iter().map(|r| r.dt_s))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                    (a.min(x), b.max(x))
                });
            format!(
                "Newmark β = {}, γ = {}; Δt ≤ {} s, per run by the time-step rule (20 \
                     samples a period of the highest frequency that matters){}",
                sig(s.newmark_beta),
                sig(s.newmark_gamma),
                sig(s.dt_s),
                if dts.0.is_finite() {
                    format!("; the runs used {}–{} s", sig(dts.0), sig(dts.1))
                } else {
                    String::new()
                }
            )
        }),
        Item::new(
            "Approach length",
            format!("{} m each side", sig(s.approach_length_m)),
        ),
    ];
    v.retain(|i| !i.value.is_empty());
    v
}

fn model(inp: &Inputs<'_>) -> Vec<Item> {
    let s = &inp.results.settings;
    let vehicle = match s.model.as_str() {
        "coach" => {
            "each coach a rigid 10-DOF body system: carbody and two bogies in bounce and \
                    pitch, four wheelsets, on primary and secondary spring–dashpots (§4)"
        }
        "sprung-mass" => {
            "per axle a sprung mass on the primary suspension above a wheelset \
                          (§4.3)"
        }
        _ => "constant axle loads moving over the structure, no vehicle dynamics (§4.3)",
    };
    let track = if s.tracks.iter().all(|t| t == "none") {
        "none: the axles run on the deck".to_string()
    } else {
        format!(
            "both rails as one beam on a viscoelastic Winkler foundation over approach – span – \
             approach ({} m each side, stiffened over the last 10 m towards rigid ground); the \
             foundation is massless (§6)",
            sig(s.approach_length_m)
        )
    };
    vec![
        Item::new(
            "Structure",
            "each span an Euler–Bernoulli beam of cubic Hermite finite elements (consistent \
             mass), simply supported on rigid supports, Rayleigh damping fitted at modes 1 and \
             2 of the bare span (docs/model.md §2)",
        ),
        Item::new("Vehicles", vehicle),
        Item::new("Track", track),
        Item::new(
            "Wheel–rail contact",
            "linearised Hertzian spring per wheelset, bilateral: a loss of contact is detected \
             and reported, not modelled (§5)",
        ),
        Item::new(
            "Irregularity",
            match s.irregularity_class {
                Some(c) => format!(
                    "FRA class {c} vertical profile synthesised by spectral representation, \
                     wavelengths 1.524–304.8 m, the PSD read as one-sided; one profile per seed (§7)"
                ),
                None => "smooth rail".into(),
            },
        ),
        Item::new(
            "Solution",
            format!(
                "direct coupling of structure and vehicles in one linear system per step, \
                 Newmark-β with Δt at most {} s, set per run by the time-step rule (§8)",
                sig(s.dt_s)
            ),
        ),
        Item::new(
            "Response quantities",
            format!(
                "impact factor against the exact static deflection of the same train on the \
                 same structure (§9); EN 1990 A2 deck acceleration over every deck node; ride \
                 indices per coach over its window on the bridge ± {} m; wheel unloading per \
                 wheelset on the bridge and within {} m of a bearing; environmental levels of \
                 the deck at midspan with the standards' 1-s running windows (§10)",
                sig(crate::metrics::COMFORT_WINDOW_EXTENSION_M),
                sig(crate::solver::record::BRIDGE_TRANSITION_M)
            ),
        ),
    ]
}

/// The model's standing assumptions (`docs/model.md` §1, §13).
const ASSUMPTIONS: [&str; 6] = [
    "Two-dimensional, vertical plane: no lateral, roll or torsional response; one track over \
     one simply supported span, no continuity or skew.",
    "Constant train speed: no braking or acceleration.",
    "Rigid carbodies; linear suspensions.",
    "Linear, bilateral wheel–rail contact: results after a wheel loses contact are not \
     physical; such runs are marked wherever they appear.",
    "The impact factor and the environmental levels are taken at midspan; the EN 1990 A2 deck \
     acceleration over every deck node.",
    "Environmental criteria (GB 10070, FTA, ISO 2631-1) are applied to the deck's own \
     vibration, a conservative stand-in for a receptor: no transmission path is modelled.",
];

/// Known limitations (`docs/model.md` §13).
const LIMITATIONS: [&str; 5] = [
    "Each irregularity seed is one random profile; with few seeds a result can depend on the \
     realisation more than on the bridge (docs/sensitivity.md).",
    "Comfort values are taken over each coach's comfort window (the bridge and a stated \
     length either side; see the settings), not over a journey: they describe the crossing, not a ride quality of the line.",
    "Frequencies and damping are those of the bare span; the rails' mass lowers the loaded f1 \
     by about 1 %.",
    "Rule tables are not complete: FTA criterion curves below 4 Hz, and the EN 1990 deflection, \
     twist and lateral limits, are not encoded.",
    "Wheel unloading is that of a 2-D model with one rail line: no cross-level, cant or \
     lateral effects (docs/wheel-unloading.md).",
];

fn bridge_rows(inp: &Inputs<'_>) -> Vec<BridgeRow> {
    inp.results
        .bridges
        .iter()
        .map(|b| {
            let br = inp.inventory.bridge(&b.id);
            let f = |g: &dyn Fn(&crate::model::Bridge) -> String| br.map_or_else(|| "-".into(), g);
            BridgeRow {
                id: b.id.clone(),
                location: match (&b.line, b.chainage_km) {
                    (Some(l), Some(c)) => format!("{l}, km {}", fixed(c, 3)),
                    (Some(l), None) => l.clone(),
                    (None, Some(c)) => format!("km {}", fixed(c, 3)),
                    (None, None) => String::new(),
                },
                span_m: fixed(b.span_m, 2),
                e_gpa: f(&|x| sig(x.youngs_modulus_pa / 1e9)),
                i_m4: f(&|x| sig(x.second_moment_m4)),
                mass_kg_per_m: f(&|x| sig(x.mass_per_length_kg_per_m)),
                damping_pct: f(&|x| sig(x.damping_ratio * 100.0)),
                element_m: f(&|x| sig(x.element_length_m)),
                frequencies_hz: b
                    .frequencies_hz
                    .iter()
                    .map(|x| fixed(*x, 2))
                    .collect::<Vec<_>>()
                    .join(" / "),
                track_type: f(&|x| x.site.track_type.clone()),
                speeds_kmh: format!(
                    "{} / {}",
                    opt(b.current_speed_kmh, |v| fixed(v, 0)),
                    fixed(b.proposed_speed_kmh, 0)
                ),
            }
        })
        .collect()
}

/// The vehicles of the assessed train, in inventory order.
fn train_vehicles<'a>(inp: &Inputs<'a>) -> Vec<&'a Vehicle> {
    let inv = inp.inventory;
    let Some(t) = inv.train(&inp.results.settings.train) else {
        return Vec::new();
    };
    inv.vehicles
        .iter()
        .enumerate()
        .filter(|(i, _)| t.coaches.iter().any(|c| c.vehicle == *i))
        .map(|(_, v)| v)
        .collect()
}

fn vehicles(inp: &Inputs<'_>) -> Vec<VehicleTable> {
    train_vehicles(inp)
        .into_iter()
        .map(|v| {
            let c = &v.coach;
            let it = Item::new;
            VehicleTable {
                title: match &v.name {
                    Some(n) => format!("{} — {n}", v.id),
                    None => v.id.clone(),
                },
                rows: vec![
                    it("Length over couplers (m)", sig(c.length_m)),
                    it("Carbody mass (kg)", sig(c.carbody_mass_kg)),
                    it(
                        "Carbody pitch inertia (kg·m²)",
                        sig(c.carbody_pitch_inertia_kg_m2),
                    ),
                    it("Bogie mass (kg)", sig(c.bogie_mass_kg)),
                    it(
                        "Bogie pitch inertia (kg·m²)",
                        sig(c.bogie_pitch_inertia_kg_m2),
                    ),
                    it("Wheelset mass (kg)", sig(c.wheelset_mass_kg)),
                    it(
                        "Primary suspension, per wheelset (N/m; N·s/m)",
                        format!(
                            "{:.4e}; {}",
                            c.primary_stiffness_n_per_m,
                            sig(c.primary_damping_n_s_per_m)
                        ),
                    ),
                    it(
                        "Secondary suspension, per bogie (N/m; N·s/m)",
                        format!(
                            "{:.4e}; {}",
                            c.secondary_stiffness_n_per_m,
                            sig(c.secondary_damping_n_s_per_m)
                        ),
                    ),
                    it(
                        "Bogie centres from the carbody centre, rear / front (m)",
                        format!(
                            "{} / {}",
                            sig(c.rear_bogie_distance_m),
                            sig(c.front_bogie_distance_m)
                        ),
                    ),
                    it("Axle base (m)", sig(c.axle_base_m)),
                    it("Wheel radius (m)", sig(c.wheel_radius_m)),
                    it(
                        "Contact stiffness per wheelset (N/m)",
                        format!("{:.4e}", c.contact_stiffness_n_per_m),
                    ),
                    it("Static axle loads (kN)", {
                        let mut loads: Vec<String> =
                            c.axles().iter().map(|a| fixed(a.1 / 1e3, 2)).collect();
                        loads.dedup();
                        loads.join(" / ")
                    }),
                ],
            }
        })
        .collect()
}

fn trains(inp: &Inputs<'_>) -> Vec<TrainRow> {
    let inv = inp.inventory;
    let Some(t) = inv.train(&inp.results.settings.train) else {
        return Vec::new();
    };
    let layout = t.layout(&inv.vehicles);
    vec![TrainRow {
        id: t.id.clone(),
        name: t.name.clone().unwrap_or_default(),
        composition: t
            .coaches
            .iter()
            .map(|c| format!("{} × {}", c.count, inv.vehicles[c.vehicle].id))
            .collect::<Vec<_>>()
            .join(" + "),
        axles: layout.axles.len().to_string(),
        length_m: fixed(layout.length_m, 2),
        load_kn: fixed(layout.axles.iter().map(|a| a.load_n).sum::<f64>() / 1e3, 1),
        lc_m: sig(t.characteristic_length_m(&inv.vehicles)),
    }]
}

fn tracks(inp: &Inputs<'_>) -> Vec<TrackRow> {
    inp.results
        .settings
        .tracks
        .iter()
        .filter_map(|id| inp.inventory.track(id))
        .map(|t| {
            let (k, c) = t.beam_foundation();
            TrackRow {
                id: t.id.clone(),
                name: t.name.clone().unwrap_or_default(),
                rail: format!(
                    "{} × (E {} GPa, I {} m⁴, {} kg/m)",
                    t.rails,
                    sig(t.rail_youngs_modulus_pa / 1e9),
                    sig(t.rail_second_moment_m4),
                    sig(t.rail_mass_per_length_kg_per_m)
                ),
                foundation: match t.basis {
                    TrackFoundationBasis::PerSupport {
                        stiffness_n_per_m,
                        damping_n_s_per_m,
                        spacing_m,
                    } => format!(
                        "per support: {} N/m, {} N·s/m, every {} m",
                        sig(stiffness_n_per_m),
                        sig(damping_n_s_per_m),
                        sig(spacing_m)
                    ),
                    TrackFoundationBasis::PerMetre {
                        stiffness_n_per_m2,
                        damping_n_s_per_m2,
                    } => format!(
                        "per metre: {} N/m², {} N·s/m²",
                        sig(stiffness_n_per_m2),
                        sig(damping_n_s_per_m2)
                    ),
                },
                beam: format!("{} N/m², {} N·s/m²", sig(k), sig(c)),
            }
        })
        .collect()
}

/// Input caveats: tests on the inputs and the results (see the module doc).
#[allow(clippy::too_many_lines)]
pub(crate) fn caveats(inp: &Inputs<'_>) -> Vec<Caveat> {
    let r = inp.results;
    let s = &r.settings;
    let mut out = Vec::new();
    // Carbody pitch inertia against a uniform carbody of the same mass and length.
    if s.model == "coach" {
        out.extend(
            train_vehicles(inp)
                .into_iter()
                .filter_map(pitch_inertia_caveat),
        );
    }
    // Spans of the seed paper: f1 against its Table 5.
    let gaps: Vec<String> = r
        .bridges
        .iter()
        .filter_map(|b| {
            let p = inp.inventory.bridge(&b.id).and_then(paper_span_of)?;
            let f1 = b.frequencies_hz[0];
            Some(format!(
                "{} {} Hz against {} Hz ({})",
                b.id,
                fixed(f1, 3),
                sig(p.f1_hz),
                pct_text(f1 / p.f1_hz - 1.0, "above", "below")
            ))
        })
        .collect();
    if !gaps.is_empty() {
        out.push(Caveat {
            topic: "natural frequencies against the seed paper".into(),
            subject: "Natural frequency of the seed paper's spans".into(),
            text: format!(
                "With the sections as entered (the seed paper's Table 3 as printed), f1 differs \
                 from the paper's Table 5: {}. The paper does not say which of mass or stiffness \
                 it changed; resonance speeds f1·Lc/n differ from the paper's by the same ratio \
                 (docs/model.md §3).",
                gaps.join("; ")
            ),
        });
    }
    // Irregularity samples.
    if s.irregularity_class.is_some() && s.seeds.len() == 1 {
        out.push(Caveat {
            topic: "a single irregularity sample".into(),
            subject: "Irregularity".into(),
            text: format!(
                "Every speed and track class was run with one irregularity sample (seed {}): \
                 each value is that of one random realisation and no band over samples is \
                 available; quantities sensitive to the profile (deck acceleration, ride \
                 indices, wheel contact) can change with another sample.",
                s.seeds[0]
            ),
        });
    }
    // Runs that did not complete normally.
    let total: usize = r.bridges.iter().map(|b| b.runs.len()).sum();
    let lost: Vec<(&str, usize)> = r
        .bridges
        .iter()
        .map(|b| {
            (
                b.id.as_str(),
                b.runs.iter().filter(|x| x.status == "contact_lost").count(),
            )
        })
        .filter(|(_, n)| *n > 0)
        .collect();
    if !lost.is_empty() {
        let n: usize = lost.iter().map(|x| x.1).sum();
        out.push(Caveat {
            topic: "runs that lost wheel contact".into(),
            subject: "Wheel contact".into(),
            text: format!(
                "{n} of {total} runs lost wheel contact ({}). The contact model is linear and \
                 bilateral: after a loss the results are not physical. These runs fail \
                 SPANCHECK-CONTACT, give no point in the figures (× marks) and are listed in \
                 Appendix A.",
                lost.iter()
                    .take(12)
                    .map(|(id, k)| format!("{id}: {k}"))
                    .collect::<Vec<_>>()
                    .join(", ")
                    + if lost.len() > 12 { ", …" } else { "" }
            ),
        });
    }
    let diverged: usize = r
        .bridges
        .iter()
        .map(|b| {
            b.runs
                .iter()
                .filter(|x| x.status == "diverged" || x.status == "failed")
                .count()
        })
        .sum();
    if diverged > 0 {
        out.push(Caveat {
            topic: "runs that failed".into(),
            subject: "Runs that failed".into(),
            text: format!(
                "{diverged} of {total} runs diverged or failed; they fail SPANCHECK-RUN and are \
                 listed in Appendix A."
            ),
        });
    }
    // Rules whose speed validity ends inside the sweep.
    let vmax = s.speed_max_m_per_s * 3.6;
    let mut ends: Vec<String> = Vec::new();
    for rule in inp
        .codes
        .sets
        .iter()
        .filter(|x| s.rule_sets.contains(&x.code.id))
        .flat_map(|x| x.rules.iter())
    {
        for v in rule.valid.iter().filter(|v| v.variable == "v_kmh") {
            if let Some(hi) = v.max.filter(|hi| *hi < vmax) {
                ends.push(format!("{} (up to {} km/h)", rule.id, sig(hi)));
            }
        }
    }
    if !ends.is_empty() {
        out.push(Caveat {
            topic: "rules whose validity ends inside the sweep".into(),
            subject: "Rule validity".into(),
            text: format!(
                "Above the end of its validity range a rule cannot be evaluated: where it was \
                 the only governing rule of its quantity, the speeds there are out of scope, \
                 never a pass. Within the swept range (to {} km/h) this concerns: {}.",
                fixed(vmax, 1),
                ends.join(", ")
            ),
        });
    }
    // Governing rules of confidence U.
    let mut weak: Vec<(String, Vec<String>)> = Vec::new();
    for b in &r.bridges {
        let Some(g) = b.governing.as_ref() else {
            continue;
        };
        if g.rule.confidence.is_some_and(|c| c.tag() == "U") {
            let id = &g.rule.rule_id;
            match weak.iter_mut().find(|w| &w.0 == id) {
                Some(w) => w.1.push(b.id.clone()),
                None => weak.push((id.clone(), vec![b.id.clone()])),
            }
        }
    }
    for (rule, ids) in weak {
        out.push(Caveat {
            topic: "governing rules of confidence U".into(),
            subject: format!("Governing rule {rule}"),
            text: format!(
                "It sets the permissible speed of {} and its source is tagged U (recollection, \
                 not found in a searchable source): check it against the document before \
                 relying on the verdict.",
                ids.join(", ")
            ),
        });
    }
    // A proposed speed outside the sweep.
    for b in &r.bridges {
        let v = b.proposed_speed_kmh / 3.6;
        if v > s.speed_max_m_per_s || v < s.speed_min_m_per_s {
            out.push(Caveat {
                topic: "proposed speeds outside the sweep".into(),
                subject: format!("Bridge {}: proposed speed", b.id),
                text: format!(
                    "The proposed {} km/h lies outside the swept range {}–{} km/h.",
                    fixed(b.proposed_speed_kmh, 1),
                    fixed(s.speed_min_m_per_s * 3.6, 1),
                    fixed(s.speed_max_m_per_s * 3.6, 1)
                ),
            });
        }
    }
    out
}

/// The caveat on a vehicle whose carbody pitch inertia lies outside
/// [`PITCH_INERTIA_LOW`]–[`PITCH_INERTIA_HIGH`] × m·L²/12, with the pitch frequency it gives on
/// the secondary suspension, f = √(k_s·(L1² + L2²)/J)/(2π) (k_s per bogie, bogies at −L1 and
/// +L2), and with m·L²/12.
fn pitch_inertia_caveat(v: &Vehicle) -> Option<Caveat> {
    let c = &v.coach;
    let uniform = c.carbody_mass_kg * c.length_m * c.length_m / 12.0;
    let ratio = c.carbody_pitch_inertia_kg_m2 / uniform;
    if (PITCH_INERTIA_LOW..=PITCH_INERTIA_HIGH).contains(&ratio) {
        return None;
    }
    let k = c.secondary_stiffness_n_per_m
        * (c.rear_bogie_distance_m.powi(2) + c.front_bogie_distance_m.powi(2));
    let f = (k / c.carbody_pitch_inertia_kg_m2).sqrt() / std::f64::consts::TAU;
    let f_uniform = (k / uniform).sqrt() / std::f64::consts::TAU;
    Some(Caveat {
        topic: "carbody pitch inertia".into(),
        subject: format!("Vehicle {}: carbody pitch inertia", v.id),
        text: format!(
            "{} kg·m² is {} × m·L²/12 = {} kg·m² of a uniform carbody of its mass and length \
             ({} kg, {} m){}. It puts the carbody pitch mode on the secondary suspension at {} Hz \
             ({} Hz with m·L²/12), which changes the carbody accelerations above the bogies; \
             Sperling Wz is taken at the carbody centre, where pitch does not enter directly \
             (docs/model.md §4.2). Flagged outside {}–{} × m·L²/12 (the lower bound is \
             judgement, U).",
            sig(c.carbody_pitch_inertia_kg_m2),
            sig(ratio),
            sig(uniform),
            sig(c.carbody_mass_kg),
            sig(c.length_m),
            if ratio < 1.0 {
                format!(", i.e. about {} times lower", fixed(1.0 / ratio, 0))
            } else {
                String::new()
            },
            fixed(f, 2),
            fixed(f_uniform, 2),
            PITCH_INERTIA_LOW,
            PITCH_INERTIA_HIGH
        ),
    })
}

/// "7.4 % above" / "3.1 % below".
fn pct_text(x: f64, up: &str, down: &str) -> String {
    format!(
        "{} % {}",
        fixed(100.0 * x.abs(), 1),
        if x >= 0.0 { up } else { down }
    )
}

/// The seed paper's Tables 5–6 for its spans (see the module doc).
fn seed_comparison(inp: &Inputs<'_>) -> Option<SeedComparison> {
    let r = inp.results;
    let inv = inp.inventory;
    let train = inv.train(&r.settings.train)?;
    let coach = &inv.vehicles[train.coaches.first()?.vehicle].coach;
    if !is_paper_coach(coach) {
        return None;
    }
    let lc = train.characteristic_length_m(&inv.vehicles);
    let mut table5 = Vec::new();
    let mut table6 = Vec::new();
    for b in &r.bridges {
        let Some(p) = inv.bridge(&b.id).and_then(paper_span_of) else {
            continue;
        };
        let f1 = b.frequencies_hz[0];
        let v4 = f1 * lc / f64::from(PAPER_HARMONIC);
        let mut obs: Vec<(u64, Option<u32>, f64)> = b
            .observed_resonances
            .iter()
            .map(|o| (o.speed_m_per_s.to_bits(), o.matched_n, o.speed_m_per_s))
            .collect();
        obs.sort_by(|a, c| a.2.total_cmp(&c.2));
        obs.dedup_by_key(|o| o.0);
        table5.push(Table5Row {
            bridge: b.id.clone(),
            span_m: fixed(b.span_m, 2),
            f1_hz: fixed(f1, 3),
            f1_paper_hz: sig(p.f1_hz),
            f1_diff: format!("{:+.1} %", 100.0 * (f1 / p.f1_hz - 1.0)),
            v4_m_per_s: fixed(v4, 1),
            v4_paper_m_per_s: sig(p.resonance_speed_m_per_s),
            s1: fixed(v4 / (2.0 * f1 * b.span_m), 3),
            s1_paper: sig(p.s1),
            observed: if obs.is_empty() {
                "none".into()
            } else {
                obs.iter()
                    .map(|(_, n, v)| {
                        format!(
                            "{} ({})",
                            fixed(*v, 1),
                            n.map_or_else(|| "-".into(), |n| format!("n={n}"))
                        )
                    })
                    .collect::<Vec<_>>()
                    .join(", ")
            },
        });
        // The largest impact factor over the completed runs (a run that lost wheel contact
        // gives no number, issue 23).
        let max = b
            .runs
            .iter()
            .filter(|x| x.status == "ok")
            .filter_map(|x| x.impact_factor.map(|i| (i, x)))
            .max_by(|a, c| a.0.total_cmp(&c.0))
            .map_or_else(
                || "-".into(),
                |(i, x)| format!("{} at {}, {}", sig(i), speed_text(x.speed_m_per_s), x.track),
            );
        let codes = IMPACT_CODES
            .iter()
            .enumerate()
            .map(|(k, (_, rule, _))| {
                let ours = inp.codes.rule(rule).and_then(|x| {
                    let inputs = std::collections::BTreeMap::from([("L_m".to_string(), b.span_m)]);
                    x.limit_at(&inputs)
                        .ok()
                        .and_then(|l| l.bounds().first().copied())
                });
                format!("{} ({})", opt(ours, |x| fixed(x, 3)), fixed(p.impact[k], 2))
            })
            .collect();
        table6.push(Table6Row {
            bridge: b.id.clone(),
            span_m: fixed(b.span_m, 2),
            codes,
            max_sweep: max,
        });
    }
    if table5.is_empty() {
        return None;
    }
    Some(SeedComparison {
        detection: format!(
            "These spans are the seed paper's: span, E, I and mass per length equal a row of its \
             Table 3 and the train's coach equals its Table 1 (carbody mass, length, bogie \
             distances and axle base), each within 0.1 %. Captions citing the paper's figures \
             (\"seed Fig. n\") refer to the same paper. {} of {} bridges are the paper's.",
            table5.len(),
            r.bridges.len()
        ),
        table5,
        table6_codes: IMPACT_CODES
            .iter()
            .map(|(label, rule, eq)| format!("{label} ({eq}; {rule})"))
            .collect(),
        table6,
        notes: vec![
            format!(
                "Table 5: the paper's resonance is at n = {PAPER_HARMONIC} (v = f1·Lc/4, \
                 Lc = {} m); ours is computed the same way from our f1. The sweep's observed \
                 peaks are listed with their harmonic.",
                sig(lc)
            ),
            "Table 6: each code's impact factor as the rule tables give it at the span, the \
             paper's value in parentheses; the paper's Iranian column is not reproducible by the \
             printed Eq. 18 (docs/model.md §11). The last column is the largest impact factor of \
             this sweep over the runs that completed normally."
                .into(),
        ],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seed() -> crate::model::Inventory {
        crate::model::inventory::load(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("bridges/indian-railways.toml"),
        )
        .unwrap()
    }

    /// The seed coach's printed J_c (56,932 kg·m²) is flagged with the numbers of
    /// docs/model.md §4.2 (about 40× below m·L²/12 = 2.24e6 kg·m²; pitch at 5.5 Hz, 0.88 Hz
    /// with m·L²/12; hand-computed there, 2 decimals); a realistic J_c is not.
    #[test]
    fn implausible_carbody_pitch_inertia_is_flagged_with_its_pitch_frequency() {
        let mut v = seed().vehicles[0].clone();
        let c = pitch_inertia_caveat(&v).expect("the printed value is flagged");
        for s in [
            "2.243e6 kg·m²",
            "about 39 times lower",
            "at 5.50 Hz",
            "(0.88 Hz with m·L²/12)",
        ] {
            assert!(c.text.contains(s), "{s} not in {}", c.text);
        }
        v.coach.carbody_pitch_inertia_kg_m2 = 2.0e6;
        assert!(pitch_inertia_caveat(&v).is_none());
        v.coach.carbody_pitch_inertia_kg_m2 = 4.0 * 2.243e6;
        assert!(pitch_inertia_caveat(&v).is_some(), "above m·L²/4");
    }

    /// The seed paper's spans are recognised by their Table 3 section, not by span alone.
    #[test]
    fn seed_spans_are_recognised_by_their_whole_section() {
        let inv = seed();
        for b in &inv.bridges {
            assert!(paper_span_of(b).is_some(), "{}", b.id);
        }
        let mut b = inv.bridges[1].clone();
        b.second_moment_m4 *= 1.01;
        assert!(paper_span_of(&b).is_none(), "I 1 % off");
        let mut b = inv.bridges[1].clone();
        b.mass_per_length_kg_per_m += 1000.0;
        assert!(paper_span_of(&b).is_none(), "superimposed mass added");
        assert!(is_paper_coach(&inv.vehicles[0].coach));
        let mut c = inv.vehicles[0].coach;
        c.length_m = 26.0;
        assert!(!is_paper_coach(&c));
    }
}
