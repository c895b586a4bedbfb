//! One attempt at a step of size `h` from the committed state at `t_n`: the process increments
//! (`process.rs`) → the predictor → Newton (`newton.rs`); and the commit of the attempt the step
//! accepts.

use super::assemble::{AssemblyScratch, StepContext};
use super::condensation::Condensation;
use super::newton::{IterationNorms, NewtonFailure};
use super::process::ProcessIncrements;
use super::simulation::Simulation;
use super::stats::Phase;
use super::system::LinearSystem;
use nalgebra::Vector3;
use std::time::Instant;

/// The discrete problem of the current attempt.
#[derive(Default)]
pub(crate) struct AttemptState {
    /// Unknowns: `Δu` at displacement dofs, `p_{n+1}` at pressure dofs (the Newton iterate).
    pub unknowns: Vec<f64>,
    /// The tying constraint of the step (`None`: nothing tied).
    pub condensation: Option<Condensation>,
    /// The linear system of the step's connectivity and constraint.
    pub system: Option<LinearSystem>,
    /// Scratch buffers of the assembly.
    pub assembly: AssemblyScratch,
}

/// A converged attempt, before the step's checks (contact passes, energy bound) accept it.
#[derive(Debug, Clone)]
pub(crate) struct Converged {
    /// Newton iterates.
    pub iterations: Vec<IterationNorms>,
    /// The inlet row's relative advance over the attempt, m ([`ProcessIncrements::inlet_advance`](super::process::ProcessIncrements::inlet_advance)).
    pub inlet_advance: f64,
}

/// What an attempt starts from.
struct Prediction {
    /// Predicted unknowns: `Δu` of the integrator's predictor at the displacement dofs, the
    /// committed pressure at the pressure dofs.
    unknowns: Vec<f64>,
    /// Prescribed increments per global dof that Newton's first correction applies.
    pending: Vec<f64>,
}

impl Simulation {
    /// One attempt at step size `h` from the committed state; on error nothing is committed.
    pub(crate) fn attempt(&mut self, h: f64) -> Result<Converged, NewtonFailure> {
        let time = self.time + h;
        let start = Instant::now();
        let process = self.process_increments(time).map_err(NewtonFailure::Process)?;
        let prediction = self.predict(time, h, &process);
        self.attempt.unknowns = prediction.unknowns;
        self.phase_times.add(Phase::Predict, start);
        let ctx = StepContext { time, dt: h, mass_coefficient: self.plugins.integrator.mass_coefficient(h) };
        let report = self.newton(ctx, prediction.pending)?;
        Ok(Converged { iterations: report.iterations, inlet_advance: process.inlet_advance })
    }

    /// Sets the unknowns to the committed state: `Δu = 0` and the committed pressure.
    pub(crate) fn set_committed_unknowns(&mut self) {
        let per = self.dim() + 1;
        let mut unknowns = vec![0.0; self.model.mesh.n_nodes() * per];
        for (node, p) in self.pressure.iter().enumerate() {
            unknowns[node * per + per - 1] = *p;
        }
        self.attempt.unknowns = unknowns;
    }

    /// The start of an attempt ending at `time`: the integrator's predictor for the free
    /// displacement dofs and the committed pressure, and the prescribed increments (the
    /// `process`'s increments and row constants, the Dirichlet conditions) kept pending for the
    /// first Newton correction (see [`Simulation::assemble`]).
    fn predict(&mut self, time: f64, h: f64, process: &ProcessIncrements) -> Prediction {
        let dim = self.dim();
        let per = dim + 1;
        let n = self.model.mesh.n_nodes();
        let mut du = vec![0.0; n * dim];
        self.plugins.integrator.predict(h, &self.velocity, &self.acceleration, &mut du);
        let mut unknowns = vec![0.0; n * per];
        for node in 0..n {
            for i in 0..dim {
                unknowns[node * per + i] = du[node * dim + i];
            }
            unknowns[node * per + dim] = self.pressure[node];
        }
        let mut pending = vec![0.0; n * per];
        for &(dof, increment) in process.dofs.iter().chain(&process.offsets) {
            pending[dof] = increment;
        }
        for d in &self.model.dirichlet {
            for &node in &d.nodes {
                pending[node * per + d.component] = self.prescribed_increment(&d.value, node, d.component, time, h);
            }
        }
        if let Some(cond) = &self.attempt.condensation {
            cond.expand_unknowns(&mut unknowns);
            cond.tied_pending(&mut pending);
        }
        Prediction { unknowns, pending }
    }

    /// Accepts the converged attempt of size `h`: moves the nodes, updates kinematics, pressure,
    /// volume ratios and the material states, and adds the measure the inlet extruded, `A · δ`
    /// (`inlet_advance`, [`ProcessIncrements::inlet_advance`](super::process::ProcessIncrements::inlet_advance)), to the measure balance.
    pub(crate) fn commit(&mut self, h: f64, inlet_advance: f64) {
        let start = Instant::now();
        let dim = self.dim();
        let per = dim + 1;
        let n = self.model.mesh.n_nodes();
        let du = self.displacement_increments();
        let kinematics = self.end_of_step_kinematics(h);
        self.velocity = kinematics.velocity;
        self.acceleration = kinematics.acceleration;
        for node in 0..n {
            let mut d = Vector3::zeros();
            for i in 0..dim {
                d[i] = du[node * dim + i];
            }
            self.model.mesh.nodes[node] += d;
            self.displacement[node] += d;
            self.pressure[node] = self.attempt.unknowns[node * per + dim];
        }
        for block in &mut self.material.blocks {
            block.commit();
        }
        self.commit_volume_state();
        if let Some(inlet) = &self.model.process.inlet {
            self.measure_balance.extruded += inlet.area * inlet_advance;
        }
        self.plugins.integrator.accept();
        self.time += h;
        self.step += 1;
        self.phase_times.add(Phase::Commit, start);
    }
}
