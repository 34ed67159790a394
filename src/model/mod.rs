//! Input model: bridges, vehicles, trains and track classes, validated and in SI units.
//!
//! Nothing here knows about matrices or time steps; [`crate::fe`] and [`crate::solver`] turn
//! these descriptions into finite elements. Sign convention everywhere: vertical displacement
//! and force are positive **downward**; `x` runs in the direction of travel with `x = 0` at the
//! left (entry) support of the span.

pub mod inventory;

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
    /// Train id (default: the first train).
    pub train: Option<String>,
    /// Vehicle model name (default "coach").
    pub model: String,
    /// FRA irregularity class, `None` for a smooth rail (default 6, as the seed paper).
    pub irregularity_class: Option<u8>,
    /// Irregularity seeds (default `[1]`); several give a band.
    pub seeds: Vec<u64>,
    /// Rule sets (code ids or table file stems) to apply; `None`: all loaded.
    pub rule_sets: Option<Vec<String>>,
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
            comfort_level: "good".into(),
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
            model: "coach".into(),
            irregularity_class: Some(6),
            seeds: vec![1],
            rule_sets: None,
            proposed_speed_kmh: None,
            resonance_refinement: true,
        }
    }
}

/// Site conditions of a bridge that select which limits apply (the rule tables' selectors).
/// Defaults: ballasted track, standard maintenance, "good" comfort. The environmental limits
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
    /// EN 1990 A2 comfort level: `very_good`, `good`, `acceptable`.
    pub comfort_level: String,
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

    /// The train with this id.
    #[must_use]
    pub fn train(&self, id: &str) -> Option<&Train> {
        self.trains.iter().find(|t| t.id == id)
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
}

impl Default for Analysis {
    fn default() -> Self {
        Self {
            dt_s: 1e-3,
            newmark_beta: 0.25,
            newmark_gamma: 0.5,
            approach_length_m: 30.0,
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
    /// Damping ratio of modes 1 and 2 (Rayleigh damping), fraction of critical.
    pub damping_ratio: f64,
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
}

impl Bridge {
    /// Flexural rigidity EI, N·m².
    #[must_use]
    pub fn flexural_rigidity_n_m2(&self) -> f64 {
        self.youngs_modulus_pa * self.second_moment_m4
    }
}

/// A vehicle type (`[[vehicle]]`): a four-axle coach with two two-axle bogies.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Vehicle {
    /// Unique id.
    pub id: String,
    /// Human-readable name.
    pub name: Option<String>,
    /// Mechanical parameters.
    pub coach: CoachParams,
}

/// Parameters of the 10-DOF four-axle coach of the seed paper (Fig. 1, Table 1).
///
/// Stiffness and damping are per suspension element as in the seed paper's matrices (Eq. 4, 6):
/// primary per wheelset, secondary per bogie.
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
    /// 2·Lb: distance between the two axles of a bogie, m.
    pub axle_base_m: f64,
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
    /// Total mass of the coach, kg.
    #[must_use]
    pub fn total_mass_kg(&self) -> f64 {
        self.carbody_mass_kg + 2.0 * self.bogie_mass_kg + 4.0 * self.wheelset_mass_kg
    }

    /// Axle positions measured backwards from the front end of the coach, m, front axle first,
    /// and their static loads, N (lever rule for the carbody when L1 ≠ L2). The carbody centre
    /// of gravity is at mid-length.
    #[must_use]
    pub fn axles(&self) -> [(f64, f64); 4] {
        let half = 0.5 * self.length_m;
        let hb = 0.5 * self.axle_base_m;
        let (l1, l2) = (self.rear_bogie_distance_m, self.front_bogie_distance_m);
        let front_centre = half - l2;
        let rear_centre = half + l1;
        // Carbody share carried by each bogie (moment balance about the carbody CG).
        let front_share = self.carbody_mass_kg * l1 / (l1 + l2);
        let rear_share = self.carbody_mass_kg * l2 / (l1 + l2);
        let g = GRAVITY_M_PER_S2;
        let front_axle = (0.5 * (front_share + self.bogie_mass_kg) + self.wheelset_mass_kg) * g;
        let rear_axle = (0.5 * (rear_share + self.bogie_mass_kg) + self.wheelset_mass_kg) * g;
        [
            (front_centre - hb, front_axle),
            (front_centre + hb, front_axle),
            (rear_centre - hb, rear_axle),
            (rear_centre + hb, rear_axle),
        ]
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

/// A train (`[[train]]`): an ordered list of coaches coupled end to end.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Train {
    /// Unique id.
    pub id: String,
    /// Human-readable name.
    pub name: Option<String>,
    /// Coaches, front first.
    pub coaches: Vec<TrainCoach>,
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
    /// Expands the coach list into coaches and axles.
    #[must_use]
    pub fn layout(&self, vehicles: &[Vehicle]) -> TrainLayout {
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
    /// first coach (the seed paper's trains are uniform).
    #[must_use]
    pub fn characteristic_length_m(&self, vehicles: &[Vehicle]) -> f64 {
        vehicles[self.coaches[0].vehicle].coach.length_m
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
