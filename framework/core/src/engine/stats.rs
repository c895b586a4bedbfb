//! Run statistics: wall time per phase of the step, Newton and step counters. Output time is
//! measured by the output writer, which is not part of the engine.

use serde::Serialize;
use std::time::Instant;

/// The phases of one time step, in the order the engine runs them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Activate the cells the nozzle has passed (element activation).
    Activation,
    /// Create new rows of cells at the extrusion inlet.
    Inlet,
    /// Remesh if due and project the state.
    Remesh,
    /// Detect the contact set of the rigid obstacles (and check penetration after a solve).
    Contact,
    /// Build the tying constraint.
    Tying,
    /// (Re)build the sparse pattern and symbolic analysis.
    Pattern,
    /// Predictor and Dirichlet increments.
    Predict,
    /// Material stress updates.
    StressUpdate,
    /// Stress-point kernels and scatter into the global system (and the tying condensation).
    Assemble,
    /// Gravity, body force, inertia and surface loads.
    Loads,
    /// Numeric factorization and solve.
    Solve,
    /// Commit the accepted step (move the nodes, store the state).
    Commit,
}

impl Phase {
    /// Every phase in step order.
    pub const ALL: [Phase; 12] = [
        Phase::Activation,
        Phase::Inlet,
        Phase::Remesh,
        Phase::Contact,
        Phase::Tying,
        Phase::Pattern,
        Phase::Predict,
        Phase::StressUpdate,
        Phase::Assemble,
        Phase::Loads,
        Phase::Solve,
        Phase::Commit,
    ];

    /// Snake-case name.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Activation => "activation",
            Phase::Inlet => "inlet",
            Phase::Contact => "contact",
            Phase::Remesh => "remesh",
            Phase::Tying => "tying",
            Phase::Pattern => "pattern",
            Phase::Predict => "predict",
            Phase::StressUpdate => "stress_update",
            Phase::Assemble => "assemble",
            Phase::Loads => "loads",
            Phase::Solve => "solve",
            Phase::Commit => "commit",
        }
    }
}

/// Accumulated wall time per phase (seconds).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PhaseTimes {
    pub(crate) seconds: [f64; Phase::ALL.len()],
}

impl PhaseTimes {
    /// Adds the time since `start` to `phase`.
    pub fn add(&mut self, phase: Phase, start: Instant) {
        self.seconds[phase as usize] += start.elapsed().as_secs_f64();
    }
    /// Seconds spent in `phase`.
    pub fn get(&self, phase: Phase) -> f64 {
        self.seconds[phase as usize]
    }
    /// Total over all phases.
    pub fn total(&self) -> f64 {
        self.seconds.iter().sum()
    }
    /// `(name, seconds)` pairs in step order.
    pub fn entries(&self) -> Vec<(&'static str, f64)> {
        Phase::ALL.iter().map(|p| (p.name(), self.get(*p))).collect()
    }
}

/// Counters over a run.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct RunCounters {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected attempts (step cuts).
    pub cuts: usize,
    /// Newton iterations over all attempts (linear solves).
    pub newton_iterations: usize,
    /// Largest number of Newton iterations in an accepted step.
    pub max_newton_iterations: usize,
    /// Remeshes.
    pub remeshes: usize,
    /// Sparse pattern builds.
    pub pattern_builds: usize,
    /// Tying constraints built (one per step with a tying plugin).
    pub tying_builds: usize,
    /// Tied dofs of the last step's constraint.
    pub tied_dofs: usize,
    /// Ties of the last step dropped because their dof is prescribed (the Dirichlet condition wins).
    pub prescribed_ties_dropped: usize,
    /// Cells activated after the start (element activation).
    pub activated_cells: usize,
    /// Rows of cells created at the inlet.
    pub inlet_rows: usize,
    /// Extra solves of a step because a free node went through an obstacle.
    pub contact_passes: usize,
    /// Layers started as new PFEM bodies (engine/layers.rs), after the first.
    pub layers_started: usize,
    /// Cells of a remeshed mesh removed because their centroid or an edge midpoint was in an obstacle
    /// (engine/remesh_obstacles.rs).
    pub cells_in_obstacles: usize,
}
