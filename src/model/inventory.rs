//! Reading and validating an inventory file (`bridges/*.toml`).
//!
//! The file is deserialised into "raw" types that mirror the TOML (every key carries its unit in
//! its name, unknown keys are rejected) and then validated into the model types of
//! [`crate::model`]. Every value is checked for being finite and in a plausible range (the
//! numbers that size the computation — speeds, time step, element counts, coaches per train,
//! seeds — against the documented bounds of [`crate::bounds`]); an error names the file, the
//! line and column, the key path (`bridge[2].span_m`, also for a value of the wrong type, a
//! duplicate key or an integer out of range) and what was expected. Ids name files (one CSV
//! per bridge): they must be safe file names on every system and unique ignoring case. Values
//! echoed in a message are cut to 64 characters.

use std::path::Path;

use serde::Deserialize;
use toml::Spanned;

use super::library::TrainLibrary;
use super::{
    Analysis, Axle, AxleLoads, Bridge, Calibration, CalibrationMethod, CoachParams, Inventory,
    LibraryUse, ReportMeta, Signoff, SignoffEntry, SiteConditions, Sweep, TrackClass,
    TrackFoundationBasis, Train, TrainCoach, Vehicle,
};
use crate::bounds::{self, quote, Bound};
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
    #[serde(default)]
    assessment: Option<Spanned<RawAssessment>>,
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
struct RawAssessment {
    governing_rule_sets: Option<Spanned<Vec<Spanned<String>>>>,
    informative_rule_sets: Option<Spanned<Vec<Spanned<String>>>>,
    speed_margin_factor: Option<Spanned<f64>>,
    speed_resolution_kmh: Option<Spanned<f64>>,
    seed_statistic: Option<Spanned<String>>,
    comfort_level: Option<Spanned<String>>,
    environmental_governs: Option<bool>,
    environmental_receptor_basis: Option<Spanned<String>>,
    solution_check: Option<bool>,
    solution_check_tolerance: Option<Spanned<f64>>,
}

/// `seeds = 10` (seeds 1…10) or `seeds = [3, 7, 11]`.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum RawSeeds {
    Count(i64),
    List(Vec<i64>),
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
    trains: Option<Spanned<Vec<Spanned<String>>>>,
    model: Option<Spanned<String>>,
    irregularity_class: Option<Spanned<i64>>,
    seeds: Option<Spanned<RawSeeds>>,
    /// Replaced by `[assessment] governing_rule_sets` (schema 3): refused with a pointer.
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
    time_step: Option<Spanned<String>>,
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
    damping_ratio: Option<Spanned<f64>>,
    en1991_2_bridge_type: Option<Spanned<String>>,
    en1991_2_additional_damping: Option<Spanned<bool>>,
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
    governing_rule_sets: Option<Spanned<Vec<Spanned<String>>>>,
    informative_rule_sets: Option<Spanned<Vec<Spanned<String>>>>,
    measured_frequency_hz: Option<Spanned<f64>>,
    measured_damping_ratio: Option<Spanned<f64>>,
    calibrate: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawVehicle {
    pub(super) id: Spanned<String>,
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
    axles_per_bogie: Option<Spanned<i64>>,
    wheel_radius_m: Option<Spanned<f64>>,
    contact_stiffness_n_per_m: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawTrain {
    pub(super) id: Spanned<String>,
    name: Option<String>,
    coaches: Option<Spanned<Vec<Spanned<RawTrainCoach>>>>,
    axles: Option<Spanned<Vec<Spanned<RawAxle>>>>,
    hslm_a: Option<Spanned<i64>>,
    characteristic_length_m: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAxle {
    position_m: Spanned<f64>,
    load_n: Spanned<f64>,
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
pub(super) struct Ctx<'a> {
    pub(super) path: &'a Path,
    pub(super) src: &'a str,
}

impl Ctx<'_> {
    pub(super) fn err_at(&self, offset: Option<usize>, key: String, message: String) -> Error {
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

    /// Checks a number against a documented bound of [`crate::bounds`].
    fn bounded(&self, v: &Spanned<f64>, key: &str, owner: &str, bound: &Bound) -> Result<f64> {
        bound.check(*v.get_ref()).map_err(|e| {
            self.err_at(
                Some(v.span().start),
                format!("{owner}.{key}"),
                e.to_string(),
            )
        })
    }

    /// Checks a count (an integer key) against a documented bound.
    fn count(&self, v: &Spanned<i64>, key: &str, owner: &str, bound: &Bound) -> Result<usize> {
        bound.check_count(i128::from(*v.get_ref())).map_err(|e| {
            self.err_at(
                Some(v.span().start),
                format!("{owner}.{key}"),
                e.to_string(),
            )
        })
    }

    /// An id: it names a file (`<bridge id>.csv`) and appears in reports, so it is 1–64
    /// characters of A–Z, a–z, 0–9, '-', '_', '.', begins with a letter or a digit (no `.`,
    /// `..`, hidden file or option-like name), and is not a device name Windows reserves.
    fn id(&self, v: &Spanned<String>, owner: &str) -> Result<String> {
        let s = v.get_ref();
        let ok = !s.is_empty()
            && s.len() <= 64
            && s.starts_with(|c: char| c.is_ascii_alphanumeric())
            && s.chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c));
        let err = |message: String| {
            Err(self.err_at(Some(v.span().start), format!("{owner}.id"), message))
        };
        if !ok {
            return err(format!(
                "expected 1–64 characters of A–Z, a–z, 0–9, '-', '_' or '.', beginning with a \
                 letter or a digit (an id names a file), got {}",
                quote(s)
            ));
        }
        if is_reserved_device_name(s) {
            return err(format!(
                "{} is a device name Windows reserves (CON, PRN, AUX, NUL, COM0–9, LPT0–9, with \
                 any extension): its CSV could not be written there",
                quote(s)
            ));
        }
        Ok(s.clone())
    }

    /// A train id: as [`Ctx::id`], and '+' may join the parts of a formation
    /// (`WAP7+LHB-22`).
    fn train_id(&self, v: &Spanned<String>, owner: &str) -> Result<String> {
        let s = v.get_ref();
        let ok = !s.is_empty()
            && s.len() <= 64
            && s.chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.+".contains(c));
        if ok {
            Ok(s.clone())
        } else {
            Err(self.err_at(
                Some(v.span().start),
                format!("{owner}.id"),
                format!(
                    "expected 1–64 characters of A–Z, a–z, 0–9, '-', '_', '.' or '+', got {}",
                    quote(s)
                ),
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
    let src = read(path)?;
    parse(path, &src)
}

/// Parses and validates inventory text (`path` is used for messages only).
///
/// # Errors
/// As [`load`].
pub fn parse(path: &Path, src: &str) -> Result<Inventory> {
    parse_impl(path, src, false, None).map(|(inv, _)| inv)
}

/// Reads an inventory like [`load`] with a train library merged in: the library's vehicles
/// and trains follow the inventory's own in [`Inventory::vehicles`] and [`Inventory::trains`],
/// the inventory's trains may use the library's vehicles, and `[sweep]` and `simulate --train`
/// may name the library's trains. An id defined both in the inventory and in the library is
/// an error naming both files. `library: None` is [`load`].
///
/// # Errors
/// As [`load`], plus the duplicate ids.
pub fn load_with_library(path: &Path, library: Option<&TrainLibrary>) -> Result<Inventory> {
    let src = read(path)?;
    parse_impl(path, &src, false, library).map(|(inv, _)| inv)
}

/// [`load_keep_going`] with a train library merged in (see [`load_with_library`]).
///
/// # Errors
/// As [`load_keep_going`], plus the duplicate ids.
pub fn load_keep_going_with_library(
    path: &Path,
    library: Option<&TrainLibrary>,
) -> Result<(Inventory, Vec<InputError>)> {
    let src = read(path)?;
    parse_impl(path, &src, true, library)
}

/// [`parse`] with a train library merged in (see [`load_with_library`]).
///
/// # Errors
/// As [`load`], plus the duplicate ids.
pub fn parse_with_library(
    path: &Path,
    src: &str,
    library: Option<&TrainLibrary>,
) -> Result<Inventory> {
    parse_impl(path, src, false, library).map(|(inv, _)| inv)
}

fn read(path: &Path) -> Result<String> {
    read_input(path, "an inventory")
}

/// Reads an input file (`what`: "an inventory", "a train library file") of at most
/// [`bounds::INPUT_FILE_BYTES`], reading no more than one byte past the bound whatever the
/// file claims (a growing file, a device).
///
/// # Errors
/// [`Error::Io`] if it cannot be read or is not UTF-8; [`Error::Usage`] naming the file and
/// the bound if it is larger.
pub(super) fn read_input(path: &Path, what: &str) -> Result<String> {
    use std::io::Read;
    let io = |source| Error::Io {
        action: "read",
        path: path.to_path_buf(),
        source,
    };
    let limit = bounds::INPUT_FILE_BYTES.hi as u64;
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::new();
    file.take(limit + 1).read_to_end(&mut bytes).map_err(io)?;
    if let Err(e) = bounds::INPUT_FILE_BYTES.check_count(i128::from(bytes.len() as u64)) {
        let size = std::fs::metadata(path).map_or(bytes.len() as u64, |m| m.len());
        return Err(Error::Usage(format!(
            "{}: {what} of {size} bytes is too large: input file size: {}",
            path.display(),
            bounds::OutOfRange {
                expected: e.expected,
                got: format!("more than {limit}"),
            }
        )));
    }
    String::from_utf8(bytes).map_err(|e| {
        io(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            e.utf8_error(),
        ))
    })
}

/// Reads an inventory like [`load`], but a `[[bridge]]` whose values are invalid is set aside
/// instead of stopping the load: the valid bridges are returned with the errors of the invalid
/// ones (`assess --keep-going`). Syntax errors, unknown keys and invalid vehicles, trains,
/// tracks or settings still stop it, as does an inventory with no valid bridge.
///
/// # Errors
/// As [`load`], except for bridge values.
pub fn load_keep_going(path: &Path) -> Result<(Inventory, Vec<InputError>)> {
    let src = read(path)?;
    parse_impl(path, &src, true, None)
}

fn parse_impl(
    path: &Path,
    src: &str,
    keep_going: bool,
    library: Option<&TrainLibrary>,
) -> Result<(Inventory, Vec<InputError>)> {
    let cx = Ctx { path, src };
    let raw: RawInventory = toml::from_str(src).map_err(|e| {
        let key = e
            .span()
            .and_then(|at| key_path(src, &at))
            .map(|k| shorten(&k, 120))
            .unwrap_or_default();
        cx.err_at(
            e.span().map(|s| s.start),
            key,
            format!(
                "invalid inventory TOML: {}",
                shorten(e.message().trim(), 300)
            ),
        )
    })?;

    let analysis = validate_analysis(&cx, raw.analysis.as_ref())?;

    let mut bridges = Vec::with_capacity(raw.bridges.len());
    let mut invalid = Vec::new();
    let sweep_model = raw
        .sweep
        .as_ref()
        .and_then(|s| s.get_ref().model.as_ref())
        .map_or("coach", |m| m.get_ref().as_str());
    for (i, b) in raw.bridges.iter().enumerate() {
        let checked = validate_bridge(&cx, i, b, sweep_model)
            .and_then(|bridge| {
                check_elements(&cx, &bridge, b, &analysis, !raw.tracks.is_empty()).map(|()| bridge)
            })
            .and_then(|bridge| {
                check_unique(
                    &cx,
                    bridges.iter().map(|x: &Bridge| &x.id),
                    &bridge.id,
                    &b.get_ref().id,
                    ("bridge", i),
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
            ("vehicle", i),
        )?;
        if let Some(lib) = library {
            lib.check_not_defined(&cx, ("vehicle", i), &vehicle.id, &v.get_ref().id)?;
        }
        vehicles.push(vehicle);
    }
    // The library's vehicles follow the inventory's own, so that its trains may use them.
    let first_vehicle = vehicles.len();
    if let Some(lib) = library {
        vehicles.extend(lib.vehicles.iter().map(|(v, _)| v.clone()));
    }
    let mut trains = Vec::with_capacity(raw.trains.len());
    for (i, t) in raw.trains.iter().enumerate() {
        let train = validate_train(&cx, i, t, &vehicles)?;
        check_unique(
            &cx,
            trains.iter().map(|x: &Train| &x.id),
            &train.id,
            &t.get_ref().id,
            ("train", i),
        )?;
        if let Some(lib) = library {
            lib.check_not_defined(&cx, ("train", i), &train.id, &t.get_ref().id)?;
        }
        trains.push(train);
    }
    let first_train = trains.len();
    let library_use = library.map(|lib| {
        trains.extend(lib.trains.iter().map(|(t, _)| {
            let mut t = t.clone();
            for c in &mut t.coaches {
                c.vehicle += first_vehicle;
            }
            t
        }));
        LibraryUse {
            dir: lib.dir.clone(),
            files: lib.files.clone(),
            first_vehicle,
            first_train,
            train_files: lib.trains.iter().map(|(_, f)| f.clone()).collect(),
            vehicle_files: lib.vehicles.iter().map(|(_, f)| f.clone()).collect(),
        }
    });
    let mut tracks = Vec::with_capacity(raw.tracks.len());
    for (i, t) in raw.tracks.iter().enumerate() {
        let track = validate_track(&cx, i, t)?;
        check_unique(
            &cx,
            tracks.iter().map(|x: &TrackClass| &x.id),
            &track.id,
            &t.get_ref().id,
            ("track", i),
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
    let sweep = validate_sweep(&cx, raw.sweep.as_ref(), &tracks, &trains, first_train)?;
    let meta = raw.inventory.unwrap_or(RawMeta {
        name: None,
        description: None,
    });
    let signoff = validate_signoff(&cx, raw.signoff)?;
    let report = validate_report(&cx, raw.report)?;
    let assessment = validate_assessment(&cx, raw.assessment.as_ref())?;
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
            assessment,
            library: library_use,
        },
        invalid,
    ))
}

/// Most irregularity seeds an inventory may ask for (each multiplies the runs): the upper
/// end of [`bounds::SEEDS`], the one bound of `[sweep] seeds` as a count or a list.
#[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
pub const MAX_SEEDS: usize = bounds::SEEDS.hi as usize;

/// A list of rule-set ids (checked against the loaded tables by `assess`); every id
/// non-empty, none twice.
fn rule_set_list(
    cx: &Ctx<'_>,
    v: Option<&Spanned<Vec<Spanned<String>>>>,
    owner: &str,
    key: &str,
) -> Result<Option<Vec<String>>> {
    let Some(v) = v else { return Ok(None) };
    let ids: Vec<(String, usize)> = strings(v);
    bounds::check_rule_set_list(ids.iter().map(|(id, _)| id.as_str()))
        .map_err(|(k, m)| {
            let at = k.map_or(v.span().start, |k| ids[k].1);
            cx.err_at(Some(at), format!("{owner}.{key}"), m)
        })
        .map(Some)
}

fn validate_assessment(
    cx: &Ctx<'_>,
    raw: Option<&Spanned<RawAssessment>>,
) -> Result<super::Assessment> {
    let mut a = super::Assessment::default();
    let Some(raw) = raw else { return Ok(a) };
    let r = raw.get_ref();
    let o = "assessment";
    if let Some(v) = rule_set_list(cx, r.governing_rule_sets.as_ref(), o, "governing_rule_sets")? {
        if v.is_empty() {
            return Err(cx.err_at(
                r.governing_rule_sets.as_ref().map(|x| x.span().start),
                "assessment.governing_rule_sets".into(),
                "expected at least one governing rule set".into(),
            ));
        }
        a.governing_rule_sets = v;
    }
    if let Some(v) = rule_set_list(
        cx,
        r.informative_rule_sets.as_ref(),
        o,
        "informative_rule_sets",
    )? {
        a.informative_rule_sets = v;
    }
    if let Some(both) = a
        .informative_rule_sets
        .iter()
        .find(|s| a.governing_rule_sets.contains(s))
    {
        return Err(cx.err_at(
            r.informative_rule_sets.as_ref().map(|x| x.span().start),
            "assessment.informative_rule_sets".into(),
            format!("rule set {both:?} is both governing and informative"),
        ));
    }
    if let Some(v) = &r.speed_margin_factor {
        a.speed_margin_factor =
            cx.bounded(v, "speed_margin_factor", o, &bounds::SPEED_MARGIN_FACTOR)?;
    }
    if let Some(v) = &r.speed_resolution_kmh {
        a.speed_resolution_kmh =
            cx.bounded(v, "speed_resolution_kmh", o, &bounds::SPEED_RESOLUTION_KMH)?;
    }
    if let Some(v) = &r.seed_statistic {
        if v.get_ref().chars().count() > 64 {
            return Err(cx.err_at(
                Some(v.span().start),
                "assessment.seed_statistic".into(),
                format!(
                    "expected a seed statistic (\"en1990-annex-d\", \"max\", \"mean\", \
                     \"mean+Ksd\" or \"pNN\"), got {}",
                    quote(v.get_ref())
                ),
            ));
        }
        a.seed_statistic = crate::compliance::SeedStatistic::parse(v.get_ref())
            .map_err(|m| cx.err_at(Some(v.span().start), "assessment.seed_statistic".into(), m))?;
    }
    let levels = crate::codes::registry::SELECTORS
        .iter()
        .find(|s| s.name == "comfort_level")
        .map_or(&[][..], |s| s.values);
    a.comfort_level = choice_opt(cx, &r.comfort_level, "comfort_level", o, levels)?;
    if let Some(g) = r.environmental_governs {
        a.environmental_governs = g;
    }
    if let Some(c) = r.solution_check {
        a.solution_check = c;
    }
    if let Some(v) = &r.solution_check_tolerance {
        a.solution_check_tolerance = cx.bounded(
            v,
            "solution_check_tolerance",
            o,
            &bounds::SOLUTION_CHECK_TOLERANCE,
        )?;
    }
    if let Some(b) = &r.environmental_receptor_basis {
        if b.get_ref().trim().is_empty() {
            return Err(cx.err_at(
                Some(b.span().start),
                "assessment.environmental_receptor_basis".into(),
                "expected a description of what the environmental criteria are applied to".into(),
            ));
        }
        a.environmental_receptor_basis = Some(b.get_ref().clone());
    }
    if a.environmental_governs && a.environmental_receptor_basis.is_none() {
        return Err(cx.err_at(
            Some(raw.span().start),
            "assessment.environmental_receptor_basis".into(),
            "environmental_governs = true needs environmental_receptor_basis: say what the \
             receptor criteria are applied to (the deck's own vibration is not a building's)"
                .into(),
        ));
    }
    Ok(a)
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
                format!("expected a date YYYY-MM-DD, got {}", quote(d.get_ref())),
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
    own_trains: usize,
) -> Result<Sweep> {
    let mut s = validate_sweep_table(cx, raw, tracks, trains)?;
    sweep_trains(cx, raw.map(Spanned::get_ref), &mut s, trains, own_trains)?;
    Ok(s)
}

/// `[sweep] trains = [...]` (or `train = "A"`, or the first of the inventory's own trains) into
/// [`Sweep::trains`], and the check that the sweep's model can run every one of them (a train
/// given as axle loads runs only with the moving-force model).
fn sweep_trains(
    cx: &Ctx<'_>,
    raw: Option<&RawSweep>,
    s: &mut Sweep,
    trains: &[Train],
    own_trains: usize,
) -> Result<()> {
    let listed = raw.and_then(|r| r.trains.as_ref());
    if let Some(v) = listed {
        if let Some(t) = raw.and_then(|r| r.train.as_ref()) {
            return Err(cx.err_at(
                Some(t.span().start),
                "sweep.train".into(),
                "give either train = \"A\" (one train) or trains = [\"A\", \"B\"], not both".into(),
            ));
        }
        if let Err(e) = bounds::TRAINS_PER_SWEEP.check_count(v.get_ref().len() as i128) {
            return Err(cx.err_at(
                Some(v.span().start),
                "sweep.trains".into(),
                format!("the number of trains: {e}"),
            ));
        }
        let mut list: Vec<String> = Vec::new();
        for (id, at) in strings(v) {
            if !trains.iter().any(|x| x.id == id) {
                return Err(cx.err_at(
                    Some(at),
                    "sweep.trains".into(),
                    format!(
                        "no [[train]] with id {} in the inventory or the train library (known: {})",
                        quote(&id),
                        bounds::quote_list(trains.iter().map(|t| t.id.as_str()))
                    ),
                ));
            }
            if list.contains(&id) {
                return Err(cx.err_at(
                    Some(at),
                    "sweep.trains".into(),
                    format!("train {} is listed twice", quote(&id)),
                ));
            }
            list.push(id);
        }
        if list.is_empty() {
            return Err(cx.err_at(
                Some(v.span().start),
                "sweep.trains".into(),
                "expected at least one train id".into(),
            ));
        }
        s.train = Some(list[0].clone());
        s.trains = list;
    } else if let Some(t) = &s.train {
        s.trains = vec![t.clone()];
    } else if own_trains > 0 {
        s.trains = vec![trains[0].id.clone()];
    }
    if s.model != "moving-force" {
        for id in &s.trains {
            let Some(t) = trains.iter().find(|t| &t.id == id) else {
                continue;
            };
            if let Some(a) = &t.axle_loads {
                let at = raw.and_then(|r| r.model.as_ref()).map(|m| m.span().start);
                return Err(cx.err_at(
                    at,
                    "sweep.model".into(),
                    format!(
                        "train {id:?} is given as axle loads ({}) and runs only with the moving-force model, \
                         got model = {:?}: set [sweep] model = \"moving-force\" (and irregularity_class = 0)",
                        a.source, s.model
                    ),
                ));
            }
        }
    }
    Ok(())
}

fn validate_sweep_table(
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
        s.speed_min_m_per_s = cx.bounded(v, "speed_min_m_per_s", o, &bounds::SPEED_M_PER_S)?;
    }
    if let Some(v) = &r.speed_max_m_per_s {
        s.speed_max_m_per_s = cx.bounded(v, "speed_max_m_per_s", o, &bounds::SPEED_M_PER_S)?;
    }
    if let Some(v) = &r.speed_step_m_per_s {
        s.speed_step_m_per_s =
            cx.bounded(v, "speed_step_m_per_s", o, &bounds::SPEED_STEP_M_PER_S)?;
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
    let grid = (
        s.speed_min_m_per_s,
        s.speed_max_m_per_s,
        s.speed_step_m_per_s,
    );
    let count = bounds::grid_count(grid);
    if let Err(e) = bounds::GRID_SPEEDS.check_count(count as i128) {
        return Err(cx.err_at(
            r.speed_step_m_per_s
                .as_ref()
                .map_or(Some(raw.span().start), |v| Some(v.span().start)),
            "sweep.speed_step_m_per_s".into(),
            format!(
                "the grid {}:{}:{} m/s has {count} speeds: {}",
                grid.0, grid.1, grid.2, e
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
                    format!("no [[track]] with id {} (or \"none\")", quote(&id)),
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
                format!(
                    "no [[train]] with id {} in the inventory or the train library",
                    quote(t.get_ref())
                ),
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
                        "expected \"coach\", \"sprung-mass\" or \"moving-force\", got {}",
                        quote(other)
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
        let at = Some(v.span().start);
        let bad = |m: String| cx.err_at(at, "sweep.seeds".into(), m);
        s.seeds = match v.get_ref() {
            RawSeeds::Count(n) => match bounds::SEEDS.check_count(i128::from(*n)) {
                Ok(n) => (1..=n as u64).collect(),
                Err(e) => return Err(bad(format!("a number of seeds (or a list of seeds): {e}"))),
            },
            RawSeeds::List(list) => {
                if let Err(e) = bounds::SEEDS.check_count(list.len() as i128) {
                    return Err(bad(format!("the number of seeds listed: {e}")));
                }
                let mut seeds = Vec::new();
                for &n in list {
                    if n < 0 {
                        return Err(bad(format!("expected non-negative integer seeds, got {n}")));
                    }
                    if seeds.contains(&(n as u64)) {
                        return Err(bad(format!("seed {n} is listed twice")));
                    }
                    seeds.push(n as u64);
                }
                seeds
            }
        };
    }
    if let Some(v) = &r.rule_sets {
        return Err(cx.err_at(
            Some(v.span().start),
            "sweep.rule_sets".into(),
            "rule sets are chosen in [assessment]: governing_rule_sets = [...] (they set the \
             verdict) and informative_rule_sets = [...] (shown for comparison); see \
             docs/assessment.md"
                .into(),
        ));
    }
    if let Some(v) = &r.proposed_speed_kmh {
        s.proposed_speed_kmh = Some(cx.bounded(v, "proposed_speed_kmh", o, &bounds::SPEED_KMH)?);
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
            format!("expected one of {allowed:?}, got {}", quote(s.get_ref())),
        )),
    }
}

pub(super) fn check_unique<'a>(
    cx: &Ctx<'_>,
    mut existing: impl Iterator<Item = &'a String>,
    id: &str,
    at: &Spanned<String>,
    (what, index): (&str, usize),
) -> Result<()> {
    match existing.find(|e| e.eq_ignore_ascii_case(id)) {
        Some(e) if e == id => Err(cx.err_at(
            Some(at.span().start),
            format!("{what}[{index}].id"),
            format!("duplicate {what} id {}: ids must be unique", quote(id)),
        )),
        Some(e) => Err(cx.err_at(
            Some(at.span().start),
            format!("{what}[{index}].id"),
            format!(
                "duplicate {what} id {} ({} differs only in case): ids must be unique ignoring \
                 case, as their files would be one on a case-insensitive file system",
                quote(id),
                quote(e)
            ),
        )),
        None => Ok(()),
    }
}

fn validate_analysis(cx: &Ctx<'_>, raw: Option<&Spanned<RawAnalysis>>) -> Result<Analysis> {
    let mut a = Analysis::default();
    let Some(raw) = raw else { return Ok(a) };
    let raw = raw.get_ref();
    let o = "analysis";
    if let Some(v) = &raw.dt_s {
        a.dt_s = cx.bounded(v, "dt_s", o, &bounds::DT_S)?;
    }
    if let Some(v) = &raw.newmark_beta {
        a.newmark_beta = cx.num(v, "newmark_beta", o, 0.0, 0.5, "")?;
    }
    if let Some(v) = &raw.newmark_gamma {
        a.newmark_gamma = cx.num(v, "newmark_gamma", o, 0.5, 1.0, "")?;
    }
    if let Some(v) = &raw.time_step {
        a.fixed_time_step = match v.get_ref().as_str() {
            "auto" => false,
            "fixed" => true,
            other => {
                return Err(cx.err_at(
                    Some(v.span().start),
                    "analysis.time_step".into(),
                    format!(
                        "expected \"auto\" (dt_s is an upper bound; each run takes the step \
                         of the time-step rule) or \"fixed\" (every run uses dt_s), got {other:?}"
                    ),
                ))
            }
        };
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

/// Accepted range of a bridge's Young's modulus, Pa (timber to steel with margin), as given
/// and after calibration.
const YOUNGS_MODULUS_PA: (f64, f64) = (1e8, 5e11);

/// Accepted range of a bridge's mass per length, kg/m, as given and after calibration.
const MASS_PER_LENGTH_KG_PER_M: (f64, f64) = (10.0, 1e6);

fn validate_bridge(
    cx: &Ctx<'_>,
    i: usize,
    raw: &Spanned<RawBridge>,
    sweep_model: &str,
) -> Result<Bridge> {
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
    let speed = |v: &Option<Spanned<f64>>, key: &str| -> Result<Option<f64>> {
        v.as_ref()
            .map(|x| cx.bounded(x, key, &o, &bounds::SPEED_KMH))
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
        comfort_level: choice_opt(
            cx,
            &r.comfort_level,
            "comfort_level",
            &o,
            sel("comfort_level"),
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
    let measured_frequency_hz = opt(
        &r.measured_frequency_hz,
        "measured_frequency_hz",
        0.1,
        200.0,
        "Hz",
    )?;
    let measured_damping_ratio = opt(
        &r.measured_damping_ratio,
        "measured_damping_ratio",
        0.0,
        0.2,
        "(fraction of critical)",
    )?;
    let method = match choice_opt(
        cx,
        &r.calibrate,
        "calibrate",
        &o,
        &["mass", "stiffness", "none"],
    )?
    .as_deref()
    {
        Some("mass") => CalibrationMethod::Mass,
        Some("stiffness") => CalibrationMethod::Stiffness,
        _ => CalibrationMethod::None,
    };
    if measured_frequency_hz.is_none() {
        for (key, given) in [
            ("calibrate", r.calibrate.as_ref().map(|s| s.span().start)),
            (
                "measured_damping_ratio",
                r.measured_damping_ratio.as_ref().map(|s| s.span().start),
            ),
        ] {
            if let Some(at) = given {
                return Err(cx.err_at(
                    Some(at),
                    format!("{o}.{key}"),
                    "needs measured_frequency_hz (Hz) of the same bridge: there is nothing to \
                     calibrate to"
                        .into(),
                ));
            }
        }
    }
    let (damping_ratio, damping_fit, en_type, delta_zeta) =
        damping(cx, r, &o, span_m, raw.span().start, sweep_model)?;
    let mut bridge = Bridge {
        damping_fit,
        en1991_2_bridge_type: en_type,
        en1991_2_additional_damping_ratio: delta_zeta,
        name: r.name.clone(),
        line: r.line.clone(),
        chainage_km: opt(&r.chainage_km, "chainage_km", -1e5, 1e5, "km")?,
        current_speed_kmh: speed(&r.current_speed_kmh, "current_speed_kmh")?,
        proposed_speed_kmh: speed(&r.proposed_speed_kmh, "proposed_speed_kmh")?,
        girder_spacing_m: opt(&r.girder_spacing_m, "girder_spacing_m", 0.3, 20.0, "m")?,
        governing_rule_sets: rule_set_list(
            cx,
            r.governing_rule_sets.as_ref(),
            &o,
            "governing_rule_sets",
        )?,
        informative_rule_sets: rule_set_list(
            cx,
            r.informative_rule_sets.as_ref(),
            &o,
            "informative_rule_sets",
        )?,
        site,
        span_m,
        youngs_modulus_pa: cx.num(
            &r.youngs_modulus_pa,
            "youngs_modulus_pa",
            &o,
            YOUNGS_MODULUS_PA.0,
            YOUNGS_MODULUS_PA.1,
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
            MASS_PER_LENGTH_KG_PER_M.0,
            MASS_PER_LENGTH_KG_PER_M.1,
            "kg/m",
        )?,
        damping_ratio,
        element_length_m,
        id,
        calibration: None,
    };
    if let Some(f) = measured_frequency_hz {
        Calibration::apply(&mut bridge, f, measured_damping_ratio, method);
        let (e, m) = (bridge.youngs_modulus_pa, bridge.mass_per_length_kg_per_m);
        let within = |x: f64, (lo, hi): (f64, f64)| (lo..=hi).contains(&x);
        if !within(e, YOUNGS_MODULUS_PA) || !within(m, MASS_PER_LENGTH_KG_PER_M) {
            let (e_lo, e_hi) = YOUNGS_MODULUS_PA;
            let (m_lo, m_hi) = MASS_PER_LENGTH_KG_PER_M;
            return Err(cx.err_at(
                r.measured_frequency_hz.as_ref().map(|s| s.span().start),
                format!("{o}.measured_frequency_hz"),
                format!(
                    "calibrating f1 from {:.4} Hz to {f} Hz takes E to {e:.4e} Pa and m to \
                     {m:.4e} kg/m, outside their ranges ({e_lo:e}–{e_hi:e} Pa, \
                     {m_lo}–{m_hi:e} kg/m): check the measurement and the section",
                    bridge
                        .calibration
                        .as_ref()
                        .map_or(0.0, |c| c.given_frequency_hz)
                ),
            ));
        }
    }
    Ok(bridge)
}

/// A bridge's damping: `damping_ratio` as given (Rayleigh at modes 1 and 2), or, with
/// `en1991_2_bridge_type`, the EN 1991-2 Table 6.6 lower bound for its span (Rayleigh at f1
/// and the deck filter's cut-off) plus, with `en1991_2_additional_damping = true`, the
/// Fig. 6.15 Δζ (moving-force sweeps only). Exactly one of the two keys.
#[allow(clippy::type_complexity)]
fn damping(
    cx: &Ctx<'_>,
    r: &RawBridge,
    o: &str,
    span_m: f64,
    table_at: usize,
    sweep_model: &str,
) -> Result<(
    f64,
    crate::model::DampingFit,
    Option<crate::en1991_2::BridgeType>,
    f64,
)> {
    use crate::en1991_2::{additional_damping_ratio, lower_bound_damping_ratio, BridgeType};
    use crate::model::DampingFit;
    let names: Vec<&str> = BridgeType::ALL.iter().map(|t| t.name()).collect();
    match (&r.damping_ratio, &r.en1991_2_bridge_type) {
        (Some(d), None) => {
            if let Some(a) = &r.en1991_2_additional_damping {
                return Err(cx.err_at(
                    Some(a.span().start),
                    format!("{o}.en1991_2_additional_damping"),
                    "applies to the EN 1991-2 Table 6.6 damping: give en1991_2_bridge_type \
                     instead of damping_ratio"
                        .into(),
                ));
            }
            Ok((
                cx.num(d, "damping_ratio", o, 0.0, 0.2, "(fraction of critical)")?,
                DampingFit::Modes12,
                None,
                0.0,
            ))
        }
        (None, Some(t)) => {
            let Some(ty) = BridgeType::from_name(t.get_ref()) else {
                return Err(cx.err_at(
                    Some(t.span().start),
                    format!("{o}.en1991_2_bridge_type"),
                    format!("expected one of {names:?}, got {}", quote(t.get_ref())),
                ));
            };
            let zeta = lower_bound_damping_ratio(ty, span_m).map_err(|e| {
                cx.err_at(
                    Some(t.span().start),
                    format!("{o}.en1991_2_bridge_type"),
                    e.to_string(),
                )
            })?;
            let delta = match &r.en1991_2_additional_damping {
                Some(a) if *a.get_ref() => {
                    if sweep_model != "moving-force" {
                        return Err(cx.err_at(
                            Some(a.span().start),
                            format!("{o}.en1991_2_additional_damping"),
                            format!(
                                "Δζ (EN 1991-2 Fig. 6.15) stands in for the vehicle–bridge \
                                 interaction a moving-force analysis leaves out; [sweep] model \
                                 = {sweep_model:?} models the interaction: remove the key or \
                                 use model = \"moving-force\""
                            ),
                        ));
                    }
                    additional_damping_ratio(span_m).map_err(|e| {
                        cx.err_at(
                            Some(a.span().start),
                            format!("{o}.en1991_2_additional_damping"),
                            e.to_string(),
                        )
                    })?
                }
                _ => 0.0,
            };
            Ok((zeta + delta, DampingFit::F1AndCutoff, Some(ty), delta))
        }
        (Some(d), Some(_)) => Err(cx.err_at(
            Some(d.span().start),
            format!("{o}.damping_ratio"),
            "give damping_ratio or en1991_2_bridge_type (which sets the EN 1991-2 Table 6.6 \
             lower bound), not both"
                .into(),
        )),
        (None, None) => Err(cx.err_at(
            Some(table_at),
            format!("{o}.damping_ratio"),
            format!(
                "missing: give damping_ratio (fraction of critical) or en1991_2_bridge_type \
                 (one of {names:?}, for the EN 1991-2 Table 6.6 lower bound)"
            ),
        )),
    }
}

/// The element count of the beam the axles run on (the span, plus both approaches when the
/// inventory has track classes) against [`bounds::ELEMENTS`].
fn check_elements(
    cx: &Ctx<'_>,
    bridge: &Bridge,
    raw: &Spanned<RawBridge>,
    analysis: &Analysis,
    with_track: bool,
) -> Result<()> {
    let nodes = crate::fe::running_nodes(bridge, with_track, analysis.approach_length_m);
    match bounds::ELEMENTS.check_count(nodes as i128 - 1) {
        Ok(_) => Ok(()),
        Err(e) => {
            let r = raw.get_ref();
            let at = r
                .element_length_m
                .as_ref()
                .unwrap_or(&r.span_m)
                .span()
                .start;
            let over = if with_track {
                format!(
                    "the span and the two approaches of [analysis] approach_length_m = {} m",
                    analysis.approach_length_m
                )
            } else {
                "the span".to_string()
            };
            Err(cx.err_at(
                Some(at),
                format!("bridge {}.element_length_m", quote(&bridge.id)),
                format!(
                    "element_length_m = {} m puts {} elements on {over}: {e}",
                    bridge.element_length_m,
                    nodes - 1
                ),
            ))
        }
    }
}

pub(super) fn validate_vehicle(
    cx: &Ctx<'_>,
    i: usize,
    raw: &Spanned<RawVehicle>,
) -> Result<Vehicle> {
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
        axles_per_bogie: match &r.axles_per_bogie {
            None => 2,
            Some(n) => match *n.get_ref() {
                k @ 2..=3 => k as usize,
                k => {
                    return Err(cx.err_at(
                        Some(n.span().start),
                        format!("{o}.axles_per_bogie"),
                        format!("expected 2 (two-axle bogies) or 3 (three-axle bogies, e.g. Co-Co), got {k}"),
                    ))
                }
            },
        },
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

pub(super) fn validate_train(
    cx: &Ctx<'_>,
    i: usize,
    raw: &Spanned<RawTrain>,
    vehicles: &[Vehicle],
) -> Result<Train> {
    let r = raw.get_ref();
    let id = cx.train_id(&r.id, &format!("train[{i}]"))?;
    let o = format!("train {id:?}");
    let forms = [r.coaches.is_some(), r.axles.is_some(), r.hslm_a.is_some()];
    if forms.iter().filter(|&&f| f).count() != 1 {
        return Err(cx.err_at(
            Some(raw.span().start),
            o,
            "give exactly one of coaches = [{ vehicle, count }] (a train of vehicles), \
             axles = [{ position_m, load_n }] (axle loads only) or hslm_a = 1…10 (an EN 1991-2 \
             universal train)"
                .into(),
        ));
    }
    if let (Some(c), None) = (&r.characteristic_length_m, &r.axles) {
        return Err(cx.err_at(
            Some(c.span().start),
            format!("{o}.characteristic_length_m"),
            "characteristic_length_m applies to a train given as axles = [...] only (a train of \
             vehicles uses its first vehicle's length_m, an HSLM-A train its coach length D)"
                .into(),
        ));
    }
    if let Some(n) = &r.hslm_a {
        let h = u8::try_from(*n.get_ref())
            .ok()
            .and_then(|k| crate::en1991_2::hslm_a(k).ok())
            .ok_or_else(|| {
                cx.err_at(
                    Some(n.span().start),
                    format!("{o}.hslm_a"),
                    format!(
                        "expected a universal train number 1 … 10 (HSLM-A1 … A10, EN 1991-2 Table 6.3), got {}",
                        n.get_ref()
                    ),
                )
            })?;
        return Ok(Train {
            id,
            name: r.name.clone(),
            coaches: Vec::new(),
            axle_loads: Some(AxleLoads {
                axles: h.axles(),
                characteristic_length_m: h.coach_length_m,
                source: format!("EN 1991-2 {}", h.id()),
            }),
        });
    }
    if let Some(list) = &r.axles {
        return validate_axle_list(cx, &o, r, list).map(|axle_loads| Train {
            id,
            name: r.name.clone(),
            coaches: Vec::new(),
            axle_loads: Some(axle_loads),
        });
    }
    let Some(raw_coaches) = &r.coaches else {
        unreachable!("exactly one form is given (checked above)")
    };
    let mut coaches = Vec::new();
    for c in raw_coaches.get_ref() {
        let c = c.get_ref();
        let name = c.vehicle.get_ref();
        let Some(vi) = vehicles.iter().position(|v| &v.id == name) else {
            let known: Vec<&str> = vehicles.iter().map(|v| v.id.as_str()).collect();
            return Err(cx.err_at(
                Some(c.vehicle.span().start),
                format!("{o}.coaches.vehicle"),
                format!(
                    "no [[vehicle]] with id {} (known: {})",
                    quote(name),
                    bounds::quote_list(known)
                ),
            ));
        };
        let count = match &c.count {
            Some(n) => cx.count(n, "coaches.count", &o, &bounds::COACHES_PER_TRAIN)?,
            None => 1,
        };
        coaches.push(TrainCoach { vehicle: vi, count });
        // The bound is on the whole train: many entries of many coaches are one long train.
        let total: usize = coaches.iter().map(|c| c.count).sum();
        if let Err(e) = bounds::COACHES_PER_TRAIN.check_count(total as i128) {
            let at = c
                .count
                .as_ref()
                .map_or(c.vehicle.span().start, |n| n.span().start);
            return Err(cx.err_at(
                Some(at),
                format!("{o}.coaches"),
                format!("the coaches of the whole train, up to this entry: {e}"),
            ));
        }
    }
    if coaches.is_empty() {
        return Err(cx.err_at(
            Some(raw_coaches.span().start),
            format!("{o}.coaches"),
            "expected at least one coach".into(),
        ));
    }
    Ok(Train {
        id,
        name: r.name.clone(),
        coaches,
        axle_loads: None,
    })
}

/// `axles = [{ position_m, load_n }]`: positions from the front axle (the first at 0,
/// strictly increasing, at most 2 km), loads in (0, 1 MN]; `characteristic_length_m` in
/// [1, 500] m, by default the first-to-last axle distance (a one-axle train has none and must
/// give it).
fn validate_axle_list(
    cx: &Ctx<'_>,
    o: &str,
    r: &RawTrain,
    list: &Spanned<Vec<Spanned<RawAxle>>>,
) -> Result<AxleLoads> {
    if let Err(e) = bounds::AXLES_PER_TRAIN.check_count(list.get_ref().len() as i128) {
        return Err(cx.err_at(
            Some(list.span().start),
            format!("{o}.axles"),
            format!("the number of axles {{ position_m, load_n }}: {e}"),
        ));
    }
    let mut axles: Vec<Axle> = Vec::with_capacity(list.get_ref().len());
    for (k, a) in list.get_ref().iter().enumerate() {
        let a = a.get_ref();
        let key = format!("axles[{k}]");
        let x = cx.num(
            &a.position_m,
            &format!("{key}.position_m"),
            o,
            0.0,
            2000.0,
            "m",
        )?;
        let load = cx.num(&a.load_n, &format!("{key}.load_n"), o, 0.0, 1e6, "N")?;
        let bad_x = match axles.last() {
            None => x != 0.0,
            Some(prev) => x <= prev.offset_m,
        };
        if bad_x {
            let expected = if k == 0 {
                "the first axle at 0 m (positions are measured from the front axle)".to_string()
            } else {
                format!(
                    "a position behind the previous axle's {} m (axles front first, strictly increasing)",
                    axles[k - 1].offset_m
                )
            };
            return Err(cx.err_at(
                Some(a.position_m.span().start),
                format!("{o}.{key}.position_m"),
                format!("expected {expected}, got {x}"),
            ));
        }
        if load <= 0.0 {
            return Err(cx.err_at(
                Some(a.load_n.span().start),
                format!("{o}.{key}.load_n"),
                format!("expected a load > 0 N (positive downward), got {load}"),
            ));
        }
        axles.push(Axle {
            offset_m: x,
            load_n: load,
        });
    }
    let last = axles.last().map_or(0.0, |a| a.offset_m);
    let lc =
        match &r.characteristic_length_m {
            Some(v) => cx.num(v, "characteristic_length_m", o, 1.0, 500.0, "m")?,
            None if axles.len() > 1 => last,
            None => return Err(cx.err_at(
                Some(list.span().start),
                format!("{o}.characteristic_length_m"),
                "a one-axle train has no load period: give characteristic_length_m (m), the Lc of \
                 the resonance speeds f1·Lc/n and the dominant frequencies n·v/Lc"
                    .into(),
            )),
        };
    Ok(AxleLoads {
        axles,
        characteristic_length_m: lc,
        source: "axles".into(),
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

/// The key path (`bridge[2].span_m`) of the value or key at byte range `at` of `src`, from a
/// best-effort parse of the document (it holds every key up to a syntax error, and the first
/// of two duplicate keys, whose table then contains the second).
pub(super) fn key_path(src: &str, at: &std::ops::Range<usize>) -> Option<String> {
    let (root, _) = toml::de::DeTable::parse_recoverable(src);
    crate::codes::table::key_path(root.get_ref(), at)
        .filter(|k| !k.is_empty())
        .or_else(|| key_path_in_text(src, at.start))
}

/// The key path at byte `offset` read from the text, for the errors the parsed tree cannot
/// place (a syntax error or the second of two duplicate keys): the key that starts the line,
/// under the last table header before it (`[[bridge]]` headers counted from 0).
fn key_path_in_text(src: &str, offset: usize) -> Option<String> {
    let offset = offset.min(src.len());
    let before = src.get(..offset)?;
    let line_start = before.rfind('\n').map_or(0, |p| p + 1);
    let line = src[line_start..].lines().next().unwrap_or("");
    let bare = |k: &str| {
        !k.is_empty()
            && k.chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    };
    let key = line
        .trim_start()
        .split(|c: char| c == '=' || c.is_whitespace())
        .next()
        .filter(|k| bare(k));
    let mut header: Option<String> = None;
    let mut arrays: std::collections::BTreeMap<String, usize> = std::collections::BTreeMap::new();
    for l in src[..line_start].lines() {
        let t = l.trim();
        if let Some(name) = t.strip_prefix("[[").and_then(|t| t.split("]]").next()) {
            let name = name.trim().to_string();
            let i = arrays.entry(name.clone()).or_insert(0);
            header = Some(format!("{name}[{i}]"));
            *i += 1;
        } else if let Some(name) = t.strip_prefix('[').and_then(|t| t.split(']').next()) {
            header = Some(name.trim().to_string());
        }
    }
    match (header, key) {
        (Some(h), Some(k)) => Some(format!("{h}.{k}")),
        (Some(h), None) => Some(h),
        (None, k) => k.map(str::to_string),
    }
}

/// A parser message or key path cut to `keep` characters (the parser may quote a whole long
/// key or value).
pub(super) fn shorten(text: &str, keep: usize) -> String {
    let n = text.chars().count();
    if n <= keep {
        text.to_string()
    } else {
        let head: String = text.chars().take(keep).collect();
        format!("{head}… ({n} characters)")
    }
}

/// Device names Windows reserves in any directory, with or without an extension.
fn is_reserved_device_name(id: &str) -> bool {
    let stem = id.split('.').next().unwrap_or(id).to_ascii_uppercase();
    matches!(stem.as_str(), "CON" | "PRN" | "AUX" | "NUL")
        || (stem.len() == 4
            && (stem.starts_with("COM") || stem.starts_with("LPT"))
            && stem.as_bytes()[3].is_ascii_digit())
}
