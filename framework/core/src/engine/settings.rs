//! Settings of the nonlinear solution and of step control.

/// Newton–Raphson and step-cut settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonSettings {
    /// Relative tolerance on residual and increment norms (the seed paper uses 1e-8).
    pub relative_tolerance: f64,
    /// Absolute floors, relative to the model's scales (force `G L^{d-1}`, length `L`, pressure
    /// `G`, volume `L^d`): a norm below `absolute_tolerance × scale` counts as converged.
    pub absolute_tolerance: f64,
    /// Iteration cap per attempt.
    pub max_iterations: usize,
    /// The attempt diverges when the residual exceeds this factor times the first residual.
    pub divergence_factor: f64,
    /// Step-size factor of a cut (0 < factor < 1).
    pub cut_factor: f64,
    /// Consecutive cuts allowed before the run stops with a diagnosis.
    pub max_cuts: usize,
}

impl Default for NewtonSettings {
    fn default() -> Self {
        Self {
            relative_tolerance: 1e-8,
            absolute_tolerance: 1e-12,
            max_iterations: 25,
            divergence_factor: 1e6,
            cut_factor: 0.5,
            max_cuts: 6,
        }
    }
}
