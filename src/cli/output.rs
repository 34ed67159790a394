//! Everything an assessment writes: `results.json`, one CSV per bridge and the reports, and
//! the reproducibility manifest. `assess` and `merge` both write through [`write_outputs`], so
//! a merged run cannot differ from a single one in what it writes.
//!
//! ## The output set
//! The files of one run are written as a set ([`OutputSet`]): into a fresh temporary
//! directory inside `--out`, created exclusively under a random name (so no planted file or
//! symlink can be in it), each file created new and flushed to the disk; only when every file
//! is complete are they renamed into `--out` — the old `results.json` (or partial file) first
//! removed, the CSVs and reports renamed in, and the new `results.json` renamed in last. A
//! rename replaces a directory entry and never follows a symlink. So `results.json` is present
//! only beside the files of its own run: a failure or a kill before the end leaves the old set
//! whole, or (between the first and the last rename) no `results.json` at all. Before the
//! first run [`check_out`] refuses an `--out` that is not a writable directory and any output
//! name in it that is a symlink or a special file.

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
    /// `report.pdf` and one PDF per bridge, `bridges/<id>.pdf` (the summary's cover and that
    /// bridge's chapter).
    PdfPerBridge,
}

/// Parses `--format` values.
pub(crate) fn parse_formats(values: &[String]) -> anyhow::Result<Vec<Format>> {
    let mut out = Vec::new();
    for v in values {
        let f = match v.trim() {
            "json" => Format::Json,
            "html" => Format::Html,
            "pdf" => Format::Pdf,
            "pdf-per-bridge" => Format::PdfPerBridge,
            other => {
                return Err(Error::Usage(format!(
                    "--format {other:?}: expected a comma-separated list of json, html, pdf, \
                     pdf-per-bridge"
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
pub(crate) fn canonical_command(
    inventory: &Path,
    codes_dir: &Path,
    trains_dir: Option<&Path>,
    o: &Overrides,
) -> Vec<String> {
    let mut c = vec![
        "spancheck".to_string(),
        "assess".to_string(),
        inventory.display().to_string(),
        "--codes".to_string(),
        codes_dir.display().to_string(),
    ];
    if let Some(d) = trains_dir {
        c.push("--trains".into());
        c.push(d.display().to_string());
    }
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

/// The manifest of an assessment of `inventory` (loaded as `inv`) with the tables in
/// `codes_dir`: every loaded table is hashed (bridges may name their own rule sets, and a
/// shard must not record fewer tables than its siblings because it holds other bridges), and
/// so is every train library file the sweep reads; the command then names the library's
/// directory, so that `verify` and `merge` load the same library.
pub(crate) fn manifest(
    inventory: &Path,
    inv: &Inventory,
    codes_dir: &Path,
    codes: &Codes,
    overrides: &Overrides,
) -> anyhow::Result<Manifest> {
    let tables: Vec<&Path> = codes.sets.iter().map(|s| s.file.as_path()).collect();
    let library = inv.library_files_used();
    let trains_dir = match (&inv.library, library.is_empty()) {
        (Some(l), false) => Some(l.dir.as_path()),
        _ => None,
    };
    Ok(Manifest::new(
        inventory,
        &tables,
        &library,
        canonical_command(inventory, codes_dir, trains_dir, overrides),
    )?)
}

/// Fails early (before any run) when `--format pdf` is asked for and typst cannot be run.
pub(crate) fn check_formats(formats: &[Format]) -> anyhow::Result<()> {
    if formats.contains(&Format::Pdf) || formats.contains(&Format::PdfPerBridge) {
        pdf::typst_version().map_err(|e| Error::Usage(e.to_string()))?;
    }
    Ok(())
}

/// Writes the outputs of an assessment into `out` as one set ([`OutputSet`]): the per-bridge
/// CSVs and `results.json` always, then the reports of `formats` (`report.html` with one page
/// per bridge in `bridges/`; `report.pdf` with its Typst sources and figures in
/// `report-src/`, and with `pdf-per-bridge` one PDF per bridge in `bridges/`).
pub(crate) fn write_outputs(
    inv: &Inventory,
    codes: &Codes,
    overrides: &Overrides,
    signoff: &Signoff,
    results: &AssessResults,
    out: &Path,
    formats: &[Format],
) -> anyhow::Result<()> {
    let mut set = OutputSet::begin(out)?;
    write_csvs(&mut set, results)?;
    let reports = write_reports(&mut set, inv, codes, overrides, signoff, results, formats);
    let json = serde_json::to_string_pretty(results)? + "\n";
    set.file(UPGRADE_CSV, |w| results.write_upgrade_csv(w))?;
    set.file(RESULTS_JSON, |w| w.write_all(json.as_bytes()))?;
    // Reports of an earlier run must not stay beside these results.
    let reports_of_any_run = [REPORT_HTML, REPORT_PDF, REPORT_SRC, REPORT_BRIDGES];
    match reports {
        Ok(()) => set.commit(RESULTS_JSON, &reports_of_any_run),
        Err(e) => {
            // The hours of computation are not lost to a failed report: the results and CSVs
            // are complete and go in as a set, without reports.
            set.forget(&reports_of_any_run);
            set.commit(RESULTS_JSON, &reports_of_any_run)?;
            Err(e.context(format!(
                "{}: results.json and the CSVs were written, the reports were not",
                out.display()
            )))
        }
    }
}

/// Adds the reports of `formats` to the set.
fn write_reports(
    set: &mut OutputSet,
    inv: &Inventory,
    codes: &Codes,
    overrides: &Overrides,
    signoff: &Signoff,
    results: &AssessResults,
    formats: &[Format],
) -> anyhow::Result<()> {
    let pdf_per_bridge = formats.contains(&Format::PdfPerBridge);
    let want_pdf = formats.contains(&Format::Pdf) || pdf_per_bridge;
    if !(formats.contains(&Format::Html) || want_pdf) {
        return Ok(());
    }
    let data = report::build(&report::Inputs {
        results,
        inventory: inv,
        codes,
        overrides,
        signoff,
    })?;
    // `bridges/`: the pages (and per-bridge PDFs) of this run only, a fresh directory.
    let bridges_dir = if formats.contains(&Format::Html) || pdf_per_bridge {
        let d = set.dir(REPORT_BRIDGES);
        std::fs::create_dir(&d).map_err(|source| Error::Io {
            action: "create",
            path: d.clone(),
            source,
        })?;
        Some(d)
    } else {
        None
    };
    if formats.contains(&Format::Html) {
        let html = report::html::render(&data)?;
        let dir = bridges_dir.as_ref().expect("created for html");
        for (path, page) in &html.bridges {
            // `path` is `bridges/<id>.html`; ids are safe file names (inventory checks).
            let name = Path::new(path)
                .file_name()
                .ok_or_else(|| Error::Usage(format!("bridge page path {path:?}")))?;
            let target = dir.join(name);
            std::fs::write(&target, page.as_bytes()).map_err(|source| Error::Io {
                action: "write",
                path: target.clone(),
                source,
            })?;
        }
        set.file(REPORT_HTML, |w| w.write_all(html.summary.as_bytes()))?;
    }
    if want_pdf {
        let src = set.dir(REPORT_SRC);
        let typ = pdf::write_sources(&data, &src).map_err(|e| Error::Usage(e.to_string()))?;
        let epoch = results
            .manifest
            .as_ref()
            .and_then(|m| humantime::parse_rfc3339(&m.date).ok())
            .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
            .map_or(0, |d| d.as_secs());
        let pdf_path = set.reserve(REPORT_PDF);
        pdf::compile(&typ, &src, &pdf_path, epoch, None).context("PDF report")?;
        if pdf_per_bridge {
            let dir = bridges_dir.as_ref().expect("created for pdf-per-bridge");
            for b in &data.bridges {
                pdf::compile(
                    &typ,
                    &src,
                    &dir.join(format!("{}.pdf", b.id)),
                    epoch,
                    Some(&b.id),
                )
                .with_context(|| format!("PDF report of bridge {}", b.id))?;
            }
        }
    }
    Ok(())
}

/// `results.json`.
pub(crate) const RESULTS_JSON: &str = "results.json";
/// `upgrade.csv`, the upgrade delta (issue 30).
pub(crate) const UPGRADE_CSV: &str = "upgrade.csv";
/// `report.html`.
pub(crate) const REPORT_HTML: &str = "report.html";
/// `report.pdf`.
pub(crate) const REPORT_PDF: &str = "report.pdf";
/// `report-src/`, the PDF's Typst sources and figures.
pub(crate) const REPORT_SRC: &str = "report-src";
/// `bridges/`, one page (and with `pdf-per-bridge` one PDF) per bridge.
pub(crate) const REPORT_BRIDGES: &str = "bridges";

/// The names an assessment of `bridge_ids` may write into `--out` besides `marker`
/// (`results.json` or the partial file): what [`check_out`] inspects.
pub(crate) fn output_names<'a>(
    marker: &str,
    bridge_ids: impl IntoIterator<Item = &'a str>,
    reports: bool,
) -> Vec<String> {
    let mut names = vec![marker.to_string(), UPGRADE_CSV.to_string()];
    names.extend(bridge_ids.into_iter().map(csv_name));
    if reports {
        names.extend([REPORT_HTML, REPORT_PDF, REPORT_SRC, REPORT_BRIDGES].map(String::from));
    }
    names
}

fn csv_name(id: &str) -> String {
    format!("{id}.csv")
}

/// Adds one CSV per bridge of `results` to the set.
pub(crate) fn write_csvs(set: &mut OutputSet, results: &AssessResults) -> anyhow::Result<()> {
    for b in &results.bridges {
        set.file(&csv_name(&b.id), |w| AssessResults::write_bridge_csv(b, w))?;
    }
    Ok(())
}

/// Checks, before any run, that `out` can take the outputs: it is a directory (created if
/// missing) in which a file can be created, and none of `names` in it is a symlink or
/// anything but a regular file (`report-src`: a directory). A symlink `out` itself is the
/// user's own choice and is followed.
///
/// # Errors
/// [`Error::Usage`] naming `--out` or the entry (exit status 2).
pub(crate) fn check_out(out: &Path, names: &[String]) -> anyhow::Result<()> {
    let refuse = |what: String| -> anyhow::Result<()> {
        Err(Error::Usage(format!("--out {}: {what}", out.display())).into())
    };
    match std::fs::metadata(out) {
        Ok(m) if !m.is_dir() => return refuse("exists and is not a directory".into()),
        Ok(_) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            if let Err(e) = std::fs::create_dir_all(out) {
                return refuse(format!("cannot be created ({e})"));
            }
        }
        Err(e) => return refuse(format!("cannot be read ({e})")),
    }
    if let Err(e) = staging_dir(out) {
        return refuse(format!("no file can be created in it ({e})"));
    }
    for name in names {
        let path = out.join(name);
        let Ok(m) = std::fs::symlink_metadata(&path) else {
            continue;
        };
        let t = m.file_type();
        let expected_dir = name == REPORT_SRC || name == REPORT_BRIDGES;
        let what = if t.is_symlink() {
            Some("is a symbolic link")
        } else if expected_dir && !t.is_dir() {
            Some("is not a directory")
        } else if !expected_dir && !t.is_file() {
            Some("is not a regular file")
        } else {
            None
        };
        if let Some(what) = what {
            return refuse(format!(
                "{} {what}: refusing to replace it (remove it, or choose another --out)",
                path.display()
            ));
        }
    }
    Ok(())
}

/// A fresh directory inside `out`, created exclusively under a random name (mode 0700 on
/// Unix), removed when dropped.
fn staging_dir(out: &Path) -> std::io::Result<tempfile::TempDir> {
    tempfile::Builder::new()
        .prefix(".spancheck-tmp-")
        .tempdir_in(out)
}

/// The files of one run, written into a staging directory inside `--out` and renamed into
/// place together by [`OutputSet::commit`] (see the module docs).
pub(crate) struct OutputSet {
    out: PathBuf,
    staging: tempfile::TempDir,
    /// Entries written, in order: (name, is a directory).
    entries: Vec<(String, bool)>,
}

impl OutputSet {
    /// Creates `out` if needed and a fresh staging directory in it.
    pub(crate) fn begin(out: &Path) -> anyhow::Result<Self> {
        std::fs::create_dir_all(out).map_err(|source| Error::Io {
            action: "create",
            path: out.to_path_buf(),
            source,
        })?;
        let staging = staging_dir(out).map_err(|source| Error::Io {
            action: "create a temporary directory in",
            path: out.to_path_buf(),
            source,
        })?;
        Ok(Self {
            out: out.to_path_buf(),
            staging,
            entries: Vec::new(),
        })
    }

    /// Writes file `name` of the set: created new in the staging directory, flushed to the
    /// disk.
    pub(crate) fn file(
        &mut self,
        name: &str,
        f: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
    ) -> anyhow::Result<()> {
        let path = self.reserve(name);
        let file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)
            .map_err(|source| Error::Io {
                action: "create",
                path: path.clone(),
                source,
            })?;
        let mut w = std::io::BufWriter::new(file);
        f(&mut w)
            .and_then(|()| w.flush())
            .and_then(|()| w.get_ref().sync_all())
            .map_err(|source| Error::Io {
                action: "write",
                path,
                source,
            })?;
        Ok(())
    }

    /// The staging path of file `name`, for a writer that creates it itself (typst).
    pub(crate) fn reserve(&mut self, name: &str) -> PathBuf {
        self.entries.push((name.to_string(), false));
        self.staging.path().join(name)
    }

    /// The staging path of directory `name` (its writer creates it and its contents).
    pub(crate) fn dir(&mut self, name: &str) -> PathBuf {
        self.entries.push((name.to_string(), true));
        self.staging.path().join(name)
    }

    /// Leaves `names` out of the set (their staging files go with the staging directory).
    pub(crate) fn forget(&mut self, names: &[&str]) {
        self.entries.retain(|(n, _)| !names.contains(&n.as_str()));
    }

    /// Renames the set into `out`: the old `marker` removed first, then the entries of
    /// `owned` that this set does not hold (an earlier run's reports), `marker` renamed in
    /// last (see the module docs). An old directory under a name of the set is moved into the
    /// staging directory and removed with it; nothing is followed through a symlink (a
    /// symlink entry is replaced or removed itself).
    pub(crate) fn commit(self, marker: &str, owned: &[&str]) -> anyhow::Result<()> {
        let io = |action: &'static str, path: &Path| {
            let path = path.to_path_buf();
            move |source| Error::Io {
                action,
                path,
                source,
            }
        };
        let target = |name: &str| self.out.join(name);
        match std::fs::remove_file(target(marker)) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(io("remove", &target(marker))(e).into())
            }
            _ => {}
        }
        let old = self.staging.path().join(".old");
        let move_aside = |name: &str| -> anyhow::Result<()> {
            match std::fs::symlink_metadata(target(name)) {
                Ok(m) if m.is_dir() => {
                    std::fs::create_dir_all(&old).map_err(io("create", &old))?;
                    std::fs::rename(target(name), old.join(name))
                        .map_err(io("move aside", &target(name)))?;
                }
                Ok(_) => std::fs::remove_file(target(name)).map_err(io("remove", &target(name)))?,
                Err(_) => {}
            }
            Ok(())
        };
        for name in owned {
            if *name != marker && !self.entries.iter().any(|(n, _)| n == name) {
                move_aside(name)?;
            }
        }
        for (name, is_dir) in self.entries.iter().filter(|(n, _)| n != marker) {
            let from = self.staging.path().join(name);
            if std::fs::symlink_metadata(&from).is_err() {
                continue;
            }
            if *is_dir {
                move_aside(name)?;
            }
            std::fs::rename(&from, target(name)).map_err(io("rename into", &target(name)))?;
        }
        std::fs::rename(self.staging.path().join(marker), target(marker))
            .map_err(io("rename into", &target(marker)))?;
        // The renames themselves to the disk (a directory's entries are its contents).
        if let Ok(d) = std::fs::File::open(&self.out) {
            let _ = d.sync_all();
        }
        Ok(())
    }
}

/// Writes one file through a randomly named temporary sibling, created exclusively, and a
/// rename, so that no truncated file is ever left under the final name: the data are flushed
/// to the disk (`fsync`) before the rename, so that after a crash or power loss the name holds
/// either the old file or the whole new one, and a failed write removes its temporary file.
/// An existing `path` that is a symlink or anything but a regular file is refused, never
/// replaced or written through.
///
/// # Errors
/// [`Error::Usage`] for a symlink or special file (naming `what`, e.g. `--history`),
/// [`Error::Io`] otherwise.
pub(crate) fn write_atomically(
    what: &str,
    path: &Path,
    f: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> anyhow::Result<()> {
    check_replaceable(what, path)?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let tmp = tempfile::Builder::new()
        .prefix(&format!(".{name}."))
        .suffix(".tmp")
        .tempfile_in(&dir)
        .map_err(|source| Error::Io {
            action: "create a temporary file in",
            path: dir.clone(),
            source,
        })?;
    let (file, tmp) = tmp.into_parts();
    let mut w = std::io::BufWriter::new(file);
    let written = f(&mut w)
        .and_then(|()| w.flush())
        .and_then(|()| w.get_ref().sync_all());
    drop(w);
    if let Err(source) = written {
        // Dropping the temporary path removes the file; the write error is the one to report.
        return Err(Error::Io {
            action: "write",
            path: path.to_path_buf(),
            source,
        }
        .into());
    }
    tmp.persist(path).map_err(|e| Error::Io {
        action: "rename into",
        path: path.to_path_buf(),
        source: e.error,
    })?;
    Ok(())
}

/// Refuses (exit status 2) an existing `path` that is a symlink or not a regular file.
///
/// # Errors
/// [`Error::Usage`] naming `what` and the path.
pub(crate) fn check_replaceable(what: &str, path: &Path) -> anyhow::Result<()> {
    if let Ok(m) = std::fs::symlink_metadata(path) {
        let t = m.file_type();
        let why = if t.is_symlink() {
            Some("is a symbolic link")
        } else if !t.is_file() {
            Some("is not a regular file")
        } else {
            None
        };
        if let Some(why) = why {
            return Err(Error::Usage(format!(
                "{what} {}: {why}: refusing to replace it or to write through it",
                path.display()
            ))
            .into());
        }
    }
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
    use super::{write_atomically, OutputSet};
    use std::io::Write;

    fn entries(dir: &std::path::Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    /// A write that fails part-way leaves neither the final file nor a temporary one, and an
    /// existing file under the name is kept; a write that succeeds replaces it whole.
    #[test]
    fn failed_write_leaves_no_file_and_keeps_the_old_one() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("results.json");
        let failing = |w: &mut std::io::BufWriter<std::fs::File>| {
            w.write_all(b"{\"partial\": ")?;
            Err(std::io::Error::other("disk full"))
        };
        let err = write_atomically("x", &path, failing).unwrap_err();
        assert!(format!("{err:#}").contains("disk full"), "{err:#}");
        assert!(entries(dir.path()).is_empty());

        write_atomically("x", &path, |w| w.write_all(b"old")).unwrap();
        assert!(write_atomically("x", &path, failing).is_err());
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        assert_eq!(entries(dir.path()), ["results.json"]);
        write_atomically("x", &path, |w| w.write_all(b"new")).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new");
        assert_eq!(entries(dir.path()), ["results.json"]);
    }

    /// A set that fails before its commit changes nothing in `out` and leaves no staging
    /// directory; a committed set replaces the old files, the marker with them.
    #[test]
    fn an_output_set_is_all_or_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path();
        std::fs::write(out.join("results.json"), "old").unwrap();
        std::fs::write(out.join("A.csv"), "old").unwrap();
        {
            let mut set = OutputSet::begin(out).unwrap();
            set.file("A.csv", |w| w.write_all(b"new")).unwrap();
            let e = set.file("B.csv", |_| Err(std::io::Error::other("disk full")));
            assert!(e.is_err());
            // Dropped without commit.
        }
        assert_eq!(entries(out), ["A.csv", "results.json"]);
        assert_eq!(std::fs::read(out.join("A.csv")).unwrap(), b"old");
        let mut set = OutputSet::begin(out).unwrap();
        set.file("A.csv", |w| w.write_all(b"new")).unwrap();
        set.file("results.json", |w| w.write_all(b"new")).unwrap();
        set.commit("results.json", &[]).unwrap();
        assert_eq!(entries(out), ["A.csv", "results.json"]);
        assert_eq!(std::fs::read(out.join("results.json")).unwrap(), b"new");
        assert_eq!(std::fs::read(out.join("A.csv")).unwrap(), b"new");
    }
}
