//! SIGINT (Ctrl-C) and SIGTERM (e.g. a batch system's time limit) during `strata run`,
//! `strata study` and `strata study-job`: the first signal asks the time loop(s) to stop after
//! the step they are computing, so that each run writes `summary.json` (and, under `strata run`,
//! a checkpoint), a study its tables, and the process exits with [`crate::exit::INTERRUPTED`]; a
//! second one exits at once with the same status, writing nothing more.

use std::sync::atomic::{AtomicBool, Ordering};

/// Whether a stop was requested.
static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Installs the handler (once per process; later calls do nothing); `writes` says what the
/// first interrupt lets the command write, e.g. "a checkpoint and summary.json".
pub fn install(writes: &'static str) {
    let installed = ctrlc::set_handler(move || {
        if REQUESTED.swap(true, Ordering::SeqCst) {
            eprintln!("strata: second interrupt: exiting now");
            std::process::exit(i32::from(crate::exit::INTERRUPTED));
        }
        eprintln!(
            "strata: interrupt: stopping after the current step (writing {writes}); interrupt again to exit at once"
        );
    });
    if let Err(ctrlc::Error::System(e)) = installed {
        eprintln!("warning: cannot handle Ctrl-C ({e}): an interrupt ends the process without writing {writes}");
    }
}

/// Whether SIGINT or SIGTERM arrived since [`install`].
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}
