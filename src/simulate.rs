//! One time-domain run of a train over a bridge at one speed: the `simulate` job.

use serde::Serialize;

use crate::bounds::{self, quote, quote_list};
use crate::error::{Error, Result};
use crate::fe::Structure;
use crate::metrics::{self, RunMetrics};
use crate::model::{Bridge, Inventory, TrackClass, Train};
use crate::signal::irregularity::{generate_irregularity, Irregularity, IrregularityConfig};
use crate::solver::coupled::{ContactLoss, CoupledResponse, CoupledSystem};
use crate::solver::profile::{RailProfile, Smooth, Windowed};
use crate::solver::vehicle::{Consist, VehicleModel};
use crate::solver::{moving_force, static_ref, Newmark};

/// What to simulate.
#[derive(Clone)]
pub struct Request<'a> {
    /// The inventory holding bridge and train.
    pub inventory: &'a Inventory,
    /// Bridge id.
    pub bridge_id: &'a str,
    /// Train id (the inventory's or the train library's); `None` takes the inventory's first
    /// own train.
    pub train_id: Option<&'a str>,
    /// Constant train speed, m/s.
    pub speed_m_per_s: f64,
    /// Time step override, s (`None`: the inventory's `[analysis] dt_s`).
    pub dt_s: Option<f64>,
    /// Vehicle model.
    pub model: VehicleModel,
    /// Track: `Some("none")` puts the axles on the deck, `Some(id)` a track class, `None` the
    /// inventory's first track class (or `none` if it lists none).
    pub track: Option<&'a str>,
    /// Random irregularity (FRA class and seed); `None` is a smooth rail.
    pub irregularity: Option<IrregularityConfig>,
}

/// The headline numbers of one run (the `simulate --json` output).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Bridge id.
    pub bridge_id: String,
    /// Train id.
    pub train_id: String,
    /// Vehicle model used.
    pub model: &'static str,
    /// Track class id, or `"none"` for axles directly on the deck.
    pub track: String,
    /// Speed, m/s.
    pub speed_m_per_s: f64,
    /// Speed, km/h.
    pub speed_kmh: f64,
    /// First natural frequency of the bare span, Hz.
    pub f1_hz: f64,
    /// Largest dynamic midspan displacement, m (positive downward).
    pub max_midspan_displacement_m: f64,
    /// Largest midspan acceleration magnitude, m/s².
    pub max_midspan_acceleration_m_per_s2: f64,
    /// Largest static midspan displacement of the same train, m (positive downward).
    pub static_midspan_displacement_m: f64,
    /// `(d_dyn − d_sta)/d_sta` (seed Eq. 15).
    pub impact_factor: f64,
    /// Largest carbody vertical acceleration magnitude (centre and above the bogies, every
    /// coach), m/s²; `None` for the moving-force model.
    pub max_carbody_acceleration_m_per_s2: Option<f64>,
    /// Smallest wheel–rail contact force over all wheels and the whole run, N.
    pub min_contact_force_n: f64,
    /// Whether any wheel's contact force went tensile (the wheel would lift).
    pub contact_lost: bool,
    /// The first loss of contact (time and axle), if any.
    pub contact_loss: Option<ContactLoss>,
    /// Time steps taken.
    pub steps: usize,
    /// Time step, s.
    pub dt_s: f64,
    /// Structural degrees of freedom.
    pub structure_dofs: usize,
    /// Vehicle degrees of freedom (bodies and wheelsets).
    pub vehicle_dofs: usize,
    /// Sign convention of displacements and accelerations.
    pub sign_convention: &'static str,
    /// FRA class of the random irregularity (`None`: smooth rail).
    pub irregularity_fra_class: Option<u8>,
    /// Seed of the random irregularity.
    pub irregularity_seed: Option<u64>,
    /// RMS of the generated profile over the run, m.
    pub irregularity_rms_m: Option<f64>,
    /// Sperling Wz of the worst coach over its comfort window.
    pub sperling_wz: Option<f64>,
    /// ISO 2631-1 Wk level of the worst coach's carbody acceleration over its window, dB re
    /// 1e-6 m/s².
    pub iso2631_wk_level_db: Option<f64>,
    /// ISO 2631-1 Wk-weighted RMS carbody acceleration of the worst coach over its window,
    /// m/s².
    pub iso2631_aw_m_per_s2: Option<f64>,
    /// ISO 2631-1 MTVV of the worst coach over its window, m/s².
    pub iso2631_mtvv_m_per_s2: Option<f64>,
    /// ISO 2631-1 VDV of the worst coach over its window, m/s^1.75.
    pub iso2631_vdv_m_per_s1_75: Option<f64>,
    /// The comfort window of the coach that sets Wz, s (`docs/model.md` §10).
    pub comfort_window_s: Option<(f64, f64)>,
    /// Length either side of the bridge included in the comfort windows, m.
    pub comfort_window_extension_m: f64,
    /// GB 10070 VLz of the deck midspan, largest 1-s running level, dB re 1e-6 m/s².
    pub gb10070_vlz_db: f64,
    /// FTA maximum 1-s velocity level of the deck, VdB re 1 µin/s.
    pub fta_max_vdb: f64,
    /// EN 1990 A2 deck acceleration: the largest filtered peak over every deck node, m/s².
    pub deck_acceleration_filtered_m_per_s2: f64,
    /// Where on the deck, m from the entry bearing.
    pub deck_acceleration_filtered_x_m: f64,
    /// The filtered peak at midspan, m/s².
    pub deck_acceleration_filtered_midspan_m_per_s2: f64,
    /// Largest downward displacement over every deck node and the run, m.
    pub max_deck_displacement_m: f64,
    /// Where, m from the entry bearing.
    pub max_deck_displacement_x_m: f64,
    /// Wheel-unloading ratio ΔQ/Q₀ of the worst wheelset on the bridge and its transitions.
    pub wheel_unloading_ratio: f64,
    /// The same on the plain track (a track finding).
    pub track_wheel_unloading_ratio: Option<f64>,
    /// Whether a wheel lost contact on the bridge or its transitions.
    pub contact_lost_on_bridge: bool,
}

/// Resolves the train of a request: the inventory's or the train library's train `id`, or
/// the inventory's first own train.
///
/// # Errors
/// [`Error::Usage`] if the id is unknown or the inventory defines no train of its own (a
/// library train must then be named).
pub fn pick_train<'a>(inv: &'a Inventory, id: Option<&str>) -> Result<&'a Train> {
    let library = match &inv.library {
        Some(l) => format!(" or the train library {}", l.dir.display()),
        None => " (no train library loaded: --trains DIR)".to_string(),
    };
    match id {
        Some(id) => inv.train(id).ok_or_else(|| {
            Error::Usage(format!(
                "{}: no [[train]] with id {} in the inventory{library} (known: {})",
                inv.path.display(),
                quote(id),
                quote_list(inv.trains.iter().map(|t| t.id.as_str()))
            ))
        }),
        None => inv.own_trains().first().ok_or_else(|| {
            Error::Usage(format!(
                "{}: the inventory holds no [[train]] of its own: name one (--train ID){}",
                inv.path.display(),
                if inv.library.is_some() {
                    " from the inventory or the train library"
                } else {
                    ""
                }
            ))
        }),
    }
}

/// Checks that `model` can run `train`: a train given as axle loads has no vehicle bodies and
/// runs only with the moving-force model.
///
/// # Errors
/// [`Error::Usage`] naming the train, its file and key, and the model.
pub fn check_model(inv: &Inventory, train: &Train, model: VehicleModel) -> Result<()> {
    match &train.axle_loads {
        Some(a) if model != VehicleModel::MovingForce => {
            let file = inv.train_file(&train.id).map_or_else(
                || inv.path.display().to_string(),
                |p| p.display().to_string(),
            );
            let key = if a.source == "axles" {
                "axles"
            } else {
                "hslm_a"
            };
            Err(Error::Usage(format!(
                "{file}: train {:?} is given as axle loads only ({key} = …, {}) and runs only \
                 with the moving-force model, not {:?}: use --model moving-force",
                train.id,
                a.source,
                model.name()
            )))
        }
        _ => Ok(()),
    }
}

/// Resolves the bridge of a request.
///
/// # Errors
/// [`Error::Usage`] if the id is unknown.
pub fn pick_bridge<'a>(inv: &'a Inventory, id: &str) -> Result<&'a Bridge> {
    inv.bridge(id).ok_or_else(|| {
        Error::Usage(format!(
            "{}: no [[bridge]] with id {} (known: {})",
            inv.path.display(),
            quote(id),
            quote_list(inv.bridges.iter().map(|b| b.id.as_str()))
        ))
    })
}

/// Resolves the track of a request (see [`Request::track`]).
///
/// # Errors
/// [`Error::Usage`] if the id is unknown.
pub fn pick_track<'a>(inv: &'a Inventory, id: Option<&str>) -> Result<Option<&'a TrackClass>> {
    match id {
        Some("none") => Ok(None),
        Some(id) => inv.track(id).map(Some).ok_or_else(|| {
            Error::Usage(format!(
                "{}: no [[track]] with id {} (known: {}, or \"none\")",
                inv.path.display(),
                quote(id),
                quote_list(inv.tracks.iter().map(|t| t.id.as_str()))
            ))
        }),
        None => Ok(inv.tracks.first()),
    }
}

/// The irregularity as a run applies it (`docs/model.md` §5): the long-wave part
/// (λ ≥ [`crate::solver::IRREGULARITY_SPLIT_WAVELENGTH_M`]) faded in with a raised cosine over
/// [`crate::solver::IRREGULARITY_LEAD_IN_M`] ending at
/// [`crate::solver::irregularity_full_from_m`] (which depends on the speed), the short-wave
/// part over the first [`crate::fe::TRANSITION_LENGTH_M`] of the running beam (a quarter of its
/// length if shorter); both unchanged from there to the end of the run, with no fade-out. The
/// run must start its train at the lead
/// ([`CoupledSystem::with_irregularity_lead_in`], at the same speed).
pub struct Applied<'p> {
    long: Windowed<'p>,
    short: Windowed<'p>,
}

impl RailProfile for Applied<'_> {
    fn at(&self, x_m: f64) -> crate::solver::profile::ProfileSample {
        crate::solver::profile::Sum(&self.long, &self.short).at(x_m)
    }
}

/// The irregularity `irr` applied on `structure` for a run at `speed_m_per_s` ([`Applied`]).
#[must_use]
pub fn windowed<'p>(
    structure: &Structure,
    irr: &'p Irregularity,
    speed_m_per_s: f64,
) -> Applied<'p> {
    let (x0, x1) = structure.running_beam().extent();
    let lead = crate::solver::IRREGULARITY_LEAD_IN_M;
    Applied {
        long: Windowed {
            inner: &irr.long,
            start_m: crate::solver::irregularity_full_from_m(x0, speed_m_per_s) - lead,
            end_m: f64::INFINITY,
            taper_m: lead,
        },
        short: Windowed {
            inner: &irr.short,
            start_m: x0,
            end_m: f64::INFINITY,
            taper_m: crate::fe::TRANSITION_LENGTH_M.min(0.25 * (x1 - x0)),
        },
    }
}

/// An irregularity sample for runs on `structure` up to `max_speed_m_per_s` by a train whose
/// axles spread over `spread_m` ([`profile_extent`], split at
/// [`crate::solver::IRREGULARITY_SPLIT_WAVELENGTH_M`]).
///
/// # Errors
/// Invalid irregularity settings.
pub fn irregularity(
    cfg: &IrregularityConfig,
    structure: &Structure,
    spread_m: f64,
    max_speed_m_per_s: f64,
) -> Result<Irregularity> {
    let (a, b) = profile_extent(structure, spread_m, max_speed_m_per_s);
    Ok(generate_irregularity(
        cfg,
        a,
        b,
        crate::solver::IRREGULARITY_SPLIT_WAVELENGTH_M,
    )?)
}

/// The bounds of one run, before it starts ([`crate::bounds`]): speed and time step in
/// their ranges, the crossing rule, and the resource estimate.
fn check_bounds(
    req: &Request<'_>,
    bridge: &Bridge,
    structure: &Structure,
    layout: &crate::model::TrainLayout,
    track: Option<&TrackClass>,
) -> Result<()> {
    bounds::SPEED_M_PER_S.option("speed", req.speed_m_per_s)?;
    let dt = req.dt_s.unwrap_or(req.inventory.analysis.dt_s);
    bounds::DT_S.option("time step", dt)?;
    let offsets = layout.axles.iter().map(|a| a.offset_m);
    let spread = offsets.clone().fold(0.0, f64::max) - offsets.fold(f64::INFINITY, f64::min);
    let (x0, x1) = structure.running_beam().extent();
    let coupled = req.model != VehicleModel::MovingForce;
    let size = bounds::SweepSize {
        dt_s: dt,
        // `simulate` runs at the inventory's or the given step, without the divisor.
        fixed_dt: true,
        lambda_min_m: None,
        axle_spread_m: if spread.is_finite() { spread } else { 0.0 },
        irregularity_lead_in: coupled && req.irregularity.is_some(),
        units: match req.model {
            VehicleModel::Coach => layout.coaches.len(),
            VehicleModel::SprungMass => layout.axles.len(),
            VehicleModel::MovingForce => 0,
        },
        coupled,
        seeds: usize::from(req.irregularity.is_some()),
        bisection_rounds: 0,
        solution_check: false,
    };
    let st = bounds::StructureSize {
        bridge: bridge.id.clone(),
        track: track.map_or_else(|| "none".to_string(), |t| t.id.clone()),
        span_m: bridge.span_m,
        running_length_m: x1 - x0,
        running_nodes: structure.running_beam().x_m.len(),
        dofs: structure.n_dof,
        deck_dofs: structure.deck.dofs.iter().flatten().flatten().count(),
        deck_nodes: structure
            .deck
            .dofs
            .iter()
            .filter(|d| d[0].is_some())
            .count(),
        f1_hz: structure.f1_hz,
        f_cut_hz: structure.f1_hz,
        speeds_m_per_s: vec![req.speed_m_per_s],
        fine_running_nodes: structure.running_beam().x_m.len(),
    };
    bounds::check_run(&size, &st, "the requested speed")?;
    Ok(())
}

/// The extent over which an irregularity profile is generated for runs up to
/// `max_speed_m_per_s` by a train whose axles spread over `spread_m` on `structure`: from
/// where the last axle starts (before the lead-in of the fastest run, the longest) to where
/// the first is when the last leaves the running beam, with 2 m either side. Beyond it
/// [`crate::signal::profile::Profile`] clamps (constant elevation), which only the free
/// vibration tail meets, after every wheel has left the bridge.
#[must_use]
pub fn profile_extent(structure: &Structure, spread_m: f64, max_speed_m_per_s: f64) -> (f64, f64) {
    let (x0, x1) = structure.running_beam().extent();
    let lead = crate::solver::lead_in_m(true, true, x0, max_speed_m_per_s);
    (x0 - lead - spread_m - 2.0, x1 + spread_m + 2.0)
}

/// Runs the request.
///
/// # Errors
/// Unknown ids, invalid settings, or a diverging integration.
pub fn run(req: &Request<'_>) -> Result<(Summary, CoupledResponse)> {
    let inv = req.inventory;
    let bridge = pick_bridge(inv, req.bridge_id)?;
    let train = pick_train(inv, req.train_id)?;
    check_model(inv, train, req.model)?;
    let track = pick_track(inv, req.track)?;
    let mut newmark = Newmark::from_analysis(&inv.analysis);
    if let Some(dt) = req.dt_s {
        newmark.dt_s = dt;
    }
    let layout = train.layout(&inv.vehicles);
    let structure = match track {
        Some(t) => Structure::with_track(bridge, t, inv.analysis.approach_length_m)?,
        None => Structure::bridge_only(bridge)?,
    };
    check_bounds(req, bridge, &structure, &layout, track)?;
    let profile = match &req.irregularity {
        Some(cfg) => Some(irregularity(
            cfg,
            &structure,
            layout.length_m,
            req.speed_m_per_s,
        )?),
        None => None,
    };
    let consist = match req.model {
        VehicleModel::Coach => Some(Consist::coaches(train, &inv.vehicles)),
        VehicleModel::SprungMass => Some(Consist::sprung_masses(train, &inv.vehicles)),
        VehicleModel::MovingForce => None,
    };
    let resp = match req.model {
        VehicleModel::MovingForce => {
            if profile.is_some() {
                return Err(Error::Usage(
                    "the moving-force model has no wheels to follow an irregularity: use --model coach or sprung-mass"
                        .into(),
                ));
            }
            moving_force::run(&structure, &layout.axles, req.speed_m_per_s, &newmark)?
        }
        VehicleModel::SprungMass | VehicleModel::Coach => {
            let consist = consist
                .as_ref()
                .expect("bodies exist for coach and sprung-mass models");
            let sys = CoupledSystem::new(&structure, consist, newmark)?;
            match &profile {
                Some(p) => sys.with_irregularity_lead_in().run(
                    req.speed_m_per_s,
                    &windowed(&structure, p, req.speed_m_per_s),
                )?,
                None => sys.run(req.speed_m_per_s, &Smooth)?,
            }
        }
    };
    let (d_sta, _) = static_ref::max_static_midspan(&structure, &layout.axles)?;
    let d_dyn = resp.max_midspan_displacement_m();
    let modes = crate::fe::modes::bridge_modes(bridge, 3)?;
    let m: RunMetrics = metrics::compute(&resp, modes.frequencies_hz[0], modes.frequencies_hz[2])?;
    let summary = Summary {
        bridge_id: bridge.id.clone(),
        train_id: train.id.clone(),
        model: req.model.name(),
        track: track.map_or_else(|| "none".to_string(), |t| t.id.clone()),
        speed_m_per_s: req.speed_m_per_s,
        speed_kmh: req.speed_m_per_s * 3.6,
        f1_hz: structure.f1_hz,
        max_midspan_displacement_m: d_dyn,
        max_midspan_acceleration_m_per_s2: resp.max_midspan_acceleration_m_per_s2(),
        static_midspan_displacement_m: d_sta,
        impact_factor: (d_dyn - d_sta) / d_sta,
        max_carbody_acceleration_m_per_s2: (!resp.units.is_empty())
            .then(|| resp.max_carbody_acceleration_m_per_s2()),
        min_contact_force_n: resp.min_contact_force_n(),
        contact_lost: resp.contact_loss.is_some(),
        contact_loss: resp.contact_loss,
        steps: resp.stats.steps,
        dt_s: newmark.dt_s,
        structure_dofs: resp.stats.structure_dofs,
        vehicle_dofs: consist.as_ref().map_or(0, |c| c.n_dof),
        sign_convention: "displacement and acceleration positive downward",
        irregularity_fra_class: req.irregularity.map(|c| c.fra_class),
        irregularity_seed: req.irregularity.map(|c| c.seed),
        irregularity_rms_m: profile.as_ref().map(Irregularity::rms_m),
        sperling_wz: m.sperling_wz,
        iso2631_wk_level_db: m.iso2631_wk_level_db,
        iso2631_aw_m_per_s2: m.iso2631_aw_m_per_s2,
        iso2631_mtvv_m_per_s2: m.iso2631_mtvv_m_per_s2,
        iso2631_vdv_m_per_s1_75: m.iso2631_vdv_m_per_s1_75,
        comfort_window_s: m.comfort_window_s,
        comfort_window_extension_m: metrics::COMFORT_WINDOW_EXTENSION_M,
        gb10070_vlz_db: m.gb10070_vlz_db,
        fta_max_vdb: m.fta_max_vdb,
        deck_acceleration_filtered_m_per_s2: m.deck_acceleration_filtered_m_per_s2,
        deck_acceleration_filtered_x_m: m.deck_acceleration_filtered_x_m,
        deck_acceleration_filtered_midspan_m_per_s2: m.deck_acceleration_filtered_midspan_m_per_s2,
        max_deck_displacement_m: m.max_deck_displacement_m,
        max_deck_displacement_x_m: m.max_deck_displacement_x_m,
        wheel_unloading_ratio: m.wheel_unloading_ratio,
        track_wheel_unloading_ratio: m.track_wheel_unloading_ratio,
        contact_lost_on_bridge: resp.contact_loss_on_bridge.is_some(),
    };
    Ok((summary, resp))
}
