//! One time step: activate (`activation.rs`) → start a layer (`layers.rs`) → extrude (`inlet.rs`) → remesh if due
//! (`remesh.rs`) → detect contact (`contact.rs`) → tying constraint → geometry and pattern →
//! predict → Newton → (re-solve while nodes went through an obstacle) → energy bound
//! (`energy.rs`) → commit, or cut the step and retry from predict.

use super::assemble::StepContext;
use super::condensation::Condensation;
use super::failure::LimitPointEvidence;
use super::newton::{IterationNorms, NewtonFailure};
use super::simulation::Simulation;
use super::stats::Phase;
use super::system::LinearSystem;
use crate::plugin::RemeshReport;
use nalgebra::Vector3;
use serde::Serialize;
use std::time::Instant;

/// What an accepted step did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepReport {
    /// Step number (1-based).
    pub step: usize,
    /// Time `t_{n+1}`.
    pub time: f64,
    /// Step size actually taken.
    pub dt: f64,
    /// Cuts before this step was accepted.
    pub cuts: usize,
    /// The rejected attempts of this step: `(step size, reason)`.
    pub cut_reasons: Vec<(f64, String)>,
    /// The kind of failure the rejected attempts would make of the step ([`decisive`]); `None`
    /// without cuts.
    #[serde(skip)]
    pub cut_kind: Option<StepFailureKind>,
    /// Newton iterates of the accepted attempt.
    pub iterations: Vec<IterationNorms>,
    /// Remesh report, if the step remeshed.
    pub remesh: Option<RemeshReport>,
    /// The layers this step started (layered prints, engine/layers.rs).
    pub layers_started: Vec<super::layers::LayerStart>,
}

impl StepReport {
    /// Linear solves of the accepted attempt.
    pub fn newton_iterations(&self) -> usize {
        self.iterations.len().saturating_sub(1)
    }
    /// Final residual norm (momentum).
    pub fn residual(&self) -> f64 {
        self.iterations.last().map_or(0.0, |i| i.residual_u)
    }
}

/// Most cuts kept in [`Simulation::cut_log`] (the count in the counters is complete).
const CUT_LOG_CAPACITY: usize = 1000;

/// One rejected attempt: the step it belonged to, the time it started from, its size and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CutRecord {
    /// Number of the step being attempted.
    pub step: usize,
    /// Time the attempt started from.
    pub time: f64,
    /// Step size of the attempt.
    pub dt: f64,
    /// Why it was rejected.
    pub reason: String,
}

/// What kind of failure ended a step: the step could not be set up, a process function failed,
/// the linear solver failed, an attempt converged to a state with energy the loads did not
/// supply, or no attempt found an equilibrium. Only the last can be a limit point of a printed
/// structure, and only with [`LimitPointEvidence`]; the others are numerical failures whatever
/// the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepFailureKind {
    /// Activation, extrusion, remeshing, contact detection, the tying constraint, the geometry,
    /// the symbolic analysis or the structure monitor failed: not a matter of step size.
    SetUp,
    /// A process function (nozzle path, inlet rate, obstacle motion; a script) failed, or nodes
    /// kept going through an obstacle.
    Process,
    /// The linear solver failed (singular matrix, factorization error) in an attempt.
    LinearSolver,
    /// An attempt converged, but to more kinetic energy than the bound of engine/energy.rs
    /// allows (twice the energy supplied): the state has blown up.
    EnergyGrowth,
    /// Every attempt failed without a solver or process error: cells inverted, the material
    /// failed, Newton diverged or reached its cap, or the accepted step collapsed.
    NoEquilibrium,
}

impl StepFailureKind {
    /// How the failure is named in messages (and so in `summary.json`'s `failure`).
    pub fn name(self) -> &'static str {
        match self {
            Self::SetUp => "set-up error",
            Self::Process => "process (script) error",
            Self::LinearSolver => "linear-solver error",
            Self::EnergyGrowth => "kinetic energy the loads did not supply",
            Self::NoEquilibrium => "no convergence",
        }
    }

    /// The kind of failure an attempt's `failure` makes of a step.
    fn of(failure: &NewtonFailure) -> Self {
        match failure {
            NewtonFailure::Process(_) => Self::Process,
            NewtonFailure::LinearSolver(_) => Self::LinearSolver,
            NewtonFailure::EnergyGrowth { .. } => Self::EnergyGrowth,
            NewtonFailure::Evaluation(_)
            | NewtonFailure::NotFinite
            | NewtonFailure::Diverged { .. }
            | NewtonFailure::IterationCap { .. } => Self::NoEquilibrium,
        }
    }
}

/// The attempt failure that names a failed step: the first process error, else the first
/// linear-solver error (the diagnosis is then not a mechanical one, whatever the other attempts
/// did), else the last failure (an energy growth is always the last: it is not cut).
fn decisive(failures: &[NewtonFailure]) -> &NewtonFailure {
    let first_of = |kind| failures.iter().find(|f| StepFailureKind::of(f) == kind);
    first_of(StepFailureKind::Process)
        .or_else(|| first_of(StepFailureKind::LinearSolver))
        .unwrap_or_else(|| failures.last().expect("a failed step has attempts"))
}

/// What a step started from, to set a cut attempt up again and to restore a failed step.
struct StepStart {
    /// Active cells at the start of the step (element activation).
    active_cells: usize,
    /// Contact set at the start of the step, in the node numbering of the step's attempts (after
    /// its remesh).
    contacts: Vec<super::contact::Contact>,
    /// Nodes released from contact at the last accepted step.
    released: Vec<usize>,
    /// Whether the step remeshed (then cells activated in it cannot be deactivated).
    remeshed: bool,
}

/// The run cannot continue: every retry failed.
#[derive(Debug, Clone, PartialEq)]
pub struct StepFailure {
    /// What kind of failure.
    pub kind: StepFailureKind,
    /// Time of the last accepted step.
    pub time: f64,
    /// Smallest step tried.
    pub dt: f64,
    /// The failure of every attempt, largest step first.
    pub attempts: Vec<(f64, String)>,
    /// What to try next.
    pub advice: String,
    /// With element activation and [`StepFailureKind::NoEquilibrium`]: the evidence that the
    /// structure is at a limit point, if there is any (then the time loop records a
    /// `limit_point` failure of the structure instead of stopping with an error).
    pub evidence: Option<LimitPointEvidence>,
}

impl StepFailure {
    /// Sets the limit-point evidence of a printed structure's failure; without evidence the
    /// advice says so (the failure is then a numerical one).
    pub(crate) fn set_evidence(&mut self, evidence: Option<LimitPointEvidence>) {
        if evidence.is_none() {
            self.advice.push_str(
                "\nno evidence of a limit point of the structure (the last tangent is positive definite or unknown, \
                 the displacement rate did not grow over the last accepted steps): a numerical failure, see \
                 docs/architecture.md, Failure handling",
            );
        }
        self.evidence = evidence;
    }
}

impl std::fmt::Display for StepFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "numerical failure ({}): the step from t = {:e} s failed after {} attempts:",
            self.kind.name(),
            self.time,
            self.attempts.len()
        )?;
        for (dt, why) in &self.attempts {
            writeln!(f, "  dt = {dt:.4e}: {why}")?;
        }
        write!(f, "{}", self.advice)
    }
}

impl Simulation {
    /// Advances by `dt`, cutting the step by `cut_factor` and retrying up to `max_cuts` times.
    /// Returns the accepted step (which may be shorter than `dt`: the caller continues from
    /// [`Simulation::time`]).
    ///
    /// Every attempt at step size `h` is set up for its own end time `t_n + h`: the cells
    /// activated are those due by `t_n + h` (a cut deactivates the cells due only after it) and
    /// the contact set is detected again from the start-of-step set for `h`. The inlet's motion
    /// and its relative advance are computed per attempt ([`Simulation::process_increments`]);
    /// the rows extruded at the start of a step depend only on the state at `t_n`. On failure the
    /// cells activated in this step are deactivated and the committed stresses re-evaluated, so
    /// the simulation holds the last accepted state.
    pub fn advance(&mut self, dt: f64) -> Result<StepReport, StepFailure> {
        let setup_failure = |time: f64, h: f64, what: &str, e: String| StepFailure {
            kind: StepFailureKind::SetUp,
            time,
            dt: h,
            attempts: vec![(h, format!("{what}: {e}"))],
            advice: format!("the step could not be set up ({what}); this is not a matter of step size"),
            evidence: None,
        };
        if let Some(change) = self.layer_change_within(dt) {
            let e = format!(
                "the step from t = {:e} s to {:e} s crosses the nozzle's change of layer at {change:e} s; a step must \
                 end on it (the time loop lands on it)",
                self.time,
                self.time + dt
            );
            return Err(setup_failure(self.time, dt, "process", e));
        }
        let mut start_of_step = StepStart {
            active_cells: self.activation.as_ref().map_or(0, |a| a.n_active()),
            contacts: self.contacts.clone(),
            released: self.released.clone(),
            remeshed: false,
        };
        let start = Instant::now();
        let activated = self.activate_due(self.time + dt);
        let activated = match activated {
            Ok(n) => n,
            Err(e) => return Err(self.stop_step(setup_failure(self.time, dt, "activating cells", e), &start_of_step)),
        };
        if activated > 0 {
            self.phase_times.add(Phase::Activation, start);
        }
        let start = Instant::now();
        let started = self.start_due_layers().map_err(|e| setup_failure(self.time, dt, "starting a new layer", e));
        let started = started.map_err(|f| self.stop_step(f, &start_of_step))?;
        if !started.is_empty() {
            // The cut renumbered the nodes of the contact set: a cut attempt restores this one.
            start_of_step.remeshed = true;
            (start_of_step.contacts, start_of_step.released) = (self.contacts.clone(), self.released.clone());
        }
        let rows = self.extrude_due().map_err(|e| setup_failure(self.time, dt, "extruding new rows at the inlet", e));
        let rows = rows.map_err(|f| self.stop_step(f, &start_of_step))?;
        if rows > 0 {
            self.phase_times.add(Phase::Inlet, start);
        }
        let remesh = self.remesh_if_due().map_err(|e| setup_failure(self.time, dt, "remeshing", e));
        let remesh = remesh.map_err(|f| self.stop_step(f, &start_of_step))?;
        start_of_step.remeshed = remesh.is_some();
        if let Some(r) = &remesh {
            self.measure_balance.remeshing += r.measure_after - r.measure_before;
            // The remesh renumbered the nodes of the contact set: a cut attempt restores this one.
            (start_of_step.contacts, start_of_step.released) = (self.contacts.clone(), self.released.clone());
        }
        let start = Instant::now();
        let detected = self.detect_contacts(dt).map_err(|e| setup_failure(self.time, dt, "detecting contact", e));
        detected.map_err(|f| self.stop_step(f, &start_of_step))?;
        self.phase_times.add(Phase::Contact, start);
        let prepared = self.prepare_system().map_err(|e| setup_failure(self.time, dt, "setting up the step", e));
        prepared.map_err(|f| self.stop_step(f, &start_of_step))?;
        let mut attempts = Vec::new();
        let mut failures = Vec::new();
        let mut h = dt;
        let mut contact_passes = 1;
        loop {
            let factorizations = self.plugins.linear_solver.stats().numeric_factorizations;
            let mut outcome = self.attempt(h);
            if outcome.is_ok() {
                let start = Instant::now();
                let added = self
                    .add_penetrating_contacts(self.time + h)
                    .map_err(|e| setup_failure(self.time, h, "checking contact", e));
                let added = added.map_err(|f| self.stop_step(f, &start_of_step))?;
                self.phase_times.add(Phase::Contact, start);
                if added > 0 && contact_passes < super::contact::MAX_CONTACT_PASSES {
                    // Solve the step again with the nodes that went through an obstacle held on it.
                    contact_passes += 1;
                    self.counters.contact_passes += 1;
                    self.plugins.integrator.reject();
                    let prepared =
                        self.prepare_system().map_err(|e| setup_failure(self.time, h, "setting up the step", e));
                    prepared.map_err(|f| self.stop_step(f, &start_of_step))?;
                    continue;
                }
                if added > 0 {
                    outcome = Err(NewtonFailure::Process(format!(
                        "{added} nodes still went through an obstacle after {contact_passes} contact passes"
                    )));
                }
            }
            // The converged state of the last contact pass must also be one the loads supplied
            // the energy of (engine/energy.rs).
            let mut outcome = outcome.and_then(|iterations| Ok((iterations, self.check_energy(self.time + h, h)?)));
            let mut factorized = self.plugins.linear_solver.stats().numeric_factorizations > factorizations;
            if outcome.is_ok() && !factorized && self.checks_stability() {
                // Accepted without a solve (the predictor was exact): the monitor needs the
                // inertia of this attempt's tangent, not that of an earlier system.
                match self.factorize_tangent() {
                    Ok(()) => factorized = true,
                    Err(e) => outcome = Err(NewtonFailure::LinearSolver(e)),
                }
            }
            match outcome {
                Ok((iterations, energy)) => {
                    self.record_energy(energy);
                    let start = self.time;
                    self.commit(h);
                    self.settle_contacts(start, h).map_err(|e| setup_failure(self.time, h, "settling contact", e))?;
                    self.monitor_structure(h)
                        .map_err(|e| setup_failure(self.time, h, "monitoring the structure", e))?;
                    self.counters.steps += 1;
                    self.counters.max_newton_iterations =
                        self.counters.max_newton_iterations.max(iterations.len().saturating_sub(1));
                    return Ok(StepReport {
                        step: self.step,
                        time: self.time,
                        dt: h,
                        cuts: attempts.len(),
                        cut_kind: (!failures.is_empty()).then(|| StepFailureKind::of(decisive(&failures))),
                        cut_reasons: attempts,
                        iterations,
                        remesh,
                        layers_started: started,
                    });
                }
                Err(failure) => {
                    self.plugins.integrator.reject();
                    attempts.push((h, failure.to_string()));
                    let cuttable = failure.is_cuttable();
                    failures.push(failure);
                    let next = h * self.settings.cut_factor;
                    if !cuttable || attempts.len() > self.settings.max_cuts || !self.settings.may_cut_to(next) {
                        let decisive = decisive(&failures);
                        let (kind, advice) = (StepFailureKind::of(decisive), advice_for(decisive));
                        let mut failure =
                            StepFailure { kind, time: self.time, dt: h, attempts, advice, evidence: None };
                        if kind == StepFailureKind::NoEquilibrium && self.activation.is_some() {
                            failure.set_evidence(self.limit_point_evidence(factorized));
                        }
                        return Err(self.stop_step(failure, &start_of_step));
                    }
                    self.counters.cuts += 1;
                    if self.cut_log.len() < CUT_LOG_CAPACITY {
                        let (dt, reason) = attempts.last().cloned().expect("pushed above");
                        self.cut_log.push(CutRecord { step: self.step + 1, time: self.time, dt, reason });
                    }
                    h = next;
                    contact_passes = 1;
                    let set_up = self.set_up_cut_attempt(h, &start_of_step);
                    set_up.map_err(|e| {
                        self.stop_step(setup_failure(self.time, h, "setting up the cut attempt", e), &start_of_step)
                    })?;
                }
            }
        }
    }

    /// Sets the step up again for a cut attempt of size `h`: deactivates the cells activated for
    /// the longer attempt that are due only after `t_n + h`, detects the contact set for `h` from
    /// the start-of-step set, and prepares the system when either changed.
    fn set_up_cut_attempt(&mut self, h: f64, start_of_step: &StepStart) -> Result<(), String> {
        let start = Instant::now();
        let s = start_of_step;
        let mut changed = self.deactivate_after(self.time + h, s.active_cells, s.remeshed)? > 0;
        if changed {
            self.phase_times.add(Phase::Activation, start);
        }
        if !self.model.process.obstacles.is_empty() {
            let start = Instant::now();
            (self.contacts, self.released) = (s.contacts.clone(), s.released.clone());
            self.detect_contacts(h)?;
            self.phase_times.add(Phase::Contact, start);
            changed = true;
        }
        if changed {
            self.prepare_system()?;
        }
        Ok(())
    }

    /// Ends a failed step: deactivates the cells activated in it and evaluates the stresses of the
    /// committed state again (the last attempt left those of its last iterate), so that the
    /// output written after the failure is the last accepted state. A failure to do so is added
    /// to the step's failure.
    fn stop_step(&mut self, mut failure: StepFailure, start_of_step: &StepStart) -> StepFailure {
        let s = start_of_step;
        (self.contacts, self.released) = (s.contacts.clone(), s.released.clone());
        let restored = self.deactivate_after(self.time, s.active_cells, s.remeshed).and_then(|_| {
            self.prepare_system()?;
            self.set_committed_unknowns();
            let ctx = StepContext { time: self.time, dt: 0.0, mass_coefficient: 0.0 };
            self.update_stresses(ctx, false).map_err(|e| e.to_string())
        });
        if let Err(e) = restored {
            failure.advice.push_str(&format!(
                "\n(the last accepted state could not be restored for the output: {e}; the files written after the \
                 failure show the failed attempt)"
            ));
        }
        failure
    }

    /// One attempt at step size `h` from the committed state; on error nothing is committed.
    fn attempt(&mut self, h: f64) -> Result<Vec<IterationNorms>, NewtonFailure> {
        let time = self.time + h;
        let start = Instant::now();
        let process = self.process_increments(time).map_err(NewtonFailure::Process)?;
        self.predict(time, h, &process);
        self.phase_times.add(Phase::Predict, start);
        let ctx = StepContext { time, dt: h, mass_coefficient: self.plugins.integrator.mass_coefficient(h) };
        self.newton(ctx).map(|r| r.iterations)
    }

    /// Once per step, before the attempts: the tying constraint, the start-of-step geometry and
    /// (if the connectivity or the structure of the constraint changed) the linear system and its
    /// symbolic analysis.
    fn prepare_system(&mut self) -> Result<(), String> {
        let prescribed = self.constrained_dofs();
        self.condensation = None;
        if !self.plugins.tying.is_empty() {
            let start = Instant::now();
            let per_node = self.model.mesh.dim + 1;
            let mut parts = Vec::with_capacity(self.plugins.tying.len());
            for (k, tying) in self.plugins.tying.iter_mut().enumerate() {
                let part = tying
                    .build(&self.model.mesh, per_node)
                    .map_err(|e| format!("tying[{k}] `{}`: {e}", tying.name()))?;
                parts.push(part);
            }
            let constraints = super::tying_pairs::combine(parts).map_err(|e| format!("tying: {e}"))?;
            let (condensation, dropped) =
                Condensation::new(constraints, &prescribed, per_node).map_err(|e| format!("tying: {e}"))?;
            self.condensation = condensation;
            self.counters.tying_builds += 1;
            self.counters.tied_dofs = self.condensation.as_ref().map_or(0, |c| c.constraints.tied.len());
            self.counters.prescribed_ties_dropped = dropped;
            self.phase_times.add(Phase::Tying, start);
        }
        self.update_geometry()?;
        let key = self.model.mesh.topology_version;
        let signature = self.condensation.as_ref().map(Condensation::signature).unwrap_or_default();
        match self.system.as_mut() {
            Some(system) if system.key == key && system.signature == signature && system.prescribed == prescribed => {
                system.set_tied_entries(&self.points, self.condensation.as_ref());
            }
            _ => {
                let start = Instant::now();
                let system =
                    LinearSystem::build(&self.model.mesh, &self.points, &prescribed, self.condensation.as_ref(), key);
                // A new connectivity can have the analysed pattern (a remesh that changed no
                // edge, numbering included): the symbolic analysis, a function of the pattern
                // only, is then the one the solver holds.
                if self.system.as_ref().is_none_or(|old| old.pattern != system.pattern) {
                    self.plugins.linear_solver.analyze(&system.pattern)?;
                }
                self.system = Some(system);
                self.counters.pattern_builds += 1;
                self.phase_times.add(Phase::Pattern, start);
            }
        }
        Ok(())
    }

    /// Sets the unknowns to the committed state: `Δu = 0` and the committed pressure.
    fn set_committed_unknowns(&mut self) {
        let per = self.dim() + 1;
        let mut unknowns = vec![0.0; self.model.mesh.n_nodes() * per];
        for (node, p) in self.pressure.iter().enumerate() {
            unknowns[node * per + per - 1] = *p;
        }
        self.unknowns = unknowns;
    }

    /// Sets the unknowns of the attempt: the integrator's predictor for the free displacement
    /// dofs and the committed pressure; the Dirichlet increments are kept pending (applied by the
    /// first Newton correction, see [`Simulation::assemble`]).
    fn predict(&mut self, time: f64, h: f64, process: &[(usize, f64)]) {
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
        for &(dof, increment) in process {
            pending[dof] = increment;
        }
        for d in &self.model.dirichlet {
            for &node in &d.nodes {
                pending[node * per + d.component] = self.prescribed_increment(&d.value, node, d.component, time, h);
            }
        }
        if let Some(cond) = &self.condensation {
            cond.expand_unknowns(&mut unknowns);
            cond.tied_pending(&mut pending);
        }
        self.unknowns = unknowns;
        self.pending_dirichlet = pending;
    }

    /// Accepts the attempt: moves the nodes, updates kinematics, pressure, volume ratios and the
    /// material states.
    fn commit(&mut self, h: f64) {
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
            self.pressure[node] = self.unknowns[node * per + dim];
        }
        for block in &mut self.blocks {
            block.commit();
        }
        self.commit_volume_state();
        if let Some(inlet) = &self.model.process.inlet {
            self.measure_balance.extruded += inlet.width * self.inlet_advance;
        }
        self.plugins.integrator.accept();
        self.time += h;
        self.step += 1;
        self.phase_times.add(Phase::Commit, start);
    }
}

fn advice_for(failure: &NewtonFailure) -> String {
    match failure {
        NewtonFailure::Evaluation(_) => {
            "cells invert or the material fails even at small steps: the load may exceed what the structure carries (collapse), or the mesh is too coarse for the deformation".into()
        }
        NewtonFailure::Process(_) => {
            "a process function (nozzle path, inlet rate, obstacle motion) failed, or nodes kept going through an obstacle: fix the script or the scene, or take smaller steps (`time.dt`) so that contact is predicted".into()
        }
        NewtonFailure::LinearSolver(_) => {
            "the effective matrix is singular: check that the Dirichlet conditions remove every rigid-body motion (quasi-static runs need them)".into()
        }
        NewtonFailure::EnergyGrowth { .. } => {
            "the motion gained kinetic energy that no load supplied, which a shorter step cannot take back (not retried): the velocities blew up, e.g. grid-scale noise that neither the material nor the integrator damps; more numerical damping (`time.parameters.alpha` towards -1/3) or a finer mesh, see docs/robustness.md".into()
        }
        NewtonFailure::IterationCap { .. } | NewtonFailure::Diverged { .. } | NewtonFailure::NotFinite => {
            "Newton does not converge even at small steps: a limit point (buckling/collapse) or an inconsistent tangent in a plugin; try `strata check` and smaller `time.dt`".into()
        }
    }
}
