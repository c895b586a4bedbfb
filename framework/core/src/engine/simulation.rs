//! The simulation state and its construction from a [`Model`].

use super::bodies::PfemBody;
use super::settings::NewtonSettings;
use super::stats::{PhaseTimes, RunCounters};
use crate::fem::mixed_up::PressureLaw;
use crate::fem::stress_points::{PointGeometry, StressPoints};
use crate::model::{Model, Prescribed};
use crate::plugin::LinearSolver;
use crate::plugin::{MaterialBlock, PointResponse, StressPointInput, TimeIntegrator, Tying};
use crate::tensor::Tangent6;
use nalgebra::{Matrix3, Vector3};

/// The plugins a simulation runs, chosen by the scene (absent = the effect is off and costs
/// nothing).
pub struct Plugins {
    /// Time integrator.
    pub integrator: Box<dyn TimeIntegrator>,
    /// Linear solver.
    pub linear_solver: Box<dyn LinearSolver>,
    /// The PFEM bodies, each remeshed by its own remesher (effect `remeshing`; empty: the mesh
    /// keeps its connectivity).
    pub bodies: Vec<PfemBody>,
    /// The tying pairs (effect `tying`; empty: nothing tied), built in this order every step and
    /// combined into one constraint (engine/constraints.rs); `contact_pair` numbers them.
    pub tying: Vec<Box<dyn Tying>>,
}

impl Plugins {
    /// Whether the mesh is remeshed (PFEM).
    pub fn remeshing(&self) -> bool {
        !self.bodies.is_empty()
    }
}

/// The contact traction at one tied target node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InterfaceTraction {
    /// Target node.
    pub node: usize,
    /// Tied pair of the plugin.
    pub pair: usize,
    /// Lumped target area `D_aa` of the node.
    pub area: f64,
    /// Outward unit normal of the target surface.
    pub normal: Vector3<f64>,
    /// Traction vector exerted by the source body, Pa.
    pub traction: Vector3<f64>,
    /// Normal component `t·n` (compression < 0), Pa.
    pub normal_traction: f64,
    /// Tangential part `t - (t·n) n`, Pa.
    pub tangential_traction: Vector3<f64>,
}

/// A running simulation: the model, the plugins, the kinematic and material state.
pub struct Simulation {
    /// The model (its mesh holds the current node positions `x_n` of the last accepted step).
    pub model: Model,
    /// The plugins.
    pub plugins: Plugins,
    /// Newton and step-cut settings.
    pub settings: NewtonSettings,
    /// Time of the last accepted step.
    pub time: f64,
    /// Number of accepted steps.
    pub step: usize,
    /// Initial positions `X` of the nodes.
    pub initial_positions: Vec<Vector3<f64>>,
    /// Total displacement `x_n - X` of every node.
    pub displacement: Vec<Vector3<f64>>,
    /// Nodal velocity, `dim` per node.
    pub velocity: Vec<f64>,
    /// Nodal acceleration, `dim` per node.
    pub acceleration: Vec<f64>,
    /// Nodal pressure (Kirchhoff mean stress) at the last accepted step.
    pub pressure: Vec<f64>,
    /// Total volume ratio `J_n` of every stress point.
    pub jacobian: Vec<f64>,
    /// Time at which the material of every stress point was deposited (its age is
    /// `t - deposition_time`).
    pub deposition_time: Vec<f64>,
    /// Accumulated wall time per phase.
    pub phase_times: PhaseTimes,
    /// Counters.
    pub counters: RunCounters,
    /// The first cuts of the run with their reasons (at most 1000).
    pub cut_log: Vec<super::step::CutRecord>,
    /// The stress points and the material blocks that evaluate them.
    pub(crate) material: MaterialPoints,
    /// The unknowns, constraint and linear system of the current attempt.
    pub(crate) attempt: super::attempt::AttemptState,
    pub(crate) scales: Scales,
    /// The forces of the supports and of the tied interfaces at the last converged iterate.
    pub(crate) reactions: Reactions,
    /// Element activation (effect `activation`): the whole structure and its active part.
    pub(crate) activation: Option<super::activation::ActivationState>,
    /// The first failure of the structure detected (activation runs).
    pub failure: Option<super::failure::FailureEvent>,
    /// Contact with the rigid obstacles.
    pub(crate) contact: super::contact::ContactState,
    /// The PFEM body of every mesh block (index into `plugins.bodies`; empty without remeshing).
    pub(crate) block_body: Vec<usize>,
    /// Domain measure bookkeeping (inlet, remeshing).
    pub measure_balance: super::balance::MeasureBalance,
    /// Kinetic energy and work over the accepted steps (dynamic runs, engine/energy.rs).
    pub(crate) energy: super::energy::EnergyBalance,
    /// What the structure monitor measured at the last accepted step (activation runs).
    pub structure: super::failure::StructureState,
}

/// The stress points of the current connectivity and the material blocks that evaluate them.
pub(crate) struct MaterialPoints {
    /// Stress points (cells or smoothing domains).
    pub points: StressPoints,
    /// One material block per mesh block.
    pub blocks: Vec<Box<dyn MaterialBlock>>,
    /// Stress points of every block, in the order of the block's states.
    pub block_points: Vec<Vec<usize>>,
    /// Position of every stress point in its block.
    pub slots: Vec<usize>,
    /// Per block: the kinematic input of every point at the current iterate, and the response.
    pub inputs: Vec<Vec<StressPointInput>>,
    pub responses: Vec<Vec<PointResponse>>,
    /// Start-of-step geometry of every stress point.
    pub geometry: Vec<PointGeometry>,
    /// Start-of-step `∇_n N_a` of every cell, kept only with smoothed gradients (for the check
    /// that no cell folds inside a smoothing domain); empty otherwise.
    pub cell_gradients: Vec<[Vector3<f64>; 4]>,
}

/// The forces the supports and the tied interfaces exert, from the residual of the last
/// converged iterate.
#[derive(Debug, Clone, Default)]
pub(crate) struct Reactions {
    /// `R = f_int − f_ext` at every dof (before condensation); at prescribed dofs it is the force
    /// the supports exert on the body.
    pub supports: Vec<f64>,
    /// Force that the source body exerts on each interface node of the constraint
    /// (`constraints.interface` order): the target body's residual `R_a` at the node before
    /// condensation.
    pub interface: Vec<Vector3<f64>>,
    /// `(dof, R)` of every tied dof (`constraints.tied` order, sorted by dof): its residual before
    /// condensation (for a tied contact, `R_k = λ n_k`).
    pub tied: Vec<(usize, f64)>,
}

impl Reactions {
    /// The residual of tied dof `dof` before condensation at the last converged iterate (0 if
    /// it was not tied).
    pub fn tied_residual(&self, dof: usize) -> f64 {
        self.tied.binary_search_by_key(&dof, |t| t.0).map_or(0.0, |i| self.tied[i].1)
    }
}

/// Characteristic scales of the model, for the absolute convergence floors.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Scales {
    pub length: f64,
    pub force: f64,
    pub pressure: f64,
    pub volume: f64,
}

impl Simulation {
    /// Sets up a simulation at `t = 0` with stress-free material everywhere.
    pub fn new(model: Model, plugins: Plugins, settings: NewtonSettings) -> Result<Self, String> {
        model.mesh.validate()?;
        if model.materials.len() != model.mesh.block_names.len() {
            return Err(format!(
                "{} materials for {} mesh blocks",
                model.materials.len(),
                model.mesh.block_names.len()
            ));
        }
        let mut model = model;
        let activation = match model.activation.clone() {
            Some(schedule) => {
                let state = super::activation::ActivationState::new(model.mesh.clone(), schedule, 0.0)
                    .map_err(|e| format!("element activation: {e}"))?;
                model.mesh = state.active_mesh(&model.mesh.nodes, model.mesh.topology_version);
                Some(state)
            }
            None => None,
        };
        let dim = model.mesh.dim;
        for o in &model.process.obstacles {
            o.validate(dim)?;
        }
        if let Some(inlet) = &model.process.inlet {
            inlet.validate()?;
            if !model.mesh.node_sets.contains_key(&inlet.set) {
                return Err(format!(
                    "the inlet row: no node set `{}`; the mesh has: {}",
                    inlet.set,
                    model.mesh.set_names().join(", ")
                ));
            }
            if inlet.block >= model.mesh.block_names.len() {
                return Err(format!("the inlet's block {} does not exist", inlet.block));
            }
        }
        let n_nodes = model.mesh.n_nodes();
        let points = StressPoints::new(&model.mesh, model.formulation.gradient);
        let n_points = points.len();
        for d in &model.dirichlet {
            if d.component >= dim {
                return Err(format!("Dirichlet condition on `{}`: component {} in a {dim}D mesh", d.set, d.component));
            }
        }
        let mut sim = Self {
            time: 0.0,
            step: 0,
            initial_positions: model.mesh.nodes.clone(),
            displacement: vec![Vector3::zeros(); n_nodes],
            velocity: vec![0.0; n_nodes * dim],
            acceleration: vec![0.0; n_nodes * dim],
            pressure: vec![0.0; n_nodes],
            jacobian: vec![1.0; n_points],
            deposition_time: vec![0.0; n_points],
            phase_times: PhaseTimes::default(),
            counters: RunCounters::default(),
            cut_log: Vec::new(),
            material: MaterialPoints {
                points,
                blocks: Vec::new(),
                block_points: Vec::new(),
                slots: Vec::new(),
                inputs: Vec::new(),
                responses: Vec::new(),
                geometry: Vec::new(),
                cell_gradients: Vec::new(),
            },
            attempt: Default::default(),
            reactions: Reactions::default(),
            scales: Scales { length: 1.0, force: 1.0, pressure: 1.0, volume: 1.0 },
            activation,
            failure: None,
            structure: Default::default(),
            contact: super::contact::ContactState::new(model.process.obstacles.len()),
            block_body: Vec::new(),
            measure_balance: Default::default(),
            energy: Default::default(),
            model,
            plugins,
            settings,
        };
        sim.rebuild_blocks(None)?;
        if let Some(state) = &sim.activation {
            sim.deposition_time =
                (0..sim.material.points.len()).map(|k| state.time(sim.material.points.parts(k)[0].cell)).collect();
        }
        sim.scales = sim.compute_scales();
        sim.measure_balance.initial = sim.model.mesh.total_measure(&sim.model.mesh.nodes);
        if sim.plugins.remeshing() {
            sim.block_body = super::bodies::block_bodies(&sim.plugins.bodies, &sim.model.mesh)?;
            sim.drop_unused_sets();
            super::bodies::refresh_surfaces(&mut sim.model.mesh, &sim.plugins.bodies, &sim.block_body);
        }
        Ok(sim)
    }

    /// Spatial dimension.
    pub fn dim(&self) -> usize {
        self.model.mesh.dim
    }

    /// Groups the stress points by block and (re)creates the material blocks. With `source`, new
    /// point `k` takes the committed state of old point `source[k]` (remeshing; `self.material.points` is
    /// already the new layout, `block_points`/`point_slot` still the old one).
    pub(crate) fn rebuild_blocks(&mut self, source: Option<&[Option<usize>]>) -> Result<(), String> {
        let n_blocks = self.model.mesh.block_names.len();
        let mut block_points = vec![Vec::new(); n_blocks];
        let mut point_slot = vec![0; self.material.points.len()];
        for (k, &b) in self.material.points.block.iter().enumerate() {
            point_slot[k] = block_points[b].len();
            block_points[b].push(k);
        }
        match source {
            None => {
                self.material.blocks =
                    (0..n_blocks).map(|b| self.model.materials[b].new_block(block_points[b].len())).collect();
            }
            Some(source) => {
                for (b, points) in block_points.iter().enumerate() {
                    let map: Vec<Option<usize>> = points
                        .iter()
                        .map(|&k| {
                            source[k]
                                .filter(|&old| self.old_block_of(old) == Some(b))
                                .map(|old| self.material.slots[old])
                        })
                        .collect();
                    self.material.blocks[b].remap(&map);
                }
            }
        }
        let zero = PointResponse {
            kirchhoff_stress: Matrix3::zeros(),
            tangent: Tangent6::zeros(),
            moduli: crate::plugin::Moduli { bulk: 1.0, shear: 1.0 },
        };
        let input =
            StressPointInput { incremental_deformation_gradient: Matrix3::identity(), dt: 0.0, age_n: 0.0, age: 0.0 };
        self.material.inputs = block_points.iter().map(|c| vec![input; c.len()]).collect();
        self.material.responses = block_points.iter().map(|c| vec![zero; c.len()]).collect();
        self.material.block_points = block_points;
        self.material.slots = point_slot;
        Ok(())
    }

    /// Block of an old stress point (before `block_points` is replaced).
    fn old_block_of(&self, old_point: usize) -> Option<usize> {
        self.material
            .block_points
            .iter()
            .position(|points| points.get(self.material.slots[old_point]) == Some(&old_point))
    }

    fn compute_scales(&self) -> Scales {
        let mesh = &self.model.mesh;
        let (lo, hi) = mesh
            .nodes
            .iter()
            .fold((Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY)), |(lo, hi), x| {
                (lo.inf(x), hi.sup(x))
            });
        let length = (hi - lo).norm().max(f64::MIN_POSITIVE);
        let shear = self
            .material
            .blocks
            .iter()
            .filter(|b| !b.is_empty())
            .map(|b| b.moduli(0, 0.0).shear)
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        let dim = mesh.dim as i32;
        Scales { length, force: shear * length.powi(dim - 1), pressure: shear, volume: length.powi(dim) }
    }

    /// The pressure law of the mixed kernel: total on a remeshed domain, incremental on a
    /// Lagrangian mesh (fem/mixed_up.rs).
    pub(crate) fn pressure_law(&self) -> PressureLaw {
        if self.plugins.remeshing() { PressureLaw::Total } else { PressureLaw::Incremental }
    }

    /// Recomputes the start-of-step geometry of every stress point from the current node
    /// positions; under the total pressure law with the reference gradients of the start-of-step
    /// pressure `p_n` (the lagged projection of the consistent stabilisation, fem/mixed_up.rs).
    pub(crate) fn update_geometry(&mut self) -> Result<(), String> {
        let mesh = &self.model.mesh;
        let stabilized = self.model.formulation.pressure_stabilization && self.pressure_law() == PressureLaw::Total;
        let reference = if stabilized {
            Some(crate::fem::pressure_projection::reference_gradients(mesh, &mesh.nodes, &self.pressure)?)
        } else {
            None
        };
        self.material.geometry = (0..self.material.points.len())
            .map(|k| self.material.points.geometry(k, mesh, &mesh.nodes, self.jacobian[k], reference.as_deref()))
            .collect::<Result<_, _>>()?;
        self.material.cell_gradients = if self.material.points.kind == crate::fem::stress_points::GradientKind::Smoothed
        {
            (0..mesh.n_cells())
                .map(|c| {
                    let mut x = [Vector3::zeros(); 4];
                    for (m, &n) in mesh.cell(c).iter().enumerate() {
                        x[m] = mesh.nodes[n];
                    }
                    crate::fem::simplex::shape_gradients(mesh.dim, &x[..mesh.dim + 1])
                        .map(|(g, _)| g)
                        .ok_or_else(|| format!("cell {c} is degenerate"))
                })
                .collect::<Result<_, _>>()?
        } else {
            Vec::new()
        };
        Ok(())
    }

    /// Flags of the dofs without an unknown: those with a Dirichlet condition (of the model, or of
    /// the process in this step: contact and inlet), and every dof of a node that no cell uses
    /// (inactive material, a particle that left the domain), which stays where it is.
    pub(crate) fn constrained_dofs(&self) -> Vec<bool> {
        let per = self.dim() + 1;
        let mesh = &self.model.mesh;
        let mut flags = vec![false; mesh.n_nodes() * per];
        for d in &self.model.dirichlet {
            for &n in &d.nodes {
                flags[n * per + d.component] = true;
            }
        }
        let mut used = vec![false; mesh.n_nodes()];
        for &n in &mesh.cells {
            used[n] = true;
        }
        for (n, _) in used.iter().enumerate().filter(|(_, u)| !**u) {
            flags[n * per..(n + 1) * per].iter_mut().for_each(|f| *f = true);
        }
        for dof in self.process_dofs() {
            flags[dof] = true;
        }
        flags
    }

    /// Total displacement prescribed at `t` for node `node` (`None` for a velocity condition).
    pub(crate) fn prescribed_increment(
        &self,
        value: &Prescribed,
        node: usize,
        component: usize,
        t: f64,
        dt: f64,
    ) -> f64 {
        match value {
            Prescribed::Displacement { value, amplitude } => {
                value * amplitude.at(t) - self.displacement[node][component]
            }
            Prescribed::Velocity { value, amplitude } => value * amplitude.at(t) * dt,
            Prescribed::Field(f) => f(t, &self.initial_positions[node]) - self.displacement[node][component],
        }
    }

    /// Cauchy stress `σ = (dev τ + p̄ I)/J` of every stress point at the last accepted step.
    pub fn stress_point_cauchy_stress(&self) -> Vec<Matrix3<f64>> {
        let w = |k: usize| {
            let nodes = self.material.points.nodes(k);
            let p: Vec<f64> = nodes.iter().map(|&n| self.pressure[n]).collect();
            // The start-of-step weights of the next step are the end-of-step weights of this one.
            let weights =
                self.material.points.geometry(k, &self.model.mesh, &self.model.mesh.nodes, self.jacobian[k], None);
            let g = weights.expect("a committed state has no inverted cell (the stress update rejects det f <= 0)");
            crate::fem::mixed_up::mean_pressure(&g.pressure_weights[..nodes.len()], &p)
        };
        (0..self.material.points.len())
            .map(|k| {
                let tau =
                    self.material.responses[self.material.points.block[k]][self.material.slots[k]].kirchhoff_stress;
                crate::fem::mixed_up::mixed_kirchhoff(&tau, w(k)) / self.jacobian[k]
            })
            .collect()
    }

    /// Cauchy stress of every cell: the volume average of its stress points' stresses.
    pub fn cauchy_stress(&self) -> Vec<Matrix3<f64>> {
        let flat: Vec<f64> =
            self.stress_point_cauchy_stress().iter().flat_map(|s| s.iter().copied().collect::<Vec<_>>()).collect();
        self.material.points.cell_average(&flat, 9).chunks(9).map(Matrix3::from_column_slice).collect()
    }

    /// The contact tractions on the tied interfaces at the last accepted step (empty when nothing
    /// is tied): `t_a = f_a / D_aa`, the force the source body exerts on target node `a` per unit
    /// lumped target area; compressive contact has `t·n < 0` (`n` the target's outward normal).
    pub fn interface_tractions(&self) -> Vec<InterfaceTraction> {
        let Some(cond) = &self.attempt.condensation else { return Vec::new() };
        cond.constraints
            .interface
            .iter()
            .zip(&self.reactions.interface)
            .filter(|(i, _)| i.weight > 0.0)
            .map(|(i, f)| {
                let traction = f / i.weight;
                let normal = traction.dot(&i.normal);
                InterfaceTraction {
                    node: i.node,
                    pair: i.pair,
                    area: i.weight,
                    normal: i.normal,
                    traction,
                    normal_traction: normal,
                    tangential_traction: traction - i.normal * normal,
                }
            })
            .collect()
    }

    /// The reaction of every node at the last accepted step: the force its Dirichlet conditions
    /// exert on the body (`R = f_int − f_ext` at the prescribed components, zero elsewhere and
    /// before the first step).
    pub fn reactions(&self) -> Vec<Vector3<f64>> {
        let dim = self.dim();
        let per = dim + 1;
        let mut out = vec![Vector3::zeros(); self.model.mesh.n_nodes()];
        if self.reactions.supports.len() != out.len() * per {
            return out;
        }
        for d in &self.model.dirichlet {
            for &n in &d.nodes {
                out[n][d.component] = self.reactions.supports[n * per + d.component];
            }
        }
        out
    }

    /// The PFEM body of every cell and of every node (index into `plugins.bodies`), when the
    /// scene names its bodies (`remeshing.bodies`); `None` otherwise.
    pub fn bodies_of_cells_and_nodes(&self) -> Option<(Vec<usize>, Vec<usize>)> {
        self.plugins.bodies.first()?.name.as_ref()?;
        let mesh = &self.model.mesh;
        let cells: Vec<usize> = mesh.cell_block.iter().map(|&b| self.block_body[b]).collect();
        let mut nodes = vec![0; mesh.n_nodes()];
        for (c, &body) in cells.iter().enumerate() {
            mesh.cell(c).iter().for_each(|&n| nodes[n] = body);
        }
        Some((cells, nodes))
    }

    /// Whether the model activates its cells along the nozzle path.
    pub fn has_activation(&self) -> bool {
        self.activation.is_some()
    }

    /// With element activation, how many of the lowest layers the structure monitor reports.
    pub fn monitored_layers(&self) -> Option<usize> {
        self.activation.as_ref().map(|s| s.schedule.failure.monitored_layers)
    }

    /// Layer and activation time of every cell of the current (active) mesh; `None` without
    /// element activation.
    pub fn cell_layers(&self) -> Option<(Vec<usize>, Vec<f64>)> {
        let state = self.activation.as_ref()?;
        let n = self.model.mesh.n_cells();
        Some(((0..n).map(|c| state.layer(c)).collect(), (0..n).map(|c| state.time(c)).collect()))
    }

    /// Material blocks (for output of state fields).
    pub fn material_blocks(&self) -> &[Box<dyn MaterialBlock>] {
        &self.material.blocks
    }

    /// The stress points of the current connectivity.
    pub fn stress_points(&self) -> &StressPoints {
        &self.material.points
    }

    /// Position of stress point `k` in its block's states.
    pub fn point_slot(&self, k: usize) -> usize {
        self.material.slots[k]
    }

    /// Number of equations of the current linear system (0 before the first step).
    pub fn n_equations(&self) -> usize {
        self.attempt
            .system
            .as_ref()
            .map_or_else(|| self.constrained_dofs().iter().filter(|c| !**c).count(), |s| s.dofs.n_equations)
    }

    /// The force `R = f_int − f_ext` at the displacement dofs of `node` at the last accepted step
    /// (before condensation): at a prescribed dof (a support, a contact with an obstacle, the
    /// inlet row) the force that constraint exerts on the body, N (N/m in 2D); at a free dof the
    /// Newton residual (≈ 0). Zero before the first step.
    pub fn support_force(&self, node: usize) -> Vector3<f64> {
        let per = self.dim() + 1;
        let mut f = Vector3::zeros();
        if self.reactions.supports.len() != self.model.mesh.n_nodes() * per {
            return f;
        }
        if let Some(r) = self.reactions.supports.get(node * per..node * per + self.dim()) {
            f.as_mut_slice()[..r.len()].copy_from_slice(r);
        }
        f
    }
}
