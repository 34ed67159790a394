//! One time-domain run of a train over a bridge at one speed: the `simulate` job.

use serde::Serialize;

use crate::error::{Error, Result};
use crate::fe::Structure;
use crate::model::{Bridge, Inventory, Train};
use crate::solver::{moving_force, static_ref, Newmark};

/// What to simulate.
#[derive(Debug, Clone)]
pub struct Request<'a> {
    /// The inventory holding bridge and train.
    pub inventory: &'a Inventory,
    /// Bridge id.
    pub bridge_id: &'a str,
    /// Train id; `None` takes the inventory's first train.
    pub train_id: Option<&'a str>,
    /// Constant train speed, m/s.
    pub speed_m_per_s: f64,
    /// Time step override, s (`None`: the inventory's `[analysis] dt_s`).
    pub dt_s: Option<f64>,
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
    /// Time steps taken.
    pub steps: usize,
    /// Time step, s.
    pub dt_s: f64,
    /// Structural degrees of freedom.
    pub structure_dofs: usize,
    /// Sign convention of displacements and accelerations.
    pub sign_convention: &'static str,
}

/// Resolves the train of a request.
///
/// # Errors
/// [`Error::Usage`] if the id is unknown or the inventory has no train.
pub fn pick_train<'a>(inv: &'a Inventory, id: Option<&str>) -> Result<&'a Train> {
    match id {
        Some(id) => inv.train(id).ok_or_else(|| {
            Error::Usage(format!(
                "{}: no [[train]] with id {id:?} (known: {:?})",
                inv.path.display(),
                inv.trains.iter().map(|t| t.id.as_str()).collect::<Vec<_>>()
            ))
        }),
        None => inv.trains.first().ok_or_else(|| {
            Error::Usage(format!(
                "{}: the inventory holds no [[train]]",
                inv.path.display()
            ))
        }),
    }
}

/// Resolves the bridge of a request.
///
/// # Errors
/// [`Error::Usage`] if the id is unknown.
pub fn pick_bridge<'a>(inv: &'a Inventory, id: &str) -> Result<&'a Bridge> {
    inv.bridge(id).ok_or_else(|| {
        Error::Usage(format!(
            "{}: no [[bridge]] with id {id:?} (known: {:?})",
            inv.path.display(),
            inv.bridges
                .iter()
                .map(|b| b.id.as_str())
                .collect::<Vec<_>>()
        ))
    })
}

/// Runs the request.
///
/// # Errors
/// Unknown ids, invalid settings, or a diverging integration.
pub fn run(req: &Request<'_>) -> Result<(Summary, moving_force::Response)> {
    let inv = req.inventory;
    let bridge = pick_bridge(inv, req.bridge_id)?;
    let train = pick_train(inv, req.train_id)?;
    let mut newmark = Newmark::from_analysis(&inv.analysis);
    if let Some(dt) = req.dt_s {
        newmark.dt_s = dt;
    }
    let layout = train.layout(&inv.vehicles);
    let structure = Structure::bridge_only(bridge)?;
    let resp = moving_force::run(&structure, &layout.axles, req.speed_m_per_s, &newmark)?;
    let (d_sta, _) = static_ref::max_static_midspan(&structure, &layout.axles)?;
    let d_dyn = resp.max_midspan_displacement_m();
    let summary = Summary {
        bridge_id: bridge.id.clone(),
        train_id: train.id.clone(),
        model: "moving-force",
        track: "none".into(),
        speed_m_per_s: req.speed_m_per_s,
        speed_kmh: req.speed_m_per_s * 3.6,
        f1_hz: structure.f1_hz,
        max_midspan_displacement_m: d_dyn,
        max_midspan_acceleration_m_per_s2: resp.max_midspan_acceleration_m_per_s2(),
        static_midspan_displacement_m: d_sta,
        impact_factor: (d_dyn - d_sta) / d_sta,
        steps: resp.stats.steps,
        dt_s: newmark.dt_s,
        structure_dofs: resp.stats.structure_dofs,
        sign_convention: "displacement and acceleration positive downward",
    };
    Ok((summary, resp))
}
