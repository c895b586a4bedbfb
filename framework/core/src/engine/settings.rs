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
    /// Adaptive time stepping (`None`: the nominal step, halved on failure and doubled back).
    pub adaptive: Option<AdaptiveStepping>,
    /// Backtracking line search on the Newton corrections (`None`: full Newton steps).
    pub line_search: Option<LineSearch>,
}

/// Backtracking (Armijo) line search on the Newton correction `δ` from the iterate `x`: accept
/// `x + α δ` when `φ(x + α δ) ≤ (1 - 2 c α) φ(x)`, with `φ` the square residual norm
/// `(|R_u| / F)² + (|R_p| / V)²` in the model's force and volume scales (`φ'(0) = -2 φ(0)` along
/// the Newton direction); otherwise reduce `α` by the safeguarded quadratic interpolation
/// (into `[0.1 α, 0.5 α]`) and evaluate again. Each trial is one stress update and assembly.
///
/// It globalises Newton where full steps cycle: e.g. a Bingham material flowing everywhere near
/// its yield stress, whose flow direction `N = dev τ / |dev τ|` turns within a strain increment
/// of order `√3 τ0 / 2G`, far less than a Newton correction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineSearch {
    /// Largest number of step-length reductions per correction; the last trial is accepted.
    pub max_backtracks: usize,
    /// Sufficient-decrease parameter `c` of the Armijo condition (0 < c < 1/2).
    pub sufficient_decrease: f64,
}

impl Default for LineSearch {
    /// `c = 1e-4` (the usual choice: nearly any decrease counts) and at most 4 reductions
    /// (`α ≥ 1e-4` after the worst case of four factors 0.1).
    fn default() -> Self {
        Self { max_backtracks: 4, sufficient_decrease: 1e-4 }
    }
}

/// Adaptive time stepping: grow the step after easy convergence, cut after a failure, within
/// `[min_step, max_step]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveStepping {
    /// Smallest step, s: an attempt below it is not tried, the step fails with its diagnosis.
    pub min_step: f64,
    /// Largest step, s.
    pub max_step: f64,
    /// Factor applied after an easy step (> 1).
    pub growth: f64,
    /// A step is easy when it converged without a cut in at most this many Newton iterations.
    pub easy_iterations: usize,
}

impl NewtonSettings {
    /// The step after an accepted step of size `taken` that needed `iterations` Newton iterations
    /// and `cuts` cuts, for a nominal step `nominal`. Fixed stepping: back towards the nominal step
    /// by doubling. Adaptive: × `growth` after an easy step (up to `max_step`), the accepted size
    /// after a step that was cut or hard.
    pub fn next_step(&self, taken: f64, iterations: usize, cuts: usize, nominal: f64) -> f64 {
        match &self.adaptive {
            None => (2.0 * taken).min(nominal),
            Some(a) if cuts == 0 && iterations <= a.easy_iterations => (taken * a.growth).min(a.max_step),
            Some(_) => taken,
        }
    }

    /// Whether a cut to `h` is still allowed (adaptive stepping bounds it below by `min_step`).
    pub fn may_cut_to(&self, h: f64) -> bool {
        self.adaptive.is_none_or(|a| h >= a.min_step * (1.0 - 1e-12))
    }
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
            adaptive: None,
            line_search: Some(LineSearch::default()),
        }
    }
}
