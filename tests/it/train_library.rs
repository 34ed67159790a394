//! The train library (`trains/`), trains given as axle loads, `[sweep] trains`, and the
//! universal trains HSLM-A (issue 27 item 4, issue 28 item 1).
//!
//! Sources: the HSLM-A table and layout of `shared/reference/en1991-2-dynamic.md` §1.1
//! (Table 6.3 / Fig. 6.12: 2N + 14 axles, first to last 2·17 + 3.525 + (N + 2)·D, the A1 axle
//! list 0, 3, 14, 17, 20.525, 22.525, 35.7625, 37.7625, … 397.525 m); the sourced axle loads of
//! the Indian rolling stock (`trains/indian-railways.toml`: LHB 161.12 kN from the seed
//! masses, WAP-7 and WAG-9 20.5 t, BOXN 20.32 t, the VB car 60.42 t / 4), by hand below.
//!
//! TEST GOAL: the shipped library loads; its vehicles' lever-rule axle loads equal the sourced
//! axle loads (1e-12 relative); HSLM-A1 … A10 have the note's axle counts, lengths (1e-9 m) and
//! totals (1e-9 kN), and A1 its listed positions (1e-9 m); an inventory may use library
//! vehicles and trains and `[sweep] trains`; every misuse is an input error naming the file,
//! line and key (an id defined in both the inventory and the library names both files; an
//! axle-load train under a model with bodies names the train and the key).

use std::path::{Path, PathBuf};

use spancheck::en1991_2::HSLM_A;
use spancheck::model::inventory::parse_with_library;
use spancheck::model::library::TrainLibrary;
use spancheck::model::GRAVITY_M_PER_S2;
use spancheck::simulate::{self, Request};
use spancheck::solver::vehicle::VehicleModel;
use spancheck::verification::HSLM_A_NOTE_ROWS;

use crate::common::{rel, repo};

const G: f64 = GRAVITY_M_PER_S2;

fn library() -> TrainLibrary {
    TrainLibrary::load_dir(&repo("trains")).expect("the shipped library loads")
}

const BRIDGE: &str = r#"
[[bridge]]
id = "B"
span_m = 25.0
youngs_modulus_pa = 30e9
second_moment_m4 = 1.0
mass_per_length_kg_per_m = 15000
damping_ratio = 0.01
"#;

fn inv_err(src: &str) -> String {
    let lib = library();
    match parse_with_library(Path::new("inv.toml"), src, Some(&lib)) {
        Ok(_) => panic!("expected an error for:\n{src}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn library_vehicles_carry_their_sourced_axle_loads() {
    let lib = library();
    let want = [
        ("LHB-coach", 4, (0.5 * (23_360.0 + 6_300.0) + 1_600.0) * G),
        ("WAP-7", 6, 20_500.0 * G),
        ("WAG-9", 6, 20_500.0 * G),
        ("VB-car", 4, 60_420.0 / 4.0 * G),
        ("BOXN", 4, 20_320.0 * G),
    ];
    for (id, n, load) in want {
        let v = &lib
            .vehicles
            .iter()
            .find(|(v, _)| v.id == id)
            .unwrap_or_else(|| panic!("{id} in the library"))
            .0;
        let axles = v.coach.axles();
        assert_eq!(axles.len(), n, "{id}");
        for (k, a) in axles.iter().enumerate() {
            assert!(
                rel(a.1, load) < 1e-12,
                "{id} axle {k}: {} N vs {load} N",
                a.1
            );
        }
    }
    for id in ["WAP7+LHB-22", "VB-16", "WAG9+BOXN-58"] {
        assert!(lib.train(id).is_some(), "{id}");
    }
    let (t, file) = lib.train("WAP7+LHB-22").unwrap();
    assert!(file.ends_with("indian-railways.toml"));
    let vehicles: Vec<_> = lib.vehicles.iter().map(|(v, _)| v.clone()).collect();
    let layout = t.layout(&vehicles);
    assert_eq!(layout.axles.len(), 6 + 22 * 4);
    assert!((layout.length_m - (20.562 + 22.0 * 24.0)).abs() < 1e-9);
    // Lc is the coach's (the most numerous vehicle), not the locomotive's.
    assert_eq!(t.characteristic_length_m(&vehicles), 24.0);
}

#[test]
fn hslm_a_trains_match_the_reference_table() {
    let lib = library();
    for (h, &(n, len, total)) in HSLM_A.iter().zip(&HSLM_A_NOTE_ROWS) {
        let (t, _) = lib
            .train(&h.id())
            .unwrap_or_else(|| panic!("{} in the library", h.id()));
        let a = &t.axle_loads.as_ref().expect("an axle-load train").axles;
        assert_eq!(a.len(), n, "{}", h.id());
        assert_eq!(a.len(), 2 * h.intermediate_coaches + 14);
        let l = a.last().unwrap().offset_m - a[0].offset_m;
        assert!((l - len).abs() < 1e-9, "{}: {l} m vs {len} m", h.id());
        let sum: f64 = a.iter().map(|x| x.load_n).sum();
        assert!((sum * 1e-3 - total).abs() < 1e-9, "{}: {sum} N", h.id());
        assert!(a.windows(2).all(|w| w[1].offset_m > w[0].offset_m));
        // Symmetric front to back (the rear mirrors the front).
        for (x, y) in a.iter().zip(a.iter().rev()) {
            assert!(
                (x.offset_m - (l - y.offset_m)).abs() < 1e-9,
                "{} mirror",
                h.id()
            );
        }
        assert_eq!(t.characteristic_length_m(&[]), h.coach_length_m);
    }
    // The note's HSLM-A1 list: 0, 3, 14, 17, 20.525, 22.525, 35.7625, 37.7625, … 397.525.
    let a1 = &lib
        .train("HSLM-A1")
        .unwrap()
        .0
        .axle_loads
        .as_ref()
        .unwrap()
        .axles;
    let listed = [0.0, 3.0, 14.0, 17.0, 20.525, 22.525, 35.7625, 37.7625];
    for (k, &x) in listed.iter().enumerate() {
        assert!(
            (a1[k].offset_m - x).abs() < 1e-9,
            "A1 axle {k}: {}",
            a1[k].offset_m
        );
    }
    assert!((a1[49].offset_m - 397.525).abs() < 1e-9);
    assert!(a1.iter().all(|x| x.load_n == 170e3));
}

#[test]
fn an_inventory_uses_library_vehicles_and_trains() {
    let lib = library();
    let src = format!(
        "{BRIDGE}
[sweep]
trains = [\"HSLM-A1\", \"HSLM-A7\", \"ONE\"]
model = \"moving-force\"
irregularity_class = 0

[[train]]
id = \"MINE\"
coaches = [{{ vehicle = \"WAP-7\" }}, {{ vehicle = \"LHB-coach\", count = 3 }}]

[[train]]
id = \"ONE\"
axles = [{{ position_m = 0.0, load_n = 1e5 }}]
characteristic_length_m = 24.0
"
    );
    let inv = parse_with_library(Path::new("inv.toml"), &src, Some(&lib)).unwrap();
    assert_eq!(inv.sweep.trains, ["HSLM-A1", "HSLM-A7", "ONE"]);
    assert_eq!(inv.sweep.train.as_deref(), Some("HSLM-A1"));
    assert_eq!(inv.own_trains().len(), 2);
    let mine = inv.train("MINE").unwrap();
    assert_eq!(mine.layout(&inv.vehicles).axles.len(), 6 + 12);
    assert_eq!(inv.train_file("MINE"), Some(Path::new("inv.toml")));
    // What an assessment reads of the library: the file of the sweep's two HSLM trains
    // (ONE is the inventory's own); MINE's library vehicles are not swept.
    let used = inv.library_files_used();
    assert_eq!(used.len(), 1, "{used:?}");
    assert!(used[0].ends_with("en1991-2-hslm.toml"), "{used:?}");
    assert!(inv
        .train_file("HSLM-A1")
        .unwrap()
        .ends_with("en1991-2-hslm.toml"));
    // The default train is the inventory's first own train; `train = "A"` is the one-train form.
    assert_eq!(
        simulate::pick_train(&inv, None).unwrap().id,
        "MINE",
        "first own train"
    );
    let one = parse_with_library(
        Path::new("inv.toml"),
        &format!("{BRIDGE}\n[sweep]\ntrain = \"VB-16\"\n"),
        Some(&lib),
    )
    .unwrap();
    assert_eq!(one.sweep.trains, ["VB-16"]);
    // A moving-force run of HSLM-A1 on the bare deck, as `simulate --train HSLM-A1`.
    let req = Request {
        inventory: &inv,
        bridge_id: "B",
        train_id: Some("HSLM-A1"),
        speed_m_per_s: 230.0 / 3.6,
        dt_s: None,
        model: VehicleModel::MovingForce,
        track: Some("none"),
        irregularity: None,
    };
    let (summary, _) = simulate::run(&req).unwrap();
    assert_eq!(summary.train_id, "HSLM-A1");
    assert!(summary.max_midspan_displacement_m > summary.static_midspan_displacement_m);
    // The same train under the coach model: bad input naming the train, its file and key.
    let err = simulate::run(&Request {
        model: VehicleModel::Coach,
        ..req.clone()
    })
    .unwrap_err();
    assert!(err.is_input());
    let msg = err.to_string();
    assert!(
        msg.contains("HSLM-A1") && msg.contains("hslm_a") && msg.contains("en1991-2-hslm.toml"),
        "{msg}"
    );
}

#[test]
fn misuse_is_an_input_error_naming_file_line_and_key() {
    let cases: Vec<(String, &[&str])> = vec![
        (
            format!("{BRIDGE}\n[[vehicle]]\nid = \"BOXN\"\nlength_m = 10\ncarbody_mass_kg = 1e4\ncarbody_pitch_inertia_kg_m2 = 1e5\nbogie_mass_kg = 1e3\nbogie_pitch_inertia_kg_m2 = 1e3\nwheelset_mass_kg = 1e3\nprimary_stiffness_n_per_m = 1e6\nprimary_damping_n_s_per_m = 1e4\nsecondary_stiffness_n_per_m = 1e6\nsecondary_damping_n_s_per_m = 1e4\nrear_bogie_distance_m = 3\nfront_bogie_distance_m = 3\naxle_base_m = 2\n"),
            &["inv.toml:", "vehicle.id", "\"BOXN\"", "indian-railways.toml"],
        ),
        (
            format!("{BRIDGE}\n[[train]]\nid = \"VB-16\"\ncoaches = [{{ vehicle = \"VB-car\" }}]\n"),
            &["inv.toml:", "train.id", "\"VB-16\"", "indian-railways.toml"],
        ),
        (
            format!("{BRIDGE}\n[sweep]\ntrain = \"HSLM-A1\"\n"),
            &["inv.toml", "sweep.model", "HSLM-A1", "moving-force"],
        ),
        (
            format!("{BRIDGE}\n[sweep]\ntrain = \"VB-16\"\ntrains = [\"VB-16\"]\n"),
            &["inv.toml:", "sweep.train", "not both"],
        ),
        (
            format!("{BRIDGE}\n[sweep]\ntrains = [\"VB-16\", \"NOPE\"]\n"),
            &["inv.toml:", "sweep.trains", "\"NOPE\""],
        ),
        (
            format!("{BRIDGE}\n[sweep]\ntrains = [\"VB-16\", \"VB-16\"]\n"),
            &["inv.toml:", "sweep.trains", "twice"],
        ),
        (
            format!("{BRIDGE}\n[[train]]\nid = \"T\"\naxles = [{{ position_m = 0.0, load_n = 1e5 }}]\n"),
            &["inv.toml:", "train \"T\".characteristic_length_m", "one-axle"],
        ),
        (
            format!("{BRIDGE}\n[[train]]\nid = \"T\"\naxles = [{{ position_m = 0.0, load_n = 1e5 }}, {{ position_m = 0.0, load_n = 1e5 }}]\n"),
            &["inv.toml:", "train \"T\".axles[1].position_m", "strictly increasing"],
        ),
        (
            format!("{BRIDGE}\n[[train]]\nid = \"T\"\naxles = [{{ position_m = 1.0, load_n = 1e5 }}]\ncharacteristic_length_m = 5\n"),
            &["inv.toml:", "train \"T\".axles[0].position_m", "at 0 m"],
        ),
        (
            format!("{BRIDGE}\n[[train]]\nid = \"T\"\nhslm_a = 11\n"),
            &["inv.toml:", "train \"T\".hslm_a", "1 … 10"],
        ),
        (
            format!("{BRIDGE}\n[[train]]\nid = \"T\"\nhslm_a = 1\ncoaches = [{{ vehicle = \"VB-car\" }}]\n"),
            &["inv.toml:", "train \"T\"", "exactly one of"],
        ),
    ];
    for (src, want) in &cases {
        let e = inv_err(src);
        for w in *want {
            assert!(e.contains(w), "missing {w:?} in: {e}");
        }
        // file:line:col
        assert!(
            e.starts_with("inv.toml:")
                && e.split(':')
                    .nth(1)
                    .is_some_and(|l| l.parse::<usize>().is_ok())
                || e.contains("sweep.model"),
            "no line in: {e}"
        );
    }
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("spancheck-trains-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn library_errors_name_file_line_and_key() {
    let d = temp_dir("bad");
    std::fs::write(d.join("a.toml"), "[[train]]\nid = \"X\"\nhslm_a = 2\n").unwrap();
    std::fs::write(d.join("b.toml"), "[[train]]\nid = \"X\"\nhslm_a = 3\n").unwrap();
    let e = TrainLibrary::load_dir(&d).unwrap_err().to_string();
    assert!(
        e.contains("b.toml:2:6") && e.contains("a.toml") && e.contains("train.id"),
        "{e}"
    );
    std::fs::write(
        d.join("b.toml"),
        "[[vehicle]]\nid = \"V\"\nlength_m = \"long\"\n",
    )
    .unwrap();
    let e = TrainLibrary::load_dir(&d).unwrap_err().to_string();
    assert!(
        e.contains("b.toml:3:") && e.contains("invalid train library TOML"),
        "{e}"
    );
    std::fs::write(
        d.join("b.toml"),
        "[[train]]\nid = \"Y\"\ncoaches = [{ vehicle = \"NOPE\" }]\n",
    )
    .unwrap();
    let e = TrainLibrary::load_dir(&d).unwrap_err().to_string();
    assert!(
        e.contains("b.toml:3:") && e.contains("coaches.vehicle") && e.contains("NOPE"),
        "{e}"
    );
    std::fs::write(
        d.join("b.toml"),
        "[[train]]\nid = \"Y\"\nhslm_a = 1\nspeed = 3\n",
    )
    .unwrap();
    let e = TrainLibrary::load_dir(&d).unwrap_err().to_string();
    assert!(e.contains("b.toml:") && e.contains("speed"), "{e}");
    let _ = std::fs::remove_dir_all(&d);
    let missing = TrainLibrary::load_dir(Path::new("/nonexistent/trains")).unwrap_err();
    assert!(missing.is_input(), "{missing}");
}

/// An assessment of library trains records the library files it read (their SHA-256 and the
/// directory, as `--trains` of the canonical command), so that `verify` re-runs with the same
/// library and refuses a changed one, and `merge` loads it for the shards.
#[test]
fn verify_and_merge_follow_the_train_library_the_assessment_read() {
    let dir = temp_dir("manifest");
    let lib = dir.join("lib");
    std::fs::create_dir_all(&lib).unwrap();
    for e in std::fs::read_dir(repo("trains")).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, lib.join(p.file_name().unwrap())).unwrap();
    }
    let inv = dir.join("inv.toml");
    std::fs::write(
        &inv,
        format!(
            "{BRIDGE}
[assessment]
governing_rule_sets = [\"EN1991-2\"]

[sweep]
speed_min_m_per_s = 60.0
speed_max_m_per_s = 70.0
speed_step_m_per_s = 10.0
tracks = [\"none\"]
train = \"HSLM-A1\"
model = \"moving-force\"
irregularity_class = 0
proposed_speed_kmh = 200.0
resonance_refinement = false
"
        ),
    )
    .unwrap();
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let (inv_s, lib_s) = (s(&inv), s(&lib));
    let run = |args: &[&str]| {
        let (code, so, se) = crate::common::spancheck(args);
        assert!(code == 0 || code == 1, "{args:?}: {so}{se}");
        code
    };
    // `assess` of the inventory with the copied library into `out`, with `extra` options.
    let assess = |out: &Path, extra: &[&str]| {
        let out = s(out);
        let mut args = vec![
            "assess", &inv_s, "--trains", &lib_s, "--tracks", "none", "--out", &out, "--quiet",
        ];
        args.extend_from_slice(extra);
        run(&args)
    };
    let out = dir.join("out");
    let code = assess(&out, &["--format", "json"]);
    let results = out.join("results.json");
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&results).unwrap()).unwrap();
    let m = &r["manifest"];
    let files = m["train_library"]
        .as_array()
        .expect("train_library recorded");
    assert_eq!(files.len(), 1, "{m}");
    assert_eq!(
        files[0]["path"].as_str().unwrap(),
        s(&lib.join("en1991-2-hslm.toml"))
    );
    let cmd: Vec<&str> = m["command"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    let at = cmd.iter().position(|c| *c == "--trains").expect("--trains");
    assert_eq!(cmd[at + 1], lib_s);

    // verify re-runs with the recorded library: bit for bit.
    let (v, so, se) = crate::common::spancheck(&["verify", &s(&results), "--all", "--quiet"]);
    assert_eq!(v, 0, "{so}{se}");

    // merge of a 1-of-1 shard loads the library and gives the unsharded results.
    let parts = dir.join("parts");
    let shard_code = assess(&parts, &["--shard", "1/1"]);
    assert_eq!(shard_code, code);
    let merged = dir.join("merged");
    let merge_code = run(&[
        "merge",
        &s(&parts),
        "--out",
        &s(&merged),
        "--format",
        "json",
    ]);
    assert_eq!(merge_code, code);
    assert_eq!(
        std::fs::read(merged.join("results.json")).unwrap(),
        std::fs::read(&results).unwrap()
    );

    // A changed library file: verify names it and does not re-run; merge refuses it.
    let hslm = lib.join("en1991-2-hslm.toml");
    let mut text = std::fs::read_to_string(&hslm).unwrap();
    text.push_str("# edited\n");
    std::fs::write(&hslm, text).unwrap();
    let (v, so, se) = crate::common::spancheck(&["verify", &s(&results), "--quiet"]);
    assert_eq!(v, 1, "{so}{se}");
    assert!(
        format!("{so}{se}").contains("en1991-2-hslm.toml"),
        "{so}{se}"
    );
    let (mc, so, se) = crate::common::spancheck(&[
        "merge",
        &s(&parts),
        "--out",
        &s(&dir.join("merged-2")),
        "--format",
        "json",
    ]);
    assert_eq!(mc, 2, "{so}{se}");
    assert!(se.contains("en1991-2-hslm.toml"), "{se}");
}
