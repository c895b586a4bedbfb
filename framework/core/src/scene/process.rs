//! The printing process of a scene: `[[obstacles]]` (effect `contact`) and `[nozzle]` (effect
//! `inlet`) to the model's [`Process`].

use super::gcode::{is_gcode, nozzle_rate, nozzle_toolpath};
use super::round_nozzle::{RoundNozzle, Tube};
use super::schema::{NozzleSpec, ObstacleSpec};
use crate::mesh::Mesh;
use crate::model::{ContactKind, Inlet, Process, RigidObstacle, Shape};
use crate::plugin::Registry;
use crate::process::{
    GcodeToolpath, InletRate, LayerWidthRate, NozzleMotion, ProcessProgram, SpeedFollowingRate, line,
};
use nalgebra::Vector3;
use std::path::Path;
use std::sync::Arc;

/// Relative tolerance on the inlet's height (nodes placed by a mesh generator).
pub(super) const LEVEL_TOLERANCE: f64 = 1e-9;

fn contact_kind(word: &str, key: &str) -> Result<ContactKind, String> {
    ContactKind::from_word(word)
        .ok_or_else(|| format!("`{key}` = \"{word}\": allowed are {}", ContactKind::WORDS.join(", ")))
}

pub(super) fn positive(v: f64, key: &str) -> Result<f64, String> {
    if v.is_finite() && v > 0.0 { Ok(v) } else { Err(format!("`{key}` = {v}: must be a finite number > 0 (m)")) }
}

pub(super) fn corner(v: &[f64], dim: usize, key: &str) -> Result<Vector3<f64>, String> {
    if v.len() != dim || v.iter().any(|x| !x.is_finite()) {
        return Err(format!("`{key}` = {v:?}: must be {dim} finite coordinates (m)"));
    }
    let mut x = Vector3::zeros();
    x.as_mut_slice()[..dim].copy_from_slice(v);
    Ok(x)
}

/// `nozzle.origin` agrees with the start of the path of `file`.
fn check_origin(spec: &NozzleSpec, origin: Vector3<f64>, start: Vector3<f64>, file: &str) -> Result<(), String> {
    if (start - origin).norm() > LEVEL_TOLERANCE * origin.norm().max(spec.width) {
        let start = &start.as_slice()[..spec.origin.len()];
        return Err(format!(
            "`nozzle.origin` = {:?}, but the path of {file} starts at {start:?} (they must agree)",
            spec.origin
        ));
    }
    Ok(())
}

/// The outlet centre `nozzle.origin` of a nozzle in a `dim`-dimensional mesh.
fn nozzle_origin(spec: &NozzleSpec, dim: usize) -> Result<Vector3<f64>, String> {
    if spec.origin.len() != dim {
        return Err(format!(
            "`nozzle.origin` = {:?}: the outlet centre of a nozzle in this {dim}D mesh needs {dim} coordinates \
             ([x, y] for the 2D slot nozzle, [x, y, z] for the 3D round nozzle)",
            spec.origin
        ));
    }
    corner(&spec.origin, dim, "nozzle.origin")
}

/// The nozzle's motion: a straight line (`nozzle.length` at `nozzle.speed` along +x, layer `k`
/// raised by `k·k_Q h` along y in 2D, z in 3D), the path of a script, or a G-code toolpath
/// (`toolpath`; scripts and G-code have their own speed: `nozzle.speed` is then an error).
fn nozzle_motion(
    spec: &NozzleSpec,
    dim: usize,
    dir: &Path,
    registry: &Registry,
    toolpath: Option<&GcodeToolpath>,
) -> Result<Arc<dyn NozzleMotion>, String> {
    let origin = nozzle_origin(spec, dim)?;
    if spec.path != "straight" && (spec.layers.is_some() || spec.time_gap.is_some()) {
        return Err(format!(
            "`nozzle.layers` and `nozzle.time_gap` are for a straight path; `nozzle.path` = \"{}\" builds its own \
             layers",
            spec.path
        ));
    }
    if let Some(t) = toolpath {
        check_origin(spec, origin, t.path().start_point(), &spec.path)?;
        return Ok(Arc::new(t.path().clone()));
    }
    if spec.path.ends_with(".rhai") {
        if let Some(v) = spec.speed {
            return Err(format!(
                "`nozzle.speed` = {v} with `nozzle.path` = \"{}\": a scripted path has its own speed, which the \
                 rate Q = k_Q v h follows; leave out `nozzle.speed` (it is for a straight path)",
                spec.path
            ));
        }
        let program = load_script(&spec.path, "nozzle.path", dir, registry)?;
        if program.rate.is_some() && spec.rate.as_deref() != Some(spec.path.as_str()) {
            return Err(format!(
                "`nozzle.path` = \"{0}\" also defines a rate, which is used only with `nozzle.rate` = \"{0}\": \
                 set that key (the script then decides Q), or remove the rate from the script \
                 (Q = k_Q v h then follows the nozzle's speed)",
                spec.path
            ));
        }
        let path = program.path.ok_or(format!("`nozzle.path`: {} defines no nozzle path", spec.path))?;
        check_origin(spec, origin, path.motion().position(0.0)?, &spec.path)?;
        return Ok(match path {
            crate::process::ProcessPath::Function(f) => f,
            crate::process::ProcessPath::Segments(p) => p,
        });
    }
    if spec.path != "straight" {
        return Err(format!(
            "`nozzle.path` = \"{}\": allowed are \"straight\", a .rhai file or a G-code file ({})",
            spec.path,
            super::gcode::GCODE_ENDINGS.join(", ")
        ));
    }
    let length = positive(spec.length.ok_or("`nozzle.length` (m) is required for a straight path")?, "nozzle.length")?;
    let speed = positive(spec.speed.ok_or("`nozzle.speed` (m/s) is required for a straight path")?, "nozzle.speed")?;
    let one = line(origin, origin + Vector3::new(length, 0.0, 0.0), speed)?;
    let layers = spec.layers.unwrap_or(1);
    if layers == 0 {
        return Err("`nozzle.layers` = 0: a print has at least one layer".into());
    }
    let time_gap = spec.time_gap.unwrap_or(0.0);
    if !(time_gap.is_finite() && time_gap >= 0.0) {
        return Err(format!("`nozzle.time_gap` = {time_gap}: must be a finite number ≥ 0 (s)"));
    }
    // The nominal layer height k_Q h (numerics §12).
    let height = spec.flow_factor.unwrap_or(1.0) * spec.standoff;
    let mut path = one.clone();
    for k in 1..layers {
        let mut raise = Vector3::zeros();
        raise[dim - 1] = k as f64 * height;
        path = path.stack(&one.translated(raise), time_gap)?;
    }
    Ok(Arc::new(path))
}

/// The inlet rate: the script `nozzle.rate` (without `flow_factor`, `ramp_time`), the E axis of
/// the G-code `toolpath` when `nozzle.rate` names its file, or `Q = k_Q |ẋ(t)| h` following the
/// nozzle's actual speed ([`SpeedFollowingRate`]; per unit depth in 2D, times the `layer_width`
/// of the 3D round nozzle, [`LayerWidthRate`]: `Q = k_Q v h d`, or `k_Q v h d/2` for the half
/// model).
fn inlet_rate(
    spec: &NozzleSpec,
    motion: &Arc<dyn NozzleMotion>,
    standoff: f64,
    layer_width: Option<f64>,
    dir: &Path,
    registry: &Registry,
    toolpath: Option<&GcodeToolpath>,
) -> Result<Arc<dyn InletRate>, String> {
    let Some(file) = &spec.rate else {
        if let Some(v) = spec.volume_per_e {
            return Err(format!(
                "`nozzle.volume_per_e` = {v} is used only with the rate from E: set `nozzle.rate` = \"{}\" \
                 (without it Q = k_Q v h follows the nozzle's speed)",
                spec.path
            ));
        }
        let k = spec.flow_factor.unwrap_or(1.0);
        if !(k.is_finite() && k > 0.0) {
            return Err(format!("`nozzle.flow_factor` = {k}: must be a finite number > 0"));
        }
        let ramp = spec.ramp_time.unwrap_or(0.0);
        if !(ramp.is_finite() && ramp >= 0.0) {
            return Err(format!("`nozzle.ramp_time` = {ramp}: must be a finite number ≥ 0 (s)"));
        }
        let per_width: Arc<dyn InletRate> = Arc::new(SpeedFollowingRate::new(motion.clone(), k, standoff, ramp)?);
        return match layer_width {
            None => Ok(per_width),
            Some(w) => Ok(Arc::new(LayerWidthRate::new(per_width, w)?)),
        };
    };
    if spec.flow_factor.is_some() || spec.ramp_time.is_some() {
        return Err(format!(
            "`nozzle.rate` = \"{file}\" defines the rate: leave out `nozzle.flow_factor` and `nozzle.ramp_time` \
             (they build the rate Q = k_Q v h that follows the nozzle's speed, without a script)"
        ));
    }
    if is_gcode(file) {
        return nozzle_rate(spec, file, toolpath);
    }
    let program = load_script(file, "nozzle.rate", dir, registry)?;
    let rate = program
        .rate
        .ok_or(format!("`nozzle.rate`: {file} defines no inlet rate (`fn rate(t)` or `let rate = ...`)"))?;
    if program.path.is_some() && file != &spec.path {
        return Err(format!(
            "`nozzle.rate` = \"{file}\" also defines a path, but the nozzle follows `nozzle.path` = \"{}\": \
             remove the path from the rate script, or take the path from it (`nozzle.path` = \"{file}\")",
            spec.path
        ));
    }
    Ok(rate)
}

fn load_script(file: &str, key: &str, dir: &Path, registry: &Registry) -> Result<ProcessProgram, String> {
    let scripts = registry
        .process_scripts()
        .ok_or(format!("`{key}` names a rhai script, but this program has no script host (use the strata CLI)"))?;
    scripts.load(&dir.join(file))
}

/// Name of the node set that holds the current inlet (the row of the slot, the disk of the round
/// nozzle).
pub const INLET_SET: &str = "inlet";

/// The process of a scene: the obstacles, and with a `[nozzle]` its walls (in 2D two obstacles
/// `nozzle_rear`, `nozzle_front`; in 3D the tube `nozzle_wall` and, in the half model, the
/// symmetry plane `symmetry_plane`, scene/round_nozzle.rs) and its inlet: the nodes of
/// `nozzle.inlet_set` become node set [`INLET_SET`] of `mesh`, and new cells join the block of the
/// inlet's cells.
pub(crate) fn build_process(
    obstacles: &[ObstacleSpec],
    nozzle: Option<&NozzleSpec>,
    mesh: &mut Mesh,
    dir: &Path,
    registry: &Registry,
) -> Result<Process, String> {
    let dim = mesh.dim;
    if let Some(n) = nozzle.filter(|n| dim == 3 && is_gcode(&n.path)) {
        return Err(format!(
            "`nozzle.path` = \"{}\": a G-code nozzle path is read as the 2D longitudinal section (x = X, y = Z); \
             the 3D round nozzle takes \"straight\" or a .rhai path",
            n.path
        ));
    }
    let toolpath = nozzle.map(|n| nozzle_toolpath(n, dir)).transpose()?.flatten();
    let motion = nozzle.map(|n| nozzle_motion(n, dim, dir, registry, toolpath.as_ref())).transpose()?;
    let mut process = Process::default();
    for (i, o) in obstacles.iter().enumerate() {
        let key = format!("obstacles[{i}]");
        if o.name.is_empty() || o.name.contains([',', ' ', '"']) {
            return Err(format!("`{key}.name` = {:?}: a name without spaces, commas or quotes", o.name));
        }
        let moving = match (o.moves_with_nozzle, &motion) {
            (true, None) => return Err(format!("`{key}.moves_with_nozzle` = true needs a `[nozzle]`")),
            (true, Some(m)) => Some(m.clone()),
            (false, _) => None,
        };
        let obstacle = RigidObstacle {
            name: o.name.clone(),
            shape: super::obstacle_shape::shape(o, dim, &key)?,
            contact: contact_kind(&o.contact, &format!("{key}.contact"))?,
            motion: moving,
        };
        obstacle.validate(dim).map_err(|e| format!("`{key}`: {e}"))?;
        process.obstacles.push(obstacle);
    }
    let Some(spec) = nozzle else { return Ok(process) };
    let motion = motion.expect("built with the nozzle");
    let origin = nozzle_origin(spec, dim)?;
    let d = positive(spec.width, "nozzle.width")?;
    let h = positive(spec.standoff, "nozzle.standoff")?;
    let inlet_height = positive(spec.inlet_height, "nozzle.inlet_height")?;
    let spacing = positive(spec.spacing, "nozzle.spacing")?;
    let wall = positive(spec.wall_thickness.unwrap_or(d), "nozzle.wall_thickness")?;
    let wall_height = positive(spec.wall_height.unwrap_or(2.0 * inlet_height), "nozzle.wall_height")?;
    if wall_height < inlet_height {
        return Err(format!(
            "`nozzle.wall_height` = {wall_height} m is below `nozzle.inlet_height` = {inlet_height} m: the walls must reach the inlet"
        ));
    }
    let walls = contact_kind(&spec.walls, "nozzle.walls")?;
    if walls == ContactKind::Symmetry {
        return Err(
            "`nozzle.walls` = \"symmetry\": the nozzle's walls are \"frictionless\" or \"sticking\" (a symmetry \
             plane is `nozzle.symmetry` or an obstacle's `contact`)"
                .into(),
        );
    }
    let tube = Tube { origin, diameter: d, wall, height: wall_height, contact: walls };
    let round = if dim == 3 { Some(RoundNozzle::new(spec, tube, &motion)?) } else { None };
    let layer_width = match &round {
        None => {
            if let Some(word) = &spec.symmetry {
                return Err(format!(
                    "`nozzle.symmetry` = \"{word}\" is for the 3D round nozzle (the half model); this mesh is 2D"
                ));
            }
            process.obstacles.extend(slot_walls(tube, &motion));
            None
        }
        Some(r) => {
            process.obstacles.extend(r.obstacles.iter().cloned());
            Some(r.layer_width())
        }
    };
    let rate = inlet_rate(spec, &motion, h, layer_width, dir, registry, toolpath.as_ref())?;
    let inlet_nodes = mesh.named_nodes(&spec.inlet_set).ok_or_else(|| {
        format!(
            "`nozzle.inlet_set` = \"{}\": the mesh has no such set; it has: {}",
            spec.inlet_set,
            mesh.set_names().join(", ")
        )
    })?;
    let level = origin[dim - 1] + inlet_height;
    let area = match &round {
        None => {
            check_row(spec, mesh, &inlet_nodes, origin, d, level)?;
            d
        }
        Some(r) => r.disk_area(spec, mesh, &inlet_nodes, level)?,
    };
    let block = (0..mesh.n_cells())
        .find(|&c| mesh.cell(c).iter().any(|n| inlet_nodes.contains(n)))
        .map(|c| mesh.cell_block[c])
        .ok_or(format!("`nozzle.inlet_set` = \"{}\": no cell touches the inlet", spec.inlet_set))?;
    if spec.inlet_set != INLET_SET && mesh.node_sets.contains_key(INLET_SET) {
        return Err(format!(
            "`nozzle.inlet_set` = \"{}\": the mesh already has a node set `{INLET_SET}`, which the inlet takes; \
             rename it or set `nozzle.inlet_set` = \"{INLET_SET}\"",
            spec.inlet_set
        ));
    }
    mesh.node_sets.insert(INLET_SET.to_string(), inlet_nodes);
    process.inlet = Some(Inlet {
        motion,
        rate,
        width: d,
        area,
        inlet_height,
        spacing,
        set: INLET_SET.to_string(),
        block,
        layers: None,
    });
    Ok(process)
}

/// The two walls of the 2D slot, `nozzle_rear` and `nozzle_front`: boxes `wall` thick on either
/// side of the slot `|x − x_o| ≤ d/2`, from the outlet up to the wall height, moving with the
/// nozzle.
fn slot_walls(tube: Tube, motion: &Arc<dyn NozzleMotion>) -> Vec<RigidObstacle> {
    let Tube { origin, diameter: d, wall, height, contact } = tube;
    let (ox, oy) = (origin.x, origin.y);
    [("nozzle_rear", ox - d / 2.0 - wall, ox - d / 2.0), ("nozzle_front", ox + d / 2.0, ox + d / 2.0 + wall)]
        .into_iter()
        .map(|(name, x0, x1)| RigidObstacle {
            name: name.into(),
            shape: Shape::Box { lower: Vector3::new(x0, oy, 0.0), upper: Vector3::new(x1, oy + height, 0.0) },
            contact,
            motion: Some(motion.clone()),
        })
        .collect()
}

/// The 2D inlet row lies on the inlet line `y = level` within the slot `|x − x_o| ≤ d/2`.
fn check_row(
    spec: &NozzleSpec,
    mesh: &Mesh,
    row: &[usize],
    origin: Vector3<f64>,
    d: f64,
    level: f64,
) -> Result<(), String> {
    let tolerance = LEVEL_TOLERANCE * level.abs().max(d);
    for &n in row {
        let x = mesh.nodes[n];
        if (x.y - level).abs() > tolerance || (x.x - origin.x).abs() > d / 2.0 + tolerance {
            return Err(format!(
                "`nozzle.inlet_set` = \"{}\": node at [{}, {}] is not on the inlet line y = origin.y + inlet_height = {level}, |x − {}| ≤ d/2",
                spec.inlet_set, x.x, x.y, origin.x
            ));
        }
    }
    Ok(())
}
