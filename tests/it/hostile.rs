//! Issue 25: hostile input and the file system. Every absurd request is refused before any
//! work with exit status 2 and a message naming the key or option, its value and the allowed
//! range; nothing is written outside `--out`; legitimate extreme inputs run in bounded memory.
//!
//! See: issue 25 (twelve root causes, two "also" items). The table-driven test runs every
//! fixture of `tests/fixtures/hostile/` (format in its README); the targeted tests below cover
//! what needs a file-system setup (planted symlinks, an earlier output set, a results or
//! partial file to verify or merge).
//!
//! Every run goes through [`run_in`]: the real binary, in a fresh temporary directory (so a
//! stray relative write would land where [`Sandbox::assert_untouched`] sees it), under an
//! address-space limit (`ulimit -v`), so that a regression that allocates aborts at once
//! instead of swapping: the memory bound is by construction, and no assertion is timed.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common::{repo, SOURCE_DATE_EPOCH};

/// Default address-space limit of a run, KiB.
const MEMORY_KIB: u64 = 3_000_000;

/// The longest error message a refusal may print (a value echoed whole would exceed it).
const MAX_MESSAGE: usize = 3000;

struct Run {
    code: i32,
    stdout: String,
    stderr: String,
}

/// Runs the binary with `args` in `dir` under an address-space limit of `kib` KiB.
fn run_in(dir: &Path, args: &[String], kib: u64, envs: &[(&str, &str)]) -> Run {
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {kib} && exec \"$0\" \"$@\""))
        .arg(env!("CARGO_BIN_EXE_spancheck"))
        .args(args)
        .current_dir(dir)
        .env("SOURCE_DATE_EPOCH", SOURCE_DATE_EPOCH)
        .envs(envs.iter().copied())
        .output()
        .expect("sh runs");
    Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// A temporary directory holding an inventory, a sentinel file and (after a run) `out/`.
struct Sandbox {
    dir: tempfile::TempDir,
}

impl Sandbox {
    fn new(inventory: &str) -> Self {
        let dir = tempfile::Builder::new()
            .prefix("spancheck-hostile-")
            .tempdir()
            .unwrap();
        std::fs::write(dir.path().join("inventory.toml"), inventory).unwrap();
        std::fs::write(dir.path().join("sentinel.txt"), "outside --out").unwrap();
        Self { dir }
    }

    fn path(&self) -> &Path {
        self.dir.path()
    }

    fn out(&self) -> PathBuf {
        self.path().join("out")
    }

    /// `{inventory}`, `{out}` and `{codes}` substituted into a command line.
    fn args(&self, line: &str) -> Vec<String> {
        line.split_whitespace()
            .map(|a| {
                a.replace(
                    "{inventory}",
                    self.path().join("inventory.toml").to_str().unwrap(),
                )
                .replace("{out}", self.out().to_str().unwrap())
                .replace("{codes}", repo("codes").to_str().unwrap())
            })
            .collect()
    }

    fn run(&self, line: &str) -> Run {
        run_in(self.path(), &self.args(line), MEMORY_KIB, &[])
    }

    /// Every entry outside `out/`, with its contents (a link: its target).
    fn snapshot(&self) -> BTreeMap<PathBuf, String> {
        fn walk(dir: &Path, skip: &Path, into: &mut BTreeMap<PathBuf, String>) {
            for e in std::fs::read_dir(dir).unwrap() {
                let p = e.unwrap().path();
                if p == skip {
                    continue;
                }
                let m = std::fs::symlink_metadata(&p).unwrap();
                let v = if m.file_type().is_symlink() {
                    format!("link to {}", std::fs::read_link(&p).unwrap().display())
                } else if m.is_dir() {
                    walk(&p, skip, into);
                    "directory".into()
                } else {
                    String::from_utf8_lossy(&std::fs::read(&p).unwrap()).into_owned()
                };
                into.insert(p, v);
            }
        }
        let mut m = BTreeMap::new();
        walk(self.path(), &self.out(), &mut m);
        m
    }

    fn assert_untouched(&self, before: &BTreeMap<PathBuf, String>, what: &str) {
        let after = self.snapshot();
        assert!(
            *before == after,
            "{what}: files outside --out changed:\nbefore {before:?}\nafter {after:?}"
        );
    }

    /// The names in `out/` (none if it does not exist).
    fn out_entries(&self) -> Vec<String> {
        let Ok(rd) = std::fs::read_dir(self.out()) else {
            return Vec::new();
        };
        let mut v: Vec<String> = rd
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}

/// A run that assessed: exit 0 or 1, whichever the verdict (these tests are about the file
/// system; the verdicts are `tests/it/assess.rs`'s business).
fn assert_verdict(r: &Run) {
    assert!(r.code == 0 || r.code == 1, "exit {}: {}", r.code, r.stderr);
}

/// The shared small inventory (2 bridges, tracks none and R2, a 2-coach train).
fn small() -> String {
    std::fs::read_to_string(repo("tests/fixtures/inventories/small.toml")).unwrap()
}

/// A one-speed, bare-deck, JSON-only assessment: a fraction of a second.
const QUICK: &str = "assess {inventory} --out {out} --codes {codes} --speeds 60:60:1 \
                     --tracks none --no-refinement --format json --quiet";

/// A fixture's header (see `tests/fixtures/hostile/README.md`).
struct Fixture {
    name: String,
    inventory: String,
    run: String,
    exit: i32,
    expect: Vec<String>,
    memory_kib: u64,
    env: Vec<(String, String)>,
}

fn read_fixture(path: &Path) -> Fixture {
    let text = std::fs::read_to_string(path).unwrap();
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    let mut f = Fixture {
        name: name.clone(),
        inventory: text.clone(),
        run: String::new(),
        exit: -1,
        expect: Vec::new(),
        memory_kib: MEMORY_KIB,
        env: Vec::new(),
    };
    for line in text.lines().take_while(|l| l.starts_with('#')) {
        let Some((key, value)) = line.trim_start_matches("# ").split_once(": ") else {
            continue;
        };
        match key {
            "inventory" => f.inventory = std::fs::read_to_string(repo(value)).unwrap(),
            "run" => f.run = value.to_string(),
            "exit" => f.exit = value.parse().unwrap(),
            "expect" => f.expect.push(value.to_string()),
            "memory-kib" => f.memory_kib = value.parse().unwrap(),
            "env" => {
                let (k, v) = value.split_once('=').unwrap();
                f.env.push((k.to_string(), v.to_string()));
            }
            _ => {}
        }
    }
    assert!(
        !f.run.is_empty() && f.exit >= 0 && !f.expect.is_empty(),
        "{name}: header lacks run, exit or expect"
    );
    f
}

/// Root causes 1–5, 8, 10 and 12 and the bounded options: each fixture's request is refused
/// with its exit status and a message naming the key or option, the value and the range; no
/// file outside `--out` changes and `--out` holds no output.
#[test]
fn every_hostile_fixture_is_refused_before_any_work() {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(repo("tests/fixtures/hostile"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    assert!(paths.len() >= 25, "{} fixtures", paths.len());
    let mut failures = Vec::new();
    for path in &paths {
        let f = read_fixture(path);
        let sb = Sandbox::new(&f.inventory);
        let before = sb.snapshot();
        let envs: Vec<(&str, &str)> = f
            .env
            .iter()
            .map(|(k, v)| (k.as_str(), v.as_str()))
            .collect();
        let r = run_in(sb.path(), &sb.args(&f.run), f.memory_kib, &envs);
        let mut problems = Vec::new();
        if r.code != f.exit {
            problems.push(format!("exit {} (expected {})", r.code, f.exit));
        }
        for e in &f.expect {
            if !r.stderr.contains(e.as_str()) {
                problems.push(format!("message lacks {e:?}"));
            }
        }
        if r.stderr.len() > MAX_MESSAGE {
            problems.push(format!("message of {} bytes", r.stderr.len()));
        }
        if sb.snapshot() != before {
            problems.push("a file outside --out changed".into());
        }
        if !sb.out_entries().is_empty() {
            problems.push(format!("--out holds {:?}", sb.out_entries()));
        }
        if !problems.is_empty() {
            failures.push(format!(
                "{}: {}\n  stderr: {}\n  stdout: {}",
                f.name,
                problems.join("; "),
                r.stderr.trim(),
                r.stdout.trim()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

/// Root cause 4, the legitimate side: a 300 m span at 0.03 m elements (10,000, at the
/// element bound; 20,000 DOFs) has its modes computed in under 1 GB of address space — the
/// dense solver needed 3.2 GB per matrix. f1 against the closed form π/(2L²)·√(EI/m) to 1e-3
/// (the assembled matrices' rounding floor at 10,000 elements on one span: 1.6e-4 observed,
/// see `fe::eigen`).
#[test]
fn rc04_a_long_finely_meshed_span_is_analysed_in_bounded_memory() {
    let inv = format!(
        "{}\n[[bridge]]\nid = \"L-300\"\nspan_m = 300.0\nelement_length_m = 0.03\n\
         youngs_modulus_pa = 31.6e9\nsecond_moment_m4 = 4.932\n\
         mass_per_length_kg_per_m = 8843\ndamping_ratio = 0.02\n",
        "[inventory]\nname = \"long span\""
    );
    let sb = Sandbox::new(&inv);
    let r = run_in(
        sb.path(),
        &sb.args("modes {inventory} --json --count 3"),
        1_000_000,
        &[],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let f1 = v["bridges"][0]["frequencies_hz"][0].as_f64().unwrap();
    let exact =
        std::f64::consts::PI / (2.0 * 300.0_f64.powi(2)) * (31.6e9 * 4.932 / 8843.0_f64).sqrt();
    assert!(crate::common::rel(f1, exact) < 1e-3, "f1 = {f1} vs {exact}");
}

/// Root cause 6: a symlink planted under the old fixed temporary names is never followed
/// (the set goes through a fresh, randomly named directory), and one planted under an output
/// name is refused before the run (exit 2), never replaced or written through.
#[test]
fn rc06_a_planted_symlink_is_never_followed() {
    let sb = Sandbox::new(&small());
    std::fs::write(sb.path().join("victim.txt"), "victim").unwrap();
    std::fs::create_dir(sb.out()).unwrap();
    let victim = sb.path().join("victim.txt");
    for name in ["results.json.tmp", "S-19.4.csv.tmp", "report.html.tmp"] {
        std::os::unix::fs::symlink(&victim, sb.out().join(name)).unwrap();
    }
    let before = sb.snapshot();
    let r = sb.run(QUICK);
    assert_verdict(&r);
    sb.assert_untouched(&before, "planted temporary names");
    assert!(std::fs::symlink_metadata(sb.out().join("results.json"))
        .unwrap()
        .is_file());

    std::fs::remove_file(sb.out().join("results.json")).unwrap();
    std::os::unix::fs::symlink(&victim, sb.out().join("results.json")).unwrap();
    let r = sb.run(QUICK);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("results.json is a symbolic link: refusing to replace it"),
        "{}",
        r.stderr
    );
    sb.assert_untouched(&before, "planted output name");
}

/// Root cause 7: the output set is replaced as a unit. A second run whose PDF report fails
/// (a stand-in `typst` that compiles nothing) still writes its results and CSVs — as a set —
/// and leaves no report of the first run beside them, and no temporary directory.
#[test]
fn rc07_the_output_set_is_replaced_as_a_unit() {
    let sb = Sandbox::new(&small());
    let typst = sb.path().join("fake-typst");
    std::fs::write(
        &typst,
        "#!/bin/sh\nif [ \"$1\" = --version ]; then echo 'typst 0.0.0'; exit 0; fi\n\
         echo 'error: no fonts' >&2; exit 1\n",
    )
    .unwrap();
    let mut perms = std::fs::metadata(&typst).unwrap().permissions();
    std::os::unix::fs::PermissionsExt::set_mode(&mut perms, 0o755);
    std::fs::set_permissions(&typst, perms).unwrap();
    let first = QUICK.replace("--format json", "--format json,html");
    let r = sb.run(&first);
    assert_verdict(&r);
    assert_eq!(
        sb.out_entries(),
        [
            "S-19.4.csv",
            "S-31.9.csv",
            "bridges",
            "report.html",
            "results.json",
            "upgrade.csv"
        ]
    );
    let before = sb.snapshot();
    let second = QUICK
        .replace("--speeds 60:60:1", "--speeds 70:70:1")
        .replace("--format json", "--format json,pdf");
    let r = run_in(
        sb.path(),
        &sb.args(&second),
        MEMORY_KIB,
        &[("SPANCHECK_TYPST", typst.to_str().unwrap())],
    );
    assert_ne!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("results.json and the CSVs were written, the reports were not"),
        "{}",
        r.stderr
    );
    assert_eq!(
        sb.out_entries(),
        ["S-19.4.csv", "S-31.9.csv", "results.json", "upgrade.csv"]
    );
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(sb.out().join("results.json")).unwrap())
            .unwrap();
    assert_eq!(results["settings"]["speed_min_m_per_s"], 70.0);
    let csv = std::fs::read_to_string(sb.out().join("S-19.4.csv")).unwrap();
    assert!(csv.contains("\nnone,70.000,"), "{csv}");
    sb.assert_untouched(&before, "second run");
}

/// An edit of a JSON document.
type Edit = dyn Fn(&mut serde_json::Value);

/// Root cause 9: `verify` refuses a results file of another `schema_version`, or whose runs
/// or manifest hold numbers out of bounds; `merge` refuses a partial file whose results are of
/// another schema or hold such numbers. Exit 2, naming the field.
#[test]
fn rc09_verify_and_merge_check_the_schema_and_the_numbers() {
    let sb = Sandbox::new(&small());
    let r = sb.run(QUICK);
    assert_verdict(&r);
    let text = std::fs::read_to_string(sb.out().join("results.json")).unwrap();
    let original: serde_json::Value = serde_json::from_str(&text).unwrap();
    let schema = spancheck::assess::SCHEMA_VERSION;
    let cases: [(&str, &Edit, &str); 4] = [
        (
            "schema",
            &|v| v["schema_version"] = serde_json::json!(spancheck::assess::SCHEMA_VERSION + 97),
            &format!(
                "schema_version {}, this spancheck reads schema {schema}",
                schema + 97
            ),
        ),
        (
            "no-schema",
            &|v| {
                v.as_object_mut().unwrap().remove("schema_version");
            },
            "no schema_version",
        ),
        (
            "speed",
            &|v| v["bridges"][0]["runs"][0]["speed_m_per_s"] = serde_json::json!(1e-300),
            "results.bridges[0].runs[0].speed_m_per_s: expected a finite number in [0.5, 200] \
             m/s, got 1e-300",
        ),
        (
            "manifest",
            &|v| {
                let c = v["manifest"]["command"].as_array_mut().unwrap();
                let i = c.iter().position(|a| a == "--speeds").unwrap();
                c[i + 1] = serde_json::json!("0.001:1e9:0.0001");
            },
            "the manifest's --speeds FROM: expected a finite number in [0.5, 200] m/s",
        ),
    ];
    let before = sb.snapshot();
    for (name, edit, expected) in cases {
        let mut v = original.clone();
        edit(&mut v);
        let file = sb.out().join(format!("{name}.json"));
        std::fs::write(&file, serde_json::to_string(&v).unwrap()).unwrap();
        let r = sb.run(&format!("verify {} --quiet", file.display()));
        assert_eq!(r.code, 2, "{name}: {}{}", r.stdout, r.stderr);
        assert!(r.stderr.contains(expected), "{name}: {}", r.stderr);
    }
    sb.assert_untouched(&before, "verify");

    // merge: one shard of one, then its partial file edited.
    let parts = sb.out().join("parts");
    let r = sb.run(&format!(
        "{} --shard 1/1",
        QUICK.replace("--out {out}", &format!("--out {}", parts.display()))
    ));
    assert_verdict(&r);
    let partial = parts.join("results.shard-1-of-1.json");
    let original: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&partial).unwrap()).unwrap();
    let cases: [(&Edit, String); 2] = [
        (
            &|v| {
                v["results"]["schema_version"] =
                    serde_json::json!(spancheck::assess::SCHEMA_VERSION + 97)
            },
            format!(
                "results.schema_version {}, this spancheck reads {schema}",
                schema + 97
            ),
        ),
        (
            &|v| v["results"]["bridges"][1]["runs"][0]["speed_m_per_s"] = serde_json::json!(1e9),
            "results.bridges[1].runs[0].speed_m_per_s: expected a finite number in [0.5, 200] \
             m/s, got 1000000000"
                .to_string(),
        ),
    ];
    for (edit, expected) in cases {
        let mut v = original.clone();
        edit(&mut v);
        std::fs::write(&partial, serde_json::to_string(&v).unwrap()).unwrap();
        let merged = sb.out().join("merged");
        let r = sb.run(&format!(
            "merge {} --out {} --format json",
            parts.display(),
            merged.display()
        ));
        assert_eq!(r.code, 2, "{}{}", r.stdout, r.stderr);
        assert!(r.stderr.contains(&expected), "{}", r.stderr);
        assert!(!merged.exists());
    }
}

/// Root cause 11: `--history` refuses a symlink, a directory and a device instead of
/// replacing or writing through them (exit 2, before the run); a regular file is replaced.
#[test]
fn rc11_history_refuses_symlinks_and_special_files() {
    let sb = Sandbox::new(&small());
    std::fs::write(sb.path().join("victim.txt"), "victim").unwrap();
    std::os::unix::fs::symlink(sb.path().join("victim.txt"), sb.path().join("link.csv")).unwrap();
    std::fs::create_dir(sb.path().join("dir.csv")).unwrap();
    let before = sb.snapshot();
    let sim = "simulate {inventory} --bridge S-19.4 --speed 60 --track none --history";
    for (target, why) in [
        (sb.path().join("link.csv"), "is a symbolic link"),
        (sb.path().join("dir.csv"), "is not a regular file"),
        (PathBuf::from("/dev/null"), "is not a regular file"),
    ] {
        let r = sb.run(&format!("{sim} {}", target.display()));
        assert_eq!(r.code, 2, "{}", r.stderr);
        assert!(
            r.stderr
                .contains(&format!("--history {}: {why}", target.display())),
            "{}",
            r.stderr
        );
    }
    sb.assert_untouched(&before, "--history");
    let file = sb.path().join("history.csv");
    std::fs::write(&file, "old").unwrap();
    let r = sb.run(&format!("{sim} {}", file.display()));
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(std::fs::read_to_string(&file)
        .unwrap()
        .starts_with("time_s,"));
}

/// Also (issue 25): an unusable `--out` is refused before the first run, not after all of
/// them: a file, or a directory holding a special file under an output name.
#[test]
fn an_unusable_out_is_refused_before_any_run() {
    let sb = Sandbox::new(&small());
    std::fs::write(sb.out(), "a file").unwrap();
    let before = sb.snapshot();
    let r = sb.run(QUICK);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains(&format!(
            "--out {}: exists and is not a directory",
            sb.out().display()
        )),
        "{}",
        r.stderr
    );
    sb.assert_untouched(&before, "--out a file");
    assert_eq!(std::fs::read_to_string(sb.out()).unwrap(), "a file");

    std::fs::remove_file(sb.out()).unwrap();
    std::fs::create_dir_all(sb.out().join("S-31.9.csv")).unwrap();
    let r = sb.run(QUICK);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("S-31.9.csv is not a regular file"),
        "{}",
        r.stderr
    );
    assert_eq!(sb.out_entries(), ["S-31.9.csv"]);
}

/// Also (issue 25): a megabyte-long id is cut in the message.
#[test]
fn a_megabyte_long_id_is_cut_in_the_message() {
    let long = "B".repeat(1 << 20);
    let sb = Sandbox::new(&small().replace("id = \"S-31.9\"", &format!("id = \"{long}\"")));
    let r = sb.run(QUICK);
    assert_eq!(r.code, 2, "{}", &r.stderr[..r.stderr.len().min(500)]);
    assert!(r.stderr.len() < 1000, "{} bytes", r.stderr.len());
    assert!(
        r.stderr.contains("bridge[1].id") && r.stderr.contains("(1048576 characters)"),
        "{}",
        r.stderr
    );
}

/// `docs/limits.md` states every bound of `spancheck::bounds` with its range.
#[test]
fn docs_state_every_bound() {
    let doc = std::fs::read_to_string(repo("docs/limits.md")).unwrap();
    for b in spancheck::bounds::ALL {
        let range = format!(
            "{} – {}",
            spancheck::bounds::number(b.lo),
            spancheck::bounds::number(b.hi)
        );
        let row = doc
            .lines()
            .find(|l| l.starts_with(&format!("| {} |", b.name)))
            .unwrap_or_else(|| panic!("docs/limits.md has no row for {:?}", b.name));
        assert!(
            row.contains(&range),
            "{:?}: row {row:?} lacks {range:?}",
            b.name
        );
    }
    for (what, value) in [
        (
            "MIN_CROSSING_STEPS",
            spancheck::bounds::MIN_CROSSING_STEPS.to_string(),
        ),
        (
            "MAX_STEPS_PER_RUN",
            spancheck::bounds::MAX_STEPS_PER_RUN.to_string(),
        ),
        (
            "MAX_DOF_STEPS_PER_RUN",
            format!("{:e}", spancheck::bounds::MAX_DOF_STEPS_PER_RUN),
        ),
        (
            "MAX_MEMORY_BYTES",
            format!("{} GiB", spancheck::bounds::MAX_MEMORY_BYTES >> 30),
        ),
    ] {
        assert!(
            doc.contains(&value),
            "docs/limits.md lacks {what} = {value}"
        );
    }
}

/// The train library directory (`--trains DIR`) is bounded like an inventory: a type error in
/// one of its files names the file and the key path; more than `bounds::LIBRARY_FILES`
/// files, a file above `bounds::INPUT_FILE_BYTES` (a sparse file: no disk used) and an
/// inventory above it are refused with exit 2 naming the file or directory and the bound.
#[test]
fn the_train_library_and_the_input_files_are_bounded() {
    let sb = Sandbox::new(&small());
    let lib = sb.path().join("lib");
    std::fs::create_dir(&lib).unwrap();
    let before = sb.snapshot();
    let simulate = |trains: &Path| {
        let mut a = sb.args("simulate {inventory} --bridge S-19.4 --speed 60 --model moving-force");
        a.push("--trains".into());
        a.push(trains.to_str().unwrap().into());
        run_in(sb.path(), &a, MEMORY_KIB, &[])
    };

    std::fs::write(
        lib.join("bad.toml"),
        "[[vehicle]]\nid = \"V\"\nlength_m = \"long\"\n",
    )
    .unwrap();
    let r = simulate(&lib);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("bad.toml:3:") && r.stderr.contains("vehicle[0].length_m"),
        "{}",
        r.stderr
    );
    std::fs::remove_file(lib.join("bad.toml")).unwrap();

    let big = lib.join("big.toml");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(spancheck::bounds::INPUT_FILE_BYTES.hi as u64 + 1)
        .unwrap();
    let r = simulate(&lib);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("big.toml") && r.stderr.contains("input file size"),
        "{}",
        r.stderr
    );
    std::fs::remove_file(&big).unwrap();

    let many = sb.path().join("many");
    std::fs::create_dir(&many).unwrap();
    for i in 0..=spancheck::bounds::LIBRARY_FILES.hi as usize {
        std::fs::write(many.join(format!("t{i:04}.toml")), "").unwrap();
    }
    let r = simulate(&many);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("train library files") && r.stderr.contains("[0, 1000]"),
        "{}",
        r.stderr
    );
    std::fs::remove_dir_all(&many).unwrap();

    let inv = sb.path().join("huge.toml");
    std::fs::File::create(&inv)
        .unwrap()
        .set_len(spancheck::bounds::INPUT_FILE_BYTES.hi as u64 + 1)
        .unwrap();
    let r = run_in(
        sb.path(),
        &["modes".to_string(), inv.to_str().unwrap().to_string()],
        MEMORY_KIB,
        &[],
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("huge.toml") && r.stderr.contains("input file size"),
        "{}",
        r.stderr
    );
    std::fs::remove_file(&inv).unwrap();
    sb.assert_untouched(&before, "library bounds");
}

/// The estimate counts what `assess` does (`docs/limits.md`, "What the estimate counts"), on
/// the shipped seed study: the run count by hand — 3 bridges × 6 tracks × (its speeds + 12
/// bisection probes) × 10 seeds, plus 2 solution-check cases × up to 4 re-runs (dt/2, h/2, dt/4, h/4) × up to 4 rounds × 10 seeds per
/// bridge —, the lead-in (its 60 m fade and 3 s of travel) and the divisor k in the longest run's steps (by hand from
/// `solver::run_steps`), and the terms that scale: halving dt_max at the same divisor rule
/// cannot shorten the longest run, and turning the solution check off removes its runs.
#[test]
fn the_estimate_counts_seeds_probes_checks_divisors_and_the_lead_in() {
    use spancheck::bounds::{self, Concurrency};
    let inv = crate::common::seed_inventory();
    let codes = spancheck::codes::load_dir(&repo("codes")).unwrap();
    let o = spancheck::assess::Overrides::default();
    let outline = spancheck::assess::outline(&inv, &codes, &o).unwrap();
    let (size, structures) = bounds::sweep_sizes(&inv, &outline, &o);
    assert!(size.seeds >= 1 && size.solution_check && size.bisection_rounds == 12);
    assert!(size.irregularity_lead_in);
    let e = bounds::estimate(&size, &structures, Concurrency::Sweep { threads: 2 });
    let speeds: usize = structures.iter().map(|s| s.speeds_m_per_s.len()).sum();
    let bridges = outline.bridges.len();
    let runs = (speeds + structures.len() * 12) * size.seeds
        + bridges * 2 * bounds::MAX_CHECK_ROUNDS * 4 * size.seeds;
    assert_eq!(e.runs, runs);
    // The longest run: the lowest speed of its structure, at the divisor of the highest
    // speed of the range (a probe may have it), four times that for a dt/4 re-run.
    let st = structures
        .iter()
        .find(|s| s.bridge == e.longest.0 && s.track == e.longest.1)
        .unwrap();
    let lo = st
        .speeds_m_per_s
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let hi = st.speeds_m_per_s.iter().copied().fold(0.0, f64::max);
    let k = spancheck::solver::time_step_for(size.dt_s, st.f_cut_hz, hi, size.lambda_min_m).1;
    // The lead-in by hand: the 60 m fade before the point 20 m + 3 s of travel before the
    // entry bearing, or before the start of the modelled track if that is further out.
    let x0 = -inv.analysis.approach_length_m;
    let lead = 60.0 + (x0 + 20.0 + 3.0 * lo).max(0.0);
    let length = st.running_length_m + size.axle_spread_m + lead;
    let by_hand = spancheck::solver::run_steps(length / lo, st.f1_hz, size.dt_s / f64::from(4 * k));
    assert_eq!(e.longest.3, by_hand, "{e}");
    assert!(e.total_dof_steps > 1e10 && e.total_dof_steps < bounds::MAX_DOF_STEPS_PER_SWEEP);
    assert!(e.clone().check().is_ok(), "{e}");
    let unchecked = bounds::SweepSize {
        solution_check: false,
        ..size
    };
    let u = bounds::estimate(&unchecked, &structures, Concurrency::Sweep { threads: 2 });
    assert_eq!(
        u.runs,
        runs - bridges * 2 * bounds::MAX_CHECK_ROUNDS * 4 * size.seeds
    );
    assert!(u.longest.3 < e.longest.3 && u.shared_bytes < e.shared_bytes);
    let smooth = bounds::SweepSize {
        irregularity_lead_in: false,
        ..unchecked
    };
    let s = bounds::estimate(&smooth, &structures, Concurrency::Sweep { threads: 2 });
    assert!(s.longest.3 < u.longest.3, "{s} / {u}");
    println!("seed study: {e}");
}
