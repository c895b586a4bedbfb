//! Printed structures in a scene: `[mesh] generator = "swept"` (3D) or `"stacked"` (2D) with a
//! `[mesh.sweep]` table — a layer cross-section swept along a nozzle path for a number of layers —
//! and the `[activation]` table of element activation and failure detection (numerics §14).

use super::schema::{ActivationSpec, SweepSpec};
use crate::mesh::{Mesh, Section, SweepLayer, SweepStation, SweptMesh, stack_sections_2d, sweep};
use crate::model::{Activation, FailureCriteria};
use crate::plugin::Registry;
use crate::process::{NozzlePath, circle, layers, line, rounded_rectangle};
use nalgebra::Vector3;
use std::path::Path;

/// The mesh of a printed structure and when the nozzle passes each of its cells.
pub(crate) struct Structure {
    /// The whole structure.
    pub mesh: Mesh,
    /// Activation time of every cell, s.
    pub cell_time: Vec<f64>,
    /// Layer of every cell.
    pub cell_layer: Vec<usize>,
}

fn positive(value: Option<f64>, key: &str, unit: &str) -> Result<f64, String> {
    match value {
        Some(v) if v.is_finite() && v > 0.0 => Ok(v),
        Some(v) => Err(format!("`mesh.sweep.{key}` = {v}: must be a finite number > 0 ({unit})")),
        None => Err(format!("`mesh.sweep.{key}` ({unit}) is required for this section/path")),
    }
}

/// The layer cross-section: `rectangle` (`width`, `height`, `divisions` = [across, up]) or a CSV
/// polygon file (columns `w, z`) relative to the scene directory, whose height must be `height`
/// and whose width, if `width` is given, must be `width`.
pub(super) fn section(spec: &SweepSpec, dir: &Path) -> Result<Section, String> {
    if spec.section == "rectangle" {
        let width = positive(spec.width, "width", "m")?;
        let [across, up] = spec.divisions.unwrap_or([2, 1]);
        Section::rectangle(width, spec.height, across, up).map_err(|e| format!("`mesh.sweep.section`: {e}"))
    } else {
        if spec.divisions.is_some() {
            return Err("`mesh.sweep.divisions` belongs to section = \"rectangle\", not to a CSV section".into());
        }
        let path = dir.join(&spec.section);
        let section = Section::from_csv(&path).map_err(|e| format!("`mesh.sweep.section`: {e}"))?;
        let [w0, w1] = section.w_range();
        let checks = [("height", Some(spec.height), section.height()), ("width", spec.width, w1 - w0)];
        for (key, given, actual) in checks {
            if let Some(v) = given
                && (v - actual).abs() > 1e-9 * actual
            {
                return Err(format!(
                    "`mesh.sweep.{key}` = {v} m, but the section in {} is {actual} m (leave `{key}` out or match it)",
                    path.display()
                ));
            }
        }
        Ok(section)
    }
}

/// The nozzle path of the first layer: a built-in shape (`straight` along +x of `length`,
/// `circle` of `radius`, `rounded_rectangle` of `size` = [x, y] and corner `radius`) at
/// `speed`, starting at `origin`; or, for a `.rhai` file, the path its script builds (all layers);
/// or, for a G-code file, its extruding moves (all layers).
pub(super) fn nozzle_path(spec: &SweepSpec, dir: &Path, registry: &Registry) -> Result<NozzlePath, String> {
    let o = spec.origin.unwrap_or([0.0; 3]);
    if o.iter().any(|x| !x.is_finite()) {
        return Err(format!("`mesh.sweep.origin` = {o:?}: coordinates must be finite (m)"));
    }
    let origin = Vector3::new(o[0], o[1], o[2]);
    if super::gcode::is_gcode(&spec.path) {
        return super::gcode::sweep_path(&spec.path, spec.gcode_units.as_deref(), dir);
    }
    if spec.gcode_units.is_some() {
        return Err(format!("`mesh.sweep.gcode_units` is for a G-code `mesh.sweep.path`, not \"{}\"", spec.path));
    }
    if spec.path.ends_with(".rhai") {
        let scripts = registry
            .process_scripts()
            .ok_or("`mesh.sweep.path` names a rhai script, but this program has no script host (use the strata CLI)")?;
        let file = dir.join(&spec.path);
        let program = scripts.load(&file)?;
        let path = program.path.ok_or(format!("{}: the script defines no nozzle path", file.display()))?;
        return path.segments().cloned().ok_or(format!(
            "{}: the path is a function of time; a swept mesh needs a path built from segments (line, arc, ...)",
            file.display()
        ));
    }
    let speed = positive(spec.speed, "speed", "m/s")?;
    let one = match spec.path.as_str() {
        "straight" => {
            let length = positive(spec.length, "length", "m")?;
            line(origin, origin + Vector3::new(length, 0.0, 0.0), speed)?
        }
        "circle" => circle(origin, positive(spec.radius, "radius", "m")?, speed)?,
        "rounded_rectangle" => {
            let [a, b] = spec.size.ok_or("`mesh.sweep.size` = [x, y] (m) is required for a rounded_rectangle")?;
            rounded_rectangle(origin, a, b, spec.radius.unwrap_or(0.0), speed)?
        }
        other => {
            return Err(format!(
                "`mesh.sweep.path` = \"{other}\": allowed are \"straight\", \"circle\", \"rounded_rectangle\", a .rhai file or a G-code file (.gcode, .gco, .nc)"
            ));
        }
    };
    layers(&one, spec.layers, spec.height, spec.time_gap)
}

/// Builds the structure of `[mesh.sweep]`: in 3D the section swept along the path's layers; in
/// 2D the plane-strain cross-section of a straight wall, each layer appearing when the nozzle
/// passes the section at the middle of the wall.
pub(crate) fn build_structure(
    spec: &SweepSpec,
    dim: usize,
    dir: &Path,
    registry: &Registry,
) -> Result<Structure, String> {
    if spec.layers == 0 {
        return Err("`mesh.sweep.layers` must be at least 1".into());
    }
    if !(spec.height.is_finite() && spec.height > 0.0) {
        return Err(format!("`mesh.sweep.height` = {}: must be a layer height > 0 (m)", spec.height));
    }
    if !(spec.time_gap.is_finite() && spec.time_gap >= 0.0) {
        return Err(format!("`mesh.sweep.time_gap` = {}: must be >= 0 (s)", spec.time_gap));
    }
    let section = section(spec, dir)?;
    let path = nozzle_path(spec, dir, registry)?;
    let swept: SweptMesh = if dim == 2 {
        if spec.path != "straight" {
            return Err(format!(
                "generator = \"stacked\" is the cross-section of a straight wall: `mesh.sweep.path` must be \"straight\", not \"{}\"",
                spec.path
            ));
        }
        let middle = path.length() / (2.0 * spec.layers as f64);
        let times: Vec<f64> = path
            .layers()
            .iter()
            .enumerate()
            .map(|(k, _)| path.time_at_arc_length(middle * (2 * k + 1) as f64))
            .collect();
        stack_sections_2d(&section, spec.layers, spec.height, &times)?
    } else {
        let spacing = positive(spec.spacing, "spacing", "m, the cell length along the path")?;
        let stations = path.stations(spacing)?;
        let layers: Vec<SweepLayer> = stations
            .into_iter()
            .map(|l| SweepLayer {
                closed: l.closed,
                stations: l
                    .stations
                    .into_iter()
                    .map(|s| SweepStation {
                        position: s.position,
                        tangent: s.tangent,
                        time: s.time,
                        arc_length: s.arc_length,
                    })
                    .collect(),
            })
            .collect();
        sweep(&section, &layers, spec.height)?
    };
    let mut mesh = swept.mesh;
    apply_imperfection(&mut mesh, spec.imperfection, dim)?;
    Ok(Structure { mesh, cell_time: swept.cell_activation_time, cell_layer: swept.cell_layer })
}

/// A geometric imperfection: every node moved sideways (+x) by `δ (z/H)²` (`z` the height above
/// the bed, `H` the height of the structure), the shape of the first buckling mode of a
/// cantilever to leading order; the moved mesh is the stress-free initial state.
fn apply_imperfection(mesh: &mut Mesh, amplitude: f64, dim: usize) -> Result<(), String> {
    if !amplitude.is_finite() {
        return Err(format!("`mesh.sweep.imperfection` = {amplitude}: must be finite (m)"));
    }
    if amplitude == 0.0 {
        return Ok(());
    }
    let up = dim - 1;
    let (lo, hi) = vertical_extent(mesh);
    for x in &mut mesh.nodes {
        let s = (x[up] - lo) / (hi - lo);
        x.x += amplitude * s * s;
    }
    mesh.validate().map_err(|e| format!("`mesh.sweep.imperfection` = {amplitude} m folds the mesh: {e}"))
}

/// The lowest and highest node coordinates along the last (vertical) axis, m.
fn vertical_extent(mesh: &Mesh) -> (f64, f64) {
    let up = mesh.dim - 1;
    mesh.nodes.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| (l.min(x[up]), h.max(x[up])))
}

/// The build speed of a structure, `H / t_print` (m/s): its height (extent along the last axis)
/// over the activation time of its last cell. The default of `activation.collapse_speed`: a
/// structure that deforms faster than it is built is collapsing. Measured on the 250 mm square of
/// examples/07 (build speed 9.9e-4 m/s): its mean nodal speed is 8.2e-5 m/s at 25 layers (12×
/// below) and 1.3–2.0e-3 m/s at 35 layers, where the settlement accelerates; left to go on past
/// that, its nodes move at up to 0.04 m/s at 36 layers (steps cut to 0.075 s).
fn build_speed(structure: &Structure) -> Result<f64, String> {
    let (lo, hi) = vertical_extent(&structure.mesh);
    let last = structure.cell_time.iter().copied().fold(0.0, f64::max);
    let speed = (hi - lo) / last;
    if speed.is_finite() && speed > 0.0 {
        Ok(speed)
    } else {
        Err(format!(
            "the structure's build speed (height {} m over its printing time {last} s) is not a speed; set \
             `activation.collapse_speed` (m/s, 0: off)",
            hi - lo
        ))
    }
}

/// The activation schedule of a structure with the failure criteria of `[activation]`.
pub(crate) fn activation(structure: &Structure, spec: &ActivationSpec) -> Result<Activation, String> {
    let collapse_fraction = match spec.collapse_fraction {
        0.0 => None,
        f if f > 0.0 && f <= 1.0 => Some(f),
        f => return Err(format!("`activation.collapse_fraction` = {f}: allowed 0 (off) or a fraction in (0, 1]")),
    };
    let collapse_speed = match spec.collapse_speed {
        None => Some(build_speed(structure)?),
        Some(0.0) => None,
        Some(v) if v > 0.0 && v.is_finite() => Some(v),
        Some(v) => return Err(format!("`activation.collapse_speed` = {v}: allowed 0 (off) or a speed > 0 (m/s)")),
    };
    Ok(Activation {
        cell_time: structure.cell_time.clone(),
        cell_layer: structure.cell_layer.clone(),
        failure: FailureCriteria {
            stability: spec.stability,
            collapse_fraction,
            collapse_speed,
            stop: spec.stop,
            monitored_layers: spec.monitored_layers,
        },
    })
}
