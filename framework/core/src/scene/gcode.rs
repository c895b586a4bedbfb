//! G-code toolpaths in scenes: `[nozzle]` with `nozzle.path = "print.gcode"` (the nozzle follows
//! the file's moves, read as a longitudinal section: x = X, y = Z), and `nozzle.rate` = the same
//! file for the rate from its E axis, `Q = nozzle.volume_per_e · ΔE / duration` (m²/s per unit
//! depth); and `mesh.sweep.path = "print.gcode"` (3D: the extruding moves are the layers, the
//! travel between them the pauses).

use super::schema::NozzleSpec;
use crate::process::{GcodeOptions, GcodeToolpath, InletRate, NozzlePath, Plane, Travel, read_gcode};
use std::path::Path;
use std::sync::Arc;

/// File endings read as G-code (compared without case).
pub(crate) const GCODE_ENDINGS: [&str; 3] = [".gcode", ".gco", ".nc"];

/// Whether `file` names a G-code file.
pub(crate) fn is_gcode(file: &str) -> bool {
    let lower = file.to_ascii_lowercase();
    GCODE_ENDINGS.iter().any(|e| lower.ends_with(e))
}

/// The toolpath of `nozzle.path` when it is G-code (`None` otherwise), in the units of
/// `nozzle.gcode_units` (default mm); the keys that only a G-code path uses are errors without one.
pub(crate) fn nozzle_toolpath(spec: &NozzleSpec, dir: &Path) -> Result<Option<GcodeToolpath>, String> {
    if !is_gcode(&spec.path) {
        for (key, given) in [("gcode_units", spec.gcode_units.is_some()), ("volume_per_e", spec.volume_per_e.is_some())]
        {
            if given {
                return Err(format!(
                    "`nozzle.{key}` is for a G-code toolpath (`nozzle.path` ending in {}), but `nozzle.path` = \"{}\"",
                    GCODE_ENDINGS.join(", "),
                    spec.path
                ));
            }
        }
        return Ok(None);
    }
    if let Some(v) = spec.speed {
        return Err(format!(
            "`nozzle.speed` = {v} with `nozzle.path` = \"{}\": a G-code toolpath has its own feed rates (F); \
             leave out `nozzle.speed` (it is for a straight path)",
            spec.path
        ));
    }
    let mut options = GcodeOptions::new(Plane::Section);
    options.unit = unit(spec.gcode_units.as_deref(), "nozzle.gcode_units")?;
    read_gcode(&dir.join(&spec.path), options).map(Some)
}

/// Metres per length unit of the key `key` = `word` (default mm).
fn unit(word: Option<&str>, key: &str) -> Result<f64, String> {
    let Some(word) = word else { return Ok(GcodeOptions::new(Plane::Space).unit) };
    GcodeOptions::unit_from_word(word)
        .ok_or_else(|| format!("`{key}` = \"{word}\": allowed are {}", GcodeOptions::UNIT_WORDS.join(", ")))
}

/// The path of `mesh.sweep.path` = the G-code `file` (relative to `dir`): 3D, travel between
/// layers as pauses ([`Travel::Pause`]).
pub(crate) fn sweep_path(file: &str, units: Option<&str>, dir: &Path) -> Result<NozzlePath, String> {
    let options =
        GcodeOptions { unit: unit(units, "mesh.sweep.gcode_units")?, plane: Plane::Space, travel: Travel::Pause };
    Ok(read_gcode(&dir.join(file), options)?.path().clone())
}

/// The rate from the E axis of `toolpath` (`nozzle.rate` names the path's G-code file).
pub(crate) fn nozzle_rate(
    spec: &NozzleSpec,
    file: &str,
    toolpath: Option<&GcodeToolpath>,
) -> Result<Arc<dyn InletRate>, String> {
    let Some(toolpath) = toolpath.filter(|_| file == spec.path) else {
        return Err(format!(
            "`nozzle.rate` = \"{file}\": a G-code file gives the rate only together with its path: set \
             `nozzle.path` = \"{file}\" too (now \"{}\")",
            spec.path
        ));
    };
    let volume = spec.volume_per_e.ok_or_else(|| {
        format!(
            "`nozzle.rate` = \"{file}\" takes the rate from E: `nozzle.volume_per_e` (m² per unit of E per unit \
             depth, the area a unit of E deposits in the section) is required"
        )
    })?;
    if toolpath.total_extrusion() == 0.0 {
        return Err(format!(
            "`nozzle.rate` = \"{file}\": E never advances in the file, so the rate would be 0; leave out \
             `nozzle.rate` for Q = k_Q v h following the nozzle's speed"
        ));
    }
    Ok(Arc::new(toolpath.rate(volume).map_err(|e| format!("`nozzle.volume_per_e`: {e}"))?))
}
