//! Shared fixtures.

use std::path::{Path, PathBuf};
use std::process::Command;

use spancheck::model::{inventory, Bridge, Inventory};

/// Path of a file in the repository.
pub fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// The shipped seed-study inventory.
pub fn seed_inventory() -> Inventory {
    inventory::load(&repo("bridges/indian-railways.toml")).expect("shipped inventory loads")
}

/// Benchmark 1a beam of benchmarks.md §1.2 (the 25.28 m span of seed Table 3), as the
/// verification catalogue defines it, with its element length and damping ratio set.
pub fn beam_25_28(element_length_m: f64, damping_ratio: f64) -> Bridge {
    Bridge {
        damping_ratio,
        element_length_m,
        ..spancheck::verification::benchmark_1a_bridge()
    }
}

/// Relative difference |a − b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// `SOURCE_DATE_EPOCH` the tests run the binary with (2025-12-13T00:00:00Z), so that the
/// manifest date, and with it every output byte, is reproducible.
pub const SOURCE_DATE_EPOCH: &str = "1765584000";

/// Runs the real `spancheck` binary in the repository root with [`SOURCE_DATE_EPOCH`]:
/// (exit code, stdout, stderr).
pub fn spancheck(args: &[&str]) -> (i32, String, String) {
    spancheck_env(args, &[])
}

/// [`spancheck`] with extra environment variables.
pub fn spancheck_env(args: &[&str], envs: &[(&str, &str)]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_spancheck"))
        .args(args)
        .env("SOURCE_DATE_EPOCH", SOURCE_DATE_EPOCH)
        .envs(envs.iter().copied())
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The shipped rule tables.
pub fn shipped_codes() -> spancheck::codes::Codes {
    spancheck::codes::load_dir(&repo("codes")).expect("shipped tables load")
}

/// Runs one case of the verification catalogue (`spancheck::verification`, what `selftest`
/// runs) on the seed inventory and the shipped tables, prints its rows and asserts that every
/// check passes. Returns the rows for further assertions.
pub fn assert_case(id: &str) -> Vec<spancheck::verification::Row> {
    let inventory = seed_inventory();
    let codes = shipped_codes();
    let case = spancheck::verification::case(id).unwrap_or_else(|| panic!("no case {id}"));
    let rows = case
        .run(&spancheck::verification::Inputs {
            inventory: &inventory,
            codes: &codes,
        })
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(!rows.is_empty(), "case {id} has no checks");
    let mut failed = Vec::new();
    for r in &rows {
        let line = format!(
            "{}: {} — reference {} {}, computed {} {}, difference {:.2e} (tolerance {:.1e} {:?}){}",
            r.id,
            r.title,
            r.reference,
            r.unit,
            r.computed,
            r.unit,
            r.difference,
            r.tolerance.value,
            r.tolerance.kind,
            if r.passed { "" } else { " FAILED" }
        );
        eprintln!("{line}");
        if !r.passed {
            failed.push(line);
        }
    }
    assert!(failed.is_empty(), "{}", failed.join("\n"));
    rows
}

/// A copy of `codes/` in a temporary directory with one limit made wrong: the RDSO CDA
/// coefficient 8.0 becomes 9.0, so that table's golden examples fail and the others hold.
pub fn codes_with_wrong_rdso_limit() -> tempfile::TempDir {
    let tmp = tempfile::tempdir().unwrap();
    for entry in std::fs::read_dir(repo("codes")).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "toml") {
            std::fs::copy(&p, tmp.path().join(p.file_name().unwrap())).unwrap();
        }
    }
    let rdso = tmp.path().join("rdso-bridge-rules-2008.toml");
    let text = std::fs::read_to_string(&rdso).unwrap();
    let edited = text.replace(
        "limit = \"min(0.15 + 8.0/(6.0 + L_m), 1.0)\"",
        "limit = \"min(0.15 + 9.0/(6.0 + L_m), 1.0)\"",
    );
    assert_ne!(text, edited, "the RDSO formula moved; update this helper");
    std::fs::write(&rdso, edited).unwrap();
    tmp
}
