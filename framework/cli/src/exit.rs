//! Exit statuses of the `strata` binary (docs/architecture.md, Failure handling).
//!
//! A printed structure that fails physically (loss of stability, plastic collapse, a limit point
//! with its evidence) is a result, not an error: status 0, recorded in `summary.json`
//! (`structure_failure`).

/// A numerical failure or a run that stopped: a set-up error, a process (script) error, a
/// linear-solver error, kinetic energy the loads did not supply (a blown-up state,
/// framework/core/src/engine/energy.rs), no convergence without evidence of a limit point, output
/// that could not be written (`summary.json`: `status = "failed"`).
pub const RUN_STOPPED: u8 = 1;

/// Invalid input: a scene, script, mesh, table or material file that does not parse or
/// validate, a missing or mismatched checkpoint, an unknown plugin. Nothing is run.
pub const INVALID_INPUT: u8 = 2;

/// The run was interrupted (SIGINT, e.g. Ctrl-C, or SIGTERM) and stopped after an accepted step,
/// with a checkpoint and `summary.json` (`status = "interrupted"`) written: 128 + 2 (SIGINT), the
/// shell's convention for a program ended by Ctrl-C.
pub const INTERRUPTED: u8 = 130;
