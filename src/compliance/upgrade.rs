//! The upgrade delta of one bridge: its verdict at the speed the line runs at today and at the
//! proposed speed, side by side, and what flips between them — which governing rule starts to
//! fail (or leaves its range of validity, so that its quantity is no longer covered), at which
//! speed — and what the operator must do about it ([`UpgradeAction`]).
//!
//! Like the rest of [`crate::compliance`] this works on a verdict table alone: the speeds
//! assessed and every rule's verdict there. The speeds that matter are those up to
//! `margin × current` (what the bridge carries today) and those up to `margin × proposed`
//! (what the upgrade asks); a rule *flips* when it does not fail at any speed of the first set
//! and fails (or is the reason its quantity is uncovered) at a speed of the second.
//!
//! The action is spancheck's reading (confidence U: no code defines these words): a bridge
//! that passes at the proposed speed needs nothing; one that does not, but passes at its
//! current speed, needs a **speed restriction** to its permissible speed (it takes that speed
//! today and up to it after the upgrade); one that does not pass even at its current speed (or
//! states no current speed and has no permissible speed in the sweep) needs an
//! **intervention** — an inspection, a refined assessment or strengthening — before the
//! upgrade, and meanwhile a restriction to its permissible speed where it has one.

use serde::{Deserialize, Serialize};

use super::{quantise, uncovered, RuleStatus, RuleVerdict, SpeedVerdicts, Verdict};
use crate::codes::{Kind, Quantity};

/// What a bridge needs for the upgrade.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UpgradeAction {
    /// It passes at the proposed speed.
    None,
    /// It passes at its current speed but not at the proposed one: restrict it to its
    /// permissible speed.
    Restriction,
    /// It does not pass at its current speed (or, without a current speed, no speed of the
    /// sweep passes): an intervention is needed before the upgrade.
    Intervention,
}

impl UpgradeAction {
    /// The action for a bridge from its verdicts at the proposed and the current speed and its
    /// permissible speed (see the module docs).
    #[must_use]
    pub fn of(
        at_proposed: Verdict,
        at_current: Option<Verdict>,
        permissible_m_per_s: Option<f64>,
    ) -> UpgradeAction {
        match (at_proposed, at_current) {
            (Verdict::Pass, _) => UpgradeAction::None,
            (_, Some(Verdict::Pass)) => UpgradeAction::Restriction,
            (_, Some(_)) => UpgradeAction::Intervention,
            (_, None) if permissible_m_per_s.is_some() => UpgradeAction::Restriction,
            (_, None) => UpgradeAction::Intervention,
        }
    }

    /// `none`, `restriction`, `intervention`.
    #[must_use]
    pub fn word(self) -> &'static str {
        match self {
            UpgradeAction::None => "none",
            UpgradeAction::Restriction => "restriction",
            UpgradeAction::Intervention => "intervention",
        }
    }
}

/// How a rule flips between the current and the proposed speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FlipKind {
    /// The rule fails.
    Fail,
    /// The rule leaves its range of validity and no other governing rule covers its quantity.
    OutOfScope,
}

/// One governing rule that holds up to margin × the current speed and not up to margin × the
/// proposed speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Flip {
    /// Rule id.
    pub rule_id: String,
    /// Its rule set.
    pub rule_set: String,
    /// Its kind.
    pub kind: Kind,
    /// The quantity it checks (`None`: a built-in check without one).
    pub quantity: Option<Quantity>,
    /// Fails, or leaves its validity.
    pub flip: FlipKind,
    /// The first assessed speed where it flips, m/s.
    pub speed_m_per_s: f64,
    /// The same in km/h.
    pub speed_kmh: f64,
    /// Value there (for a validity flip, the context value that left the range).
    pub value: Option<f64>,
    /// Limit there (for a validity flip, the bound of the range).
    pub limit: Option<f64>,
    /// Utilisation there.
    pub utilisation: Option<f64>,
}

/// The verdict at the current and at the proposed speed of one bridge, and what flips.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UpgradeDelta {
    /// The current line speed, km/h.
    pub current_speed_kmh: f64,
    /// The proposed line speed, km/h.
    pub proposed_speed_kmh: f64,
    /// Verdict at the current speed.
    pub verdict_at_current: Verdict,
    /// Verdict at the proposed speed.
    pub verdict_at_proposed: Verdict,
    /// Permissible line speed, km/h (`None`: the lowest assessed speed does not pass).
    pub permissible_speed_kmh: Option<f64>,
    /// What the bridge needs.
    pub action: UpgradeAction,
    /// The governing rules that flip between the two speeds, by speed, then in table order.
    pub flips: Vec<Flip>,
}

/// The governing rules (`counts`) of `table` (ascending speeds) that neither fail nor leave
/// their quantity uncovered at any speed up to `margin × current` and do so at a speed up to
/// `margin × proposed` (both m/s), each at the first such speed.
#[must_use]
pub fn flips(
    table: &[SpeedVerdicts],
    counts: &dyn Fn(&RuleVerdict) -> bool,
    margin_factor: f64,
    current_m_per_s: f64,
    proposed_m_per_s: f64,
) -> Vec<Flip> {
    let today = quantise(margin_factor * current_m_per_s);
    let upgrade = quantise(margin_factor * proposed_m_per_s);
    // Per speed: the rules that fail, and those that leave their quantity uncovered.
    let bad_at = |s: &SpeedVerdicts| -> Vec<(FlipKind, RuleVerdict)> {
        let mut out: Vec<(FlipKind, RuleVerdict)> = s
            .verdicts
            .iter()
            .filter(|v| counts(v) && v.status == RuleStatus::Fail)
            .map(|v| (FlipKind::Fail, v.clone()))
            .collect();
        for c in uncovered(&s.verdicts, counts) {
            if let Some(v) = s.verdicts.iter().find(|v| v.rule_id == c.rule_id) {
                out.push((FlipKind::OutOfScope, v.clone()));
            }
        }
        out
    };
    let mut bad_today: Vec<String> = Vec::new();
    for s in table.iter().filter(|s| s.speed_m_per_s <= today) {
        for (_, v) in bad_at(s) {
            if !bad_today.contains(&v.rule_id) {
                bad_today.push(v.rule_id);
            }
        }
    }
    let mut out: Vec<Flip> = Vec::new();
    for s in table
        .iter()
        .filter(|s| s.speed_m_per_s > today && s.speed_m_per_s <= upgrade)
    {
        for (flip, v) in bad_at(s) {
            if bad_today.contains(&v.rule_id) || out.iter().any(|f| f.rule_id == v.rule_id) {
                continue;
            }
            let (value, limit) = match (&flip, &v.scope) {
                (FlipKind::OutOfScope, Some(sc)) => (Some(sc.value), sc.max.or(sc.min)),
                _ => (v.value, v.limit),
            };
            out.push(Flip {
                rule_id: v.rule_id.clone(),
                rule_set: v.rule_set.clone(),
                kind: v.kind,
                quantity: v.quantity,
                flip,
                speed_m_per_s: s.speed_m_per_s,
                speed_kmh: s.speed_m_per_s * 3.6,
                value,
                limit,
                utilisation: v.utilisation,
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    //! Flips and actions on small hand-made verdict tables (issue 30).

    use super::*;
    use crate::compliance::{Policy, Role, SpeedState};

    fn rule(id: &str, q: Quantity, status: RuleStatus, u: f64) -> RuleVerdict {
        RuleVerdict {
            rule_id: id.into(),
            rule_set: "T".into(),
            kind: Kind::Limit,
            role: Role::Governing,
            governs: Policy::default().governs(Kind::Limit, Role::Governing),
            quantity: Some(q),
            status,
            value: Some(u),
            limit: Some(1.0),
            utilisation: Some(u),
            track: None,
            seed: None,
            reason: None,
            scope: None,
        }
    }

    fn at(v: f64, verdicts: Vec<RuleVerdict>) -> SpeedVerdicts {
        SpeedVerdicts {
            speed_m_per_s: v,
            state: SpeedState::Pass,
            verdicts,
            quantities: Vec::new(),
        }
    }

    /// A passes to 20 m/s and fails from 30; B fails at every speed; C (its own quantity) is
    /// out of its range from 40; D passes everywhere.
    fn table() -> Vec<SpeedVerdicts> {
        use RuleStatus::{Fail, OutOfScope, Pass};
        let row = |v: f64, a, c| {
            at(
                v,
                vec![
                    rule(
                        "A",
                        Quantity::ImpactFactor,
                        a,
                        if a == Fail { 1.2 } else { 0.8 },
                    ),
                    rule("B", Quantity::DeckAcceleration, Fail, 1.5),
                    rule("C", Quantity::SperlingWz, c, 0.5),
                    rule("D", Quantity::Gb10070Vlz, Pass, 0.1),
                ],
            )
        };
        vec![
            row(10.0, Pass, Pass),
            row(20.0, Pass, Pass),
            row(30.0, Fail, Pass),
            row(40.0, Fail, OutOfScope),
        ]
    }

    #[test]
    fn a_rule_flips_where_it_first_fails_above_the_current_speed() {
        let governs = |v: &RuleVerdict| v.governs;
        // Current 10 m/s (checked to 12), proposed 25 m/s (checked to 30).
        let f = flips(&table(), &governs, 1.2, 10.0, 25.0);
        let ids: Vec<(&str, FlipKind, f64)> = f
            .iter()
            .map(|f| (f.rule_id.as_str(), f.flip, f.speed_m_per_s))
            .collect();
        assert_eq!(ids, [("A", FlipKind::Fail, 30.0)], "B fails today already");
        assert!((f[0].speed_kmh - 108.0).abs() < 1e-9);
        assert_eq!(f[0].utilisation, Some(1.2));
        // Proposed 35 m/s (checked to 42): C leaves its range at 40.
        let f = flips(&table(), &governs, 1.2, 10.0, 35.0);
        let ids: Vec<(&str, FlipKind)> = f.iter().map(|f| (f.rule_id.as_str(), f.flip)).collect();
        assert_eq!(ids, [("A", FlipKind::Fail), ("C", FlipKind::OutOfScope)]);
        // Current 25 m/s (checked to 30): A fails today, nothing flips up to 30.
        assert!(flips(&table(), &governs, 1.2, 25.0, 25.0).is_empty());
        // A rule that does not count never flips.
        let only_d = |v: &RuleVerdict| v.rule_id == "D";
        assert!(flips(&table(), &only_d, 1.2, 10.0, 35.0).is_empty());
    }

    #[test]
    fn the_action_follows_the_two_verdicts() {
        use UpgradeAction::{Intervention, None, Restriction};
        use Verdict::{Fail, OutOfScope, Pass};
        assert_eq!(UpgradeAction::of(Pass, Some(Pass), Some(50.0)), None);
        assert_eq!(UpgradeAction::of(Pass, Option::None, Some(50.0)), None);
        assert_eq!(UpgradeAction::of(Fail, Some(Pass), Some(40.0)), Restriction);
        assert_eq!(
            UpgradeAction::of(OutOfScope, Some(Pass), Some(40.0)),
            Restriction
        );
        assert_eq!(
            UpgradeAction::of(Fail, Some(Fail), Some(10.0)),
            Intervention
        );
        assert_eq!(
            UpgradeAction::of(Fail, Some(OutOfScope), Some(10.0)),
            Intervention
        );
        assert_eq!(
            UpgradeAction::of(Fail, Option::None, Some(10.0)),
            Restriction
        );
        assert_eq!(
            UpgradeAction::of(Fail, Option::None, Option::None),
            Intervention
        );
    }
}
