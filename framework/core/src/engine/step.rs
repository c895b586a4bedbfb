//! One time step, as a schedule of stages; each stage is a method in its own file that takes
//! its inputs and returns what it did (docs/architecture.md, "One time step"):
//!
//! | stage | file | returns |
//! |---|---|---|
//! | 1. activate the cells due by `t_n + h` | `activation.rs` | cells activated |
//! | 2. start the layers due (cut, new body) | `layers.rs` | [`LayerStart`]s |
//! | 3. extrude the rows due | `inlet.rs` | rows |
//! | 4. remesh the bodies due | `remesh.rs` → `remesh_obstacles.rs`, `transfer.rs` | [`RemeshReport`] |
//! | 5. detect contact for `h` | `contact.rs` | the contact set |
//! | 6. prepare the system (tying and contact rows, geometry, pattern) | `prepare.rs` | the linear system |
//! | 7. attempt `h`: process increments → predict → Newton | `attempt.rs`, `process.rs`, `newton.rs` | [`Converged`] |
//! | 8. contact passes while nodes went through an obstacle | `contact.rs` | nodes added |
//! | 9. energy bound | `energy.rs` | the step's energy |
//! | 10. commit, settle contact, monitor the structure | `attempt.rs`, `contact.rs`, `failure.rs` | [`StepReport`] |
//!
//! Stages 1–6 run once per step ([`Simulation::set_up_step`]); a rejected attempt cuts `h` and
//! repeats 7–9 after setting the step up again for the shorter attempt (activation and contact
//! depend on `h`); a failed step restores the start of the step ([`StepStart`]).

use super::assemble::StepContext;
use super::attempt::Converged;
use super::energy::StepEnergy;
use super::layers::LayerStart;
use super::newton::{IterationNorms, NewtonFailure};
use super::simulation::Simulation;
use super::stats::Phase;
use super::step_failure::{StepFailure, StepFailureKind, advice_for, decisive};
use crate::plugin::RemeshReport;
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

/// What the set-up stages 2–4 of a step did (stages 1, 5 and 6 report through the counters and
/// phase times).
struct StepSetup {
    /// The layers started (stage 2).
    layers_started: Vec<LayerStart>,
    /// The remesh (stage 4), if any body was due.
    remesh: Option<RemeshReport>,
}

/// The attempt a step accepts (stages 7–9) and the attempts it rejected before.
struct Accepted {
    /// Step size.
    h: f64,
    /// The converged attempt.
    converged: Converged,
    /// Its energy (engine/energy.rs).
    energy: StepEnergy,
    /// The rejected attempts: `(step size, reason)`, and their failures.
    cuts: Vec<(f64, String)>,
    failures: Vec<NewtonFailure>,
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

/// A failure of a set-up stage (`what`) of the step from `time` of size `h`: not a matter of
/// step size.
fn setup_failure(time: f64, h: f64, what: &str, e: String) -> StepFailure {
    StepFailure {
        kind: StepFailureKind::SetUp,
        time,
        dt: h,
        attempts: vec![(h, format!("{what}: {e}"))],
        advice: format!("the step could not be set up ({what}); this is not a matter of step size"),
        evidence: None,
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
            contacts: self.contact.nodes.clone(),
            released: self.contact.released.clone(),
            remeshed: false,
        };
        let setup = self.set_up_step(dt, &mut start_of_step).map_err(|f| self.stop_step(f, &start_of_step))?;
        let accepted = self.solve_step(dt, &start_of_step)?;
        // After a remesh the cells are numbered anew: the monitor then measures every node.
        let settled_cells = if setup.remesh.is_some() { usize::MAX } else { start_of_step.active_cells };
        self.finish_step(accepted, setup, settled_cells)
    }

    /// Stages 1–6 for an attempt of size `dt`; records in `start_of_step` the contact set the
    /// attempts start from once a layer start or a remesh renumbered the nodes.
    fn set_up_step(&mut self, dt: f64, start_of_step: &mut StepStart) -> Result<StepSetup, StepFailure> {
        let time = self.time;
        let start = Instant::now();
        let activated = self.activate_due(time + dt).map_err(|e| setup_failure(time, dt, "activating cells", e))?;
        if activated > 0 {
            self.phase_times.add(Phase::Activation, start);
        }
        let start = Instant::now();
        let layers_started = self.start_due_layers().map_err(|e| setup_failure(time, dt, "starting a new layer", e))?;
        if !layers_started.is_empty() {
            // The cut renumbered the nodes of the contact set: a cut attempt restores this one.
            start_of_step.remeshed = true;
            (start_of_step.contacts, start_of_step.released) =
                (self.contact.nodes.clone(), self.contact.released.clone());
        }
        let rows = self.extrude_due().map_err(|e| setup_failure(time, dt, "extruding new rows at the inlet", e))?;
        if rows > 0 {
            self.phase_times.add(Phase::Inlet, start);
        }
        let remesh = self.remesh_if_due().map_err(|e| setup_failure(time, dt, "remeshing", e))?;
        if let Some(r) = &remesh {
            self.measure_balance.remeshing += r.measure_after - r.measure_before;
            // The remesh renumbered the nodes of the contact set: a cut attempt restores this one.
            start_of_step.remeshed = true;
            (start_of_step.contacts, start_of_step.released) =
                (self.contact.nodes.clone(), self.contact.released.clone());
        }
        let start = Instant::now();
        self.detect_contacts(dt).map_err(|e| setup_failure(time, dt, "detecting contact", e))?;
        self.phase_times.add(Phase::Contact, start);
        self.prepare_system().map_err(|e| setup_failure(time, dt, "setting up the step", e))?;
        Ok(StepSetup { layers_started, remesh })
    }

    /// Stages 7–9: attempts from `dt` down, cut by `cut_factor`, until one converges, passes
    /// the contact check and the energy bound; a [`StepFailure`] (the start of the step
    /// restored) when none does within `max_cuts` or the failure is not one a cut helps.
    fn solve_step(&mut self, dt: f64, start_of_step: &StepStart) -> Result<Accepted, StepFailure> {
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
                    .map_err(|e| self.stop_step(setup_failure(self.time, h, "checking contact", e), start_of_step))?;
                self.phase_times.add(Phase::Contact, start);
                if added > 0 && contact_passes < super::contact::MAX_CONTACT_PASSES {
                    // Solve the step again with the nodes that went through an obstacle held on it.
                    contact_passes += 1;
                    self.counters.contact_passes += 1;
                    self.plugins.integrator.reject();
                    self.prepare_system().map_err(|e| {
                        self.stop_step(setup_failure(self.time, h, "setting up the step", e), start_of_step)
                    })?;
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
            let mut outcome = outcome.and_then(|c| Ok((c, self.check_energy(self.time + h, h)?)));
            let mut factorized = self.plugins.linear_solver.stats().numeric_factorizations > factorizations;
            if outcome.is_ok() && !factorized && self.checks_stability() {
                // Accepted without a solve (the predictor was exact): the monitor needs the
                // inertia of this attempt's tangent, not that of an earlier system.
                match self.factorize_tangent() {
                    Ok(()) => factorized = true,
                    Err(e) => outcome = Err(NewtonFailure::LinearSolver(e)),
                }
            }
            let failure = match outcome {
                Ok((converged, energy)) => return Ok(Accepted { h, converged, energy, cuts: attempts, failures }),
                Err(failure) => failure,
            };
            self.plugins.integrator.reject();
            attempts.push((h, failure.to_string()));
            let cuttable = failure.is_cuttable();
            failures.push(failure);
            let next = h * self.settings.cut_factor;
            if !cuttable || attempts.len() > self.settings.max_cuts || !self.settings.may_cut_to(next) {
                let decisive = decisive(&failures);
                let (kind, advice) = (StepFailureKind::of(decisive), advice_for(decisive));
                let mut failure = StepFailure { kind, time: self.time, dt: h, attempts, advice, evidence: None };
                if kind == StepFailureKind::NoEquilibrium && self.activation.is_some() {
                    failure.set_evidence(self.limit_point_evidence(factorized));
                }
                return Err(self.stop_step(failure, start_of_step));
            }
            self.counters.cuts += 1;
            if self.cut_log.len() < CUT_LOG_CAPACITY {
                let (dt, reason) = attempts.last().cloned().expect("pushed above");
                self.cut_log.push(CutRecord { step: self.step + 1, time: self.time, dt, reason });
            }
            h = next;
            contact_passes = 1;
            self.set_up_cut_attempt(h, start_of_step).map_err(|e| {
                self.stop_step(setup_failure(self.time, h, "setting up the cut attempt", e), start_of_step)
            })?;
        }
    }

    /// Stage 10: commits the accepted attempt, settles the contact set on it and monitors the
    /// structure (whose first `settled_cells` cells were active at the start of the step); the
    /// step's report.
    fn finish_step(
        &mut self,
        accepted: Accepted,
        setup: StepSetup,
        settled_cells: usize,
    ) -> Result<StepReport, StepFailure> {
        let Accepted { h, converged, energy, cuts, failures } = accepted;
        self.record_energy(energy);
        let start = self.time;
        self.commit(h, converged.inlet_advance);
        self.settle_contacts(start, h).map_err(|e| setup_failure(self.time, h, "settling contact", e))?;
        self.monitor_structure(h, settled_cells)
            .map_err(|e| setup_failure(self.time, h, "monitoring the structure", e))?;
        self.counters.steps += 1;
        let iterations = converged.iterations;
        self.counters.max_newton_iterations =
            self.counters.max_newton_iterations.max(iterations.len().saturating_sub(1));
        Ok(StepReport {
            step: self.step,
            time: self.time,
            dt: h,
            cuts: cuts.len(),
            cut_kind: (!failures.is_empty()).then(|| StepFailureKind::of(decisive(&failures))),
            cut_reasons: cuts,
            iterations,
            remesh: setup.remesh,
            layers_started: setup.layers_started,
        })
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
            (self.contact.nodes, self.contact.released) = (s.contacts.clone(), s.released.clone());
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
        (self.contact.nodes, self.contact.released) = (s.contacts.clone(), s.released.clone());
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
}
