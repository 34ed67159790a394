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

use super::chapter::{self, verdict_class, verdict_word};
use super::{fixed, sig, BridgeSection, DesignBasis, Inputs};
use crate::assess::{AssessResults, BridgeResult, Governing, SpeedVerdict};
use crate::compliance::{LimitedBy, Verdict};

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
    /// "PASS", "FAIL", "OUT OF SCOPE".
    pub verdict: String,
    /// `pass`, `fail`, `oos`.
    pub verdict_class: String,
    /// Limit speed, km/h ("none" when the lowest assessed speed does not pass).
    pub limit_kmh: String,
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
                || "no governing case".into(),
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
                    governing_rule: b
                        .governing
                        .as_ref()
                        .map_or_else(|| "-".into(), |g| g.rule.rule_id.clone()),
                    governing,
                    verdict: verdict_word(b.verdict).into(),
                    verdict_class: verdict_class(b.verdict).into(),
                    limit_kmh: b
                        .limit_speed_kmh
                        .map_or_else(|| "none".into(), |v| fixed(v, 1)),
                    pass: b.verdict == Verdict::Pass,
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

/// The cover's key findings (see [`super::ReportData::key_findings`]).
pub(crate) fn key_findings(r: &AssessResults, bridges: &[BridgeSection]) -> Vec<String> {
    let n = r.bridges.len();
    let failed = r.bridges_failed;
    let oos = r.bridges_out_of_scope;
    let not_passing = failed + oos;
    let mut out = vec![if not_passing == 0 {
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
        let mut parts = Vec::new();
        if failed > 0 {
            parts.push(format!(
                "{failed} fail{}",
                if failed == 1 { "s" } else { "" }
            ));
        }
        if oos > 0 {
            parts.push(format!("{oos} cannot be certified (out of scope)"));
        }
        format!(
            "Of {}, {} at {} proposed speed.",
            plural(n, "bridge", "bridges"),
            parts.join(" and "),
            if n == 1 { "its" } else { "their" }
        )
    }];
    let margin = |b: &BridgeResult| {
        b.permissible_speed_kmh.unwrap_or(f64::NEG_INFINITY) - b.proposed_speed_kmh
    };
    let mut order: Vec<&BridgeResult> = r
        .bridges
        .iter()
        .filter(|b| not_passing == 0 || b.verdict != Verdict::Pass)
        .filter(|b| b.governing.is_some())
        .collect();
    order.sort_by(|a, c| margin(a).total_cmp(&margin(c)).then(a.id.cmp(&c.id)));
    if not_passing == 0 {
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
        let fails_on = fails_on_other_rule(b);
        out.push(format!(
            "{}{}: {} against the proposed {} km/h; governed by {}{}{fails_on}.",
            if not_passing == 0 {
                "Smallest margin, "
            } else {
                ""
            },
            b.id,
            b.permissible_speed_kmh.map_or_else(
                || "no permissible speed".to_string(),
                |p| format!("permissible {} km/h", fixed(p, 1))
            ),
            fixed(b.proposed_speed_kmh, 1),
            g.short,
            if g.refined {
                " (refined value of the solution check)"
            } else {
                ""
            }
        ));
    }
    if not_passing > MAX_NAMED {
        out.push(format!(
            "… and {} more {} that {} not pass (see the inventory table).",
            not_passing - MAX_NAMED,
            if not_passing - MAX_NAMED == 1 {
                "bridge"
            } else {
                "bridges"
            },
            if not_passing - MAX_NAMED == 1 {
                "does"
            } else {
                "do"
            }
        ));
    }
    out
}

/// "; at the proposed speed it fails on RULE (SET): value > limit … at v km/h" for a bridge
/// that fails at its proposed speed on another rule than the one that sets its permissible
/// speed (e.g. a rule's scope ends below the proposed speed, and a limit is exceeded above
/// it); empty otherwise.
fn fails_on_other_rule(b: &BridgeResult) -> String {
    failure_beside(&b.at_proposed_speed, b.governing.as_ref())
}

/// [`fails_on_other_rule`] from the verdict at the proposed speed and the governing case.
fn failure_beside(at: &SpeedVerdict, governing: Option<&Governing>) -> String {
    at.worst
        .as_ref()
        .filter(|w| {
            at.verdict == Verdict::Fail
                && w.cause == LimitedBy::Failure
                && governing.is_none_or(|g| {
                    g.cause != LimitedBy::Failure || g.rule.rule_id != w.rule.rule_id
                })
        })
        .map_or(String::new(), |w| {
            format!(
                "; at the proposed speed it fails on {} at {} km/h",
                chapter::rule_short(&w.rule, LimitedBy::Failure),
                fixed(w.speed_kmh, 1)
            )
        })
}

/// "failure", "the end of RULE's range of validity", "the end of the sweep".
fn limited_short(b: &BridgeResult) -> String {
    match b.permissible_speed_limited_by {
        LimitedBy::Failure => "a failure".into(),
        LimitedBy::Validity => b.governing.as_ref().map_or_else(
            || "the end of a governing rule's validity".into(),
            |g| format!("the end of {}'s range of validity", g.rule.rule_id),
        ),
        LimitedBy::EndOfSweep => "the end of the sweep".into(),
    }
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
    let margin = s.speed_margin_factor;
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
    let list = |v: &[String]| {
        if v.is_empty() {
            "none".to_string()
        } else {
            v.join(", ")
        }
    };
    out.push(format!(
        "This report assesses {}{} for {proposed_text}: each was simulated with the train {} \
         crossing it at speeds from {} to {} km/h on track class{} {}{}. The rule sets {} govern \
         the verdict; {} are shown beside it for comparison only.",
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
        match s.irregularity_class {
            Some(c) => format!(
                ", FRA irregularity class {c} with {} (statistic {})",
                plural(s.seeds.len(), "seed", "seeds"),
                s.seed_statistic.word()
            ),
            None => ", smooth rail".into(),
        },
        list(&s.governing_rule_sets),
        list(&s.informative_rule_sets)
    ));
    out.push(format!(
        "A line speed is permissible only if every speed up to {} × it passes (EN 1991-2 \
         §6.4.6.2(1)); the limit speed of each bridge is bisected to {} km/h.",
        sig(margin),
        sig(s.speed_resolution_kmh)
    ));
    let section = |id: &str| bridges.iter().find(|x| x.id == id);
    let failing: Vec<&BridgeResult> = r
        .bridges
        .iter()
        .filter(|b| b.verdict == Verdict::Fail)
        .collect();
    let oos: Vec<&BridgeResult> = r
        .bridges
        .iter()
        .filter(|b| b.verdict == Verdict::OutOfScope)
        .collect();
    if failing.is_empty() && oos.is_empty() {
        out.push(format!(
            "{} at {}.",
            if n == 1 {
                "The bridge passes every governing check".to_string()
            } else {
                format!("All {n} bridges pass every governing check")
            },
            if pmin == pmax {
                format!("the proposed {} km/h", fixed(pmin, 0))
            } else {
                "their proposed speeds".to_string()
            }
        ));
    }
    let ids = |v: &[&BridgeResult]| v.iter().map(|b| b.id.clone()).collect::<Vec<_>>();
    if !failing.is_empty() {
        out.push(format!(
            "{} of {n} fail{} at {}: {}.",
            plural(failing.len(), "bridge", "bridges"),
            if failing.len() == 1 { "s" } else { "" },
            if failing.len() == 1 {
                "its proposed speed"
            } else {
                "their proposed speeds"
            },
            names(&ids(&failing))
        ));
    }
    if !oos.is_empty() {
        out.push(format!(
            "{} of {n} cannot be certified at {} proposed speed: {}. No governing rule fails \
             there, but the governing rules do not cover every speed up to {} × the proposed \
             speed (a rule's range of validity ends, or the sweep ends).",
            plural(oos.len(), "bridge", "bridges"),
            if oos.len() == 1 { "its" } else { "their" },
            names(&ids(&oos)),
            sig(margin)
        ));
    }
    for b in failing.iter().chain(&oos).take(MAX_NAMED) {
        let gov = section(&b.id).and_then(|x| x.governing.as_ref());
        out.push(format!(
            "{} can take {} against the proposed {} km/h{}",
            b.id,
            match (b.permissible_speed_kmh, b.limit_speed_kmh) {
                (Some(p), Some(l)) => format!(
                    "{} km/h (limit speed {} km/h over the margin {}, set by {})",
                    fixed(p, 1),
                    fixed(l, 1),
                    sig(margin),
                    limited_short(b)
                ),
                _ => "no speed of the sweep".to_string(),
            },
            fixed(b.proposed_speed_kmh, 1),
            gov.map_or_else(
                || format!("{}.", fails_on_other_rule(b)),
                |g| format!(
                    "; governed by {}{}{}.",
                    g.short,
                    if g.refined {
                        " (the refined value of the solution check)"
                    } else {
                        ""
                    },
                    fails_on_other_rule(b)
                )
            )
        ));
    }
    // The others: their permissible speeds and what sets them.
    let passing: Vec<&BridgeResult> = r
        .bridges
        .iter()
        .filter(|b| b.verdict == Verdict::Pass)
        .collect();
    if !passing.is_empty() {
        let limited: Vec<&&BridgeResult> = passing
            .iter()
            .filter(|b| b.permissible_speed_limited_by != LimitedBy::EndOfSweep)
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
            let items: Vec<String> = limited
                .iter()
                .take(MAX_NAMED)
                .map(|b| {
                    format!(
                        "{} {} km/h ({}, {})",
                        b.id,
                        b.permissible_speed_kmh
                            .map_or_else(|| "-".into(), |p| fixed(p, 1)),
                        b.governing
                            .as_ref()
                            .map_or("-", |g| g.rule.rule_id.as_str()),
                        limited_short(b)
                    )
                })
                .collect();
            out.push(format!(
                "The permissible line speed{} of the passing bridge{} {}: {}{}.{worst}",
                if limited.len() == 1 { "" } else { "s" },
                if limited.len() == 1 { "" } else { "s" },
                if limited.len() == 1 { "is" } else { "are" },
                items.join(", "),
                if limited.len() > MAX_NAMED {
                    format!(" and {} more (see the table)", limited.len() - MAX_NAMED)
                } else {
                    String::new()
                }
            ));
        }
        let free: Vec<String> = passing
            .iter()
            .filter(|b| b.permissible_speed_limited_by == LimitedBy::EndOfSweep)
            .map(|b| b.id.clone())
            .collect();
        if !free.is_empty() {
            out.push(format!(
                "For {} every assessed speed passes up to the end of the sweep, {} km/h: {} \
                 the end of the sweep over the margin, not a limit of the bridge.",
                names(&free),
                fixed(s.speed_max_m_per_s * 3.6, 0),
                if free.len() == 1 {
                    "its permissible speed is"
                } else {
                    "their permissible speeds are"
                }
            ));
        }
    }
    // What governs, counted.
    let mut governing: BTreeMap<&str, usize> = BTreeMap::new();
    for b in &r.bridges {
        if let Some(g) = &b.governing {
            if g.cause != LimitedBy::EndOfSweep {
                *governing.entry(g.rule.rule_id.as_str()).or_default() += 1;
            }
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
    // The solution check.
    let checked: Vec<&BridgeResult> = r
        .bridges
        .iter()
        .filter(|b| !b.solution_check.is_empty())
        .collect();
    if !checked.is_empty() {
        let refined: Vec<String> = checked
            .iter()
            .filter(|b| b.solution_check.iter().any(|c| !c.converged))
            .map(|b| b.id.clone())
            .collect();
        let unsettled: Vec<String> = checked
            .iter()
            .filter(|b| b.solution_check.iter().any(|c| !c.settled()))
            .map(|b| b.id.clone())
            .collect();
        let tol = checked[0].solution_check[0].tolerance;
        out.push(if refined.is_empty() {
            format!(
                "The governing and proposed-speed cases of {} were re-run with half the time \
                 step and half the element length: every value changed by at most {} %.",
                plural(checked.len(), "bridge", "bridges"),
                sig(tol * 100.0)
            )
        } else {
            format!(
                "The governing and proposed-speed cases of {} were re-run with half the time \
                 step and half the element length; for {} a value changed by more than {} %, \
                 was refined once more in that direction (a quarter), and the finest value is \
                 the one used in the verdict{}.",
                plural(checked.len(), "bridge", "bridges"),
                names(&refined),
                sig(tol * 100.0),
                if unsettled.is_empty() {
                    ", settled to the tolerance".to_string()
                } else {
                    format!(
                        "; for {} even that changed by more than the tolerance: those verdicts \
                         rest on a number the refinements have not settled",
                        names(&unsettled)
                    )
                }
            )
        });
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
    for b in failing.iter().chain(&oos) {
        rec.push(match (b.permissible_speed_kmh, b.limit_speed_kmh) {
            (Some(p), Some(l)) => format!(
                "{}: restrict the line speed over the bridge to at most {} km/h (the limit \
                 speed {} km/h{} over the margin {}; set by {}), or {} for the proposed {} km/h.",
                b.id,
                fixed(p, 1),
                fixed(l, 1),
                match b.limit_resolution_kmh {
                    Some(x) if x > 0.0 => format!(", known to {} km/h", sig(x)),
                    _ => String::new(),
                },
                sig(margin),
                limited_short(b),
                if b.verdict == Verdict::OutOfScope {
                    "assess it against a governing rule set valid at those speeds"
                } else {
                    "strengthen or re-assess the bridge"
                },
                fixed(b.proposed_speed_kmh, 1)
            ),
            _ => format!(
                "{}: the lowest assessed speed, {} km/h, does not pass: the bridge cannot be \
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

#[cfg(test)]
mod tests {
    //! The failure named beside the governing case, on hand-made records.
    use super::*;
    use crate::assess::GoverningRule;
    use crate::compliance::{SpeedState, SpeedVerdicts};
    use crate::report::chapter::tests::rule;

    fn case(cause: LimitedBy, kmh: f64, rule: GoverningRule) -> Governing {
        Governing {
            cause,
            speed_m_per_s: kmh / 3.6,
            speed_kmh: kmh,
            rule,
            tied_with: Vec::new(),
        }
    }

    fn at(verdict: Verdict, worst: Option<Governing>) -> SpeedVerdict {
        SpeedVerdict {
            speed_m_per_s: 40.0,
            speed_kmh: 144.0,
            checked_up_to_m_per_s: 48.0,
            verdict,
            worst,
            verdicts: SpeedVerdicts {
                speed_m_per_s: 40.0,
                state: SpeedState::Fail,
                verdicts: Vec::new(),
                quantities: Vec::new(),
            },
        }
    }

    #[test]
    fn a_failure_beside_a_validity_limit_is_named_and_the_same_failure_is_not_repeated() {
        let fail = case(LimitedBy::Failure, 174.0, rule("BV", 2.349, 2.0));
        let validity = case(LimitedBy::Validity, 162.8, rule("RDSO-CDA", 0.3, 0.4));
        let t = failure_beside(&at(Verdict::Fail, Some(fail.clone())), Some(&validity));
        assert_eq!(
            t,
            "; at the proposed speed it fails on BV (EN1990-A2): 2.349 m/s² > 2 m/s², \
             utilisation 1.175 at 174.0 km/h"
        );
        // The governing case is that failure: nothing to add.
        assert_eq!(
            failure_beside(&at(Verdict::Fail, Some(fail.clone())), Some(&fail)),
            ""
        );
        // A bridge out of scope at its proposed speed fails on nothing.
        assert_eq!(
            failure_beside(&at(Verdict::OutOfScope, Some(fail)), Some(&validity)),
            ""
        );
    }
}
