//! Issue 30: `spancheck codes impact`, the upgrade delta and the CI gate, end to end on
//! `tests/fixtures/inventories/upgrade.toml` (2 bridges × 2 track classes × 8 speeds × 1 seed,
//! two-coach train; about 7 s for the one assessment all these tests share).
//!
//! TEST GOALS
//! - An unchanged copy of `codes/` re-decides every bridge exactly as `assess` did: exit 0, no
//!   row (the stored decision and the re-decision go through the same function, so any
//!   difference is a defect, bit for bit).
//! - A comment edited in a copy changes the table's hash and nothing else: exit 0, no row, the
//!   table listed as changed with no rule changed.
//! - A tightened limit (EN 1990 A2 ballasted-deck acceleration 3.5 → 3.2 m/s², its golden
//!   example with it) names exactly the bridge it affects: S-31.9, whose 3.266 m/s² at 100 m/s
//!   now fails (permissible 300 → 270 km/h, worse), while S-19.4, whose limit is already set
//!   by 3.551 m/s² at 90 m/s and whose values below are under 3.2 m/s², is not listed: exit 1,
//!   and the rule diff shows the limit before and after.
//! - A new rule on a quantity the stored runs do not carry is bad input naming the quantity
//!   and the rule: exit 2, and `assess` must be re-run.
//! - The upgrade delta: S-19.4 passes at its current 216 km/h and fails at the proposed
//!   270 km/h on the deck acceleration at 324 km/h (1.2 × 270): restriction to 240 km/h,
//!   in results.json, upgrade.csv, the summary and the HTML report; S-31.9 passes both and is
//!   not in upgrade.csv.
//! - `.ci/impact-gate` (what `action.yml` runs) fails the job exactly when a bridge gets worse
//!   and writes the impact table to the job summary.
//!
//! The numbers are this model's (the fixture's speeds were chosen from them); if the physics
//! moves them, the fixture's comment and these expectations move together.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use crate::common::{repo, spancheck};

const FIXTURE: &str = "tests/fixtures/inventories/upgrade.toml";

/// The fixture assessed once (CLI, default formats): its output directory.
fn assessed() -> &'static Path {
    static OUT: OnceLock<PathBuf> = OnceLock::new();
    OUT.get_or_init(|| {
        let out = tempfile::Builder::new()
            .prefix("impact-assess")
            .tempdir()
            .unwrap()
            .keep();
        let (code, stdout, stderr) =
            spancheck(&["assess", FIXTURE, "--out", out.to_str().unwrap(), "--quiet"]);
        assert_eq!(
            code, 1,
            "S-19.4 fails at its proposed speed\n{stdout}{stderr}"
        );
        out
    })
}

fn results() -> String {
    assessed().join("results.json").display().to_string()
}

/// A copy of `codes/` with `edit` applied to the text of `file`.
fn codes_copy(file: &str, edit: impl Fn(&str) -> String) -> tempfile::TempDir {
    let tmp = tempfile::tempdir().unwrap();
    for entry in std::fs::read_dir(repo("codes")).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "toml") {
            std::fs::copy(&p, tmp.path().join(p.file_name().unwrap())).unwrap();
        }
    }
    let path = tmp.path().join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    let edited = edit(&text);
    assert_ne!(
        text, edited,
        "{file}: the edit did not apply; update this test"
    );
    std::fs::write(&path, edited).unwrap();
    tmp
}

/// The ballasted-deck limit tightened to 3.2 m/s², with its golden example.
fn tightened() -> tempfile::TempDir {
    codes_copy("en1990-a2-2005.toml", |t| {
        t.replacen(
            "compare = \"<=\"\nlimit = 3.5\nclause = \"A2.4.4.2.1 (γbt)\"",
            "compare = \"<=\"\nlimit = 3.2\nclause = \"A2.4.4.2.1 (γbt)\"",
            1,
        )
        .replacen(
            "[[rule.example]]\nexpected = 3.5\ntolerance = 0.0\nsource = \"recommended value γbt\"",
            "[[rule.example]]\nexpected = 3.2\ntolerance = 0.0\nsource = \"recommended value γbt\"",
            1,
        )
    })
}

/// `codes impact` on an edited copy `r` of the stored results against the tables in `codes`.
fn impact_on_edited(r: &serde_json::Value, codes: &Path) -> (i32, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("results.json");
    std::fs::write(&path, serde_json::to_string(r).unwrap()).unwrap();
    spancheck(&[
        "codes",
        "impact",
        path.to_str().unwrap(),
        "--codes",
        codes.to_str().unwrap(),
    ])
}

fn impact(codes: &Path, extra: &[&str]) -> (i32, String, String) {
    let r = results();
    let mut args = vec![
        "codes",
        "impact",
        r.as_str(),
        "--codes",
        codes.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    spancheck(&args)
}

#[test]
fn an_unchanged_copy_changes_nothing() {
    let copy = codes_copy("sperling.toml", |t| t.to_string() + "\n");
    // (A trailing newline is formatting: the copy is then "unchanged" by rule, not by hash;
    // the plain copy below is unchanged by both.)
    let plain = tempfile::tempdir().unwrap();
    for entry in std::fs::read_dir(repo("codes")).unwrap() {
        let p = entry.unwrap().path();
        std::fs::copy(&p, plain.path().join(p.file_name().unwrap())).unwrap();
    }
    let (code, stdout, stderr) = impact(plain.path(), &[]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert!(stdout.contains("no bridge changes its outcome"), "{stdout}");
    assert!(stdout.contains("13 unchanged, 0 changed"), "{stdout}");
    let (code, stdout, _) = impact(plain.path(), &["--json"]);
    assert_eq!(code, 0);
    let j: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(j["bridges"].as_array().unwrap().len(), 0, "{stdout}");
    assert_eq!(j["bridges_assessed"], 2);
    let (code, stdout, stderr) = impact(copy.path(), &[]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert!(stdout.contains("no bridge changes its outcome"), "{stdout}");
    // Stronger than "no row": the re-decision of the stored runs under the same tables is the
    // stored bridge result, bit for bit (every verdict, value, utilisation, case and flip).
    let results: spancheck::assess::AssessResults =
        serde_json::from_str(&std::fs::read_to_string(assessed().join("results.json")).unwrap())
            .unwrap();
    let inv = spancheck::model::inventory::load(&repo(FIXTURE)).unwrap();
    let codes = spancheck::codes::load_dir(plain.path()).unwrap();
    let again = spancheck::assess::reassess(&results, &inv, &codes).unwrap();
    assert_eq!(again.len(), results.bridges.len());
    for (a, b) in again.iter().zip(&results.bridges) {
        assert!(
            a == b,
            "{}: the re-decision differs from the stored result",
            a.id
        );
    }
}

#[test]
fn an_edited_comment_changes_the_hash_and_nothing_else() {
    let copy = codes_copy("en1990-a2-2005.toml", |t| {
        format!("# a reviewer's comment, nothing else\n{t}")
    });
    let (code, stdout, stderr) = impact(copy.path(), &["--json"]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    let j: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(j["bridges"].as_array().unwrap().len(), 0, "{stdout}");
    let changed: Vec<&serde_json::Value> = j["tables"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|t| t["status"] != "unchanged")
        .collect();
    assert_eq!(changed.len(), 1, "{stdout}");
    assert_eq!(changed[0]["file"], "en1990-a2-2005.toml");
    assert_ne!(changed[0]["sha256_before"], changed[0]["sha256_after"]);
    assert_eq!(changed[0]["diffed"], true);
    assert_eq!(changed[0]["rules"].as_array().unwrap().len(), 0, "{stdout}");
    assert_eq!(changed[0]["constants"].as_array().unwrap().len(), 0);
}

#[test]
fn a_tightened_limit_names_exactly_the_bridges_it_affects() {
    let copy = tightened();
    let (code, stdout, stderr) = impact(copy.path(), &["--json"]);
    assert_eq!(code, 1, "{stdout}{stderr}");
    let j: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let rows = j["bridges"].as_array().unwrap();
    let ids: Vec<&str> = rows.iter().map(|b| b["id"].as_str().unwrap()).collect();
    assert_eq!(ids, ["S-31.9"], "{stdout}");
    let b = &rows[0];
    assert_eq!(b["change"], "worse");
    assert_eq!(b["before"]["verdict"], "pass");
    assert_eq!(
        b["after"]["verdict"], "pass",
        "90 m/s still passes: 1.2 × 270 km/h"
    );
    let (p0, p1) = (
        b["before"]["permissible_speed_kmh"].as_f64().unwrap(),
        b["after"]["permissible_speed_kmh"].as_f64().unwrap(),
    );
    assert!(
        (p0 - 300.0).abs() < 1e-9 && (p1 - 270.0).abs() < 1e-9,
        "{p0} {p1}"
    );
    assert_eq!(
        b["after"]["governing_rule_id"], "EN1990-A2-DECK-ACC-BALLASTED",
        "{stdout}"
    );
    assert_eq!(j["worse"], 1);
    // The structured diff: exactly that rule's limit.
    let t: Vec<&serde_json::Value> = j["tables"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|t| t["status"] != "unchanged")
        .collect();
    assert_eq!(t.len(), 1);
    let rules = t[0]["rules"].as_array().unwrap();
    assert_eq!(rules.len(), 1, "{stdout}");
    assert_eq!(rules[0]["rule_id"], "EN1990-A2-DECK-ACC-BALLASTED");
    assert_eq!(rules[0]["fields"][0]["field"], "limit");
    assert_eq!(rules[0]["fields"][0]["before"], "<= 3.5");
    assert_eq!(rules[0]["fields"][0]["after"], "<= 3.2");
    // The text form names the bridge and says worse.
    let (code, text, _) = impact(copy.path(), &[]);
    assert_eq!(code, 1);
    assert!(text.contains("S-31.9") && text.contains("WORSE"), "{text}");
    assert!(!text.contains("S-19.4 "), "{text}");
    assert!(text.contains("limit: <= 3.5 -> <= 3.2"), "{text}");
}

#[test]
fn the_rules_are_diffed_against_the_baseline_or_by_hash_only() {
    let copy = tightened();
    // --baseline: the rules are diffed against that directory (here the new tables
    // themselves: no rule differs, while the hash still differs from the manifest's).
    let (code, stdout, stderr) = impact(
        copy.path(),
        &["--baseline", copy.path().to_str().unwrap(), "--json"],
    );
    assert_eq!(code, 1, "{stdout}{stderr}");
    let j: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert!(j["baseline"].as_str().unwrap().starts_with("--baseline"));
    let changed: Vec<&serde_json::Value> = j["tables"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|t| t["status"] != "unchanged")
        .collect();
    assert_eq!(changed.len(), 1, "{stdout}");
    assert_eq!(changed[0]["rules"].as_array().unwrap().len(), 0);
    // Without a baseline and with the manifest's table files gone (as in CI, where the
    // published results came from elsewhere), the change is known by hash only, and said so.
    let text = std::fs::read_to_string(assessed().join("results.json")).unwrap();
    let mut r: serde_json::Value = serde_json::from_str(&text).unwrap();
    for t in r["manifest"]["rule_tables"].as_array_mut().unwrap() {
        let name = t["path"].as_str().unwrap().replace("codes/", "gone/");
        t["path"] = serde_json::Value::String(name);
    }
    let (code, stdout, stderr) = impact_on_edited(&r, copy.path());
    assert_eq!(code, 1, "{stdout}{stderr}");
    assert!(
        stdout.contains(
            "en1990-a2-2005.toml: changed, but the table the results were computed \
                         from is not at hand"
        ),
        "{stdout}"
    );
    assert!(stdout.contains("S-31.9"), "{stdout}");
}

#[test]
fn a_rule_on_a_metric_the_runs_lack_is_bad_input() {
    // Strip the wheel-unloading metric from the stored runs and their characteristic values,
    // and remove every rule on it from the results' view by deleting the verdicts: the stored
    // assessment then never computed it, and the shipped TB 10621 rule needs it.
    let text = std::fs::read_to_string(assessed().join("results.json")).unwrap();
    let mut r: serde_json::Value = serde_json::from_str(&text).unwrap();
    for b in r["bridges"].as_array_mut().unwrap() {
        for s in b["speeds"].as_array_mut().unwrap() {
            s["quantities"]
                .as_array_mut()
                .unwrap()
                .retain(|q| q["quantity"] != "wheel_unloading_ratio");
            s["verdicts"]
                .as_array_mut()
                .unwrap()
                .retain(|v| v["quantity"] != "wheel_unloading_ratio");
        }
    }
    let (code, stdout, stderr) = impact_on_edited(&r, Path::new("codes"));
    assert_eq!(code, 2, "{stdout}{stderr}");
    assert!(
        stderr.contains("wheel_unloading_ratio")
            && stderr.contains("TB10621")
            && stderr.contains("must be re-run"),
        "{stderr}"
    );
}

#[test]
fn a_changed_inventory_or_a_bad_results_file_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let inv = dir.path().join("inv.toml");
    let text = std::fs::read_to_string(repo(FIXTURE)).unwrap();
    std::fs::write(
        &inv,
        text.replace("current_speed_kmh = 216.0", "current_speed_kmh = 200.0"),
    )
    .unwrap();
    let (code, _, stderr) = impact(&repo("codes"), &["--inventory", inv.to_str().unwrap()]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("the inventory has changed"), "{stderr}");
    let bad = dir.path().join("results.json");
    std::fs::write(&bad, "{\"schema_version\": 3}").unwrap();
    let (code, _, stderr) = spancheck(&["codes", "impact", bad.to_str().unwrap()]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("not a spancheck results file"), "{stderr}");
}

#[test]
fn the_upgrade_delta_shows_what_flips_between_the_current_and_the_proposed_speed() {
    let out = assessed();
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let b = &r["bridges"][0];
    assert_eq!(b["id"], "S-19.4");
    let u = &b["upgrade"];
    assert_eq!(u["verdict_at_current"], "pass", "{u}");
    assert_eq!(u["verdict_at_proposed"], "fail", "{u}");
    assert_eq!(u["action"], "restriction");
    assert!((u["permissible_speed_kmh"].as_f64().unwrap() - 240.0).abs() < 1e-9);
    let flips = u["flips"].as_array().unwrap();
    assert_eq!(flips.len(), 1, "{u}");
    assert_eq!(flips[0]["rule_id"], "EN1990-A2-DECK-ACC-BALLASTED");
    assert_eq!(flips[0]["flip"], "fail");
    assert!((flips[0]["speed_kmh"].as_f64().unwrap() - 324.0).abs() < 1e-9);
    let b = &r["bridges"][1];
    assert_eq!(b["upgrade"]["action"], "none");
    assert_eq!(b["upgrade"]["flips"].as_array().unwrap().len(), 0);

    let csv = std::fs::read_to_string(out.join("upgrade.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 2, "header and S-19.4 only:\n{csv}");
    assert!(lines[0].starts_with("bridge_id,name,line,chainage_km,span_m,current_speed_kmh"));
    assert_eq!(
        lines[1],
        "S-19.4,\"passes today, fails at the proposed speed\",test line,12.345,19.40,216.0,\
         270.0,pass,fail,restriction,240.0,failure,EN1990-A2-DECK-ACC-BALLASTED,\
         A2.4.4.2.1 (γbt),324.0,EN1990-A2-DECK-ACC-BALLASTED@324.0:fail"
    );
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let section = html
        .split("<h3 id=\"upgrade\">")
        .nth(1)
        .expect("report has the upgrade section");
    let section = &section[..section.find("</table>").unwrap()];
    assert!(
        section.contains("S-19.4") && section.contains("restriction"),
        "{section}"
    );
    assert!(
        section.contains("EN1990-A2-DECK-ACC-BALLASTED at 324.0 km/h"),
        "{section}"
    );
}

#[test]
fn the_ci_gate_fails_the_job_exactly_when_a_bridge_gets_worse() {
    let bin = env!("CARGO_BIN_EXE_spancheck");
    let gate = repo(".ci/impact-gate");
    let r = results();
    let dir = tempfile::tempdir().unwrap();
    let summary = dir.path().join("summary.md");
    let run = |codes: &Path| {
        let _ = std::fs::remove_file(&summary);
        let (code, stdout, stderr) = run_gate(
            &gate,
            &["--results", &r, "--codes", codes.to_str().unwrap()],
            &[
                ("SPANCHECK", bin),
                ("SPANCHECK_SUMMARY", summary.to_str().unwrap()),
            ],
        );
        let text = std::fs::read_to_string(&summary).unwrap_or_default();
        (code, stdout + &stderr, text)
    };
    let (code, out, text) = run(&repo("codes"));
    assert_eq!(code, 0, "{out}");
    assert!(text.contains("no bridge gets worse"), "{text}");
    let copy = tightened();
    let (code, out, text) = run(copy.path());
    assert_eq!(code, 1, "{out}");
    assert!(
        text.contains("at least one bridge gets worse") && text.contains("S-31.9"),
        "{text}"
    );
    // A table whose golden example no longer holds stops the gate before the impact.
    let broken = codes_copy("en1990-a2-2005.toml", |t| {
        t.replacen("limit = 3.5\n", "limit = 3.2\n", 1)
    });
    let (code, out, text) = run(broken.path());
    assert_eq!(code, 1, "{out}");
    assert!(
        text.contains("codes check") && !text.contains("impact of the rule tables"),
        "{text}"
    );
}

/// Runs a script in the repository root with environment variables.
fn run_gate(script: &Path, args: &[&str], envs: &[(&str, &str)]) -> (i32, String, String) {
    let out = std::process::Command::new(script)
        .args(args)
        .envs(envs.iter().copied())
        .env_remove("GITHUB_STEP_SUMMARY")
        .current_dir(repo(""))
        .output()
        .expect("the gate script runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A YAML file of the repository, parsed.
fn yaml(rel: &str) -> yaml_rust2::Yaml {
    let text = std::fs::read_to_string(repo(rel)).unwrap();
    let mut docs =
        yaml_rust2::YamlLoader::load_from_str(&text).unwrap_or_else(|e| panic!("{rel}: {e}"));
    assert_eq!(docs.len(), 1, "{rel}: one document");
    docs.remove(0)
}

#[test]
fn the_pre_commit_hooks_and_the_action_run_the_gate() {
    // pre-commit: a list of hooks (https://pre-commit.com/#new-hooks: id, name, entry,
    // language required), running `codes check` on the tables when one changes.
    let hooks = yaml(".pre-commit-hooks.yaml");
    let hooks = hooks.as_vec().expect("a list of hooks");
    assert_eq!(hooks.len(), 2);
    for h in hooks {
        for key in ["id", "name", "entry", "language"] {
            assert!(h[key].as_str().is_some(), "hook without {key}: {h:?}");
        }
        assert_eq!(h["entry"].as_str(), Some("spancheck codes check codes"));
        assert_eq!(h["files"].as_str(), Some("^codes/.*\\.toml$"));
        assert_eq!(h["pass_filenames"].as_bool(), Some(false));
    }
    let langs: Vec<&str> = hooks
        .iter()
        .filter_map(|h| h["language"].as_str())
        .collect();
    assert_eq!(langs, ["rust", "system"]);
    // The composite action: its last step runs the script this file tests.
    let a = yaml("action.yml");
    assert_eq!(a["runs"]["using"].as_str(), Some("composite"));
    assert_eq!(a["inputs"]["results"]["required"].as_bool(), Some(true));
    let steps = a["runs"]["steps"].as_vec().unwrap();
    for s in steps {
        assert_eq!(
            s["shell"].as_str(),
            Some("bash"),
            "composite run steps need a shell"
        );
    }
    let last = steps.last().unwrap()["run"].as_str().unwrap();
    assert!(
        last.contains("\"$GITHUB_ACTION_PATH/.ci/impact-gate\""),
        "{last}"
    );
    // docs/ci.md shows the hook, the action and the GitLab job.
    let doc = std::fs::read_to_string(repo("docs/ci.md")).unwrap();
    for needle in [
        "id: spancheck-codes-check",
        "uses: railway/spancheck",
        ".gitlab-ci.yml",
        ".ci/impact-gate --results",
    ] {
        assert!(doc.contains(needle), "docs/ci.md lacks {needle}");
    }
}
