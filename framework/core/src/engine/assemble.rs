//! Evaluation of the discrete equations at a Newton iterate: stress updates, cell kernels,
//! loads, inertia, and scatter into the global residual and matrix.

use super::simulation::Simulation;
use super::stats::Phase;
use crate::fem::mixed_up::{MAX_POINT_DOFS, PointState, point_residual};
use crate::fem::stress_points::MAX_PATCH_NODES;
use crate::mesh::facet_normal;
use crate::model::Neumann;
use crate::plugin::StressPointInput;
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;
use std::time::Instant;

/// Local-matrix entries computed per parallel batch of stress points: bounds the memory of the
/// local matrices (8 bytes each, 13 MB) on large meshes.
const MATRIX_BATCH_ENTRIES: usize = 1_600_000;

/// Buffers of [`Simulation::assemble`], kept between calls so that no iteration allocates: the
/// local residuals (`MAX_POINT_DOFS` per point of a batch) and matrices (the system's
/// `local_stride` per point), and the gather's cursors.
#[derive(Debug, Clone, Default)]
pub(crate) struct AssemblyScratch {
    residuals: Vec<f64>,
    matrices: Vec<f64>,
    cursor: Vec<[usize; 2]>,
}

/// Lengthens `buffer` to at least `len` entries (the kernels overwrite what they use).
fn grow(buffer: &mut Vec<f64>, len: usize) {
    if buffer.len() < len {
        buffer.resize(len, 0.0);
    }
}

/// Whether `det f` means an inverted (or degenerate, or not finite) cell.
fn inverted(det_f: f64) -> bool {
    !(det_f.is_finite() && det_f > 0.0)
}

/// Why an evaluation failed; the engine cuts the step.
#[derive(Debug, Clone, PartialEq)]
pub enum EvaluationFailure {
    /// A cell or a smoothing domain turned inside out (`det f ≤ 0`).
    InvertedCell {
        /// Cell index (for a smoothed stress point: the first cell of its domain).
        cell: usize,
        /// `det f`.
        det_f: f64,
        /// Centroid of the cell at the start of the step.
        at: Vector3<f64>,
    },
    /// A material law rejected the update.
    Material {
        /// Cell index (for a smoothed stress point: the first cell of its domain).
        cell: usize,
        /// The law's reason.
        reason: String,
    },
}

impl std::fmt::Display for EvaluationFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::InvertedCell { cell, det_f, at } => {
                write!(f, "cell {cell} at ({:.4e}, {:.4e}, {:.4e}) inverted (det f = {det_f:e})", at.x, at.y, at.z)
            }
            Self::Material { cell, reason } => write!(f, "material update failed in cell {cell}: {reason}"),
        }
    }
}

/// The integrator's end-of-step kinematics, `dim` entries per node each.
pub(crate) struct Kinematics {
    /// `v_{n+1}`.
    pub velocity: Vec<f64>,
    /// `a_{n+1}`.
    pub acceleration: Vec<f64>,
    /// The acceleration of the inertia term, `a_int` (`a_{n+1-α}` for α-Bossak).
    pub inertia: Vec<f64>,
}

/// Per-step inputs of an evaluation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct StepContext {
    /// `t_{n+1}`.
    pub time: f64,
    /// `Δt`.
    pub dt: f64,
    /// `c_M` of the integrator (0 without inertia).
    pub mass_coefficient: f64,
}

impl Simulation {
    /// Incremental deformation gradient `f = I + Σ_a Δu_a ⊗ ∇_n N_a` of stress point `k` (sum over
    /// its patch nodes, with its cell or smoothed gradients).
    pub(crate) fn incremental_deformation_gradient(&self, k: usize) -> Matrix3<f64> {
        let per = self.dim() + 1;
        let gradients = &self.material.geometry[k].gradients_n;
        self.deformation_gradient_of(self.material.points.nodes(k), gradients, per)
    }

    fn deformation_gradient_of(&self, nodes: &[usize], gradients: &[Vector3<f64>], per: usize) -> Matrix3<f64> {
        let dim = per - 1;
        let mut f = Matrix3::identity();
        for (a, &n) in nodes.iter().enumerate() {
            let g = gradients[a];
            for i in 0..dim {
                let du = self.attempt.unknowns[n * per + i];
                for j in 0..dim {
                    f[(i, j)] += du * g[j];
                }
            }
        }
        f
    }

    /// With smoothed gradients a cell can turn inside out while the averaged `f` of its points
    /// stays regular; the cells' own `det f_e` are checked so that no accepted state holds an
    /// inverted cell.
    fn check_cells(&self) -> Result<(), EvaluationFailure> {
        let mesh = &self.model.mesh;
        let per = self.dim() + 1;
        // Empty with one point per cell: that check is the stress points' own.
        let det_f =
            |c: usize| self.deformation_gradient_of(mesh.cell(c), &self.material.cell_gradients[c], per).determinant();
        // The lowest inverted cell, whatever the number of threads.
        match (0..self.material.cell_gradients.len()).into_par_iter().find_first(|&c| inverted(det_f(c))) {
            Some(c) => Err(EvaluationFailure::InvertedCell { cell: c, det_f: det_f(c), at: self.cell_centroid(c) }),
            None => Ok(()),
        }
    }

    /// Centroid of cell `c` at the start of the step.
    fn cell_centroid(&self, c: usize) -> Vector3<f64> {
        let mesh = &self.model.mesh;
        let nodes = mesh.cell(c);
        nodes.iter().map(|&n| mesh.nodes[n]).sum::<Vector3<f64>>() / nodes.len() as f64
    }

    /// Stress updates of all points at the current unknowns.
    pub(crate) fn update_stresses(&mut self, ctx: StepContext, want_tangent: bool) -> Result<(), EvaluationFailure> {
        let start = Instant::now();
        let time_n = ctx.time - ctx.dt;
        self.check_cells()?;
        for b in 0..self.material.blocks.len() {
            let points = &self.material.block_points[b];
            self.material.inputs[b] = points
                .par_iter()
                .map(|&k| {
                    let deposited = self.deposition_time[k];
                    StressPointInput {
                        incremental_deformation_gradient: self.incremental_deformation_gradient(k),
                        dt: ctx.dt,
                        age_n: (time_n - deposited).max(0.0),
                        age: (ctx.time - deposited).max(0.0),
                    }
                })
                .collect();
            // The lowest inverted point of the block, whatever the number of threads.
            let det_f = |i: usize| self.material.inputs[b][i].incremental_deformation_gradient.determinant();
            if let Some(i) = (0..points.len()).into_par_iter().find_first(|&i| inverted(det_f(i))) {
                let cell = self.material.points.parts(points[i])[0].cell;
                return Err(EvaluationFailure::InvertedCell { cell, det_f: det_f(i), at: self.cell_centroid(cell) });
            }
            self.material.blocks[b]
                .update_all(&self.material.inputs[b], want_tangent, &mut self.material.responses[b])
                .map_err(|(i, e)| EvaluationFailure::Material {
                    cell: self.material.points.parts(self.material.block_points[b][i])[0].cell,
                    reason: e.reason,
                })?;
        }
        self.phase_times.add(Phase::StressUpdate, start);
        Ok(())
    }

    /// Residual `R = f_int + M a_int - f_ext` at every global dof and, with `want_tangent`, the
    /// effective matrix on the free equations (into `self.attempt.system.values`).
    ///
    /// With `pending` (prescribed increments `δ_c` not yet applied, per global dof, zero at free
    /// dofs) the free rows also receive `K_fc δ_c`: the residual linearised to the prescribed
    /// state, so that the first Newton correction carries the boundary motion into the interior
    /// instead of evaluating the material at a state where only the boundary has moved.
    pub(crate) fn assemble(
        &mut self,
        ctx: StepContext,
        residual: &mut [f64],
        want_tangent: bool,
        pending: Option<&[f64]>,
    ) {
        let start = Instant::now();
        let dim = self.dim();
        let per = dim + 1;
        residual.iter_mut().for_each(|r| *r = 0.0);
        let mut system = self.attempt.system.take().expect("linear system built before assembly");
        if want_tangent {
            system.values.iter_mut().for_each(|v| *v = 0.0);
        }
        let stabilize = self.model.formulation.pressure_stabilization;
        let pressure_law = self.pressure_law();
        let n_points = self.material.points.len();
        let stride = system.local_stride.max(1);
        let batch = (MATRIX_BATCH_ENTRIES / stride).clamp(1, n_points.max(1));
        let mut scratch = std::mem::take(&mut self.attempt.assembly);
        grow(&mut scratch.residuals, batch * MAX_POINT_DOFS);
        if want_tangent {
            grow(&mut scratch.matrices, batch * stride);
            system.gather.start(&mut scratch.cursor);
        }
        for first in (0..n_points).step_by(batch) {
            let count = batch.min(n_points - first);
            let this = &*self;
            let kernel = |(i, (res, mat)): (usize, (&mut [f64], Option<&mut [f64]>))| {
                let k = first + i;
                let b = this.material.points.block[k];
                let slot = this.material.slots[k];
                let response = &this.material.responses[b][slot];
                let f = this.material.inputs[b][slot].incremental_deformation_gradient;
                let det_f = f.determinant();
                let f_inv_t = f.try_inverse().expect("the stress update rejects det f <= 0").transpose();
                let geometry = &this.material.geometry[k];
                let nodes = this.material.points.nodes(k);
                let mut gradients = [Vector3::zeros(); MAX_PATCH_NODES];
                let mut pressure = [0.0; MAX_PATCH_NODES];
                let mut pressure_n = [0.0; MAX_PATCH_NODES];
                for (a, &n) in nodes.iter().enumerate() {
                    gradients[a] = f_inv_t * geometry.gradients_n[a];
                    pressure[a] = this.attempt.unknowns[n * per + dim];
                    pressure_n[a] = this.pressure[n];
                }
                let state = PointState {
                    dim,
                    gradients: &gradients[..nodes.len()],
                    geometry,
                    log_det_f: det_f.ln(),
                    kirchhoff_stress: &response.kirchhoff_stress,
                    tangent: &response.tangent,
                    pressure: &pressure[..nodes.len()],
                    pressure_n: &pressure_n[..nodes.len()],
                    bulk_modulus: response.moduli.bulk,
                    stabilization_modulus: stabilize.then_some(response.moduli.shear),
                    pressure_law,
                };
                point_residual(&state, res, mat);
            };
            let res_chunks = scratch.residuals[..count * MAX_POINT_DOFS].par_chunks_mut(MAX_POINT_DOFS);
            if want_tangent {
                let mat_chunks = scratch.matrices[..count * stride].par_chunks_mut(stride);
                res_chunks.zip(mat_chunks).enumerate().for_each(|(i, (r, m))| kernel((i, (r, Some(m)))));
            } else {
                res_chunks.enumerate().for_each(|(i, r)| kernel((i, (r, None))));
            }
            for i in 0..count {
                let nodes = self.material.points.nodes(first + i);
                let n_local = nodes.len() * per;
                let res = &scratch.residuals[i * MAX_POINT_DOFS..][..n_local];
                for (a, &n) in nodes.iter().enumerate() {
                    for j in 0..per {
                        residual[n * per + j] += res[a * per + j];
                    }
                }
                if want_tangent && let Some(pending) = pending {
                    let m = &scratch.matrices[i * stride..][..n_local * n_local];
                    let dof = |l: usize| nodes[l / per] * per + l % per;
                    // Rows of free and tied dofs (the tied ones are condensed below); columns
                    // with a pending increment: prescribed dofs, and tied dofs with prescribed
                    // masters.
                    for r in (0..n_local).filter(|&r| !system.prescribed[dof(r)]) {
                        for l in 0..n_local {
                            let col = dof(l);
                            if system.dofs.equation[col].is_none() && pending[col] != 0.0 {
                                residual[dof(r)] += m[r * n_local + l] * pending[col];
                            }
                        }
                    }
                }
            }
            if want_tangent {
                let points = (first, first + count);
                system.gather.add_batch(&mut system.values, &mut scratch.cursor, points, &scratch.matrices, stride);
            }
        }
        self.attempt.assembly = scratch;
        self.phase_times.add(Phase::Assemble, start);
        let start = Instant::now();
        self.add_body_and_inertia_forces(ctx, residual, &mut system, want_tangent);
        self.add_surface_loads(ctx.time, residual, &mut system, want_tangent);
        self.phase_times.add(Phase::Loads, start);
        let start = Instant::now();
        if let Some(cond) = &self.attempt.condensation {
            self.reactions.interface = cond
                .constraints
                .interface
                .iter()
                .map(|i| {
                    let mut force = Vector3::zeros();
                    for c in 0..dim {
                        force[c] = residual[i.node * per + c];
                    }
                    force
                })
                .collect();
            self.reactions.tied = cond.constraints.tied.iter().map(|t| (t.dof, residual[t.dof])).collect();
            cond.condense_residual(residual);
        } else {
            self.reactions.tied.clear();
        }
        self.attempt.system = Some(system);
        self.phase_times.add(Phase::Assemble, start);
    }

    /// Lumped (row-sum) mass per node, `m_a = Σ_k ρ_0 ∫_k N_a dV_0 = Σ_k ρ_0 V_0,k w_k,a` over the
    /// stress points (for one point per cell: `Σ_cells ρ_0 V_0 / (d+1)`).
    pub fn lumped_mass(&self) -> Vec<f64> {
        self.lumped_integral(|k| self.material.blocks[self.material.points.block[k]].density())
    }

    /// `Σ_k c_k V_0,k w_k,a` per node `a`: the row-sum lumped integral of a coefficient that is
    /// constant per stress point.
    pub(crate) fn lumped_integral(&self, coefficient: impl Fn(usize) -> f64) -> Vec<f64> {
        let mut out = vec![0.0; self.model.mesh.n_nodes()];
        for (k, g) in self.material.geometry.iter().enumerate() {
            let c = coefficient(k);
            for (a, &n) in self.material.points.nodes(k).iter().enumerate() {
                out[n] += c * g.reference_measure * g.pressure_weights[a];
            }
        }
        out
    }

    fn add_body_and_inertia_forces(
        &self,
        ctx: StepContext,
        residual: &mut [f64],
        system: &mut super::system::LinearSystem,
        want_tangent: bool,
    ) {
        let inertia = self.plugins.integrator.has_inertia();
        self.add_body_force(ctx.time, residual);
        if self.model.gravity.is_none() && !inertia {
            return;
        }
        let dim = self.dim();
        let per = dim + 1;
        let mass = self.lumped_mass();
        let n = self.model.mesh.n_nodes();
        let a_int = if inertia { self.end_of_step_kinematics(ctx.dt).inertia } else { vec![0.0; n * dim] };
        let g = self.gravity(ctx.time);
        for node in 0..n {
            for i in 0..dim {
                let dof = node * per + i;
                residual[dof] += mass[node] * (a_int[node * dim + i] - g[i]);
                if inertia && want_tangent {
                    system.add_diagonal(dof, ctx.mass_coefficient * mass[node], self.attempt.condensation.as_ref());
                }
            }
        }
    }

    /// Adds `−b V_a` to the displacement rows of every node: the programmatic body force `b` at
    /// `time` on the lumped volume.
    pub(crate) fn add_body_force(&self, time: f64, residual: &mut [f64]) {
        let Some(body_force) = &self.model.body_force else { return };
        let volume = self.lumped_integral(|_| 1.0);
        let per = self.dim() + 1;
        for (node, v) in volume.iter().enumerate() {
            let b = body_force(time, &self.initial_positions[node]);
            for i in 0..self.dim() {
                residual[node * per + i] -= b[i] * v;
            }
        }
    }

    /// Gravitational acceleration at `time` (zero without gravity).
    pub(crate) fn gravity(&self, time: f64) -> Vector3<f64> {
        self.model.gravity.unwrap_or_else(Vector3::zeros) * self.model.gravity_amplitude.at(time)
    }

    /// The displacement increments `Δu` of the current unknowns, `dim` per node.
    pub(crate) fn displacement_increments(&self) -> Vec<f64> {
        let dim = self.dim();
        let per = dim + 1;
        (0..self.model.mesh.n_nodes() * dim).map(|k| self.attempt.unknowns[(k / dim) * per + k % dim]).collect()
    }

    /// Velocity, acceleration and inertia acceleration at the end of a step of size `dt` that
    /// ends at the current unknowns (the integrator's correction, nothing committed).
    pub(crate) fn end_of_step_kinematics(&self, dt: f64) -> Kinematics {
        let du = self.displacement_increments();
        let n = du.len();
        let mut k = Kinematics { velocity: vec![0.0; n], acceleration: vec![0.0; n], inertia: vec![0.0; n] };
        self.plugins.integrator.correct(
            dt,
            &du,
            &self.velocity,
            &self.acceleration,
            &mut k.velocity,
            &mut k.acceleration,
            &mut k.inertia,
        );
        k
    }

    /// Adds the surface loads at `time` to `residual` (`−f_ext`) and, with `want_tangent`, the
    /// follower pressure's tangent to the matrix.
    pub(crate) fn add_surface_loads(
        &self,
        time: f64,
        residual: &mut [f64],
        system: &mut super::system::LinearSystem,
        want_tangent: bool,
    ) {
        let dim = self.dim();
        let per = dim + 1;
        let x: Vec<Vector3<f64>> = if self.model.neumann.iter().any(|l| matches!(l, Neumann::Pressure { .. })) {
            self.current_positions()
        } else {
            Vec::new()
        };
        for load in &self.model.neumann {
            match load {
                Neumann::Traction { facets, initial_measure, value, amplitude, .. } => {
                    let t = value * amplitude.at(time);
                    for f in 0..facets.len() {
                        let share = initial_measure[f] / dim as f64;
                        for &n in facets.facet(f) {
                            for i in 0..dim {
                                residual[n * per + i] -= t[i] * share;
                            }
                        }
                    }
                }
                Neumann::Pressure { facets, value, amplitude, .. } => {
                    // Nodal force -P N / c with N the area-weighted normal (|N| = length in 2D,
                    // twice the area in 3D), c = 2 in 2D (half the segment per node) and 6 in 3D.
                    let p = value * amplitude.at(time);
                    let share = if dim == 2 { 0.5 } else { 1.0 / 6.0 };
                    for f in 0..facets.len() {
                        let nodes = facets.facet(f);
                        let normal = facet_normal(dim, nodes, &x);
                        for &n in nodes {
                            for i in 0..dim {
                                residual[n * per + i] += p * share * normal[i];
                            }
                        }
                        if want_tangent {
                            let derivatives = normal_derivatives(dim, nodes, &x);
                            for &n in nodes {
                                for (k, &m) in nodes.iter().enumerate() {
                                    for i in 0..dim {
                                        for j in 0..dim {
                                            let (Some(r), Some(c)) =
                                                (system.dofs.equation[n * per + i], system.dofs.equation[m * per + j])
                                            else {
                                                continue;
                                            };
                                            if let Some(pos) = system.pattern.position(r, c) {
                                                system.values[pos] += p * share * derivatives[k][(i, j)];
                                            }
                                        }
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
    }

    /// Node positions at the current iterate, `x_n + Δu`.
    pub(crate) fn current_positions(&self) -> Vec<Vector3<f64>> {
        let dim = self.dim();
        let per = dim + 1;
        self.model
            .mesh
            .nodes
            .iter()
            .enumerate()
            .map(|(n, x)| {
                let mut y = *x;
                for i in 0..dim {
                    y[i] += self.attempt.unknowns[n * per + i];
                }
                y
            })
            .collect()
    }
}

/// `∂N/∂x_k` for each facet node `k`, with `N` the facet normal of [`facet_normal`]:
/// 2D `N = R(q - p)` with `R = [[0, 1], [-1, 0]]`; 3D `N = (q-p)×(r-p)`, so
/// `∂N/∂p = [r - q]×`, `∂N/∂q = [p - r]×`, `∂N/∂r = [q - p]×` (`[w]× v = w × v`).
fn normal_derivatives(dim: usize, nodes: &[usize], x: &[Vector3<f64>]) -> [Matrix3<f64>; 3] {
    let skew = |w: Vector3<f64>| Matrix3::new(0.0, -w.z, w.y, w.z, 0.0, -w.x, -w.y, w.x, 0.0);
    if dim == 2 {
        let r = Matrix3::new(0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        [-r, r, Matrix3::zeros()]
    } else {
        let (p, q, s) = (x[nodes[0]], x[nodes[1]], x[nodes[2]]);
        [skew(s - q), skew(p - s), skew(q - p)]
    }
}
