//! From a parsed scene to a model, its plugins and its run control, validating everything a run
//! would need before anything runs.

use super::load::SceneError;
use super::schema::*;
use super::structure::{Structure, build_structure};
use crate::engine::{AdaptiveStepping, NewtonSettings, PfemBody, Plugins, RunControl};
use crate::fem::stress_points::GradientKind;
use crate::mesh::{Mesh, box_mesh, cylinder_mesh, half_cylinder_mesh, quadrilateral_mesh, read_gmsh, rectangle_mesh};
use crate::model::{Amplitude, Formulation, Model, Neumann, Prescribed};
use crate::plugin::{MaterialContext, PluginKind, Registry};
use nalgebra::Vector3;
use std::path::Path;
use std::sync::Arc;

/// A probe: a quantity read at the node nearest to a point of the initial configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Probe {
    /// Column name.
    pub name: String,
    /// What is read.
    pub quantity: ProbeQuantity,
    /// The point, in the initial configuration.
    pub point: Vector3<f64>,
}

impl Probe {
    /// Index of the node whose initial position is nearest to the probe's point (re-resolved by
    /// the history writer whenever the connectivity changes, since remeshing renumbers nodes).
    pub fn nearest_node(&self, initial_positions: &[Vector3<f64>]) -> usize {
        (0..initial_positions.len())
            .min_by(|&a, &b| {
                (initial_positions[a] - self.point).norm().total_cmp(&(initial_positions[b] - self.point).norm())
            })
            .expect("a mesh has nodes")
    }
}

/// What a probe reads at its node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ProbeQuantity {
    /// A displacement component.
    Displacement(usize),
    /// A velocity component.
    Velocity(usize),
    /// The nodal pressure.
    Pressure,
}

/// Everything a run needs, built from a scene.
pub struct BuiltScene {
    /// The problem.
    pub model: Model,
    /// The plugins.
    pub plugins: Plugins,
    /// Newton settings.
    pub settings: NewtonSettings,
    /// Time span and step.
    pub control: RunControl,
    /// Enabled effects.
    pub effects: Effects,
    /// Probes.
    pub probes: Vec<Probe>,
    /// VTU output interval in steps.
    pub output_every: usize,
    /// Instants the state is also written at (`output.at`), s; the time loop lands on them.
    pub output_at: Vec<f64>,
    /// `(role, plugin name)` of every plugin in use, for the plan and the summary.
    pub plugin_names: Vec<(String, String)>,
}

/// Loads the plugin libraries named by `libraries` (the `libraries` key of a scene or material
/// file `file`; relative paths resolved against `dir`) into `registry` with its installed loader
/// ([`Registry::set_library_loader`]). Errors name the key, the library file and the cause.
pub fn load_libraries(libraries: &[String], file: &str, dir: &Path, registry: &mut Registry) -> Result<(), SceneError> {
    for (i, library) in libraries.iter().enumerate() {
        registry
            .load_library(&dir.join(library))
            .map_err(|e| SceneError::new(file, format!("`libraries[{i}]` = \"{library}\": {e}")))?;
    }
    Ok(())
}

/// Checks that every library of `libraries` is loaded into `registry`.
pub(crate) fn check_libraries_loaded(libraries: &[String], dir: &Path, registry: &Registry) -> Result<(), String> {
    for (i, library) in libraries.iter().enumerate() {
        if !registry.has_library(&dir.join(library)) {
            return Err(format!(
                "`libraries[{i}]` = \"{library}\" is not loaded into the registry: call \
                 strata::scene::load_libraries before building (the strata binary does)"
            ));
        }
    }
    Ok(())
}

/// Builds the run of `scene` (read from `file`, relative paths resolved against `dir`). The
/// scene's `libraries` must have been loaded into `registry` ([`load_libraries`]).
pub fn build(scene: &Scene, file: &str, dir: &Path, registry: &Registry) -> Result<BuiltScene, SceneError> {
    let err = |m: String| SceneError::new(file, m);
    check_libraries_loaded(&scene.libraries, dir, registry).map_err(err)?;
    let (mesh, structure) = build_mesh(&scene.mesh, dir, registry).map_err(err)?;
    let dim = mesh.dim;
    let mut plugin_names: Vec<(String, String)> = scene
        .libraries
        .iter()
        .enumerate()
        .map(|(i, l)| (format!("library {i}"), dir.join(l).display().to_string()))
        .collect();

    // Materials, one per block, every block covered exactly once.
    let mut materials: Vec<Option<Arc<dyn crate::plugin::MaterialModel>>> = vec![None; mesh.block_names.len()];
    let mut ages = false;
    let mut flows = false;
    for (name, spec) in &scene.materials {
        let key = format!("materials.{name}");
        if spec.aging.is_some() && !scene.effects.aging {
            return Err(err(format!("`{key}.aging` is given but `effects.aging` = false")));
        }
        let model = build_material(
            registry,
            &spec.law,
            &spec.parameters,
            spec.aging.as_ref(),
            scene.effects.viscoplasticity,
            dir,
            &format!("{key}."),
        )
        .map_err(err)?;
        if let Some(a) = &spec.aging {
            plugin_names.push((format!("aging of `{name}`"), a.plugin.clone()));
        }
        let (a, f) = model.effects();
        ages |= a;
        flows |= f;
        if spec.blocks.is_empty() {
            return Err(err(format!("`{key}.blocks` is empty; mesh blocks: {}", mesh.block_names.join(", "))));
        }
        for block in &spec.blocks {
            let b = mesh.block_index(block).ok_or_else(|| {
                err(format!("`{key}.blocks`: no block `{block}`; mesh blocks: {}", mesh.block_names.join(", ")))
            })?;
            if materials[b].is_some() {
                return Err(err(format!("`{key}.blocks`: block `{block}` already has a material")));
            }
            materials[b] = Some(model.clone());
        }
        plugin_names.push((format!("material `{name}`"), spec.law.clone()));
    }
    let materials = materials
        .into_iter()
        .enumerate()
        .map(|(b, m)| {
            m.ok_or_else(|| err(format!("mesh block `{}` has no material (`materials.*.blocks`)", mesh.block_names[b])))
        })
        .collect::<Result<Vec<_>, _>>()?;

    // Effects.
    let fx = scene.effects;
    if fx.aging && !ages {
        return Err(err("`effects.aging` = true, but no material law of this scene ages".into()));
    }
    if fx.viscoplasticity && !flows {
        return Err(err("`effects.viscoplasticity` = true, but no material law of this scene is viscoplastic".into()));
    }
    match (fx.contact, scene.obstacles.is_empty() && scene.nozzle.is_none()) {
        (true, true) => return Err(err("`effects.contact` = true needs `[[obstacles]]` or a `[nozzle]`".into())),
        (false, false) => {
            return Err(err("`[[obstacles]]` or `[nozzle]` is given but `effects.contact` = false".into()));
        }
        _ => {}
    }
    match (fx.inlet, &scene.nozzle) {
        (true, None) => return Err(err("`effects.inlet` = true needs a `[nozzle]` table".into())),
        (false, Some(_)) => return Err(err("`[nozzle]` is given but `effects.inlet` = false".into())),
        _ => {}
    }
    let activation = match (fx.activation, &structure, &scene.activation) {
        (false, _, Some(_)) => return Err(err("`[activation]` is given but `effects.activation` = false".into())),
        (false, _, None) => None,
        (true, None, _) => {
            return Err(err(
                "`effects.activation` = true needs a printed structure: `mesh.generator` = \"swept\" (3D) or \"stacked\" (2D) with a `[mesh.sweep]` table".into(),
            ));
        }
        (true, Some(s), spec) => Some(super::structure::activation(s, &spec.clone().unwrap_or_default()).map_err(err)?),
    };
    if !fx.gravity && (scene.gravity.acceleration.is_some() || scene.gravity.amplitude.is_some()) {
        return Err(err("`[gravity]` is given but `effects.gravity` = false".into()));
    }
    let gravity_amplitude = amplitude(&scene.gravity.amplitude, "gravity").map_err(err)?;
    let gravity = match (fx.gravity, &scene.gravity.acceleration) {
        (false, Some(_)) => unreachable!("rejected above"),
        (false, None) => None,
        (true, None) => Some(if dim == 2 { Vector3::new(0.0, -9.81, 0.0) } else { Vector3::new(0.0, 0.0, -9.81) }),
        (true, Some(g)) => Some(vector(g, dim, "gravity.acceleration").map_err(err)?),
    };

    // Time and integrator.
    let t = &scene.time;
    if !(t.end > 0.0 && t.end.is_finite()) {
        return Err(err(format!("`time.end` = {} must be > 0 (s)", t.end)));
    }
    if !(t.dt > 0.0 && t.dt <= t.end) {
        return Err(err(format!("`time.dt` = {} must be in (0, time.end = {}] (s)", t.dt, t.end)));
    }
    output_instants(&scene.output.at, t.end).map_err(err)?;
    let (info, _) =
        registry.get(PluginKind::Integrator, &t.integrator).map_err(|e| err(format!("`time.integrator`: {e}")))?;
    let params = info.validate(Some(&t.parameters), "time.parameters").map_err(err)?;
    let integrator = registry.integrator(&t.integrator, &params).map_err(err)?;
    if integrator.has_inertia() != fx.inertia {
        return Err(err(format!(
            "`effects.inertia` = {} but integrator `{}` {} inertia",
            fx.inertia,
            t.integrator,
            if integrator.has_inertia() { "has" } else { "has no" }
        )));
    }
    plugin_names.push(("integrator".into(), t.integrator.clone()));

    // Solver.
    let s = &scene.solver;
    let (info, _) =
        registry.get(PluginKind::LinearSolver, &s.linear).map_err(|e| err(format!("`solver.linear`: {e}")))?;
    let linear_solver = registry.linear_solver(&s.linear, &info.defaults().map_err(err)?).map_err(err)?;
    plugin_names.push(("linear solver".into(), s.linear.clone()));
    if !(s.relative_tolerance > 0.0 && s.relative_tolerance < 1.0) {
        return Err(err(format!("`solver.relative_tolerance` = {} must be in (0, 1)", s.relative_tolerance)));
    }
    if !(s.absolute_tolerance > 0.0 && s.absolute_tolerance < 1.0) {
        return Err(err(format!("`solver.absolute_tolerance` = {} must be in (0, 1)", s.absolute_tolerance)));
    }
    if s.max_iterations == 0 {
        return Err(err("`solver.max_iterations` must be >= 1".into()));
    }
    if !(s.cut_factor > 0.0 && s.cut_factor < 1.0) {
        return Err(err(format!("`solver.cut_factor` = {} must be in (0, 1)", s.cut_factor)));
    }
    let adaptive = match &scene.time.adaptive {
        None => None,
        Some(a) => {
            let max_step = a.max_dt.unwrap_or(10.0 * scene.time.dt);
            if !(a.min_dt > 0.0 && a.min_dt.is_finite() && a.min_dt <= scene.time.dt) {
                return Err(err(format!(
                    "`time.adaptive.min_dt` = {} must be in (0, time.dt = {}]",
                    a.min_dt, scene.time.dt
                )));
            }
            if !(max_step >= scene.time.dt && max_step.is_finite()) {
                return Err(err(format!("`time.adaptive.max_dt` = {max_step} must be >= time.dt = {}", scene.time.dt)));
            }
            if !(a.growth > 1.0 && a.growth.is_finite()) {
                return Err(err(format!("`time.adaptive.growth` = {} must be > 1", a.growth)));
            }
            Some(AdaptiveStepping {
                min_step: a.min_dt,
                max_step,
                growth: a.growth,
                easy_iterations: a.easy_iterations,
            })
        }
    };
    let settings = NewtonSettings {
        relative_tolerance: s.relative_tolerance,
        absolute_tolerance: s.absolute_tolerance,
        max_iterations: s.max_iterations,
        max_cuts: if adaptive.is_some() { s.max_cuts.max(60) } else { s.max_cuts },
        cut_factor: s.cut_factor,
        adaptive,
        line_search: s
            .line_search
            .then(|| crate::engine::LineSearch { max_backtracks: s.max_backtracks, ..Default::default() }),
        ..NewtonSettings::default()
    };

    // Remeshing and tying: plugins from the registry, only when the effect is on.
    let remeshing = match (fx.remeshing, &scene.remeshing) {
        (true, None) => return Err(err("`effects.remeshing` = true needs a `[remeshing]` table with `plugin`".into())),
        (false, Some(_)) => return Err(err("`[remeshing]` is given but `effects.remeshing` = false".into())),
        (false, None) => None,
        (true, Some(p)) => {
            let (info, _) =
                registry.get(PluginKind::Remesher, &p.plugin).map_err(|e| err(format!("`remeshing.plugin`: {e}")))?;
            let params = info.validate(Some(&p.parameters), "remeshing.parameters").map_err(err)?;
            plugin_names.push(("remesher".into(), p.plugin.clone()));
            Some((p, params))
        }
    };
    // One remesher per body: each keeps its own state.
    let make_remesher = || match &remeshing {
        Some((p, params)) => registry.remesher(&p.plugin, params),
        None => Err("no `[remeshing]`".to_string()),
    };
    let mut bodies = match &remeshing {
        None => Vec::new(),
        Some((p, _)) => {
            let first = make_remesher().map_err(err)?;
            if !first.dimensions().contains(&dim) {
                return Err(err(format!(
                    "`remeshing.plugin` = \"{}\" remeshes {}D meshes only; this scene's mesh is {dim}D",
                    p.plugin,
                    first.dimensions().iter().map(ToString::to_string).collect::<Vec<_>>().join("D and ")
                )));
            }
            if p.bodies.is_empty() {
                vec![PfemBody::whole(first)]
            } else {
                let mut bodies = Vec::with_capacity(p.bodies.len());
                let mut first = Some(first);
                for b in &p.bodies {
                    let blocks: Vec<&str> = b.blocks.iter().map(String::as_str).collect();
                    let r = match first.take() {
                        Some(r) => r,
                        None => make_remesher().map_err(err)?,
                    };
                    bodies.push(PfemBody::named(&b.name, &blocks, r));
                }
                bodies
            }
        }
    };
    let layer_bodies = scene.nozzle.as_ref().and_then(|n| n.layer_bodies.as_ref());
    if layer_bodies.is_some() && !fx.tying {
        return Err(err("`nozzle.layer_bodies` ties every layer to the one below: set `effects.tying` = true".into()));
    }
    let mut tying = match (fx.tying, scene.tying.as_slice()) {
        (true, []) if layer_bodies.is_some() => Vec::new(),
        (true, []) => return Err(err("`effects.tying` = true needs a `[tying]` table with `plugin`".into())),
        (false, [_, ..]) => return Err(err("`[tying]` is given but `effects.tying` = false".into())),
        (false, []) => Vec::new(),
        (true, specs) => {
            let mut tying = Vec::with_capacity(specs.len());
            for (i, p) in specs.iter().enumerate() {
                let key = if specs.len() == 1 { "tying".to_string() } else { format!("tying[{i}]") };
                let (info, _) =
                    registry.get(PluginKind::Tying, &p.plugin).map_err(|e| err(format!("`{key}.plugin`: {e}")))?;
                let params = info.validate(Some(&p.parameters), &format!("{key}.parameters")).map_err(err)?;
                plugin_names.push((key, p.plugin.clone()));
                tying.push(registry.tying(&p.plugin, &params).map_err(err)?);
            }
            tying
        }
    };

    // Formulation.
    let gradient = GradientKind::parse(&scene.formulation.gradient).ok_or_else(|| {
        err(format!(
            "`formulation.gradient` = \"{}\" is not a gradient choice (allowed: \"cell\", \"smoothed\")",
            scene.formulation.gradient
        ))
    })?;

    let mut model = Model::new(mesh, materials[0].clone());
    model.materials = materials;
    model.gravity = gravity;
    model.gravity_amplitude = gravity_amplitude;
    model.formulation = Formulation { gradient, pressure_stabilization: scene.formulation.pressure_stabilization };
    model.activation = activation;
    model.process =
        super::process::build_process(&scene.obstacles, scene.nozzle.as_ref(), &mut model.mesh, dir, registry)
            .map_err(err)?;
    if let Some(spec) = layer_bodies {
        let (layers, ties) =
            super::layers::layer_bodies(spec, scene.remeshing.as_ref(), &make_remesher, &mut model, registry)
                .map_err(err)?;
        bodies = layers;
        plugin_names.push(("tying (layers)".into(), spec.tying.clone()));
        tying.splice(0..0, ties);
    }
    for (i, b) in scene.boundary.iter().enumerate() {
        add_boundary(&mut model, b, &format!("boundary[{i}]")).map_err(err)?;
    }
    for (i, l) in scene.loads.iter().enumerate() {
        add_load(&mut model, l, &format!("loads[{i}]")).map_err(err)?;
    }
    let probes = scene
        .probes
        .iter()
        .enumerate()
        .map(|(i, p)| build_probe(&model.mesh, p, &format!("probes[{i}]")))
        .collect::<Result<Vec<_>, _>>()
        .map_err(err)?;

    Ok(BuiltScene {
        model,
        plugins: Plugins { integrator, linear_solver, bodies, tying },
        settings,
        control: RunControl { end_time: t.end, dt: t.dt },
        effects: fx,
        probes,
        output_every: scene.output.every,
        output_at: scene.output.at.clone(),
        plugin_names,
    })
}

/// Checks `output.at`: finite instants, strictly increasing, within `(0, end]` (s).
fn output_instants(at: &[f64], end: f64) -> Result<(), String> {
    for (i, &t) in at.iter().enumerate() {
        if !(t > 0.0 && t <= end) {
            return Err(format!("`output.at[{i}]` = {t} must be in (0, time.end = {end}] (s)"));
        }
        if i > 0 && t <= at[i - 1] {
            return Err(format!(
                "`output.at[{i}]` = {t} must be later than `output.at[{}]` = {} (the instants are strictly increasing)",
                i - 1,
                at[i - 1]
            ));
        }
    }
    Ok(())
}

/// Builds a configured material law: its parameters validated against the law's schema, path
/// parameters resolved against `dir`, and the aging law (if any) built the same way. `prefix`
/// (e.g. `materials.concrete.`, or empty for a material file) starts every key path in errors.
pub fn build_material(
    registry: &Registry,
    law: &str,
    parameters: &toml::Table,
    aging: Option<&PluginSpec>,
    viscoplasticity: bool,
    dir: &Path,
    prefix: &str,
) -> Result<Arc<dyn crate::plugin::MaterialModel>, String> {
    let (info, _) = registry.get(PluginKind::Material, law).map_err(|e| format!("`{prefix}law`: {e}"))?;
    let mut params = info.validate(Some(parameters), &format!("{prefix}parameters"))?;
    params.resolve_paths(info, dir);
    let aging = match aging {
        None => None,
        Some(a) => {
            let (info, _) =
                registry.get(PluginKind::Aging, &a.plugin).map_err(|e| format!("`{prefix}aging.plugin`: {e}"))?;
            let mut p = info.validate(Some(&a.parameters), &format!("{prefix}aging.parameters"))?;
            p.resolve_paths(info, dir);
            Some(registry.aging(&a.plugin, &p).map_err(|e| format!("`{prefix}aging`: {e}"))?)
        }
    };
    let context = MaterialContext { aging, viscoplasticity };
    registry.material(law, &params, &context).map_err(|e| format!("`{prefix}law` = \"{law}\": {e}"))
}

/// Origin, edge lengths and divisions of a generated grid.
type GridSpec = (Vec<f64>, Vec<f64>, Vec<usize>);

/// The mesh of `[mesh]` with its further `bodies` appended (`mesh.bodies[i]` in errors).
/// The mesh of a scene and, for a printed structure (`swept`, `stacked`), when its cells are
/// printed.
fn build_mesh(spec: &MeshSpec, dir: &Path, registry: &Registry) -> Result<(Mesh, Option<Structure>), String> {
    if let dim @ (2 | 3) = match spec.generator.as_str() {
        "stacked" => 2,
        "swept" => 3,
        _ => 0,
    } {
        if spec.size.is_some() || spec.divisions.is_some() || spec.file.is_some() || spec.corners.is_some() {
            return Err(format!(
                "`mesh.size`/`divisions`/`file`/`corners` are not allowed with generator = \"{}\" (it takes `[mesh.sweep]`)",
                spec.generator
            ));
        }
        if !spec.bodies.is_empty() {
            return Err(format!("`mesh.bodies` are not allowed with generator = \"{}\"", spec.generator));
        }
        let sweep =
            spec.sweep.as_ref().ok_or(format!("generator = \"{}\" needs a `[mesh.sweep]` table", spec.generator))?;
        let structure = build_structure(sweep, dim, dir, registry)?;
        return Ok((structure.mesh.clone(), Some(structure)));
    }
    if spec.sweep.is_some() {
        return Err(format!(
            "`[mesh.sweep]` belongs to generator = \"swept\" or \"stacked\", not \"{}\"",
            spec.generator
        ));
    }
    let mut mesh = build_body(spec, dir)?;
    for (i, body) in spec.bodies.iter().enumerate() {
        let part = MeshSpec {
            generator: body.generator.clone(),
            origin: body.origin.clone(),
            size: body.size.clone(),
            divisions: body.divisions.clone(),
            radius: body.radius,
            height: body.height,
            half: None,
            file: body.file.clone(),
            corners: body.corners.clone(),
            bodies: Vec::new(),
            sweep: None,
        };
        let other = build_body(&part, dir).map_err(|e| format!("`mesh.bodies[{i}]`: {e}"))?;
        mesh.append(&other, &body.prefix).map_err(|e| format!("`mesh.bodies[{i}]`: {e}"))?;
    }
    Ok((mesh, None))
}

fn build_body(spec: &MeshSpec, dir: &Path) -> Result<Mesh, String> {
    if spec.generator == "cylinder" {
        return build_cylinder(spec);
    }
    if spec.radius.is_some() || spec.height.is_some() || spec.half.is_some() {
        return Err(format!(
            "`mesh.radius`/`height`/`half` are only allowed with generator = \"cylinder\", not \"{}\"",
            spec.generator
        ));
    }
    let need_generated = |n: usize| -> Result<GridSpec, String> {
        if spec.file.is_some() {
            return Err(format!("`mesh.file` is only allowed with generator = \"gmsh\", not \"{}\"", spec.generator));
        }
        if spec.corners.is_some() {
            return Err(format!(
                "`mesh.corners` is only allowed with generator = \"quadrilateral\", not \"{}\"",
                spec.generator
            ));
        }
        let size = spec.size.clone().ok_or(format!("`mesh.size` ({n} edge lengths, m) is required"))?;
        let divisions = spec.divisions.clone().ok_or(format!("`mesh.divisions` ({n} counts) is required"))?;
        let origin = spec.origin.clone().unwrap_or(vec![0.0; n]);
        if size.len() != n || divisions.len() != n || origin.len() != n {
            return Err(format!(
                "`mesh.size`, `mesh.divisions` and `mesh.origin` need {n} entries each for a {}",
                spec.generator
            ));
        }
        if size.iter().any(|s| !(*s > 0.0 && s.is_finite())) {
            return Err(format!("`mesh.size` = {size:?}: every edge length must be > 0 (m)"));
        }
        if origin.iter().any(|x| !x.is_finite()) {
            return Err(format!("`mesh.origin` = {origin:?}: every coordinate must be finite (m)"));
        }
        if divisions.contains(&0) {
            return Err(format!("`mesh.divisions` = {divisions:?}: every count must be >= 1"));
        }
        check_cell_count(&divisions, if n == 2 { 2 } else { 6 })?;
        Ok((origin, size, divisions))
    };
    match spec.generator.as_str() {
        "rectangle" => {
            let (o, s, d) = need_generated(2)?;
            validated(rectangle_mesh([o[0], o[1]], [s[0], s[1]], [d[0], d[1]]))
        }
        "quadrilateral" => {
            let corners =
                spec.corners.clone().ok_or("`mesh.corners` (4 points [x, y], counter-clockwise) is required")?;
            if spec.size.is_some() || spec.origin.is_some() || spec.file.is_some() {
                return Err("`mesh.size`/`origin`/`file` are not allowed with generator = \"quadrilateral\"".into());
            }
            let d = spec.divisions.clone().ok_or("`mesh.divisions` (2 counts) is required")?;
            if d.len() != 2 || d.contains(&0) {
                return Err(format!("`mesh.divisions` = {d:?}: 2 counts, each >= 1, are required"));
            }
            check_cell_count(&d, 2)?;
            let corners: [[f64; 2]; 4] = corners
                .try_into()
                .map_err(|c: Vec<[f64; 2]>| format!("`mesh.corners`: 4 points are required, not {}", c.len()))?;
            quadrilateral_mesh(corners, [d[0], d[1]]).map_err(|e| format!("`mesh.corners`: {e}"))
        }
        "box" => {
            let (o, s, d) = need_generated(3)?;
            validated(box_mesh([o[0], o[1], o[2]], [s[0], s[1], s[2]], [d[0], d[1], d[2]]))
        }
        "gmsh" => {
            if spec.size.is_some() || spec.divisions.is_some() || spec.origin.is_some() || spec.corners.is_some() {
                return Err(
                    "`mesh.size`/`divisions`/`origin`/`corners` are not allowed with generator = \"gmsh\"".into()
                );
            }
            let file = spec.file.as_ref().ok_or("`mesh.file` (path of a .msh 4.1 ASCII file) is required")?;
            let mesh = read_gmsh(&dir.join(file)).map_err(|e| format!("`mesh.file`: {e}"))?;
            mesh.validate().map_err(|e| format!("`mesh.file` {file}: {e}"))?;
            Ok(mesh)
        }
        other => Err(format!(
            "`mesh.generator` = \"{other}\" is not allowed: one of rectangle, quadrilateral, box, cylinder, gmsh, swept, stacked"
        )),
    }
}

/// The `cylinder` of `mesh.radius` and `mesh.height` on the centre `mesh.origin` with
/// `mesh.divisions = [rings, layers]`, or its half `y ≥ origin[1]` with `mesh.half = true`
/// (mesh/cylinder.rs).
fn build_cylinder(spec: &MeshSpec) -> Result<Mesh, String> {
    if spec.size.is_some() || spec.corners.is_some() || spec.file.is_some() {
        return Err("`mesh.size`/`corners`/`file` are not allowed with generator = \"cylinder\" (it takes `radius` and `height`)".into());
    }
    let positive = |value: Option<f64>, key: &str| match value {
        None => Err(format!("`mesh.{key}` (m) is required for generator = \"cylinder\"")),
        Some(v) if !(v > 0.0 && v.is_finite()) => Err(format!("`mesh.{key}` = {v}: must be > 0 and finite (m)")),
        Some(v) => Ok(v),
    };
    let (radius, height) = (positive(spec.radius, "radius")?, positive(spec.height, "height")?);
    let d =
        spec.divisions.clone().ok_or("`mesh.divisions` ([rings, layers]) is required for generator = \"cylinder\"")?;
    if d.len() != 2 || d.contains(&0) {
        return Err(format!("`mesh.divisions` = {d:?}: a cylinder takes [rings, layers], each >= 1"));
    }
    let o = spec.origin.clone().unwrap_or(vec![0.0; 3]);
    if o.len() != 3 || o.iter().any(|x| !x.is_finite()) {
        return Err(format!(
            "`mesh.origin` = {o:?}: the centre of the cylinder's bottom face, 3 finite coordinates (m)"
        ));
    }
    let cells = 18.0 * (d[0] as f64).powi(2) * d[1] as f64;
    if cells > MAX_GENERATED_CELLS as f64 {
        return Err(format!(
            "`mesh.divisions` = {d:?} asks for {cells:e} cells (18·rings²·layers); at most {:e} are allowed",
            MAX_GENERATED_CELLS as f64
        ));
    }
    let generate = if spec.half.unwrap_or(false) { half_cylinder_mesh } else { cylinder_mesh };
    validated(generate([o[0], o[1], o[2]], radius, height, [d[0], d[1]])?)
}

/// Most cells a generated mesh may have: the scatter maps of the linear system hold 32-bit
/// positions, and a 3D mesh has about 40 matrix entries per cell, so 10^8 cells stay below 2^32.
const MAX_GENERATED_CELLS: usize = 100_000_000;

/// Checks, before anything is allocated, that a grid of `divisions` with `per_square` simplices
/// per square or cube has at most [`MAX_GENERATED_CELLS`] cells (counted in floating point, which
/// cannot overflow).
fn check_cell_count(divisions: &[usize], per_square: usize) -> Result<(), String> {
    let cells = divisions.iter().fold(per_square as f64, |n, &d| n * d as f64);
    if cells > MAX_GENERATED_CELLS as f64 {
        return Err(format!(
            "`mesh.divisions` = {divisions:?} asks for {cells:e} cells; at most {:e} are allowed",
            MAX_GENERATED_CELLS as f64
        ));
    }
    Ok(())
}

/// A generated mesh, checked like a read one (finite coordinates, positive finite measures).
fn validated(mesh: Mesh) -> Result<Mesh, String> {
    mesh.validate().map_err(|e| format!("`mesh`: {e}"))?;
    Ok(mesh)
}

fn vector(v: &[f64], dim: usize, key: &str) -> Result<Vector3<f64>, String> {
    if v.len() != dim || v.iter().any(|x| !x.is_finite()) {
        return Err(format!("`{key}` needs {dim} finite components, got {v:?}"));
    }
    let mut out = Vector3::zeros();
    for i in 0..dim {
        out[i] = v[i];
    }
    Ok(out)
}

fn component(name: &str, dim: usize, key: &str) -> Result<usize, String> {
    let c = match name {
        "x" => 0,
        "y" => 1,
        "z" => 2,
        _ => usize::MAX,
    };
    if c >= dim {
        let allowed = if dim == 2 { "x, y" } else { "x, y, z" };
        return Err(format!("`{key}`: component \"{name}\" is not allowed in {dim}D (one of {allowed})"));
    }
    Ok(c)
}

fn amplitude(a: &Option<Vec<[f64; 2]>>, key: &str) -> Result<Amplitude, String> {
    match a {
        None => Ok(Amplitude::constant()),
        Some(points) => Amplitude::table(points.iter().map(|p| (p[0], p[1])).collect())
            .map_err(|e| format!("`{key}.amplitude`: {e}")),
    }
}

fn add_boundary(model: &mut Model, b: &BoundarySpec, key: &str) -> Result<(), String> {
    let dim = model.mesh.dim;
    let nodes = model.mesh.named_nodes(&b.set).ok_or_else(|| {
        format!("`{key}.set`: no node or facet set `{}`; the mesh has: {}", b.set, model.mesh.set_names().join(", "))
    })?;
    let amp = amplitude(&b.amplitude, key)?;
    let components: Vec<usize> = match &b.components {
        Some(c) => c.iter().map(|n| component(n, dim, &format!("{key}.components"))).collect::<Result<_, _>>()?,
        None => Vec::new(),
    };
    let mut push = |component: usize, value: Prescribed| {
        model.dirichlet.push(crate::model::Dirichlet { set: b.set.clone(), nodes: nodes.clone(), component, value });
    };
    if matches!(b.kind.as_str(), "fixed" | "roller") && b.amplitude.is_some() {
        return Err(format!("`{key}.amplitude`: type \"{}\" holds zero displacement and takes no amplitude", b.kind));
    }
    match b.kind.as_str() {
        "fixed" => {
            if b.components.is_some() || b.value.is_some() {
                return Err(format!(
                    "`{key}`: type \"fixed\" takes no `components` or `value` (all components are zero)"
                ));
            }
            for c in 0..dim {
                push(c, Prescribed::Displacement { value: 0.0, amplitude: amp.clone() });
            }
        }
        "roller" => {
            if b.value.is_some() {
                return Err(format!("`{key}`: type \"roller\" takes no `value`"));
            }
            let normal = match components.as_slice() {
                [c] => *c,
                [] => plane_normal(&model.mesh, &b.set).ok_or(format!(
                    "`{key}`: set `{}` is not an axis-aligned plane; give `components = [\"x\"]` (the normal)",
                    b.set
                ))?,
                _ => return Err(format!("`{key}.components`: a roller fixes exactly one (normal) component")),
            };
            push(normal, Prescribed::Displacement { value: 0.0, amplitude: Amplitude::constant() });
        }
        kind @ ("displacement" | "velocity") => {
            let values = b.value.as_ref().ok_or(format!("`{key}.value` is required for type \"{kind}\""))?;
            if components.is_empty() || values.len() != components.len() {
                return Err(format!("`{key}`: `components` and `value` need the same, non-zero number of entries"));
            }
            for (c, v) in components.iter().zip(values) {
                let p = if kind == "velocity" {
                    Prescribed::Velocity { value: *v, amplitude: amp.clone() }
                } else {
                    Prescribed::Displacement { value: *v, amplitude: amp.clone() }
                };
                push(*c, p);
            }
        }
        other => {
            return Err(format!(
                "`{key}.type` = \"{other}\" is not allowed: one of fixed, roller, displacement, velocity"
            ));
        }
    }
    Ok(())
}

/// The axis along which all nodes of a set share their coordinate, if any.
fn plane_normal(mesh: &Mesh, set: &str) -> Option<usize> {
    let nodes = mesh.named_nodes(set)?;
    let first = mesh.nodes[*nodes.first()?];
    let scale = mesh.nodes.iter().map(|x| x.amax()).fold(1e-300, f64::max);
    (0..mesh.dim).find(|&axis| nodes.iter().all(|&n| (mesh.nodes[n][axis] - first[axis]).abs() <= 1e-10 * scale))
}

fn add_load(model: &mut Model, l: &LoadSpec, key: &str) -> Result<(), String> {
    let dim = model.mesh.dim;
    let facets = model.mesh.facet_sets.get(&l.set).cloned().ok_or_else(|| {
        let names: Vec<&String> = model.mesh.facet_sets.keys().collect();
        format!("`{key}.set`: no facet set `{}`; facet sets: {names:?}", l.set)
    })?;
    let amp = amplitude(&l.amplitude, key)?;
    match l.kind.as_str() {
        "traction" => {
            let v: Vec<f64> = match &l.value {
                toml::Value::Array(a) => {
                    a.iter().map(|x| x.as_float().or(x.as_integer().map(|i| i as f64))).collect::<Option<_>>()
                }
                _ => None,
            }
            .ok_or(format!("`{key}.value`: a traction is a vector of {dim} numbers (Pa)"))?;
            let value = vector(&v, dim, &format!("{key}.value"))?;
            let initial_measure = (0..facets.len())
                .map(|f| crate::mesh::facet_measure(dim, facets.facet(f), &model.mesh.nodes))
                .collect();
            model.neumann.push(Neumann::Traction {
                set: l.set.clone(),
                facets,
                initial_measure,
                value,
                amplitude: amp,
            });
        }
        "pressure" => {
            let value = l
                .value
                .as_float()
                .or(l.value.as_integer().map(|i| i as f64))
                .ok_or(format!("`{key}.value`: a pressure is one number (Pa)"))?;
            model.neumann.push(Neumann::Pressure { set: l.set.clone(), facets, value, amplitude: amp });
        }
        other => return Err(format!("`{key}.type` = \"{other}\" is not allowed: one of traction, pressure")),
    }
    Ok(())
}

fn build_probe(mesh: &Mesh, p: &ProbeSpec, key: &str) -> Result<Probe, String> {
    let dim = mesh.dim;
    let point = vector(&p.point, dim, &format!("{key}.point"))?;
    let comp = || -> Result<usize, String> {
        let c = p.component.as_deref().ok_or(format!("`{key}.component` is required for {}", p.quantity))?;
        component(c, dim, &format!("{key}.component"))
    };
    let quantity = match p.quantity.as_str() {
        "displacement" => ProbeQuantity::Displacement(comp()?),
        "velocity" => ProbeQuantity::Velocity(comp()?),
        "pressure" if p.component.is_some() => {
            return Err(format!("`{key}.component`: the pressure is a scalar and takes no component"));
        }
        "pressure" => ProbeQuantity::Pressure,
        other => {
            return Err(format!(
                "`{key}.quantity` = \"{other}\" is not allowed: one of displacement, velocity, pressure"
            ));
        }
    };
    Ok(Probe { name: p.name.clone(), quantity, point })
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENE: &str = "libraries = [\"plugins/libx.so\"]\n\
        [mesh]\ngenerator = \"rectangle\"\nsize = [1.0, 1.0]\ndivisions = [1, 1]\n\
        [materials.m]\nlaw = \"x_law\"\nblocks = [\"domain\"]\n\
        [time]\nend = 1.0\ndt = 1.0\n";

    /// `build` refuses a scene whose libraries were not loaded into the registry, and
    /// `load_libraries` needs a loader; errors name the file, the key and the library.
    #[test]
    fn libraries_must_be_loaded_before_build() {
        let scene = crate::scene::parse_scene(SCENE, "s.toml", &[]).unwrap();
        let dir = Path::new("/scenes");
        let mut registry = Registry::new();
        let e = build(&scene, "s.toml", dir, &registry).err().unwrap();
        assert_eq!(e.file, "s.toml");
        assert!(e.message.starts_with("`libraries[0]` = \"plugins/libx.so\" is not loaded"), "{e}");
        let e = load_libraries(&scene.libraries, "s.toml", dir, &mut registry).unwrap_err();
        assert!(e.message.contains("`libraries[0]` = \"plugins/libx.so\": cannot load plugin library"), "{e}");
        assert!(e.message.contains("/scenes/plugins/libx.so") && e.message.contains("no library loader"), "{e}");
        // A loader that fails: its message is kept, and the library is not marked as loaded.
        registry.set_library_loader(Arc::new(|path, _| Err(format!("{}: no such file", path.display()))));
        let e = load_libraries(&scene.libraries, "s.toml", dir, &mut registry).unwrap_err();
        assert!(e.message.ends_with("/scenes/plugins/libx.so: no such file"), "{e}");
        assert!(registry.libraries().is_empty());
        // Once loaded, `build` goes on to the next check (here: the unknown law).
        registry.set_library_loader(Arc::new(|_, _| Ok(())));
        load_libraries(&scene.libraries, "s.toml", dir, &mut registry).unwrap();
        let e = build(&scene, "s.toml", dir, &registry).err().unwrap();
        assert!(e.message.contains("no material plugin named `x_law`"), "{e}");
    }

    /// The mesh of `[mesh]` given as TOML lines.
    fn mesh_of(lines: &str) -> Result<Mesh, String> {
        let text = format!(
            "[mesh]\n{lines}\n[materials.m]\nlaw = \"x\"\nblocks = [\"domain\"]\n[time]\nend = 1.0\ndt = 1.0\n"
        );
        let scene = crate::scene::parse_scene(&text, "s.toml", &[]).unwrap();
        build_mesh(&scene.mesh, Path::new("."), &Registry::new()).map(|(mesh, _)| mesh)
    }

    /// `generator = "cylinder"` builds the cylinder of mesh/cylinder.rs on `origin`; a missing or
    /// non-positive radius or height, wrong divisions and keys of other generators are refused
    /// with the key named.
    #[test]
    fn cylinder_is_built_and_bad_keys_are_named() {
        let c = "generator = \"cylinder\"\ndivisions = [2, 3]";
        let mesh = mesh_of(&format!("{c}\nradius = 0.05\nheight = 0.1\norigin = [1.0, 0.0, 0.2]")).unwrap();
        assert_eq!(mesh.n_cells(), 18 * 4 * 3);
        assert!(
            mesh.nodes
                .iter()
                .all(|x| x.z >= 0.2 - 1e-15 && x.z <= 0.3 + 1e-15 && (x.x - 1.0).hypot(x.y) < 0.05 + 1e-15)
        );
        for (lines, key) in [
            (format!("{c}\nheight = 0.1"), "`mesh.radius` (m) is required"),
            (format!("{c}\nradius = 0.05"), "`mesh.height` (m) is required"),
            (format!("{c}\nradius = 0.0\nheight = 0.1"), "`mesh.radius` = 0: must be > 0"),
            (format!("{c}\nradius = 0.05\nheight = -0.1"), "`mesh.height` = -0.1: must be > 0"),
            (
                "generator = \"cylinder\"\nradius = 0.05\nheight = 0.1\ndivisions = [2, 0]".into(),
                "`mesh.divisions` = [2, 0]",
            ),
            (format!("{c}\nradius = 0.05\nheight = 0.1\norigin = [0.0, 0.0]"), "`mesh.origin` = [0.0, 0.0]"),
            (format!("{c}\nradius = 0.05\nheight = 0.1\nsize = [1.0]"), "`mesh.size`/`corners`/`file` are not allowed"),
            (
                "generator = \"box\"\nsize = [1.0, 1.0, 1.0]\ndivisions = [1, 1, 1]\nradius = 0.05".into(),
                "`mesh.radius`/`height`/`half` are only allowed",
            ),
        ] {
            let e = mesh_of(&lines).unwrap_err();
            assert!(e.contains(key), "{lines}: {e}");
        }
    }
}
