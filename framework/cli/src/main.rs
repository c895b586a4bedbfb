//! `strata`: run, check and inspect PFEM scenes with the built-in plugins (and plugin libraries
//! named by scenes). See the `strata_cli` library for the commands.
//!
//! Exit status (docs/architecture.md, Failure handling):
//!
//! - 0: success, including a printed structure that failed physically (loss of stability,
//!   plastic collapse, or a limit point with its evidence): a result, recorded in `summary.json`
//!   (`structure_failure`) and printed;
//! - 1: a numerical failure or a run that stopped: a set-up error, a process (script) error, a
//!   linear-solver error, kinetic energy the loads did not supply (a blown-up state), no
//!   convergence without evidence of a limit point, or output that could not be written;
//!   `summary.json` records it (`status = "failed"`, `failure`);
//! - 2: invalid input (scene parse or validation, a missing checkpoint, an unknown plugin);
//! - 130: interrupted (Ctrl-C or SIGTERM): the run stopped after an accepted step and wrote a
//!   checkpoint and `summary.json` (`status = "interrupted"`); `--resume` continues it.

use std::process::ExitCode;

fn main() -> ExitCode {
    strata_cli::main_with(strata_cli::default_registry)
}
