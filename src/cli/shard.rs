//! `assess --shard K/N` and `merge`: the command-line side of [`spancheck::shard`].

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;

use spancheck::assess::{AssessResults, Overrides};
use spancheck::codes::Codes;
use spancheck::model::{inventory, Inventory};
use spancheck::shard::{self, CostModel, Partial, ShardError, ShardInfo, ShardSpec};
use spancheck::Error;

use super::output;

#[derive(Debug, Args)]
pub(crate) struct MergeArgs {
    /// Directories holding the partial files (results.shard-K-of-N.json) of all N shards;
    /// other files in them are ignored.
    #[arg(required = true, value_name = "DIR")]
    dirs: Vec<PathBuf>,
    /// Output directory (results.json, one CSV per bridge, the reports).
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Output formats (comma-separated): json, html, pdf, pdf-per-bridge, as for assess.
    #[arg(long, default_value = "json,html", value_delimiter = ',')]
    format: Vec<String>,
    /// The inventory, when it is not at the path the shards were given (relative to the
    /// directory they ran in). It must still have the SHA-256 they recorded.
    #[arg(long)]
    inventory: Option<PathBuf>,
    /// The rule-table directory, when it is not where the shards found it. Its tables must
    /// still have the SHA-256 the shards recorded.
    #[arg(long)]
    codes: Option<PathBuf>,
    #[command(flatten)]
    signoff: output::SignoffArgs,
}

/// The shard an `assess --shard` runs.
pub(crate) struct ShardRun {
    spec: ShardSpec,
    estimated_cost_s: f64,
    started: Instant,
}

impl ShardRun {
    /// The name of its partial file, `results.shard-K-of-N.json`.
    pub(crate) fn file_name(&self) -> String {
        Partial::file_name(self.spec.index, self.spec.count)
    }
}

/// Resolves `--shard` (K/N or auto/N) and keeps only that shard's bridges in `inv`.
pub(crate) fn select(
    text: &str,
    inv: &mut Inventory,
    codes: &Codes,
    overrides: &Overrides,
    quiet: bool,
) -> anyhow::Result<ShardRun> {
    let started = Instant::now();
    let spec = ShardSpec::parse(text, &|k| std::env::var(k).ok()).map_err(Error::from)?;
    let outline = spancheck::assess::outline(inv, codes, overrides)?;
    let total = outline.bridges.len();
    let mine = shard::plan(&outline, spec.count, &CostModel::MEASURED).swap_remove(spec.index - 1);
    inv.bridges.retain(|b| mine.bridges.contains(&b.id));
    if !quiet {
        eprintln!(
            "shard {}/{}: {} of {total} bridges, estimated {:.0} s on one thread",
            spec.index,
            spec.count,
            mine.bridges.len(),
            mine.estimated_cost_s
        );
    }
    Ok(ShardRun {
        spec,
        estimated_cost_s: mine.estimated_cost_s,
        started,
    })
}

/// Writes a shard's outputs into `out` as one set (`output::OutputSet`, the partial file
/// renamed in last): its bridges' CSVs and its partial file, and nothing else (`merge` writes
/// `results.json` and the reports). Returns the results back.
pub(crate) fn write_partial(
    run: &ShardRun,
    codes_dir: &Path,
    overrides: &Overrides,
    results: AssessResults,
    out: &Path,
    threads: usize,
) -> anyhow::Result<AssessResults> {
    let mut set = output::OutputSet::begin(out)?;
    output::write_csvs(&mut set, &results)?;
    let partial = Partial {
        partial_schema_version: shard::PARTIAL_SCHEMA_VERSION,
        shard: ShardInfo {
            index: run.spec.index,
            count: run.spec.count,
            assignment: shard::ASSIGNMENT_RULE.to_string(),
            bridges: results.bridges.iter().map(|b| b.id.clone()).collect(),
            estimated_cost_s: run.estimated_cost_s,
            elapsed_s: run.started.elapsed().as_secs_f64(),
            threads,
        },
        codes_dir: codes_dir.display().to_string(),
        overrides: overrides.clone(),
        results,
    };
    let json = serde_json::to_string_pretty(&partial)? + "\n";
    let name = run.file_name();
    set.file(&name, |w| std::io::Write::write_all(w, json.as_bytes()))?;
    set.commit(&name, &[])?;
    Ok(partial.results)
}

/// `spancheck merge`.
pub(crate) fn cmd_merge(a: &MergeArgs) -> anyhow::Result<u8> {
    let formats = output::parse_formats(&a.format)?;
    output::check_formats(&formats)?;
    let parts = shard::read_partials(&a.dirs).map_err(Error::from)?;
    shard::check_set(&parts).map_err(Error::from)?;
    let first = &parts[0].1;
    let inputs = match shard::locate_inputs(first, a.inventory.as_deref(), a.codes.as_deref()) {
        Ok(i) => i,
        Err(e @ ShardError::Io { .. }) => {
            return Err(anyhow::Error::from(Error::from(e)).context(
                "failed to find an input of the shards (their paths are relative to the \
                 directory they ran in: run merge there, or pass --inventory / --codes)",
            ))
        }
        Err(e) => return Err(Error::from(e).into()),
    };
    // The shards set invalid bridges aside only under --keep-going; load the same way.
    // The train library the shards read (its files' hashes were checked above).
    let library = inputs
        .trains_dir
        .as_deref()
        .map(spancheck::model::library::TrainLibrary::load_dir)
        .transpose()?;
    let inv = if first.results.invalid_bridges.is_empty() {
        inventory::load_with_library(&inputs.inventory, library.as_ref())?
    } else {
        inventory::load_keep_going_with_library(&inputs.inventory, library.as_ref())?.0
    };
    let codes = spancheck::codes::load_dir(&inputs.codes_dir).map_err(Error::from)?;
    let overrides = first.overrides.clone();
    let results = shard::merge(parts, &inv).map_err(Error::from)?;
    let signoff = a.signoff.resolve(&inv)?;
    let reports = formats.iter().any(|f| *f != output::Format::Json);
    output::check_out(
        &a.out,
        &output::output_names(
            output::RESULTS_JSON,
            inv.bridges.iter().map(|b| b.id.as_str()),
            true,
        ),
    )?;
    if reports {
        // The reports re-run each bridge's governing run, one at a time.
        let outline = spancheck::assess::outline(&inv, &codes, &overrides)?;
        spancheck::bounds::check_sweep(
            &inv,
            &outline,
            &overrides,
            "the shards' speed grid",
            spancheck::bounds::Concurrency::OneAtATime,
        )
        .map_err(Error::from)?;
    }
    output::write_outputs(
        &inv, &codes, &overrides, &signoff, &results, &a.out, &formats,
    )?;
    super::emit(&super::summary_table(&results))?;
    Ok(super::assess_status(&results))
}
