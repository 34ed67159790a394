//! The `spancheck` command: parses arguments, calls the library, maps the outcome to an exit
//! status. This is the only place that exits.
//!
//! Exit status: 0 all checks passed (or the job succeeded), 1 some check failed, 2 bad input or
//! usage, 3 internal error.

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    cli::main()
}
