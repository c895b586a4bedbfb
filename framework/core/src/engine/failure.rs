//! Failure detection of printed structures (numerics §14), after every accepted step of a run
//! with element activation:
//!
//! - **loss of stability** (buckling, limit point): the mixed u–p tangent is symmetric with a
//!   negative-definite pressure block, so by Sylvester's law of inertia its LDLᵀ factorization
//!   has exactly one negative pivot per pressure equation while the displacement part (the
//!   Schur complement `K_uu − K_up K_pp⁻¹ K_pu`) is positive definite; every further negative
//!   pivot is an unstable mode. The count comes from the last factorization of the accepted
//!   step (at the last iterate before convergence) and needs a solver that reports its inertia;
//! - **plastic collapse**: a layer whose yielded volume fraction reaches
//!   [`FailureCriteria::collapse_fraction`](crate::model::FailureCriteria) — a yielded band
//!   through the wall;
//! - **limit point**: Newton fails at the smallest step (recorded by the time loop).

use super::simulation::Simulation;
use serde::Serialize;

/// The kinds of failure of a printed structure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureKind {
    /// The tangent lost positive definiteness (buckling).
    LossOfStability,
    /// A layer yielded through (plastic collapse).
    PlasticCollapse,
    /// No equilibrium was found even at the smallest step.
    LimitPoint,
}

impl FailureKind {
    /// The name written to `summary.json` and printed.
    pub fn name(self) -> &'static str {
        match self {
            Self::LossOfStability => "loss_of_stability",
            Self::PlasticCollapse => "plastic_collapse",
            Self::LimitPoint => "limit_point",
        }
    }
}

/// A detected failure of the structure.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FailureEvent {
    /// What failed.
    pub kind: FailureKind,
    /// Time of the accepted step at which it was detected (for a limit point: the last accepted
    /// time).
    pub time: f64,
    /// Accepted step number.
    pub step: usize,
    /// Number of layers with active material (the highest active layer + 1).
    pub layers: usize,
    /// The layer concerned: the lowest yielded-through layer for a collapse, else the top one.
    pub layer: usize,
    /// The evidence (pivot counts, yielded fraction, solver message).
    pub detail: String,
}

/// What the monitor measured at the last accepted step of an activation run.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct StructureState {
    /// Active cells.
    pub active_cells: usize,
    /// Layers with active material.
    pub layers: usize,
    /// Negative pivots of the last factorization beyond the pressure equations (`None`: the
    /// solver does not report its inertia).
    pub unstable_modes: Option<usize>,
    /// Yielded volume fraction of every layer (0 for layers not active yet).
    pub yielded_fraction: Vec<f64>,
}

impl Simulation {
    /// Measures the structure after an accepted step and records the first failure.
    pub(crate) fn monitor_structure(&mut self) {
        let Some(state) = self.activation.as_ref() else { return };
        let criteria = state.schedule.failure;
        let layers = state.top_layer() + 1;
        let unstable_modes = self.unstable_modes();
        let yielded_fraction = self.yielded_fractions();
        let failure = if criteria.stability
            && let Some(modes) = unstable_modes.filter(|&m| m > 0)
        {
            Some((
                FailureKind::LossOfStability,
                layers - 1,
                format!(
                    "{modes} negative pivot(s) of the tangent beyond the {} pressure equations",
                    self.pressure_equations()
                ),
            ))
        } else {
            criteria.collapse_fraction.and_then(|limit| {
                yielded_fraction.iter().position(|&f| f >= limit).map(|layer| {
                    (
                        FailureKind::PlasticCollapse,
                        layer,
                        format!(
                            "{:.1} % of layer {layer} has yielded (collapse at {:.0} %)",
                            100.0 * yielded_fraction[layer],
                            100.0 * limit
                        ),
                    )
                })
            })
        };
        if let Some((kind, layer, detail)) = failure
            && self.failure.is_none()
        {
            self.failure = Some(FailureEvent { kind, time: self.time, step: self.step, layers, layer, detail });
        }
        self.structure =
            StructureState { active_cells: self.model.mesh.n_cells(), layers, unstable_modes, yielded_fraction };
    }

    /// Records a limit point (Newton failed at the smallest step) as the structure's failure.
    pub(crate) fn record_limit_point(&mut self, failure: &super::step::StepFailure) {
        let Some(state) = self.activation.as_ref() else { return };
        if self.failure.is_none() {
            let layers = state.top_layer() + 1;
            self.failure = Some(FailureEvent {
                kind: FailureKind::LimitPoint,
                time: self.time,
                step: self.step,
                layers,
                layer: layers - 1,
                detail: match failure.attempts.last() {
                    Some((dt, why)) => {
                        format!(
                            "no equilibrium after {} attempts, the last at dt = {dt:.3e} s: {why}",
                            failure.attempts.len()
                        )
                    }
                    None => failure.advice.clone(),
                },
            });
        }
    }

    /// Whether the run should stop: a failure was found and the scene asks to stop at one.
    pub(crate) fn stops_on_failure(&self) -> bool {
        self.failure.is_some() && self.activation.as_ref().is_some_and(|s| s.schedule.failure.stop)
    }

    /// Unknown pressures of the current system.
    fn pressure_equations(&self) -> usize {
        self.system.as_ref().map_or(0, |s| {
            (0..s.dofs.n_dofs()).filter(|&d| s.dofs.is_pressure(d) && s.dofs.equation[d].is_some()).count()
        })
    }

    /// Negative pivots beyond the pressure equations in the solver's last factorization.
    fn unstable_modes(&self) -> Option<usize> {
        let inertia = self.plugins.linear_solver.inertia()?;
        Some(inertia.negative.saturating_sub(self.pressure_equations()))
    }

    /// Yielded volume fraction per layer: stress points weighted by their measure, yielded where
    /// the law's `yielded` state field is positive (laws without that field never yield).
    fn yielded_fractions(&self) -> Vec<f64> {
        let Some(state) = self.activation.as_ref() else { return Vec::new() };
        let n_layers = state.n_layers();
        let (mut yielded, mut total) = (vec![0.0; n_layers], vec![0.0; n_layers]);
        let field: Vec<Option<(usize, usize)>> = self
            .blocks
            .iter()
            .map(|b| {
                let fields = b.state_fields();
                let f = fields.iter().position(|f| f.name == "yielded")?;
                Some((fields[..f].iter().map(|f| f.components).sum(), fields.iter().map(|f| f.components).sum()))
            })
            .collect();
        let mut buffer = Vec::new();
        for k in 0..self.points.len() {
            let layer = state.layer(self.points.parts(k)[0].cell);
            let measure = self.geometry.get(k).map_or(0.0, |g| g.reference_measure * self.jacobian[k]);
            total[layer] += measure;
            let block = self.points.block[k];
            if let Some((offset, len)) = field[block] {
                buffer.resize(len, 0.0);
                self.blocks[block].write_state(self.point_slot[k], &mut buffer);
                if buffer[offset] > 0.0 {
                    yielded[layer] += measure;
                }
            }
        }
        yielded.iter().zip(&total).map(|(y, t)| if *t > 0.0 { y / t } else { 0.0 }).collect()
    }
}
