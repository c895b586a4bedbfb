//! `strata-with-exponential`: the `strata` command line (run, check, plugins, point) with the
//! `exponential` aging law compiled in.

use std::process::ExitCode;

fn main() -> ExitCode {
    strata_cli::main_with(exponential_aging::registry)
}
