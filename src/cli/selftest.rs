//! `spancheck selftest`: runs the verification catalogue, prints its table, optionally writes
//! the Markdown manual.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;

use spancheck::model::inventory;
use spancheck::verification::{self, sensitivity, Inputs};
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
}

pub(super) fn run(a: &SelftestArgs) -> anyhow::Result<u8> {
    if a.sensitivity {
        return run_sensitivity(a);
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
        write_atomically(path, |w| std::io::Write::write_all(w, md.as_bytes()))?;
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
            write_atomically(path, |w| std::io::Write::write_all(w, md.as_bytes()))?;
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
