//! How much a run would write and step: `N = ⌈time.end / time.dt⌉` nominal steps, and
//! `N / output.every + 1` VTU files (2 with `every = 0`: the initial and final states).
//!
//! - more than [`MAX_VTU_FILES`] VTU files: each holds the whole mesh, so the output alone fills
//!   disks and takes longer than the solve; a larger `output.every` is probably meant;
//! - more than [`MAX_STEPS`] steps: a `time.end` or `time.dt` off by orders of magnitude.

use super::Warning;
use crate::scene::BuiltScene;

/// Most VTU files a run may plan without a warning.
pub const MAX_VTU_FILES: f64 = 1e4;

/// Most nominal steps a run may plan without a warning.
pub const MAX_STEPS: f64 = 1e7;

/// The output-count and step-count warnings of `built`.
pub fn check(built: &BuiltScene) -> Vec<Warning> {
    let control = built.control;
    let steps = (control.end_time / control.dt).ceil();
    let mut warnings = Vec::new();
    let files = if built.output_every == 0 { 2.0 } else { (steps / built.output_every as f64).floor() + 1.0 };
    if files > MAX_VTU_FILES {
        let every = (steps / 1e3).ceil().min(u64::MAX as f64) as u64;
        warnings.push(Warning {
            key: "output.every".into(),
            message: format!(
                "time.end / time.dt = {:e} s / {:e} s = {steps:.3e} steps write {files:.3e} VTU files (> \
                 {MAX_VTU_FILES:e}); output.every = {every} writes about 1000",
                control.end_time, control.dt
            ),
        });
    }
    if steps > MAX_STEPS {
        warnings.push(Warning {
            key: "time.end".into(),
            message: format!(
                "time.end / time.dt = {:e} s / {:e} s = {steps:.3e} steps (> {MAX_STEPS:e}): times are in seconds",
                control.end_time, control.dt
            ),
        });
    }
    warnings
}
