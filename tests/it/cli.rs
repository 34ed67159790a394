//! The real binary: output formats and exit codes.

use crate::common::{repo, spancheck};

#[test]
fn modes_json_gives_table3_frequencies() {
    let (code, out, err) = spancheck(&["modes", "bridges/indian-railways.toml", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let bridges = v["bridges"].as_array().unwrap();
    let f1: Vec<f64> = bridges
        .iter()
        .map(|b| b["frequencies_hz"][0].as_f64().unwrap())
        .collect();
    for (f, e) in f1.iter().zip([10.07, 7.88, 6.48]) {
        assert!((f - e).abs() / e < 1e-3, "{f} vs {e}");
    }
    assert_eq!(bridges[1]["id"], "IR-25.28");
}

#[test]
fn simulate_json_has_the_documented_fields() {
    let hist = std::env::temp_dir().join(format!("spancheck-hist-{}.csv", std::process::id()));
    let (code, out, err) = spancheck(&[
        "simulate",
        "bridges/indian-railways.toml",
        "--bridge",
        "IR-25.28",
        "--speed",
        "44",
        "--json",
        "--history",
        hist.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for key in [
        "max_midspan_displacement_m",
        "max_midspan_acceleration_m_per_s2",
        "static_midspan_displacement_m",
        "impact_factor",
        "steps",
        "dt_s",
    ] {
        assert!(v[key].is_number(), "missing {key} in {out}");
    }
    let d = v["max_midspan_displacement_m"].as_f64().unwrap();
    assert!(d > 1e-3 && d < 5e-3, "implausible peak {d}");
    let csv = std::fs::read_to_string(&hist).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.starts_with("time_s,deck_midspan_displacement_m"),
        "{header}"
    );
    assert_eq!(
        csv.lines().count(),
        v["steps"].as_u64().unwrap() as usize + 2
    );
    std::fs::remove_file(hist).ok();
}

#[test]
fn speed_kmh_equals_speed_in_m_per_s() {
    let a = spancheck(&[
        "simulate",
        "bridges/indian-railways.toml",
        "--bridge",
        "IR-19.4",
        "--speed",
        "20",
        "--json",
    ]);
    let b = spancheck(&[
        "simulate",
        "bridges/indian-railways.toml",
        "--bridge",
        "IR-19.4",
        "--speed-kmh",
        "72",
        "--json",
    ]);
    let va: serde_json::Value = serde_json::from_str(&a.1).unwrap();
    let vb: serde_json::Value = serde_json::from_str(&b.1).unwrap();
    assert_eq!(
        va["max_midspan_displacement_m"],
        vb["max_midspan_displacement_m"]
    );
}

#[test]
fn bad_input_exits_2_with_a_located_message() {
    let (code, _, err) = spancheck(&[
        "simulate",
        "bridges/indian-railways.toml",
        "--bridge",
        "nope",
        "--speed",
        "10",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("no [[bridge]] with id \"nope\""), "{err}");
    let (code, _, err) = spancheck(&["modes", "does/not/exist.toml"]);
    assert_eq!(code, 2);
    assert!(err.contains("does/not/exist.toml"), "{err}");
    let bad = std::env::temp_dir().join(format!("spancheck-bad-{}.toml", std::process::id()));
    std::fs::write(&bad, "[[bridge]]\nid = \"X\"\nspan_m = 1e9\n").unwrap();
    let (code, _, err) = spancheck(&["modes", bad.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        err.contains("missing field") || err.contains("span_m"),
        "{err}"
    );
    std::fs::remove_file(bad).ok();
    let (code, _, _) = spancheck(&[
        "simulate",
        "bridges/indian-railways.toml",
        "--bridge",
        "IR-19.4",
    ]);
    assert_eq!(code, 2, "missing speed is a usage error");
}

#[test]
fn repo_paths_exist() {
    assert!(repo("bridges/indian-railways.toml").exists());
}

#[test]
fn codes_check_passes_on_the_shipped_tables_and_fails_on_an_edited_limit() {
    let (code, out, err) = spancheck(&["codes", "check", "codes"]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("checked 13 files"), "{out}");
    assert!(out.contains("all examples hold"), "{out}");
    // A copy of codes/ with the RDSO CDA limit edited: exit 1 naming the rule.
    let dir = tempfile::tempdir().unwrap();
    for e in std::fs::read_dir(repo("codes")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            let text = std::fs::read_to_string(&p).unwrap();
            let text = text.replace("0.15 + 8.0/(6.0 + L_m)", "0.15 + 9.0/(6.0 + L_m)");
            std::fs::write(dir.path().join(p.file_name().unwrap()), text).unwrap();
        }
    }
    let (code, out, err) = spancheck(&["codes", "check", dir.path().to_str().unwrap()]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(format!("{out}{err}").contains("RDSO-CDA"), "{out}{err}");
    // A malformed table: exit 2.
    std::fs::write(dir.path().join("zz-broken.toml"), "[code]\nid = 1\n").unwrap();
    let (code, _, err) = spancheck(&["codes", "check", dir.path().to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn codes_list_shows_every_code() {
    let (code, out, _) = spancheck(&["codes", "list"]);
    assert_eq!(code, 0);
    for c in [
        "RDSO",
        "AASHTO",
        "AREMA",
        "IRAN",
        "EN1991-2",
        "EN1990-A2",
        "ISO2631",
        "GB10070",
        "FTA",
        "SPERLING",
    ] {
        assert!(out.contains(c), "codes list lacks {c}");
    }
}

/// `simulate --train HSLM-A1 --model moving-force --track none` runs a library train (issue 28
/// "must show"); the coach model on it, and an unknown `--trains` directory, are bad input
/// (exit 2) with a message naming the train, its file and the key.
#[test]
fn simulate_runs_a_library_train_and_rejects_a_model_with_bodies() {
    let args = [
        "simulate",
        "bridges/indian-railways.toml",
        "--bridge",
        "IR-25.28",
        "--train",
        "HSLM-A1",
        "--speed-kmh",
        "230",
        "--model",
        "moving-force",
        "--track",
        "none",
        "--json",
    ];
    let (code, out, err) = spancheck(&args);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["train_id"], "HSLM-A1");
    assert!(v["max_midspan_displacement_m"].as_f64().unwrap() > 0.0);
    let (code, _, err) = spancheck(&[&args[..9], &["coach"], &args[10..]].concat());
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("HSLM-A1") && err.contains("hslm_a") && err.contains("en1991-2-hslm.toml"),
        "{err}"
    );
    let (code, _, err) = spancheck(&[&args[..], &["--trains", "no-such-dir"]].concat());
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("no-such-dir"), "{err}");
}
