//! The decision on small hand-made verdict tables (issue 23's "Must show" tests).

use super::*;

/// A verdict of a rule with a given status and utilisation.
fn rv(
    id: &str,
    set: &str,
    kind: Kind,
    role: Role,
    q: Quantity,
    status: RuleStatus,
    u: Option<f64>,
) -> RuleVerdict {
    let policy = Policy::default();
    RuleVerdict {
        rule_id: id.into(),
        rule_set: set.into(),
        kind,
        role,
        governs: policy.governs(kind, role),
        quantity: Some(q),
        status,
        value: u,
        limit: u.map(|_| 1.0),
        utilisation: u,
        track: Some("R1".into()),
        seed: Some(1),
        reason: None,
        scope: None,
    }
}

fn limit(id: &str, set: &str, q: Quantity, u: f64) -> RuleVerdict {
    let status = if u > 1.0 {
        RuleStatus::Fail
    } else {
        RuleStatus::Pass
    };
    rv(id, set, Kind::Limit, Role::Governing, q, status, Some(u))
}

fn out_of_scope(id: &str, set: &str, q: Quantity, max_kmh: f64, v: f64) -> RuleVerdict {
    let mut r = rv(
        id,
        set,
        Kind::Limit,
        Role::Governing,
        q,
        RuleStatus::OutOfScope,
        None,
    );
    r.scope = Some(ScopeLimit {
        variable: "v_kmh".into(),
        unit: "km/h".into(),
        value: v * 3.6,
        min: None,
        max: Some(max_kmh),
    });
    r
}

fn table(rows: Vec<(f64, Vec<RuleVerdict>)>) -> Vec<SpeedVerdicts> {
    rows.into_iter()
        .map(|(v, verdicts)| SpeedVerdicts {
            speed_m_per_s: v,
            state: SpeedState::Pass,
            verdicts,
            quantities: Vec::new(),
        })
        .collect()
}

fn governing(v: &RuleVerdict) -> bool {
    v.governs
}

const IF: Quantity = Quantity::ImpactFactor;
const ACC: Quantity = Quantity::DeckAcceleration;

#[test]
fn all_pass_is_limited_by_the_end_of_the_sweep() {
    let t = table(
        [10.0, 20.0, 30.0]
            .iter()
            .map(|&v| (v, vec![limit("A", "X", IF, v / 40.0)]))
            .collect(),
    );
    let d = decide(&t, &governing, 1.0);
    assert_eq!(d.limit_speed_m_per_s, Some(30.0));
    assert_eq!(d.limited_by, LimitedBy::EndOfSweep);
    let g = d.governing.clone().unwrap();
    assert_eq!((g.speed_m_per_s, g.rules[0].rule_id.as_str()), (30.0, "A"));
    assert_eq!(d.bracket(), None);
}

#[test]
fn a_failure_sets_the_limit_and_the_governing_case() {
    let t = table(vec![
        (
            10.0,
            vec![limit("A", "X", IF, 0.5), limit("B", "X", ACC, 0.7)],
        ),
        (
            20.0,
            vec![limit("A", "X", IF, 0.9), limit("B", "X", ACC, 0.95)],
        ),
        (
            30.0,
            vec![limit("A", "X", IF, 1.3), limit("B", "X", ACC, 1.1)],
        ),
        (
            40.0,
            vec![limit("A", "X", IF, 0.8), limit("B", "X", ACC, 0.8)],
        ),
    ]);
    let d = decide(&t, &governing, 1.0);
    // Not continuous from the lowest beyond 30 m/s: 40 m/s passing again does not count.
    assert_eq!(d.limit_speed_m_per_s, Some(20.0));
    assert_eq!(d.first_non_pass_m_per_s, Some(30.0));
    assert_eq!(d.limited_by, LimitedBy::Failure);
    let g = d.governing.clone().unwrap();
    assert_eq!(g.rules.len(), 1);
    assert_eq!(g.rules[0].rule_id, "A");
    assert_eq!(g.rules[0].utilisation, Some(1.3));
    assert_eq!(d.bracket(), Some((20.0, 30.0)));
}

#[test]
fn a_tie_lists_every_tied_rule() {
    let t = table(vec![
        (
            10.0,
            vec![limit("A", "X", IF, 0.5), limit("B", "Y", IF, 0.5)],
        ),
        (
            20.0,
            vec![
                limit("A", "X", IF, 1.2),
                limit("B", "Y", IF, 1.2 * (1.0 + 1e-12)),
                limit("C", "Y", ACC, 1.1),
            ],
        ),
    ]);
    let d = decide(&t, &governing, 1.0);
    let ids: Vec<&str> = d
        .governing
        .as_ref()
        .unwrap()
        .rules
        .iter()
        .map(|r| r.rule_id.as_str())
        .collect();
    assert_eq!(ids, ["A", "B"]);
}

/// A rule outside its validity range never yields a permissible speed above that range.
#[test]
fn a_rule_out_of_its_validity_range_never_yields_a_speed_above_it() {
    let edge_kmh = 160.0;
    let rows = [30.0, 40.0, 44.444, 50.0, 60.0]
        .iter()
        .map(|&v| {
            let r = if v * 3.6 <= edge_kmh {
                limit("RDSO", "RDSO", IF, 0.5)
            } else {
                out_of_scope("RDSO", "RDSO", IF, edge_kmh, v)
            };
            (v, vec![r, limit("ACC", "EN", ACC, 0.3)])
        })
        .collect();
    let t = table(rows);
    let d = decide(&t, &governing, 1.2);
    assert_eq!(d.limited_by, LimitedBy::Validity);
    assert_eq!(d.limit_speed_m_per_s, Some(44.444));
    assert!(d.limit_speed_m_per_s.unwrap() * 3.6 <= edge_kmh);
    assert!(d.permissible_speed_m_per_s.unwrap() * 3.6 <= edge_kmh / 1.2);
    let g = d.governing.as_ref().unwrap();
    assert_eq!(g.cause, LimitedBy::Validity);
    assert_eq!(g.rules[0].rule_id, "RDSO");
    assert_eq!(g.rules[0].scope.as_ref().unwrap().max, Some(160.0));
    // The limit sits on the edge of validity: nothing to bisect.
    assert_eq!(next_probe(&d, &t, 1.0 / 3.6), None);
    // At 160 km/h line speed, 1.2 × 160 = 192 km/h is out of the rule's range.
    assert_eq!(
        d.verdict_at(160.0 / 3.6, &t, &governing),
        Verdict::OutOfScope
    );
    assert_eq!(d.verdict_at(130.0 / 3.6, &t, &governing), Verdict::Pass);
}

/// A quantity still covered by another governing rule is not out of scope.
#[test]
fn another_governing_rule_keeps_a_quantity_covered() {
    let t = table(vec![
        (
            10.0,
            vec![limit("R1", "A", IF, 0.5), limit("R2", "B", IF, 0.6)],
        ),
        (
            20.0,
            vec![
                out_of_scope("R1", "A", IF, 50.0, 20.0),
                limit("R2", "B", IF, 0.7),
            ],
        ),
    ]);
    let d = decide(&t, &governing, 1.0);
    assert_eq!(d.limited_by, LimitedBy::EndOfSweep);
    assert_eq!(d.limit_speed_m_per_s, Some(20.0));
}

#[test]
fn a_screening_rule_never_fails_a_bridge() {
    let screen = |u: f64| {
        rv(
            "F1",
            "EN1991-2",
            Kind::Screening,
            Role::Governing,
            Quantity::F1,
            RuleStatus::Fail,
            Some(u),
        )
    };
    let t = table(vec![
        (10.0, vec![screen(1.5), limit("A", "X", IF, 0.5)]),
        (20.0, vec![screen(1.5), limit("A", "X", IF, 0.6)]),
    ]);
    let d = decide(&t, &governing, 1.0);
    assert_eq!(d.limited_by, LimitedBy::EndOfSweep);
    assert_eq!(d.verdict_at(20.0, &t, &governing), Verdict::Pass);
    assert!(d
        .governing
        .unwrap()
        .rules
        .iter()
        .all(|r| r.kind != Kind::Screening));
}

#[test]
fn an_informative_set_never_changes_the_verdict() {
    let info = |u: f64| {
        rv(
            "AASHTO",
            "AASHTO",
            Kind::Limit,
            Role::Informative,
            IF,
            if u > 1.0 {
                RuleStatus::Fail
            } else {
                RuleStatus::Pass
            },
            Some(u),
        )
    };
    let base = vec![
        (10.0, vec![limit("A", "X", IF, 0.5)]),
        (20.0, vec![limit("A", "X", IF, 0.6)]),
    ];
    let with_info: Vec<(f64, Vec<RuleVerdict>)> = base
        .iter()
        .map(|(v, r)| {
            let mut r = r.clone();
            r.push(info(3.0));
            (*v, r)
        })
        .collect();
    let (a, b) = (table(base), table(with_info));
    let (da, db) = (decide(&a, &governing, 1.2), decide(&b, &governing, 1.2));
    assert_eq!(da, db);
    assert_eq!(db.verdict_at(15.0, &b, &governing), Verdict::Pass);
    // The informative set's own side-by-side decision sees its failure.
    let only = |v: &RuleVerdict| v.rule_set == "AASHTO";
    assert_eq!(decide(&b, &only, 1.2).limit_speed_m_per_s, None);
}

#[test]
fn comfort_and_environmental_rules_govern_only_when_asked() {
    let asked = Policy {
        comfort_governs: true,
        environmental_governs: false,
    };
    assert!(asked.governs(Kind::Comfort, Role::Governing));
    assert!(!Policy::default().governs(Kind::Comfort, Role::Governing));
    assert!(!asked.governs(Kind::Environmental, Role::Governing));
    let env = Policy {
        comfort_governs: false,
        environmental_governs: true,
    };
    assert!(env.governs(Kind::Environmental, Role::Governing));
    assert!(!env.governs(Kind::Environmental, Role::Informative));
    for p in [Policy::default(), asked, env] {
        assert!(p.governs(Kind::Limit, Role::Governing));
        assert!(!p.governs(Kind::Limit, Role::Informative));
        assert!(!p.governs(Kind::Screening, Role::Governing));
        assert!(!p.governs(Kind::Informative, Role::Governing));
    }
}

#[test]
fn nothing_governing_is_out_of_scope_not_a_pass() {
    let t = table(vec![(
        10.0,
        vec![rv(
            "S",
            "X",
            Kind::Comfort,
            Role::Governing,
            Quantity::SperlingWz,
            RuleStatus::Pass,
            Some(0.5),
        )],
    )]);
    let d = decide(&t, &governing, 1.0);
    assert_eq!(d.limit_speed_m_per_s, None);
    assert_eq!(d.limited_by, LimitedBy::Validity);
}

/// The margin factor moves the permissible speed by exactly that factor.
#[test]
fn the_margin_divides_the_permissible_speed_exactly() {
    let t = table(
        (1..=10)
            .map(|i| {
                let v = 10.0 * f64::from(i);
                (v, vec![limit("A", "X", IF, v / 75.0)])
            })
            .collect(),
    );
    let d1 = decide(&t, &governing, 1.0);
    assert_eq!(d1.limit_speed_m_per_s, Some(70.0));
    for m in [1.0, 1.1, 1.2, 1.5] {
        let d = decide(&t, &governing, m);
        assert_eq!(d.limit_speed_m_per_s, d1.limit_speed_m_per_s);
        assert_eq!(d.permissible_speed_m_per_s, Some(70.0 / m));
        assert_eq!(d.permissible_speed_m_per_s.unwrap() * m, 70.0);
    }
    // Line speed 60 m/s: with margin 1.0 every speed up to 60 passes; with 1.2, 72 fails.
    assert_eq!(
        decide(&t, &governing, 1.0).verdict_at(60.0, &t, &governing),
        Verdict::Pass
    );
    assert_eq!(
        decide(&t, &governing, 1.2).verdict_at(60.0, &t, &governing),
        Verdict::Fail
    );
}

/// Bisection brackets the limit to the stated resolution: a synthetic response whose governing
/// rule fails above 47.123 m/s, refined from a 10 m/s grid.
#[test]
fn bisection_brackets_the_limit_to_the_resolution() {
    let threshold = 47.123;
    let row = |v: f64| (v, vec![limit("A", "X", IF, v / threshold)]);
    let mut t = table((1..=8).map(|i| row(10.0 * f64::from(i))).collect());
    let resolution = 1.0 / 3.6;
    let mut probes = 0;
    loop {
        let d = decide(&t, &governing, 1.2);
        let Some(v) = next_probe(&d, &t, resolution) else {
            let (lo, hi) = d.bracket().unwrap();
            assert!(lo <= threshold && threshold < hi, "{lo} {hi}");
            assert!(hi - lo <= resolution, "{lo} {hi}");
            assert_eq!(d.limit_speed_m_per_s, Some(lo));
            break;
        };
        probes += 1;
        assert!(probes < 20);
        t.extend(table(vec![row(v)]));
        t.sort_by(|a, b| a.speed_m_per_s.total_cmp(&b.speed_m_per_s));
    }
    // 10 m/s down to 0.278 m/s: ceil(log2(36)) = 6 halvings.
    assert_eq!(probes, 6);
}

/// Where the limit is the end of a validity range on the speed, the edge itself is assessed and
/// the limit is exact.
#[test]
fn a_validity_edge_is_assessed_exactly() {
    let edge_kmh = 160.0;
    let row = |v: f64| {
        let r = if v * 3.6 <= edge_kmh {
            limit("R", "R", IF, 0.5)
        } else {
            out_of_scope("R", "R", IF, edge_kmh, v)
        };
        (v, vec![r])
    };
    let mut t = table(vec![row(40.0), row(50.0)]);
    let d = decide(&t, &governing, 1.0);
    let probe = next_probe(&d, &t, 0.1).unwrap();
    assert_eq!(probe, 44.444);
    t.insert(1, table(vec![row(probe)]).remove(0));
    let d = decide(&t, &governing, 1.0);
    assert_eq!(d.limit_speed_m_per_s, Some(44.444));
    assert_eq!(next_probe(&d, &t, 0.1), None);
}

#[test]
fn the_run_check_without_utilisation_governs_a_failure() {
    let run = RuleVerdict {
        quantity: None,
        utilisation: None,
        ..rv(
            "SPANCHECK-RUN",
            BUILTIN_RULE_SET,
            Kind::Limit,
            Role::Governing,
            IF,
            RuleStatus::Fail,
            None,
        )
    };
    let t = table(vec![
        (10.0, vec![limit("A", "X", IF, 0.5)]),
        (20.0, vec![limit("A", "X", IF, 1.5), run]),
    ]);
    let d = decide(&t, &governing, 1.0);
    assert_eq!(d.governing.unwrap().rules[0].rule_id, "SPANCHECK-RUN");
}
