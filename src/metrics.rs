//! The metrics of one run, derived from its time histories with [`crate::signal`].
//!
//! Which signal feeds which metric (the seed paper's choices, stated once here):
//! * deck midspan acceleration → EN 1990 A2 filtered peak, ISO 2631-1 Wk level, GB 10070 VLz,
//!   FTA velocity level and 1/3-octave spectrum (the paper evaluates environmental vibration
//!   "using the acceleration responses generated on the bridge structure");
//! * carbody vertical acceleration at the centre of each coach → Sperling Wz (the worst coach),
//!   and the largest carbody acceleration (EN 1990 A2 passenger comfort bᵥ).
//!
//! Every metric is over the whole run: approach, crossing and the free vibration after it.

use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::signal::{deck, fta, gb10070, iso2631, sperling};
use crate::solver::coupled::CoupledResponse;

/// Derived metrics of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunMetrics {
    /// Sperling ride index Wz of the worst coach (vertical, carbody centre); `None` without
    /// vehicle bodies (moving forces).
    pub sperling_wz: Option<f64>,
    /// Largest carbody vertical acceleration magnitude, m/s²; `None` for moving forces.
    pub max_carbody_acceleration_m_per_s2: Option<f64>,
    /// Wk-weighted RMS deck acceleration (ISO 2631-1), m/s².
    pub iso2631_aw_m_per_s2: f64,
    /// Its level, dB re 1e-6 m/s².
    pub iso2631_wk_level_db: f64,
    /// GB 10070 VLz of the deck acceleration, dB re 1e-6 m/s².
    pub gb10070_vlz_db: f64,
    /// FTA maximum 1-s vibration velocity level of the deck, VdB re 1 µin/s.
    pub fta_max_vdb: f64,
    /// FTA 1/3-octave velocity spectrum of the deck: (band centre Hz, VdB).
    pub fta_third_octave_vdb: Vec<(f64, f64)>,
    /// EN 1990 A2 deck acceleration: peak after low-pass at max(30 Hz, 1.5·f1, f3), m/s².
    pub deck_acceleration_filtered_m_per_s2: f64,
    /// The low-pass cut-off used for it, Hz.
    pub deck_filter_cutoff_hz: f64,
}

/// Computes the metrics of a run on a span with natural frequencies `f1_hz`, `f3_hz`.
///
/// # Errors
/// [`crate::Error::Signal`] if a history is empty, too short or not finite.
pub fn compute(resp: &CoupledResponse, f1_hz: f64, f3_hz: f64) -> Result<RunMetrics> {
    let dt = resp.dt_s;
    let deck_acc = &resp.midspan_acceleration_m_per_s2;
    let records: Vec<&[f64]> = resp
        .units
        .iter()
        .map(|u| u.carbody_centre_m_per_s2.as_slice())
        .collect();
    let wz = if records.is_empty() {
        None
    } else {
        sperling::sperling_wz_all(&records, dt, sperling::Direction::Vertical)?
            .iter()
            .map(|s| s.wz)
            .reduce(f64::max)
    };
    let weighted = iso2631::weighted_acceleration(
        deck_acc,
        dt,
        iso2631::Weighting::Wk,
        iso2631::FilterMethod::FrequencyDomain,
    )?;
    let aw = crate::signal::stats::rms(&weighted)?;
    let vlz = gb10070::vlz(deck_acc, dt)?;
    let fta = fta::fta_level(deck_acc, dt, &fta::FtaConfig::default())?;
    let d = deck::deck_acceleration(deck_acc, dt, f1_hz, Some(f3_hz))?;
    Ok(RunMetrics {
        sperling_wz: wz,
        max_carbody_acceleration_m_per_s2: (!resp.units.is_empty())
            .then(|| resp.max_carbody_acceleration_m_per_s2()),
        iso2631_aw_m_per_s2: aw,
        iso2631_wk_level_db: crate::signal::bands::level_db(aw, 1e-6),
        gb10070_vlz_db: vlz.vlz_db,
        fta_max_vdb: fta.lv_max_vdb,
        fta_third_octave_vdb: fta
            .spectrum
            .iter()
            .map(|b| (b.band.center_hz, b.level_vdb))
            .collect(),
        deck_acceleration_filtered_m_per_s2: d.peak_m_per_s2,
        deck_filter_cutoff_hz: d.cutoff_hz,
    })
}
