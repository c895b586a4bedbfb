//! How a step fails: the kinds of failure ([`StepFailureKind`]), the failure of a step after all
//! its attempts ([`StepFailure`]), which attempt names it ([`decisive`]) and the advice it carries.

use super::failure::LimitPointEvidence;
use super::newton::NewtonFailure;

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
    pub(crate) fn of(failure: &NewtonFailure) -> Self {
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
pub(crate) fn decisive(failures: &[NewtonFailure]) -> &NewtonFailure {
    let first_of = |kind| failures.iter().find(|f| StepFailureKind::of(f) == kind);
    first_of(StepFailureKind::Process)
        .or_else(|| first_of(StepFailureKind::LinearSolver))
        .unwrap_or_else(|| failures.last().expect("a failed step has attempts"))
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

/// What to try next after `failure`.
pub(crate) fn advice_for(failure: &NewtonFailure) -> String {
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
