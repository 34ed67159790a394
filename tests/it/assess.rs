//! `spancheck assess` end to end on a small inventory (2 bridges × 2 track classes × 6 speeds
//! × 1 seed, two-coach train): outputs, exit codes, determinism across thread counts, and the
//! documented errors.

use crate::common::{repo, spancheck};
use std::path::{Path, PathBuf};

const FIXTURE: &str = "tests/fixtures/inventories/small.toml";

fn tmp(name: &str) -> PathBuf {
    let d = tempfile::Builder::new().prefix(name).tempdir().unwrap();
    d.keep()
}

fn assess(inventory: &Path, out: &Path, extra: &[&str]) -> (i32, String, String) {
    let mut args = vec![
        "assess",
        inventory.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    args.extend_from_slice(extra);
    spancheck(&args)
}

#[test]
fn small_inventory_end_to_end() {
    let out = tmp("assess-e2e");
    let (code, stdout, stderr) = assess(&repo(FIXTURE), &out, &[]);
    // The fixture asks for "acceptable" comfort, so EN 1990 A2 bv = 2.0 m/s² governs. With the
    // 1.2 margin the proposed 180 km/h (50 m/s) needs every speed up to 60 m/s to pass: S-31.9
    // fails bv at 60 m/s (2.04 / 2.13 m/s² with no track / on R2, seed 7), S-19.4 passes there
    // (1.81 / 1.89) and fails from 70 m/s on (2.12 / 2.14).
    assert_eq!(code, 1, "{stdout}{stderr}");
    assert!(
        stdout.contains("S-19.4") && stdout.contains("S-31.9"),
        "{stdout}"
    );
    assert!(
        stdout.contains("FAIL") && stdout.contains("PASS"),
        "{stdout}"
    );
    assert!(stdout.contains("2 bridges: 1 pass, 1 fail"), "{stdout}");
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    assert_eq!(r["schema_version"], 3);
    let bridges = r["bridges"].as_array().unwrap();
    assert_eq!(bridges.len(), 2);
    for b in bridges {
        assert_eq!(
            b["runs"].as_array().unwrap().len(),
            2 * 6,
            "2 tracks × (5 grid speeds + the proposed 50 m/s) × 1 seed"
        );
        assert_eq!(b["speeds"].as_array().unwrap().len(), 6);
        assert!(b["frequencies_hz"][0].as_f64().unwrap() > 5.0);
        assert!(b["maxima"]["impact_factor"]["value"].is_number());
        for run in b["runs"].as_array().unwrap() {
            let status = run["status"].as_str().unwrap();
            assert!(["ok", "contact_lost", "diverged", "failed"].contains(&status));
            if status == "diverged" || status == "failed" {
                // Never a normal-looking number for a run that did not complete.
                assert!(run["max_midspan_displacement_m"].is_null());
            }
        }
    }
    let b19 = &bridges[0];
    assert_eq!(b19["id"], "S-19.4");
    assert_eq!(b19["verdict"], "pass");
    assert_eq!(b19["limit_speed_m_per_s"], 60.0);
    assert!((b19["permissible_speed_m_per_s"].as_f64().unwrap() - 50.0).abs() < 1e-9);
    assert_eq!(b19["permissible_speed_limited_by"], "failure");
    // The governing case, whole: rule, set, kind, document, clause, speed, track, seed, value,
    // limit, utilisation.
    let g = &b19["governing"];
    assert_eq!(g["rule_id"], "EN1990-A2-BV-ACCEPTABLE");
    assert_eq!(g["rule_set"], "EN1990-A2");
    assert_eq!(g["kind"], "comfort");
    assert_eq!(g["clause"], "A2.4.4.3");
    assert_eq!(g["speed_m_per_s"], 70.0);
    assert_eq!(g["track"], "R2");
    assert_eq!(g["seed"], 7);
    assert_eq!(g["limit"], 2.0);
    assert!(g["value"].as_f64().unwrap() > 2.0 && g["utilisation"].as_f64().unwrap() > 1.0);
    assert!(
        stdout.contains("S-19.4: EN1990-A2-BV-ACCEPTABLE"),
        "{stdout}"
    );
    assert_eq!(b19["at_proposed_speed"]["checked_up_to_m_per_s"], 60.0);
    assert_eq!(bridges[1]["verdict"], "fail");
    assert_eq!(bridges[1]["limit_speed_m_per_s"], 50.0);
    assert_eq!(bridges[1]["governing"]["speed_m_per_s"], 60.0);
    // The informative sets (none here) and the environmental rules never govern: every
    // verdict that sets the limit is of a governing set.
    for b in bridges {
        for sv in b["speeds"].as_array().unwrap() {
            for v in sv["verdicts"].as_array().unwrap() {
                if v["governs"] == true {
                    assert_eq!(v["role"], "governing", "{v}");
                    assert!(
                        ["limit", "comfort"].contains(&v["kind"].as_str().unwrap()),
                        "{v}"
                    );
                }
            }
        }
    }
    let csv = std::fs::read_to_string(out.join("S-31.9.csv")).unwrap();
    assert!(csv.starts_with("track,speed_m_per_s,speed_kmh,seed,status,max_midspan_displacement_m"));
    assert_eq!(csv.lines().count(), 1 + 12);
    assert!(!out.join("results.json.tmp").exists());
}

#[test]
fn exit_code_flips_with_the_proposed_speed() {
    let text = std::fs::read_to_string(repo(FIXTURE)).unwrap();
    // Keep only the 19.4 m span, which passes up to 60 m/s and fails from 70 m/s on: 180 km/h
    // (checked to 1.2 × 50 = 60 m/s) passes, 240 km/h (checked to 80 m/s) fails.
    let start = text.find("[[bridge]]\nid = \"S-31.9\"").unwrap();
    let end = text.find("[[vehicle]]").unwrap();
    let one = format!("{}{}", &text[..start], &text[end..]);
    let dir = tmp("assess-flip");
    let pass_inv = dir.join("pass.toml");
    std::fs::write(&pass_inv, &one).unwrap();
    let fail_inv = dir.join("fail.toml");
    std::fs::write(
        &fail_inv,
        one.replace("proposed_speed_kmh = 180.0", "proposed_speed_kmh = 240.0"),
    )
    .unwrap();
    let (code, out, err) = assess(&pass_inv, &dir.join("a"), &[]);
    assert_eq!(code, 0, "{out}{err}");
    let (code, out, err) = assess(&fail_inv, &dir.join("b"), &[]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(out.contains("FAIL"), "{out}");
}

#[test]
fn results_are_identical_for_one_and_two_threads() {
    let a = tmp("assess-j1");
    let b = tmp("assess-j2");
    let (ca, _, ea) = assess(&repo(FIXTURE), &a, &["--jobs", "1", "--tracks", "R2"]);
    let (cb, _, eb) = assess(&repo(FIXTURE), &b, &["--jobs", "2", "--tracks", "R2"]);
    assert!(ca == 0 || ca == 1, "{ea}");
    assert_eq!(ca, cb, "{eb}");
    let ja = std::fs::read(a.join("results.json")).unwrap();
    let jb = std::fs::read(b.join("results.json")).unwrap();
    assert!(
        ja == jb,
        "results.json differs between --jobs 1 and --jobs 2"
    );
    assert_eq!(
        std::fs::read(a.join("S-19.4.csv")).unwrap(),
        std::fs::read(b.join("S-19.4.csv")).unwrap()
    );
}

#[test]
fn malformed_inventories_and_arguments_exit_2_with_located_messages() {
    let text = std::fs::read_to_string(repo(FIXTURE)).unwrap();
    let dir = tmp("assess-bad");
    let cases = [
        (
            text.replace("tracks = [\"none\", \"R2\"]", "tracks = [\"none\", \"R9\"]"),
            "sweep.tracks",
            "no [[track]] with id \"R9\"",
        ),
        (
            text.replace("speed_step_m_per_s = 10.0", "speed_step_m_per_s = -1.0"),
            "sweep.speed_step_m_per_s",
            "expected a finite number",
        ),
        (
            text.replace("irregularity_class = 6", "irregularity_class = 9"),
            "sweep.irregularity_class",
            "FRA class 1–6",
        ),
        (
            text.replace("span_m = 31.90", "span_m = 0.0"),
            "bridge \"S-31.9\".span_m",
            "expected a finite number in [1, 300] m",
        ),
        (
            text.replace(
                "damping_ratio = 0.02\n\n[[vehicle]]",
                "damping_ratio = 0.02\ntrack_type = \"slab\"\n\n[[vehicle]]",
            ),
            "track_type",
            "expected one of",
        ),
    ];
    for (i, (src, key, msg)) in cases.iter().enumerate() {
        let p = dir.join(format!("bad{i}.toml"));
        std::fs::write(&p, src).unwrap();
        let (code, _, err) = assess(&p, &dir.join(format!("o{i}")), &[]);
        assert_eq!(code, 2, "case {i}: {err}");
        assert!(
            err.contains(p.to_str().unwrap()) && err.contains(key) && err.contains(msg),
            "case {i}: {err}"
        );
        assert!(
            !dir.join(format!("o{i}")).join("results.json").exists(),
            "no results for bad input"
        );
    }
    let (code, _, err) = assess(&repo(FIXTURE), &dir.join("x"), &["--speeds", "10-20"]);
    assert_eq!(code, 2);
    assert!(err.contains("FROM:TO:STEP"), "{err}");
    let (code, _, err) = assess(
        &repo(FIXTURE),
        &dir.join("y"),
        &["--governing-rule-sets", "no-such-code"],
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--governing-rule-sets") && err.contains("no-such-code"),
        "{err}"
    );
    // An assessment names its governing rule sets: no silent "all".
    let none = dir.join("no-governing.toml");
    let cut = text
        .lines()
        .filter(|l| !l.starts_with("governing_rule_sets"))
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(&none, cut).unwrap();
    let (code, _, err) = assess(&none, &dir.join("w"), &[]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("[assessment] governing_rule_sets") && err.contains("no governing rule sets"),
        "{err}"
    );
    assert!(!dir.join("w").join("results.json").exists());
    let (code, _, err) = assess(&repo(FIXTURE), &dir.join("z"), &["--format", "docx"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("expected a comma-separated list of json, html, pdf"),
        "{err}"
    );
}

#[test]
fn keep_going_assesses_the_valid_bridges_and_lists_the_invalid() {
    let text = std::fs::read_to_string(repo(FIXTURE)).unwrap();
    let dir = tmp("assess-keep");
    let p = dir.join("one-bad.toml");
    std::fs::write(&p, text.replace("span_m = 19.40", "span_m = -19.40")).unwrap();
    // By default the invalid entry stops everything before any run.
    let (code, _, err) = assess(&p, &dir.join("a"), &["--tracks", "none"]);
    assert_eq!(code, 2);
    assert!(err.contains("span_m"), "{err}");
    assert!(!dir.join("a").join("results.json").exists());
    // With --keep-going the valid bridge is assessed and the invalid one listed; exit 2.
    let (code, out, err) = assess(&p, &dir.join("b"), &["--tracks", "none", "--keep-going"]);
    assert_eq!(code, 2, "{out}{err}");
    assert!(
        err.contains("skipped invalid bridge") && err.contains(":27:10:"),
        "{err}"
    );
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("b").join("results.json")).unwrap())
            .unwrap();
    assert_eq!(r["bridges"].as_array().unwrap().len(), 1);
    assert_eq!(r["bridges"][0]["id"], "S-31.9");
    assert!(r["invalid_bridges"][0].as_str().unwrap().contains("span_m"));
}

/// `--no-refinement` drops the speeds added around predicted resonances (the 990-run
/// seed-study benchmark is the bare grid), says so in `results.json` and in the manifest's
/// canonical command, and `verify` re-runs the assessment with it.
#[test]
fn no_refinement_runs_the_grid_only_and_verify_reproduces_it() {
    let dir = tmp("assess-no-refine");
    let text = std::fs::read_to_string(repo(FIXTURE)).unwrap().replace(
        "resonance_refinement = false",
        "resonance_refinement = true",
    );
    let inv = dir.join("refined.toml");
    std::fs::write(&inv, text).unwrap();
    let speeds = |out: &Path| -> (serde_json::Value, Vec<usize>) {
        let r: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap())
                .unwrap();
        let n = r["bridges"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| b["speeds"].as_array().unwrap().len())
            .collect();
        (r, n)
    };
    let args = [
        "--speeds",
        "60:100:20",
        "--tracks",
        "none",
        "--format",
        "json",
    ];
    let refined = dir.join("refined");
    let (code, so, se) = assess(&inv, &refined, &args);
    assert!(code == 0 || code == 1, "{so}{se}");
    let (r, n) = speeds(&refined);
    assert_eq!(r["settings"]["resonance_refinement"], true);
    // S-19.4 (f1 ≈ 10 Hz) has its n = 3 and n = 4 resonances (81, 60 m/s) in the range, so
    // refined speeds are added to its 3 grid speeds.
    assert!(n[0] > 3, "refined speed counts {n:?}");
    let grid = dir.join("grid");
    let mut with_flag = args.to_vec();
    with_flag.push("--no-refinement");
    let (code, so, se) = assess(&inv, &grid, &with_flag);
    assert!(code == 0 || code == 1, "{so}{se}");
    let (r, n) = speeds(&grid);
    assert_eq!(r["settings"]["resonance_refinement"], false);
    // 60, 80, 100 m/s, the proposed speed (50 m/s) and its margin speed (60 m/s, on the grid).
    assert_eq!(n, [4, 4]);
    let cmd: Vec<&str> = r["manifest"]["command"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert!(cmd.contains(&"--no-refinement"), "{cmd:?}");
    let results = grid.join("results.json");
    let (code, so, se) = spancheck(&["verify", results.to_str().unwrap(), "--all", "--quiet"]);
    assert_eq!(code, 0, "verify of a --no-refinement assessment: {so}{se}");
}

/// The fixture (its first `bridges` bridges, all with `None`) on track R2 with the tightest
/// solution-check tolerance the bounds allow (1e-4, at which every first refinement moves a
/// value beyond it), with the shipped rule tables and the overrides that pick the track.
fn tight_check(
    bridges: Option<usize>,
) -> (
    spancheck::model::Inventory,
    spancheck::codes::Codes,
    spancheck::assess::Overrides,
) {
    let mut inv = spancheck::model::inventory::load(&repo(FIXTURE)).unwrap();
    if let Some(n) = bridges {
        inv.bridges.truncate(n);
    }
    inv.assessment.solution_check_tolerance = 1e-4;
    let codes = spancheck::codes::load_dir(&repo("codes")).unwrap();
    let o = spancheck::assess::Overrides {
        tracks: Some(vec!["R2".into()]),
        ..spancheck::assess::Overrides::default()
    };
    (inv, codes, o)
}

/// The solution check's second level (issue 24: "the refined value is used" — and is itself
/// shown settled): at the tightest tolerance the bounds allow every first refinement moves a
/// value beyond it, so `assess` refines once more in that direction, records the quarter's
/// value and its change against the half, and stores the quarter's runs after the halves'.
/// Reference: each stored refined run equals `rerun_refined` of the same point and
/// refinement, bit for bit (the same path `verify` and the reports take), and the recorded
/// changes and the `used`/`refined_converged` decision follow from the stored values by the
/// definitions of `docs/results-schema.md`.
#[test]
fn the_solution_check_refines_a_moving_value_once_more() {
    use spancheck::assess::{self, Refinement};
    let (inv, codes, mut o) = tight_check(Some(1));
    o.speeds_m_per_s = Some((60.0, 60.0, 1.0));
    let results = assess::assess(&inv, &codes, &o, &|_, _| {}).unwrap();
    let b = &results.bridges[0];
    assert!(!b.solution_check.is_empty(), "the check ran");
    let tol = inv.assessment.solution_check_tolerance;
    let mut quarters = 0;
    for c in &b.solution_check {
        let seeds = 1;
        let beyond = |r: Option<f64>| r.is_some_and(|r| r.abs() > tol);
        let (dt2, h2) = (beyond(c.relative_change_dt), beyond(c.relative_change_h));
        assert_eq!(c.quarter_dt.is_some(), dt2, "{c:?}");
        assert_eq!(c.quarter_h.is_some(), h2, "{c:?}");
        quarters += usize::from(dt2) + usize::from(h2);
        assert_eq!(
            c.runs.len(),
            seeds * (2 + usize::from(dt2) + usize::from(h2)),
            "{c:?}"
        );
        let rel = |x: Option<f64>, from: Option<f64>| x.zip(from).map(|(x, b)| (x - b) / b.abs());
        assert_eq!(c.relative_change_dt_quarter, rel(c.quarter_dt, c.half_dt));
        assert_eq!(c.relative_change_h_quarter, rel(c.quarter_h, c.half_h));
        let within = |r: Option<f64>| r.is_none_or(|r| r.abs() <= tol);
        assert_eq!(
            c.converged,
            within(c.relative_change_dt) && within(c.relative_change_h)
        );
        if !c.converged {
            let dt_moved_most = c.relative_change_dt.map_or(0.0, f64::abs)
                >= c.relative_change_h.map_or(0.0, f64::abs);
            let (name, value) = if dt_moved_most {
                ("quarter_dt", c.quarter_dt)
            } else {
                ("quarter_h", c.quarter_h)
            };
            assert_eq!(c.used, name, "{c:?}");
            assert_eq!(Some(c.used_value), value);
            let settled = (!dt2 || within(c.relative_change_dt_quarter))
                && (!h2 || within(c.relative_change_h_quarter));
            assert_eq!(c.refined_converged, settled, "{c:?}");
        }
        // The stored runs, against re-runs of each point and refinement.
        let mut expected = vec![Refinement::dt(1), Refinement::h(1)];
        if dt2 {
            expected.push(Refinement::dt(2));
        }
        if h2 {
            expected.push(Refinement::h(2));
        }
        for (stored, refinement) in c.runs.iter().zip(expected) {
            let (fresh, _) = assess::rerun_refined(
                &inv,
                &o,
                &b.id,
                &c.track,
                c.speed_m_per_s,
                stored.seed,
                refinement,
            )
            .unwrap();
            assert_eq!(
                format!("{fresh:?}"),
                format!("{stored:?}"),
                "{refinement:?} at {} m/s",
                c.speed_m_per_s
            );
        }
    }
    assert!(
        quarters > 0,
        "at a tolerance of 1e-4 some first refinement moves a value beyond it"
    );
}

/// The number that sets a verdict is the one checked: after the solution check (which may
/// replace values and so move the governing case to another speed or track, checked in a
/// further round), every bridge whose limit is a failure has a check labelled `governing` at
/// its governing speed, track and quantity; a check of a case that no longer governs is
/// labelled `superseded`, never `governing`.
#[test]
fn the_governing_number_is_the_checked_one() {
    use spancheck::assess;
    use spancheck::compliance::LimitedBy;
    let (inv, codes, o) = tight_check(None);
    let results = assess::assess(&inv, &codes, &o, &|_, _| {}).unwrap();
    let mut failures = 0;
    for b in &results.bridges {
        let governing: Vec<_> = b
            .solution_check
            .iter()
            .filter(|c| c.case == "governing")
            .collect();
        assert!(governing.len() <= 1, "{}: {governing:?}", b.id);
        // Where the value at a checked speed comes from a checked track, it is that check's
        // value used (a later round's row must not put an assessed value back).
        for c in &b.solution_check {
            let s = b
                .speeds
                .iter()
                .find(|s| s.speed_m_per_s == c.speed_m_per_s)
                .unwrap();
            let q = s
                .quantities
                .iter()
                .find(|x| x.quantity == c.quantity)
                .unwrap();
            if let Some(k) = b.solution_check.iter().find(|k| {
                k.speed_m_per_s == c.speed_m_per_s && k.quantity == c.quantity && k.track == q.track
            }) {
                assert_eq!(q.value, k.used_value, "{} at {} m/s", b.id, c.speed_m_per_s);
            }
        }
        let Some(g) = b.governing.as_ref() else {
            continue;
        };
        if g.cause != LimitedBy::Failure || g.rule.quantity.is_none() {
            continue;
        }
        failures += 1;
        let c = governing
            .first()
            .unwrap_or_else(|| panic!("{}: the governing case was not checked", b.id));
        assert_eq!(c.speed_m_per_s, g.speed_m_per_s, "{}", b.id);
        assert_eq!(Some(&c.track), g.rule.track.as_ref(), "{}", b.id);
        assert_eq!(Some(c.quantity), g.rule.quantity, "{}", b.id);
        for s in b.solution_check.iter().filter(|c| c.case == "superseded") {
            assert!(
                s.speed_m_per_s != g.speed_m_per_s || Some(&s.track) != g.rule.track.as_ref(),
                "{}: a superseded check at the governing case",
                b.id
            );
        }
    }
    assert!(
        failures > 0,
        "the fixture has a bridge limited by a failure"
    );
}

/// The rounds of the solution check: with the comfort limit set between the assessed and
/// the refined value of S-19.4's governing case, the refinement turns that failure into a
/// pass, the governing case moves to another speed, and a further round checks it. The
/// first case stays in the results, labelled `superseded`.
#[test]
fn a_refinement_that_moves_the_governing_case_is_followed_by_a_check_of_the_new_one() {
    use spancheck::assess;
    use spancheck::compliance::LimitedBy;
    let (inv, _, o) = tight_check(Some(1));
    let codes = spancheck::codes::load_dir(&repo("codes")).unwrap();
    let first = assess::assess(&inv, &codes, &o, &|_, _| {}).unwrap();
    let b = &first.bridges[0];
    let g = b.governing.as_ref().expect("a governing case");
    assert_eq!(g.cause, LimitedBy::Failure);
    assert_eq!(
        g.rule.rule_id, "EN1990-A2-BV-ACCEPTABLE",
        "the fixture's comfort rule governs"
    );
    let c = b
        .solution_check
        .iter()
        .find(|c| c.case == "governing")
        .unwrap();
    assert!(
        c.used_value < c.base,
        "the refinement lowers the governing value: {} → {}",
        c.base,
        c.used_value
    );
    // The limit between the two: the assessed value fails it, the refined one passes.
    let limit = 0.5 * (c.base + c.used_value);
    let dir = tmp("codes-moved-limit");
    for e in std::fs::read_dir(repo("codes")).unwrap() {
        let p = e.unwrap().path();
        let mut text = std::fs::read_to_string(&p).unwrap();
        if p.file_name().unwrap() == "en1990-a2-2005.toml" {
            let at = text.find("id = \"EN1990-A2-BV-ACCEPTABLE\"").unwrap();
            let rel = text[at..].find("limit = 2.0\n").unwrap();
            text.replace_range(at + rel..at + rel + 12, &format!("limit = {limit:?}\n"));
        }
        std::fs::write(dir.join(p.file_name().unwrap()), text).unwrap();
    }
    let moved = spancheck::codes::load_dir(&dir).unwrap();
    let second = assess::assess(&inv, &moved, &o, &|_, _| {}).unwrap();
    let b2 = &second.bridges[0];
    let old = b2
        .solution_check
        .iter()
        .find(|x| {
            x.speed_m_per_s == c.speed_m_per_s && x.track == c.track && x.quantity == c.quantity
        })
        .expect("the first round's case is kept");
    assert_eq!(old.case, "superseded", "{:?}", b2.solution_check);
    let g2 = b2.governing.as_ref().expect("a governing case");
    assert_ne!(
        g2.speed_m_per_s, c.speed_m_per_s,
        "the governing case moved"
    );
    if g2.cause == LimitedBy::Failure && g2.rule.quantity.is_some() {
        let now = b2
            .solution_check
            .iter()
            .find(|x| x.case == "governing")
            .expect("the new governing case is checked");
        assert_eq!(now.speed_m_per_s, g2.speed_m_per_s);
        assert_eq!(Some(&now.track), g2.rule.track.as_ref());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
