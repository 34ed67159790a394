//! `assess`: the speed sweep of every bridge of an inventory, its verdicts and the maximum
//! permissible speed.
//!
//! ## What is run
//! The grid bridge × track class × speed × irregularity seed, every point a full coupled run
//! ([`crate::solver::coupled`]) followed by its metrics ([`crate::metrics`]). The structure,
//! its receptance table and the vehicle eliminations are built once per bridge and track
//! class and shared by all speeds and seeds. Runs execute in parallel (rayon) and are collected
//! in grid order, so the results are identical for any number of threads.
//!
//! ## Speeds
//! The inventory's `[sweep]` grid (default 2–110 m/s in steps of 2 m/s, as the seed study),
//! plus the bridge's proposed speed, plus — the **refinement rule** — for every predicted
//! resonance speed `v_n = f1·Lc/n` (n ≤ [`MAX_HARMONIC`]) inside the range, the speeds
//! `v_n·(1 + k/100)` for k = −3 … 3. A resonance peak of a 2 %-damped span under a train of N coaches is about
//! `v_n/(N·n)` wide (half-power), i.e. at least 1 % of `v_n` for the seed train at n ≤ 10, so
//! 1 % spacing over ±3 % around each prediction cannot step over a peak even when the bare-span
//! f1 is a few percent off the loaded one.
//!
//! ## Verdicts
//! At each speed the metrics are enveloped over track classes and seeds (the maximum of each
//! scalar, band-wise maximum of spectra) and every applicable rule of the selected rule sets
//! is evaluated. Two built-in checks are added: a run that diverged or failed (`SPANCHECK-RUN`) and a
//! wheel that lost contact (`SPANCHECK-CONTACT`) fail that speed — neither is ever reported as
//! a normal-looking number. The **maximum permissible speed** is the highest swept speed up to
//! which every applicable check passes at every swept speed; the **governing rule** is the
//! failing check with the largest utilisation at the first failing speed. A bridge **passes**
//! when every check passes at every swept speed up to its proposed speed.

use std::collections::BTreeMap;
use std::io::Write;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::codes::{Codes, Context, Metrics, Quantity, Status};
use crate::error::{Error, Result};
use crate::fe::{modes, Structure};
use crate::metrics::{self, RunMetrics};
use crate::model::{Bridge, Inventory};
use crate::signal::irregularity::{generate_profile, IrregularityConfig};
use crate::signal::profile::Profile;
use crate::signal::resonance;
use crate::simulate::{pick_train, windowed};
use crate::solver::coupled::{CoupledResponse, CoupledSystem, Histories};
use crate::solver::profile::Smooth;
use crate::solver::vehicle::{Consist, VehicleModel};
use crate::solver::{moving_force, static_ref, Newmark};

/// Highest harmonic n of the dominant frequency n·v/Lc that is predicted and refined. Higher
/// harmonics of a coach pattern resonate at speed parameters S1 = Lc/(2nL) below ~0.06 for the
/// seed spans, where the response is quasi-static and the peaks are negligible; refining them
/// would add hundreds of slow low-speed runs (the 19.4 m span has 118 harmonics in 2–110 m/s).
pub const MAX_HARMONIC: u32 = 10;

/// Version of the `results.json` schema (see `docs/results-schema.md`).
pub const SCHEMA_VERSION: u32 = 2;

/// Overrides of the inventory's `[sweep]` (from the command line).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Overrides {
    /// `(from, to, step)` in m/s.
    pub speeds_m_per_s: Option<(f64, f64, f64)>,
    /// Track class ids (or "none").
    pub tracks: Option<Vec<String>>,
    /// Rule sets (code ids or file stems).
    pub rule_sets: Option<Vec<String>>,
    /// `--no-refinement`: the grid and proposed speeds only, whatever the inventory's
    /// `[sweep] resonance_refinement`. Left out when serialised (shard files) if false, so
    /// older files read the same.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub no_refinement: bool,
}

/// One run of the grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// Track class id or "none".
    pub track: String,
    /// Speed, m/s.
    pub speed_m_per_s: f64,
    /// Irregularity seed (`None`: smooth rail).
    pub seed: Option<u64>,
    /// "ok", "contact_lost", "diverged" (the integration blew up) or "failed" (another error,
    /// e.g. a metric that could not be computed).
    pub status: String,
    /// Why the run diverged.
    pub error: Option<String>,
    /// Largest dynamic midspan displacement, m (positive downward).
    pub max_midspan_displacement_m: Option<f64>,
    /// Impact factor (seed Eq. 15).
    pub impact_factor: Option<f64>,
    /// Largest raw midspan deck acceleration, m/s².
    pub max_deck_acceleration_m_per_s2: Option<f64>,
    /// Smallest wheel–rail contact force, N.
    pub min_contact_force_n: Option<f64>,
    /// Time of the first contact loss, s.
    pub contact_loss_time_s: Option<f64>,
    /// Axle (from 0) of the first contact loss.
    pub contact_loss_axle: Option<usize>,
    /// Derived metrics.
    pub metrics: Option<RunMetrics>,
}

/// A predicted resonance speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PredictedResonance {
    /// Harmonic n of the dominant frequency n·v/Lc.
    pub n: u32,
    /// `f1·Lc/n`, m/s.
    pub speed_m_per_s: f64,
    /// Speed parameter S1 = v/(2·f1·L) at that speed.
    pub s1: f64,
}

/// An observed peak of maximum midspan displacement versus speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObservedResonance {
    /// Track class.
    pub track: String,
    /// Speed of the peak, m/s.
    pub speed_m_per_s: f64,
    /// Peak maximum midspan displacement, m.
    pub max_midspan_displacement_m: f64,
    /// Harmonic n of the matched prediction, if any is within 5 %.
    pub matched_n: Option<u32>,
}

/// A rule's verdict at one speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RuleVerdict {
    /// Rule id.
    pub rule_id: String,
    /// "pass", "fail" or "not_applicable".
    pub status: String,
    /// Value of the quantity.
    pub value: Option<f64>,
    /// Limit (upper limit, or the violated bound).
    pub limit: Option<f64>,
    /// value/limit (see codes/README.md for ≥, range and dB rules).
    pub utilisation: Option<f64>,
    /// Reason when not applicable.
    pub reason: Option<String>,
}

/// Verdicts at one speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpeedVerdicts {
    /// Speed, m/s.
    pub speed_m_per_s: f64,
    /// Whether every applicable check passes.
    pub all_pass: bool,
    /// Every rule (applicable or not) and the built-in checks.
    pub verdicts: Vec<RuleVerdict>,
}

/// The maximum of one metric over the sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Maximum {
    /// Value.
    pub value: f64,
    /// Speed where it occurs, m/s.
    pub speed_m_per_s: f64,
    /// Track class where it occurs.
    pub track: String,
}

/// Everything about one bridge.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BridgeResult {
    /// Bridge id.
    pub id: String,
    /// Name.
    pub name: Option<String>,
    /// Line.
    pub line: Option<String>,
    /// Chainage, km.
    pub chainage_km: Option<f64>,
    /// Span, m.
    pub span_m: f64,
    /// Current line speed, km/h.
    pub current_speed_kmh: Option<f64>,
    /// Proposed line speed, km/h.
    pub proposed_speed_kmh: f64,
    /// First three natural frequencies of the bare span, Hz.
    pub frequencies_hz: Vec<f64>,
    /// Exact maximum static midspan deflection of the train, m (per track class).
    pub static_midspan_displacement_m: BTreeMap<String, f64>,
    /// Predicted resonance speeds inside the swept range.
    pub predicted_resonances: Vec<PredictedResonance>,
    /// Observed peaks.
    pub observed_resonances: Vec<ObservedResonance>,
    /// Maximum over the sweep of each metric.
    pub maxima: BTreeMap<String, Maximum>,
    /// Every run, in grid order (track, speed, seed).
    pub runs: Vec<RunResult>,
    /// Verdicts at every swept speed.
    pub speeds: Vec<SpeedVerdicts>,
    /// Highest swept speed up to which every check passes, m/s (`None`: fails at the lowest).
    pub permissible_speed_m_per_s: Option<f64>,
    /// The same in km/h.
    pub permissible_speed_kmh: Option<f64>,
    /// The governing (first failing) check.
    pub governing_rule: Option<String>,
    /// Verdicts at the proposed speed.
    pub at_proposed_speed: SpeedVerdicts,
    /// "pass" or "fail" at the proposed speed.
    pub verdict: String,
}

/// Sweep settings as run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Grid (before refinement), m/s.
    pub speed_min_m_per_s: f64,
    /// Grid end, m/s.
    pub speed_max_m_per_s: f64,
    /// Grid step, m/s.
    pub speed_step_m_per_s: f64,
    /// Resonance refinement on.
    pub resonance_refinement: bool,
    /// Track classes.
    pub tracks: Vec<String>,
    /// Train id.
    pub train: String,
    /// Vehicle model.
    pub model: String,
    /// FRA irregularity class.
    pub irregularity_class: Option<u8>,
    /// Seeds.
    pub seeds: Vec<u64>,
    /// Rule sets applied (code ids).
    pub rule_sets: Vec<String>,
    /// Time step, s.
    pub dt_s: f64,
    /// Newmark β.
    pub newmark_beta: f64,
    /// Newmark γ.
    pub newmark_gamma: f64,
    /// Approach length, m.
    pub approach_length_m: f64,
}

/// The `results.json` document.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AssessResults {
    /// Schema version ([`SCHEMA_VERSION`]).
    pub schema_version: u32,
    /// spancheck version.
    pub spancheck_version: String,
    /// Inventory name.
    pub inventory_name: Option<String>,
    /// Settings.
    pub settings: Settings,
    /// Bridges that passed at their proposed speed.
    pub bridges_passed: usize,
    /// Bridges that failed.
    pub bridges_failed: usize,
    /// Per bridge, in inventory order.
    pub bridges: Vec<BridgeResult>,
    /// Bridges left out as invalid (`--keep-going`), with the error naming file, line and key.
    pub invalid_bridges: Vec<String>,
    /// What produced these results (set by the command line; `None` from a library call).
    pub manifest: Option<crate::manifest::Manifest>,
}

impl AssessResults {
    /// Whether every bridge passes at its proposed speed.
    #[must_use]
    pub fn all_pass(&self) -> bool {
        self.bridges_failed == 0
    }

    /// Writes one bridge's metric-versus-speed table as CSV (header names quantity and unit).
    ///
    /// # Errors
    /// Any error of the writer.
    pub fn write_bridge_csv(b: &BridgeResult, w: &mut impl Write) -> std::io::Result<()> {
        writeln!(
            w,
            "track,speed_m_per_s,speed_kmh,seed,status,max_midspan_displacement_m,impact_factor,\
             max_deck_acceleration_m_per_s2,deck_acceleration_filtered_m_per_s2,max_carbody_acceleration_m_per_s2,\
             sperling_wz,iso2631_wk_level_db,gb10070_vlz_db,fta_max_vdb,min_contact_force_n"
        )?;
        let f = |v: Option<f64>| v.map_or_else(String::new, |x| format!("{x:.6e}"));
        for r in &b.runs {
            let m = r.metrics.as_ref();
            writeln!(
                w,
                "{},{:.3},{:.2},{},{},{},{},{},{},{},{},{},{},{},{}",
                r.track,
                r.speed_m_per_s,
                r.speed_m_per_s * 3.6,
                r.seed.map_or_else(String::new, |s| s.to_string()),
                r.status,
                f(r.max_midspan_displacement_m),
                f(r.impact_factor),
                f(r.max_deck_acceleration_m_per_s2),
                f(m.map(|m| m.deck_acceleration_filtered_m_per_s2)),
                f(m.and_then(|m| m.max_carbody_acceleration_m_per_s2)),
                f(m.and_then(|m| m.sperling_wz)),
                f(m.map(|m| m.iso2631_wk_level_db)),
                f(m.map(|m| m.gb10070_vlz_db)),
                f(m.map(|m| m.fta_max_vdb)),
                f(r.min_contact_force_n),
            )?;
        }
        Ok(())
    }
}

fn model_of(name: &str) -> VehicleModel {
    match name {
        "moving-force" => VehicleModel::MovingForce,
        "sprung-mass" => VehicleModel::SprungMass,
        _ => VehicleModel::Coach,
    }
}

/// The speeds assessed for one bridge: grid ∪ proposed ∪ refinement (see the module docs),
/// ascending, de-duplicated to 1 mm/s.
#[must_use]
pub fn speed_list(
    grid: (f64, f64, f64),
    proposed: f64,
    predicted: &[f64],
    refine: bool,
) -> Vec<f64> {
    let (lo, hi, step) = grid;
    let mut v = Vec::new();
    let n = ((hi - lo) / step + 1e-9).floor() as usize;
    for i in 0..=n {
        v.push(lo + step * i as f64);
    }
    v.push(proposed);
    if refine {
        for &p in predicted {
            for k in -3..=3 {
                let s = p * (1.0 + f64::from(k) / 100.0);
                if s >= lo && s <= hi {
                    v.push(s);
                }
            }
        }
    }
    let mut v: Vec<f64> = v
        .into_iter()
        .map(|x| (x * 1000.0).round() / 1000.0)
        .collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// What every run of a sweep shares: the train and vehicle model, the speed grid, the track
/// classes, the rule sets, the integrator and the seeds — resolved once from the inventory and
/// the overrides, so that [`assess`] and [`rerun`] cannot disagree about any of them.
struct SweepPlan<'i> {
    train: &'i crate::model::Train,
    model: VehicleModel,
    grid: (f64, f64, f64),
    /// Resonance refinement: the inventory's, unless `--no-refinement`.
    refine: bool,
    tracks: Vec<String>,
    rule_ids: Vec<String>,
    rule_sets: Vec<String>,
    newmark: Newmark,
    seeds: Vec<Option<u64>>,
    axles: Vec<crate::model::Axle>,
    lc: f64,
    consist: Option<Consist>,
}

impl<'i> SweepPlan<'i> {
    fn new(inv: &'i Inventory, codes: &Codes, overrides: &Overrides) -> Result<Self> {
        let sw = &inv.sweep;
        let train = pick_train(inv, sw.train.as_deref())?;
        let model = model_of(&sw.model);
        let grid = overrides.speeds_m_per_s.unwrap_or((
            sw.speed_min_m_per_s,
            sw.speed_max_m_per_s,
            sw.speed_step_m_per_s,
        ));
        if !(grid.0 > 0.0 && grid.1 >= grid.0 && grid.2 > 0.0) {
            return Err(Error::Usage(format!(
                "speed range must satisfy 0 < FROM ≤ TO and STEP > 0 (m/s), got {}:{}:{}",
                grid.0, grid.1, grid.2
            )));
        }
        let tracks: Vec<String> = overrides
            .tracks
            .clone()
            .unwrap_or_else(|| sw.tracks.clone());
        for t in &tracks {
            if t != "none" && inv.track(t).is_none() {
                return Err(Error::Usage(format!(
                    "{}: no [[track]] with id {t:?} (known: {:?}, or \"none\")",
                    inv.path.display(),
                    inv.tracks.iter().map(|t| t.id.as_str()).collect::<Vec<_>>()
                )));
            }
        }
        let rule_ids: Vec<String> = match overrides.rule_sets.as_ref().or(sw.rule_sets.as_ref()) {
            Some(ids) => ids.clone(),
            None => codes
                .select(&[])?
                .iter()
                .map(|s| s.code.id.clone())
                .collect(),
        };
        let id_refs: Vec<&str> = rule_ids.iter().map(String::as_str).collect();
        let rule_sets: Vec<String> = codes
            .select(&id_refs)?
            .iter()
            .map(|s| s.code.id.clone())
            .collect();
        let newmark = Newmark::from_analysis(&inv.analysis);
        newmark.validate()?;
        let seeds: Vec<Option<u64>> = match sw.irregularity_class {
            Some(_) => sw.seeds.iter().copied().map(Some).collect(),
            None => vec![None],
        };
        let consist = match model {
            VehicleModel::Coach => Some(Consist::coaches(train, &inv.vehicles)),
            VehicleModel::SprungMass => Some(Consist::sprung_masses(train, &inv.vehicles)),
            VehicleModel::MovingForce => None,
        };
        if model == VehicleModel::MovingForce && sw.irregularity_class.is_some() {
            return Err(Error::Usage(format!(
                "{}: [sweep] model = \"moving-force\" cannot follow an irregularity: set irregularity_class = 0",
                inv.path.display()
            )));
        }
        Ok(SweepPlan {
            train,
            model,
            grid,
            refine: sw.resonance_refinement && !overrides.no_refinement,
            tracks,
            rule_ids,
            rule_sets,
            newmark,
            seeds,
            axles: train.layout(&inv.vehicles).axles,
            lc: train.characteristic_length_m(&inv.vehicles),
            consist,
        })
    }

    /// Natural frequencies, predicted resonances and the speeds to assess for one bridge.
    fn bridge_plan<'b>(&self, inv: &Inventory, b: &'b Bridge) -> Result<BridgePlan<'b>> {
        let proposed_kmh = b
            .proposed_speed_kmh
            .or(inv.sweep.proposed_speed_kmh)
            .ok_or_else(|| {
                Error::Usage(format!(
                    "{}: bridge {:?} has no proposed_speed_kmh and [sweep] gives none",
                    inv.path.display(),
                    b.id
                ))
            })?;
        let freqs = modes::bridge_modes(b, 3)?.frequencies_hz;
        let f1 = freqs[0];
        let grid = self.grid;
        let predicted: Vec<PredictedResonance> = (1..=MAX_HARMONIC)
            .map(|n| f1 * self.lc / f64::from(n))
            .zip(1..)
            .filter(|(v, _)| *v >= grid.0 && *v <= grid.1)
            .map(|(v, n)| PredictedResonance {
                n,
                speed_m_per_s: v,
                s1: v / (2.0 * f1 * b.span_m),
            })
            .collect();
        let pv: Vec<f64> = predicted.iter().map(|p| p.speed_m_per_s).collect();
        let proposed = proposed_kmh / 3.6;
        let speeds = speed_list(grid, proposed, &pv, self.refine);
        Ok(BridgePlan {
            bridge: b,
            freqs,
            proposed_m_per_s: proposed,
            predicted,
            speeds,
        })
    }

    fn structure(&self, inv: &Inventory, b: &Bridge, track: &str) -> Result<Structure> {
        match inv.track(track) {
            Some(tc) => Structure::with_track(b, tc, inv.analysis.approach_length_m),
            None => Structure::bridge_only(b),
        }
    }

    /// The irregularity profile of one structure and seed (none for a smooth sweep).
    fn profile(
        &self,
        inv: &Inventory,
        s: &Structure,
        seed: Option<u64>,
    ) -> Result<Option<Profile>> {
        match (inv.sweep.irregularity_class, seed) {
            (Some(class), Some(seed)) => {
                let (x0, x1) = s.running_beam().extent();
                let cfg = IrregularityConfig {
                    fra_class: class,
                    seed,
                    ..IrregularityConfig::default()
                };
                Ok(Some(generate_profile(&cfg, x0 - 1.0, x1 + 1.0)?))
            }
            _ => Ok(None),
        }
    }

    /// Distance from the first to the last axle of the train, m.
    fn axle_spread_m(&self) -> f64 {
        let offsets = self.axles.iter().map(|a| a.offset_m);
        offsets.clone().fold(0.0, f64::max) - offsets.fold(f64::INFINITY, f64::min)
    }

    /// One run: the response (the time histories) and its result row.
    #[allow(clippy::too_many_arguments)]
    fn run(
        &self,
        s: &Structure,
        sys: Option<&CoupledSystem<'_>>,
        profile: Option<&Profile>,
        track: &str,
        v: f64,
        seed: Option<u64>,
        d_sta: f64,
        freqs: &[f64],
        histories: Histories,
    ) -> (RunResult, Option<CoupledResponse>) {
        let resp: Result<CoupledResponse> = match sys {
            Some(sys) => match profile {
                Some(prof) => sys.run_keeping(v, &windowed(s, prof), histories),
                None => sys.run_keeping(v, &Smooth, histories),
            },
            None => moving_force::run(s, &self.axles, v, &self.newmark),
        };
        let row = run_result(track, v, seed, &resp, d_sta, freqs);
        (row, resp.ok())
    }
}

/// One bridge's share of the sweep.
struct BridgePlan<'b> {
    bridge: &'b Bridge,
    freqs: Vec<f64>,
    proposed_m_per_s: f64,
    predicted: Vec<PredictedResonance>,
    speeds: Vec<f64>,
}

/// Runs the assessment. `progress` is called (from any thread) after every finished run with
/// the number of runs done and the total.
///
/// # Errors
/// Unknown ids in the sweep or overrides, a missing proposed speed, invalid settings, or a
/// failure building a structure. A single run that diverges is a result, not an error.
pub fn assess(
    inv: &Inventory,
    codes: &Codes,
    overrides: &Overrides,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<AssessResults> {
    let sw = &inv.sweep;
    let plan = SweepPlan::new(inv, codes, overrides)?;
    let tracks = &plan.tracks;
    let seeds = &plan.seeds;
    let plans = inv
        .bridges
        .iter()
        .map(|b| plan.bridge_plan(inv, b))
        .collect::<Result<Vec<_>>>()?;

    // Per (bridge, track), in parallel (the receptance tables, modes, static references and
    // irregularity profiles take about a second for the seed study); collected in order, and
    // the first error in that order is the one reported, whatever the thread count.
    let pairs: Vec<(usize, usize)> = (0..plans.len())
        .flat_map(|bi| (0..tracks.len()).map(move |ti| (bi, ti)))
        .collect();
    let (rows, per_row) = (plans.len(), tracks.len());
    let structures: Vec<Vec<Structure>> = per_pair(&pairs, rows, per_row, |bi, ti| {
        plan.structure(inv, plans[bi].bridge, &tracks[ti])
    })?;
    let systems: Vec<Vec<Option<CoupledSystem<'_>>>> =
        per_pair(&pairs, rows, per_row, |bi, ti| {
            plan.consist
                .as_ref()
                .map(|c| CoupledSystem::new(&structures[bi][ti], c, plan.newmark))
                .transpose()
        })?;
    let statics: Vec<Vec<f64>> = per_pair(&pairs, rows, per_row, |bi, ti| {
        static_ref::max_static_midspan(&structures[bi][ti], &plan.axles).map(|x| x.0)
    })?;
    let keys: Vec<(usize, usize, u64)> = pairs
        .iter()
        .flat_map(|&(bi, ti)| seeds.iter().flatten().map(move |&k| (bi, ti, k)))
        .collect();
    let generated: Vec<Option<Profile>> = in_order(
        keys.par_iter()
            .map(|&(bi, ti, seed)| plan.profile(inv, &structures[bi][ti], Some(seed)))
            .collect(),
    )?;
    let profiles: BTreeMap<(usize, usize, u64), Profile> = keys
        .into_iter()
        .zip(generated)
        .filter_map(|(k, p)| p.map(|p| (k, p)))
        .collect();

    // The grid, in a fixed order.
    let mut jobs = Vec::new();
    for (bi, p) in plans.iter().enumerate() {
        for ti in 0..tracks.len() {
            for (si, _) in p.speeds.iter().enumerate() {
                for (ki, _) in seeds.iter().enumerate() {
                    jobs.push((bi, ti, si, ki));
                }
            }
        }
    }
    let total = jobs.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    // Longest first: the runs differ 55:1 in length (2 to 110 m/s), and a long run started
    // last keeps one thread busy while the others idle. The threads take the runs one at a
    // time from this order (`par_bridge`), so the last to start are the shortest; the
    // results go back to grid order, so the order of work changes no output.
    let axle_spread_m = plan.axle_spread_m();
    let order = longest_first(&jobs, |&(bi, ti, si, _)| {
        let s = &structures[bi][ti];
        run_cost(s, axle_spread_m, plans[bi].speeds[si], plan.newmark.dt_s)
    });
    let mut runs: Vec<(usize, RunResult)> = order
        .into_iter()
        .par_bridge()
        .map(|j| {
            let (bi, ti, si, ki) = jobs[j];
            let p = &plans[bi];
            let seed = seeds[ki];
            let (out, _) = plan.run(
                &structures[bi][ti],
                systems[bi][ti].as_ref(),
                seed.and_then(|k| profiles.get(&(bi, ti, k))),
                &tracks[ti],
                p.speeds[si],
                seed,
                statics[bi][ti],
                &p.freqs,
                Histories::Metrics,
            );
            let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress(n, total);
            (j, out)
        })
        .collect();
    runs.sort_unstable_by_key(|&(j, _)| j);
    let runs: Vec<RunResult> = runs.into_iter().map(|(_, r)| r).collect();

    // Aggregate per bridge.
    let id_refs: Vec<&str> = plan.rule_ids.iter().map(String::as_str).collect();
    let mut bridges = Vec::with_capacity(plans.len());
    let mut offset = 0;
    for (bi, p) in plans.iter().enumerate() {
        let n_runs = tracks.len() * p.speeds.len() * seeds.len();
        let mine = runs[offset..offset + n_runs].to_vec();
        offset += n_runs;
        let statics_map: BTreeMap<String, f64> = tracks
            .iter()
            .cloned()
            .zip(statics[bi].iter().copied())
            .collect();
        bridges.push(aggregate(
            p.bridge,
            &p.freqs,
            p.proposed_m_per_s,
            &p.predicted,
            &p.speeds,
            mine,
            tracks,
            codes,
            &id_refs,
            statics_map,
        )?);
    }
    let passed = bridges.iter().filter(|b| b.verdict == "pass").count();
    Ok(AssessResults {
        schema_version: SCHEMA_VERSION,
        spancheck_version: env!("CARGO_PKG_VERSION").to_string(),
        inventory_name: inv.name.clone(),
        settings: Settings {
            speed_min_m_per_s: plan.grid.0,
            speed_max_m_per_s: plan.grid.1,
            speed_step_m_per_s: plan.grid.2,
            resonance_refinement: plan.refine,
            tracks: plan.tracks.clone(),
            train: plan.train.id.clone(),
            model: plan.model.name().to_string(),
            irregularity_class: sw.irregularity_class,
            seeds: sw
                .irregularity_class
                .map_or_else(Vec::new, |_| sw.seeds.clone()),
            rule_sets: plan.rule_sets.clone(),
            dt_s: plan.newmark.dt_s,
            newmark_beta: plan.newmark.beta,
            newmark_gamma: plan.newmark.gamma,
            approach_length_m: inv.analysis.approach_length_m,
        },
        bridges_passed: passed,
        bridges_failed: bridges.len() - passed,
        bridges,
        invalid_bridges: Vec::new(),
        manifest: None,
    })
}

/// Re-runs one point of an assessment's grid exactly as [`assess`] ran it (same structure,
/// static reference, irregularity profile and integrator), returning its result row and, when
/// the run completed, its time histories. Used by `spancheck verify` to check a stored result
/// and by the reports for the time history at the governing resonance speed.
///
/// # Errors
/// Unknown bridge or track ids, or any error [`assess`] would give for these inputs.
pub fn rerun(
    inv: &Inventory,
    codes: &Codes,
    overrides: &Overrides,
    bridge_id: &str,
    track: &str,
    speed_m_per_s: f64,
    seed: Option<u64>,
) -> Result<(RunResult, Option<CoupledResponse>)> {
    let plan = SweepPlan::new(inv, codes, overrides)?;
    let b = inv.bridge(bridge_id).ok_or_else(|| {
        Error::Usage(format!(
            "{}: no [[bridge]] with id {bridge_id:?}",
            inv.path.display()
        ))
    })?;
    if !plan.tracks.iter().any(|t| t == track) {
        return Err(Error::Usage(format!(
            "track {track:?} is not among the assessed track classes {:?}",
            plan.tracks
        )));
    }
    let bp = plan.bridge_plan(inv, b)?;
    let s = plan.structure(inv, b, track)?;
    let sys = plan
        .consist
        .as_ref()
        .map(|c| CoupledSystem::new(&s, c, plan.newmark))
        .transpose()?;
    let d_sta = static_ref::max_static_midspan(&s, &plan.axles)?.0;
    let profile = plan.profile(inv, &s, seed)?;
    Ok(plan.run(
        &s,
        sys.as_ref(),
        profile.as_ref(),
        track,
        speed_m_per_s,
        seed,
        d_sta,
        &bp.freqs,
        Histories::All,
    ))
}

/// The shape of one bridge's share of a sweep as [`assess`] would run it.
#[derive(Debug, Clone, PartialEq)]
pub struct BridgeOutline {
    /// Bridge id.
    pub id: String,
    /// Span, m.
    pub span_m: f64,
    /// First natural frequency of the bare span, Hz (it sets the free-vibration tail).
    pub f1_hz: f64,
    /// The speeds that would be assessed (grid ∪ proposed ∪ refinement), m/s.
    pub speeds_m_per_s: Vec<f64>,
    /// Per track class, in sweep order: length of the beam the axles run on (m) and the
    /// structure's degrees of freedom.
    pub structures: Vec<(f64, usize)>,
}

/// The shape of a sweep — what a scheduler needs to estimate its cost before running it
/// (`crate::shard`), resolved exactly as [`assess`] resolves it.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOutline {
    /// Irregularity seeds per (track, speed); 1 for a smooth rail.
    pub seeds: usize,
    /// Axles of the train.
    pub axles: usize,
    /// Distance from the first to the last axle, m.
    pub axle_spread_m: f64,
    /// Time step, s.
    pub dt_s: f64,
    /// Per bridge, inventory order.
    pub bridges: Vec<BridgeOutline>,
}

/// The shape of the sweep [`assess`] would run for these inputs, without running it (modal
/// analysis and structure assembly only).
///
/// # Errors
/// As [`assess`] before its first run.
pub fn outline(inv: &Inventory, codes: &Codes, overrides: &Overrides) -> Result<SweepOutline> {
    let plan = SweepPlan::new(inv, codes, overrides)?;
    let spread = plan.axle_spread_m();
    let bridges = inv
        .bridges
        .iter()
        .map(|b| {
            let bp = plan.bridge_plan(inv, b)?;
            let structures = plan
                .tracks
                .iter()
                .map(|t| {
                    let s = plan.structure(inv, b, t)?;
                    let (x0, x1) = s.running_beam().extent();
                    Ok((x1 - x0, s.n_dof))
                })
                .collect::<Result<Vec<_>>>()?;
            Ok(BridgeOutline {
                id: b.id.clone(),
                span_m: b.span_m,
                f1_hz: bp.freqs[0],
                speeds_m_per_s: bp.speeds,
                structures,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(SweepOutline {
        seeds: plan.seeds.len(),
        axles: plan.axles.len(),
        axle_spread_m: if spread.is_finite() { spread } else { 0.0 },
        dt_s: plan.newmark.dt_s,
        bridges,
    })
}

fn run_result(
    track: &str,
    v: f64,
    seed: Option<u64>,
    resp: &Result<CoupledResponse>,
    d_sta: f64,
    freqs: &[f64],
) -> RunResult {
    let base = RunResult {
        track: track.to_string(),
        speed_m_per_s: v,
        seed,
        status: "ok".into(),
        error: None,
        max_midspan_displacement_m: None,
        impact_factor: None,
        max_deck_acceleration_m_per_s2: None,
        min_contact_force_n: None,
        contact_loss_time_s: None,
        contact_loss_axle: None,
        metrics: None,
    };
    let r = match resp {
        Ok(r) => r,
        Err(e) => {
            return RunResult {
                status: if matches!(e, Error::Diverged { .. }) {
                    "diverged".into()
                } else {
                    "failed".into()
                },
                error: Some(e.to_string()),
                ..base
            }
        }
    };
    let m = match metrics::compute(r, freqs[0], freqs[2]) {
        Ok(m) => Some(m),
        Err(e) => {
            return RunResult {
                status: "failed".into(),
                error: Some(format!("metrics could not be computed: {e}")),
                ..base
            }
        }
    };
    let d = r.max_midspan_displacement_m();
    let row = RunResult {
        status: if r.contact_loss.is_some() {
            "contact_lost".into()
        } else {
            "ok".into()
        },
        max_midspan_displacement_m: Some(d),
        impact_factor: Some((d - d_sta) / d_sta),
        max_deck_acceleration_m_per_s2: Some(r.max_midspan_acceleration_m_per_s2()),
        min_contact_force_n: Some(r.min_contact_force_n()),
        contact_loss_time_s: r.contact_loss.map(|c| c.time_s),
        contact_loss_axle: r.contact_loss.map(|c| c.axle),
        metrics: m,
        ..base.clone()
    };
    // JSON has no NaN or infinity: such a value would be written as `null`, read back as a
    // missing value or not at all. A run with one has failed, and says which.
    let mut values: Vec<(&str, f64)> = scalars(&row).into_iter().map(|(n, _, v)| (n, v)).collect();
    values.extend(row.min_contact_force_n.map(|v| ("min_contact_force_n", v)));
    if let Some(m) = &row.metrics {
        values.push(("deck_filter_cutoff_hz", m.deck_filter_cutoff_hz));
        values.extend(
            m.fta_third_octave_vdb
                .iter()
                .flat_map(|&(f, l)| [("fta_third_octave_vdb", f), ("fta_third_octave_vdb", l)]),
        );
    }
    match values.into_iter().find(|(_, v)| !v.is_finite()) {
        Some((name, v)) => RunResult {
            status: "failed".into(),
            error: Some(format!("{name} is not a finite number ({v})")),
            ..base
        },
        None => row,
    }
}

/// Scalar metrics of a run as (name, quantity, value).
fn scalars(r: &RunResult) -> Vec<(&'static str, Option<Quantity>, f64)> {
    let mut v = Vec::new();
    if let (Some(d), Some(i)) = (r.max_midspan_displacement_m, r.impact_factor) {
        v.push(("max_midspan_displacement_m", None, d));
        v.push(("impact_factor", Some(Quantity::ImpactFactor), i));
    }
    if let Some(a) = r.max_deck_acceleration_m_per_s2 {
        v.push(("max_deck_acceleration_m_per_s2", None, a));
    }
    if let Some(m) = &r.metrics {
        v.push((
            "deck_acceleration_filtered_m_per_s2",
            Some(Quantity::DeckAcceleration),
            m.deck_acceleration_filtered_m_per_s2,
        ));
        if let Some(c) = m.max_carbody_acceleration_m_per_s2 {
            v.push((
                "max_carbody_acceleration_m_per_s2",
                Some(Quantity::CarbodyAcceleration),
                c,
            ));
        }
        if let Some(w) = m.sperling_wz {
            v.push(("sperling_wz", Some(Quantity::SperlingWz), w));
        }
        v.push((
            "iso2631_aw_m_per_s2",
            Some(Quantity::Iso2631Aw),
            m.iso2631_aw_m_per_s2,
        ));
        v.push(("iso2631_wk_level_db", None, m.iso2631_wk_level_db));
        v.push((
            "gb10070_vlz_db",
            Some(Quantity::Gb10070Vlz),
            m.gb10070_vlz_db,
        ));
        v.push(("fta_max_vdb", Some(Quantity::FtaVdb), m.fta_max_vdb));
    }
    v
}

fn context(b: &Bridge, v: f64, f1: f64) -> Result<Context> {
    let s = &b.site;
    let mut c = Context::new()
        .with_span_m(b.span_m)
        .and_then(|c| c.with_speed_kmh(v * 3.6))
        .and_then(|c| c.with_f1_hz(f1))
        .and_then(|c| c.with_selector("track_type", &s.track_type))
        .and_then(|c| c.with_selector("track_maintenance", &s.track_maintenance))
        .and_then(|c| c.with_selector("comfort_level", &s.comfort_level))
        .map_err(|e| Error::Usage(format!("bridge {:?}: {e}", b.id)))?;
    let receptors = [
        ("gb_zone", s.gb10070_zone.clone()),
        (
            "period",
            s.gb10070_zone
                .as_ref()
                .map(|_| s.gb10070_period.clone().unwrap_or_else(|| "night".into())),
        ),
        ("fta_land_use", s.fta_land_use.clone()),
        (
            "event_frequency",
            s.fta_land_use.as_ref().map(|_| {
                s.fta_event_frequency
                    .clone()
                    .unwrap_or_else(|| "frequent".into())
            }),
        ),
        ("fta_curve", s.fta_curve.clone()),
    ];
    for (name, value) in receptors {
        if let Some(v) = value {
            c = c
                .with_selector(name, &v)
                .map_err(|e| Error::Usage(format!("bridge {:?}: {e}", b.id)))?;
        }
    }
    if let Some(sg) = b.girder_spacing_m {
        c = c
            .with("S_girder_m", sg)
            .map_err(|e| Error::Usage(format!("bridge {:?}: {e}", b.id)))?;
    }
    Ok(c)
}

fn verdicts_at(
    b: &Bridge,
    f1: f64,
    v: f64,
    runs: &[&RunResult],
    codes: &Codes,
    ids: &[&str],
) -> Result<SpeedVerdicts> {
    let mut env: BTreeMap<Quantity, f64> = BTreeMap::new();
    let mut spectrum: BTreeMap<u64, (f64, f64)> = BTreeMap::new();
    for r in runs {
        for (_, q, x) in scalars(r) {
            if let Some(q) = q {
                let e = env.entry(q).or_insert(f64::NEG_INFINITY);
                *e = e.max(x);
            }
        }
        if let Some(m) = &r.metrics {
            for &(f, l) in &m.fta_third_octave_vdb {
                let e = spectrum
                    .entry(f.to_bits())
                    .or_insert((f, f64::NEG_INFINITY));
                e.1 = e.1.max(l);
            }
        }
    }
    let mut metrics = Metrics::new().with_scalar(Quantity::F1, f1);
    let receptor = b.site.gb10070_zone.is_some()
        || b.site.fta_land_use.is_some()
        || b.site.fta_curve.is_some();
    for (q, x) in &env {
        // ISO 2631-1 comfort is a criterion for people: only with a declared receptor.
        if *q == Quantity::Iso2631Aw && !receptor {
            continue;
        }
        metrics = metrics.with_scalar(*q, *x);
    }
    if !spectrum.is_empty() {
        metrics = metrics.with_spectrum(Quantity::FtaThirdOctaveVdb, spectrum.values().copied());
    }
    let ctx = context(b, v, f1)?;
    let assessment = codes.evaluate_selected(ids, &ctx, &metrics)?;
    let mut verdicts: Vec<RuleVerdict> = assessment
        .verdicts
        .iter()
        .map(|vd| RuleVerdict {
            rule_id: vd.rule_id.clone(),
            status: match vd.status {
                Status::Pass => "pass",
                Status::Fail => "fail",
                Status::NotApplicable { .. } => "not_applicable",
            }
            .to_string(),
            value: vd.value,
            limit: vd.limit.as_ref().map(|l| governing_limit(l, vd.value)),
            utilisation: vd.utilisation,
            reason: match &vd.status {
                Status::NotApplicable { reason } => Some(reason.to_string()),
                _ => None,
            },
        })
        .collect();
    let diverged = runs
        .iter()
        .filter(|r| r.status == "diverged" || r.status == "failed")
        .count();
    let lost = runs.iter().filter(|r| r.status == "contact_lost").count();
    verdicts.push(RuleVerdict {
        rule_id: "SPANCHECK-RUN".into(),
        status: if diverged > 0 { "fail" } else { "pass" }.to_string(),
        value: Some(diverged as f64),
        limit: Some(0.0),
        utilisation: None,
        reason: runs.iter().find_map(|r| r.error.clone()),
    });
    verdicts.push(RuleVerdict {
        rule_id: "SPANCHECK-CONTACT".into(),
        status: if lost > 0 { "fail" } else { "pass" }.to_string(),
        value: runs
            .iter()
            .filter_map(|r| r.min_contact_force_n)
            .reduce(f64::min),
        limit: Some(0.0),
        utilisation: None,
        reason: None,
    });
    Ok(SpeedVerdicts {
        speed_m_per_s: v,
        all_pass: verdicts.iter().all(|v| v.status != "fail"),
        verdicts,
    })
}

/// The bound a value is compared with: the limit itself, or for a range the bound nearer the
/// value (the violated one when it fails).
fn governing_limit(l: &crate::codes::LimitValue, value: Option<f64>) -> f64 {
    match *l {
        crate::codes::LimitValue::AtMost(x) | crate::codes::LimitValue::AtLeast(x) => x,
        crate::codes::LimitValue::Within { low, high } => match value {
            Some(v) if v < 0.5 * (low + high) => low,
            _ => high,
        },
    }
}

#[allow(clippy::too_many_arguments)]
fn aggregate(
    b: &Bridge,
    freqs: &[f64],
    proposed: f64,
    predicted: &[PredictedResonance],
    speeds: &[f64],
    runs: Vec<RunResult>,
    tracks: &[String],
    codes: &Codes,
    ids: &[&str],
    statics: BTreeMap<String, f64>,
) -> Result<BridgeResult> {
    let f1 = freqs[0];
    let mut per_speed = Vec::with_capacity(speeds.len());
    for &v in speeds {
        let at: Vec<&RunResult> = runs.iter().filter(|r| r.speed_m_per_s == v).collect();
        per_speed.push(verdicts_at(b, f1, v, &at, codes, ids)?);
    }
    let mut permissible = None;
    let mut governing = None;
    for sv in &per_speed {
        if sv.all_pass {
            permissible = Some(sv.speed_m_per_s);
        } else {
            governing = sv
                .verdicts
                .iter()
                .filter(|v| v.status == "fail")
                .max_by(|a, b| {
                    a.utilisation
                        .unwrap_or(f64::INFINITY)
                        .total_cmp(&b.utilisation.unwrap_or(f64::INFINITY))
                })
                .map(|v| v.rule_id.clone());
            break;
        }
    }
    let at_proposed = per_speed
        .iter()
        .find(|s| s.speed_m_per_s == (proposed * 1000.0).round() / 1000.0)
        .cloned()
        .unwrap_or_else(|| per_speed[per_speed.len() - 1].clone());
    let pass = per_speed
        .iter()
        .filter(|s| s.speed_m_per_s <= at_proposed.speed_m_per_s)
        .all(|s| s.all_pass);
    let mut maxima: BTreeMap<String, Maximum> = BTreeMap::new();
    for r in &runs {
        for (name, _, x) in scalars(r) {
            let e = maxima.entry(name.to_string()).or_insert(Maximum {
                value: f64::NEG_INFINITY,
                speed_m_per_s: r.speed_m_per_s,
                track: r.track.clone(),
            });
            if x > e.value {
                *e = Maximum {
                    value: x,
                    speed_m_per_s: r.speed_m_per_s,
                    track: r.track.clone(),
                };
            }
        }
    }
    let mut observed = Vec::new();
    let pv: Vec<f64> = predicted.iter().map(|p| p.speed_m_per_s).collect();
    for t in tracks {
        // Envelope over seeds of the maximum displacement versus speed.
        let curve: Vec<(f64, f64)> = speeds
            .iter()
            .filter_map(|&v| {
                runs.iter()
                    .filter(|r| &r.track == t && r.speed_m_per_s == v)
                    .filter_map(|r| r.max_midspan_displacement_m)
                    .reduce(f64::max)
                    .map(|d| (v, d))
            })
            .collect();
        let (sv, dv): (Vec<f64>, Vec<f64>) = curve.iter().copied().unzip();
        let prominence = 0.02 * dv.iter().copied().fold(0.0, f64::max);
        if let Ok(peaks) = resonance::find_peaks(&sv, &dv, prominence) {
            for pk in peaks {
                let matched = pv
                    .iter()
                    .zip(predicted)
                    .filter(|(v, _)| (pk.speed_m_per_s - **v).abs() <= 0.05 * **v)
                    .min_by(|a, b| {
                        (pk.speed_m_per_s - a.0)
                            .abs()
                            .total_cmp(&(pk.speed_m_per_s - b.0).abs())
                    })
                    .map(|(_, p)| p.n);
                observed.push(ObservedResonance {
                    track: t.clone(),
                    speed_m_per_s: pk.speed_m_per_s,
                    max_midspan_displacement_m: pk.value,
                    matched_n: matched,
                });
            }
        }
    }
    Ok(BridgeResult {
        id: b.id.clone(),
        name: b.name.clone(),
        line: b.line.clone(),
        chainage_km: b.chainage_km,
        span_m: b.span_m,
        current_speed_kmh: b.current_speed_kmh,
        proposed_speed_kmh: proposed * 3.6,
        frequencies_hz: freqs.to_vec(),
        static_midspan_displacement_m: statics,
        predicted_resonances: predicted.to_vec(),
        observed_resonances: observed,
        maxima,
        runs,
        speeds: per_speed,
        permissible_speed_m_per_s: permissible,
        permissible_speed_kmh: permissible.map(|v| v * 3.6),
        governing_rule: governing,
        at_proposed_speed: at_proposed,
        verdict: if pass { "pass" } else { "fail" }.to_string(),
    })
}

/// The values of results collected in order, or the first error in that order.
fn in_order<T>(results: Vec<Result<T>>) -> Result<Vec<T>> {
    results.into_iter().collect()
}

/// `f` for every (bridge, track) pair of `pairs` (row-major, `rows × per_row`), in parallel,
/// as one row per bridge; the first error in that order.
fn per_pair<T: Send>(
    pairs: &[(usize, usize)],
    rows: usize,
    per_row: usize,
    f: impl Fn(usize, usize) -> Result<T> + Sync,
) -> Result<Vec<Vec<T>>> {
    let mut flat = in_order(pairs.par_iter().map(|&(b, t)| f(b, t)).collect())?.into_iter();
    Ok((0..rows)
        .map(|_| flat.by_ref().take(per_row).collect())
        .collect())
}

/// Indices of `jobs` by decreasing `cost`, equal costs in index order (a scheduling order:
/// it decides which run starts when, never what a run computes).
fn longest_first<J>(jobs: &[J], cost: impl Fn(&J) -> f64) -> Vec<usize> {
    let costs: Vec<f64> = jobs.iter().map(cost).collect();
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    order.sort_by(|&a, &b| costs[b].total_cmp(&costs[a]).then(a.cmp(&b)));
    order
}

/// Estimated cost of one run: its time steps times the per-step cost of the shard planner's
/// model ([`crate::shard::CostModel::MEASURED`]); only the order of these numbers is used.
fn run_cost(s: &Structure, axle_spread_m: f64, v: f64, dt_s: f64) -> f64 {
    let (x0, x1) = s.running_beam().extent();
    let steps = crate::solver::run_steps((x1 - x0 + axle_spread_m) / v, s.f1_hz, dt_s);
    crate::shard::CostModel::MEASURED.run_s(steps, s.n_dof)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::Stats;

    /// The schedule is a permutation of the grid, longest first, ties in grid order (so it
    /// does not depend on the sort's stability or on the thread count).
    #[test]
    fn runs_are_scheduled_longest_first() {
        let speeds = [2.0, 110.0, 4.0, 2.0, 56.0, f64::NAN];
        let order = longest_first(&speeds, |v| 1.0 / v);
        // NaN sorts above every number under `total_cmp`.
        assert_eq!(order, vec![5, 0, 3, 2, 4, 1]);
        let mut seen = order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..speeds.len()).collect::<Vec<_>>());
        assert!(longest_first::<f64>(&[], |v| *v).is_empty());
    }

    /// An impact factor over a zero static reference is infinite: not a number JSON can
    /// hold, so the run is a failure that names the quantity, never a row with `null` that
    /// reads as missing data or makes `results.json` unreadable.
    #[test]
    fn a_run_with_a_non_finite_metric_is_failed_and_says_which() {
        let n = 2000;
        let wave = |a: f64, w: f64| (0..n).map(|i| a * (i as f64 * w).sin()).collect();
        let resp = CoupledResponse {
            dt_s: 1e-3,
            midspan_displacement_m: wave(1e-3, 0.01),
            midspan_acceleration_m_per_s2: wave(0.5, 0.05),
            rail_midspan_displacement_m: None,
            units: Vec::new(),
            min_contact_force_n: vec![50e3],
            max_contact_force_n: vec![70e3],
            contact_loss: None,
            stats: Stats {
                steps: n - 1,
                structure_dofs: 4,
                bandwidth: 3,
            },
        };
        let freqs = [4.0, 16.0, 36.0];
        let row = run_result("R2", 40.0, Some(1), &Ok(resp.clone()), 0.0, &freqs);
        assert_eq!(row.status, "failed");
        assert_eq!(
            row.error.as_deref(),
            Some("impact_factor is not a finite number (inf)")
        );
        assert!(row.metrics.is_none() && row.impact_factor.is_none());
        // The same run over a non-zero static reference is an ordinary result.
        let row = run_result("R2", 40.0, Some(1), &Ok(resp), 1e-3, &freqs);
        assert_eq!(row.status, "ok", "{:?}", row.error);
        assert!(row.metrics.is_some() && row.impact_factor.is_some_and(f64::is_finite));
    }
}
