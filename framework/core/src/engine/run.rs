//! The time loop: steps from `t = 0` to the end time, recovering the step size after cuts, and
//! hands every accepted step to an [`Observer`] (output writers, progress display).

use super::simulation::Simulation;
use super::step::{StepFailure, StepReport};

/// Time span and nominal step of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunControl {
    /// End time in s.
    pub end_time: f64,
    /// Nominal step in s; after a cut the step grows back by a factor 2 per accepted step.
    pub dt: f64,
}

/// Receives the accepted steps of a run. Every method has a no-op default.
pub trait Observer {
    /// Before the first step (the initial state).
    fn started(&mut self, _sim: &Simulation) -> Result<(), String> {
        Ok(())
    }
    /// After every accepted step.
    fn step_done(&mut self, _sim: &Simulation, _report: &StepReport) -> Result<(), String> {
        Ok(())
    }
    /// After the last step, or when the run stops on a failure.
    fn finished(&mut self, _sim: &Simulation, _failure: Option<&StepFailure>) -> Result<(), String> {
        Ok(())
    }
}

/// Observers that do nothing.
impl Observer for () {}

/// Why a run stopped early.
#[derive(Debug)]
pub enum RunError {
    /// Every retry of a step failed.
    Step(StepFailure),
    /// An observer failed (e.g. output could not be written).
    Observer(String),
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Step(s) => write!(f, "{s}"),
            Self::Observer(o) => write!(f, "output: {o}"),
        }
    }
}

/// Runs `sim` to `control.end_time`.
pub fn run(sim: &mut Simulation, control: RunControl, observer: &mut dyn Observer) -> Result<(), RunError> {
    observer.started(sim).map_err(RunError::Observer)?;
    let mut h = control.dt;
    let eps = 1e-9 * control.dt;
    while sim.time < control.end_time - eps {
        let remaining = control.end_time - sim.time;
        let step = if remaining < h + eps { remaining } else { h };
        match sim.advance(step) {
            Ok(report) => {
                h = (report.dt * 2.0).min(control.dt);
                observer.step_done(sim, &report).map_err(RunError::Observer)?;
            }
            Err(failure) => {
                observer.finished(sim, Some(&failure)).map_err(RunError::Observer)?;
                return Err(RunError::Step(failure));
            }
        }
    }
    observer.finished(sim, None).map_err(RunError::Observer)
}
