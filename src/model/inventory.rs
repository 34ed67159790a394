//! Reading and validating an inventory file (`bridges/*.toml`).
//!
//! The file is deserialised into "raw" types that mirror the TOML (every key carries its unit in
//! its name, unknown keys are rejected) and then validated into the model types of
//! [`crate::model`]. Every value is checked for being finite and in a plausible range; an error
//! names the file, the line and column, the key and what was expected.

use std::path::Path;

use serde::Deserialize;
use toml::Spanned;

use super::{
    Analysis, Bridge, CoachParams, Inventory, ReportMeta, Signoff, SignoffEntry, SiteConditions,
    Sweep, TrackClass, TrackFoundationBasis, Train, TrainCoach, Vehicle,
};
use crate::error::{line_col, Error, InputError, Result};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInventory {
    #[serde(default)]
    inventory: Option<RawMeta>,
    #[serde(default)]
    analysis: Option<Spanned<RawAnalysis>>,
    #[serde(default, rename = "bridge")]
    bridges: Vec<Spanned<RawBridge>>,
    #[serde(default, rename = "vehicle")]
    vehicles: Vec<Spanned<RawVehicle>>,
    #[serde(default, rename = "train")]
    trains: Vec<Spanned<RawTrain>>,
    #[serde(default, rename = "track")]
    tracks: Vec<Spanned<RawTrack>>,
    #[serde(default)]
    sweep: Option<Spanned<RawSweep>>,
    #[serde(default)]
    signoff: Option<RawSignoff>,
    #[serde(default)]
    report: Option<RawReport>,
}

/// `[report]`: the document identification of the report's cover.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawReport {
    title: Option<Spanned<String>>,
    document_number: Option<Spanned<String>>,
    revision: Option<Spanned<String>>,
    status: Option<Spanned<String>>,
    client: Option<Spanned<String>>,
    project: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSignoff {
    prepared_by: Option<String>,
    prepared_date: Option<Spanned<String>>,
    checked_by: Option<String>,
    checked_date: Option<Spanned<String>>,
    approved_by: Option<String>,
    approved_date: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSweep {
    speed_min_m_per_s: Option<Spanned<f64>>,
    speed_max_m_per_s: Option<Spanned<f64>>,
    speed_step_m_per_s: Option<Spanned<f64>>,
    tracks: Option<Spanned<Vec<Spanned<String>>>>,
    train: Option<Spanned<String>>,
    model: Option<Spanned<String>>,
    irregularity_class: Option<Spanned<i64>>,
    seeds: Option<Spanned<Vec<Spanned<i64>>>>,
    rule_sets: Option<Spanned<Vec<Spanned<String>>>>,
    proposed_speed_kmh: Option<Spanned<f64>>,
    resonance_refinement: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMeta {
    name: Option<String>,
    description: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAnalysis {
    dt_s: Option<Spanned<f64>>,
    newmark_beta: Option<Spanned<f64>>,
    newmark_gamma: Option<Spanned<f64>>,
    approach_length_m: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBridge {
    id: Spanned<String>,
    name: Option<String>,
    span_m: Spanned<f64>,
    youngs_modulus_pa: Spanned<f64>,
    second_moment_m4: Spanned<f64>,
    mass_per_length_kg_per_m: Spanned<f64>,
    damping_ratio: Spanned<f64>,
    element_length_m: Option<Spanned<f64>>,
    line: Option<String>,
    chainage_km: Option<Spanned<f64>>,
    current_speed_kmh: Option<Spanned<f64>>,
    proposed_speed_kmh: Option<Spanned<f64>>,
    girder_spacing_m: Option<Spanned<f64>>,
    track_type: Option<Spanned<String>>,
    track_maintenance: Option<Spanned<String>>,
    comfort_level: Option<Spanned<String>>,
    gb10070_zone: Option<Spanned<String>>,
    gb10070_period: Option<Spanned<String>>,
    fta_land_use: Option<Spanned<String>>,
    fta_event_frequency: Option<Spanned<String>>,
    fta_curve: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVehicle {
    id: Spanned<String>,
    name: Option<String>,
    length_m: Spanned<f64>,
    carbody_mass_kg: Spanned<f64>,
    carbody_pitch_inertia_kg_m2: Spanned<f64>,
    bogie_mass_kg: Spanned<f64>,
    bogie_pitch_inertia_kg_m2: Spanned<f64>,
    wheelset_mass_kg: Spanned<f64>,
    primary_stiffness_n_per_m: Spanned<f64>,
    primary_damping_n_s_per_m: Spanned<f64>,
    secondary_stiffness_n_per_m: Spanned<f64>,
    secondary_damping_n_s_per_m: Spanned<f64>,
    rear_bogie_distance_m: Spanned<f64>,
    front_bogie_distance_m: Spanned<f64>,
    axle_base_m: Spanned<f64>,
    wheel_radius_m: Option<Spanned<f64>>,
    contact_stiffness_n_per_m: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTrain {
    id: Spanned<String>,
    name: Option<String>,
    coaches: Spanned<Vec<Spanned<RawTrainCoach>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTrainCoach {
    vehicle: Spanned<String>,
    count: Option<Spanned<i64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTrack {
    id: Spanned<String>,
    name: Option<String>,
    rail_youngs_modulus_pa: Spanned<f64>,
    rail_second_moment_m4: Spanned<f64>,
    rail_mass_per_length_kg_per_m: Spanned<f64>,
    rails: Spanned<i64>,
    support_stiffness_n_per_m: Option<Spanned<f64>>,
    support_damping_n_s_per_m: Option<Spanned<f64>>,
    support_spacing_m: Option<Spanned<f64>>,
    foundation_stiffness_n_per_m2: Option<Spanned<f64>>,
    foundation_damping_n_s_per_m2: Option<Spanned<f64>>,
}

/// Context for locating and phrasing errors while validating one file.
struct Ctx<'a> {
    path: &'a Path,
    src: &'a str,
}

impl Ctx<'_> {
    fn err_at(&self, offset: Option<usize>, key: String, message: String) -> Error {
        Error::Input(InputError {
            path: self.path.to_path_buf(),
            position: offset.map(|o| line_col(self.src, o)),
            key,
            message,
        })
    }

    /// Checks that a number is finite and within `[lo, hi]` (inclusive).
    fn num(
        &self,
        v: &Spanned<f64>,
        key: &str,
        owner: &str,
        lo: f64,
        hi: f64,
        unit: &str,
    ) -> Result<f64> {
        let x = *v.get_ref();
        if x.is_finite() && x >= lo && x <= hi {
            Ok(x)
        } else {
            Err(self.err_at(
                Some(v.span().start),
                format!("{owner}.{key}"),
                format!("expected a finite number in [{lo}, {hi}] {unit}, got {x}"),
            ))
        }
    }

    fn id(&self, v: &Spanned<String>, owner: &str) -> Result<String> {
        let s = v.get_ref();
        let ok = !s.is_empty()
            && s.len() <= 64
            && s.chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c));
        if ok {
            Ok(s.clone())
        } else {
            Err(self.err_at(
                Some(v.span().start),
                format!("{owner}.id"),
                format!("expected 1–64 characters of A–Z, a–z, 0–9, '-', '_' or '.', got {s:?}"),
            ))
        }
    }
}

/// Reads and validates an inventory file.
///
/// # Errors
/// [`Error::Io`] if the file cannot be read, [`Error::Input`] naming file, line, key and the
/// expectation for any syntax error, unknown key, out-of-range value or dangling reference.
pub fn load(path: &Path) -> Result<Inventory> {
    let src = std::fs::read_to_string(path).map_err(|source| Error::Io {
        action: "read",
        path: path.to_path_buf(),
        source,
    })?;
    parse(path, &src)
}

/// Parses and validates inventory text (`path` is used for messages only).
///
/// # Errors
/// As [`load`].
pub fn parse(path: &Path, src: &str) -> Result<Inventory> {
    parse_impl(path, src, false).map(|(inv, _)| inv)
}

/// Reads an inventory like [`load`], but a `[[bridge]]` whose values are invalid is set aside
/// instead of stopping the load: the valid bridges are returned with the errors of the invalid
/// ones (`assess --keep-going`). Syntax errors, unknown keys and invalid vehicles, trains,
/// tracks or settings still stop it, as does an inventory with no valid bridge.
///
/// # Errors
/// As [`load`], except for bridge values.
pub fn load_keep_going(path: &Path) -> Result<(Inventory, Vec<InputError>)> {
    let src = std::fs::read_to_string(path).map_err(|source| Error::Io {
        action: "read",
        path: path.to_path_buf(),
        source,
    })?;
    parse_impl(path, &src, true)
}

fn parse_impl(path: &Path, src: &str, keep_going: bool) -> Result<(Inventory, Vec<InputError>)> {
    let cx = Ctx { path, src };
    let raw: RawInventory = toml::from_str(src).map_err(|e| {
        cx.err_at(
            e.span().map(|s| s.start),
            String::new(),
            format!("invalid inventory TOML: {}", e.message()),
        )
    })?;

    let analysis = validate_analysis(&cx, raw.analysis.as_ref())?;

    let mut bridges = Vec::with_capacity(raw.bridges.len());
    let mut invalid = Vec::new();
    for (i, b) in raw.bridges.iter().enumerate() {
        let checked = validate_bridge(&cx, i, b).and_then(|bridge| {
            check_unique(
                &cx,
                bridges.iter().map(|x: &Bridge| &x.id),
                &bridge.id,
                &b.get_ref().id,
                "bridge",
            )
            .map(|()| bridge)
        });
        match checked {
            Ok(bridge) => bridges.push(bridge),
            Err(Error::Input(e)) if keep_going => invalid.push(e),
            Err(e) => return Err(e),
        }
    }
    let mut vehicles = Vec::with_capacity(raw.vehicles.len());
    for (i, v) in raw.vehicles.iter().enumerate() {
        let vehicle = validate_vehicle(&cx, i, v)?;
        check_unique(
            &cx,
            vehicles.iter().map(|x: &Vehicle| &x.id),
            &vehicle.id,
            &v.get_ref().id,
            "vehicle",
        )?;
        vehicles.push(vehicle);
    }
    let mut trains = Vec::with_capacity(raw.trains.len());
    for (i, t) in raw.trains.iter().enumerate() {
        let train = validate_train(&cx, i, t, &vehicles)?;
        check_unique(
            &cx,
            trains.iter().map(|x: &Train| &x.id),
            &train.id,
            &t.get_ref().id,
            "train",
        )?;
        trains.push(train);
    }
    let mut tracks = Vec::with_capacity(raw.tracks.len());
    for (i, t) in raw.tracks.iter().enumerate() {
        let track = validate_track(&cx, i, t)?;
        check_unique(
            &cx,
            tracks.iter().map(|x: &TrackClass| &x.id),
            &track.id,
            &t.get_ref().id,
            "track",
        )?;
        tracks.push(track);
    }
    if bridges.is_empty() {
        if let Some(first) = invalid.into_iter().next() {
            return Err(Error::Input(first));
        }
        return Err(cx.err_at(
            None,
            "bridge".into(),
            "the inventory holds no [[bridge]] table".into(),
        ));
    }
    let sweep = validate_sweep(&cx, raw.sweep.as_ref(), &tracks, &trains)?;
    let meta = raw.inventory.unwrap_or(RawMeta {
        name: None,
        description: None,
    });
    let signoff = validate_signoff(&cx, raw.signoff)?;
    let report = validate_report(&cx, raw.report)?;
    Ok((
        Inventory {
            path: path.to_path_buf(),
            name: meta.name,
            description: meta.description,
            analysis,
            bridges,
            vehicles,
            trains,
            tracks,
            sweep,
            signoff,
            report,
        },
        invalid,
    ))
}

fn validate_signoff(cx: &Ctx<'_>, raw: Option<RawSignoff>) -> Result<Signoff> {
    let Some(r) = raw else {
        return Ok(Signoff::default());
    };
    let date = |d: Option<Spanned<String>>, key: &str| -> Result<Option<String>> {
        match d {
            None => Ok(None),
            Some(d) if is_iso_date(d.get_ref()) => Ok(Some(d.into_inner())),
            Some(d) => Err(cx.err_at(
                Some(d.span().start),
                format!("signoff.{key}"),
                format!("expected a date YYYY-MM-DD, got {:?}", d.get_ref()),
            )),
        }
    };
    Ok(Signoff {
        prepared: SignoffEntry {
            name: r.prepared_by,
            date: date(r.prepared_date, "prepared_date")?,
        },
        checked: SignoffEntry {
            name: r.checked_by,
            date: date(r.checked_date, "checked_date")?,
        },
        approved: SignoffEntry {
            name: r.approved_by,
            date: date(r.approved_date, "approved_date")?,
        },
    })
}

/// Longest accepted `[report] title`, characters: a cover line, not a paragraph.
const REPORT_TITLE_MAX_CHARS: usize = 200;
/// Longest accepted value of the other `[report]` keys, characters.
const REPORT_FIELD_MAX_CHARS: usize = 100;
/// Longest accepted `[report] revision`, characters ("P01", "C2", "Rev. 3").
const REPORT_REVISION_MAX_CHARS: usize = 16;

/// `[report]`: every key optional; a value given must be a single line of text (no control
/// characters), not blank, and at most a cover line long.
fn validate_report(cx: &Ctx<'_>, raw: Option<RawReport>) -> Result<ReportMeta> {
    let Some(r) = raw else {
        return Ok(ReportMeta::default());
    };
    let text = |v: Option<Spanned<String>>, key: &str, max: usize| -> Result<Option<String>> {
        let Some(v) = v else { return Ok(None) };
        let s = v.get_ref();
        let n = s.chars().count();
        if s.trim().is_empty() || n > max || s.chars().any(char::is_control) {
            return Err(cx.err_at(
                Some(v.span().start),
                format!("report.{key}"),
                format!(
                    "expected one line of text, 1–{max} characters without control characters \
                     (line breaks, tabs), got {s:?}"
                ),
            ));
        }
        Ok(Some(s.trim().to_string()))
    };
    Ok(ReportMeta {
        title: text(r.title, "title", REPORT_TITLE_MAX_CHARS)?,
        document_number: text(r.document_number, "document_number", REPORT_FIELD_MAX_CHARS)?,
        revision: text(r.revision, "revision", REPORT_REVISION_MAX_CHARS)?,
        status: text(r.status, "status", REPORT_FIELD_MAX_CHARS)?,
        client: text(r.client, "client", REPORT_FIELD_MAX_CHARS)?,
        project: text(r.project, "project", REPORT_FIELD_MAX_CHARS)?,
    })
}

/// True for a calendar date written `YYYY-MM-DD` (month 1–12, day 1–31).
#[must_use]
pub fn is_iso_date(s: &str) -> bool {
    let b = s.as_bytes();
    if b.len() != 10 || b[4] != b'-' || b[7] != b'-' {
        return false;
    }
    let num = |r: std::ops::Range<usize>| {
        s.get(r)
            .filter(|t| t.bytes().all(|c| c.is_ascii_digit()))
            .and_then(|t| t.parse::<u32>().ok())
    };
    matches!(
        (num(0..4), num(5..7), num(8..10)),
        (Some(_), Some(m), Some(d)) if (1..=12).contains(&m) && (1..=31).contains(&d)
    )
}

fn strings(v: &Spanned<Vec<Spanned<String>>>) -> Vec<(String, usize)> {
    v.get_ref()
        .iter()
        .map(|s| (s.get_ref().clone(), s.span().start))
        .collect()
}

fn validate_sweep(
    cx: &Ctx<'_>,
    raw: Option<&Spanned<RawSweep>>,
    tracks: &[TrackClass],
    trains: &[Train],
) -> Result<Sweep> {
    let mut s = Sweep {
        tracks: tracks.iter().map(|t| t.id.clone()).collect(),
        ..Sweep::default()
    };
    let Some(raw) = raw else { return Ok(s) };
    let r = raw.get_ref();
    let o = "sweep";
    if let Some(v) = &r.speed_min_m_per_s {
        s.speed_min_m_per_s = cx.num(v, "speed_min_m_per_s", o, 0.5, 200.0, "m/s")?;
    }
    if let Some(v) = &r.speed_max_m_per_s {
        s.speed_max_m_per_s = cx.num(v, "speed_max_m_per_s", o, 0.5, 200.0, "m/s")?;
    }
    if let Some(v) = &r.speed_step_m_per_s {
        s.speed_step_m_per_s = cx.num(v, "speed_step_m_per_s", o, 0.01, 100.0, "m/s")?;
    }
    if s.speed_max_m_per_s < s.speed_min_m_per_s {
        return Err(cx.err_at(
            Some(raw.span().start),
            "sweep.speed_max_m_per_s".into(),
            format!(
                "speed_max_m_per_s ({}) is below speed_min_m_per_s ({})",
                s.speed_max_m_per_s, s.speed_min_m_per_s
            ),
        ));
    }
    if let Some(v) = &r.tracks {
        let mut list = Vec::new();
        for (id, at) in strings(v) {
            if id != "none" && !tracks.iter().any(|t| t.id == id) {
                return Err(cx.err_at(
                    Some(at),
                    "sweep.tracks".into(),
                    format!("no [[track]] with id {id:?} (or \"none\")"),
                ));
            }
            list.push(id);
        }
        if list.is_empty() {
            return Err(cx.err_at(
                Some(v.span().start),
                "sweep.tracks".into(),
                "expected at least one track id".into(),
            ));
        }
        s.tracks = list;
    }
    if s.tracks.is_empty() {
        s.tracks = vec!["none".into()];
    }
    if let Some(t) = &r.train {
        if !trains.iter().any(|x| &x.id == t.get_ref()) {
            return Err(cx.err_at(
                Some(t.span().start),
                "sweep.train".into(),
                format!("no [[train]] with id {:?}", t.get_ref()),
            ));
        }
        s.train = Some(t.get_ref().clone());
    }
    if let Some(m) = &r.model {
        s.model = match m.get_ref().as_str() {
            "coach" | "sprung-mass" | "moving-force" => m.get_ref().clone(),
            other => {
                return Err(cx.err_at(
                    Some(m.span().start),
                    "sweep.model".into(),
                    format!(
                        "expected \"coach\", \"sprung-mass\" or \"moving-force\", got {other:?}"
                    ),
                ))
            }
        };
    }
    if let Some(c) = &r.irregularity_class {
        s.irregularity_class = match *c.get_ref() {
            0 => None,
            n @ 1..=6 => Some(n as u8),
            n => {
                return Err(cx.err_at(
                    Some(c.span().start),
                    "sweep.irregularity_class".into(),
                    format!("expected an FRA class 1–6, or 0 for a smooth rail, got {n}"),
                ))
            }
        };
    }
    if let Some(v) = &r.seeds {
        let mut seeds = Vec::new();
        for x in v.get_ref() {
            let n = *x.get_ref();
            if n < 0 {
                return Err(cx.err_at(
                    Some(x.span().start),
                    "sweep.seeds".into(),
                    format!("expected a non-negative integer seed, got {n}"),
                ));
            }
            seeds.push(n as u64);
        }
        if seeds.is_empty() {
            return Err(cx.err_at(
                Some(v.span().start),
                "sweep.seeds".into(),
                "expected at least one seed".into(),
            ));
        }
        s.seeds = seeds;
    }
    if let Some(v) = &r.rule_sets {
        s.rule_sets = Some(strings(v).into_iter().map(|x| x.0).collect());
    }
    if let Some(v) = &r.proposed_speed_kmh {
        s.proposed_speed_kmh = Some(cx.num(v, "proposed_speed_kmh", o, 1.0, 700.0, "km/h")?);
    }
    if let Some(b) = r.resonance_refinement {
        s.resonance_refinement = b;
    }
    Ok(s)
}

/// Allowed values of an optional categorical bridge key; `None` when absent.
fn choice_opt(
    cx: &Ctx<'_>,
    v: &Option<Spanned<String>>,
    key: &str,
    owner: &str,
    allowed: &[&str],
) -> Result<Option<String>> {
    match v {
        None => Ok(None),
        Some(_) => choice(cx, v, key, owner, allowed, "").map(Some),
    }
}

/// Allowed values of a categorical bridge key (the rule tables' selectors).
fn choice(
    cx: &Ctx<'_>,
    v: &Option<Spanned<String>>,
    key: &str,
    owner: &str,
    allowed: &[&str],
    default: &str,
) -> Result<String> {
    match v {
        None => Ok(default.to_string()),
        Some(s) if allowed.contains(&s.get_ref().as_str()) => Ok(s.get_ref().clone()),
        Some(s) => Err(cx.err_at(
            Some(s.span().start),
            format!("{owner}.{key}"),
            format!("expected one of {allowed:?}, got {:?}", s.get_ref()),
        )),
    }
}

fn check_unique<'a>(
    cx: &Ctx<'_>,
    mut existing: impl Iterator<Item = &'a String>,
    id: &str,
    at: &Spanned<String>,
    what: &str,
) -> Result<()> {
    if existing.any(|e| e == id) {
        Err(cx.err_at(
            Some(at.span().start),
            format!("{what}.id"),
            format!("duplicate {what} id {id:?}: ids must be unique"),
        ))
    } else {
        Ok(())
    }
}

fn validate_analysis(cx: &Ctx<'_>, raw: Option<&Spanned<RawAnalysis>>) -> Result<Analysis> {
    let mut a = Analysis::default();
    let Some(raw) = raw else { return Ok(a) };
    let raw = raw.get_ref();
    let o = "analysis";
    if let Some(v) = &raw.dt_s {
        a.dt_s = cx.num(v, "dt_s", o, 1e-6, 0.05, "s")?;
    }
    if let Some(v) = &raw.newmark_beta {
        a.newmark_beta = cx.num(v, "newmark_beta", o, 0.0, 0.5, "")?;
    }
    if let Some(v) = &raw.newmark_gamma {
        a.newmark_gamma = cx.num(v, "newmark_gamma", o, 0.5, 1.0, "")?;
    }
    if let Some(v) = &raw.approach_length_m {
        a.approach_length_m = cx.num(v, "approach_length_m", o, 2.0, 500.0, "m")?;
    }
    if a.newmark_beta < 0.25 * a.newmark_gamma {
        let at = raw.newmark_beta.as_ref().map(|s| s.span().start);
        return Err(cx.err_at(
            at,
            "analysis.newmark_beta".into(),
            format!(
                "β = {} < γ/4 = {}: Newmark is then only conditionally stable; use β ≥ γ/4",
                a.newmark_beta,
                0.25 * a.newmark_gamma
            ),
        ));
    }
    Ok(a)
}

fn validate_bridge(cx: &Ctx<'_>, i: usize, raw: &Spanned<RawBridge>) -> Result<Bridge> {
    let r = raw.get_ref();
    let owner0 = format!("bridge[{i}]");
    let id = cx.id(&r.id, &owner0)?;
    let o = format!("bridge {id:?}");
    let span_m = cx.num(&r.span_m, "span_m", &o, 1.0, 300.0, "m")?;
    let element_length_m = match &r.element_length_m {
        Some(v) => cx.num(v, "element_length_m", &o, 0.01, span_m / 2.0, "m")?,
        None => 0.5,
    };
    let opt = |v: &Option<Spanned<f64>>,
               key: &str,
               lo: f64,
               hi: f64,
               unit: &str|
     -> Result<Option<f64>> {
        v.as_ref()
            .map(|x| cx.num(x, key, &o, lo, hi, unit))
            .transpose()
    };
    // Allowed values come from the rule tables' selector registry, the single source.
    let sel = |name: &str| -> &'static [&'static str] {
        crate::codes::registry::SELECTORS
            .iter()
            .find(|s| s.name == name)
            .map_or(&[], |s| s.values)
    };
    let site = SiteConditions {
        track_type: choice(
            cx,
            &r.track_type,
            "track_type",
            &o,
            sel("track_type"),
            "ballasted",
        )?,
        track_maintenance: choice(
            cx,
            &r.track_maintenance,
            "track_maintenance",
            &o,
            sel("track_maintenance"),
            "standard",
        )?,
        comfort_level: choice(
            cx,
            &r.comfort_level,
            "comfort_level",
            &o,
            sel("comfort_level"),
            "good",
        )?,
        gb10070_zone: choice_opt(cx, &r.gb10070_zone, "gb10070_zone", &o, sel("gb_zone"))?,
        gb10070_period: choice_opt(cx, &r.gb10070_period, "gb10070_period", &o, sel("period"))?,
        fta_land_use: choice_opt(cx, &r.fta_land_use, "fta_land_use", &o, sel("fta_land_use"))?,
        fta_event_frequency: choice_opt(
            cx,
            &r.fta_event_frequency,
            "fta_event_frequency",
            &o,
            sel("event_frequency"),
        )?,
        fta_curve: choice_opt(cx, &r.fta_curve, "fta_curve", &o, sel("fta_curve"))?,
    };
    Ok(Bridge {
        name: r.name.clone(),
        line: r.line.clone(),
        chainage_km: opt(&r.chainage_km, "chainage_km", -1e5, 1e5, "km")?,
        current_speed_kmh: opt(
            &r.current_speed_kmh,
            "current_speed_kmh",
            1.0,
            700.0,
            "km/h",
        )?,
        proposed_speed_kmh: opt(
            &r.proposed_speed_kmh,
            "proposed_speed_kmh",
            1.0,
            700.0,
            "km/h",
        )?,
        girder_spacing_m: opt(&r.girder_spacing_m, "girder_spacing_m", 0.3, 20.0, "m")?,
        site,
        span_m,
        youngs_modulus_pa: cx.num(
            &r.youngs_modulus_pa,
            "youngs_modulus_pa",
            &o,
            1e8,
            5e11,
            "Pa",
        )?,
        second_moment_m4: cx.num(
            &r.second_moment_m4,
            "second_moment_m4",
            &o,
            1e-5,
            1e3,
            "m^4",
        )?,
        mass_per_length_kg_per_m: cx.num(
            &r.mass_per_length_kg_per_m,
            "mass_per_length_kg_per_m",
            &o,
            10.0,
            1e6,
            "kg/m",
        )?,
        damping_ratio: cx.num(
            &r.damping_ratio,
            "damping_ratio",
            &o,
            0.0,
            0.2,
            "(fraction of critical)",
        )?,
        element_length_m,
        id,
    })
}

fn validate_vehicle(cx: &Ctx<'_>, i: usize, raw: &Spanned<RawVehicle>) -> Result<Vehicle> {
    let r = raw.get_ref();
    let id = cx.id(&r.id, &format!("vehicle[{i}]"))?;
    let o = format!("vehicle {id:?}");
    let p = CoachParams {
        length_m: cx.num(&r.length_m, "length_m", &o, 2.0, 50.0, "m")?,
        carbody_mass_kg: cx.num(&r.carbody_mass_kg, "carbody_mass_kg", &o, 100.0, 5e5, "kg")?,
        carbody_pitch_inertia_kg_m2: cx.num(
            &r.carbody_pitch_inertia_kg_m2,
            "carbody_pitch_inertia_kg_m2",
            &o,
            1.0,
            1e9,
            "kg·m²",
        )?,
        bogie_mass_kg: cx.num(&r.bogie_mass_kg, "bogie_mass_kg", &o, 10.0, 1e5, "kg")?,
        bogie_pitch_inertia_kg_m2: cx.num(
            &r.bogie_pitch_inertia_kg_m2,
            "bogie_pitch_inertia_kg_m2",
            &o,
            1.0,
            1e7,
            "kg·m²",
        )?,
        wheelset_mass_kg: cx.num(&r.wheelset_mass_kg, "wheelset_mass_kg", &o, 10.0, 2e4, "kg")?,
        primary_stiffness_n_per_m: cx.num(
            &r.primary_stiffness_n_per_m,
            "primary_stiffness_n_per_m",
            &o,
            1e3,
            1e10,
            "N/m",
        )?,
        primary_damping_n_s_per_m: cx.num(
            &r.primary_damping_n_s_per_m,
            "primary_damping_n_s_per_m",
            &o,
            0.0,
            1e8,
            "N·s/m",
        )?,
        secondary_stiffness_n_per_m: cx.num(
            &r.secondary_stiffness_n_per_m,
            "secondary_stiffness_n_per_m",
            &o,
            1e3,
            1e10,
            "N/m",
        )?,
        secondary_damping_n_s_per_m: cx.num(
            &r.secondary_damping_n_s_per_m,
            "secondary_damping_n_s_per_m",
            &o,
            0.0,
            1e8,
            "N·s/m",
        )?,
        rear_bogie_distance_m: cx.num(
            &r.rear_bogie_distance_m,
            "rear_bogie_distance_m",
            &o,
            0.1,
            25.0,
            "m",
        )?,
        front_bogie_distance_m: cx.num(
            &r.front_bogie_distance_m,
            "front_bogie_distance_m",
            &o,
            0.1,
            25.0,
            "m",
        )?,
        axle_base_m: cx.num(&r.axle_base_m, "axle_base_m", &o, 0.1, 6.0, "m")?,
        wheel_radius_m: match &r.wheel_radius_m {
            Some(v) => cx.num(v, "wheel_radius_m", &o, 0.2, 0.8, "m")?,
            None => 0.4575,
        },
        contact_stiffness_n_per_m: 0.0,
    };
    let mut p = p;
    p.contact_stiffness_n_per_m = match &r.contact_stiffness_n_per_m {
        Some(v) => cx.num(v, "contact_stiffness_n_per_m", &o, 1e7, 1e11, "N/m")?,
        None => {
            let max_axle = p.axles().iter().map(|a| a.1).fold(0.0, f64::max);
            super::hertz_wheelset_stiffness_n_per_m(0.5 * max_axle, p.wheel_radius_m)
        }
    };
    // The bogies with their axles must fit inside the coach, centred on the carbody centre.
    let half = 0.5 * p.length_m;
    let reach = p.rear_bogie_distance_m.max(p.front_bogie_distance_m) + 0.5 * p.axle_base_m;
    if reach > half {
        return Err(cx.err_at(
            Some(r.length_m.span().start),
            format!("{o}.length_m"),
            format!(
                "the outermost axle sits {reach} m from the carbody centre, beyond half the coach length ({half} m): \
                 check length_m, rear_bogie_distance_m, front_bogie_distance_m and axle_base_m"
            ),
        ));
    }
    Ok(Vehicle {
        id,
        name: r.name.clone(),
        coach: p,
    })
}

fn validate_train(
    cx: &Ctx<'_>,
    i: usize,
    raw: &Spanned<RawTrain>,
    vehicles: &[Vehicle],
) -> Result<Train> {
    let r = raw.get_ref();
    let id = cx.id(&r.id, &format!("train[{i}]"))?;
    let o = format!("train {id:?}");
    let mut coaches = Vec::new();
    for c in r.coaches.get_ref() {
        let c = c.get_ref();
        let name = c.vehicle.get_ref();
        let Some(vi) = vehicles.iter().position(|v| &v.id == name) else {
            let known: Vec<&str> = vehicles.iter().map(|v| v.id.as_str()).collect();
            return Err(cx.err_at(
                Some(c.vehicle.span().start),
                format!("{o}.coaches.vehicle"),
                format!("no [[vehicle]] with id {name:?} (known: {known:?})"),
            ));
        };
        let count = match &c.count {
            Some(n) if (1..=100).contains(n.get_ref()) => *n.get_ref() as usize,
            Some(n) => {
                return Err(cx.err_at(
                    Some(n.span().start),
                    format!("{o}.coaches.count"),
                    format!(
                        "expected a whole number of coaches in [1, 100], got {}",
                        n.get_ref()
                    ),
                ))
            }
            None => 1,
        };
        coaches.push(TrainCoach { vehicle: vi, count });
    }
    if coaches.is_empty() {
        return Err(cx.err_at(
            Some(r.coaches.span().start),
            format!("{o}.coaches"),
            "expected at least one coach".into(),
        ));
    }
    Ok(Train {
        id,
        name: r.name.clone(),
        coaches,
    })
}

fn validate_track(cx: &Ctx<'_>, i: usize, raw: &Spanned<RawTrack>) -> Result<TrackClass> {
    let r = raw.get_ref();
    let id = cx.id(&r.id, &format!("track[{i}]"))?;
    if id == "none" {
        return Err(cx.err_at(
            Some(r.id.span().start),
            format!("track[{i}].id"),
            "\"none\" is reserved for axles running directly on the deck".into(),
        ));
    }
    let o = format!("track {id:?}");
    let rails = match *r.rails.get_ref() {
        n @ 1..=2 => n as u32,
        n => {
            return Err(cx.err_at(
                Some(r.rails.span().start),
                format!("{o}.rails"),
                format!("expected 1 (the beam is one rail) or 2 (the beam is both rails of the track), got {n}"),
            ))
        }
    };
    let per_support = (
        &r.support_stiffness_n_per_m,
        &r.support_damping_n_s_per_m,
        &r.support_spacing_m,
    );
    let per_metre = (
        &r.foundation_stiffness_n_per_m2,
        &r.foundation_damping_n_s_per_m2,
    );
    let basis = match (per_support, per_metre) {
        ((Some(k), Some(c), Some(s)), (None, None)) => TrackFoundationBasis::PerSupport {
            stiffness_n_per_m: cx.num(k, "support_stiffness_n_per_m", &o, 1e5, 1e10, "N/m")?,
            damping_n_s_per_m: cx.num(c, "support_damping_n_s_per_m", &o, 0.0, 1e8, "N·s/m")?,
            spacing_m: cx.num(s, "support_spacing_m", &o, 0.2, 2.0, "m")?,
        },
        ((None, None, None), (Some(k), Some(c))) => TrackFoundationBasis::PerMetre {
            stiffness_n_per_m2: cx.num(
                k,
                "foundation_stiffness_n_per_m2",
                &o,
                1e5,
                1e11,
                "N/m per m",
            )?,
            damping_n_s_per_m2: cx.num(
                c,
                "foundation_damping_n_s_per_m2",
                &o,
                0.0,
                1e9,
                "N·s/m per m",
            )?,
        },
        _ => {
            return Err(cx.err_at(
                Some(raw.span().start),
                o,
                "give the foundation either per rail support (support_stiffness_n_per_m, \
                 support_damping_n_s_per_m, support_spacing_m) or per metre of rail \
                 (foundation_stiffness_n_per_m2, foundation_damping_n_s_per_m2), not a mix"
                    .into(),
            ))
        }
    };
    Ok(TrackClass {
        name: r.name.clone(),
        rail_youngs_modulus_pa: cx.num(
            &r.rail_youngs_modulus_pa,
            "rail_youngs_modulus_pa",
            &o,
            1e9,
            5e11,
            "Pa",
        )?,
        rail_second_moment_m4: cx.num(
            &r.rail_second_moment_m4,
            "rail_second_moment_m4",
            &o,
            1e-7,
            1e-3,
            "m^4",
        )?,
        rail_mass_per_length_kg_per_m: cx.num(
            &r.rail_mass_per_length_kg_per_m,
            "rail_mass_per_length_kg_per_m",
            &o,
            5.0,
            500.0,
            "kg/m",
        )?,
        rails,
        basis,
        id,
    })
}
