//! The reproducibility manifest of an assessment: what produced a `results.json` — the
//! spancheck version and git revision, the SHA-256 of the inventory and of every rule table
//! used, the command that reproduces it, and the date.
//!
//! The date is `SOURCE_DATE_EPOCH` when that is set (the reproducible-builds convention), so
//! the same inputs give byte-identical results and reports; otherwise the wall clock.
//!
//! The command is the canonical single-machine `spancheck assess` invocation that gives the
//! same results — only the options that change results appear (speeds, tracks, rule sets, and
//! the train library directory when the sweep uses a library train);
//! where the output went, how many threads ran and whether the run was sharded do not, so a
//! sharded-and-merged run and a single run carry the same manifest.

use std::path::Path;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::error::{Error, Result};

/// One input file and its hash.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct HashedFile {
    /// The path as it was given (relative paths are relative to the working directory of the
    /// run).
    pub path: String,
    /// SHA-256 of the file's bytes, lower-case hex.
    pub sha256: String,
}

impl HashedFile {
    /// Hashes the file at `path`.
    ///
    /// # Errors
    /// [`Error::Io`] when the file cannot be read.
    pub fn of(path: &Path) -> Result<HashedFile> {
        Ok(HashedFile {
            path: path.display().to_string(),
            sha256: sha256_file(path)?,
        })
    }
}

/// What produced a results file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// spancheck's version.
    pub spancheck_version: String,
    /// Git revision of the build (`-dirty` when built from a modified tree, `unknown` outside
    /// a checkout).
    pub git_revision: String,
    /// The canonical command that reproduces the results (see the module docs).
    pub command: Vec<String>,
    /// Date of the run, RFC 3339, UTC.
    pub date: String,
    /// Where the date came from: `"SOURCE_DATE_EPOCH"` or `"clock"`.
    pub date_source: String,
    /// The inventory.
    pub inventory: HashedFile,
    /// Every rule table whose rule sets were applied, in file-name order.
    pub rule_tables: Vec<HashedFile>,
    /// The train library files the assessment read (the files defining the sweep's trains
    /// and their vehicles, [`crate::model::Inventory::library_files_used`]), sorted; absent
    /// when it used nothing of a library.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub train_library: Vec<HashedFile>,
}

/// Git revision spancheck was built from.
pub const GIT_REVISION: &str = env!("SPANCHECK_GIT_REVISION");

/// SHA-256 of a file, lower-case hex.
///
/// # Errors
/// [`Error::Io`] when the file cannot be read.
pub fn sha256_file(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        action: "read",
        path: path.to_owned(),
        source,
    })?;
    Ok(sha256_hex(&bytes))
}

/// SHA-256 of bytes, lower-case hex.
#[must_use]
pub fn sha256_hex(bytes: &[u8]) -> String {
    use std::fmt::Write;
    Sha256::digest(bytes)
        .iter()
        .fold(String::with_capacity(64), |mut s, b| {
            let _ = write!(s, "{b:02x}");
            s
        })
}

/// The date of a run: `SOURCE_DATE_EPOCH` (seconds since 1970, UTC) when set, else now.
/// Returns (RFC 3339 date, source, seconds since the epoch).
///
/// # Errors
/// [`Error::Usage`] when `SOURCE_DATE_EPOCH` is set but is not a non-negative integer.
pub fn run_date() -> Result<(String, &'static str, u64)> {
    let (secs, source) = match std::env::var("SOURCE_DATE_EPOCH") {
        Ok(s) => (
            s.trim().parse::<u64>().map_err(|_| {
                Error::Usage(format!(
                    "SOURCE_DATE_EPOCH={s:?}: expected whole seconds since 1970-01-01 UTC"
                ))
            })?,
            "SOURCE_DATE_EPOCH",
        ),
        Err(_) => (
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs()),
            "clock",
        ),
    };
    let t = std::time::UNIX_EPOCH + std::time::Duration::from_secs(secs);
    Ok((
        humantime::format_rfc3339_seconds(t).to_string(),
        source,
        secs,
    ))
}

impl Manifest {
    /// Builds the manifest of an assessment of `inventory` with the rule tables `tables`, the
    /// train library files `library` and the canonical `command`.
    ///
    /// # Errors
    /// An input file cannot be read, or `SOURCE_DATE_EPOCH` is malformed.
    pub fn new(
        inventory: &Path,
        tables: &[&Path],
        library: &[std::path::PathBuf],
        command: Vec<String>,
    ) -> Result<Manifest> {
        let (date, source, _) = run_date()?;
        Ok(Manifest {
            spancheck_version: env!("CARGO_PKG_VERSION").to_string(),
            git_revision: GIT_REVISION.to_string(),
            command,
            date,
            date_source: source.to_string(),
            inventory: HashedFile::of(inventory)?,
            rule_tables: tables
                .iter()
                .map(|p| HashedFile::of(p))
                .collect::<Result<Vec<_>>>()?,
            train_library: library
                .iter()
                .map(|p| HashedFile::of(p))
                .collect::<Result<Vec<_>>>()?,
        })
    }

    /// The inputs whose current hash differs from the recorded one (or that cannot be read),
    /// as human-readable lines; empty when all match.
    #[must_use]
    pub fn changed_inputs(&self) -> Vec<String> {
        std::iter::once(&self.inventory)
            .chain(&self.rule_tables)
            .chain(&self.train_library)
            .filter_map(|f| match sha256_file(Path::new(&f.path)) {
                Ok(h) if h == f.sha256 => None,
                Ok(h) => Some(format!(
                    "{}: SHA-256 is {h}, the results record {}",
                    f.path, f.sha256
                )),
                Err(e) => Some(format!(
                    "{}: cannot be read ({e}); relative paths are relative to the directory \
                     assess ran in",
                    f.path
                )),
            })
            .collect()
    }
}

/// The inputs named by a manifest's canonical command: inventory path, rule-table directory
/// and the result-changing overrides.
#[derive(Debug, Clone, PartialEq)]
pub struct CommandInputs {
    /// Inventory file.
    pub inventory: std::path::PathBuf,
    /// Rule-table directory.
    pub codes_dir: std::path::PathBuf,
    /// Train library directory (`--trains`), recorded when the assessment used the library.
    pub trains_dir: Option<std::path::PathBuf>,
    /// `--speeds`, `--tracks`, `--rule-sets`, `--no-refinement`.
    pub overrides: crate::assess::Overrides,
}

impl Manifest {
    /// Parses the canonical command back into its inputs.
    ///
    /// # Errors
    /// [`Error::Usage`] when the command is not a canonical `spancheck assess` command.
    pub fn command_inputs(&self) -> Result<CommandInputs> {
        let bad = |why: &str| {
            Error::Usage(format!(
                "manifest command {:?} is not a canonical `spancheck assess` command: {why}",
                self.command.join(" ")
            ))
        };
        let c = &self.command;
        if c.len() < 3 || c[0] != "spancheck" || c[1] != "assess" {
            return Err(bad("it must start with `spancheck assess <inventory>`"));
        }
        let mut out = CommandInputs {
            inventory: c[2].clone().into(),
            codes_dir: "codes".into(),
            trains_dir: None,
            overrides: crate::assess::Overrides::default(),
        };
        let mut i = 3;
        while i < c.len() {
            if c[i] == "--no-refinement" {
                out.overrides.no_refinement = true;
                i += 1;
                continue;
            }
            let value = c
                .get(i + 1)
                .ok_or_else(|| bad("an option lacks its value"))?;
            let list = || value.split(',').map(str::to_string).collect::<Vec<_>>();
            match c[i].as_str() {
                "--codes" => out.codes_dir = value.into(),
                "--trains" => out.trains_dir = Some(value.into()),
                "--tracks" => out.overrides.tracks = Some(list()),
                "--governing-rule-sets" => out.overrides.governing_rule_sets = Some(list()),
                "--informative-rule-sets" => out.overrides.informative_rule_sets = Some(list()),
                "--speeds" => {
                    let p: Vec<f64> = value
                        .split(':')
                        .map(|x| {
                            x.parse::<f64>()
                                .map_err(|_| bad("--speeds is not FROM:TO:STEP"))
                        })
                        .collect::<Result<_>>()?;
                    if p.len() != 3 {
                        return Err(bad("--speeds is not FROM:TO:STEP"));
                    }
                    crate::bounds::check_grid("the manifest's --speeds", (p[0], p[1], p[2]))?;
                    out.overrides.speeds_m_per_s = Some((p[0], p[1], p[2]));
                }
                other => return Err(bad(&format!("unknown option {other:?}"))),
            }
            i += 2;
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sha256_of_known_strings() {
        // FIPS 180-2 appendix B.1 and the empty message.
        assert_eq!(
            sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        assert_eq!(
            sha256_hex(b""),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"
        );
    }
}
