//! `spancheck selftest`: runs the verification catalogue, prints its table, optionally writes
//! the Markdown manual.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;

use spancheck::model::inventory;
use spancheck::verification::{self, seed_study, sensitivity, Inputs};
use spancheck::Error;

use super::output::write_atomically;
use super::{emit, EXIT_FAIL, EXIT_OK};

#[derive(Debug, Args)]
pub(super) struct SelftestArgs {
    /// Also write the catalogue as Markdown to this file (docs/verification.md is this output;
    /// no timings or dates, so it is reproducible).
    #[arg(long, value_name = "FILE.md")]
    report: Option<PathBuf>,
    /// The seed inventory the catalogue runs on (seed spans, track R2, the LHB train).
    #[arg(long, default_value = "bridges/indian-railways.toml")]
    inventory: PathBuf,
    /// Directory of rule tables whose golden examples are run.
    #[arg(long, default_value = "codes")]
    codes: PathBuf,
    /// Instead of the catalogue, run the sensitivity study of docs/sensitivity.md (about 130
    /// coupled runs, 2 minutes): how much the inputs the seed paper leaves open move the
    /// headline results. Prints the Markdown, or writes it to --report.
    #[arg(long)]
    sensitivity: bool,
    /// Instead of the catalogue, write docs/seed-study.md from the results.json of `assess`
    /// on the seed inventory (runs nothing): the seed study compared point by point with the
    /// paper. Needs --report; the figures go to the directory named like the report without
    /// its extension (docs/seed-study/).
    #[arg(long, value_name = "RESULTS.json", conflicts_with = "sensitivity")]
    seed_study: Option<PathBuf>,
}

pub(super) fn run(a: &SelftestArgs) -> anyhow::Result<u8> {
    if a.sensitivity {
        return run_sensitivity(a);
    }
    if let Some(results) = &a.seed_study {
        return run_seed_study(a, results);
    }
    let start = Instant::now();
    let inv = inventory::load(&a.inventory)?;
    let codes = spancheck::codes::load_dir(&a.codes).map_err(Error::from)?;
    let report = match verification::run(&Inputs {
        inventory: &inv,
        codes: &codes,
    }) {
        Ok(r) => r,
        Err(e) if e.source.is_input() => {
            return Err(Error::Usage(format!("{}: {e}", a.inventory.display())).into())
        }
        Err(e) => return Err(e.into()),
    };
    emit(&report.to_text())?;
    if let Some(path) = &a.report {
        let md = report.to_markdown();
        write_atomically("--report", path, |w| {
            std::io::Write::write_all(w, md.as_bytes())
        })?;
    }
    eprintln!("selftest: {:.1} s", start.elapsed().as_secs_f64());
    Ok(if report.all_passed() {
        EXIT_OK
    } else {
        EXIT_FAIL
    })
}

fn run_sensitivity(a: &SelftestArgs) -> anyhow::Result<u8> {
    let start = Instant::now();
    let inv = inventory::load(&a.inventory)?;
    let progress = |done: usize, total: usize| {
        eprint!("\rsensitivity: {done}/{total} runs");
    };
    let study = sensitivity::run(&inv, &sensitivity::StudyConfig::default(), &progress)?;
    eprintln!();
    let md = study.to_markdown(Some(start.elapsed()));
    match &a.report {
        Some(path) => {
            write_atomically("--report", path, |w| {
                std::io::Write::write_all(w, md.as_bytes())
            })?;
            emit(&format!(
                "sensitivity: {} runs, written to {}\n",
                study.runs,
                path.display()
            ))?;
        }
        None => emit(&md)?,
    }
    eprintln!(
        "sensitivity: {:.1} min",
        start.elapsed().as_secs_f64() / 60.0
    );
    Ok(EXIT_OK)
}

fn run_seed_study(a: &SelftestArgs, results_path: &Path) -> anyhow::Result<u8> {
    let Some(report) = &a.report else {
        return Err(Error::Usage(
            "--seed-study needs --report FILE.md (the figures go beside it)".into(),
        )
        .into());
    };
    let text = std::fs::read_to_string(results_path).map_err(|source| Error::Io {
        action: "read",
        path: results_path.to_path_buf(),
        source,
    })?;
    let results = spancheck::verify::parse_results(results_path, &text)?;
    // The section properties and coach geometry come from the inventory: it must be the one
    // the results were computed from.
    if let Some(m) = &results.manifest {
        let sha = spancheck::manifest::sha256_file(&a.inventory)?;
        if sha != m.inventory.sha256 {
            return Err(Error::Usage(format!(
                "{}: the results were computed from an inventory with SHA-256 {} ({}), not \
                 from {} (SHA-256 {sha})",
                results_path.display(),
                m.inventory.sha256,
                m.inventory.path,
                a.inventory.display()
            ))
            .into());
        }
    }
    let inv = inventory::load(&a.inventory)?;
    let codes = spancheck::codes::load_dir(&a.codes).map_err(Error::from)?;
    let fig_dir = report.with_extension("");
    let fig_name = fig_dir
        .file_name()
        .map_or_else(|| "figures".into(), |n| n.to_string_lossy().into_owned());
    let study = seed_study::generate(&results, &inv, &codes, &fig_name)?;
    std::fs::create_dir_all(&fig_dir).map_err(|source| Error::Io {
        action: "create",
        path: fig_dir.clone(),
        source,
    })?;
    for (name, svg) in &study.figures {
        write_atomically("--report (figure)", &fig_dir.join(name), |w| {
            std::io::Write::write_all(w, svg.as_bytes())
        })?;
    }
    write_atomically("--report", report, |w| {
        std::io::Write::write_all(w, study.markdown.as_bytes())
    })?;
    emit(&format!(
        "seed study: {} and {} figures in {}\n",
        report.display(),
        study.figures.len(),
        fig_dir.display()
    ))?;
    Ok(EXIT_OK)
}
