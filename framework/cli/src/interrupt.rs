//! SIGINT (Ctrl-C) and SIGTERM (e.g. a batch system's time limit) during `strata run`: the first
//! signal asks the time loop to stop after the step it is computing, so that the run writes a
//! checkpoint and `summary.json` and exits with [`crate::exit::INTERRUPTED`]; a second one exits
//! at once with the same status, writing nothing more.

use std::sync::atomic::{AtomicBool, Ordering};

/// Whether a stop was requested.
static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Installs the handler (once per process; later calls do nothing).
pub fn install() {
    let installed = ctrlc::set_handler(|| {
        if REQUESTED.swap(true, Ordering::SeqCst) {
            eprintln!("strata: second interrupt: exiting now");
            std::process::exit(i32::from(crate::exit::INTERRUPTED));
        }
        eprintln!(
            "strata: interrupt: stopping after the current step (writing a checkpoint and summary.json); \
             interrupt again to exit at once"
        );
    });
    if let Err(ctrlc::Error::System(e)) = installed {
        eprintln!("warning: cannot handle Ctrl-C ({e}): an interrupted run writes no checkpoint");
    }
}

/// Whether SIGINT or SIGTERM arrived since [`install`].
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}
