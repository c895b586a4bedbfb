//! The nozzle against the print bed (a nozzle with an inlet, effects `inlet` and `contact`; up is
//! y in 2D, z in 3D). A fixed box obstacle is a *bed* of the nozzle when the outlet centre `x(0)`
//! lies above it (within its horizontal extent, at or above its top). At [`SAMPLES`] equally spaced
//! times of the run, while the inlet extrudes (`Q(t) > 0`):
//!
//! - the outlet **runs into** the bed when `x(t)` is below the bed's top: material cannot leave
//!   the nozzle, and the run fails late with cut steps;
//! - the outlet **leaves** the bed when `x(t)` is beyond its horizontal extent: the material
//!   falls off its edge.
//!
//! Only the first time of each is reported, with the nozzle position.

use super::Warning;
use crate::scene::BuiltScene;

/// Times of the run at which the nozzle position is compared with the bed.
pub const SAMPLES: usize = 1000;

/// The bed warnings of `built`.
pub fn check(built: &BuiltScene) -> Vec<Warning> {
    let process = &built.model.process;
    let Some(inlet) = &process.inlet else { return Vec::new() };
    let Ok(start) = inlet.motion.position(0.0) else { return Vec::new() };
    let up = built.model.mesh.dim - 1;
    let over = |x: &nalgebra::Vector3<f64>, lower: &nalgebra::Vector3<f64>, upper: &nalgebra::Vector3<f64>| {
        (0..up).all(|k| (lower[k]..=upper[k]).contains(&x[k]))
    };
    let axis = ["x", "y", "z"][up];
    // The outlet's horizontal position: `x = …` in 2D, `[x, y] = […]` in 3D.
    let horizontal = |x: &nalgebra::Vector3<f64>| {
        if up == 1 { format!("x = {:.4e}", x.x) } else { format!("[x, y] = [{:.4e}, {:.4e}]", x.x, x.y) }
    };
    let beds: Vec<_> = process
        .obstacles
        .iter()
        .enumerate()
        .filter(|(_, o)| o.motion.is_none())
        .filter_map(|(i, o)| o.as_box().map(|(lower, upper)| (i, &o.name, lower, upper)))
        .filter(|(_, _, lower, upper)| over(&start, lower, upper) && start[up] >= upper[up])
        .collect();
    let mut warnings = Vec::new();
    for (i, name, lower, upper) in beds {
        let mut into = None;
        let mut off = None;
        for k in 0..=SAMPLES {
            let t = built.control.end_time * k as f64 / SAMPLES as f64;
            let (Ok(x), Ok(q)) = (inlet.motion.position(t), inlet.rate.rate(t)) else { break };
            if q <= 0.0 {
                continue;
            }
            if into.is_none() && x[up] < upper[up] {
                into = Some((t, x));
            }
            if off.is_none() && !over(&x, &lower, &upper) {
                off = Some((t, x));
            }
        }
        let key = format!("obstacles[{i}]");
        if let Some((t, x)) = into {
            warnings.push(Warning {
                key: key.clone(),
                message: format!(
                    "the nozzle's outlet runs into `{}` at t = {t:.4e} s: it is at {axis} = {:.4e} m, below the top of \
                     the bed at {axis} = {:.4e} m, while the inlet extrudes (check `[nozzle]` origin/standoff and its path)",
                    name, x[up], upper[up]
                ),
            });
        }
        if let Some((t, x)) = off {
            warnings.push(Warning {
                key,
                message: format!(
                    "the nozzle leaves `{}` at t = {t:.4e} s: its outlet is at {} m, outside the bed's {} m, while \
                     the inlet extrudes (the material falls off the edge)",
                    name,
                    horizontal(&x),
                    (0..up).map(|k| format!("[{:.4e}, {:.4e}]", lower[k], upper[k])).collect::<Vec<_>>().join(" × ")
                ),
            });
        }
    }
    warnings
}
