//! Records the git revision the binary was built from, for the reproducibility manifest of
//! every assessment (`results.json` → `manifest.git_revision`). Outside a git checkout (a
//! source tarball) the revision is "unknown"; a checkout with uncommitted changes gets a
//! "-dirty" suffix, so a report never claims a revision it was not built from.

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    // GIT_OPTIONAL_LOCKS=0: `git status` would otherwise refresh .git/index, which the
    // rerun-if-changed below watches, so a fresh clone rebuilt itself once more.
    let out = Command::new("git")
        .env("GIT_OPTIONAL_LOCKS", "0")
        .args(args)
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    let rev = git(&["rev-parse", "--short=12", "HEAD"]).unwrap_or_else(|| "unknown".into());
    let dirty =
        git(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
    let rev = if dirty && rev != "unknown" {
        format!("{rev}-dirty")
    } else {
        rev
    };
    println!("cargo:rustc-env=SPANCHECK_GIT_REVISION={rev}");
    // Re-run when HEAD moves or the index changes (commits, checkouts, staging).
    if let Some(dir) = git(&["rev-parse", "--git-dir"]) {
        println!("cargo:rerun-if-changed={dir}/HEAD");
        println!("cargo:rerun-if-changed={dir}/index");
    }
    if let (Some(common), Some(r)) = (
        git(&["rev-parse", "--git-common-dir"]),
        git(&["symbolic-ref", "-q", "HEAD"]),
    ) {
        println!("cargo:rerun-if-changed={common}/{r}");
    }
    // Edits that make the tree dirty without touching the index.
    for p in ["build.rs", "Cargo.toml", "src", "templates"] {
        println!("cargo:rerun-if-changed={p}");
    }
}
