//! The PDF report: a Typst document (`templates/report.typ`, compiled into the binary) that
//! reads `report-data.json` and the figure SVGs written next to it, compiled by the `typst`
//! CLI as a separate process. No user string is ever spliced into Typst source.
//!
//! `typst compile` runs with `--root` set to the source directory, `--ignore-system-fonts`
//! (only the fonts embedded in typst: the output does not depend on the machine's fonts) and
//! `--creation-timestamp` set to the assessment's date, so the PDF is reproducible too.
//!
//! The same sources give the whole report (summary, design basis, one chapter per bridge,
//! appendices) and, with `--input bridge=<id>`, the PDF of one bridge (the cover and that
//! bridge's chapter with its runs), which `--format pdf-per-bridge` writes for every bridge.

use std::path::{Path, PathBuf};
use std::process::Command;

use thiserror::Error;

use super::ReportData;

/// The Typst template.
pub const TEMPLATE: &str = include_str!("../../templates/report.typ");

/// What can go wrong making the PDF.
#[derive(Debug, Error)]
pub enum PdfError {
    /// The `typst` binary is not on PATH (or where `SPANCHECK_TYPST` points).
    #[error(
        "--format pdf needs the Typst CLI, and `{program}` was not found: install it with \
         `cargo install --locked typst-cli` (or set SPANCHECK_TYPST to its path); \
         the HTML report does not need it"
    )]
    Missing {
        /// The program looked for.
        program: String,
    },
    /// Writing the sources failed.
    #[error("failed to write {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// typst ran and failed.
    #[error("typst compile failed (exit status {status}):\n{stderr}")]
    Compile {
        /// Exit status.
        status: String,
        /// Its stderr.
        stderr: String,
    },
}

/// The typst program: `SPANCHECK_TYPST` or `typst` on PATH.
#[must_use]
pub fn typst_program() -> String {
    std::env::var("SPANCHECK_TYPST").unwrap_or_else(|_| "typst".into())
}

/// Checks that typst can be run, returning its version line.
///
/// # Errors
/// [`PdfError::Missing`].
pub fn typst_version() -> Result<String, PdfError> {
    let program = typst_program();
    match Command::new(&program).arg("--version").output() {
        Ok(o) if o.status.success() => Ok(String::from_utf8_lossy(&o.stdout).trim().to_string()),
        _ => Err(PdfError::Missing { program }),
    }
}

/// Writes the Typst sources (template, `report-data.json`, figures) into `src_dir`, which is
/// created; returns the path of the `.typ` file.
///
/// # Errors
/// [`PdfError::Io`].
pub fn write_sources(d: &ReportData, src_dir: &Path) -> Result<PathBuf, PdfError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| PdfError::Io { path, source }
    };
    std::fs::create_dir_all(src_dir).map_err(io(src_dir))?;
    let typ = src_dir.join("report.typ");
    std::fs::write(&typ, TEMPLATE).map_err(io(&typ))?;
    let data = src_dir.join("report-data.json");
    let json = serde_json::to_string_pretty(d).expect("report data serialises") + "\n";
    std::fs::write(&data, json).map_err(io(&data))?;
    for f in d
        .comparison
        .iter()
        .chain(d.bridges.iter().flat_map(|b| &b.figures))
    {
        let p = src_dir.join(&f.file);
        std::fs::write(&p, &f.svg).map_err(io(&p))?;
    }
    Ok(typ)
}

/// Compiles `typ` (inside `root`) to `pdf`, with the creation timestamp `epoch_s`: the whole
/// report, or with `bridge` the PDF of that bridge alone.
///
/// # Errors
/// [`PdfError::Missing`] without typst, [`PdfError::Compile`] with its stderr when it fails.
pub fn compile(
    typ: &Path,
    root: &Path,
    pdf: &Path,
    epoch_s: u64,
    bridge: Option<&str>,
) -> Result<(), PdfError> {
    let program = typst_program();
    let mut cmd = Command::new(&program);
    cmd.arg("compile");
    if let Some(id) = bridge {
        cmd.arg("--input").arg(format!("bridge={id}"));
    }
    let out = cmd
        .arg("--root")
        .arg(root)
        .arg("--ignore-system-fonts")
        .args(["--format", "pdf"])
        .arg("--creation-timestamp")
        .arg(epoch_s.to_string())
        .arg(typ)
        .arg(pdf)
        .output()
        .map_err(|_| PdfError::Missing {
            program: program.clone(),
        })?;
    if out.status.success() {
        Ok(())
    } else {
        Err(PdfError::Compile {
            status: out
                .status
                .code()
                .map_or_else(|| "signal".into(), |c| c.to_string()),
            stderr: String::from_utf8_lossy(&out.stderr).trim().to_string(),
        })
    }
}
