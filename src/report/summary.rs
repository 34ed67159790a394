//! The executive summary and the inventory table.
//!
//! The summary is sentences generated from the results, in the order a manager reads them:
//! what was assessed; which bridges fail at their proposed speed, the speed each can take
//! and what governs it; the permissible speeds of the others; the recommended speed
//! restrictions; what the caveats of the design basis concern. A long inventory names at
//! most [`MAX_NAMED`] bridges in a sentence and points to the table for the rest.
//!
//! The table has one row per bridge, ordered by line (in order of first appearance) and
//! chainage; the HTML summary page filters, groups and sorts it in the browser.

use std::collections::BTreeMap;

use serde::Serialize;

use super::{fixed, BridgeSection, DesignBasis, Inputs};
use crate::assess::{AssessResults, BridgeResult};

/// Most bridges named in one sentence of the executive summary.
pub const MAX_NAMED: usize = 10;

/// One row of the inventory table.
#[derive(Debug, Clone, Serialize)]
pub struct SummaryRow {
    /// Anchor of the bridge's chapter (`b1`, …).
    pub anchor: String,
    /// Its HTML page, relative to `report.html`.
    pub page: String,
    /// Bridge id.
    pub id: String,
    /// Bridge name.
    pub name: String,
    /// Line ("" without).
    pub line: String,
    /// Chainage, km ("" without).
    pub chainage_km: String,
    /// Span, m.
    pub span_m: String,
    /// f1, Hz.
    pub f1_hz: String,
    /// Proposed speed, km/h.
    pub proposed_kmh: String,
    /// Maximum permissible speed, km/h ("none" when it fails at the lowest speed).
    pub permissible_kmh: String,
    /// Governing rule ("-" when every check passes over the swept range).
    pub governing_rule: String,
    /// The governing value against its limit and the speed, in short.
    pub governing: String,
    /// "PASS" / "FAIL".
    pub verdict: String,
    /// True when it passes.
    pub pass: bool,
    /// True for the first row of its line (a group heading goes above it).
    pub new_group: bool,
}

/// The table rows (by line, then chainage, then inventory order) and the lines in order of
/// first appearance.
pub(crate) fn rows(r: &AssessResults, bridges: &[BridgeSection]) -> (Vec<SummaryRow>, Vec<String>) {
    let mut lines: Vec<String> = Vec::new();
    for b in &r.bridges {
        let l = b.line.clone().unwrap_or_default();
        if !lines.contains(&l) {
            lines.push(l);
        }
    }
    let mut rows: Vec<(usize, f64, usize, SummaryRow)> = r
        .bridges
        .iter()
        .zip(bridges)
        .enumerate()
        .map(|(i, (b, s))| {
            let line = b.line.clone().unwrap_or_default();
            let li = lines.iter().position(|l| *l == line).unwrap_or(0);
            let governing = s.governing.as_ref().map_or_else(
                || "every check passes in the swept range".into(),
                |g| format!("{} {} {} at {}", g.value, g.relation, g.limit, g.speed),
            );
            (
                li,
                b.chainage_km.unwrap_or(f64::INFINITY),
                i,
                SummaryRow {
                    anchor: s.anchor.clone(),
                    page: s.page.clone(),
                    id: b.id.clone(),
                    name: b.name.clone().unwrap_or_default(),
                    line,
                    chainage_km: b.chainage_km.map_or_else(String::new, |c| fixed(c, 3)),
                    span_m: fixed(b.span_m, 2),
                    f1_hz: fixed(b.frequencies_hz[0], 3),
                    proposed_kmh: fixed(b.proposed_speed_kmh, 1),
                    permissible_kmh: b
                        .permissible_speed_kmh
                        .map_or_else(|| "none".into(), |v| fixed(v, 1)),
                    governing_rule: b.governing_rule.clone().unwrap_or_else(|| "-".into()),
                    governing,
                    verdict: b.verdict.to_uppercase(),
                    pass: b.verdict == "pass",
                    new_group: false,
                },
            )
        })
        .collect();
    rows.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut rows: Vec<SummaryRow> = rows.into_iter().map(|r| r.3).collect();
    for i in 0..rows.len() {
        rows[i].new_group = i == 0 || rows[i].line != rows[i - 1].line;
    }
    (rows, lines)
}

fn names(ids: &[String]) -> String {
    let mut s = ids
        .iter()
        .take(MAX_NAMED)
        .cloned()
        .collect::<Vec<_>>()
        .join(", ");
    if ids.len() > MAX_NAMED {
        s += &format!(" and {} more (see the table)", ids.len() - MAX_NAMED);
    }
    s
}

fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// The next swept speed above the permissible speed (where the governing check fails).
fn next_speed(b: &BridgeResult) -> Option<f64> {
    b.speeds
        .iter()
        .map(|s| s.speed_m_per_s)
        .filter(|v| b.permissible_speed_m_per_s.is_none_or(|p| *v > p))
        .find(|v| {
            b.speeds
                .iter()
                .any(|s| s.speed_m_per_s == *v && !s.all_pass)
        })
}

/// The cover's key findings (see [`super::ReportData::key_findings`]).
pub(crate) fn key_findings(r: &AssessResults, bridges: &[BridgeSection]) -> Vec<String> {
    let n = r.bridges.len();
    let failed = r.bridges.iter().filter(|b| b.verdict != "pass").count();
    let mut out = vec![if failed == 0 {
        format!(
            "{} at {} proposed speed.",
            if n == 1 {
                "The bridge passes".to_string()
            } else {
                format!("All {n} bridges pass")
            },
            if n == 1 { "its" } else { "their" }
        )
    } else {
        format!(
            "{failed} of {n} bridge{} fail{} at {} proposed speed.",
            if n == 1 { "" } else { "s" },
            if failed == 1 { "s" } else { "" },
            if failed == 1 { "its" } else { "their" }
        )
    }];
    let margin = |b: &BridgeResult| {
        b.permissible_speed_kmh.unwrap_or(f64::NEG_INFINITY) - b.proposed_speed_kmh
    };
    let mut order: Vec<&BridgeResult> = r
        .bridges
        .iter()
        .filter(|b| failed == 0 || b.verdict != "pass")
        .filter(|b| b.governing_rule.is_some())
        .collect();
    order.sort_by(|a, c| margin(a).total_cmp(&margin(c)).then(a.id.cmp(&c.id)));
    if failed == 0 {
        order.truncate(1);
    }
    for b in order.iter().take(MAX_NAMED) {
        let Some(g) = bridges
            .iter()
            .find(|x| x.id == b.id)
            .and_then(|x| x.governing.as_ref())
        else {
            continue;
        };
        out.push(format!(
            "{}{}: {} against the proposed {} km/h, governed by {}.",
            if failed == 0 { "Smallest margin, " } else { "" },
            b.id,
            b.permissible_speed_kmh.map_or_else(
                || "no swept speed passes".to_string(),
                |p| format!("permissible {} km/h", fixed(p, 1))
            ),
            fixed(b.proposed_speed_kmh, 1),
            g.short
        ));
    }
    if failed > MAX_NAMED {
        out.push(format!(
            "… and {} more failing bridges (see the inventory table).",
            failed - MAX_NAMED
        ));
    }
    out
}

/// The executive summary's sentences and the recommended restrictions.
#[allow(clippy::too_many_lines)]
pub(crate) fn executive_summary(
    inp: &Inputs<'_>,
    bridges: &[BridgeSection],
    basis: &DesignBasis,
) -> (Vec<String>, Vec<String>) {
    let r = inp.results;
    let s = &r.settings;
    let n = r.bridges.len();
    let mut out = Vec::new();
    let lines: Vec<&str> = {
        let mut l: Vec<&str> = r.bridges.iter().filter_map(|b| b.line.as_deref()).collect();
        l.sort_unstable();
        l.dedup();
        l
    };
    let proposed: Vec<f64> = r.bridges.iter().map(|b| b.proposed_speed_kmh).collect();
    let (pmin, pmax) = proposed
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    let proposed_text = if pmin == pmax {
        format!("a proposed speed of {} km/h", fixed(pmin, 0))
    } else {
        format!(
            "proposed speeds of {}–{} km/h",
            fixed(pmin, 0),
            fixed(pmax, 0)
        )
    };
    out.push(format!(
        "This report assesses {}{} for {proposed_text}: each was simulated with the train {} \
         crossing it at speeds from {} to {} km/h on track class{} {}, and its responses were \
         checked against the rule sets {}.",
        plural(n, "bridge", "bridges"),
        if lines.is_empty() {
            String::new()
        } else {
            format!(" on {}", plural(lines.len(), "line", "lines"))
        },
        s.train,
        fixed(s.speed_min_m_per_s * 3.6, 1),
        fixed(s.speed_max_m_per_s * 3.6, 1),
        if s.tracks.len() == 1 { "" } else { "es" },
        s.tracks.join(", "),
        s.rule_sets.join(", ")
    ));
    let failing: Vec<&BridgeResult> = r.bridges.iter().filter(|b| b.verdict != "pass").collect();
    let section = |id: &str| bridges.iter().find(|x| x.id == id);
    if failing.is_empty() {
        out.push(format!(
            "{} at {}.",
            if n == 1 {
                "The bridge passes every check".to_string()
            } else {
                format!("All {n} bridges pass every check")
            },
            if pmin == pmax {
                format!("the proposed {} km/h", fixed(pmin, 0))
            } else {
                "their proposed speeds".to_string()
            }
        ));
    } else {
        let ids: Vec<String> = failing.iter().map(|b| b.id.clone()).collect();
        out.push(format!(
            "{} of {n} fail at {}: {}.",
            plural(failing.len(), "bridge", "bridges"),
            if failing.len() == 1 {
                "its proposed speed"
            } else {
                "their proposed speeds"
            },
            names(&ids)
        ));
        for b in failing.iter().take(MAX_NAMED) {
            let gov = section(&b.id).and_then(|x| x.governing.as_ref());
            out.push(format!(
                "{} can take {} against the proposed {} km/h{}",
                b.id,
                b.permissible_speed_kmh.map_or_else(
                    || "no swept speed".to_string(),
                    |p| format!("{} km/h", fixed(p, 1))
                ),
                fixed(b.proposed_speed_kmh, 1),
                gov.map_or_else(
                    || ".".to_string(),
                    |g| format!("; governed by {}.", g.short)
                )
            ));
        }
    }
    // The others: their permissible speeds and what sets them.
    let passing: Vec<&BridgeResult> = r.bridges.iter().filter(|b| b.verdict == "pass").collect();
    if !passing.is_empty() {
        let limited: Vec<&&BridgeResult> = passing
            .iter()
            .filter(|b| b.governing_rule.is_some())
            .collect();
        if !limited.is_empty() {
            let worst = limited
                .iter()
                .min_by(|a, c| {
                    let m = |b: &BridgeResult| {
                        b.permissible_speed_kmh.unwrap_or(f64::NEG_INFINITY) - b.proposed_speed_kmh
                    };
                    m(a).total_cmp(&m(c)).then(a.id.cmp(&c.id))
                })
                .map(|b| {
                    format!(
                        " The smallest margin is {}'s: permissible {} km/h against the proposed {} km/h.",
                        b.id,
                        b.permissible_speed_kmh.map_or_else(|| "-".into(), |p| fixed(p, 1)),
                        fixed(b.proposed_speed_kmh, 1)
                    )
                })
                .unwrap_or_default();
            let list: Vec<String> = limited
                .iter()
                .take(MAX_NAMED)
                .map(|b| {
                    format!(
                        "{} {} km/h ({})",
                        b.id,
                        b.permissible_speed_kmh
                            .map_or_else(|| "-".into(), |p| fixed(p, 1)),
                        b.governing_rule.as_deref().unwrap_or("-")
                    )
                })
                .collect();
            out.push(format!(
                "The permissible speed{} of the passing bridge{} {} set by a check failing above it: {}{}.{worst}",
                if limited.len() == 1 { "" } else { "s" },
                if limited.len() == 1 { "" } else { "s" },
                if limited.len() == 1 { "is" } else { "are" },
                list.join(", "),
                if limited.len() > MAX_NAMED {
                    format!(" and {} more (see the table)", limited.len() - MAX_NAMED)
                } else {
                    String::new()
                }
            ));
        }
        let free: Vec<String> = passing
            .iter()
            .filter(|b| b.governing_rule.is_none())
            .map(|b| b.id.clone())
            .collect();
        if !free.is_empty() {
            out.push(format!(
                "For {} every check passes up to the end of the sweep, {} km/h: {}.",
                names(&free),
                fixed(s.speed_max_m_per_s * 3.6, 0),
                if free.len() == 1 {
                    "its permissible speed is not limited within the swept range"
                } else {
                    "their permissible speeds are not limited within the swept range"
                }
            ));
        }
    }
    // What governs, counted.
    let mut governing: BTreeMap<&str, usize> = BTreeMap::new();
    for b in &r.bridges {
        if let Some(g) = b.governing_rule.as_deref() {
            *governing.entry(g).or_default() += 1;
        }
    }
    if governing.len() > 1 || (n > 1 && !governing.is_empty()) {
        let mut g: Vec<(&str, usize)> = governing.into_iter().collect();
        g.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(b.0)));
        out.push(format!(
            "Governing rules: {}.",
            g.iter()
                .map(|(id, k)| format!("{id} ({})", plural(*k, "bridge", "bridges")))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    if !basis.caveats.is_empty() {
        let mut topics: Vec<&str> = Vec::new();
        for c in &basis.caveats {
            if !topics.contains(&c.topic.as_str()) {
                topics.push(&c.topic);
            }
        }
        out.push(format!(
            "The design basis lists {} input caveat{} that bear on these results: {}.",
            basis.caveats.len(),
            if basis.caveats.len() == 1 { "" } else { "s" },
            topics.join("; ")
        ));
    }
    // Recommended restrictions.
    let mut rec = Vec::new();
    for b in &failing {
        let next = next_speed(b);
        rec.push(match b.permissible_speed_kmh {
            Some(p) => format!(
                "{}: restrict the line speed over the bridge to at most {} km/h, the highest \
                 swept speed at which every check passes{}, or strengthen or re-assess the \
                 bridge for the proposed {} km/h.",
                b.id,
                fixed(p, 1),
                next.map_or_else(String::new, |v| format!(
                    " (the next swept speed, {} km/h, fails)",
                    fixed(v * 3.6, 1)
                )),
                fixed(b.proposed_speed_kmh, 1)
            ),
            None => format!(
                "{}: no swept speed passes (the lowest, {} km/h, fails): the bridge cannot be \
                 cleared for this train on this analysis; it needs strengthening or a detailed \
                 re-assessment.",
                b.id,
                fixed(s.speed_min_m_per_s * 3.6, 1)
            ),
        });
    }
    if rec.is_empty() {
        rec.push(format!(
            "No speed restriction is needed at the proposed speed{}.",
            if n == 1 { "" } else { "s" }
        ));
    }
    (out, rec)
}
