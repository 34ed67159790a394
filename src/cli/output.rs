//! Everything an assessment writes: `results.json`, one CSV per bridge and the reports, each
//! file written atomically (temporary sibling + rename), and the reproducibility manifest.
//! `assess` and `merge` both write through [`write_outputs`], so a merged run cannot differ
//! from a single one in what it writes.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;
use spancheck::assess::{AssessResults, Overrides};
use spancheck::codes::Codes;
use spancheck::manifest::Manifest;
use spancheck::model::{Inventory, Signoff, SignoffEntry};
use spancheck::report::{self, pdf};
use spancheck::Error;

/// An output format of `assess --format`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Format {
    /// `results.json` and the CSVs (always written).
    Json,
    /// `report.html`.
    Html,
    /// `report.pdf` via the `typst` CLI.
    Pdf,
}

/// Parses `--format` values.
pub(crate) fn parse_formats(values: &[String]) -> anyhow::Result<Vec<Format>> {
    let mut out = Vec::new();
    for v in values {
        let f = match v.trim() {
            "json" => Format::Json,
            "html" => Format::Html,
            "pdf" => Format::Pdf,
            other => {
                return Err(Error::Usage(format!(
                    "--format {other:?}: expected a comma-separated list of json, html, pdf"
                ))
                .into())
            }
        };
        if !out.contains(&f) {
            out.push(f);
        }
    }
    Ok(out)
}

/// The canonical command that reproduces an assessment (see [`spancheck::manifest`]).
pub(crate) fn canonical_command(inventory: &Path, codes_dir: &Path, o: &Overrides) -> Vec<String> {
    let mut c = vec![
        "spancheck".to_string(),
        "assess".to_string(),
        inventory.display().to_string(),
        "--codes".to_string(),
        codes_dir.display().to_string(),
    ];
    if let Some((a, b, s)) = o.speeds_m_per_s {
        c.push("--speeds".into());
        c.push(format!("{a}:{b}:{s}"));
    }
    if let Some(t) = &o.tracks {
        c.push("--tracks".into());
        c.push(t.join(","));
    }
    if let Some(r) = &o.governing_rule_sets {
        c.push("--governing-rule-sets".into());
        c.push(r.join(","));
    }
    if let Some(r) = &o.informative_rule_sets {
        c.push("--informative-rule-sets".into());
        c.push(r.join(","));
    }
    if o.no_refinement {
        c.push("--no-refinement".into());
    }
    c
}

/// The manifest of an assessment of `inventory` with the tables in `codes_dir`: every loaded
/// table is hashed (bridges may name their own rule sets, and a shard must not record fewer
/// tables than its siblings because it holds other bridges).
pub(crate) fn manifest(
    inventory: &Path,
    codes_dir: &Path,
    codes: &Codes,
    overrides: &Overrides,
) -> anyhow::Result<Manifest> {
    let tables: Vec<&Path> = codes.sets.iter().map(|s| s.file.as_path()).collect();
    Ok(Manifest::new(
        inventory,
        &tables,
        canonical_command(inventory, codes_dir, overrides),
    )?)
}

/// Fails early (before any run) when `--format pdf` is asked for and typst cannot be run.
pub(crate) fn check_formats(formats: &[Format]) -> anyhow::Result<()> {
    if formats.contains(&Format::Pdf) {
        pdf::typst_version().map_err(|e| Error::Usage(e.to_string()))?;
    }
    Ok(())
}

/// Writes the outputs of an assessment into `out`: the per-bridge CSVs and `results.json`
/// always, then the reports of `formats` (`report.html`; `report.pdf` with its Typst sources
/// and figures in `report-src/`). Every file is complete or absent: each is written to a
/// temporary sibling and renamed.
pub(crate) fn write_outputs(
    inv: &Inventory,
    codes: &Codes,
    overrides: &Overrides,
    signoff: &Signoff,
    results: &AssessResults,
    out: &Path,
    formats: &[Format],
) -> anyhow::Result<()> {
    write_csvs(results, out)?;
    let json = serde_json::to_string_pretty(results)? + "\n";
    write_atomically(&out.join("results.json"), |w| w.write_all(json.as_bytes()))?;
    write_atomically(&out.join("upgrade.csv"), |w| results.write_upgrade_csv(w))?;
    if !(formats.contains(&Format::Html) || formats.contains(&Format::Pdf)) {
        return Ok(());
    }
    let data = report::build(&report::Inputs {
        results,
        inventory: inv,
        codes,
        overrides,
        signoff,
    })?;
    if formats.contains(&Format::Html) {
        let html = report::html::render(&data)?;
        write_atomically(&out.join("report.html"), |w| w.write_all(html.as_bytes()))?;
    }
    if formats.contains(&Format::Pdf) {
        let src = out.join("report-src");
        let typ = pdf::write_sources(&data, &src).map_err(|e| Error::Usage(e.to_string()))?;
        let epoch = results
            .manifest
            .as_ref()
            .and_then(|m| humantime::parse_rfc3339(&m.date).ok())
            .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
            .map_or(0, |d| d.as_secs());
        let tmp = out.join("report.pdf.tmp");
        pdf::compile(&typ, &src, &tmp, epoch).context("PDF report")?;
        std::fs::rename(&tmp, out.join("report.pdf")).map_err(|source| Error::Io {
            action: "rename into",
            path: out.join("report.pdf"),
            source,
        })?;
    }
    Ok(())
}

/// Creates `out` and writes one CSV per bridge of `results` into it.
pub(crate) fn write_csvs(results: &AssessResults, out: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(out).map_err(|source| Error::Io {
        action: "create",
        path: out.to_path_buf(),
        source,
    })?;
    for b in &results.bridges {
        let path = out.join(format!("{}.csv", b.id));
        write_atomically(&path, |w| AssessResults::write_bridge_csv(b, w))?;
    }
    Ok(())
}

/// Writes a file through a temporary sibling and a rename, so that no truncated file is ever
/// left under the final name: the data are flushed to the disk (`fsync`) before the rename,
/// so that after a crash or power loss the name holds either the old file or the whole new
/// one, and a failed write removes its temporary file.
pub(crate) fn write_atomically(
    path: &Path,
    f: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> anyhow::Result<()> {
    let tmp: PathBuf = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("out")
    ));
    let file = std::fs::File::create(&tmp).map_err(|source| Error::Io {
        action: "create",
        path: tmp.clone(),
        source,
    })?;
    let mut w = std::io::BufWriter::new(file);
    let written = f(&mut w)
        .and_then(|()| w.flush())
        .and_then(|()| w.get_ref().sync_all());
    drop(w);
    if let Err(source) = written {
        // Best effort: the write error is the one to report.
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::Io {
            action: "write",
            path: tmp,
            source,
        }
        .into());
    }
    std::fs::rename(&tmp, path).map_err(|source| {
        let _ = std::fs::remove_file(&tmp);
        Error::Io {
            action: "rename into",
            path: path.to_path_buf(),
            source,
        }
    })?;
    Ok(())
}

/// Parses a sign-off flag value `NAME` or `NAME,YYYY-MM-DD`.
pub(crate) fn parse_signoff(flag: &str, value: &str) -> anyhow::Result<SignoffEntry> {
    let (name, date) = match value.rsplit_once(',') {
        Some((n, d)) if spancheck::model::inventory::is_iso_date(d.trim()) => {
            (n.trim(), Some(d.trim().to_string()))
        }
        _ => (value.trim(), None),
    };
    if name.is_empty() {
        return Err(Error::Usage(format!(
            "{flag} {value:?}: expected NAME or NAME,YYYY-MM-DD"
        ))
        .into());
    }
    Ok(SignoffEntry {
        name: Some(name.to_string()),
        date,
    })
}

/// The report sign-off flags of `assess` and `merge`.
#[derive(Debug, clap::Args)]
pub(crate) struct SignoffArgs {
    /// Report sign-off: prepared by NAME or NAME,YYYY-MM-DD (overrides the inventory's
    /// `[signoff]`; blank lines are left for hand signing).
    #[arg(long, value_name = "NAME[,DATE]")]
    prepared_by: Option<String>,
    /// Report sign-off: checked by NAME or NAME,YYYY-MM-DD.
    #[arg(long, value_name = "NAME[,DATE]")]
    checked_by: Option<String>,
    /// Report sign-off: approved by NAME or NAME,YYYY-MM-DD.
    #[arg(long, value_name = "NAME[,DATE]")]
    approved_by: Option<String>,
}

impl SignoffArgs {
    /// The inventory's `[signoff]` with the flags taking precedence.
    pub(crate) fn resolve(&self, inv: &Inventory) -> anyhow::Result<Signoff> {
        let mut s = inv.signoff.clone();
        for (flag, v, slot) in [
            ("--prepared-by", &self.prepared_by, &mut s.prepared),
            ("--checked-by", &self.checked_by, &mut s.checked),
            ("--approved-by", &self.approved_by, &mut s.approved),
        ] {
            if let Some(v) = v {
                *slot = parse_signoff(flag, v)?;
            }
        }
        Ok(s)
    }
}

#[cfg(test)]
mod tests {
    use super::write_atomically;
    use std::io::Write;

    /// A write that fails part-way leaves neither the final file nor its temporary sibling,
    /// and an existing file under the name is kept; a write that succeeds replaces it whole.
    #[test]
    fn failed_write_leaves_no_file_and_keeps_the_old_one() {
        let dir = std::env::temp_dir().join(format!("spancheck-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("results.json");
        let tmp = dir.join("results.json.tmp");
        let failing = |w: &mut std::io::BufWriter<std::fs::File>| {
            w.write_all(b"{\"partial\": ")?;
            Err(std::io::Error::other("disk full"))
        };
        let err = write_atomically(&path, failing).unwrap_err();
        assert!(format!("{err:#}").contains("disk full"), "{err:#}");
        assert!(!path.exists() && !tmp.exists());

        write_atomically(&path, |w| w.write_all(b"old")).unwrap();
        assert!(write_atomically(&path, failing).is_err());
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        assert!(!tmp.exists());
        write_atomically(&path, |w| w.write_all(b"new")).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new");
        assert!(!tmp.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
