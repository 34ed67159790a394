//! `assess`: the speed sweep of every bridge of an inventory, the characteristic values its
//! verdicts rest on, and the bisection of the limit speed. The decision itself (roles of the
//! rules, validity, margin, permissible speed, governing case) is [`crate::compliance`]'s.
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
//! plus the bridge's proposed speed V and `margin × V` (and the current speed and its margin
//! speed, where given), plus — the **refinement rule** — for every predicted resonance speed
//! `v_n = f1·Lc/n` (n ≤ [`MAX_HARMONIC`]) inside the range, the speeds `v_n·(1 + k/100)` for
//! k = −3 … 3. A resonance peak of a 2 %-damped span under a train of N coaches is about
//! `v_n/(N·n)` wide (half-power), i.e. at least 1 % of `v_n` for the seed train at n ≤ 10, so
//! 1 % spacing over ±3 % around each prediction cannot step over a peak even when the bare-span
//! f1 is a few percent off the loaded one. After the grid, the limit speed is **bisected**
//! between the last passing and the first non-passing speed (all tracks and seeds at each new
//! speed) until it is known to `[assessment] speed_resolution_kmh`, or exactly where it is the
//! edge of a rule's validity range ([`crate::compliance::next_probe`]).
//!
//! ## Values the verdicts rest on
//! At each speed, every quantity is reduced over the irregularity seeds of each track class to
//! its characteristic value (`[assessment] seed_statistic`, [`crate::compliance::statistic`])
//! and enveloped (maximum) over the track classes, which are alternative track conditions, not
//! samples; spectra are enveloped band by band. A run that diverged, failed, or lost wheel
//! contact supplies no number to any value, maximum or curve: the bilateral contact model is
//! unphysical after a loss. Instead two built-in governing limits fail that speed:
//! `SPANCHECK-RUN` (a run diverged or failed) and `SPANCHECK-CONTACT` (a wheel lost contact).

use std::collections::BTreeMap;
use std::io::Write;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::codes::{
    Codes, Confidence, Context, Kind, Metrics, NotApplicable, Quantity, Rule, Status,
};
use crate::compliance::upgrade::{self, UpgradeAction, UpgradeDelta};
use crate::compliance::{
    self, CharacteristicValue, Decision, LimitedBy, Policy, Role, RuleStatus, ScopeLimit,
    SeedStatistic, SpeedState, Verdict, BUILTIN_RULE_SET,
};
pub use crate::compliance::{RuleVerdict, SpeedVerdicts};
use crate::error::{Error, Result};
use crate::fe::{modes, Structure};
use crate::metrics::{self, RunMetrics};
use crate::model::{Bridge, Inventory};
use crate::signal::irregularity::{Irregularity, IrregularityConfig};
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
pub const SCHEMA_VERSION: u32 = 3;

/// Most bisection rounds per bridge (each halves the bracket: 12 rounds take a 110 m/s
/// bracket below 0.03 m/s, far under any stated resolution).
pub const MAX_BISECTION_ROUNDS: usize = 12;

/// Id of the built-in check that a run diverged or failed.
pub const RUN_CHECK: &str = "SPANCHECK-RUN";
/// Id of the built-in check that a wheel lost contact.
pub const CONTACT_CHECK: &str = "SPANCHECK-CONTACT";

/// Overrides of the inventory's `[sweep]` and `[assessment]` (from the command line).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Overrides {
    /// `(from, to, step)` in m/s.
    pub speeds_m_per_s: Option<(f64, f64, f64)>,
    /// Track class ids (or "none").
    pub tracks: Option<Vec<String>>,
    /// Governing rule sets (code ids or file stems) for every bridge.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub governing_rule_sets: Option<Vec<String>>,
    /// Informative rule sets for every bridge.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub informative_rule_sets: Option<Vec<String>>,
    /// `--no-refinement`: the grid, proposed and margin speeds only, whatever the inventory's
    /// `[sweep] resonance_refinement`, and no bisection of the limit. Left out when serialised
    /// (shard files) if false.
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
    /// The time step of the run, s (the time-step rule, `docs/model.md` §8).
    pub dt_s: f64,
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
    /// Where that axle was, m from the entry bearing.
    #[serde(default)]
    pub contact_loss_x_m: Option<f64>,
    /// Whether a wheel lost contact on the bridge or its transitions (a failure of the bridge;
    /// a loss elsewhere is a finding about the plain track).
    #[serde(default)]
    pub contact_lost_on_bridge: bool,
    /// Derived metrics.
    pub metrics: Option<RunMetrics>,
}

impl RunResult {
    /// True when the run supplies numbers: it completed with its wheels in contact.
    #[must_use]
    pub fn credible(&self) -> bool {
        self.status == "ok"
    }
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

/// The maximum of one metric over the sweep (credible runs only).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Maximum {
    /// Value.
    pub value: f64,
    /// Speed where it occurs, m/s.
    pub speed_m_per_s: f64,
    /// Track class where it occurs.
    pub track: String,
}

/// A rule of a governing case, with what an engineer needs to look it up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GoverningRule {
    /// Rule id.
    pub rule_id: String,
    /// Rule set (code id).
    pub rule_set: String,
    /// Kind of limit.
    pub kind: Kind,
    /// Document.
    pub document: String,
    /// Edition.
    pub edition: String,
    /// Clause.
    pub clause: String,
    /// Confidence of the limit.
    pub confidence: Option<Confidence>,
    /// Quantity (`None`: the run check).
    pub quantity: Option<Quantity>,
    /// Unit of value and limit.
    pub unit: Option<String>,
    /// How value and limit are compared (`<=`, `>=`, `within`; `None` for a built-in check).
    pub compare: Option<String>,
    /// Value (the characteristic value over seeds).
    pub value: Option<f64>,
    /// Limit.
    pub limit: Option<f64>,
    /// Utilisation (> 1 fails).
    pub utilisation: Option<f64>,
    /// Track class of the worst run.
    pub track: Option<String>,
    /// Seed of the worst run.
    pub seed: Option<u64>,
    /// Why (a validity limit's reason, a classification).
    pub reason: Option<String>,
    /// For a validity limit: the range that ended.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scope: Option<ScopeLimit>,
}

/// The governing case of a bridge: the rule (and any tied with it) where its limit speed ends.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Governing {
    /// `failure`, `validity` (a rule's range ended) or `end_of_sweep` (then the rule closest to
    /// its limit over the sweep).
    pub cause: LimitedBy,
    /// Speed of the case, m/s.
    pub speed_m_per_s: f64,
    /// The same in km/h.
    pub speed_kmh: f64,
    /// The governing rule.
    #[serde(flatten)]
    pub rule: GoverningRule,
    /// Every other rule tied with it (equal utilisation), in table order.
    pub tied_with: Vec<GoverningRule>,
}

/// The verdict at a line speed (the proposed or the current one).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpeedVerdict {
    /// The line speed, m/s.
    pub speed_m_per_s: f64,
    /// The same in km/h.
    pub speed_kmh: f64,
    /// Speeds up to this were checked (margin × the line speed), m/s.
    pub checked_up_to_m_per_s: f64,
    /// The verdict.
    pub verdict: Verdict,
    /// The governing rule with the largest utilisation over the speeds up to
    /// `checked_up_to_m_per_s` (at its own speed), and any tied with it.
    pub worst: Option<Governing>,
    /// Every rule at the line speed itself.
    pub verdicts: SpeedVerdicts,
}

/// A decision made from a subset of the rules, shown beside the verdict (an informative rule
/// set, or the comfort or environmental rules where the inventory does not let them govern).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SideDecision {
    /// A rule set id, or `comfort` / `environmental`.
    pub basis: String,
    /// Highest speed up to which these rules pass, m/s (bisected only for the main verdict).
    pub limit_speed_m_per_s: Option<f64>,
    /// That speed over the margin, m/s.
    pub permissible_speed_m_per_s: Option<f64>,
    /// What set the limit.
    pub limited_by: LimitedBy,
    /// Verdict at the proposed speed under these rules.
    pub verdict_at_proposed: Verdict,
    /// Their governing case.
    pub governing: Option<Governing>,
}

/// A screening rule's outcome at the proposed speed: information, never a failure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScreeningNote {
    /// Rule id.
    pub rule_id: String,
    /// Rule set.
    pub rule_set: String,
    /// Clause.
    pub clause: String,
    /// `true`: the screening asks for a further analysis or check; `false`: it does not;
    /// `None`: the screening is out of its range (then it does not decide).
    pub further_analysis_required: Option<bool>,
    /// Value and limit compared.
    pub value: Option<f64>,
    /// Limit.
    pub limit: Option<f64>,
    /// What the outcome means (the rule's description) or why it does not decide.
    pub meaning: String,
}

/// The solution check of one governing number (issue 24): the case re-run, every seed, with
/// half the time step and with half the element length.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolutionCheck {
    /// `governing` (the bridge's governing case) or `proposed` (the worst case up to margin ×
    /// the proposed speed).
    pub case: String,
    /// Speed of the case, m/s.
    pub speed_m_per_s: f64,
    /// Track class of the case.
    pub track: String,
    /// The quantity checked (for a lost contact, the wheel-unloading ratio).
    pub quantity: Quantity,
    /// Time step of the assessed runs, s.
    pub dt_s: f64,
    /// Element length of the assessed bridge, m.
    pub element_length_m: f64,
    /// The characteristic value over seeds as assessed.
    pub base: f64,
    /// The same with dt/2 (`None`: no credible run).
    pub half_dt: Option<f64>,
    /// The same with h/2.
    pub half_h: Option<f64>,
    /// (half_dt − base)/base.
    pub relative_change_dt: Option<f64>,
    /// (half_h − base)/base.
    pub relative_change_h: Option<f64>,
    /// The same with dt/4, run only where dt/2 moved the value beyond the tolerance.
    #[serde(default)]
    pub quarter_dt: Option<f64>,
    /// The same with h/4, run only where h/2 moved the value beyond the tolerance.
    #[serde(default)]
    pub quarter_h: Option<f64>,
    /// (quarter_dt − half_dt)/half_dt.
    #[serde(default)]
    pub relative_change_dt_quarter: Option<f64>,
    /// (quarter_h − half_h)/half_h.
    #[serde(default)]
    pub relative_change_h_quarter: Option<f64>,
    /// The tolerance on every change (`[assessment] solution_check_tolerance`).
    pub tolerance: f64,
    /// Both first changes (dt/2, h/2) within the tolerance.
    pub converged: bool,
    /// The value used is converged: `converged`, or every direction whose first change
    /// exceeded the tolerance changed by no more than it from the half to the quarter. False
    /// flags a verdict resting on a number the refinements have not settled.
    #[serde(default)]
    pub refined_converged: bool,
    /// `base`, or the finest refinement in the direction that moved the value most when not
    /// converged: `quarter_dt`, `quarter_h` (or `half_dt`, `half_h` where the quarter had no
    /// credible run); that value then replaces the assessed one at this speed and track.
    pub used: String,
    /// The value used.
    pub used_value: f64,
    /// The refined runs (dt/2, h/2, then dt/4 and h/4 where run; seeds in order), for
    /// `verify`.
    pub runs: Vec<RunResult>,
}

impl SolutionCheck {
    /// Whether the value used is settled: converged at the first refinement, or settled by
    /// the second. Read through this rather than `refined_converged` alone, which a results
    /// file written before the second level lacks (it then reads as false).
    #[must_use]
    pub fn settled(&self) -> bool {
        self.converged || self.refined_converged
    }
}

/// Who governs a bridge and what the inventory asks of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Jurisdiction {
    /// Governing rule sets (code ids).
    pub governing_rule_sets: Vec<String>,
    /// Informative rule sets (code ids).
    pub informative_rule_sets: Vec<String>,
    /// Comfort level asked (`None`: none; comfort rules do not govern).
    pub comfort_level: Option<String>,
    /// Comfort and environmental choices.
    pub policy: Policy,
    /// What environmental criteria are applied to, when they govern.
    pub environmental_receptor_basis: Option<String>,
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
    /// Which rule sets govern, which are informative, comfort and environmental choices.
    pub jurisdiction: Jurisdiction,
    /// First three natural frequencies of the bare span, Hz.
    pub frequencies_hz: Vec<f64>,
    /// Exact maximum static midspan deflection of the train, m (per track class).
    pub static_midspan_displacement_m: BTreeMap<String, f64>,
    /// Predicted resonance speeds inside the swept range.
    pub predicted_resonances: Vec<PredictedResonance>,
    /// Observed peaks.
    pub observed_resonances: Vec<ObservedResonance>,
    /// Maximum over the sweep of each metric (credible runs only).
    pub maxima: BTreeMap<String, Maximum>,
    /// Every run, in order track → speed → seed (grid and bisection speeds).
    pub runs: Vec<RunResult>,
    /// Verdicts and characteristic values at every assessed speed, ascending.
    pub speeds: Vec<SpeedVerdicts>,
    /// Highest assessed speed up to which every speed passes (m/s; `None`: the lowest fails).
    pub limit_speed_m_per_s: Option<f64>,
    /// The same in km/h.
    pub limit_speed_kmh: Option<f64>,
    /// The limit is known to this, km/h: the gap to the first non-passing assessed speed
    /// (`0`: exact, the edge of a validity range; `None`: no speed above it was assessed).
    pub limit_resolution_kmh: Option<f64>,
    /// What set the limit.
    pub permissible_speed_limited_by: LimitedBy,
    /// Permissible line speed: the limit speed over the margin factor, m/s.
    pub permissible_speed_m_per_s: Option<f64>,
    /// The same in km/h.
    pub permissible_speed_kmh: Option<f64>,
    /// The governing case (value, limit, clause, speed, track, seed; ties).
    pub governing: Option<Governing>,
    /// The verdict at the proposed speed.
    pub at_proposed_speed: SpeedVerdict,
    /// The verdict at the current speed, where the bridge states one.
    pub at_current_speed: Option<SpeedVerdict>,
    /// `pass`, `fail` or `out_of_scope` at the proposed speed.
    pub verdict: Verdict,
    /// Decisions beside the verdict: each informative rule set, and the comfort and
    /// environmental rules where they do not govern.
    pub side_by_side: Vec<SideDecision>,
    /// Screening rules of the governing sets at the proposed speed.
    pub screening: Vec<ScreeningNote>,
    /// The solution check of the governing and proposed-speed cases (empty when
    /// `[assessment] solution_check = false` or nothing numerical governs).
    pub solution_check: Vec<SolutionCheck>,
    /// The upgrade delta, where the bridge states a current speed: the verdicts at the current
    /// and the proposed speed and the governing rules that flip between them
    /// ([`crate::compliance::upgrade`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub upgrade: Option<UpgradeDelta>,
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
    /// Resonance refinement and bisection on.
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
    /// How each quantity is reduced over the seeds.
    pub seed_statistic: SeedStatistic,
    /// The inventory's governing rule sets (code ids; bridges may override).
    pub governing_rule_sets: Vec<String>,
    /// The inventory's informative rule sets (code ids; bridges may override).
    pub informative_rule_sets: Vec<String>,
    /// The rule sets the inventory's `[assessment]` (or the command line) names, governing
    /// and informative, as code ids in table order (bridges may name their own).
    pub rule_sets: Vec<String>,
    /// Speed margin factor on the line speed.
    pub speed_margin_factor: f64,
    /// Resolution of the bisected limit, km/h.
    pub speed_resolution_kmh: f64,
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
    /// Bridges that pass at their proposed speed.
    pub bridges_passed: usize,
    /// Bridges that fail at their proposed speed.
    pub bridges_failed: usize,
    /// Bridges whose proposed speed cannot be certified by their governing rules.
    pub bridges_out_of_scope: usize,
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
        self.bridges_failed == 0 && self.bridges_out_of_scope == 0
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
             sperling_wz,iso2631_wk_level_db,gb10070_vlz_db,fta_max_vdb,min_contact_force_n,\
             max_deck_displacement_m,wheel_unloading_ratio"
        )?;
        let f = |v: Option<f64>| v.map_or_else(String::new, |x| format!("{x:.6e}"));
        for r in &b.runs {
            let m = r.metrics.as_ref();
            writeln!(
                w,
                "{},{:.3},{:.2},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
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
                f(m.and_then(|m| m.iso2631_wk_level_db)),
                f(m.map(|m| m.gb10070_vlz_db)),
                f(m.map(|m| m.fta_max_vdb)),
                f(r.min_contact_force_n),
                f(m.map(|m| m.max_deck_displacement_m)),
                f(m.map(|m| m.wheel_unloading_ratio)),
            )?;
        }
        Ok(())
    }
}

impl BridgeResult {
    /// The speed the bridge can take, km/h: its permissible speed rounded down to 0.1 km/h
    /// (within 1e-9 relative, so that a permissible speed that is 0.1-km/h round up to float
    /// noise keeps its value), so that the written speed is never above it.
    #[must_use]
    pub fn speed_it_can_take_kmh(&self) -> Option<f64> {
        self.permissible_speed_kmh
            .map(|v| (v * 10.0 * (1.0 + 1e-9)).floor() / 10.0)
    }

    /// What the upgrade needs ([`UpgradeAction::of`] on this bridge's verdicts at the proposed
    /// and the current speed and its permissible speed).
    #[must_use]
    pub fn upgrade_action(&self) -> UpgradeAction {
        UpgradeAction::of(
            self.verdict,
            self.at_current_speed.as_ref().map(|c| c.verdict),
            self.permissible_speed_m_per_s,
        )
    }
}

impl AssessResults {
    /// Writes `upgrade.csv`: one row per bridge that does not pass at its proposed speed — the
    /// bridges that need a speed restriction or an intervention for the upgrade
    /// ([`UpgradeAction`]) — with the speed each can take (its permissible speed, rounded
    /// down to 0.1 km/h so that the written speed is never above it), what limits it and the
    /// governing rules that flip between the current and the proposed speed
    /// (`rule@km/h:fail|out_of_scope`, `;`-separated). The header is written even when no
    /// bridge needs anything.
    ///
    /// # Errors
    /// Any error of the writer.
    pub fn write_upgrade_csv(&self, w: &mut impl Write) -> std::io::Result<()> {
        let mut out = csv::Writer::from_writer(w);
        out.write_record([
            "bridge_id",
            "name",
            "line",
            "chainage_km",
            "span_m",
            "current_speed_kmh",
            "proposed_speed_kmh",
            "verdict_at_current",
            "verdict_at_proposed",
            "action",
            "speed_it_can_take_kmh",
            "limited_by",
            "governing_rule_id",
            "governing_clause",
            "governing_speed_kmh",
            "flips",
        ])?;
        let kmh = |v: Option<f64>| v.map_or_else(String::new, |x| format!("{x:.1}"));
        for b in self.bridges.iter().filter(|b| b.verdict != Verdict::Pass) {
            let action = b.upgrade_action();
            let flips: Vec<String> = b
                .upgrade
                .iter()
                .flat_map(|u| &u.flips)
                .map(|f| {
                    format!(
                        "{}@{:.1}:{}",
                        f.rule_id,
                        f.speed_kmh,
                        match f.flip {
                            upgrade::FlipKind::Fail => "fail",
                            upgrade::FlipKind::OutOfScope => "out_of_scope",
                        }
                    )
                })
                .collect();
            out.write_record([
                b.id.clone(),
                b.name.clone().unwrap_or_default(),
                b.line.clone().unwrap_or_default(),
                b.chainage_km
                    .map_or_else(String::new, |c| format!("{c:.3}")),
                format!("{:.2}", b.span_m),
                kmh(b.current_speed_kmh),
                format!("{:.1}", b.proposed_speed_kmh),
                b.at_current_speed
                    .as_ref()
                    .map_or_else(String::new, |c| c.verdict.word().to_string()),
                b.verdict.word().to_string(),
                action.word().to_string(),
                kmh(b.speed_it_can_take_kmh()),
                match b.permissible_speed_limited_by {
                    LimitedBy::Failure => "failure",
                    LimitedBy::Validity => "validity",
                    LimitedBy::EndOfSweep => "end_of_sweep",
                }
                .to_string(),
                b.governing
                    .as_ref()
                    .map_or_else(String::new, |g| g.rule.rule_id.clone()),
                b.governing
                    .as_ref()
                    .map_or_else(String::new, |g| g.rule.clause.clone()),
                b.governing
                    .as_ref()
                    .map_or_else(String::new, |g| format!("{:.1}", g.speed_kmh)),
                flips.join(";"),
            ])?;
        }
        out.flush()
    }
}

fn model_of(name: &str) -> VehicleModel {
    match name {
        "moving-force" => VehicleModel::MovingForce,
        "sprung-mass" => VehicleModel::SprungMass,
        _ => VehicleModel::Coach,
    }
}

/// The speeds assessed for one bridge before bisection: grid ∪ `extra` (proposed, margin and
/// current speeds) ∪ refinement (see the module docs), ascending, rounded to 1 mm/s
/// ([`compliance::quantise`]) and de-duplicated.
#[must_use]
pub fn speed_list(
    grid: (f64, f64, f64),
    extra: &[f64],
    predicted: &[f64],
    refine: bool,
) -> Vec<f64> {
    let (lo, hi, step) = grid;
    let mut v = Vec::new();
    let n = ((hi - lo) / step + 1e-9).floor() as usize;
    for i in 0..=n {
        v.push(lo + step * i as f64);
    }
    v.extend_from_slice(extra);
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
    let mut v: Vec<f64> = v.into_iter().map(compliance::quantise).collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// What every run of a sweep shares: the train and vehicle model, the speed grid, the track
/// classes, the integrator and the seeds — resolved once from the inventory and the overrides,
/// so that [`assess`] and [`rerun`] cannot disagree about any of them.
struct SweepPlan<'i> {
    train: &'i crate::model::Train,
    model: VehicleModel,
    grid: (f64, f64, f64),
    /// Resonance refinement and bisection: the inventory's, unless `--no-refinement`.
    refine: bool,
    tracks: Vec<String>,
    /// The integrator with the inventory's `dt_s`, the upper bound of every run's step.
    newmark: Newmark,
    /// `[analysis] time_step = "fixed"`: every run at `newmark.dt_s`.
    fixed_dt: bool,
    /// Shortest irregularity wavelength (None: smooth rail), m.
    lambda_min_m: Option<f64>,
    seeds: Vec<Option<u64>>,
    statistic: SeedStatistic,
    axles: Vec<crate::model::Axle>,
    lc: f64,
    consist: Option<Consist>,
}

impl<'i> SweepPlan<'i> {
    fn new(inv: &'i Inventory, overrides: &Overrides) -> Result<Self> {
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
        let newmark = Newmark::from_analysis(&inv.analysis);
        newmark.validate()?;
        let seeds: Vec<Option<u64>> = match sw.irregularity_class {
            Some(_) => sw.seeds.iter().copied().map(Some).collect(),
            None => vec![None],
        };
        let statistic = inv.assessment.seed_statistic;
        if sw.irregularity_class.is_some() && seeds.len() < statistic.min_samples() {
            return Err(Error::Usage(format!(
                "{}: [assessment] seed_statistic = {:?} needs at least {} irregularity seeds, \
                 [sweep] seeds gives {} (ask for more seeds, e.g. seeds = 10, or another \
                 statistic, e.g. seed_statistic = \"max\")",
                inv.path.display(),
                statistic.word(),
                statistic.min_samples(),
                seeds.len()
            )));
        }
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
            newmark,
            fixed_dt: inv.analysis.fixed_time_step,
            lambda_min_m: sw
                .irregularity_class
                .map(|_| IrregularityConfig::default().min_wavelength_m),
            seeds,
            statistic,
            axles: train.layout(&inv.vehicles).axles,
            lc: train.characteristic_length_m(&inv.vehicles),
            consist,
        })
    }

    /// The top speed any run on bridge `b` can have, m/s: the grid's, or a proposed, current
    /// or margin speed above it (see [`speed_list`]; bisection stays inside the grid). Its
    /// lead-in is the longest, so the bridge's irregularity profiles are generated to cover it
    /// ([`crate::simulate::profile_extent`]); a function of the inputs alone, so that a re-run
    /// generates the sweep's profile bit for bit.
    fn top_speed_m_per_s(&self, inv: &Inventory, b: &Bridge) -> f64 {
        let margin = inv.assessment.speed_margin_factor.max(1.0);
        let proposed = b.proposed_speed_kmh.or(inv.sweep.proposed_speed_kmh);
        [proposed, b.current_speed_kmh]
            .into_iter()
            .flatten()
            .map(|kmh| kmh / 3.6 * margin)
            .fold(self.grid.1, f64::max)
    }

    /// Natural frequencies, predicted resonances, the jurisdiction and the speeds to assess
    /// for one bridge.
    fn bridge_plan<'b>(
        &self,
        inv: &Inventory,
        codes: &'b Codes,
        overrides: &Overrides,
        b: &'b Bridge,
    ) -> Result<BridgePlan<'b>> {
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
        let jurisdiction = jurisdiction(inv, codes, overrides, b)?;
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
        let margin = inv.assessment.speed_margin_factor;
        let proposed = proposed_kmh / 3.6;
        let current = b.current_speed_kmh.map(|k| k / 3.6);
        let mut extra = vec![proposed, proposed * margin];
        if let Some(c) = current {
            extra.extend([c, c * margin]);
        }
        let speeds = speed_list(grid, &extra, &pv, self.refine);
        let rules = rules_of(codes, &jurisdiction);
        let f_cut_hz = crate::signal::deck::cutoff_hz(f1, Some(freqs[2]))?;
        Ok(BridgePlan {
            bridge: b,
            f_cut_hz,
            freqs,
            proposed_m_per_s: proposed,
            current_m_per_s: current,
            predicted,
            speeds,
            jurisdiction,
            rules,
            margin,
            resolution_m_per_s: inv.assessment.speed_resolution_kmh / 3.6,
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
        b: &Bridge,
        s: &Structure,
        seed: Option<u64>,
    ) -> Result<Option<Irregularity>> {
        match (inv.sweep.irregularity_class, seed) {
            (Some(class), Some(seed)) => {
                let cfg = IrregularityConfig {
                    fra_class: class,
                    seed,
                    ..IrregularityConfig::default()
                };
                Ok(Some(crate::simulate::irregularity(
                    &cfg,
                    s,
                    self.axle_spread_m(),
                    self.top_speed_m_per_s(inv, b),
                )?))
            }
            _ => Ok(None),
        }
    }

    /// The time-step divisor k of a run at `v` on a bridge with deck cut-off `f_cut_hz`
    /// ([`crate::solver::time_step_for`]; 1 with a fixed step).
    fn step_divisor(&self, f_cut_hz: f64, v: f64) -> u32 {
        if self.fixed_dt {
            1
        } else {
            crate::solver::time_step_for(self.newmark.dt_s, f_cut_hz, v, self.lambda_min_m).1
        }
    }

    /// The coupled system of `consist` on `s` with the step `dt_max / k`, its train starting
    /// on the irregularity's lead-in when the sweep has one.
    fn system<'s>(
        &self,
        s: &'s Structure,
        consist: &'s Consist,
        k: u32,
    ) -> Result<CoupledSystem<'s>> {
        let sys = CoupledSystem::new(s, consist, self.newmark_k(k))?;
        Ok(if self.lambda_min_m.is_some() {
            sys.with_irregularity_lead_in()
        } else {
            sys
        })
    }

    /// The integrator with the step `dt_max / k`.
    fn newmark_k(&self, k: u32) -> Newmark {
        Newmark {
            dt_s: self.newmark.dt_s / f64::from(k),
            ..self.newmark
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
        profile: Option<&Irregularity>,
        track: &str,
        v: f64,
        seed: Option<u64>,
        d_sta: f64,
        freqs: &[f64],
        histories: Histories,
        k: u32,
    ) -> (RunResult, Option<CoupledResponse>) {
        let resp: Result<CoupledResponse> = match sys {
            Some(sys) => match profile {
                Some(prof) => sys.run_keeping(v, &windowed(s, prof, v), histories),
                None => sys.run_keeping(v, &Smooth, histories),
            },
            None => moving_force::run(s, &self.axles, v, &self.newmark_k(k)),
        };
        let mut row = run_result(track, v, seed, &resp, d_sta, freqs);
        row.dt_s = self.newmark_k(k).dt_s;
        (row, resp.ok())
    }
}

/// The governing and informative rule sets of a bridge, resolved against the loaded tables.
fn jurisdiction(inv: &Inventory, codes: &Codes, o: &Overrides, b: &Bridge) -> Result<Jurisdiction> {
    let a = &inv.assessment;
    let file = inv.path.display();
    let (governing, gkey) = match (&o.governing_rule_sets, &b.governing_rule_sets) {
        (Some(g), _) => (g.clone(), "--governing-rule-sets".to_string()),
        (None, Some(g)) => (g.clone(), format!("bridge {:?} governing_rule_sets", b.id)),
        (None, None) => (
            a.governing_rule_sets.clone(),
            "[assessment] governing_rule_sets".to_string(),
        ),
    };
    if governing.is_empty() {
        return Err(Error::Usage(format!(
            "{file}: {gkey}: no governing rule sets are named (bridge {:?}); an assessment \
             states which codes govern (e.g. governing_rule_sets = [\"RDSO\", \"EN1990-A2\"]) \
             and which are shown for comparison only (informative_rule_sets); loaded: {}",
            b.id,
            codes.ids_text()
        )));
    }
    let informative = match (&o.informative_rule_sets, &b.informative_rule_sets) {
        (Some(i), _) => i.clone(),
        (None, Some(i)) => i.clone(),
        (None, None) => a.informative_rule_sets.clone(),
    };
    let resolve = |ids: &[String], key: &str| -> Result<Vec<String>> {
        let refs: Vec<&str> = ids.iter().map(String::as_str).collect();
        let sets = codes
            .select(&refs)
            .map_err(|e| Error::Usage(format!("{file}: {key}: {e}")))?;
        Ok(sets.iter().map(|s| s.code.id.clone()).collect())
    };
    let governing = resolve(&governing, &gkey)?;
    let informative: Vec<String> = resolve(&informative, "informative_rule_sets")?
        .into_iter()
        .filter(|i| !governing.contains(i))
        .collect();
    let comfort_level = b
        .site
        .comfort_level
        .clone()
        .or_else(|| a.comfort_level.clone());
    Ok(Jurisdiction {
        governing_rule_sets: governing,
        informative_rule_sets: informative,
        policy: Policy {
            comfort_governs: comfort_level.is_some(),
            environmental_governs: a.environmental_governs,
        },
        comfort_level,
        environmental_receptor_basis: a.environmental_receptor_basis.clone(),
    })
}

/// Every rule of the governing and informative sets of a jurisdiction, in table order, with
/// its role.
fn rules_of<'c>(codes: &'c Codes, jurisdiction: &Jurisdiction) -> Vec<(&'c Rule, Role)> {
    codes
        .sets
        .iter()
        .filter_map(|s| {
            let id = &s.code.id;
            if jurisdiction.governing_rule_sets.contains(id) {
                Some((s, Role::Governing))
            } else if jurisdiction.informative_rule_sets.contains(id) {
                Some((s, Role::Informative))
            } else {
                None
            }
        })
        .flat_map(|(s, role)| s.rules.iter().map(move |r| (r, role)))
        .collect()
}

/// One bridge's share of the sweep.
struct BridgePlan<'b> {
    bridge: &'b Bridge,
    freqs: Vec<f64>,
    /// The EN 1990 A2 deck filter's cut-off, max(30 Hz, 1.5·f1, f3), Hz (the time-step rule).
    f_cut_hz: f64,
    proposed_m_per_s: f64,
    current_m_per_s: Option<f64>,
    predicted: Vec<PredictedResonance>,
    /// The speeds before bisection.
    speeds: Vec<f64>,
    jurisdiction: Jurisdiction,
    /// Every rule of the bridge's governing and informative sets, table order, with its role.
    rules: Vec<(&'b Rule, Role)>,
    margin: f64,
    resolution_m_per_s: f64,
}

impl BridgePlan<'_> {
    /// Whether a verdict counts for the bridge's main decision.
    fn governs(v: &RuleVerdict) -> bool {
        v.governs
    }
}

/// Runs the assessment. `progress` is called (from any thread) after every finished run with
/// the number of runs done and the total known so far (bisection adds runs as it goes).
///
/// # Errors
/// Unknown ids in the sweep or overrides, no governing rule set, a missing proposed speed,
/// invalid settings, or a failure building a structure. A single run that diverges is a result,
/// not an error.
pub fn assess(
    inv: &Inventory,
    codes: &Codes,
    overrides: &Overrides,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<AssessResults> {
    let sw = &inv.sweep;
    let plan = SweepPlan::new(inv, overrides)?;
    let tracks = &plan.tracks;
    let seeds = &plan.seeds;
    let plans = inv
        .bridges
        .iter()
        .map(|b| plan.bridge_plan(inv, codes, overrides, b))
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
    let statics: Vec<Vec<f64>> = per_pair(&pairs, rows, per_row, |bi, ti| {
        static_ref::max_static_midspan(&structures[bi][ti], &plan.axles).map(|x| x.0)
    })?;
    let keys: Vec<(usize, usize, u64)> = pairs
        .iter()
        .flat_map(|&(bi, ti)| seeds.iter().flatten().map(move |&k| (bi, ti, k)))
        .collect();
    let generated: Vec<Option<Irregularity>> = in_order(
        keys.par_iter()
            .map(|&(bi, ti, seed)| {
                plan.profile(inv, plans[bi].bridge, &structures[bi][ti], Some(seed))
            })
            .collect(),
    )?;
    let profiles: BTreeMap<(usize, usize, u64), Irregularity> = keys
        .into_iter()
        .zip(generated)
        .filter_map(|(k, p)| p.map(|p| (k, p)))
        .collect();

    // Coupled systems per (bridge, track, time-step divisor), built as the speeds ask for them
    // (one banded factorisation and receptance table each, shared by all their runs).
    let mut systems: BTreeMap<(usize, usize, u32), CoupledSystem<'_>> = BTreeMap::new();
    let build_systems = |points: &[(usize, f64)], systems: &mut BTreeMap<_, _>| -> Result<()> {
        let Some(consist) = plan.consist.as_ref() else {
            return Ok(());
        };
        let mut keys: Vec<(usize, usize, u32)> = points
            .iter()
            .flat_map(|&(bi, v)| {
                let k = plan.step_divisor(plans[bi].f_cut_hz, v);
                (0..tracks.len()).map(move |ti| (bi, ti, k))
            })
            .filter(|key| !systems.contains_key(key))
            .collect();
        keys.sort_unstable();
        keys.dedup();
        let built = in_order(
            keys.par_iter()
                .map(|&(bi, ti, k)| plan.system(&structures[bi][ti], consist, k))
                .collect(),
        )?;
        systems.extend(keys.into_iter().zip(built));
        Ok(())
    };

    // Runs every track and seed at the given (bridge, speed) points, in parallel, longest
    // first; results in a fixed order whatever the thread count.
    let done = std::sync::atomic::AtomicUsize::new(0);
    let total = std::sync::atomic::AtomicUsize::new(0);
    let axle_spread_m = plan.axle_spread_m();
    let run_points = |points: &[(usize, f64)],
                      systems: &BTreeMap<(usize, usize, u32), CoupledSystem>|
     -> Vec<(usize, RunResult)> {
        let mut jobs = Vec::new();
        for &(bi, v) in points {
            let k = plan.step_divisor(plans[bi].f_cut_hz, v);
            for ti in 0..tracks.len() {
                for ki in 0..seeds.len() {
                    jobs.push((bi, v, ti, ki, k));
                }
            }
        }
        total.fetch_add(jobs.len(), std::sync::atomic::Ordering::Relaxed);
        // Longest first: the runs differ 55:1 in length (2 to 110 m/s), and a long run started
        // last keeps one thread busy while the others idle. The threads take the runs one at a
        // time from this order (`par_bridge`); the results go back to job order, so the order
        // of work changes no output.
        let order = longest_first(&jobs, |&(bi, v, ti, _, k)| {
            run_cost(
                &structures[bi][ti],
                axle_spread_m,
                v,
                plan.newmark_k(k).dt_s,
            )
        });
        let mut out: Vec<(usize, (usize, RunResult))> = order
            .into_iter()
            .par_bridge()
            .map(|j| {
                let (bi, v, ti, ki, k) = jobs[j];
                let seed = seeds[ki];
                let (row, _) = plan.run(
                    &structures[bi][ti],
                    systems.get(&(bi, ti, k)),
                    seed.and_then(|k| profiles.get(&(bi, ti, k))),
                    &tracks[ti],
                    v,
                    seed,
                    statics[bi][ti],
                    &plans[bi].freqs,
                    Histories::Metrics,
                    k,
                );
                let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                progress(n, total.load(std::sync::atomic::Ordering::Relaxed));
                (j, (bi, row))
            })
            .collect();
        out.sort_unstable_by_key(|&(j, _)| j);
        out.into_iter().map(|(_, r)| r).collect()
    };

    // The grid, then bisection rounds until every bridge's limit is resolved.
    let mut runs: Vec<Vec<RunResult>> = vec![Vec::new(); plans.len()];
    let mut tables: Vec<Vec<SpeedVerdicts>> = vec![Vec::new(); plans.len()];
    let mut points: Vec<(usize, f64)> = plans
        .iter()
        .enumerate()
        .flat_map(|(bi, p)| p.speeds.iter().map(move |&v| (bi, v)))
        .collect();
    for round in 0..=MAX_BISECTION_ROUNDS {
        if points.is_empty() {
            break;
        }
        build_systems(&points, &mut systems)?;
        for (bi, row) in run_points(&points, &systems) {
            runs[bi].push(row);
        }
        for &(bi, v) in &points {
            let at: Vec<&RunResult> = runs[bi].iter().filter(|r| r.speed_m_per_s == v).collect();
            let sv = verdicts_at(&plans[bi], v, &at, tracks, plan.statistic)?;
            let pos = tables[bi].partition_point(|s| s.speed_m_per_s < v);
            tables[bi].insert(pos, sv);
        }
        if !plan.refine || round == MAX_BISECTION_ROUNDS {
            break;
        }
        points = plans
            .iter()
            .enumerate()
            .filter_map(|(bi, p)| {
                let d = compliance::decide(&tables[bi], &BridgePlan::governs, p.margin);
                compliance::next_probe(&d, &tables[bi], p.resolution_m_per_s).map(|v| (bi, v))
            })
            .collect();
    }

    // The solution check of every governing number: the case re-run with dt/2 and h/2, and
    // where a refinement moved it beyond the tolerance, once more in that direction (dt/4,
    // h/4), so that the value the verdict then uses is itself shown converged (or flagged).
    let mut checks: Vec<Vec<SolutionCheck>> = vec![Vec::new(); plans.len()];
    if inv.assessment.solution_check && !overrides.no_refinement {
        // Rounds: a refined value can move the governing case to another speed or track,
        // whose number then sets the verdict; that case is checked in the next round, until
        // every bridge's governing and proposed-speed cases have been checked (at most
        // MAX_CHECK_ROUNDS rounds).
        let checked = |bi: usize, v: f64, ti: usize, q: Quantity, checks: &[Vec<SolutionCheck>]| {
            checks[bi]
                .iter()
                .any(|c| c.speed_m_per_s == v && c.track == tracks[ti] && c.quantity == q)
        };
        for _round in 0..crate::bounds::MAX_CHECK_ROUNDS {
            let cases: Vec<(usize, String, f64, usize, Quantity)> = plans
                .iter()
                .enumerate()
                .flat_map(|(bi, p)| {
                    check_cases(p, &tables[bi], tracks, codes)
                        .into_iter()
                        .map(move |(label, v, ti, q)| (bi, label, v, ti, q))
                })
                .filter(|&(bi, _, v, ti, q)| !checked(bi, v, ti, q, &checks))
                .collect();
            if cases.is_empty() {
                break;
            }
            let tol = inv.assessment.solution_check_tolerance;
            // Runs one level of refinements: (case, refinement) pairs, every seed; returns the
            // result rows per pair, seeds in order.
            let run_level = |pairs: &[(usize, Refinement)]| -> Result<Vec<Vec<RunResult>>> {
                // The refined structures (h/2^n) of the pairs' bridges and tracks.
                let mut fine_keys: Vec<(usize, usize, u32)> = pairs
                    .iter()
                    .filter(|(_, r)| r.h_halvings > 0)
                    .map(|&(ci, r)| (cases[ci].0, cases[ci].3, r.h_halvings))
                    .collect();
                fine_keys.sort_unstable();
                fine_keys.dedup();
                let fine_structures: BTreeMap<(usize, usize, u32), Structure> = fine_keys
                    .iter()
                    .copied()
                    .zip(in_order(
                        fine_keys
                            .par_iter()
                            .map(|&(bi, ti, n)| {
                                let b = plans[bi].bridge;
                                let fine = Bridge {
                                    element_length_m: b.element_length_m / f64::from(1u32 << n),
                                    ..b.clone()
                                };
                                plan.structure(inv, &fine, &tracks[ti])
                            })
                            .collect(),
                    )?)
                    .collect();
                let fine_statics: BTreeMap<(usize, usize, u32), f64> = fine_keys
                    .iter()
                    .copied()
                    .zip(in_order(
                        fine_keys
                            .par_iter()
                            .map(|key| {
                                static_ref::max_static_midspan(&fine_structures[key], &plan.axles)
                                    .map(|x| x.0)
                            })
                            .collect(),
                    )?)
                    .collect();
                // Jobs (pair, seed, divisor): dt/2^n on the assessed structures, the assessed
                // step on the fine ones.
                let mut jobs: Vec<(usize, usize, u32)> = Vec::new();
                for (pi, &(ci, r)) in pairs.iter().enumerate() {
                    let (bi, v) = (cases[ci].0, cases[ci].2);
                    let k = plan.step_divisor(plans[bi].f_cut_hz, v) << r.dt_halvings;
                    for ki in 0..seeds.len() {
                        jobs.push((pi, ki, k));
                    }
                }
                let key_of = |j: &(usize, usize, u32)| {
                    let (ci, r) = pairs[j.0];
                    (cases[ci].0, cases[ci].3, r.h_halvings, j.2)
                };
                let mut keys_dt: Vec<(usize, usize, u32)> = jobs
                    .iter()
                    .map(key_of)
                    .filter(|key| key.2 == 0)
                    .map(|(bi, ti, _, k)| (bi, ti, k))
                    .filter(|key| !systems.contains_key(key))
                    .collect();
                keys_dt.sort_unstable();
                keys_dt.dedup();
                let mut keys_h: Vec<(usize, usize, u32, u32)> =
                    jobs.iter().map(key_of).filter(|key| key.2 > 0).collect();
                keys_h.sort_unstable();
                keys_h.dedup();
                let mut fine_systems: BTreeMap<(usize, usize, u32, u32), CoupledSystem<'_>> =
                    BTreeMap::new();
                let mut dt_systems: BTreeMap<(usize, usize, u32), CoupledSystem<'_>> =
                    BTreeMap::new();
                if let Some(consist) = plan.consist.as_ref() {
                    let built = in_order(
                        keys_dt
                            .par_iter()
                            .map(|&(bi, ti, k)| plan.system(&structures[bi][ti], consist, k))
                            .collect(),
                    )?;
                    dt_systems.extend(keys_dt.iter().copied().zip(built));
                    let built = in_order(
                        keys_h
                            .par_iter()
                            .map(|&(bi, ti, n, k)| {
                                plan.system(&fine_structures[&(bi, ti, n)], consist, k)
                            })
                            .collect(),
                    )?;
                    fine_systems.extend(keys_h.iter().copied().zip(built));
                }
                total.fetch_add(jobs.len(), std::sync::atomic::Ordering::Relaxed);
                let order = longest_first(&jobs, |j| {
                    let (bi, ti, n, k) = key_of(j);
                    let s = if n > 0 {
                        &fine_structures[&(bi, ti, n)]
                    } else {
                        &structures[bi][ti]
                    };
                    run_cost(
                        s,
                        axle_spread_m,
                        cases[pairs[j.0].0].2,
                        plan.newmark_k(k).dt_s,
                    )
                });
                let mut rows: Vec<(usize, RunResult)> = order
                    .into_iter()
                    .par_bridge()
                    .map(|j| {
                        let job = jobs[j];
                        let (bi, ti, n, k) = key_of(&job);
                        let v = cases[pairs[job.0].0].2;
                        let seed = seeds[job.1];
                        let (s, sys, d_sta) = if n > 0 {
                            (
                                &fine_structures[&(bi, ti, n)],
                                fine_systems.get(&(bi, ti, n, k)),
                                fine_statics[&(bi, ti, n)],
                            )
                        } else {
                            (
                                &structures[bi][ti],
                                systems
                                    .get(&(bi, ti, k))
                                    .or_else(|| dt_systems.get(&(bi, ti, k))),
                                statics[bi][ti],
                            )
                        };
                        let (row, _) = plan.run(
                            s,
                            sys,
                            seed.and_then(|k| profiles.get(&(bi, ti, k))),
                            &tracks[ti],
                            v,
                            seed,
                            d_sta,
                            &plans[bi].freqs,
                            Histories::Metrics,
                            k,
                        );
                        let done_now = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                        progress(done_now, total.load(std::sync::atomic::Ordering::Relaxed));
                        (j, row)
                    })
                    .collect();
                rows.sort_unstable_by_key(|&(j, _)| j);
                let mut per_pair = vec![Vec::new(); pairs.len()];
                for (j, row) in rows {
                    per_pair[jobs[j].0].push(row);
                }
                Ok(per_pair)
            };
            let value_of = |ci: usize, rows: &[RunResult]| -> Option<f64> {
                let rs: Vec<&RunResult> = rows.iter().collect();
                characteristic_of(&rs, &tracks[cases[ci].3], cases[ci].4, plan.statistic)
            };
            let base_of = |ci: usize| -> Option<f64> {
                let (bi, _, v, ti, q) = &cases[ci];
                let rs: Vec<&RunResult> = runs[*bi]
                    .iter()
                    .filter(|r| r.speed_m_per_s == *v && r.track == tracks[*ti])
                    .collect();
                characteristic_of(&rs, &tracks[*ti], *q, plan.statistic)
            };
            let rel = |x: Option<f64>, from: Option<f64>| match (x, from) {
                (Some(x), Some(b)) => Some((x - b) / b.abs().max(f64::MIN_POSITIVE)),
                _ => None,
            };
            // Level 1: dt/2 and h/2 of every case.
            let first: Vec<(usize, Refinement)> = (0..cases.len())
                .flat_map(|ci| [(ci, Refinement::dt(1)), (ci, Refinement::h(1))])
                .collect();
            let first_rows = run_level(&first)?;
            // Level 2: dt/4 or h/4 where the level-1 change exceeds the tolerance.
            let beyond = |r: Option<f64>| r.is_some_and(|r| r.abs() > tol);
            let second: Vec<(usize, Refinement)> = first
                .iter()
                .zip(&first_rows)
                .filter(|((ci, _), rows)| beyond(rel(value_of(*ci, rows), base_of(*ci))))
                .map(|(&(ci, r), _)| (ci, r.finer()))
                .collect();
            let second_rows = run_level(&second)?;
            for (ci, (bi, label, v, ti, q)) in cases.iter().cloned().enumerate() {
                let p = &plans[bi];
                let track = &tracks[ti];
                let Some(base) = base_of(ci) else { continue };
                let rows_of = |pairs: &[(usize, Refinement)],
                               rows: &[Vec<RunResult>],
                               dt: bool|
                 -> Option<Vec<RunResult>> {
                    pairs
                        .iter()
                        .zip(rows)
                        .find(|((c, r), _)| *c == ci && (r.dt_halvings > 0) == dt)
                        .map(|(_, rows)| rows.clone())
                };
                let level = |dt: bool| {
                    let one = rows_of(&first, &first_rows, dt).unwrap_or_default();
                    let two = rows_of(&second, &second_rows, dt);
                    (one, two)
                };
                let ((dt1, dt2), (h1, h2)) = (level(true), level(false));
                let half_dt = value_of(ci, &dt1);
                let half_h = value_of(ci, &h1);
                let quarter_dt = dt2.as_deref().and_then(|r| value_of(ci, r));
                let quarter_h = h2.as_deref().and_then(|r| value_of(ci, r));
                let (rd, rh) = (rel(half_dt, Some(base)), rel(half_h, Some(base)));
                let (rd2, rh2) = (rel(quarter_dt, half_dt), rel(quarter_h, half_h));
                let within = |r: Option<f64>| r.is_none_or(|r| r.abs() <= tol);
                let converged = within(rd) && within(rh);
                // The direction that moved the value most, at its finest level.
                let (used, used_value) = if converged {
                    ("base", base)
                } else if rd.map_or(0.0, f64::abs) >= rh.map_or(0.0, f64::abs) {
                    match quarter_dt {
                        Some(x) => ("quarter_dt", x),
                        None => ("half_dt", half_dt.unwrap_or(base)),
                    }
                } else {
                    match quarter_h {
                        Some(x) => ("quarter_h", x),
                        None => ("half_h", half_h.unwrap_or(base)),
                    }
                };
                let refined_converged = converged
                    || ((within(rd) || (quarter_dt.is_some() && within(rd2)))
                        && (within(rh) || (quarter_h.is_some() && within(rh2))));
                let rebuild = !converged;
                let mut all_runs = dt1;
                all_runs.extend(h1);
                all_runs.extend(dt2.unwrap_or_default());
                all_runs.extend(h2.unwrap_or_default());
                checks[bi].push(SolutionCheck {
                    case: label,
                    speed_m_per_s: v,
                    track: track.clone(),
                    quantity: q,
                    dt_s: plan.newmark_k(plan.step_divisor(p.f_cut_hz, v)).dt_s,
                    element_length_m: p.bridge.element_length_m,
                    base,
                    half_dt,
                    half_h,
                    relative_change_dt: rd,
                    relative_change_h: rh,
                    quarter_dt,
                    quarter_h,
                    relative_change_dt_quarter: rd2,
                    relative_change_h_quarter: rh2,
                    tolerance: tol,
                    converged,
                    refined_converged,
                    used: used.to_string(),
                    used_value,
                    runs: all_runs,
                });
                if rebuild {
                    // The refined value replaces the assessed one at this speed and track,
                    // together with every other check's at this speed (of earlier rounds too,
                    // which a row rebuilt from the runs alone would undo).
                    let at: Vec<&RunResult> =
                        runs[bi].iter().filter(|r| r.speed_m_per_s == v).collect();
                    let irregular = at.iter().any(|r| r.seed.is_some());
                    let (mut quantities, spectrum) =
                        characteristic_values(&at, tracks, plan.statistic, irregular);
                    for c in &mut quantities {
                        let refined: Vec<(&str, f64)> = checks[bi]
                            .iter()
                            .filter(|x| x.speed_m_per_s == v && x.quantity == c.quantity)
                            .map(|x| (x.track.as_str(), x.used_value))
                            .collect();
                        if refined.is_empty() {
                            continue;
                        }
                        let per_track: Vec<(&str, Option<f64>)> = tracks
                            .iter()
                            .map(|t| {
                                let rs: Vec<&RunResult> =
                                    at.iter().copied().filter(|r| &r.track == t).collect();
                                (
                                    t.as_str(),
                                    characteristic_of(&rs, t, c.quantity, plan.statistic),
                                )
                            })
                            .collect();
                        if let Some((x, t)) = with_refined(&per_track, &refined) {
                            c.value = x;
                            c.track = t.to_string();
                        }
                    }
                    let row = evaluate_row(p, v, &at, quantities, spectrum)?;
                    if let Some(slot) = tables[bi].iter_mut().find(|s| s.speed_m_per_s == v) {
                        *slot = row;
                    }
                }
            }
        }
        // The labels as the final tables decide: a case checked in an earlier round that no
        // longer governs is `superseded` (its refined value stands; another case governs).
        for (bi, p) in plans.iter().enumerate() {
            let now = check_cases(p, &tables[bi], tracks, codes);
            for c in &mut checks[bi] {
                c.case = now
                    .iter()
                    .find(|(_, v, ti, q)| {
                        *v == c.speed_m_per_s && tracks[*ti] == c.track && *q == c.quantity
                    })
                    .map_or_else(|| "superseded".to_string(), |(label, ..)| label.clone());
            }
        }
    }

    let mut bridges = Vec::with_capacity(plans.len());
    for (bi, p) in plans.iter().enumerate() {
        let mut mine = std::mem::take(&mut runs[bi]);
        // Order track → speed → seed.
        mine.sort_by(|a, b| {
            let ti = |r: &RunResult| tracks.iter().position(|t| *t == r.track);
            let ki = |r: &RunResult| seeds.iter().position(|s| *s == r.seed);
            ti(a)
                .cmp(&ti(b))
                .then(a.speed_m_per_s.total_cmp(&b.speed_m_per_s))
                .then(ki(a).cmp(&ki(b)))
        });
        let statics_map: BTreeMap<String, f64> = tracks
            .iter()
            .cloned()
            .zip(statics[bi].iter().copied())
            .collect();
        let rows: Vec<(f64, Vec<CharacteristicValue>)> = std::mem::take(&mut tables[bi])
            .into_iter()
            .map(|s| (s.speed_m_per_s, s.quantities))
            .collect();
        bridges.push(bridge_decision(
            p,
            mine,
            rows,
            tracks,
            codes,
            statics_map,
            std::mem::take(&mut checks[bi]),
        )?);
    }
    let count = |v: Verdict| bridges.iter().filter(|b| b.verdict == v).count();
    // The inventory-level jurisdiction as run (bridges may override it; their own is in each
    // bridge's result), independent of which bridges a shard holds.
    let a = &inv.assessment;
    let listed: Vec<String> = overrides
        .governing_rule_sets
        .clone()
        .unwrap_or_else(|| a.governing_rule_sets.clone())
        .into_iter()
        .chain(
            overrides
                .informative_rule_sets
                .clone()
                .unwrap_or_else(|| a.informative_rule_sets.clone()),
        )
        .collect();
    let rule_sets: Vec<String> = codes
        .sets
        .iter()
        .filter(|s| {
            listed
                .iter()
                .any(|id| s.code.id == *id || s.file.file_stem().is_some_and(|f| f == id.as_str()))
        })
        .map(|s| s.code.id.clone())
        .collect();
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
            seed_statistic: plan.statistic,
            governing_rule_sets: overrides
                .governing_rule_sets
                .clone()
                .unwrap_or_else(|| a.governing_rule_sets.clone()),
            informative_rule_sets: overrides
                .informative_rule_sets
                .clone()
                .unwrap_or_else(|| a.informative_rule_sets.clone()),
            rule_sets,
            speed_margin_factor: a.speed_margin_factor,
            speed_resolution_kmh: a.speed_resolution_kmh,
            dt_s: plan.newmark.dt_s,
            newmark_beta: plan.newmark.beta,
            newmark_gamma: plan.newmark.gamma,
            approach_length_m: inv.analysis.approach_length_m,
        },
        bridges_passed: count(Verdict::Pass),
        bridges_failed: count(Verdict::Fail),
        bridges_out_of_scope: count(Verdict::OutOfScope),
        bridges,
        invalid_bridges: Vec::new(),
        manifest: None,
    })
}

/// A refinement of a run for the solution check: half the time step, half the element
/// length, or neither (the run as assessed).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Refinement {
    /// How often the run's time step is halved (1: dt/2, 2: dt/4).
    pub dt_halvings: u32,
    /// How often the bridge's element length is halved (the deck and, on the span, the rail).
    pub h_halvings: u32,
}

impl Refinement {
    /// The time step halved `n` times.
    #[must_use]
    pub fn dt(n: u32) -> Self {
        Self {
            dt_halvings: n,
            h_halvings: 0,
        }
    }

    /// The element length halved `n` times.
    #[must_use]
    pub fn h(n: u32) -> Self {
        Self {
            dt_halvings: 0,
            h_halvings: n,
        }
    }

    /// The next level in the same direction(s).
    #[must_use]
    pub fn finer(self) -> Self {
        Self {
            dt_halvings: self.dt_halvings + u32::from(self.dt_halvings > 0),
            h_halvings: self.h_halvings + u32::from(self.h_halvings > 0),
        }
    }
}

/// Re-runs one point of an assessment exactly as [`assess`] ran it (same structure, static
/// reference, irregularity profile, integrator and time step), returning its result row and,
/// when the run completed, its time histories. Used by `spancheck verify` to check a stored
/// result and by the reports for time histories.
///
/// # Errors
/// Unknown bridge or track ids, or any error [`assess`] would give for these inputs.
pub fn rerun(
    inv: &Inventory,
    overrides: &Overrides,
    bridge_id: &str,
    track: &str,
    speed_m_per_s: f64,
    seed: Option<u64>,
) -> Result<(RunResult, Option<CoupledResponse>)> {
    rerun_refined(
        inv,
        overrides,
        bridge_id,
        track,
        speed_m_per_s,
        seed,
        Refinement::default(),
    )
}

/// [`rerun`] with a [`Refinement`] (the solution check's runs).
///
/// # Errors
/// As [`rerun`].
pub fn rerun_refined(
    inv: &Inventory,
    overrides: &Overrides,
    bridge_id: &str,
    track: &str,
    speed_m_per_s: f64,
    seed: Option<u64>,
    refinement: Refinement,
) -> Result<(RunResult, Option<CoupledResponse>)> {
    let plan = SweepPlan::new(inv, overrides)?;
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
    let freqs = modes::bridge_modes(b, 3)?.frequencies_hz;
    let f_cut = crate::signal::deck::cutoff_hz(freqs[0], Some(freqs[2]))?;
    let k = plan.step_divisor(f_cut, speed_m_per_s) << refinement.dt_halvings;
    let fine;
    let b = if refinement.h_halvings > 0 {
        fine = Bridge {
            element_length_m: b.element_length_m / f64::from(1u32 << refinement.h_halvings),
            ..b.clone()
        };
        &fine
    } else {
        b
    };
    let s = plan.structure(inv, b, track)?;
    let sys = plan
        .consist
        .as_ref()
        .map(|c| plan.system(&s, c, k))
        .transpose()?;
    let d_sta = static_ref::max_static_midspan(&s, &plan.axles)?.0;
    let profile = plan.profile(inv, b, &s, seed)?;
    Ok(plan.run(
        &s,
        sys.as_ref(),
        profile.as_ref(),
        track,
        speed_m_per_s,
        seed,
        d_sta,
        &freqs,
        Histories::All,
        k,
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
    /// The EN 1990 A2 deck filter's cut-off, Hz (it sets the time-step divisor of each run,
    /// [`crate::solver::time_step_for`]).
    pub f_cut_hz: f64,
    /// The speeds that would be assessed before bisection (grid ∪ proposed ∪ margin ∪
    /// refinement), m/s.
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
    /// Time step, s: the inventory's `[analysis] dt_s`, the upper bound of every run's step.
    pub dt_s: f64,
    /// `[analysis] time_step = "fixed"`: every run at `dt_s` (else `dt_s / k`,
    /// [`crate::solver::time_step_for`]).
    pub fixed_dt: bool,
    /// Shortest irregularity wavelength (None: smooth rail), m.
    pub lambda_min_m: Option<f64>,
    /// Resonance refinement and bisection of the limit speed (up to
    /// [`MAX_BISECTION_ROUNDS`] probes per bridge).
    pub refine: bool,
    /// The solution check (dt/2 and h/2 re-runs of every seed of the checked cases).
    pub solution_check: bool,
    /// Per bridge, inventory order.
    pub bridges: Vec<BridgeOutline>,
}

/// The shape of the sweep [`assess`] would run for these inputs, without running it (modal
/// analysis and structure assembly only).
///
/// # Errors
/// As [`assess`] before its first run.
pub fn outline(inv: &Inventory, codes: &Codes, overrides: &Overrides) -> Result<SweepOutline> {
    let plan = SweepPlan::new(inv, overrides)?;
    let spread = plan.axle_spread_m();
    let bridges = inv
        .bridges
        .iter()
        .map(|b| {
            let bp = plan.bridge_plan(inv, codes, overrides, b)?;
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
                f_cut_hz: bp.f_cut_hz,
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
        fixed_dt: plan.fixed_dt,
        lambda_min_m: plan.lambda_min_m,
        refine: plan.refine,
        solution_check: inv.assessment.solution_check && !overrides.no_refinement,
        bridges,
    })
}

fn context(b: &Bridge, comfort_level: Option<&str>, v: f64, f1: f64) -> Result<Context> {
    let s = &b.site;
    let wrap = |e: crate::codes::ContextError| Error::Usage(format!("bridge {:?}: {e}", b.id));
    let mut c = Context::new()
        .with_span_m(b.span_m)
        .and_then(|c| c.with_speed_kmh(v * 3.6))
        .and_then(|c| c.with_f1_hz(f1))
        .and_then(|c| c.with_selector("track_type", &s.track_type))
        .and_then(|c| c.with_selector("track_maintenance", &s.track_maintenance))
        .map_err(wrap)?;
    if let Some(level) = comfort_level {
        c = c.with_selector("comfort_level", level).map_err(wrap)?;
    }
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
            c = c.with_selector(name, &v).map_err(wrap)?;
        }
    }
    if let Some(sg) = b.girder_spacing_m {
        c = c.with("S_girder_m", sg).map_err(wrap)?;
    }
    Ok(c)
}

/// The cases whose number the solution check re-computes: the governing case (a failure or
/// the closest approach at the end of the sweep; a validity limit has no number to check) and
/// the worst case up to margin × the proposed speed, as (label, speed, track index,
/// quantity); a lost contact is checked on the wheel-unloading ratio, a failed run not at all.
fn check_cases(
    p: &BridgePlan<'_>,
    table: &[SpeedVerdicts],
    tracks: &[String],
    codes: &Codes,
) -> Vec<(String, f64, usize, Quantity)> {
    let counts = BridgePlan::governs;
    let d = compliance::decide(table, &counts, p.margin);
    let worst = speed_verdict(p.proposed_m_per_s, &d, table, &counts, codes).worst;
    let mut out: Vec<(String, f64, usize, Quantity)> = Vec::new();
    let mut push = |label: &str, speed: f64, rule: &compliance::CaseRule| {
        let q = match (rule.quantity, rule.rule_id.as_str()) {
            (Some(q), _) => q,
            (None, CONTACT_CHECK) => Quantity::WheelUnloading,
            _ => return,
        };
        if q == Quantity::F1 || q.is_spectrum() {
            return;
        }
        let Some(ti) = rule
            .track
            .as_ref()
            .and_then(|t| tracks.iter().position(|x| x == t))
        else {
            return;
        };
        if !out.iter().any(|c| c.1 == speed && c.2 == ti && c.3 == q) {
            out.push((label.to_string(), speed, ti, q));
        }
    };
    if let Some(case) = d
        .governing
        .as_ref()
        .filter(|c| c.cause != LimitedBy::Validity)
    {
        if let Some(rule) = case.rules.first() {
            push("governing", case.speed_m_per_s, rule);
        }
    }
    if let Some(w) = worst {
        let rule = compliance::CaseRule {
            rule_id: w.rule.rule_id.clone(),
            rule_set: w.rule.rule_set.clone(),
            kind: w.rule.kind,
            quantity: w.rule.quantity,
            value: w.rule.value,
            limit: w.rule.limit,
            utilisation: w.rule.utilisation,
            track: w.rule.track.clone(),
            seed: w.rule.seed,
            reason: None,
            scope: None,
        };
        push("proposed", w.speed_m_per_s, &rule);
    }
    out
}

/// The largest value of a quantity over the track classes at one speed, and its track, where
/// the solution check has replaced some of them: `per_track` the assessed characteristic
/// values (track, value), `refined` the checked tracks' values used in the verdict. A checked
/// track counts with its refined value only, every other with its assessed one; on a tie the
/// refined value and then the earlier track win.
fn with_refined<'t>(
    per_track: &[(&'t str, Option<f64>)],
    refined: &[(&'t str, f64)],
) -> Option<(f64, &'t str)> {
    let checked = refined.iter().map(|&(t, x)| (x, t));
    let others = per_track
        .iter()
        .filter(|(t, _)| !refined.iter().any(|(r, _)| r == t))
        .filter_map(|&(t, x)| x.map(|x| (x, t)));
    checked
        .chain(others)
        .fold(None, |best: Option<(f64, &str)>, (x, t)| match best {
            Some(b) if b.0 >= x => Some(b),
            _ => Some((x, t)),
        })
}

/// The characteristic value of quantity `q` over the credible runs of one track class (as
/// [`characteristic_values`] takes it), or `None` without enough credible runs.
fn characteristic_of(
    runs: &[&RunResult],
    track: &str,
    q: Quantity,
    statistic: SeedStatistic,
) -> Option<f64> {
    let values: Vec<f64> = runs
        .iter()
        .filter(|r| r.credible() && r.track == track)
        .filter_map(|r| {
            scalars(r)
                .into_iter()
                .find(|(_, rq, _)| *rq == Some(q))
                .map(|(_, _, x)| x)
        })
        .collect();
    if values.is_empty() {
        return None;
    }
    if runs.iter().any(|r| r.seed.is_some()) {
        statistic.characteristic(&values).ok()
    } else {
        values.iter().copied().reduce(f64::max)
    }
}

/// The characteristic values of every quantity at one speed from its runs: per track class
/// the seed statistic over the credible runs, then the largest over the track classes; spectra
/// band by band (largest). A quantity none of whose runs is credible is absent.
fn characteristic_values(
    runs: &[&RunResult],
    tracks: &[String],
    statistic: SeedStatistic,
    irregular: bool,
) -> (Vec<CharacteristicValue>, Vec<(f64, f64)>) {
    let mut out: Vec<CharacteristicValue> = Vec::new();
    let mut quantities: Vec<Quantity> = Vec::new();
    for r in runs.iter().filter(|r| r.credible()) {
        for (_, q, _) in scalars(r) {
            if let Some(q) = q {
                if !quantities.contains(&q) {
                    quantities.push(q);
                }
            }
        }
    }
    quantities.sort();
    for q in quantities {
        let mut best: Option<CharacteristicValue> = None;
        for t in tracks {
            let samples: Vec<(f64, Option<u64>)> = runs
                .iter()
                .filter(|r| r.credible() && &r.track == t)
                .filter_map(|r| {
                    scalars(r)
                        .into_iter()
                        .find(|(_, rq, _)| *rq == Some(q))
                        .map(|(_, _, x)| (x, r.seed))
                })
                .collect();
            if samples.is_empty() {
                continue;
            }
            let values: Vec<f64> = samples.iter().map(|s| s.0).collect();
            // A smooth rail is one deterministic run: its value is the value. With seeds, a
            // track whose credible runs are too few for the statistic supplies no value.
            let value = if irregular {
                match statistic.characteristic(&values) {
                    Ok(v) => v,
                    Err(_) => continue,
                }
            } else {
                values.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            };
            let seed = samples
                .iter()
                .copied()
                .reduce(|a, b| if b.0 > a.0 { b } else { a })
                .and_then(|s| s.1);
            if best.as_ref().is_none_or(|b| value > b.value) {
                best = Some(CharacteristicValue {
                    quantity: q,
                    value,
                    track: t.clone(),
                    seed,
                    band: compliance::Band::of(&values),
                });
            }
        }
        out.extend(best);
    }
    (out, spectrum_of(runs))
}

/// The FTA third-octave spectrum at one speed: the largest level of each band over the
/// credible runs.
fn spectrum_of(runs: &[&RunResult]) -> Vec<(f64, f64)> {
    let mut spectrum: BTreeMap<u64, (f64, f64)> = BTreeMap::new();
    for m in runs
        .iter()
        .filter(|r| r.credible())
        .filter_map(|r| r.metrics.as_ref())
    {
        for &(f, l) in &m.fta_third_octave_vdb {
            let e = spectrum
                .entry(f.to_bits())
                .or_insert((f, f64::NEG_INFINITY));
            e.1 = e.1.max(l);
        }
    }
    spectrum.into_values().collect()
}

/// The verdict of every rule of the bridge's governing and informative sets at one speed, on
/// the characteristic values of its runs, and the built-in checks.
fn verdicts_at(
    p: &BridgePlan<'_>,
    v: f64,
    runs: &[&RunResult],
    tracks: &[String],
    statistic: SeedStatistic,
) -> Result<SpeedVerdicts> {
    let irregular = runs.iter().any(|r| r.seed.is_some());
    let (quantities, spectrum) = characteristic_values(runs, tracks, statistic, irregular);
    evaluate_row(p, v, runs, quantities, spectrum)
}

/// The verdicts of one speed from its characteristic values (and its runs, for the built-in
/// checks).
fn evaluate_row(
    p: &BridgePlan<'_>,
    v: f64,
    runs: &[&RunResult],
    quantities: Vec<CharacteristicValue>,
    spectrum: Vec<(f64, f64)>,
) -> Result<SpeedVerdicts> {
    let b = p.bridge;
    let f1 = p.freqs[0];
    let mut metrics = Metrics::new().with_scalar(Quantity::F1, f1);
    for c in &quantities {
        metrics = metrics.with_scalar(c.quantity, c.value);
    }
    if !spectrum.is_empty() {
        metrics = metrics.with_spectrum(Quantity::FtaThirdOctaveVdb, spectrum);
    }
    let ctx = context(b, p.jurisdiction.comfort_level.as_deref(), v, f1)?;
    let policy = p.jurisdiction.policy;
    let mut verdicts: Vec<RuleVerdict> = p
        .rules
        .iter()
        .map(|&(rule, role)| {
            let vd = crate::codes::evaluate_rule(rule, &ctx, &metrics);
            let source = quantities.iter().find(|c| c.quantity == rule.quantity);
            let (status, reason, scope) = match &vd.status {
                Status::Pass => (RuleStatus::Pass, None, None),
                Status::Fail => (RuleStatus::Fail, None, None),
                Status::NotApplicable { reason } => {
                    let status = match reason {
                        NotApplicable::SelectorNotSet { .. }
                        | NotApplicable::SelectorMismatch { .. }
                        | NotApplicable::VariableNotSet { .. } => RuleStatus::NotApplicable,
                        _ => RuleStatus::OutOfScope,
                    };
                    let scope = match reason {
                        NotApplicable::OutOfRange { range, value } => Some(ScopeLimit {
                            variable: range.variable.clone(),
                            unit: range.unit.clone(),
                            value: *value,
                            min: range.min,
                            max: range.max,
                        }),
                        _ => None,
                    };
                    (status, Some(reason.to_string()), scope)
                }
            };
            let reason = reason.or_else(|| {
                let mut notes: Vec<String> = Vec::new();
                if let Some(hz) = vd.band_hz {
                    notes.push(format!("worst band {} Hz", crate::codes::rule::short(hz)));
                }
                if !vd.classification.is_empty() {
                    notes.push(vd.classification.join("; "));
                }
                (!notes.is_empty()).then(|| notes.join("; "))
            });
            let evaluated = matches!(status, RuleStatus::Pass | RuleStatus::Fail);
            RuleVerdict {
                rule_id: vd.rule_id.clone(),
                rule_set: rule.code.clone(),
                kind: rule.kind,
                role,
                governs: policy.governs(rule.kind, role),
                quantity: Some(rule.quantity),
                status,
                value: vd.value,
                limit: vd.limit.as_ref().map(|l| governing_limit(l, vd.value)),
                utilisation: vd.utilisation,
                track: source.filter(|_| evaluated).map(|c| c.track.clone()),
                seed: source.filter(|_| evaluated).and_then(|c| c.seed),
                reason,
                scope,
            }
        })
        .collect();
    let broken: Vec<&&RunResult> = runs
        .iter()
        .filter(|r| r.status == "diverged" || r.status == "failed")
        .collect();
    let lost: Vec<&&RunResult> = runs.iter().filter(|r| r.contact_lost_on_bridge).collect();
    verdicts.push(RuleVerdict {
        rule_id: RUN_CHECK.into(),
        rule_set: BUILTIN_RULE_SET.into(),
        kind: Kind::Limit,
        role: Role::Governing,
        governs: true,
        quantity: None,
        status: if broken.is_empty() {
            RuleStatus::Pass
        } else {
            RuleStatus::Fail
        },
        value: Some(broken.len() as f64),
        limit: Some(0.0),
        utilisation: None,
        track: broken.first().map(|r| r.track.clone()),
        seed: broken.first().and_then(|r| r.seed),
        reason: broken.first().and_then(|r| r.error.clone()),
        scope: None,
    });
    let worst_contact = runs
        .iter()
        .filter(|r| r.min_contact_force_n.is_some())
        .min_by(|a, b| {
            a.min_contact_force_n
                .unwrap_or(0.0)
                .total_cmp(&b.min_contact_force_n.unwrap_or(0.0))
        });
    verdicts.push(RuleVerdict {
        rule_id: CONTACT_CHECK.into(),
        rule_set: BUILTIN_RULE_SET.into(),
        kind: Kind::Limit,
        role: Role::Governing,
        governs: true,
        quantity: None,
        status: if lost.is_empty() {
            RuleStatus::Pass
        } else {
            RuleStatus::Fail
        },
        value: worst_contact.and_then(|r| r.min_contact_force_n),
        limit: Some(0.0),
        utilisation: None,
        track: lost
            .first()
            .or(worst_contact.as_ref())
            .map(|r| r.track.clone()),
        seed: lost.first().or(worst_contact.as_ref()).and_then(|r| r.seed),
        reason: lost.first().map(|r| {
            format!(
                "{} of {} runs lost wheel contact on the bridge or its transitions (first: \
                 axle {} at x = {:.1} m, t = {:.3} s); their numbers are not used",
                lost.len(),
                runs.len(),
                r.contact_loss_axle.map_or(0, |a| a + 1),
                r.contact_loss_x_m.unwrap_or(f64::NAN),
                r.contact_loss_time_s.unwrap_or(0.0)
            )
        }),
        scope: None,
    });
    let state = compliance::speed_state(&verdicts, &BridgePlan::governs);
    Ok(SpeedVerdicts {
        speed_m_per_s: v,
        state,
        verdicts,
        quantities,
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

/// A case rule with its document, clause and unit from the tables.
fn governing_rule(c: &compliance::CaseRule, codes: &Codes) -> GoverningRule {
    let rule = codes.rule(&c.rule_id);
    let builtin = |what: &str| {
        (
            format!("spancheck model credibility: {what}"),
            String::new(),
        )
    };
    let (document, edition) = match rule {
        Some(r) => (r.document.clone(), r.edition.clone()),
        None if c.rule_id == RUN_CHECK => builtin("a run diverged or failed"),
        None => builtin("a wheel lost contact (bilateral contact model unphysical)"),
    };
    GoverningRule {
        rule_id: c.rule_id.clone(),
        rule_set: c.rule_set.clone(),
        kind: c.kind,
        document,
        edition,
        clause: rule.map_or_else(|| "docs/assessment.md".to_string(), |r| r.clause.clone()),
        confidence: rule.map(|r| r.confidence),
        quantity: c.quantity,
        unit: rule
            .map(|r| r.unit.clone())
            .or_else(|| (c.rule_id == CONTACT_CHECK).then(|| "N".to_string())),
        compare: rule.map(|r| r.limit.compare().to_string()),
        value: c.value,
        limit: c.limit,
        utilisation: c.utilisation,
        track: c.track.clone(),
        seed: c.seed,
        reason: c.reason.clone(),
        scope: c.scope.clone(),
    }
}

fn governing_of(case: &compliance::Case, codes: &Codes) -> Option<Governing> {
    let mut rules = case.rules.iter().map(|r| governing_rule(r, codes));
    let rule = rules.next()?;
    Some(Governing {
        cause: case.cause,
        speed_m_per_s: case.speed_m_per_s,
        speed_kmh: case.speed_m_per_s * 3.6,
        rule,
        tied_with: rules.collect(),
    })
}

/// The verdict at a line speed, with the worst governing utilisation up to margin × it.
fn speed_verdict(
    v: f64,
    d: &Decision,
    table: &[SpeedVerdicts],
    counts: &dyn Fn(&RuleVerdict) -> bool,
    codes: &Codes,
) -> SpeedVerdict {
    let v = compliance::quantise(v);
    let checked = compliance::quantise(d.margin_factor * v);
    let verdict = d.verdict_at(v, table, counts);
    // The worst utilisation among the counting rules at the speeds up to `checked` (a failure
    // without a utilisation, as of the run check, ranks above every number).
    let key = |r: &RuleVerdict| match (r.utilisation, r.status) {
        (Some(u), _) => u,
        (None, RuleStatus::Fail) => f64::INFINITY,
        (None, _) => f64::NEG_INFINITY,
    };
    let mut best: Option<(f64, f64, Vec<compliance::CaseRule>)> = None;
    for s in table.iter().filter(|s| s.speed_m_per_s <= checked) {
        for r in s
            .verdicts
            .iter()
            .filter(|r| counts(r) && matches!(r.status, RuleStatus::Pass | RuleStatus::Fail))
        {
            let k = key(r);
            if k == f64::NEG_INFINITY {
                continue;
            }
            match &mut best {
                Some((bk, bv, rules))
                    if *bv == s.speed_m_per_s
                        && (k == *bk
                            || (bk.is_finite()
                                && (k - *bk).abs() <= compliance::TIE_RELATIVE * bk.abs())) =>
                {
                    rules.push(compliance::CaseRule::of(r));
                }
                Some((bk, _, _)) if k <= *bk => {}
                _ => best = Some((k, s.speed_m_per_s, vec![compliance::CaseRule::of(r)])),
            }
        }
    }
    let worst = best.and_then(|(_, speed, rules)| {
        governing_of(
            &compliance::Case {
                cause: if verdict == Verdict::Fail {
                    LimitedBy::Failure
                } else {
                    LimitedBy::EndOfSweep
                },
                speed_m_per_s: speed,
                rules,
            },
            codes,
        )
    });
    let at = table
        .iter()
        .find(|s| s.speed_m_per_s == v)
        .cloned()
        .unwrap_or_else(|| SpeedVerdicts {
            speed_m_per_s: v,
            state: SpeedState::OutOfScope,
            verdicts: Vec::new(),
            quantities: Vec::new(),
        });
    SpeedVerdict {
        speed_m_per_s: v,
        speed_kmh: v * 3.6,
        checked_up_to_m_per_s: checked,
        verdict,
        worst,
        verdicts: at,
    }
}

/// The decision for one bridge from its runs and the characteristic values at every assessed
/// speed — the one function `assess` and `codes impact` ([`reassess`]) both decide through:
/// every rule of the bridge's plan is evaluated at every speed ([`evaluate_row`], with the
/// built-in checks and the FTA spectrum from the runs at that speed), then the table is decided
/// and summarised ([`aggregate`]). `rows` are (speed, characteristic values), ascending.
fn bridge_decision(
    p: &BridgePlan<'_>,
    runs: Vec<RunResult>,
    rows: Vec<(f64, Vec<CharacteristicValue>)>,
    tracks: &[String],
    codes: &Codes,
    statics: BTreeMap<String, f64>,
    solution_check: Vec<SolutionCheck>,
) -> Result<BridgeResult> {
    let mut table = Vec::with_capacity(rows.len());
    for (v, quantities) in rows {
        let at: Vec<&RunResult> = runs.iter().filter(|r| r.speed_m_per_s == v).collect();
        // The spectrum is enveloped band by band without a seed statistic, so it follows from
        // the runs alone (the scalar values may have been replaced by the solution check).
        let spectrum = spectrum_of(&at);
        table.push(evaluate_row(p, v, &at, quantities, spectrum)?);
    }
    Ok(aggregate(
        p,
        runs,
        table,
        tracks,
        codes,
        statics,
        solution_check,
    ))
}

/// Re-decides every bridge of stored results against another set of rule tables, without
/// running anything: the runs, characteristic values (as the solution check left them),
/// frequencies, static references and jurisdiction are the stored ones; the rules are those of
/// `codes` for the bridge's rule sets; the site of each bridge (the selectors and variables
/// of its context) and its proposed speed come from `inv`, the inventory the results were
/// computed from. Used by `spancheck codes impact`.
///
/// # Errors
/// A bridge of the results missing from `inv`, a rule set of a bridge's jurisdiction missing
/// from `codes`, a bridge without a proposed speed, or an invalid context.
pub fn reassess(
    results: &AssessResults,
    inv: &Inventory,
    codes: &Codes,
) -> Result<Vec<BridgeResult>> {
    let tracks = &results.settings.tracks;
    let file = inv.path.display();
    results
        .bridges
        .iter()
        .map(|stored| {
            let b = inv.bridge(&stored.id).ok_or_else(|| {
                Error::Usage(format!(
                    "{file}: no [[bridge]] with id {:?}, which the results hold; pass the \
                     inventory the results were computed from",
                    stored.id
                ))
            })?;
            let proposed_kmh = b
                .proposed_speed_kmh
                .or(inv.sweep.proposed_speed_kmh)
                .ok_or_else(|| {
                    Error::Usage(format!(
                        "{file}: bridge {:?} has no proposed_speed_kmh and [sweep] gives none",
                        b.id
                    ))
                })?;
            let j = &stored.jurisdiction;
            for (set, role) in j
                .governing_rule_sets
                .iter()
                .map(|s| (s, "governing"))
                .chain(j.informative_rule_sets.iter().map(|s| (s, "informative")))
            {
                if !codes.sets.iter().any(|s| s.code.id == *set) {
                    return Err(Error::Usage(format!(
                        "bridge {:?}: its {role} rule set {set:?} is not among the tables \
                         (loaded: {}); a table that is removed cannot be re-evaluated",
                        stored.id,
                        codes.ids_text()
                    )));
                }
            }
            let p = BridgePlan {
                bridge: b,
                freqs: stored.frequencies_hz.clone(),
                f_cut_hz: 0.0,
                proposed_m_per_s: proposed_kmh / 3.6,
                current_m_per_s: b.current_speed_kmh.map(|k| k / 3.6),
                predicted: stored.predicted_resonances.clone(),
                speeds: stored.speeds.iter().map(|s| s.speed_m_per_s).collect(),
                jurisdiction: j.clone(),
                rules: rules_of(codes, j),
                margin: results.settings.speed_margin_factor,
                resolution_m_per_s: results.settings.speed_resolution_kmh / 3.6,
            };
            let rows = stored
                .speeds
                .iter()
                .map(|s| (s.speed_m_per_s, s.quantities.clone()))
                .collect();
            bridge_decision(
                &p,
                stored.runs.clone(),
                rows,
                tracks,
                codes,
                stored.static_midspan_displacement_m.clone(),
                stored.solution_check.clone(),
            )
        })
        .collect()
}

fn aggregate(
    p: &BridgePlan<'_>,
    runs: Vec<RunResult>,
    table: Vec<SpeedVerdicts>,
    tracks: &[String],
    codes: &Codes,
    statics: BTreeMap<String, f64>,
    solution_check: Vec<SolutionCheck>,
) -> BridgeResult {
    let b = p.bridge;
    let counts = BridgePlan::governs;
    let d = compliance::decide(&table, &counts, p.margin);
    let at_proposed = speed_verdict(p.proposed_m_per_s, &d, &table, &counts, codes);
    let at_current = p
        .current_m_per_s
        .map(|c| speed_verdict(c, &d, &table, &counts, codes));
    let limit_resolution_kmh = match (d.limited_by, d.bracket()) {
        (LimitedBy::Validity, Some((lo, _)))
            if d.governing.as_ref().is_some_and(|g| {
                g.rules.iter().all(|r| {
                    r.scope
                        .as_ref()
                        .and_then(ScopeLimit::speed_edge_m_per_s)
                        .is_some_and(|e| {
                            (compliance::quantise(e) - lo).abs()
                                <= compliance::SPEED_QUANTUM_M_PER_S
                        })
                })
            }) =>
        {
            Some(0.0)
        }
        (_, Some((lo, hi))) => Some((hi - lo) * 3.6),
        _ => None,
    };

    // Side by side: informative sets, and comfort / environmental where they do not govern.
    let policy = p.jurisdiction.policy;
    let mut side = Vec::new();
    let mut side_decision = |basis: String, counts: &dyn Fn(&RuleVerdict) -> bool| {
        let applies = table.iter().any(|s| {
            s.verdicts.iter().any(|v| {
                counts(v) && v.rule_set != BUILTIN_RULE_SET && v.status != RuleStatus::NotApplicable
            })
        });
        if !applies {
            return;
        }
        let sd = compliance::decide(&table, counts, p.margin);
        side.push(SideDecision {
            basis,
            limit_speed_m_per_s: sd.limit_speed_m_per_s,
            permissible_speed_m_per_s: sd.permissible_speed_m_per_s,
            limited_by: sd.limited_by,
            verdict_at_proposed: sd.verdict_at(
                compliance::quantise(p.proposed_m_per_s),
                &table,
                counts,
            ),
            governing: sd.governing.as_ref().and_then(|c| governing_of(c, codes)),
        });
    };
    for set in &p.jurisdiction.informative_rule_sets {
        side_decision(set.clone(), &|v: &RuleVerdict| {
            v.rule_set == BUILTIN_RULE_SET
                || (v.rule_set == *set && policy.governs(v.kind, Role::Governing))
        });
    }
    if !policy.comfort_governs {
        side_decision("comfort".into(), &|v: &RuleVerdict| {
            v.rule_set == BUILTIN_RULE_SET || (v.role == Role::Governing && v.kind == Kind::Comfort)
        });
    }
    if !policy.environmental_governs {
        side_decision("environmental".into(), &|v: &RuleVerdict| {
            v.rule_set == BUILTIN_RULE_SET
                || (v.role == Role::Governing && v.kind == Kind::Environmental)
        });
    }

    let screening = at_proposed
        .verdicts
        .verdicts
        .iter()
        .filter(|v| {
            v.kind == Kind::Screening
                && v.role == Role::Governing
                && v.status != RuleStatus::NotApplicable
        })
        .map(|v| {
            let rule = codes.rule(&v.rule_id);
            ScreeningNote {
                rule_id: v.rule_id.clone(),
                rule_set: v.rule_set.clone(),
                clause: rule.map(|r| r.clause.clone()).unwrap_or_default(),
                further_analysis_required: match v.status {
                    RuleStatus::Pass => Some(false),
                    RuleStatus::Fail => Some(true),
                    _ => None,
                },
                value: v.value,
                limit: v.limit,
                meaning: match v.status {
                    RuleStatus::Pass | RuleStatus::Fail => {
                        rule.map(|r| r.description.clone()).unwrap_or_default()
                    }
                    _ => v.reason.clone().unwrap_or_default(),
                },
            }
        })
        .collect();

    // Maxima and curves from credible runs only.
    let mut maxima: BTreeMap<String, Maximum> = BTreeMap::new();
    for r in runs.iter().filter(|r| r.credible()) {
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
    let speeds: Vec<f64> = table.iter().map(|s| s.speed_m_per_s).collect();
    let mut observed = Vec::new();
    let pv: Vec<f64> = p.predicted.iter().map(|p| p.speed_m_per_s).collect();
    for t in tracks {
        // Envelope over seeds of the maximum displacement versus speed.
        let curve: Vec<(f64, f64)> = speeds
            .iter()
            .filter_map(|&v| {
                runs.iter()
                    .filter(|r| r.credible() && &r.track == t && r.speed_m_per_s == v)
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
                    .zip(&p.predicted)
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
    let upgrade = at_current.as_ref().map(|c| UpgradeDelta {
        current_speed_kmh: c.speed_kmh,
        proposed_speed_kmh: at_proposed.speed_kmh,
        verdict_at_current: c.verdict,
        verdict_at_proposed: at_proposed.verdict,
        permissible_speed_kmh: d.permissible_speed_m_per_s.map(|v| v * 3.6),
        action: UpgradeAction::of(
            at_proposed.verdict,
            Some(c.verdict),
            d.permissible_speed_m_per_s,
        ),
        flips: upgrade::flips(
            &table,
            &counts,
            p.margin,
            c.speed_m_per_s,
            at_proposed.speed_m_per_s,
        ),
    });
    BridgeResult {
        id: b.id.clone(),
        name: b.name.clone(),
        line: b.line.clone(),
        chainage_km: b.chainage_km,
        span_m: b.span_m,
        current_speed_kmh: b.current_speed_kmh,
        proposed_speed_kmh: p.proposed_m_per_s * 3.6,
        jurisdiction: p.jurisdiction.clone(),
        frequencies_hz: p.freqs.clone(),
        static_midspan_displacement_m: statics,
        predicted_resonances: p.predicted.clone(),
        observed_resonances: observed,
        maxima,
        runs,
        limit_speed_m_per_s: d.limit_speed_m_per_s,
        limit_speed_kmh: d.limit_speed_m_per_s.map(|v| v * 3.6),
        limit_resolution_kmh,
        permissible_speed_limited_by: d.limited_by,
        permissible_speed_m_per_s: d.permissible_speed_m_per_s,
        permissible_speed_kmh: d.permissible_speed_m_per_s.map(|v| v * 3.6),
        governing: d.governing.as_ref().and_then(|c| governing_of(c, codes)),
        verdict: at_proposed.verdict,
        at_proposed_speed: at_proposed,
        at_current_speed: at_current,
        side_by_side: side,
        screening,
        solution_check,
        upgrade,
        speeds: table,
    }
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
        dt_s: 0.0,
        status: "ok".into(),
        error: None,
        max_midspan_displacement_m: None,
        impact_factor: None,
        max_deck_acceleration_m_per_s2: None,
        min_contact_force_n: None,
        contact_loss_time_s: None,
        contact_loss_axle: None,
        contact_loss_x_m: None,
        contact_lost_on_bridge: false,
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
        contact_loss_x_m: r.contact_loss.map(|c| c.x_m),
        contact_lost_on_bridge: r.contact_loss_on_bridge.is_some(),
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
        v.push(("max_deck_displacement_m", None, m.max_deck_displacement_m));
        v.push((
            "deck_acceleration_filtered_m_per_s2",
            Some(Quantity::DeckAcceleration),
            m.deck_acceleration_filtered_m_per_s2,
        ));
        v.push((
            "deck_acceleration_filtered_midspan_m_per_s2",
            None,
            m.deck_acceleration_filtered_midspan_m_per_s2,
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
        if let Some(a) = m.iso2631_aw_m_per_s2 {
            v.push(("iso2631_aw_m_per_s2", Some(Quantity::Iso2631Aw), a));
        }
        if let Some(l) = m.iso2631_wk_level_db {
            v.push(("iso2631_wk_level_db", None, l));
        }
        if let Some(x) = m.iso2631_mtvv_m_per_s2 {
            v.push(("iso2631_mtvv_m_per_s2", None, x));
        }
        if let Some(x) = m.iso2631_vdv_m_per_s1_75 {
            v.push(("iso2631_vdv_m_per_s1_75", None, x));
        }
        v.push((
            "gb10070_vlz_db",
            Some(Quantity::Gb10070Vlz),
            m.gb10070_vlz_db,
        ));
        v.push(("fta_max_vdb", Some(Quantity::FtaVdb), m.fta_max_vdb));
        v.push((
            "wheel_unloading_ratio",
            Some(Quantity::WheelUnloading),
            m.wheel_unloading_ratio,
        ));
        if let Some(t) = m.track_wheel_unloading_ratio {
            v.push(("track_wheel_unloading_ratio", None, t));
        }
    }
    v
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

    /// The seed study's IR-19.4 proposed case (142.2 km/h, deck acceleration): round 1
    /// refined R6 (1.529 → 0.997 m/s²), round 2 the then-worst R5 (1.517 → 0.994). The value
    /// at that speed is R6's refined one; rebuilding the row from R5's check alone put R6's
    /// assessed 1.529 back (found in the seed study's results.json).
    #[test]
    fn every_refined_track_keeps_its_refined_value() {
        let per_track = [("R1", Some(0.9)), ("R5", Some(1.517)), ("R6", Some(1.529))];
        let both = [("R6", 0.997), ("R5", 0.994)];
        assert_eq!(with_refined(&per_track, &both), Some((0.997, "R6")));
        // An unchecked track above the refined values sets the value.
        let higher = [("R1", Some(1.1)), ("R5", Some(1.517)), ("R6", Some(1.529))];
        assert_eq!(with_refined(&higher, &both), Some((1.1, "R1")));
        let one = [("R6", 0.997)];
        assert_eq!(with_refined(&per_track, &one), Some((1.517, "R5")));
        // A refined value that ties an assessed one keeps its own track.
        assert_eq!(
            with_refined(&per_track, &[("R6", 1.517)]),
            Some((1.517, "R6"))
        );
        assert_eq!(with_refined(&[("R2", None)], &[]), None);
    }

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
            static_load_n: vec![60e3],
            min_contact_force_on_bridge_n: vec![50e3],
            min_contact_force_off_bridge_n: vec![f64::INFINITY],
            contact_loss_on_bridge: None,
            deck: crate::solver::record::DeckRecord::default(),
            speed_m_per_s: 40.0,
            front_start_x_m: 0.0,
            bridge_extent_m: (0.0, 20.0),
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
