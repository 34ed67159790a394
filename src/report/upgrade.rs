//! The report's upgrade section (issue 30): per bridge with a current speed, the verdict at the
//! current and at the proposed speed side by side, the governing rules that flip between them
//! and what the bridge needs (as `upgrade.csv`). Formats [`crate::assess::BridgeResult::upgrade`];
//! computes nothing.

use serde::Serialize;

use crate::assess::AssessResults;
use crate::compliance::Verdict;

/// One bridge of the upgrade section.
#[derive(Debug, Clone, Serialize)]
pub struct UpgradeRow {
    /// Anchor of the bridge's section.
    pub anchor: String,
    /// Bridge id.
    pub id: String,
    /// Current speed, km/h.
    pub current_kmh: String,
    /// Verdict at the current speed.
    pub at_current: String,
    /// Proposed speed, km/h.
    pub proposed_kmh: String,
    /// Verdict at the proposed speed.
    pub at_proposed: String,
    /// `none`, `restriction`, `intervention`.
    pub action: String,
    /// The speed it can take, km/h (permissible speed rounded down to 0.1 km/h).
    pub can_take_kmh: String,
    /// The rules that flip, with their speed.
    pub flips: String,
    /// Whether the bridge passes at the proposed speed.
    pub pass: bool,
}

fn word(v: Verdict) -> &'static str {
    match v {
        Verdict::Pass => "PASS",
        Verdict::Fail => "FAIL",
        Verdict::OutOfScope => "OUT OF SCOPE",
    }
}

/// The rows of the upgrade section, inventory order (`anchors`: each bridge's section anchor,
/// same order); empty when no bridge states a current speed.
#[must_use]
pub fn rows(r: &AssessResults, anchors: &[String]) -> Vec<UpgradeRow> {
    r.bridges
        .iter()
        .zip(anchors)
        .filter_map(|(b, anchor)| {
            let u = b.upgrade.as_ref()?;
            let flips: Vec<String> = u
                .flips
                .iter()
                .map(|f| {
                    format!(
                        "{} at {:.1} km/h{}",
                        f.rule_id,
                        f.speed_kmh,
                        match f.flip {
                            crate::compliance::upgrade::FlipKind::Fail => "",
                            crate::compliance::upgrade::FlipKind::OutOfScope =>
                                " (leaves its validity)",
                        }
                    )
                })
                .collect();
            Some(UpgradeRow {
                anchor: anchor.clone(),
                id: b.id.clone(),
                current_kmh: format!("{:.1}", u.current_speed_kmh),
                at_current: word(u.verdict_at_current).to_string(),
                proposed_kmh: format!("{:.1}", u.proposed_speed_kmh),
                at_proposed: word(u.verdict_at_proposed).to_string(),
                action: u.action.word().to_string(),
                can_take_kmh: b
                    .speed_it_can_take_kmh()
                    .map_or_else(|| "none".to_string(), |v| format!("{v:.1}")),
                flips: if flips.is_empty() {
                    "—".to_string()
                } else {
                    flips.join("; ")
                },
                pass: u.verdict_at_proposed == Verdict::Pass,
            })
        })
        .collect()
}
