//! Element activation along the nozzle path (numerics §14): when each cell of a structure's mesh
//! enters the computation, and which failures of the printed structure are watched for.

/// The activation schedule of a model whose mesh is the whole printed structure.
///
/// A cell is inactive (absent from the system: no stiffness, no weight, no unknowns of its own)
/// until the nozzle passes it at `cell_time`; from then on it is active, stress-free in the
/// configuration it is activated in, and ages from `cell_time`.
#[derive(Debug, Clone, PartialEq)]
pub struct Activation {
    /// Time at which the nozzle passes every cell of the mesh (s).
    pub cell_time: Vec<f64>,
    /// Layer of every cell (0 = the lowest).
    pub cell_layer: Vec<usize>,
    /// What counts as a failure of the structure.
    pub failure: FailureCriteria,
}

/// Failure detection of a printed structure (numerics §14), checked after every accepted step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FailureCriteria {
    /// Loss of stability: the tangent is no longer positive definite on the displacements, seen
    /// as more negative pivots in the LDLᵀ factorization than there are pressure equations
    /// (needs a solver that reports its inertia, such as `faer_ldlt`).
    pub stability: bool,
    /// Plastic collapse: a layer whose yielded volume fraction reaches this value (a yielded band
    /// through the wall); `None` disables the check.
    pub collapse_fraction: Option<f64>,
    /// Plastic collapse by flow: the structure's mean nodal speed `Σ_a |Δu_a| / (N Δt)` exceeds
    /// this speed (m/s) at [`RATE_HISTORY`](crate::engine::RATE_HISTORY) accepted steps in a row;
    /// `None` disables the check.
    pub collapse_speed: Option<f64>,
    /// Stop the run at the first failure (otherwise it is recorded and the run goes on).
    pub stop: bool,
    /// How many of the lowest layers have their yielded fraction written to `history.csv`.
    pub monitored_layers: usize,
}

impl Default for FailureCriteria {
    fn default() -> Self {
        Self { stability: true, collapse_fraction: Some(0.9), collapse_speed: None, stop: true, monitored_layers: 3 }
    }
}

impl Activation {
    /// Checks the schedule against a mesh of `n_cells` cells.
    pub fn validate(&self, n_cells: usize) -> Result<(), String> {
        if self.cell_time.len() != n_cells || self.cell_layer.len() != n_cells {
            return Err(format!(
                "the activation schedule has {} times and {} layers for {n_cells} cells",
                self.cell_time.len(),
                self.cell_layer.len()
            ));
        }
        if let Some(c) = self.cell_time.iter().position(|t| !t.is_finite()) {
            return Err(format!("cell {c} has a non-finite activation time {}", self.cell_time[c]));
        }
        if let Some(f) = self.failure.collapse_fraction
            && !(f > 0.0 && f <= 1.0)
        {
            return Err(format!("the collapse fraction must be in (0, 1], got {f}"));
        }
        Ok(())
    }

    /// Number of layers.
    pub fn n_layers(&self) -> usize {
        self.cell_layer.iter().max().map_or(0, |l| l + 1)
    }
}
