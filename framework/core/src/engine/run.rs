//! The time loop: steps from `t = 0` (or a restored state) to the end time, recovering the step
//! size after cuts, hands every accepted step to an [`Observer`] (output writers, progress
//! display), asks it for checkpoints when a [`CheckpointPolicy`] says one is due, and stops
//! after an accepted step when the observer asks it to (an interrupt, e.g. Ctrl-C).

use super::simulation::Simulation;
use super::step::StepReport;
use super::step_failure::{StepFailure, StepFailureKind};
use std::time::{Duration, Instant};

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
    /// The first instant after `time` (s) at which the observer wants the state (user-named
    /// output instants): the time loop shortens the step to land on it. The default: none.
    fn next_instant(&self, _time: f64) -> Option<f64> {
        None
    }
    /// After the last step, or when the run stops on a failure.
    fn finished(&mut self, _sim: &Simulation, _failure: Option<&StepFailure>) -> Result<(), String> {
        Ok(())
    }
    /// After [`Observer::step_done`] when the [`CheckpointPolicy`] of [`run_with`] says a
    /// checkpoint is due (never after the last step): save `sim` and `next_dt`, the step size the
    /// loop tries next, which a resumed run passes back as [`RunOptions::step_size`].
    fn checkpoint(&mut self, _sim: &Simulation, _next_dt: f64) -> Result<(), String> {
        Ok(())
    }
    /// Polled after every accepted step but the last: `true` stops the run there, with
    /// [`Observer::interrupted`] and [`RunError::Interrupted`].
    fn stop_requested(&self) -> bool {
        false
    }
    /// Instead of [`Observer::finished`] when the run stops because [`Observer::stop_requested`]
    /// said so, after the accepted step of `sim`; `next_dt` as for [`Observer::checkpoint`] (a
    /// writer saves a checkpoint here, so that the run can be resumed).
    fn interrupted(&mut self, _sim: &Simulation, _next_dt: f64) -> Result<(), String> {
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
    /// The observer asked the run to stop ([`Observer::stop_requested`]) after the accepted step
    /// that reached this time, s.
    Interrupted(f64),
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Step(s) => write!(f, "{s}"),
            Self::Observer(o) => write!(f, "output: {o}"),
            Self::Interrupted(t) => write!(f, "interrupted at t = {t:e} s"),
        }
    }
}

/// When the time loop asks its observer for a checkpoint (both intervals off: never).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CheckpointPolicy {
    /// After every accepted step whose number is a multiple of this (0: not by step count).
    pub every_steps: usize,
    /// After the first accepted step at least this long after the start of the loop or the last
    /// checkpoint (zero: not by wall time).
    pub every: Duration,
}

impl CheckpointPolicy {
    /// The policy of a scene's `output.checkpoint_every` (steps) and `output.checkpoint_minutes`
    /// (wall minutes, may be fractional); an error for minutes that are negative or not finite.
    pub fn new(every_steps: usize, minutes: f64) -> Result<Self, String> {
        let every = Duration::try_from_secs_f64(minutes * 60.0)
            .map_err(|_| format!("must be a number of minutes >= 0 (and at most 3e17), got {minutes}"))?;
        Ok(Self { every_steps, every })
    }

    /// Whether a checkpoint is due after accepted step `step`, `since` the last one.
    fn due(&self, step: usize, since: Duration) -> bool {
        (self.every_steps > 0 && step.is_multiple_of(self.every_steps))
            || (!self.every.is_zero() && since >= self.every)
    }
}

/// Options of [`run_with`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RunOptions {
    /// When to ask the observer for checkpoints.
    pub checkpoints: CheckpointPolicy,
    /// The step size to try first (a resumed run: the `next_dt` of its checkpoint); `None`:
    /// the nominal `control.dt`.
    pub step_size: Option<f64>,
}

/// Runs `sim` to `control.end_time` without checkpoints.
pub fn run(sim: &mut Simulation, control: RunControl, observer: &mut dyn Observer) -> Result<(), RunError> {
    run_with(sim, control, RunOptions::default(), observer)
}

/// Runs `sim` from its current time to `control.end_time`, starting with `options.step_size`,
/// and asks `observer` for a checkpoint after every accepted step (but the last) for which
/// `options.checkpoints` says one is due. After every accepted step but the last, a
/// [`Observer::stop_requested`] ends the run with [`Observer::interrupted`] and
/// [`RunError::Interrupted`].
///
/// With element activation, a failure of the structure ends the run normally (`Ok`, with
/// [`Simulation::failure`] set) when the scene asks to stop at failures. A step that finds no
/// equilibrium after the first accepted one ([`StepFailureKind::NoEquilibrium`], or an accepted
/// step that collapsed) is recorded as a limit point of the structure only with evidence of one
/// ([`StepFailure::evidence`]); without evidence, and for set-up, process and linear-solver
/// failures, the run stops with [`RunError::Step`] like any other run.
pub fn run_with(
    sim: &mut Simulation,
    control: RunControl,
    options: RunOptions,
    observer: &mut dyn Observer,
) -> Result<(), RunError> {
    observer.started(sim).map_err(RunError::Observer)?;
    let mut h = options.step_size.unwrap_or(control.dt);
    let eps = 1e-9 * control.dt;
    let mut last_checkpoint = Instant::now();
    while sim.time < control.end_time - eps {
        let remaining = control.end_time - sim.time;
        let step = if remaining < h + eps { remaining } else { h };
        let step = sim.land_on_layer_change(step, eps);
        let step = land_on(step, observer.next_instant(sim.time + eps).map(|t| t - sim.time), eps);
        match sim.advance(step) {
            Ok(report) => {
                // A step shortened only to land on an instant (a layer change, an output
                // instant, the end) is no sign of difficulty: the next one is sized from the
                // step planned before the landing.
                let taken = if report.cuts == 0 { h.max(report.dt) } else { report.dt };
                h = sim.settings.next_step(taken, report.newton_iterations(), report.cuts, control.dt);
                observer.step_done(sim, &report).map_err(RunError::Observer)?;
                if let Some(mut failure) = collapsed_step(sim, &report, step, control.dt) {
                    if sim.activation.is_some() && failure.kind == StepFailureKind::NoEquilibrium {
                        // The accepted step's tangent was factorized (by Newton or for the monitor).
                        failure.set_evidence(sim.limit_point_evidence(true));
                    }
                    return stop(sim, failure, observer);
                }
                if sim.stops_on_failure() {
                    return observer.finished(sim, None).map_err(RunError::Observer);
                }
                if sim.time >= control.end_time - eps {
                    continue;
                }
                if observer.stop_requested() {
                    observer.interrupted(sim, h).map_err(RunError::Observer)?;
                    return Err(RunError::Interrupted(sim.time));
                }
                if options.checkpoints.due(sim.step, last_checkpoint.elapsed()) {
                    observer.checkpoint(sim, h).map_err(RunError::Observer)?;
                    last_checkpoint = Instant::now();
                }
            }
            Err(failure) => return stop(sim, failure, observer),
        }
    }
    observer.finished(sim, None).map_err(RunError::Observer)
}

/// The step `h`, shortened to end at `until` (s after the current time) when that comes first;
/// an instant within `eps` of the step's end is taken as it.
fn land_on(h: f64, until: Option<f64>, eps: f64) -> f64 {
    match until {
        Some(d) if d > eps && d < h + eps => d,
        _ => h,
    }
}

/// Ends the run on a step `failure`: a limit point of a printed structure (a result: `Ok`, with
/// [`Simulation::failure`] set) when the step found no equilibrium after the first accepted step
/// and there is evidence of one; otherwise a numerical failure ([`RunError::Step`]).
fn stop(sim: &mut Simulation, failure: StepFailure, observer: &mut dyn Observer) -> Result<(), RunError> {
    let limit_point = sim.activation.is_some() && sim.step > 0 && failure.kind == StepFailureKind::NoEquilibrium;
    if limit_point && let Some(evidence) = failure.evidence.clone() {
        sim.record_limit_point(&failure, evidence);
        return observer.finished(sim, None).map_err(RunError::Observer);
    }
    observer.finished(sim, Some(&failure)).map_err(RunError::Observer)?;
    Err(RunError::Step(failure))
}

/// Accepted steps below this fraction of `time.dt` (without adaptive stepping, which bounds the
/// step by `min_dt` instead) mean the step control is spiralling into a limit point.
const COLLAPSED_STEP: f64 = 1e-6;

/// A failure when an accepted step of a fixed-step run, cut from `tried`, is shorter than
/// [`COLLAPSED_STEP`] × `dt`: at a limit point (collapse, buckling) or unbounded flow each step is
/// accepted only after many cuts, and the run would crawl towards a time it cannot pass.
fn collapsed_step(sim: &Simulation, report: &StepReport, tried: f64, dt: f64) -> Option<StepFailure> {
    if sim.settings.adaptive.is_some() || report.cuts == 0 || report.dt >= COLLAPSED_STEP * dt || report.dt >= tried {
        return None;
    }
    Some(StepFailure {
        kind: report.cut_kind.unwrap_or(StepFailureKind::NoEquilibrium),
        evidence: None,
        time: sim.time,
        dt: report.dt,
        attempts: report.cut_reasons.clone(),
        advice: format!(
            "the accepted step shrank to {:.3e} s ({:.1e} × time.dt) after {} cuts: the structure may be at a limit point \
             (collapse or buckling) or the material flows without bound, or Newton fails for a numerical reason; \
             [time.adaptive] with a min_dt bounds the step explicitly",
            report.dt,
            report.dt / dt,
            report.cuts
        ),
    })
}
