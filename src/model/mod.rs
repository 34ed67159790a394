//! Input model: bridges, vehicles, trains and track classes, validated and in SI units.
//!
//! Nothing here knows about matrices or time steps; [`crate::fe`] and [`crate::solver`] turn
//! these descriptions into finite elements. Sign convention everywhere: vertical displacement
//! and force are positive **downward**; `x` runs in the direction of travel with `x = 0` at the
//! left (entry) support of the span.

pub mod inventory;
pub mod library;

use std::path::PathBuf;

use serde::Serialize;

/// Standard gravity, m/s² (ISO 80000-3), used for axle loads.
pub const GRAVITY_M_PER_S2: f64 = 9.806_65;

/// A validated inventory file.
#[derive(Debug, Clone)]
pub struct Inventory {
    /// The file it came from.
    pub path: PathBuf,
    /// Optional `[inventory] name`.
    pub name: Option<String>,
    /// Optional `[inventory] description`.
    pub description: Option<String>,
    /// `[analysis]` settings (defaults where absent).
    pub analysis: Analysis,
    /// `[[bridge]]` tables, in file order.
    pub bridges: Vec<Bridge>,
    /// `[[vehicle]]` tables, in file order.
    pub vehicles: Vec<Vehicle>,
    /// `[[train]]` tables, in file order.
    pub trains: Vec<Train>,
    /// `[[track]]` tables, in file order.
    pub tracks: Vec<TrackClass>,
    /// `[sweep]` settings of `assess` (defaults where absent).
    pub sweep: Sweep,
    /// `[signoff]`: who prepares, checks and approves the report (blank where absent).
    pub signoff: Signoff,
    /// `[report]`: the document identification printed on the report's cover (blank where
    /// absent).
    pub report: ReportMeta,
    /// `[assessment]`: which rule sets govern, the speed margin, the statistics over seeds.
    pub assessment: Assessment,
    /// The train library merged into [`Self::vehicles`] and [`Self::trains`] (after the
    /// inventory's own), `None` when the inventory was loaded without one.
    pub library: Option<LibraryUse>,
}

/// The document identification of a report (`[report]` in the inventory): what a
/// consultant's cover sheet carries. Every field is optional; an absent one is left blank on
/// the cover (the title then defaults to the inventory name).
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ReportMeta {
    /// Report title.
    pub title: Option<String>,
    /// Document number (the client's or the consultant's reference).
    pub document_number: Option<String>,
    /// Revision (e.g. "A", "P01", "2").
    pub revision: Option<String>,
    /// Status (e.g. "draft", "for checking", "issued").
    pub status: Option<String>,
    /// Client.
    pub client: Option<String>,
    /// Project.
    pub project: Option<String>,
}

/// How the verdict is decided (`[assessment]`; see `docs/assessment.md`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Assessment {
    /// Rule sets (code ids or table file stems) that govern every bridge that does not name
    /// its own. Empty: the inventory states none, which `assess` refuses (no silent "all").
    pub governing_rule_sets: Vec<String>,
    /// Rule sets evaluated and shown for comparison only.
    pub informative_rule_sets: Vec<String>,
    /// A line speed V is permissible only if every speed up to this factor × V passes
    /// (default 1.2, after EN 1991-2 §6.4.6.2(1)).
    pub speed_margin_factor: f64,
    /// The limit speed is bisected between the last passing and the first failing speed until
    /// it is known to this, km/h (default 1).
    pub speed_resolution_kmh: f64,
    /// How each quantity is reduced over the irregularity seeds (default: EN 1990 Annex D).
    pub seed_statistic: crate::compliance::SeedStatistic,
    /// Passenger comfort level asked for every bridge that does not state its own; `None`: no
    /// comfort level is asked, so comfort rules are reported and never fail a bridge.
    pub comfort_level: Option<String>,
    /// Environmental (receptor) criteria govern the verdict.
    pub environmental_governs: bool,
    /// What the environmental criteria are applied to (required when they govern): e.g. "deck
    /// level as a conservative stand-in for the nearest building, no transmission loss".
    pub environmental_receptor_basis: Option<String>,
    /// Re-run the governing and the proposed-speed case with dt/2 and h/2 (default true).
    pub solution_check: bool,
    /// Largest relative change of a checked number the solution check accepts (default 0.02);
    /// above it the finer value is used and the verdict is flagged.
    pub solution_check_tolerance: f64,
}

impl Default for Assessment {
    fn default() -> Self {
        Self {
            governing_rule_sets: Vec::new(),
            informative_rule_sets: Vec::new(),
            speed_margin_factor: 1.2,
            speed_resolution_kmh: 1.0,
            seed_statistic: crate::compliance::SeedStatistic::default(),
            comfort_level: None,
            environmental_governs: false,
            environmental_receptor_basis: None,
            solution_check: true,
            solution_check_tolerance: 0.02,
        }
    }
}

/// Which vehicles and trains of an [`Inventory`] came from the train library.
#[derive(Debug, Clone, PartialEq)]
pub struct LibraryUse {
    /// The library directory.
    pub dir: std::path::PathBuf,
    /// Its files, in load order (sorted by name).
    pub files: Vec<std::path::PathBuf>,
    /// Index of the first library vehicle in [`Inventory::vehicles`] (the inventory's own come
    /// first).
    pub first_vehicle: usize,
    /// Index of the first library train in [`Inventory::trains`].
    pub first_train: usize,
    /// The file of each library train, in [`Inventory::trains`] order from `first_train`.
    pub train_files: Vec<std::path::PathBuf>,
    /// The file of each library vehicle, in [`Inventory::vehicles`] order from
    /// `first_vehicle`.
    pub vehicle_files: Vec<std::path::PathBuf>,
}

/// One line of a report's sign-off block.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct SignoffEntry {
    /// Name (and role or registration) of the signatory; `None`: left blank for hand signing.
    pub name: Option<String>,
    /// Date, `YYYY-MM-DD`; `None`: left blank.
    pub date: Option<String>,
}

/// The sign-off block of a report (`[signoff]` in the inventory, or `assess --prepared-by` …).
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Signoff {
    /// Prepared by.
    pub prepared: SignoffEntry,
    /// Checked by.
    pub checked: SignoffEntry,
    /// Approved by.
    pub approved: SignoffEntry,
}

/// Number of irregularity seeds when the inventory names none (see
/// [`crate::compliance::statistic`]).
pub const DEFAULT_SEEDS: u64 = 10;

/// The speed sweep of an assessment (`[sweep]`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sweep {
    /// Lowest speed, m/s (default 2, as the seed study).
    pub speed_min_m_per_s: f64,
    /// Highest speed, m/s (default 110).
    pub speed_max_m_per_s: f64,
    /// Grid step, m/s (default 2).
    pub speed_step_m_per_s: f64,
    /// Track class ids (or "none"); default all listed, or "none" if the file lists none.
    pub tracks: Vec<String>,
    /// Train id (default: the first train). With `trains = [...]` the first of them (the
    /// train `assess` runs until it runs every train of [`Self::trains`]).
    pub train: Option<String>,
    /// Every train of the sweep (`[sweep] trains = ["A", "B"]`, or the one of `train = "A"`,
    /// or the inventory's first own train; empty when the inventory defines none and names
    /// none).
    pub trains: Vec<String>,
    /// Vehicle model name (default "coach").
    pub model: String,
    /// FRA irregularity class, `None` for a smooth rail (default 6, as the seed paper).
    pub irregularity_class: Option<u8>,
    /// Irregularity seeds (default 1…10: see [`crate::compliance::statistic`] for why ten);
    /// each quantity is reduced over them to its characteristic value.
    pub seeds: Vec<u64>,
    /// Proposed line speed for bridges that do not state their own, km/h.
    pub proposed_speed_kmh: Option<f64>,
    /// Add speeds around every predicted resonance speed (default true).
    pub resonance_refinement: bool,
}

impl Default for SiteConditions {
    fn default() -> Self {
        Self {
            track_type: "ballasted".into(),
            track_maintenance: "standard".into(),
            comfort_level: None,
            gb10070_zone: None,
            gb10070_period: None,
            fta_land_use: None,
            fta_event_frequency: None,
            fta_curve: None,
        }
    }
}

impl Default for Sweep {
    fn default() -> Self {
        Self {
            speed_min_m_per_s: 2.0,
            speed_max_m_per_s: 110.0,
            speed_step_m_per_s: 2.0,
            tracks: Vec::new(),
            train: None,
            trains: Vec::new(),
            model: "coach".into(),
            irregularity_class: Some(6),
            seeds: (1..=DEFAULT_SEEDS).collect(),
            proposed_speed_kmh: None,
            resonance_refinement: true,
        }
    }
}

/// Site conditions of a bridge that select which limits apply (the rule tables' selectors).
/// Defaults: ballasted track, standard maintenance, no comfort level asked. The environmental limits
/// (GB 10070, FTA, ISO 2631-1) are receptor criteria — for buildings and people near the line —
/// and apply only where the inventory declares the land use near the bridge (`gb10070_zone`,
/// `fta_land_use`, `fta_curve`); the deck's levels are reported either way. With a zone the
/// period defaults to night, with a land use the event frequency to frequent.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SiteConditions {
    /// `ballasted` or `direct_fastened`.
    pub track_type: String,
    /// `careful` or `standard` (EN 1991-2 Φ2/Φ3, Iranian good/other).
    pub track_maintenance: String,
    /// EN 1990 A2 comfort level asked for this bridge: `very_good`, `good`, `acceptable`
    /// (`None`: the `[assessment]` one, else none is asked and comfort rules do not govern).
    pub comfort_level: Option<String>,
    /// GB 10070-88 zone.
    pub gb10070_zone: Option<String>,
    /// `day` or `night`.
    pub gb10070_period: Option<String>,
    /// FTA land-use category.
    pub fta_land_use: Option<String>,
    /// FTA event frequency.
    pub fta_event_frequency: Option<String>,
    /// FTA detailed-analysis criterion curve.
    pub fta_curve: Option<String>,
}

impl Inventory {
    /// The bridge with this id.
    #[must_use]
    pub fn bridge(&self, id: &str) -> Option<&Bridge> {
        self.bridges.iter().find(|b| b.id == id)
    }

    /// The train with this id (the inventory's own or the library's).
    #[must_use]
    pub fn train(&self, id: &str) -> Option<&Train> {
        self.trains.iter().find(|t| t.id == id)
    }

    /// The trains the inventory defines itself (those of the library follow them in
    /// [`Self::trains`]).
    #[must_use]
    pub fn own_trains(&self) -> &[Train] {
        let n = self
            .library
            .as_ref()
            .map_or(self.trains.len(), |l| l.first_train);
        &self.trains[..n]
    }

    /// The file a train is defined in: the inventory, or a library file.
    #[must_use]
    pub fn train_file(&self, id: &str) -> Option<&std::path::Path> {
        let i = self.trains.iter().position(|t| t.id == id)?;
        match &self.library {
            Some(l) if i >= l.first_train => {
                l.train_files.get(i - l.first_train).map(|p| p.as_path())
            }
            _ => Some(self.path.as_path()),
        }
    }

    /// The train library files an assessment of this inventory reads: those defining a train
    /// of the sweep ([`Sweep::trains`]) or a vehicle of one of its coaches; sorted, without
    /// repeats; empty when the sweep uses nothing of the library. A results manifest hashes
    /// them as it hashes the inventory, so that `verify` sees a changed library train.
    #[must_use]
    pub fn library_files_used(&self) -> Vec<std::path::PathBuf> {
        let Some(l) = &self.library else {
            return Vec::new();
        };
        let mut files: Vec<std::path::PathBuf> = Vec::new();
        for id in &self.sweep.trains {
            let Some(i) = self.trains.iter().position(|t| &t.id == id) else {
                continue;
            };
            if i >= l.first_train {
                files.extend(l.train_files.get(i - l.first_train).cloned());
            }
            for c in &self.trains[i].coaches {
                if c.vehicle >= l.first_vehicle {
                    files.extend(l.vehicle_files.get(c.vehicle - l.first_vehicle).cloned());
                }
            }
        }
        files.sort();
        files.dedup();
        files
    }

    /// The track class with this id.
    #[must_use]
    pub fn track(&self, id: &str) -> Option<&TrackClass> {
        self.tracks.iter().find(|t| t.id == id)
    }
}

/// Numerical settings of a time-domain analysis (`[analysis]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Analysis {
    /// Time step, s. Default 1 ms: the seed paper's sensitivity study found 0.001 s stable and
    /// converged for 0.5 m elements.
    pub dt_s: f64,
    /// Newmark β. Default 1/4 (average acceleration: unconditionally stable, no numerical
    /// damping).
    pub newmark_beta: f64,
    /// Newmark γ. Default 1/2.
    pub newmark_gamma: f64,
    /// Length of modelled track on each side of the span, m (coupled model only).
    pub approach_length_m: f64,
    /// `[analysis] time_step = "fixed"`: every run uses `dt_s` as it is. Default (`"auto"`):
    /// `dt_s` is an upper bound and each run takes the step of
    /// [`crate::solver::time_step_for`].
    pub fixed_time_step: bool,
}

impl Default for Analysis {
    fn default() -> Self {
        Self {
            dt_s: 1e-3,
            newmark_beta: 0.25,
            newmark_gamma: 0.5,
            approach_length_m: 30.0,
            fixed_time_step: false,
        }
    }
}

/// A simply supported span (`[[bridge]]`). `Default` gives an empty id and zero properties,
/// only useful as the base of a struct literal (`..Bridge::default()`) in code and tests.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct Bridge {
    /// Unique id.
    pub id: String,
    /// Human-readable name.
    pub name: Option<String>,
    /// Span between bearings, m.
    pub span_m: f64,
    /// Young's modulus of the equivalent beam, Pa.
    pub youngs_modulus_pa: f64,
    /// Second moment of area of the equivalent beam, m⁴.
    pub second_moment_m4: f64,
    /// Mass per unit length, kg/m.
    pub mass_per_length_kg_per_m: f64,
    /// Damping ratio (Rayleigh damping, at the two frequencies of `damping_fit`), fraction of
    /// critical: `damping_ratio` as given, or the EN 1991-2 Table 6.6 lower bound of
    /// `en1991_2_bridge_type` (+ Δζ where asked).
    pub damping_ratio: f64,
    /// Where the Rayleigh damping is fitted.
    pub damping_fit: DampingFit,
    /// The EN 1991-2 Table 6.6 bridge type that set `damping_ratio`, if it did.
    pub en1991_2_bridge_type: Option<crate::en1991_2::BridgeType>,
    /// The EN 1991-2 Fig. 6.15 additional damping Δζ included in `damping_ratio` (0 unless
    /// asked), fraction of critical.
    pub en1991_2_additional_damping_ratio: f64,
    /// Target finite-element length, m (the count is the nearest integer).
    pub element_length_m: f64,
    /// Line the bridge is on.
    pub line: Option<String>,
    /// Chainage, km.
    pub chainage_km: Option<f64>,
    /// Current line speed, km/h.
    pub current_speed_kmh: Option<f64>,
    /// Proposed line speed, km/h (else `[sweep] proposed_speed_kmh`).
    pub proposed_speed_kmh: Option<f64>,
    /// Centre-to-centre girder spacing, m (AREMA rocking effect).
    pub girder_spacing_m: Option<f64>,
    /// Site conditions selecting the applicable limits.
    pub site: SiteConditions,
    /// Rule sets governing this bridge (`None`: `[assessment] governing_rule_sets`).
    pub governing_rule_sets: Option<Vec<String>>,
    /// Rule sets shown for comparison on this bridge (`None`: `[assessment]`'s).
    pub informative_rule_sets: Option<Vec<String>>,
    /// A measured first frequency and what was done with it (`measured_frequency_hz`,
    /// `measured_damping_ratio`, `calibrate`); `None` without a measurement. The other fields
    /// hold the model as calibrated.
    pub calibration: Option<Calibration>,
}

impl Bridge {
    /// Flexural rigidity EI, N·m².
    #[must_use]
    pub fn flexural_rigidity_n_m2(&self) -> f64 {
        self.youngs_modulus_pa * self.second_moment_m4
    }

    /// First bending frequency of the bare simply supported span, Hz: the closed form
    /// `f1 = π/(2L²)·√(EI/m)` of a uniform Euler–Bernoulli beam (the model's finite elements
    /// agree with it to about 1e-8 at 0.5 m elements; `tests/it/fe_frequencies.rs`).
    #[must_use]
    pub fn first_frequency_hz(&self) -> f64 {
        std::f64::consts::PI / (2.0 * self.span_m * self.span_m)
            * (self.flexural_rigidity_n_m2() / self.mass_per_length_kg_per_m).sqrt()
    }
}

/// The two frequencies at which the Rayleigh damping `C = α·M + β·K` takes the bridge's
/// damping ratio (between them the ratio is lower, outside higher).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DampingFit {
    /// Modes 1 and 2 of the bare span (seed Eq. 9).
    #[default]
    Modes12,
    /// f1 and the highest frequency the assessment considers, the EN 1990 A2 deck filter's
    /// cut-off max(30 Hz, 1.5·f1, f3): EN 1991-2 §6.4.6.3.1 asks for the Table 6.6 ζ in every
    /// mode up to that frequency, and Rayleigh at these two gives ζ at both and less between
    /// (so never more than the code's lower bound inside the range considered).
    F1AndCutoff,
}

/// How a bridge's model is matched to its measured first frequency (`calibrate`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CalibrationMethod {
    /// The model is kept as given; the report compares it with the measurement.
    None,
    /// The mass per length is scaled by `(f1_model/f1_measured)²`: for a deck whose mass is
    /// the uncertain input (ballast depth, surfacing, services).
    Mass,
    /// Young's modulus is scaled by `(f1_measured/f1_model)²` (so EI with it): for a deck
    /// whose stiffness is the uncertain input (cracking, composite action, an equivalent
    /// section).
    Stiffness,
}

/// A measured first frequency and the calibration of the model to it. A uniform simply
/// supported span has `f1 ∝ √(EI/m)`, so one factor on the mass or on E matches f1 exactly,
/// and every other frequency follows it by the same ratio (`f_n ∝ n²` is unchanged). The
/// frequency matched is the bare span's; the modelled track adds the rail (a few per cent of
/// the deck's mass) on its foundation, which a measurement under the real track includes
/// (`docs/model.md` §3).
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Calibration {
    /// Measured first frequency, Hz.
    pub measured_frequency_hz: f64,
    /// Measured damping ratio of mode 1, fraction of critical (used as the bridge's damping
    /// ratio when the model is calibrated).
    pub measured_damping_ratio: Option<f64>,
    /// What was scaled.
    pub method: CalibrationMethod,
    /// f1 of the model as given, Hz ([`Bridge::first_frequency_hz`] before calibration).
    pub given_frequency_hz: f64,
    /// Young's modulus as given, Pa.
    pub given_youngs_modulus_pa: f64,
    /// Mass per length as given, kg/m.
    pub given_mass_per_length_kg_per_m: f64,
    /// Damping ratio as given, fraction of critical.
    pub given_damping_ratio: f64,
    /// The factor applied to the mass (`mass`) or to E (`stiffness`); 1 for `none`.
    pub factor: f64,
}

impl Calibration {
    /// Calibrates `bridge` to `measured_frequency_hz` by `method` (and to the measured
    /// damping ratio when one is given and the model is calibrated), recording what it was.
    pub fn apply(
        bridge: &mut Bridge,
        measured_frequency_hz: f64,
        measured_damping_ratio: Option<f64>,
        method: CalibrationMethod,
    ) {
        let given = bridge.first_frequency_hz();
        let ratio2 = (measured_frequency_hz / given).powi(2);
        let factor = match method {
            CalibrationMethod::None => 1.0,
            CalibrationMethod::Mass => 1.0 / ratio2,
            CalibrationMethod::Stiffness => ratio2,
        };
        let record = Calibration {
            measured_frequency_hz,
            measured_damping_ratio,
            method,
            given_frequency_hz: given,
            given_youngs_modulus_pa: bridge.youngs_modulus_pa,
            given_mass_per_length_kg_per_m: bridge.mass_per_length_kg_per_m,
            given_damping_ratio: bridge.damping_ratio,
            factor,
        };
        match method {
            CalibrationMethod::None => {}
            CalibrationMethod::Mass => bridge.mass_per_length_kg_per_m *= factor,
            CalibrationMethod::Stiffness => bridge.youngs_modulus_pa *= factor,
        }
        if method != CalibrationMethod::None {
            if let Some(z) = measured_damping_ratio {
                bridge.damping_ratio = z;
            }
        }
        bridge.calibration = Some(record);
    }
}

/// A vehicle type (`[[vehicle]]`): a rigid carbody on two bogies of two or three wheelsets each
/// (a four-axle coach, or a six-axle Co-Co locomotive).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Vehicle {
    /// Unique id.
    pub id: String,
    /// Human-readable name.
    pub name: Option<String>,
    /// Mechanical parameters.
    pub coach: CoachParams,
}

/// Parameters of a vehicle: the 10-DOF four-axle coach of the seed paper (Fig. 1, Table 1), or
/// its generalisation to two three-axle bogies (12 DOFs: carbody and bogies in bounce and
/// pitch, six wheelsets).
///
/// Stiffness and damping are per suspension element as in the seed paper's matrices (Eq. 4, 6):
/// primary per wheelset, secondary per bogie. In a three-axle bogie the centre wheelset sits
/// under the bogie pivot and the outer ones at ±`axle_base_m`/2 from it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CoachParams {
    /// Length over couplers, m: the spacing of consecutive coaches (the characteristic length Lc).
    pub length_m: f64,
    /// Carbody mass, kg.
    pub carbody_mass_kg: f64,
    /// Carbody pitch moment of inertia, kg·m².
    pub carbody_pitch_inertia_kg_m2: f64,
    /// Mass of one bogie frame, kg.
    pub bogie_mass_kg: f64,
    /// Bogie pitch moment of inertia, kg·m².
    pub bogie_pitch_inertia_kg_m2: f64,
    /// Mass of one wheelset, kg.
    pub wheelset_mass_kg: f64,
    /// Primary suspension stiffness per wheelset, N/m.
    pub primary_stiffness_n_per_m: f64,
    /// Primary suspension damping per wheelset, N·s/m.
    pub primary_damping_n_s_per_m: f64,
    /// Secondary suspension stiffness per bogie, N/m.
    pub secondary_stiffness_n_per_m: f64,
    /// Secondary suspension damping per bogie, N·s/m.
    pub secondary_damping_n_s_per_m: f64,
    /// L1: horizontal distance from the carbody centre of gravity to the rear bogie centre, m.
    pub rear_bogie_distance_m: f64,
    /// L2: horizontal distance from the carbody centre of gravity to the front bogie centre, m.
    pub front_bogie_distance_m: f64,
    /// 2·Lb: distance between the outer axles of a bogie (the bogie wheelbase), m: the two
    /// axles of a two-axle bogie, the first and third of a three-axle bogie.
    pub axle_base_m: f64,
    /// Wheelsets per bogie: 2 (the seed coach) or 3 (a Co-Co locomotive).
    pub axles_per_bogie: usize,
    /// Wheel radius, m (for the default contact stiffness).
    pub wheel_radius_m: f64,
    /// Linearised wheel–rail contact stiffness per wheelset (both wheels), N/m.
    pub contact_stiffness_n_per_m: f64,
}

/// Linearised Hertzian contact stiffness of one wheelset (two wheels), N/m, at the static
/// wheel load `wheel_load_n` (half the axle load): `k_H = 3/(2G)·P^(1/3)` per wheel with the
/// contact constant `G = 4.57e-8·R^(−0.149)` m/N^(2/3) of a conical tread (Zhai, *Vehicle–Track
/// Coupled Dynamics*, 2020, §2.4). For the LHB axle (80.6 kN per wheel, R = 0.4575 m) this is
/// 2.5e9 N/m per wheelset.
#[must_use]
pub fn hertz_wheelset_stiffness_n_per_m(wheel_load_n: f64, wheel_radius_m: f64) -> f64 {
    let g = 4.57e-8 * wheel_radius_m.powf(-0.149);
    2.0 * 1.5 / g * wheel_load_n.cbrt()
}

impl CoachParams {
    /// Total mass of the vehicle, kg.
    #[must_use]
    pub fn total_mass_kg(&self) -> f64 {
        self.carbody_mass_kg
            + 2.0 * self.bogie_mass_kg
            + (2 * self.axles_per_bogie) as f64 * self.wheelset_mass_kg
    }

    /// Number of axles (wheelsets) of the vehicle.
    #[must_use]
    pub fn axle_count(&self) -> usize {
        2 * self.axles_per_bogie
    }

    /// Positions of a bogie's wheelsets relative to the bogie centre, m, positive **ahead**,
    /// front wheelset first: `[+Lb, −Lb]` for two axles, `[+Lb, 0, −Lb]` for three
    /// (Lb = `axle_base_m`/2; the centre axle under the pivot).
    #[must_use]
    pub fn bogie_axle_offsets_m(&self) -> Vec<f64> {
        let lb = 0.5 * self.axle_base_m;
        if self.axles_per_bogie == 3 {
            vec![lb, 0.0, -lb]
        } else {
            vec![lb, -lb]
        }
    }

    /// Axle positions measured backwards from the front end of the vehicle, m, front axle
    /// first (front bogie, then rear bogie), and their static loads, N. The carbody centre of
    /// gravity is at mid-length.
    ///
    /// **Lever rule.** The carbody weight splits between the bogies by moment balance about its
    /// centre of gravity (front share m_c·L1/(L1+L2), rear share m_c·L2/(L1+L2)). Each bogie's
    /// load (its carbody share plus its own weight) is shared **equally** by its n wheelsets:
    /// for n = 2 by the lever rule about the pivot midway between the axles; for n = 3 because
    /// the frame is rigid, loaded at the pivot over the centre axle, and rests on equal primary
    /// springs placed symmetrically about it, so it settles without pitching and every spring
    /// is compressed alike (the statically indeterminate three-support frame has the equal
    /// shares as its solution). Each wheelset adds its own weight.
    #[must_use]
    pub fn axles(&self) -> Vec<(f64, f64)> {
        let half = 0.5 * self.length_m;
        let (l1, l2) = (self.rear_bogie_distance_m, self.front_bogie_distance_m);
        let front_centre = half - l2;
        let rear_centre = half + l1;
        // Carbody share carried by each bogie (moment balance about the carbody CG).
        let front_share = self.carbody_mass_kg * l1 / (l1 + l2);
        let rear_share = self.carbody_mass_kg * l2 / (l1 + l2);
        let g = GRAVITY_M_PER_S2;
        // 1/n of the bogie's load: for n = 2 this is 0.5·(…) bit for bit (division by a power
        // of two is exact).
        let n = self.axles_per_bogie as f64;
        let front_axle = ((front_share + self.bogie_mass_kg) / n + self.wheelset_mass_kg) * g;
        let rear_axle = ((rear_share + self.bogie_mass_kg) / n + self.wheelset_mass_kg) * g;
        let offsets = self.bogie_axle_offsets_m();
        let mut out = Vec::with_capacity(2 * offsets.len());
        for (centre, load) in [(front_centre, front_axle), (rear_centre, rear_axle)] {
            for &e in &offsets {
                out.push((centre - e, load));
            }
        }
        out
    }
}

/// One entry of a train's ordered coach list.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrainCoach {
    /// Index into [`Inventory::vehicles`].
    pub vehicle: usize,
    /// Number of identical consecutive coaches.
    pub count: usize,
}

/// A train (`[[train]]`): an ordered list of coaches coupled end to end, or a list of axle
/// loads only (for moving-force analyses: `axles = [{ position_m, load_n }]`, or an EN 1991-2
/// universal train `hslm_a = 1…10`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Train {
    /// Unique id.
    pub id: String,
    /// Human-readable name.
    pub name: Option<String>,
    /// Coaches, front first (empty for a train given as axle loads).
    pub coaches: Vec<TrainCoach>,
    /// The axle loads of a train given as axle loads only (`None` for a train of coaches).
    /// Such a train has no vehicle bodies and runs only with the moving-force model.
    pub axle_loads: Option<AxleLoads>,
}

/// A train given as axle loads only.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AxleLoads {
    /// Every axle, front first: `offset_m` is the position behind the front axle (the first is
    /// 0), `load_n` the static axle load (N, positive downward).
    #[serde(skip)]
    pub axles: Vec<Axle>,
    /// The load period Lc used for the dominant frequencies n·v/Lc and the resonance speeds
    /// f1·Lc/n, m: `characteristic_length_m`, or the coach length D of an HSLM-A train, or
    /// (absent) the first-to-last axle distance.
    pub characteristic_length_m: f64,
    /// Where the list comes from: `"axles"` (listed) or `"EN 1991-2 HSLM-A<n>"` (generated from
    /// Table 6.3 by the layout of Fig. 6.12, [`crate::en1991_2::HslmA::axles`]).
    pub source: String,
}

/// A train expanded to its individual coaches and axles.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainLayout {
    /// For each coach, front first: the vehicle index and the position of its front end
    /// measured backwards from the train front, m.
    pub coaches: Vec<(usize, f64)>,
    /// Every axle, front first: offset behind the train front (m, ≥ 0) and static load (N).
    pub axles: Vec<Axle>,
    /// Total length over couplers, m.
    pub length_m: f64,
}

/// One axle of a train.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axle {
    /// Distance behind the train front, m.
    pub offset_m: f64,
    /// Static axle load, N (positive downward).
    pub load_n: f64,
}

impl Train {
    /// True for a train given as axle loads only (moving-force model only).
    #[must_use]
    pub fn is_axle_loads(&self) -> bool {
        self.axle_loads.is_some()
    }

    /// Expands the coach list into coaches and axles (a train given as axle loads: no coaches,
    /// its axles, and the first-to-last axle distance as its length).
    #[must_use]
    pub fn layout(&self, vehicles: &[Vehicle]) -> TrainLayout {
        if let Some(a) = &self.axle_loads {
            return TrainLayout {
                coaches: Vec::new(),
                axles: a.axles.clone(),
                length_m: a.axles.last().map_or(0.0, |x| x.offset_m),
            };
        }
        let mut coaches = Vec::new();
        let mut axles = Vec::new();
        let mut front = 0.0;
        for c in &self.coaches {
            let p = &vehicles[c.vehicle].coach;
            for _ in 0..c.count {
                coaches.push((c.vehicle, front));
                for (off, load) in p.axles() {
                    axles.push(Axle {
                        offset_m: front + off,
                        load_n: load,
                    });
                }
                front += p.length_m;
            }
        }
        TrainLayout {
            coaches,
            axles,
            length_m: front,
        }
    }

    /// The characteristic length Lc used for dominant frequencies n·v/Lc: the length of the
    /// train's most numerous vehicle (the first of them on a tie: the coach of a uniform train
    /// such as the seed paper's, the coach of a locomotive-hauled rake), or
    /// [`AxleLoads::characteristic_length_m`] for a train given as axle loads.
    #[must_use]
    pub fn characteristic_length_m(&self, vehicles: &[Vehicle]) -> f64 {
        if let Some(a) = &self.axle_loads {
            return a.characteristic_length_m;
        }
        // Vehicle counts in order of first appearance; the largest, the first on a tie.
        let mut counts: Vec<(usize, usize)> = Vec::new();
        for c in &self.coaches {
            match counts.iter_mut().find(|(v, _)| *v == c.vehicle) {
                Some(e) => e.1 += c.count,
                None => counts.push((c.vehicle, c.count)),
            }
        }
        let mut best: Option<(usize, usize)> = None;
        for &(v, n) in &counts {
            if best.is_none_or(|(_, m)| n > m) {
                best = Some((v, n));
            }
        }
        best.map_or(0.0, |(v, _)| vehicles[v].coach.length_m)
    }
}

/// How a track class states its foundation (rail pads + sleepers + ballast in series).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum TrackFoundationBasis {
    /// Stiffness and damping of one rail support (one rail seat), smeared over the spacing.
    PerSupport {
        /// Stiffness of one support, N/m.
        stiffness_n_per_m: f64,
        /// Damping of one support, N·s/m.
        damping_n_s_per_m: f64,
        /// Support (sleeper) spacing, m.
        spacing_m: f64,
    },
    /// Continuous foundation modulus per metre of one rail.
    PerMetre {
        /// Stiffness per metre of rail, N/m per m.
        stiffness_n_per_m2: f64,
        /// Damping per metre of rail, N·s/m per m.
        damping_n_s_per_m2: f64,
    },
}

/// A track class (`[[track]]`): rail beam on a viscoelastic foundation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackClass {
    /// Unique id (`R1` … `R6` for the seed paper's Table 4).
    pub id: String,
    /// Human-readable name.
    pub name: Option<String>,
    /// Rail Young's modulus, Pa.
    pub rail_youngs_modulus_pa: f64,
    /// Second moment of area of ONE rail, m⁴.
    pub rail_second_moment_m4: f64,
    /// Mass per length of ONE rail, kg/m.
    pub rail_mass_per_length_kg_per_m: f64,
    /// How many rails the beam represents (1 or 2).
    pub rails: u32,
    /// Foundation per rail.
    pub basis: TrackFoundationBasis,
}

impl TrackClass {
    /// Bending stiffness of the modelled rail beam (all its rails), N·m².
    #[must_use]
    pub fn beam_flexural_rigidity_n_m2(&self) -> f64 {
        f64::from(self.rails) * self.rail_youngs_modulus_pa * self.rail_second_moment_m4
    }

    /// Mass per length of the modelled rail beam, kg/m.
    #[must_use]
    pub fn beam_mass_per_length_kg_per_m(&self) -> f64 {
        f64::from(self.rails) * self.rail_mass_per_length_kg_per_m
    }

    /// Foundation modulus under the modelled rail beam, (N/m)/m, and its damping, (N·s/m)/m.
    #[must_use]
    pub fn beam_foundation(&self) -> (f64, f64) {
        let (k, c) = match self.basis {
            TrackFoundationBasis::PerSupport {
                stiffness_n_per_m,
                damping_n_s_per_m,
                spacing_m,
            } => (stiffness_n_per_m / spacing_m, damping_n_s_per_m / spacing_m),
            TrackFoundationBasis::PerMetre {
                stiffness_n_per_m2,
                damping_n_s_per_m2,
            } => (stiffness_n_per_m2, damping_n_s_per_m2),
        };
        (f64::from(self.rails) * k, f64::from(self.rails) * c)
    }
}
