//! Issue 9: `assess --shard K/N` and `merge`.
//!
//! TEST GOAL: a sharded assessment merged is byte for byte the single-machine one — the
//! 14-bridge illustrative network (`bridges/illustrative-network.toml`) assessed unsharded and
//! as 4 shards run as 4 concurrent processes, then merged, gives the same `results.json`, CSVs
//! and exit status — and `merge` refuses every incomplete, inconsistent or stale set with a
//! message naming the file and what is wrong. The sweep is cut to 56–60 m/s (`--speeds
//! 56:60:4`, plus each bridge's proposed speed and resonance refinement) to keep the suite
//! short; which speeds are swept does not change what is compared.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use crate::common::{repo, spancheck, SOURCE_DATE_EPOCH};

const NETWORK: &str = "bridges/illustrative-network.toml";
const SMALL: &str = "tests/fixtures/inventories/small.toml";

fn tmp(name: &str) -> PathBuf {
    tempfile::Builder::new()
        .prefix(name)
        .tempdir()
        .unwrap()
        .keep()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn spawn(args: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_spancheck"))
        .args(args)
        .env("SOURCE_DATE_EPOCH", SOURCE_DATE_EPOCH)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("binary starts")
}

fn finish(c: std::process::Child) -> (i32, String, String) {
    let out = c.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn read_json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn csvs(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.unwrap().file_name().into_string().ok())
        .filter(|n| n.ends_with(".csv"))
        .collect();
    v.sort();
    v
}

#[test]
fn four_parallel_shards_merged_equal_the_single_run_byte_for_byte() {
    let dir = tmp("shard-network");
    let (single, parts, merged) = (dir.join("single"), dir.join("parts"), dir.join("merged"));
    let sweep = ["--speeds", "56:60:4", "--quiet"];
    // The network with one irregularity seed (its value taken as is) keeps the test short;
    // the bisection rounds stay on, so a shard's extra runs are compared too.
    let network = dir.join("network.toml");
    let text = std::fs::read_to_string(repo(NETWORK)).unwrap();
    let one_seed: String = text
        .lines()
        .map(|l| {
            if l.starts_with("seeds = ") {
                "seeds = [1]".to_string()
            } else if l.starts_with("speed_margin_factor") {
                format!("{l}\nseed_statistic = \"max\"")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert!(one_seed.contains("seed_statistic = \"max\""));
    std::fs::write(&network, one_seed).unwrap();
    let network = s(&network);

    let t = Instant::now();
    let mut args = vec!["assess", network, "--out", s(&single)];
    args.extend_from_slice(&sweep);
    let (code_single, out, err) = spancheck(&args);
    let t_single = t.elapsed();
    assert!(code_single == 0 || code_single == 1, "{out}{err}");

    // The four shards as four concurrent processes writing into one directory.
    let t = Instant::now();
    let shards: Vec<_> = (1..=4)
        .map(|k| {
            let spec = format!("{k}/4");
            let mut args = vec!["assess", network, "--out", s(&parts), "--shard", &spec];
            args.extend_from_slice(&["--jobs", "1"]);
            args.extend_from_slice(&sweep);
            spawn(&args)
        })
        .collect();
    let shard_results: Vec<_> = shards.into_iter().map(finish).collect();
    let t_shards = t.elapsed();
    let t = Instant::now();
    let (code_merged, out, err) = spancheck(&["merge", s(&parts), "--out", s(&merged)]);
    let t_merge = t.elapsed();
    eprintln!(
        "illustrative network at 56:60:4: single run {t_single:.1?}, 4 concurrent shards \
         {t_shards:.1?}, merge {t_merge:.1?}"
    );
    assert_eq!(code_merged, code_single, "{out}{err}");
    assert!(out.contains("14 bridges:"), "{out}");

    let a = std::fs::read(single.join("results.json")).unwrap();
    let b = std::fs::read(merged.join("results.json")).unwrap();
    assert!(
        a == b,
        "merged results.json differs from the single run's ({} vs {} bytes)",
        b.len(),
        a.len()
    );
    // The reports too (both runs write the default json,html): the summary and every
    // bridge's page.
    assert!(
        std::fs::read(single.join("report.html")).unwrap()
            == std::fs::read(merged.join("report.html")).unwrap(),
        "merged report.html differs from the single run's"
    );
    let pages = |d: &Path| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d.join("bridges"))
            .unwrap()
            .filter_map(|e| e.unwrap().file_name().into_string().ok())
            .collect();
        v.sort();
        v
    };
    assert_eq!(pages(&single).len(), 14);
    assert_eq!(pages(&merged), pages(&single));
    for name in pages(&single) {
        assert!(
            std::fs::read(single.join("bridges").join(&name)).unwrap()
                == std::fs::read(merged.join("bridges").join(&name)).unwrap(),
            "merged bridges/{name} differs from the single run's"
        );
    }
    // 14 bridges and upgrade.csv (issue 30), which only the full run and the merge write.
    assert_eq!(csvs(&single).len(), 15);
    assert_eq!(csvs(&merged), csvs(&single));
    let mut bridge_csvs = csvs(&single);
    bridge_csvs.retain(|n| n != "upgrade.csv");
    assert_eq!(
        csvs(&parts),
        bridge_csvs,
        "the shards write their bridges' CSVs"
    );
    for name in csvs(&single) {
        assert_eq!(
            std::fs::read(single.join(&name)).unwrap(),
            std::fs::read(merged.join(&name)).unwrap(),
            "{name}"
        );
    }

    // The shards wrote only partial files and CSVs; every bridge is in exactly one, and a
    // shard's exit status is its own bridges' verdict.
    assert!(!parts.join("results.json").exists());
    let mut held = Vec::new();
    for (k, (code, out, err)) in (1..=4).zip(&shard_results) {
        let p = read_json(&parts.join(format!("results.shard-{k}-of-4.json")));
        assert_eq!(p["shard"]["index"], k);
        assert_eq!(p["shard"]["count"], 4);
        assert!(p["shard"]["estimated_cost_s"].as_f64().unwrap() > 0.0);
        let bridges = p["results"]["bridges"].as_array().unwrap();
        assert!(!bridges.is_empty(), "shard {k} is empty");
        let fails = bridges.iter().any(|b| b["verdict"] != "pass");
        assert_eq!(*code, i32::from(fails), "shard {k}: {out}{err}");
        held.extend(
            bridges
                .iter()
                .map(|b| b["id"].as_str().unwrap().to_string()),
        );
    }
    held.sort();
    let mut all: Vec<String> = read_json(&single.join("results.json"))["bridges"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["id"].as_str().unwrap().to_string())
        .collect();
    all.sort();
    assert_eq!(held, all);
}

/// Runs shard `spec` (unsharded when empty) of the small fixture `inventory` (2 bridges, 2
/// speeds, no track: about a second) into `out`.
fn small_shard(inventory: &Path, spec: &str, out: &Path) -> (i32, String, String) {
    small_shard_at(inventory, spec, out, "60:70:10")
}

fn small_shard_at(inventory: &Path, spec: &str, out: &Path, speeds: &str) -> (i32, String, String) {
    let mut args = vec![
        "assess",
        s(inventory),
        "--out",
        s(out),
        "--tracks",
        "none",
        "--speeds",
        speeds,
        "--quiet",
    ];
    if !spec.is_empty() {
        args.extend_from_slice(&["--shard", spec]);
    }
    spancheck(&args)
}

fn merge(dirs: &[&Path], out: &Path, extra: &[&str]) -> (i32, String, String) {
    let mut args = vec!["merge"];
    args.extend(dirs.iter().map(|d| s(d)));
    args.extend_from_slice(&["--out", s(out)]);
    args.extend_from_slice(extra);
    spancheck(&args)
}

fn copy_dir(from: &Path, to: &Path, only: &[&str]) {
    std::fs::create_dir_all(to).unwrap();
    for n in only {
        std::fs::copy(from.join(n), to.join(n)).unwrap();
    }
}

const P1: &str = "results.shard-1-of-2.json";
const P2: &str = "results.shard-2-of-2.json";

#[test]
fn merge_refuses_incomplete_inconsistent_and_stale_sets() {
    let dir = tmp("shard-errors");
    // The shards' inventory is a copy, so that it can be changed under them.
    let inv = dir.join("small.toml");
    std::fs::copy(repo(SMALL), &inv).unwrap();
    let parts = dir.join("parts");
    for spec in ["1/2", "2/2"] {
        let (code, out, err) = small_shard(&inv, spec, &parts);
        assert!(code == 0 || code == 1, "{out}{err}");
    }
    let (code_single, out, err) = small_shard(&inv, "", &dir.join("single"));
    assert!(code_single == 0 || code_single == 1, "{out}{err}");
    let single = std::fs::read(dir.join("single/results.json")).unwrap();

    // The complete set merges to the single run; so does one shard of one.
    let (code, out, err) = merge(&[&parts], &dir.join("m"), &[]);
    assert_eq!(code, code_single, "{out}{err}");
    assert!(std::fs::read(dir.join("m/results.json")).unwrap() == single);
    let (code, out, err) = small_shard(&inv, "1/1", &dir.join("one"));
    assert_eq!(code, code_single, "{out}{err}");
    let (code, out, err) = merge(&[&dir.join("one")], &dir.join("m1"), &[]);
    assert_eq!(code, code_single, "{out}{err}");
    assert!(std::fs::read(dir.join("m1/results.json")).unwrap() == single);

    let refused = |dirs: &[&Path], extra: &[&str], needles: &[&str]| {
        let out = dir.join("refused");
        let (code, stdout, err) = merge(dirs, &out, extra);
        assert_eq!(
            code, 2,
            "expected a refusal containing {needles:?}: {stdout}{err}"
        );
        for n in needles {
            assert!(err.contains(n), "expected {n:?} in: {err}");
        }
        assert!(!out.join("results.json").exists());
    };

    // No partial file at all.
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    refused(&[&empty], &[], &["no partial results", s(&empty)]);

    // A shard missing (not run, or crashed before writing its partial file).
    let only1 = dir.join("only1");
    copy_dir(&parts, &only1, &[P1]);
    refused(&[&only1], &[], &["missing results.shard-2-of-2.json"]);

    // A shard given twice.
    let again2 = dir.join("again2");
    copy_dir(&parts, &again2, &[P2]);
    refused(
        &[&parts, &again2],
        &[],
        &["shard 2 of 2 is given more than once", s(&again2)],
    );

    // A truncated partial file; a temporary file of an interrupted write is ignored.
    let cut = dir.join("cut");
    copy_dir(&parts, &cut, &[P1, P2]);
    let text = std::fs::read_to_string(cut.join(P2)).unwrap();
    std::fs::write(cut.join(P2), &text[..text.len() / 2]).unwrap();
    refused(
        &[&cut],
        &[],
        &[
            s(&cut.join(P2)),
            "not a complete partial results file (truncated",
        ],
    );
    std::fs::write(cut.join(P2), &text).unwrap();
    std::fs::write(cut.join(format!("{P1}.tmp")), &text[..100]).unwrap();
    let (code, out, err) = merge(&[&cut], &dir.join("m2"), &[]);
    assert_eq!(code, code_single, "{out}{err}");

    // A leftover of a run with another shard count.
    let left = dir.join("left");
    copy_dir(&parts, &left, &[P1, P2]);
    let (code, out, err) = small_shard(&inv, "1/3", &left);
    assert!(code == 0 || code == 1, "{out}{err}");
    refused(
        &[&left],
        &[],
        &[
            s(&left.join("results.shard-1-of-3.json")),
            "shard.count is 3, but",
            s(&left.join(P1)),
            "has 2",
        ],
    );

    // A shard run with other settings.
    let other = dir.join("other");
    let (code, out, err) = small_shard_at(&inv, "2/2", &other, "60:80:10");
    assert!(code == 0 || code == 1, "{out}{err}");
    copy_dir(&parts, &other, &[P1]);
    refused(
        &[&other],
        &[],
        &[
            s(&other.join(P2)),
            "overrides.speeds_m_per_s[1] is 80.0, but",
            "has 70.0",
        ],
    );

    // The inventory changed between two shards' runs.
    let between = dir.join("between");
    copy_dir(&parts, &between, &[P1]);
    let original = std::fs::read_to_string(&inv).unwrap();
    std::fs::write(&inv, format!("{original}\n# edited\n")).unwrap();
    let (code, out, err) = small_shard(&inv, "2/2", &between);
    assert!(code == 0 || code == 1, "{out}{err}");
    refused(
        &[&between],
        &[],
        &[s(&between.join(P2)), "results.manifest.inventory.sha256 is"],
    );

    // The inventory changed after all shards ran: stale. Pointing merge at an unchanged copy
    // elsewhere is accepted (its hash is what counts), and the results name the original.
    refused(&[&parts], &[], &[s(&inv), "changed since the shards ran"]);
    let elsewhere = dir.join("elsewhere.toml");
    std::fs::write(&elsewhere, &original).unwrap();
    let (code, out, err) = merge(&[&parts], &dir.join("m3"), &["--inventory", s(&elsewhere)]);
    assert_eq!(code, code_single, "{out}{err}");
    assert!(std::fs::read(dir.join("m3/results.json")).unwrap() == single);
    std::fs::write(&inv, &original).unwrap();

    // The rule tables moved: accepted while they hash the same; an edited applied table is
    // stale.
    let codes = dir.join("codes-copy");
    std::fs::create_dir_all(&codes).unwrap();
    for e in std::fs::read_dir(repo("codes")).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), codes.join(e.file_name())).unwrap();
    }
    let (code, out, err) = merge(&[&parts], &dir.join("m4"), &["--codes", s(&codes)]);
    assert_eq!(code, code_single, "{out}{err}");
    assert!(std::fs::read(dir.join("m4/results.json")).unwrap() == single);
    let table = codes.join("sperling.toml");
    let text = std::fs::read_to_string(&table).unwrap();
    std::fs::write(&table, format!("{text}\n# edited\n")).unwrap();
    refused(
        &[&parts],
        &["--codes", s(&codes)],
        &[
            s(&table),
            "changed since the shards ran",
            "codes/sperling.toml",
        ],
    );

    // A renamed file.
    let renamed = dir.join("renamed");
    std::fs::create_dir_all(&renamed).unwrap();
    std::fs::copy(parts.join(P1), renamed.join(P2)).unwrap();
    std::fs::copy(parts.join(P1), renamed.join(P1)).unwrap();
    refused(
        &[&renamed],
        &[],
        &["the name says shard 2 of 2, the contents shard 1 of 2"],
    );

    // Complete shard numbers whose bridges do not cover the inventory exactly once (shard 2
    // edited to hold shard 1's bridge), and a file whose lists disagree.
    let p1 = read_json(&parts.join(P1));
    let mut p2 = read_json(&parts.join(P2));
    let id1 = p1["shard"]["bridges"][0].as_str().unwrap().to_string();
    let id2 = p2["shard"]["bridges"][0].as_str().unwrap().to_string();
    assert_ne!(id1, id2);
    p2["shard"]["bridges"] = p1["shard"]["bridges"].clone();
    p2["results"]["bridges"] = p1["results"]["bridges"].clone();
    let cover = dir.join("cover");
    copy_dir(&parts, &cover, &[P1]);
    std::fs::write(cover.join(P2), p2.to_string()).unwrap();
    refused(
        &[&cover],
        &[],
        &[
            "do not cover",
            &format!("missing {id2}"),
            &format!(
                "{id1} is held by {}, {}",
                s(&cover.join(P1)),
                s(&cover.join(P2))
            ),
        ],
    );
    p2["shard"]["bridges"] = serde_json::json!([id2]);
    std::fs::write(cover.join(P2), p2.to_string()).unwrap();
    refused(&[&cover], &[], &[s(&cover.join(P2)), "shard.bridges lists"]);
}

#[test]
fn a_rerun_shard_replaces_only_its_own_files() {
    let dir = tmp("shard-rerun");
    let parts = dir.join("parts");
    let inv = repo(SMALL);
    for spec in ["1/2", "2/2"] {
        let (code, out, err) = small_shard(&inv, spec, &parts);
        assert!(code == 0 || code == 1, "{out}{err}");
    }
    let p1 = read_json(&parts.join(P1));
    let id1 = p1["shard"]["bridges"][0].as_str().unwrap().to_string();
    let before = |n: &str| {
        let p = parts.join(n);
        (
            std::fs::read(&p).unwrap(),
            std::fs::metadata(&p).unwrap().modified().unwrap(),
        )
    };
    let (p1_before, csv1_before) = (before(P1), before(&format!("{id1}.csv")));
    // Shard 2 "crashed": its partial file is gone; run it again.
    std::fs::remove_file(parts.join(P2)).unwrap();
    let (code, out, err) = small_shard(&inv, "2/2", &parts);
    assert!(code == 0 || code == 1, "{out}{err}");
    assert_eq!(before(P1), p1_before);
    assert_eq!(before(&format!("{id1}.csv")), csv1_before);
    let (code, out, err) = merge(&[&parts], &dir.join("m"), &[]);
    assert!(code == 0 || code == 1, "{out}{err}");
}

#[test]
fn shard_numbers_from_the_command_line_and_the_job_engines() {
    let dir = tmp("shard-spec");
    let inv = repo(SMALL);
    let (code, _, err) = small_shard(&inv, "3/2", &dir.join("a"));
    assert_eq!(code, 2);
    assert!(
        err.contains("--shard 3/2: K must be in 1..=2, got 3"),
        "{err}"
    );
    let (code, _, err) = small_shard(&inv, "auto/2", &dir.join("b"));
    assert_eq!(code, 2);
    assert!(err.contains("neither is set"), "{err}");
    // Kubernetes Indexed Jobs number pods from 0: index 1 is shard 2.
    let k8s = dir.join("k8s");
    let args = [
        "assess",
        s(&inv),
        "--out",
        s(&k8s),
        "--tracks",
        "none",
        "--speeds",
        "60:70:10",
        "--quiet",
        "--shard",
        "auto/2",
    ];
    let out = Command::new(env!("CARGO_BIN_EXE_spancheck"))
        .args(args)
        .env("SOURCE_DATE_EPOCH", SOURCE_DATE_EPOCH)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env("JOB_COMPLETION_INDEX", "1")
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(
        matches!(out.status.code(), Some(0 | 1)),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(k8s.join(P2).exists());
}

#[test]
fn keep_going_and_an_empty_shard_merge_like_the_single_run() {
    let dir = tmp("shard-keep");
    let text = std::fs::read_to_string(repo(SMALL)).unwrap();
    let inv = dir.join("one-bad.toml");
    std::fs::write(&inv, text.replace("span_m = 19.40", "span_m = -19.40")).unwrap();
    let run = |spec: &str, out: &Path| {
        let mut args = vec![
            "assess",
            s(&inv),
            "--out",
            s(out),
            "--tracks",
            "none",
            "--speeds",
            "60:70:10",
            "--quiet",
            "--keep-going",
        ];
        if !spec.is_empty() {
            args.extend_from_slice(&["--shard", spec]);
        }
        spancheck(&args)
    };
    let (code, out, err) = run("", &dir.join("single"));
    assert_eq!(code, 2, "{out}{err}");
    // One valid bridge, two shards: one of them is empty, and both exit 2 like the single run.
    let parts = dir.join("parts");
    for spec in ["1/2", "2/2"] {
        let (code, out, err) = run(spec, &parts);
        assert_eq!(code, 2, "{spec}: {out}{err}");
    }
    let held: Vec<usize> = [P1, P2]
        .iter()
        .map(|n| {
            read_json(&parts.join(n))["shard"]["bridges"]
                .as_array()
                .unwrap()
                .len()
        })
        .collect();
    assert_eq!(held, [1, 0]);
    let (code, out, err) = merge(&[&parts], &dir.join("m"), &[]);
    assert_eq!(code, 2, "{out}{err}");
    assert!(
        std::fs::read(dir.join("m/results.json")).unwrap()
            == std::fs::read(dir.join("single/results.json")).unwrap()
    );
}
