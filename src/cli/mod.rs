//! Command-line interface: clap definitions, turning arguments into library calls, and all
//! terminal output (results on stdout, diagnostics on stderr).

mod selftest;

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::{Args, Parser, Subcommand};

use spancheck::bounds::{self, Concurrency};
use spancheck::fe::modes;
use spancheck::model::inventory;
use spancheck::signal::irregularity::IrregularityConfig;
use spancheck::solver::vehicle::VehicleModel;
use spancheck::{simulate, Error};

mod impact;
mod output;
mod shard;

/// Exit status: every check passed / the job succeeded.
pub const EXIT_OK: u8 = 0;
/// Exit status: at least one check failed.
pub const EXIT_FAIL: u8 = 1;
/// Exit status: bad input or usage.
pub const EXIT_INPUT: u8 = 2;
/// Exit status: internal error.
pub const EXIT_INTERNAL: u8 = 3;

/// Can an existing railway bridge carry faster trains?
///
/// Exit status: 0 all checks passed, 1 some check failed, 2 bad input or usage,
/// 3 internal error.
#[derive(Debug, Parser)]
#[command(name = "spancheck", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Natural frequencies (and mode shapes) of the bare spans.
    Modes(ModesArgs),
    /// One time-domain run of a train over a bridge at one speed.
    Simulate(SimulateArgs),
    /// The main job: speed sweep of every bridge, verdicts per rule, maximum permissible speed.
    /// Exit 0 when every bridge passes at its proposed speed, 1 when any fails, 2 on bad
    /// input, 3 on internal error.
    Assess(AssessArgs),
    /// Merge the partial results of `assess --shard K/N` into the results.json and reports an
    /// unsharded run gives, after checking that all N shards are present once, agree on
    /// inputs and settings, and that the inputs are unchanged. Exit status as assess.
    Merge(shard::MergeArgs),
    /// Rule tables: validate them and run their golden examples, or list their rules.
    #[command(subcommand)]
    Codes(CodesCommand),
    /// Run the verification catalogue (docs/verification.md) and print its table.
    /// Exit 0 when every check passes, 1 when one fails, 3 on internal error.
    Selftest(selftest::SelftestArgs),
    /// Check that a results.json still follows from its inputs: re-hash the inventory and rule
    /// tables its manifest names and re-run a sample of its runs (all with --all). Exit 0 when
    /// everything matches bit for bit, 1 when anything differs, 2 on bad input.
    Verify(VerifyArgs),
}

#[derive(Debug, Args)]
struct VerifyArgs {
    /// The results file written by `spancheck assess`.
    results: PathBuf,
    /// Re-run the whole assessment instead of a sample.
    #[arg(long)]
    all: bool,
    /// Number of runs in the sample (at least the governing and proposed-speed run of every
    /// bridge).
    #[arg(long, default_value_t = 8)]
    sample: usize,
    /// Worker threads (default: all cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

#[derive(Debug, Args)]
struct AssessArgs {
    /// Inventory file (TOML).
    inventory: PathBuf,
    /// Output directory (results.json and one CSV per bridge).
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Directory of rule tables.
    #[arg(long, default_value = "codes")]
    codes: PathBuf,
    /// Directory of the train library (vehicles and trains referenced by id; default: trains/
    /// where it exists).
    #[arg(long, value_name = "DIR")]
    trains: Option<PathBuf>,
    /// Output formats (comma-separated): json, html, pdf, pdf-per-bridge. `results.json` and
    /// the per-bridge CSVs are always written (verify and merge read them); html adds
    /// `report.html` (the inventory summary) and one page per bridge in `bridges/`, pdf adds
    /// `report.pdf` (needs the `typst` CLI), pdf-per-bridge also one PDF per bridge in
    /// `bridges/`.
    #[arg(long, default_value = "json,html", value_delimiter = ',')]
    format: Vec<String>,
    /// Speed grid FROM:TO:STEP in m/s (default: the inventory's [sweep]).
    #[arg(long, value_name = "FROM:TO:STEP")]
    speeds: Option<String>,
    /// Track classes (comma-separated ids, or none).
    #[arg(long, value_delimiter = ',')]
    tracks: Option<Vec<String>>,
    /// Rule sets that govern every bridge (code ids or table file stems; default: the
    /// inventory's `[assessment] governing_rule_sets`, or a bridge's own).
    #[arg(long, value_delimiter = ',')]
    governing_rule_sets: Option<Vec<String>>,
    /// Rule sets shown for comparison on every bridge (default: the inventory's).
    #[arg(long, value_delimiter = ',')]
    informative_rule_sets: Option<Vec<String>>,
    /// Grid speeds only: no added speeds around the predicted resonances (overrides the
    /// inventory's `[sweep] resonance_refinement`). Peaks between grid points can be missed.
    #[arg(long)]
    no_refinement: bool,
    /// Worker threads (default: all cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    signoff: output::SignoffArgs,
    /// Set invalid [[bridge]] entries aside (listed on stderr and in results.json), assess the
    /// valid ones, and exit 2 at the end. Without it an invalid entry stops before any run.
    #[arg(long)]
    keep_going: bool,
    /// Assess only shard K of N (K from 1), or auto/N: K from SLURM_ARRAY_TASK_ID (submit
    /// with --array=1-N) or JOB_COMPLETION_INDEX + 1 (Kubernetes Indexed Job). Writes
    /// DIR/results.shard-K-of-N.json and the shard's CSVs, not results.json or reports:
    /// `spancheck merge` assembles those. Exit status by the shard's own bridges.
    #[arg(long, value_name = "K/N|auto/N")]
    shard: Option<String>,
}

#[derive(Debug, Subcommand)]
enum CodesCommand {
    /// Validate every table (schema, units, variables) and run every golden example.
    /// Exit 0 when all hold, 1 when an example fails, 2 when a table is malformed.
    Check {
        /// Directory of rule tables.
        #[arg(default_value = "codes")]
        dir: PathBuf,
    },
    /// List every rule with its document, edition, clause, quantity, unit and confidence.
    List {
        /// Directory of rule tables.
        #[arg(default_value = "codes")]
        dir: PathBuf,
    },
    /// Re-decide the stored runs of a results.json against another set of rule tables (no
    /// simulation) and list the bridges whose verdict, permissible speed or governing case
    /// changes, with the tables' hashes and the rules that changed. Exit 0 when no bridge gets
    /// worse, 1 when one does, 2 on bad input (including a metric a new rule needs that the
    /// stored runs lack: then `assess` must be re-run).
    Impact(impact::ImpactArgs),
}

#[derive(Debug, Args)]
struct ModesArgs {
    /// Inventory file (TOML).
    inventory: PathBuf,
    /// Only this bridge.
    #[arg(long)]
    bridge: Option<String>,
    /// Number of modes.
    #[arg(long, default_value_t = 3)]
    count: usize,
    /// Print JSON: {"bridges":[{"id":…,"frequencies_hz":[…]}]}.
    #[arg(long)]
    json: bool,
    /// Include mode shapes (node x in m, normalised w) in the JSON.
    #[arg(long, requires = "json")]
    shapes: bool,
    /// Directory of the train library (vehicles and trains referenced by id; default: trains/
    /// where it exists).
    #[arg(long, value_name = "DIR")]
    trains: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum ModelArg {
    /// Constant axle forces.
    MovingForce,
    /// One sprung mass per axle on the primary suspension.
    SprungMass,
    /// Vehicles with their bodies: the 10-DOF four-axle coach (seed Fig. 1), 12 DOFs with
    /// three-axle bogies.
    Coach,
}

impl From<ModelArg> for VehicleModel {
    fn from(m: ModelArg) -> Self {
        match m {
            ModelArg::MovingForce => VehicleModel::MovingForce,
            ModelArg::SprungMass => VehicleModel::SprungMass,
            ModelArg::Coach => VehicleModel::Coach,
        }
    }
}

#[derive(Debug, Args)]
struct SimulateArgs {
    /// Inventory file (TOML).
    inventory: PathBuf,
    /// Bridge id.
    #[arg(long)]
    bridge: String,
    /// Train id, of the inventory or the train library (default: the inventory's first train).
    #[arg(long)]
    train: Option<String>,
    /// Directory of the train library (vehicles and trains referenced by id; default: trains/
    /// where it exists).
    #[arg(long, value_name = "DIR")]
    trains: Option<PathBuf>,

    /// Speed in m/s.
    #[arg(
        long,
        conflicts_with = "speed_kmh",
        required_unless_present = "speed_kmh"
    )]
    speed: Option<f64>,
    /// Speed in km/h.
    #[arg(long)]
    speed_kmh: Option<f64>,
    /// Time step in s (default: the inventory's [analysis] dt_s, else 0.001).
    #[arg(long)]
    dt: Option<f64>,
    /// Vehicle model.
    #[arg(long, value_enum, default_value_t = ModelArg::Coach)]
    model: ModelArg,
    /// Track class id, or "none" to put the axles on the deck (default: the inventory's first
    /// track class, or none if it lists none).
    #[arg(long, value_name = "ID|none")]
    track: Option<String>,
    /// Random vertical irregularity of this FRA track class (1–6), synthesised from the FRA
    /// PSD over 1–80 m wavelengths (see docs/model.md).
    #[arg(long, value_name = "1-6", value_parser = clap::value_parser!(u8).range(1..=6))]
    irregularity_class: Option<u8>,
    /// Seed of the random irregularity (same seed, same profile on every machine).
    #[arg(long, default_value_t = 1, requires = "irregularity_class")]
    seed: u64,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
    /// Write the midspan time history to this CSV file.
    #[arg(long, value_name = "FILE.csv")]
    history: Option<PathBuf>,
}

/// Parses the command line, runs it, and returns the exit status.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { EXIT_INPUT } else { EXIT_OK };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match run(cli) {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            let code = match e.downcast_ref::<Error>() {
                Some(err) if err.is_input() => EXIT_INPUT,
                _ => EXIT_INTERNAL,
            };
            eprintln!("error: {}", cap(&format!("{e:#}")));
            ExitCode::from(code)
        }
    }
}

/// An error message as printed: at most 4,000 characters (the messages cut the values they
/// echo; this is the last guard, e.g. for a parser's message quoting a long line).
fn cap(message: &str) -> String {
    const KEEP: usize = 4000;
    let n = message.chars().count();
    if n <= KEEP {
        message.to_string()
    } else {
        let head: String = message.chars().take(KEEP).collect();
        format!("{head}… ({} more characters)", n - KEEP)
    }
}

/// `--jobs` checked against [`bounds::THREADS`]; `None` (all cores) as rayon counts them.
fn threads(jobs: Option<usize>) -> anyhow::Result<usize> {
    match jobs {
        Some(n) => Ok(bounds::THREADS
            .option_count("--jobs", n)
            .map_err(Error::from)?),
        None => Ok(rayon::current_num_threads()),
    }
}

fn run(cli: Cli) -> anyhow::Result<u8> {
    match cli.command {
        Command::Modes(a) => cmd_modes(&a),
        Command::Simulate(a) => cmd_simulate(&a),
        Command::Assess(a) => cmd_assess(&a),
        Command::Verify(a) => cmd_verify(&a),
        Command::Selftest(a) => selftest::run(&a),
        Command::Merge(a) => shard::cmd_merge(&a),
        Command::Codes(CodesCommand::Impact(a)) => impact::cmd_impact(&a),
        Command::Codes(c) => {
            let out = match &c {
                CodesCommand::Check { dir } => spancheck::codes::run_check(dir),
                CodesCommand::List { dir } => spancheck::codes::run_list(dir),
                CodesCommand::Impact(_) => unreachable!("matched above"),
            };
            emit(&out.stdout)?;
            eprint!("{}", out.stderr);
            Ok(u8::try_from(out.exit_code).unwrap_or(EXIT_INTERNAL))
        }
    }
}

/// Writes to stdout, treating a closed pipe as success.
fn emit(text: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.context("failed to write to stdout"),
    }
}

fn cmd_modes(a: &ModesArgs) -> anyhow::Result<u8> {
    bounds::MODES
        .option_count("--count", a.count)
        .map_err(Error::from)?;
    let inv = load_with_trains(&a.inventory, a.trains.as_deref())?;
    let bridges: Vec<_> = match &a.bridge {
        Some(id) => vec![simulate::pick_bridge(&inv, id)?],
        None => inv.bridges.iter().collect(),
    };
    let mut rows = Vec::new();
    for b in bridges {
        let m = modes::bridge_modes(b, a.count)?;
        rows.push((b, m));
    }
    if a.json {
        let list: Vec<serde_json::Value> = rows
            .iter()
            .map(|(b, m)| {
                let mut v = serde_json::json!({
                    "id": b.id,
                    "span_m": b.span_m,
                    "frequencies_hz": m.frequencies_hz,
                });
                if a.shapes {
                    v["shape_x_m"] = serde_json::json!(m.x_m);
                    v["shapes"] = serde_json::json!(m.shapes);
                }
                v
            })
            .collect();
        emit(&(serde_json::to_string_pretty(&serde_json::json!({ "bridges": list }))? + "\n"))?;
    } else {
        let mut s = format!("{:<16} {:>9}", "bridge", "span [m]");
        for j in 1..=a.count {
            s += &format!(" {:>10}", format!("f{j} [Hz]"));
        }
        s.push('\n');
        for (b, m) in &rows {
            s += &format!("{:<16} {:>9.3}", b.id, b.span_m);
            for f in &m.frequencies_hz {
                s += &format!(" {f:>10.3}");
            }
            s.push('\n');
        }
        emit(&s)?;
    }
    Ok(EXIT_OK)
}

fn cmd_simulate(a: &SimulateArgs) -> anyhow::Result<u8> {
    let speed = match (a.speed, a.speed_kmh) {
        (Some(v), _) => bounds::SPEED_M_PER_S.option("--speed", v),
        (None, Some(k)) => bounds::SPEED_KMH.option("--speed-kmh", k).map(|k| k / 3.6),
        (None, None) => unreachable!("clap requires one of --speed/--speed-kmh"),
    }
    .map_err(Error::from)?;
    if let Some(dt) = a.dt {
        bounds::DT_S.option("--dt", dt).map_err(Error::from)?;
    }
    if let Some(path) = &a.history {
        output::check_replaceable("--history", path)?;
        let dir = path.parent().filter(|p| !p.as_os_str().is_empty());
        if dir.is_some_and(|d| !d.is_dir()) {
            return Err(Error::Usage(format!(
                "--history {}: its directory does not exist",
                path.display()
            ))
            .into());
        }
    }
    let inv = load_with_trains(&a.inventory, a.trains.as_deref())?;
    let req = simulate::Request {
        inventory: &inv,
        bridge_id: &a.bridge,
        train_id: a.train.as_deref(),
        speed_m_per_s: speed,
        dt_s: a.dt,
        model: a.model.into(),
        track: a.track.as_deref(),
        irregularity: a.irregularity_class.map(|c| IrregularityConfig {
            fra_class: c,
            seed: a.seed,
            ..IrregularityConfig::default()
        }),
    };
    let (summary, response) = simulate::run(&req)?;
    if let Some(path) = &a.history {
        output::write_atomically("--history", path, |w| response.write_history_csv(w))?;
    }
    if a.json {
        emit(&(serde_json::to_string_pretty(&summary)? + "\n"))?;
    } else {
        emit(&format!(
            "bridge {} ({} model, track {}), train {} at {:.2} m/s ({:.1} km/h), dt {} s, {} steps\n\
             max midspan displacement   {:>10.4} mm (positive downward)\n\
             static midspan displacement{:>10.4} mm\n\
             impact factor              {:>10.4}\n\
             max midspan acceleration   {:>10.4} m/s²\n\
             max carbody acceleration   {:>10} m/s²\n\
             min contact force          {:>10.1} kN{}\n\
             wheel unloading ΔQ/Q0      {:>10.3} (bridge and transitions)\n\
             Sperling Wz (worst coach)  {:>10} (over its window on the bridge ± {} m)\n\
             ISO 2631 a_w (worst coach) {:>10} m/s²\n\
             deck acceleration EN 1990  {:>10.4} m/s² (filtered, largest over the deck at x = {:.2} m; midspan {:.4})\n\
             max deck displacement      {:>10.4} mm at x = {:.2} m\n\
             GB 10070 VLz (deck)        {:>10.1} dB (largest 1-s level)\n\
             FTA max level (deck)       {:>10.1} VdB re 1 µin/s\n",
            summary.bridge_id,
            summary.model,
            summary.track,
            summary.train_id,
            summary.speed_m_per_s,
            summary.speed_kmh,
            summary.dt_s,
            summary.steps,
            summary.max_midspan_displacement_m * 1e3,
            summary.static_midspan_displacement_m * 1e3,
            summary.impact_factor,
            summary.max_midspan_acceleration_m_per_s2,
            summary
                .max_carbody_acceleration_m_per_s2
                .map_or_else(|| "-".to_string(), |a| format!("{a:.4}")),
            summary.min_contact_force_n * 1e-3,
            match summary.contact_loss {
                Some(l) => format!(" (contact LOST: axle {} at t = {:.3} s)", l.axle + 1, l.time_s),
                None => String::new(),
            },
            summary.wheel_unloading_ratio,
            summary.sperling_wz.map_or_else(|| "-".to_string(), |w| format!("{w:.3}")),
            summary.comfort_window_extension_m,
            summary.iso2631_aw_m_per_s2.map_or_else(|| "-".to_string(), |a| format!("{a:.4}")),
            summary.deck_acceleration_filtered_m_per_s2,
            summary.deck_acceleration_filtered_x_m,
            summary.deck_acceleration_filtered_midspan_m_per_s2,
            summary.max_deck_displacement_m * 1e3,
            summary.max_deck_displacement_x_m,
            summary.gb10070_vlz_db,
            summary.fta_max_vdb,
        ))?;
    }
    Ok(EXIT_OK)
}

fn parse_speeds(s: &str) -> anyhow::Result<(f64, f64, f64)> {
    let parts: Vec<&str> = s.split(':').collect();
    let bad = || {
        Error::Usage(format!(
            "--speeds expects FROM:TO:STEP in m/s, e.g. 2:110:2, got {s:?}"
        ))
    };
    if parts.len() != 3 {
        return Err(bad().into());
    }
    let p = |x: &str| x.trim().parse::<f64>().map_err(|_| bad());
    let grid = (p(parts[0])?, p(parts[1])?, p(parts[2])?);
    bounds::check_grid("--speeds", grid).map_err(Error::from)?;
    Ok(grid)
}

/// Refuses `--tracks` ids the inventory does not hold (naming them cut to length), before
/// any work.
fn check_tracks(
    inv: &spancheck::model::Inventory,
    tracks: Option<&[String]>,
) -> anyhow::Result<()> {
    for t in tracks.unwrap_or_default() {
        if t != "none" && inv.track(t).is_none() {
            return Err(Error::Usage(format!(
                "--tracks: {}: no [[track]] with id {} (known: {}, or \"none\")",
                inv.path.display(),
                bounds::quote(t),
                bounds::quote_list(inv.tracks.iter().map(|t| t.id.as_str()))
            ))
            .into());
        }
    }
    Ok(())
}

fn cmd_assess(a: &AssessArgs) -> anyhow::Result<u8> {
    let formats = output::parse_formats(&a.format)?;
    output::check_formats(&formats)?;
    let threads = threads(a.jobs)?;
    let speeds = a.speeds.as_deref().map(parse_speeds).transpose()?;
    for (option, list) in [
        ("--governing-rule-sets", &a.governing_rule_sets),
        ("--informative-rule-sets", &a.informative_rule_sets),
    ] {
        if let Some(l) = list {
            bounds::rule_set_option(option, l).map_err(Error::from)?;
        }
    }
    let library = spancheck::model::library::load_for_command(a.trains.as_deref())?;
    let (mut inv, invalid) = if a.keep_going {
        inventory::load_keep_going_with_library(&a.inventory, library.as_ref())?
    } else {
        (
            inventory::load_with_library(&a.inventory, library.as_ref())?,
            Vec::new(),
        )
    };
    for e in &invalid {
        eprintln!("skipped invalid bridge: {e}");
    }
    let codes = spancheck::codes::load_dir(&a.codes).map_err(Error::from)?;
    let signoff = a.signoff.resolve(&inv)?;
    check_tracks(&inv, a.tracks.as_deref())?;
    let overrides = spancheck::assess::Overrides {
        speeds_m_per_s: speeds,
        tracks: a.tracks.clone(),
        governing_rule_sets: a.governing_rule_sets.clone(),
        informative_rule_sets: a.informative_rule_sets.clone(),
        no_refinement: a.no_refinement,
    };
    let sharded = a
        .shard
        .as_deref()
        .map(|s| shard::select(s, &mut inv, &codes, &overrides, a.quiet))
        .transpose()?;
    // Everything that can be refused is refused here, before the first run: the numbers
    // against their bounds, the crossing rule, the resource estimate, and --out.
    let outline = spancheck::assess::outline(&inv, &codes, &overrides)?;
    let origin = if a.speeds.is_some() {
        "--speeds TO"
    } else {
        "[sweep] speed_max_m_per_s"
    };
    bounds::check_sweep(
        &inv,
        &outline,
        &overrides,
        origin,
        Concurrency::Sweep { threads },
    )
    .map_err(Error::from)?;
    let marker = match &sharded {
        Some(run) => run.file_name(),
        None => output::RESULTS_JSON.to_string(),
    };
    output::check_out(
        &a.out,
        &output::output_names(
            &marker,
            inv.bridges.iter().map(|b| b.id.as_str()),
            sharded.is_none(),
        ),
    )?;
    let mut results = with_progress(a.quiet, "assess", a.jobs, |progress| {
        spancheck::assess::assess(&inv, &codes, &overrides, progress)
    })??;
    results.invalid_bridges = invalid.iter().map(ToString::to_string).collect();
    results.manifest = Some(output::manifest(
        &a.inventory,
        &inv,
        &a.codes,
        &codes,
        &overrides,
    )?);
    match &sharded {
        Some(run) => {
            results = shard::write_partial(run, &a.codes, &overrides, results, &a.out, threads)?;
        }
        None => output::write_outputs(
            &inv, &codes, &overrides, &signoff, &results, &a.out, &formats,
        )?,
    }
    emit(&summary_table(&results))?;
    Ok(assess_status(&results))
}

/// Exit status of an assessment (and of a merge): 2 when bridges were set aside as invalid,
/// else 0 when every bridge passes, 1 when any fails.
fn assess_status(results: &spancheck::assess::AssessResults) -> u8 {
    if !results.invalid_bridges.is_empty() {
        EXIT_INPUT
    } else if results.all_pass() {
        EXIT_OK
    } else {
        EXIT_FAIL
    }
}

/// Runs `f` on a pool of `jobs` threads (all cores by default) with a progress bar of runs on
/// stderr (hidden with `quiet`), cleared when `f` returns.
fn with_progress<T: Send>(
    quiet: bool,
    what: &str,
    jobs: Option<usize>,
    f: impl FnOnce(&(dyn Fn(usize, usize) + Sync)) -> T + Send,
) -> anyhow::Result<T> {
    let bar = progress_bar(quiet, what);
    let progress = |done: usize, total: usize| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    };
    if let Some(n) = jobs {
        if let Some(why) = threads_beyond_address_space(n) {
            return Err(Error::Usage(format!(
                "--jobs {n}: this machine could not start {n} worker threads ({why}); use fewer"
            ))
            .into());
        }
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .stack_size(WORKER_STACK_BYTES)
        .build();
    let pool = match (pool, jobs) {
        (Ok(p), _) => p,
        // A count the machine cannot start is the user's to change (exit status 2).
        (Err(e), Some(n)) => {
            return Err(Error::Usage(format!(
                "--jobs {n}: this machine could not start {n} worker threads ({e}); use fewer"
            ))
            .into())
        }
        (Err(e), None) => {
            return Err(anyhow::Error::from(e).context("failed to start worker threads"))
        }
    };
    let out = pool.install(|| f(&progress));
    bar.finish_and_clear();
    Ok(out)
}

/// Stack of each worker thread, bytes: the standard library's default (2 MiB), set here so
/// that [`threads_beyond_address_space`] counts what the pool maps.
const WORKER_STACK_BYTES: usize = 2 << 20;

/// Address space a worker takes beside its stack (guard page, thread-local storage, the
/// thread's bookkeeping), bytes: a generous 64 KiB.
const WORKER_OVERHEAD_BYTES: u64 = 64 << 10;

/// Address space kept free for the sweep's own allocations once the workers stand, bytes
/// (256 MiB; the resource estimate in [`bounds`] bounds the runs' memory separately).
const WORKING_RESERVE_BYTES: u64 = 256 << 20;

/// Why `n` worker threads cannot start within this process's address-space limit
/// (`ulimit -v`, RLIMIT_AS), or `None` when they fit or no limit is set.
///
/// Without this check the pool would map stacks until the limit is reached, and whichever
/// allocation meets the limit first decides the outcome: a thread that fails to start is an
/// error the pool reports, but a small allocation that fails aborts the process (exit by
/// signal, no message). Counting first makes the refusal the same on every machine. Linux
/// only (read from `/proc/self`); elsewhere the pool's own error is the refusal.
fn threads_beyond_address_space(n: usize) -> Option<String> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let limit = address_space_limit(&limits)?;
    let mapped = vm_size_bytes(&status)?;
    let need =
        n as u64 * (WORKER_STACK_BYTES as u64 + WORKER_OVERHEAD_BYTES) + WORKING_RESERVE_BYTES;
    let room = limit.saturating_sub(mapped);
    (need > room).then(|| {
        const MIB: f64 = (1u64 << 20) as f64;
        format!(
            "their stacks and a {:.0} MiB working reserve need {:.0} MiB of address space; the \
             limit of {:.0} MiB (ulimit -v) leaves {:.0} MiB",
            WORKING_RESERVE_BYTES as f64 / MIB,
            need as f64 / MIB,
            limit as f64 / MIB,
            room as f64 / MIB
        )
    })
}

/// The soft "Max address space" of `/proc/self/limits`, bytes (`None` when unlimited or absent).
fn address_space_limit(limits: &str) -> Option<u64> {
    let line = limits
        .lines()
        .find(|l| l.starts_with("Max address space"))?;
    let soft = line["Max address space".len()..]
        .split_whitespace()
        .next()?;
    soft.parse().ok()
}

/// `VmSize` of `/proc/self/status`, bytes.
fn vm_size_bytes(status: &str) -> Option<u64> {
    let line = status.lines().find(|l| l.starts_with("VmSize:"))?;
    let kib: u64 = line["VmSize:".len()..]
        .split_whitespace()
        .next()?
        .parse()
        .ok()?;
    Some(kib * 1024)
}

/// A progress bar on stderr (hidden with `--quiet`).
fn progress_bar(quiet: bool, what: &str) -> indicatif::ProgressBar {
    if quiet {
        return indicatif::ProgressBar::hidden();
    }
    let b =
        indicatif::ProgressBar::with_draw_target(Some(0), indicatif::ProgressDrawTarget::stderr());
    b.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{spinner}} {what} [{{bar:30}}] {{pos}}/{{len}} runs  {{per_sec}}  eta {{eta}}"
        ))
        .expect("valid template")
        .progress_chars("=> "),
    );
    b
}

fn cmd_verify(a: &VerifyArgs) -> anyhow::Result<u8> {
    threads(a.jobs)?;
    bounds::VERIFY_SAMPLE
        .option_count("--sample", a.sample)
        .map_err(Error::from)?;
    let text = std::fs::read_to_string(&a.results).map_err(|source| Error::Io {
        action: "read",
        path: a.results.clone(),
        source,
    })?;
    let results = spancheck::verify::parse_results(&a.results, &text)?;
    let report = with_progress(a.quiet, "verify", a.jobs, |progress| {
        spancheck::verify::verify(&results, a.all, a.sample, progress)
    })??;
    let mut out = String::new();
    if let Some(n) = &report.build_note {
        out += &format!("note: {n}\n");
    }
    for c in &report.changed_inputs {
        out += &format!("CHANGED input {c}\n");
    }
    if !report.changed_inputs.is_empty() {
        out += "runs not re-run: the inputs differ from those the results were computed from\n";
    }
    for d in &report.differences {
        out += &format!("DIFFERS {d}\n");
    }
    out += &format!(
        "{}: inputs {}, {} runs re-run, {} differ\n",
        if report.ok() {
            "verified"
        } else {
            "NOT verified"
        },
        if report.changed_inputs.is_empty() {
            "unchanged"
        } else {
            "changed"
        },
        report.rerun.len(),
        report.differences.len()
    );
    emit(&out)?;
    Ok(if report.ok() { EXIT_OK } else { EXIT_FAIL })
}

fn summary_table(r: &spancheck::assess::AssessResults) -> String {
    use spancheck::compliance::{LimitedBy, Verdict};
    let mut s = format!(
        "{:<14} {:>7} {:>8} {:<22} {:>8} {:>10} {:>8} {:>9} {:>10} {:>9} {:<12} {}\n",
        "bridge",
        "span m",
        "f1 Hz",
        "resonance v m/s (n)",
        "max I",
        "deck m/s²",
        "max Wz",
        "prop km/h",
        "check km/h",
        "perm km/h",
        "limited by",
        "verdict"
    );
    for b in &r.bridges {
        let res: Vec<String> = b
            .predicted_resonances
            .iter()
            .take(3)
            .map(|p| format!("{:.1}({})", p.speed_m_per_s, p.n))
            .collect();
        let m = |k: &str| {
            b.maxima
                .get(k)
                .map_or_else(|| "-".to_string(), |x| format!("{:.3}", x.value))
        };
        s += &format!(
            "{:<14} {:>7.2} {:>8.3} {:<22} {:>8} {:>10} {:>8} {:>9.1} {:>10.1} {:>9} {:<12} {}\n",
            b.id,
            b.span_m,
            b.frequencies_hz[0],
            res.join(" "),
            m("impact_factor"),
            m("deck_acceleration_filtered_m_per_s2"),
            m("sperling_wz"),
            b.proposed_speed_kmh,
            b.at_proposed_speed.checked_up_to_m_per_s * 3.6,
            b.permissible_speed_kmh
                .map_or_else(|| "none".to_string(), |v| format!("{v:.1}")),
            match b.permissible_speed_limited_by {
                LimitedBy::Failure => "failure",
                LimitedBy::Validity => "validity",
                LimitedBy::EndOfSweep => "sweep end",
            },
            match b.verdict {
                Verdict::Pass => "PASS",
                Verdict::Fail => "FAIL",
                Verdict::OutOfScope => "OUT OF SCOPE",
            },
        );
    }
    s += "governing cases:\n";
    for b in &r.bridges {
        s += &format!(
            "  {}: {}\n",
            b.id,
            b.governing
                .as_ref()
                .map_or_else(|| "-".to_string(), spancheck::report::governing_text)
        );
    }
    s += &format!(
        "{} bridges: {} pass, {} fail, {} out of scope at the proposed speed (speed margin {} \
         applied)\n",
        r.bridges.len(),
        r.bridges_passed,
        r.bridges_failed,
        r.bridges_out_of_scope,
        r.settings.speed_margin_factor
    );
    s += &impact::upgrade_table(r);
    s
}

/// Loads an inventory with the train library of `--trains DIR` (default: `trains/` where it
/// exists) merged in.
fn load_with_trains(
    path: &std::path::Path,
    trains: Option<&std::path::Path>,
) -> anyhow::Result<spancheck::model::Inventory> {
    let library = spancheck::model::library::load_for_command(trains)?;
    Ok(inventory::load_with_library(path, library.as_ref())?)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The two `/proc/self` fields the thread pre-flight reads, in the kernel's layout
    /// (proc(5)): an address-space limit in bytes or "unlimited", and VmSize in kB.
    #[test]
    fn proc_fields_are_read_in_the_kernels_layout() {
        let limited = "Limit                     Soft Limit           Hard Limit           Units     \n\
                       Max stack size            8388608              unlimited            bytes     \n\
                       Max address space         1024000000           unlimited            bytes     \n";
        assert_eq!(address_space_limit(limited), Some(1_024_000_000));
        let unlimited =
            "Max address space         unlimited            unlimited            bytes     \n";
        assert_eq!(address_space_limit(unlimited), None);
        assert_eq!(address_space_limit(""), None);
        let status = "Name:\tspancheck\nVmPeak:\t  123456 kB\nVmSize:\t   98765 kB\n";
        assert_eq!(vm_size_bytes(status), Some(98_765 * 1024));
        assert_eq!(vm_size_bytes("Name:\tx\n"), None);
    }
}
