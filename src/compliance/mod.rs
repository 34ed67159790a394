//! The compliance decision: from a table of rule verdicts per speed to what an engineer signs —
//! which rules govern, where each is valid, what kind of limit it is, the margin, the
//! permissible speed and the governing case.
//!
//! This module knows nothing of time steps, structures or runs. It takes, for one bridge, the
//! verdicts of every rule at every assessed speed ([`SpeedVerdicts`], built by
//! [`crate::assess`] from the characteristic values of the runs) and decides. `assess` and
//! `codes impact` (which re-evaluates stored runs against other tables) share it, so a
//! rule-table change is reviewable here without reading the sweep.
//!
//! # The decision, in order (`docs/assessment.md` gives the reasons and sources)
//!
//! 1. **Role of a rule.** A rule *governs* when its rule set is one of the bridge's governing
//!    sets ([`Role::Governing`]) and its kind lets it: a `limit` always, a `comfort` rule only
//!    when the inventory asks for a comfort level, an `environmental` rule only when the
//!    inventory says environmental criteria govern and names the receptor basis; `screening` and
//!    `informative` rules never ([`Policy::governs`]). The built-in checks of the model's
//!    credibility (a run that diverged, a wheel that lost contact) are governing limits always.
//! 2. **State of a quantity at a speed.** For each quantity with at least one governing rule
//!    that applies to the bridge (its selectors match), the governing rules that could be
//!    evaluated decide: any failure fails it; if none could be evaluated (all outside their
//!    validity range, or the metric unavailable) it is *out of scope* there — never a pass.
//! 3. **State of a speed** ([`SpeedState`]): `fail` if a governed quantity fails, else
//!    `out_of_scope` if one is out of scope, else `pass`.
//! 4. **Limit speed**: the highest assessed speed up to which every speed passes, continuously
//!    from the lowest; it is limited by a failure, by the end of a rule's validity, or by the end
//!    of the sweep ([`LimitedBy`]). `assess` bisects between the last passing and the first
//!    non-passing speed ([`Decision::bracket`]) until the limit is known to a stated resolution.
//! 5. **Margin**: a line speed V is permissible only if every speed up to `margin × V` passes
//!    (EN 1991-2 §6.4.6.2(1): speeds up to 1.2 × the maximum line speed): the permissible line
//!    speed is the limit speed over the margin, and the verdict at the proposed speed is `pass`
//!    exactly when `margin × V` is at most the limit speed.
//! 6. **Governing case**: at the first non-passing speed, the governing rule with the largest
//!    utilisation (every rule tied with it listed); for a validity limit, the rules whose range
//!    ended; at the end of the sweep, the largest utilisation over the sweep.

use serde::{Deserialize, Serialize};

use crate::codes::{Kind, Quantity};

pub mod statistic;
#[cfg(test)]
mod tests;
pub mod upgrade;

pub use statistic::{Band, CharacteristicValue, SeedStatistic};

/// Rule set of the built-in checks (`SPANCHECK-RUN`, `SPANCHECK-CONTACT`): always governing.
pub const BUILTIN_RULE_SET: &str = "SPANCHECK";

/// Relative tolerance within which two utilisations are a tie.
pub const TIE_RELATIVE: f64 = 1e-9;

/// Speeds of the sweep are rounded to this (m/s) before they are compared (see
/// [`crate::assess::speed_list`]).
pub const SPEED_QUANTUM_M_PER_S: f64 = 1e-3;

/// The jurisdiction of a rule for one bridge: its rule set governs, or is shown for comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// The rule set governs the bridge.
    Governing,
    /// The rule set is evaluated and shown side by side; it never sets the verdict.
    Informative,
}

/// The outcome of one rule at one speed, as the decision sees it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RuleStatus {
    /// The value meets the limit.
    Pass,
    /// The value breaks the limit.
    Fail,
    /// The rule applies to the bridge but could not be evaluated at this speed: outside its
    /// range of validity, or the metric it needs is unavailable. Never a pass.
    OutOfScope,
    /// The rule does not apply to this bridge (a selector does not match, or a variable it needs
    /// is not a property of the bridge).
    NotApplicable,
}

/// One rule's verdict at one speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RuleVerdict {
    /// Rule id.
    pub rule_id: String,
    /// Code id of the rule's table (`SPANCHECK` for the built-in checks).
    pub rule_set: String,
    /// What kind of limit the rule is.
    pub kind: Kind,
    /// Whether the rule's set governs this bridge or is informative.
    pub role: Role,
    /// Whether this rule can set the verdict of this bridge (role, kind and the inventory's
    /// comfort and environmental choices; see [`Policy::governs`]).
    pub governs: bool,
    /// The quantity the rule checks (`None` for the built-in run check).
    pub quantity: Option<Quantity>,
    /// Outcome.
    pub status: RuleStatus,
    /// The (characteristic) value of the quantity.
    pub value: Option<f64>,
    /// Limit (upper limit, or the violated bound).
    pub limit: Option<f64>,
    /// value/limit (see codes/README.md for ≥, range and dB rules); > 1 exactly on failure.
    pub utilisation: Option<f64>,
    /// Track class of the worst run (the one that sets the value).
    pub track: Option<String>,
    /// Irregularity seed of the worst run.
    pub seed: Option<u64>,
    /// Why the rule is not applicable or out of scope; for a spectrum, the worst band; for a
    /// classification, the bands the value falls in.
    pub reason: Option<String>,
    /// For a rule outside its range of validity: the variable and the range it left.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scope: Option<ScopeLimit>,
}

/// The range of validity a rule left, and the value that left it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScopeLimit {
    /// The context variable (`v_kmh`, `L_m`, …).
    pub variable: String,
    /// Its unit.
    pub unit: String,
    /// Its value here.
    pub value: f64,
    /// Lower bound of the range (inclusive).
    pub min: Option<f64>,
    /// Upper bound of the range (inclusive).
    pub max: Option<f64>,
}

impl ScopeLimit {
    /// The speed (m/s) at which a speed-dependent range ends above `v`, if the range is on the
    /// speed and its upper bound lies below `v` (the exact edge of validity).
    #[must_use]
    pub fn speed_edge_m_per_s(&self) -> Option<f64> {
        let max = self.max?;
        match self.variable.as_str() {
            "v_kmh" => Some(max / 3.6),
            "v_m_per_s" => Some(max),
            _ => None,
        }
    }
}

/// The state of one speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpeedState {
    /// Every governed quantity is covered by a governing rule and passes.
    Pass,
    /// A governed quantity fails.
    Fail,
    /// No failure, but a governed quantity is not covered by any governing rule here.
    OutOfScope,
}

/// Verdicts at one assessed speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpeedVerdicts {
    /// Speed, m/s.
    pub speed_m_per_s: f64,
    /// The state of the speed for this bridge's governing rules.
    pub state: SpeedState,
    /// Every rule of the governing and informative sets, and the built-in checks.
    pub verdicts: Vec<RuleVerdict>,
    /// The characteristic value of every quantity the rules were evaluated on.
    #[serde(default)]
    pub quantities: Vec<CharacteristicValue>,
}

/// What the inventory asks for, beyond the jurisdiction of the rule sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Policy {
    /// The inventory states a passenger comfort level: comfort rules of the governing sets govern.
    pub comfort_governs: bool,
    /// The inventory says environmental criteria govern and names the receptor basis.
    pub environmental_governs: bool,
}

impl Policy {
    /// Whether a rule of this kind and role can set the verdict.
    #[must_use]
    pub fn governs(&self, kind: Kind, role: Role) -> bool {
        role == Role::Governing
            && match kind {
                Kind::Limit => true,
                Kind::Comfort => self.comfort_governs,
                Kind::Environmental => self.environmental_governs,
                Kind::Screening | Kind::Informative => false,
            }
    }
}

/// The state of a speed given a selection of the rules that count (`counts`).
///
/// Every quantity with at least one counting rule that applies to the bridge is *governed*; it
/// fails when a counting rule fails, and is out of scope when no counting rule could be
/// evaluated. A selection under which no rule applies at all is out of scope (nothing was
/// checked, so nothing can be certified).
#[must_use]
pub fn speed_state(verdicts: &[RuleVerdict], counts: &dyn Fn(&RuleVerdict) -> bool) -> SpeedState {
    let mut any_applicable = false;
    let mut any_fail = false;
    let mut out_of_scope = false;
    // Group by quantity (the run check has none and stands alone).
    let mut quantities: Vec<Option<Quantity>> = Vec::new();
    for v in verdicts.iter().filter(|v| counts(v)) {
        if !quantities.contains(&v.quantity) {
            quantities.push(v.quantity);
        }
    }
    for q in quantities {
        let mine: Vec<&RuleVerdict> = verdicts
            .iter()
            .filter(|v| counts(v) && v.quantity == q && v.status != RuleStatus::NotApplicable)
            .collect();
        if mine.is_empty() {
            continue;
        }
        if v_is_table_rule(mine[0]) {
            any_applicable = true;
        }
        let evaluated = mine
            .iter()
            .filter(|v| matches!(v.status, RuleStatus::Pass | RuleStatus::Fail));
        let mut n = 0;
        for v in evaluated {
            n += 1;
            any_fail |= v.status == RuleStatus::Fail;
        }
        if n == 0 {
            out_of_scope = true;
        }
    }
    if any_fail {
        SpeedState::Fail
    } else if out_of_scope || !any_applicable {
        SpeedState::OutOfScope
    } else {
        SpeedState::Pass
    }
}

/// True for a rule of a table (not a built-in check).
fn v_is_table_rule(v: &RuleVerdict) -> bool {
    v.rule_set != BUILTIN_RULE_SET
}

/// What set the limit speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitedBy {
    /// A governing rule fails at the next assessed speed.
    Failure,
    /// A governed quantity has no governing rule valid at the next assessed speed.
    Validity,
    /// Every assessed speed passes: the limit is the end of the sweep.
    EndOfSweep,
}

/// The bridge's verdict at a line speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Every speed up to margin × the line speed passes.
    Pass,
    /// A governing rule fails at a speed up to margin × the line speed.
    Fail,
    /// No failure, but the speeds up to margin × the line speed are not all covered by the
    /// governing rules (or by the sweep): the speed cannot be certified.
    OutOfScope,
}

impl Verdict {
    /// `pass`, `fail`, `out_of_scope`.
    #[must_use]
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Fail => "fail",
            Verdict::OutOfScope => "out_of_scope",
        }
    }
}

/// One rule of a governing case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseRule {
    /// Rule id.
    pub rule_id: String,
    /// Its rule set.
    pub rule_set: String,
    /// Its kind.
    pub kind: Kind,
    /// The quantity (`None`: the run check).
    pub quantity: Option<Quantity>,
    /// Value (characteristic over seeds; for a validity limit, the context value that left the
    /// range, e.g. the speed in km/h).
    pub value: Option<f64>,
    /// Limit (for a validity limit, the bound of the range).
    pub limit: Option<f64>,
    /// Utilisation.
    pub utilisation: Option<f64>,
    /// Track class of the worst run.
    pub track: Option<String>,
    /// Seed of the worst run.
    pub seed: Option<u64>,
    /// Why (for a validity limit: the range's reason).
    pub reason: Option<String>,
    /// For a validity limit: the range that ended.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scope: Option<ScopeLimit>,
}

impl CaseRule {
    /// The case rule of a verdict.
    #[must_use]
    pub fn of(v: &RuleVerdict) -> CaseRule {
        CaseRule {
            rule_id: v.rule_id.clone(),
            rule_set: v.rule_set.clone(),
            kind: v.kind,
            quantity: v.quantity,
            value: v.value,
            limit: v.limit,
            utilisation: v.utilisation,
            track: v.track.clone(),
            seed: v.seed,
            reason: v.reason.clone(),
            scope: v.scope.clone(),
        }
    }
}

/// The governing case of a decision: where and why the limit speed ends.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Case {
    /// Why the limit ends here.
    pub cause: LimitedBy,
    /// The speed of the case, m/s: the first non-passing speed, or for the end of the sweep the
    /// speed of the largest utilisation.
    pub speed_m_per_s: f64,
    /// The governing rule and every rule tied with it (equal utilisation within
    /// [`TIE_RELATIVE`]), largest utilisation first, ties in table order.
    pub rules: Vec<CaseRule>,
}

/// The decision for one bridge and one selection of rules.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Decision {
    /// Highest assessed speed up to which every speed passes, continuously from the lowest
    /// (m/s); `None` when the lowest speed does not pass.
    pub limit_speed_m_per_s: Option<f64>,
    /// The first assessed speed above the limit that does not pass, m/s.
    pub first_non_pass_m_per_s: Option<f64>,
    /// What set the limit.
    pub limited_by: LimitedBy,
    /// The speed margin factor applied.
    pub margin_factor: f64,
    /// Permissible line speed: the limit speed over the margin, m/s.
    pub permissible_speed_m_per_s: Option<f64>,
    /// The governing case.
    pub governing: Option<Case>,
}

impl Decision {
    /// The interval (last passing speed, first non-passing speed) in which the true limit lies,
    /// when both exist.
    #[must_use]
    pub fn bracket(&self) -> Option<(f64, f64)> {
        Some((self.limit_speed_m_per_s?, self.first_non_pass_m_per_s?))
    }

    /// The verdict at line speed `v` (m/s): `pass` when every speed up to `margin × v` passes;
    /// `fail` when a governing rule fails at an assessed speed up to `margin × v`, or the limit
    /// is set by a failure below `margin × v`; otherwise `out_of_scope`. `speeds` are the
    /// assessed speeds the decision was made from (the sweep always assesses `margin × v`
    /// itself, so the limit is never only bracketed there).
    #[must_use]
    pub fn verdict_at(
        &self,
        v: f64,
        speeds: &[SpeedVerdicts],
        counts: &dyn Fn(&RuleVerdict) -> bool,
    ) -> Verdict {
        let needed = quantise(self.margin_factor * v);
        if self.limit_speed_m_per_s.is_some_and(|s| s >= needed) {
            return Verdict::Pass;
        }
        let fails = speeds
            .iter()
            .filter(|s| s.speed_m_per_s <= needed)
            .any(|s| speed_state(&s.verdicts, counts) == SpeedState::Fail);
        if fails || self.limited_by == LimitedBy::Failure {
            Verdict::Fail
        } else {
            Verdict::OutOfScope
        }
    }
}

/// A speed rounded to the sweep's quantum ([`SPEED_QUANTUM_M_PER_S`]).
#[must_use]
pub fn quantise(v: f64) -> f64 {
    (v / SPEED_QUANTUM_M_PER_S).round() * SPEED_QUANTUM_M_PER_S
}

/// Decides one bridge from its verdict table (ascending speeds) for the rules `counts` selects.
#[must_use]
pub fn decide(
    speeds: &[SpeedVerdicts],
    counts: &dyn Fn(&RuleVerdict) -> bool,
    margin_factor: f64,
) -> Decision {
    let states: Vec<SpeedState> = speeds
        .iter()
        .map(|s| speed_state(&s.verdicts, counts))
        .collect();
    let first_bad = states.iter().position(|s| *s != SpeedState::Pass);
    let limit = match first_bad {
        Some(0) => None,
        Some(i) => Some(speeds[i - 1].speed_m_per_s),
        None => speeds.last().map(|s| s.speed_m_per_s),
    };
    let (limited_by, governing) = match first_bad {
        Some(i) => {
            let at = &speeds[i];
            if states[i] == SpeedState::Fail {
                let failing: Vec<&RuleVerdict> = at
                    .verdicts
                    .iter()
                    .filter(|v| counts(v) && v.status == RuleStatus::Fail)
                    .collect();
                (
                    LimitedBy::Failure,
                    Some(Case {
                        cause: LimitedBy::Failure,
                        speed_m_per_s: at.speed_m_per_s,
                        rules: worst_with_ties(&failing),
                    }),
                )
            } else {
                (
                    LimitedBy::Validity,
                    Some(Case {
                        cause: LimitedBy::Validity,
                        speed_m_per_s: at.speed_m_per_s,
                        rules: uncovered(&at.verdicts, counts),
                    }),
                )
            }
        }
        None => {
            // The closest approach to a limit over the sweep.
            let mut best: Option<(usize, Vec<CaseRule>)> = None;
            for (i, s) in speeds.iter().enumerate() {
                let evaluated: Vec<&RuleVerdict> = s
                    .verdicts
                    .iter()
                    .filter(|v| {
                        counts(v) && v.status == RuleStatus::Pass && v.utilisation.is_some()
                    })
                    .collect();
                let rules = worst_with_ties(&evaluated);
                let u = rules.first().and_then(|r| r.utilisation);
                let better = match (&best, u) {
                    (_, None) => false,
                    (None, Some(_)) => true,
                    (Some((_, b)), Some(u)) => b
                        .first()
                        .and_then(|r| r.utilisation)
                        .is_none_or(|bu| u > bu),
                };
                if better {
                    best = Some((i, rules));
                }
            }
            (
                LimitedBy::EndOfSweep,
                best.map(|(i, rules)| Case {
                    cause: LimitedBy::EndOfSweep,
                    speed_m_per_s: speeds[i].speed_m_per_s,
                    rules,
                }),
            )
        }
    };
    Decision {
        limit_speed_m_per_s: limit,
        first_non_pass_m_per_s: first_bad.map(|i| speeds[i].speed_m_per_s),
        limited_by,
        margin_factor,
        permissible_speed_m_per_s: limit.map(|s| s / margin_factor),
        governing,
    }
}

/// The rule with the largest utilisation and every rule tied with it (a missing utilisation,
/// as of the run check, ranks above every number), in table order among ties.
fn worst_with_ties(vs: &[&RuleVerdict]) -> Vec<CaseRule> {
    let key = |v: &RuleVerdict| v.utilisation.unwrap_or(f64::INFINITY);
    let Some(top) = vs.iter().map(|v| key(v)).reduce(f64::max) else {
        return Vec::new();
    };
    vs.iter()
        .filter(|v| {
            let u = key(v);
            u == top || (top.is_finite() && (u - top).abs() <= TIE_RELATIVE * top.abs())
        })
        .map(|v| CaseRule::of(v))
        .collect()
}

/// The counting rules of the quantities that no counting rule covers at this speed.
fn uncovered(vs: &[RuleVerdict], counts: &dyn Fn(&RuleVerdict) -> bool) -> Vec<CaseRule> {
    let mut out = Vec::new();
    for v in vs
        .iter()
        .filter(|v| counts(v) && v.status == RuleStatus::OutOfScope)
    {
        let covered = vs.iter().any(|w| {
            counts(w)
                && w.quantity == v.quantity
                && matches!(w.status, RuleStatus::Pass | RuleStatus::Fail)
        });
        if !covered {
            out.push(CaseRule::of(v));
        }
    }
    out
}

/// The next speed to assess to narrow the limit of `decision` (made from `speeds`) to
/// `resolution_m_per_s`, or `None` when it is known to that resolution (or exactly).
///
/// Between the last passing and the first non-passing speed the limit is bisected. Where the
/// first non-passing speed is out of scope because a rule left a range of validity on the speed,
/// the edge of that range is a speed known exactly: it is assessed first, and a limit that
/// reaches the edge is exact (every speed above it is out of that rule's range).
#[must_use]
pub fn next_probe(
    decision: &Decision,
    speeds: &[SpeedVerdicts],
    resolution_m_per_s: f64,
) -> Option<f64> {
    let (lo, hi) = decision.bracket()?;
    if decision.limited_by == LimitedBy::Validity {
        if let Some(case) = &decision.governing {
            let edges: Vec<Option<f64>> = case
                .rules
                .iter()
                .map(|r| r.scope.as_ref().and_then(ScopeLimit::speed_edge_m_per_s))
                .collect();
            // The quantity becomes uncovered where the last of its rules leaves its range.
            if let Some(edge) = edges
                .iter()
                .copied()
                .collect::<Option<Vec<f64>>>()
                .and_then(|e| e.into_iter().reduce(f64::max))
            {
                let edge = quantise_down(edge);
                if edge <= lo + SPEED_QUANTUM_M_PER_S / 2.0 {
                    return None; // the limit is the edge of validity: exact
                }
                if edge < hi && !speeds.iter().any(|s| s.speed_m_per_s == edge) {
                    return Some(edge);
                }
            }
        }
    }
    if hi - lo <= resolution_m_per_s {
        return None;
    }
    let mid = quantise(0.5 * (lo + hi));
    (mid > lo && mid < hi).then_some(mid)
}

/// A speed rounded down to the sweep's quantum (so that a validity edge is inside its range).
fn quantise_down(v: f64) -> f64 {
    let q = quantise(v);
    if q > v + 1e-12 {
        q - SPEED_QUANTUM_M_PER_S
    } else {
        q
    }
}
