//! `strata`: run, check and inspect PFEM scenes with the built-in plugins (and plugin libraries
//! named by scenes). See the `strata_cli` library for the commands.
//!
//! Exit status: 0 success, 1 a run that stopped (diverged, output failure), 2 invalid input.

use std::process::ExitCode;

fn main() -> ExitCode {
    strata_cli::main_with(strata_cli::default_registry)
}
