//! Command-line interface: clap definitions, turning arguments into library calls, and all
//! terminal output (results on stdout, diagnostics on stderr).

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::{Args, Parser, Subcommand};

use spancheck::fe::modes;
use spancheck::model::inventory;
use spancheck::signal::irregularity::IrregularityConfig;
use spancheck::solver::vehicle::VehicleModel;
use spancheck::{simulate, Error};

/// Exit status: every check passed / the job succeeded.
pub const EXIT_OK: u8 = 0;
/// Exit status: at least one check failed.
#[allow(dead_code)] // returned by `assess`; `codes check` reports it through the library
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
    /// Rule tables: validate them and run their golden examples, or list their rules.
    #[command(subcommand)]
    Codes(CodesCommand),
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
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum ModelArg {
    /// Constant axle forces.
    MovingForce,
    /// One sprung mass per axle on the primary suspension.
    SprungMass,
    /// The 10-DOF four-axle coach (seed Fig. 1).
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
    /// Train id (default: the inventory's first train).
    #[arg(long)]
    train: Option<String>,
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
            eprintln!("error: {e:#}");
            ExitCode::from(code)
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<u8> {
    match cli.command {
        Command::Modes(a) => cmd_modes(&a),
        Command::Simulate(a) => cmd_simulate(&a),
        Command::Codes(c) => {
            let out = match &c {
                CodesCommand::Check { dir } => spancheck::codes::run_check(dir),
                CodesCommand::List { dir } => spancheck::codes::run_list(dir),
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
    let inv = inventory::load(&a.inventory)?;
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
    let inv = inventory::load(&a.inventory)?;
    let speed = match (a.speed, a.speed_kmh) {
        (Some(v), _) => v,
        (None, Some(k)) => k / 3.6,
        (None, None) => unreachable!("clap requires one of --speed/--speed-kmh"),
    };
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
        write_atomically(path, |w| response.write_history_csv(w))?;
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
             Sperling Wz (worst coach)  {:>10}\n\
             deck acceleration EN 1990  {:>10.4} m/s² (filtered)\n\
             ISO 2631 Wk level (deck)   {:>10.1} dB re 1e-6 m/s²\n\
             GB 10070 VLz (deck)        {:>10.1} dB\n\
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
            summary.sperling_wz.map_or_else(|| "-".to_string(), |w| format!("{w:.3}")),
            summary.deck_acceleration_filtered_m_per_s2,
            summary.iso2631_wk_level_db,
            summary.gb10070_vlz_db,
            summary.fta_max_vdb,
        ))?;
    }
    Ok(EXIT_OK)
}

/// Writes a file through a temporary sibling and a rename, so that no truncated file is ever
/// left under the final name.
fn write_atomically(
    path: &std::path::Path,
    f: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> anyhow::Result<()> {
    let tmp = path.with_extension("tmp");
    let file = std::fs::File::create(&tmp).map_err(|source| Error::Io {
        action: "create",
        path: tmp.clone(),
        source,
    })?;
    let mut w = std::io::BufWriter::new(file);
    f(&mut w)
        .and_then(|()| w.flush())
        .map_err(|source| Error::Io {
            action: "write",
            path: tmp.clone(),
            source,
        })?;
    std::fs::rename(&tmp, path).map_err(|source| Error::Io {
        action: "rename into",
        path: path.to_path_buf(),
        source,
    })?;
    Ok(())
}
