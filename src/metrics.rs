//! The metrics of one run, derived from its time histories with [`crate::signal`].
//!
//! Which signal feeds which metric, and over which window (issue 24; `docs/model.md` §10):
//!
//! * **The whole deck** → the EN 1990 A2.4.4.2.1 deck acceleration: every deck node's
//!   acceleration low-passed at max(30 Hz, 1.5·f1, f3) (flat passband,
//!   [`crate::signal::deck`]), the largest |value| over nodes and time, with its position; the
//!   midspan value is kept beside it. Likewise the largest displacement over the deck.
//! * **Each coach over its window** → passenger comfort: the carbody vertical acceleration at
//!   the coach's centre is weighted over the whole record (Sperling's B filter; ISO 2631-1 Wk),
//!   and evaluated over the window in which the coach is on the bridge plus
//!   [`COMFORT_WINDOW_EXTENSION_M`] either side: Sperling Wz, ISO 2631-1 a_w, MTVV (1-s running
//!   RMS, maximum) and VDV; the worst coach is reported. The peak carbody acceleration (EN 1990
//!   A2.4.4.3 bᵥ: centre and above both bogies) is taken over the same windows. A window that
//!   does not depend on how much track was modelled makes the comfort values independent of the
//!   approach length (a whole-run RMS was diluted by approach, train length and tail: 24 % on
//!   Wz between 20 and 60 m of approach).
//! * **The deck at midspan, with the standards' running windows** → environmental levels: FTA
//!   Lv, the largest 1-s running RMS velocity level; GB 10070 VLz, the largest 1-s running
//!   Z-weighted level (GB 10071's maximum reading per passage); the FTA 1/3-octave spectrum of
//!   the whole record. (The seed paper applies them to the deck; they are receptor criteria:
//!   `docs/assessment.md`.)
//! * **Each wheelset on the bridge and its transitions** → the wheel-unloading ratio
//!   ΔQ/Q₀ = (Q₀ − Q_min)/Q₀, Q₀ the static axle load, Q_min the smallest contact force while
//!   the axle is within [`crate::solver::record::BRIDGE_TRANSITION_M`] of a bearing or between
//!   them; the largest over the wheelsets. The same off the bridge (the plain track) is kept
//!   apart as a track finding.

use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::signal::{deck, fta, gb10070, iso2631, sperling};
use crate::solver::coupled::CoupledResponse;

/// Length either side of the bridge over which a coach's comfort is still evaluated, m: the
/// coach's centre from 20 m before the entry bearing to 20 m past the exit one (the front bogie
/// of a 24 m coach is then about 12 m from the abutment: the coach is about to meet the bridge
/// and has just left it). Stated in every result (`comfort_window_extension_m`).
pub const COMFORT_WINDOW_EXTENSION_M: f64 = 20.0;

/// Running window of the environmental levels and of MTVV, s (FTA, GB 10071, ISO 2631-1).
pub const RUNNING_WINDOW_S: f64 = 1.0;

/// Derived metrics of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunMetrics {
    /// Sperling ride index Wz of the worst coach over its comfort window (vertical, carbody
    /// centre); `None` without vehicle bodies (moving forces).
    pub sperling_wz: Option<f64>,
    /// Largest carbody vertical acceleration magnitude (centre and above the bogies) over the
    /// coaches' comfort windows, m/s²; `None` for moving forces.
    pub max_carbody_acceleration_m_per_s2: Option<f64>,
    /// ISO 2631-1 Wk-weighted RMS carbody acceleration a_w of the worst coach over its comfort
    /// window, m/s².
    pub iso2631_aw_m_per_s2: Option<f64>,
    /// Its level, dB re 1e-6 m/s².
    pub iso2631_wk_level_db: Option<f64>,
    /// ISO 2631-1 maximum transient vibration value (1-s running RMS of a_w, largest) of the
    /// worst coach over its window, m/s².
    pub iso2631_mtvv_m_per_s2: Option<f64>,
    /// ISO 2631-1 vibration dose value of the worst coach over its window, m/s^1.75.
    pub iso2631_vdv_m_per_s1_75: Option<f64>,
    /// The comfort window of the coach that sets Sperling Wz, s from the start of the run.
    pub comfort_window_s: Option<(f64, f64)>,
    /// ISO 2631-1 Wk level of the deck midspan acceleration over the whole run, dB re
    /// 1e-6 m/s² (the seed paper's deck level, kept for the seed-study comparison; not a
    /// comfort metric: nobody rides on the deck).
    pub deck_iso2631_wk_level_db: f64,
    /// GB 10070 VLz of the deck midspan, the largest 1-s running level, dB re 1e-6 m/s².
    pub gb10070_vlz_db: f64,
    /// FTA maximum 1-s vibration velocity level of the deck midspan, VdB re 1 µin/s.
    pub fta_max_vdb: f64,
    /// FTA 1/3-octave velocity spectrum of the deck midspan: (band centre Hz, VdB).
    pub fta_third_octave_vdb: Vec<(f64, f64)>,
    /// EN 1990 A2 deck acceleration: the largest filtered |a| over every deck node, m/s².
    pub deck_acceleration_filtered_m_per_s2: f64,
    /// Where on the deck it occurs, m from the entry bearing.
    pub deck_acceleration_filtered_x_m: f64,
    /// The same filtered peak at midspan, m/s².
    pub deck_acceleration_filtered_midspan_m_per_s2: f64,
    /// The low-pass cut-off used, Hz.
    pub deck_filter_cutoff_hz: f64,
    /// Largest downward displacement over every deck node, m.
    pub max_deck_displacement_m: f64,
    /// Where it occurs, m from the entry bearing.
    pub max_deck_displacement_x_m: f64,
    /// Wheel-unloading ratio ΔQ/Q₀ of the worst wheelset on the bridge and its transitions
    /// (1 or more: a wheel lost contact there).
    pub wheel_unloading_ratio: f64,
    /// The same on the plain track before and after (a track finding, not the bridge's);
    /// `None` if no wheel ran there.
    pub track_wheel_unloading_ratio: Option<f64>,
}

/// The sample range `[i0, i1)` of a unit's comfort window.
fn comfort_window(resp: &CoupledResponse, offset_m: f64, n: usize) -> (usize, usize) {
    let (b0, b1) = resp.bridge_extent_m;
    let v = resp.speed_m_per_s;
    let t_of = |x: f64| (x - resp.front_start_x_m + offset_m) / v;
    let to_index = |t: f64| ((t / resp.dt_s).round().max(0.0) as usize).min(n);
    let i0 = to_index(t_of(b0 - COMFORT_WINDOW_EXTENSION_M));
    let i1 = to_index(t_of(b1 + COMFORT_WINDOW_EXTENSION_M))
        .max(i0 + 1)
        .min(n);
    (i0.min(n - 1), i1)
}

/// Computes the metrics of a run on a span with natural frequencies `f1_hz`, `f3_hz`.
///
/// # Errors
/// [`crate::Error::Signal`] if a history is empty, too short or not finite.
pub fn compute(resp: &CoupledResponse, f1_hz: f64, f3_hz: f64) -> Result<RunMetrics> {
    let dt = resp.dt_s;
    let n = resp.midspan_displacement_m.len();

    // Comfort, per coach over its window.
    let mut wz: Option<(f64, (usize, usize))> = None;
    let mut bv: Option<f64> = None;
    let mut iso: Option<(f64, f64, f64)> = None;
    for u in &resp.units {
        let (i0, i1) = comfort_window(resp, u.position_offset_m, n);
        let b = sperling::weighted_acceleration(
            &u.carbody_centre_m_per_s2,
            dt,
            sperling::Direction::Vertical,
        )?;
        let a_b = crate::signal::stats::rms(&b[i0..i1])?;
        let w = sperling::wz_from_weighted_rms(a_b);
        if wz.is_none_or(|(best, _)| w > best) {
            wz = Some((w, (i0, i1)));
        }
        let wk = iso2631::weighted_acceleration(
            &u.carbody_centre_m_per_s2,
            dt,
            iso2631::Weighting::Wk,
            iso2631::FilterMethod::FrequencyDomain,
        )?;
        let win = &wk[i0..i1];
        let aw = crate::signal::stats::rms(win)?;
        let mtvv = if win.len() as f64 * dt >= RUNNING_WINDOW_S {
            crate::signal::stats::max_running_rms(win, dt, RUNNING_WINDOW_S)?
        } else {
            aw
        };
        let vdv = crate::signal::stats::vdv(win, dt)?;
        iso = Some(match iso {
            None => (aw, mtvv, vdv),
            Some((a, m, v)) => (a.max(aw), m.max(mtvv), v.max(vdv)),
        });
        let peak = [
            &u.carbody_centre_m_per_s2,
            &u.carbody_rear_m_per_s2,
            &u.carbody_front_m_per_s2,
        ]
        .iter()
        .filter(|h| h.len() == n)
        .flat_map(|h| h[i0..i1].iter())
        .fold(0.0f64, |m, a| m.max(a.abs()));
        bv = Some(bv.map_or(peak, |b: f64| b.max(peak)));
    }

    // The whole deck.
    let cut = deck::cutoff_hz(f1_hz, Some(f3_hz))?;
    let mut best = (0.0f64, 0.0f64);
    for (x, a) in resp.deck.x_m.iter().zip(&resp.deck.acceleration_m_per_s2) {
        let p = deck::deck_acceleration(a, dt, f1_hz, Some(f3_hz))?.peak_m_per_s2;
        if p > best.0 {
            best = (p, *x);
        }
    }
    let mid = deck::deck_acceleration(&resp.midspan_acceleration_m_per_s2, dt, f1_hz, Some(f3_hz))?;
    // The node peak is at most the interpolated midspan's only by interpolation: the field
    // between nodes is the Hermite interpolation of nodal values, so take the larger.
    let (deck_peak, deck_x) = if mid.peak_m_per_s2 > best.0 {
        (
            mid.peak_m_per_s2,
            0.5 * (resp.bridge_extent_m.0 + resp.bridge_extent_m.1),
        )
    } else {
        best
    };
    let mid_d = resp.max_midspan_displacement_m();
    let (mut max_d, mut max_d_x) = resp.deck.max_displacement().unwrap_or((mid_d, 0.0));
    if mid_d > max_d {
        (max_d, max_d_x) = (
            mid_d,
            0.5 * (resp.bridge_extent_m.0 + resp.bridge_extent_m.1),
        );
    }

    // Environmental, midspan, running windows.
    let deck_acc = &resp.midspan_acceleration_m_per_s2;
    let vlz = gb10070::vlz_max_running(deck_acc, dt, RUNNING_WINDOW_S)?;
    let deck_wk = iso2631::weighted_acceleration(
        deck_acc,
        dt,
        iso2631::Weighting::Wk,
        iso2631::FilterMethod::FrequencyDomain,
    )?;
    let deck_aw = crate::signal::stats::rms(&deck_wk)?;
    let fta = fta::fta_level(deck_acc, dt, &fta::FtaConfig::default())?;

    // Wheel unloading.
    let ratio = |min: f64, q0: f64| (q0 - min) / q0;
    let wheel_unloading_ratio = resp
        .min_contact_force_on_bridge_n
        .iter()
        .zip(&resp.static_load_n)
        .filter(|(m, _)| m.is_finite())
        .map(|(&m, &q0)| ratio(m, q0))
        .fold(0.0, f64::max);
    let track_wheel_unloading_ratio = resp
        .min_contact_force_off_bridge_n
        .iter()
        .zip(&resp.static_load_n)
        .filter(|(m, _)| m.is_finite())
        .map(|(&m, &q0)| ratio(m, q0))
        .reduce(f64::max);

    Ok(RunMetrics {
        sperling_wz: wz.map(|w| w.0),
        max_carbody_acceleration_m_per_s2: bv,
        iso2631_aw_m_per_s2: iso.map(|i| i.0),
        iso2631_wk_level_db: iso.map(|i| crate::signal::bands::level_db(i.0, 1e-6)),
        iso2631_mtvv_m_per_s2: iso.map(|i| i.1),
        iso2631_vdv_m_per_s1_75: iso.map(|i| i.2),
        comfort_window_s: wz.map(|(_, (i0, i1))| (i0 as f64 * dt, (i1 - 1) as f64 * dt)),
        deck_iso2631_wk_level_db: crate::signal::bands::level_db(deck_aw, 1e-6),
        gb10070_vlz_db: vlz,
        fta_max_vdb: fta.lv_max_vdb,
        fta_third_octave_vdb: fta
            .spectrum
            .iter()
            .map(|b| (b.band.center_hz, b.level_vdb))
            .collect(),
        deck_acceleration_filtered_m_per_s2: deck_peak,
        deck_acceleration_filtered_x_m: deck_x,
        deck_acceleration_filtered_midspan_m_per_s2: mid.peak_m_per_s2,
        deck_filter_cutoff_hz: cut,
        max_deck_displacement_m: max_d,
        max_deck_displacement_x_m: max_d_x,
        wheel_unloading_ratio,
        track_wheel_unloading_ratio,
    })
}
