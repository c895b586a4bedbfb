//! Failure detection of printed structures (numerics §14), after every accepted step of a run
//! with element activation:
//!
//! - **loss of stability** (buckling, limit point): the mixed u–p tangent is symmetric with a
//!   negative-definite pressure block, so by Sylvester's law of inertia its LDLᵀ factorization
//!   has exactly one negative pivot per pressure equation while the displacement part (the
//!   Schur complement `K_uu − K_up K_pp⁻¹ K_pu`) is positive definite; every further negative
//!   pivot is an unstable mode. The count comes from the last factorization of the accepted
//!   step (at the last iterate before convergence) and needs a solver that reports its inertia.
//!   The new unstable modes are computed (engine/buckling_mode.rs); modes that move only a few
//!   nodes are local instabilities, recorded in [`StructureState::local_instabilities`] and
//!   warned about, not failures of the structure: their pivots are set aside
//!   ([`StructureState::local_modes`]) and only further ones count;
//! - **plastic collapse**: a layer whose yielded volume fraction reaches
//!   [`FailureCriteria::collapse_fraction`](crate::model::FailureCriteria) — a yielded band
//!   through the wall — or the structure flowing: its mean nodal speed above
//!   [`FailureCriteria::collapse_speed`](crate::model::FailureCriteria) (by default the print's
//!   build speed) at [`RATE_HISTORY`] accepted steps in a row;
//! - **limit point**: no attempt of a step finds an equilibrium even at the smallest step (or the
//!   accepted step collapses), *and* there is evidence that the structure is at a limit point
//!   ([`LimitPointEvidence`]): the tangent of the last attempt's last factorization is indefinite
//!   or singular on the displacements, or the displacement rate of the structure grew over the
//!   last accepted steps ([`RATE_HISTORY`], [`RATE_GROWTH`]). Without evidence the failure is a
//!   numerical one and the run stops with an error (engine/run.rs).

use super::buckling_mode::{BucklingMode, Mechanism};
use super::simulation::Simulation;
use serde::Serialize;

/// Accepted steps whose displacement rates the monitor keeps for the limit-point evidence.
pub const RATE_HISTORY: usize = 3;

/// Growth of the displacement rate over the [`RATE_HISTORY`] last accepted steps (each one
/// faster than the one before, the last at least this factor faster than the first) that counts
/// as evidence of a limit point: the structure accelerates under a load that grows by the same
/// amount per step.
pub const RATE_GROWTH: f64 = 2.0;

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
    /// For a limit point: the evidence that it is one.
    pub evidence: Option<LimitPointEvidence>,
    /// For a loss of stability: the buckling mode of the tangent (`None` for the other kinds,
    /// when its estimate failed, and after a resume from a checkpoint: the shape is not saved).
    pub mode: Option<BucklingMode>,
}

/// Which evidence shows that a structure whose step finds no equilibrium is at a limit point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EvidenceKind {
    /// The last factorization had negative pivots beyond the pressure equations.
    IndefiniteTangent,
    /// The last factorization had pivots that are zero to working precision.
    SingularTangent,
    /// The displacement rate grew over the last accepted steps ([`RATE_GROWTH`]).
    GrowingDisplacementRate,
}

impl EvidenceKind {
    /// The name written to `summary.json` and printed.
    pub fn name(self) -> &'static str {
        match self {
            Self::IndefiniteTangent => "indefinite_tangent",
            Self::SingularTangent => "singular_tangent",
            Self::GrowingDisplacementRate => "growing_displacement_rate",
        }
    }
}

/// The evidence of a limit point: its kind and what was measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LimitPointEvidence {
    /// Which evidence.
    pub kind: EvidenceKind,
    /// The numbers (pivot counts, rates).
    pub detail: String,
}

/// A local instability: an unstable mode of the tangent that moves only a few nodes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LocalInstability {
    /// Time of the accepted step, s.
    pub time: f64,
    /// Accepted step number.
    pub step: usize,
    /// Layers with active material.
    pub layers: usize,
    /// Eigenvalue of the displacement Schur complement, N/m.
    pub eigenvalue: f64,
    /// How many nodes take part (`P·N`).
    pub participating_nodes: f64,
    /// Where it moves most (m).
    pub location: [f64; 3],
    /// Share of its deformation in yielded material.
    pub yielded_share: f64,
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
    /// Yielded volume fraction of every printed layer (`layers` entries, lowest first).
    pub yielded_fraction: Vec<f64>,
    /// Displacement rate `max_a |Δu_a| / Δt` (m/s) of the last accepted steps, oldest first (at
    /// most [`RATE_HISTORY`]).
    pub displacement_rates: Vec<f64>,
    /// Mean speed `Σ_a |Δu_a| / (N Δt)` (m/s) of the structure's `N` nodes (those active at the
    /// start of each step) at the last accepted steps, oldest first (at most [`RATE_HISTORY`]):
    /// the measure of [`FailureCriteria::collapse_speed`](crate::model::FailureCriteria).
    pub mean_speeds: Vec<f64>,
    /// Negative pivots beyond the pressure equations that belong to local instabilities (set
    /// aside by the stability check; it drops when they restabilise).
    pub local_modes: usize,
    /// The local instabilities found (engine/buckling_mode.rs), in order.
    pub local_instabilities: Vec<LocalInstability>,
    /// Accepted steps at which loss of stability could not be checked although the scene asks
    /// for it: the solver gave no inertia (an LU factorization: `faer_lu`, or `faer_ldlt` that
    /// fell back to LU on an unsymmetric or non-quasi-definite matrix).
    pub stability_unchecked_steps: usize,
}

impl Simulation {
    /// Measures the structure after an accepted step of size `h`, whose first `settled_cells`
    /// cells were active at its start, and records the first failure; an error when a stress
    /// point has no geometry (the measures would be wrong).
    pub(crate) fn monitor_structure(&mut self, h: f64, settled_cells: usize) -> Result<(), String> {
        let Some(state) = self.activation.as_ref() else { return Ok(()) };
        let criteria = state.schedule.failure;
        let layers = state.top_layer() + 1;
        let unstable_modes = self.unstable_modes();
        let yielded_fraction = self.yielded_fractions()?;
        let (rate, speed) = self.nodal_speeds(h, settled_cells);
        let mut displacement_rates = std::mem::take(&mut self.structure.displacement_rates);
        let mut mean_speeds = std::mem::take(&mut self.structure.mean_speeds);
        for (history, value) in [(&mut displacement_rates, rate), (&mut mean_speeds, speed)] {
            history.push(value);
            if history.len() > RATE_HISTORY {
                history.remove(0);
            }
        }
        let stability_unchecked_steps =
            self.structure.stability_unchecked_steps + usize::from(criteria.stability && unstable_modes.is_none());
        let (mut local_modes, mut local_instabilities) =
            (self.structure.local_modes, std::mem::take(&mut self.structure.local_instabilities));
        let buckling = match unstable_modes.filter(|_| criteria.stability && self.failure.is_none()) {
            Some(modes) if modes > local_modes => {
                self.classify_unstable_modes(modes, layers, &mut local_modes, &mut local_instabilities)
            }
            Some(modes) => {
                local_modes = modes;
                None
            }
            None => None,
        };
        let flowing = criteria
            .collapse_speed
            .filter(|&v| mean_speeds.len() == RATE_HISTORY && mean_speeds.iter().all(|&r| r > v));
        let failure = if let Some((detail, mode)) = buckling {
            Some((FailureKind::LossOfStability, layers - 1, detail, mode))
        } else if let Some(speed) = flowing {
            let (layer, fraction) =
                yielded_fraction.iter().copied().enumerate().fold((0, 0.0), |m, f| if f.1 > m.1 { f } else { m });
            Some((
                FailureKind::PlasticCollapse,
                layer,
                format!(
                    "the structure flows: its mean nodal speed at the last {RATE_HISTORY} accepted steps {} m/s, \
                     faster than the collapse speed {speed:.3e} m/s (the most yielded layer, {layer}, {:.1} % yielded)",
                    mean_speeds.iter().map(|r| format!("{r:.3e}")).collect::<Vec<_>>().join(", "),
                    100.0 * fraction
                ),
                None,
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
                        None,
                    )
                })
            })
        };
        if let Some((kind, layer, detail, mode)) = failure
            && self.failure.is_none()
        {
            self.failure = Some(FailureEvent {
                kind,
                time: self.time,
                step: self.step,
                layers,
                layer,
                detail,
                evidence: None,
                mode,
            });
        }
        self.structure = StructureState {
            active_cells: self.model.mesh.n_cells(),
            layers,
            unstable_modes,
            yielded_fraction,
            displacement_rates,
            mean_speeds,
            local_modes,
            local_instabilities,
            stability_unchecked_steps,
        };
        Ok(())
    }

    /// Computes the `modes` unstable modes of the last factorization, `local_modes` of which were
    /// local instabilities before: when every one is local, records the new ones and sets them
    /// aside (`None`); otherwise the loss of stability's detail and its first structural mode.
    fn classify_unstable_modes(
        &mut self,
        modes: usize,
        layers: usize,
        local_modes: &mut usize,
        local_instabilities: &mut Vec<LocalInstability>,
    ) -> Option<(String, Option<BucklingMode>)> {
        let pivots = format!(
            "{modes} negative pivot(s) of the tangent beyond the {} pressure equations",
            self.pressure_equations()
        );
        let found = match self.buckling_modes(modes) {
            Ok(found) => found,
            Err(e) => return Some((format!("{pivots}; the buckling mode could not be estimated: {e}"), None)),
        };
        match found.iter().position(|m| m.mechanism != Mechanism::LocalInstability) {
            None if found.len() == modes => {
                for m in &found[..modes - *local_modes] {
                    local_instabilities.push(LocalInstability {
                        time: self.time,
                        step: self.step,
                        layers,
                        eigenvalue: m.eigenvalue,
                        participating_nodes: m.participating_nodes,
                        location: m.location,
                        yielded_share: m.yielded_share,
                    });
                }
                *local_modes = modes;
                None
            }
            None => {
                let detail = format!("{pivots}; the Lanczos iteration resolved {} of them, all local", found.len());
                Some((detail, found.into_iter().next()))
            }
            Some(k) => {
                let local = if *local_modes > 0 {
                    format!(" ({} of them local instabilities)", *local_modes)
                } else {
                    String::new()
                };
                Some((format!("{pivots}{local}"), found.into_iter().nth(k)))
            }
        }
    }

    /// The warnings of the structure monitor for `summary.json` and the terminal: the stability
    /// check asked for but not done at some steps (no inertia), and the local instabilities.
    pub fn structure_warnings(&self) -> Vec<String> {
        let local = &self.structure.local_instabilities;
        let local_warning = local.first().map(|first| {
            format!(
                "{} local instabilit{} (unstable modes of a few nodes, not failures of the structure; \
                 structure.local_instabilities in summary.json), the first at t = {:.4e} s with {} layers: {:.0} nodes \
                 around ({:.4}, {:.4}, {:.4}) m, {:.0} % of its deformation in yielded material",
                local.len(),
                if local.len() == 1 { "y" } else { "ies" },
                first.time,
                first.layers,
                first.participating_nodes,
                first.location[0],
                first.location[1],
                first.location[2],
                100.0 * first.yielded_share
            )
        });
        self.stability_warning().into_iter().chain(local_warning).collect()
    }

    /// The warning when the scene asks for the stability check but the solver gave no inertia at
    /// some accepted steps; `None` otherwise.
    fn stability_warning(&self) -> Option<String> {
        let n = self.structure.stability_unchecked_steps;
        (n > 0).then(|| {
            format!(
                "activation.stability = true, but loss of stability was NOT checked at {n} of {} accepted steps: \
                 linear solver `{}` gave no inertia there (an LU factorization); use `faer_ldlt` on a symmetric \
                 problem, or set activation.stability = false",
                self.counters.steps,
                self.plugins.linear_solver.name()
            )
        })
    }

    /// `(max_a |Δu_a| / h, Σ_a |Δu_a| / (N h))` over the `N` nodes of the first `settled_cells`
    /// cells (those active at the start of the accepted step of size `h`; the unknowns still hold
    /// its `Δu`), m/s. The nodes activated in the step are left out: a fresh layer settles onto
    /// the structure in its first step (the 250 mm square of examples/07: its top nodes move
    /// 0.86 mm in their first 2.4 s step), which is not a motion of the structure. The maximum is
    /// local (the young corner under the nozzle of that square: 4.8e-4 m/s at 25 layers); the mean
    /// is the structure's own speed.
    fn nodal_speeds(&self, h: f64, settled_cells: usize) -> (f64, f64) {
        let dim = self.dim();
        let mesh = &self.model.mesh;
        let mut settled = vec![false; mesh.n_nodes()];
        (0..settled_cells.min(mesh.n_cells())).for_each(|c| mesh.cell(c).iter().for_each(|&a| settled[a] = true));
        let du = self.attempt.unknowns.chunks(dim + 1).zip(&settled).filter(|(_, s)| **s);
        let (max, sum, n) = du
            .map(|(u, _)| u[..dim].iter().map(|x| x * x).sum::<f64>().sqrt())
            .fold((0.0, 0.0, 0usize), |(m, s, n), v| (f64::max(m, v), s + v, n + 1));
        (max / h, if n > 0 { sum / (n as f64 * h) } else { 0.0 })
    }

    /// Whether the structure monitor checks loss of stability (element activation with
    /// `activation.stability`).
    pub(crate) fn checks_stability(&self) -> bool {
        self.activation.as_ref().is_some_and(|s| s.schedule.failure.stability)
    }

    /// Factorizes the effective matrix assembled at the current iterate (the tangent of an
    /// attempt accepted without a solve), so that [`Simulation::monitor_structure`] reads the
    /// inertia of the accepted state's own system.
    pub(crate) fn factorize_tangent(&mut self) -> Result<(), String> {
        let system = self.attempt.system.as_ref().ok_or("no linear system to factorize")?;
        self.plugins.linear_solver.factorize(&system.pattern, &system.values)
    }

    /// The evidence that the structure is at a limit point after a step found no equilibrium,
    /// if there is any: first, when the last attempt `factorized` its tangent, the inertia of
    /// that last factorization (at its last solved iterate; indefinite or singular on the
    /// displacements), then the growth of the displacement rate over the last accepted steps
    /// (from a rate > 0: a step in which nothing moved is no reference).
    pub(crate) fn limit_point_evidence(&self, factorized: bool) -> Option<LimitPointEvidence> {
        if let Some(inertia) = self.plugins.linear_solver.inertia().filter(|_| factorized) {
            let pressure = self.pressure_equations();
            let modes = inertia.negative.saturating_sub(pressure).saturating_sub(self.structure.local_modes);
            if modes > 0 {
                return Some(LimitPointEvidence {
                    kind: EvidenceKind::IndefiniteTangent,
                    detail: format!(
                        "the last factorization of the last attempt has {modes} negative pivot(s) beyond the \
                         {pressure} pressure equations and the {} of local instabilities",
                        self.structure.local_modes
                    ),
                });
            }
            if inertia.zero > 0 {
                return Some(LimitPointEvidence {
                    kind: EvidenceKind::SingularTangent,
                    detail: format!("the last factorization of the last attempt has {} zero pivot(s)", inertia.zero),
                });
            }
        }
        let rates = &self.structure.displacement_rates;
        let growing = rates.len() == RATE_HISTORY
            && rates[0] > 0.0
            && rates.windows(2).all(|w| w[1] > w[0])
            && rates[RATE_HISTORY - 1] >= RATE_GROWTH * rates[0];
        growing.then(|| LimitPointEvidence {
            kind: EvidenceKind::GrowingDisplacementRate,
            detail: format!(
                "the displacement rate max |Δu|/Δt of the last {RATE_HISTORY} accepted steps grew: {} m/s",
                rates.iter().map(|r| format!("{r:.3e}")).collect::<Vec<_>>().join(" → ")
            ),
        })
    }

    /// Records a limit point (no equilibrium at the smallest step, with `evidence`) as the
    /// structure's failure.
    pub(crate) fn record_limit_point(
        &mut self,
        failure: &super::step_failure::StepFailure,
        evidence: LimitPointEvidence,
    ) {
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
                evidence: Some(evidence),
                mode: None,
            });
        }
    }

    /// Whether the run should stop: a failure was found and the scene asks to stop at one.
    pub(crate) fn stops_on_failure(&self) -> bool {
        self.failure.is_some() && self.activation.as_ref().is_some_and(|s| s.schedule.failure.stop)
    }

    /// Unknown pressures of the current system.
    fn pressure_equations(&self) -> usize {
        self.attempt.system.as_ref().map_or(0, |s| {
            (0..s.dofs.n_dofs()).filter(|&d| s.dofs.is_pressure(d) && s.dofs.equation[d].is_some()).count()
        })
    }

    /// Negative pivots beyond the pressure equations in the solver's last factorization.
    pub(crate) fn unstable_modes(&self) -> Option<usize> {
        let inertia = self.plugins.linear_solver.inertia()?;
        Some(inertia.negative.saturating_sub(self.pressure_equations()))
    }

    /// Yielded volume fraction per layer: stress points weighted by their measure, yielded where
    /// [`Simulation::yielded_points`] says so.
    fn yielded_fractions(&self) -> Result<Vec<f64>, String> {
        let Some(state) = self.activation.as_ref() else { return Ok(Vec::new()) };
        let n_layers = state.n_layers();
        let (mut yielded, mut total) = (vec![0.0; n_layers], vec![0.0; n_layers]);
        for (k, is_yielded) in self.yielded_points().into_iter().enumerate() {
            let layer = state.layer(self.material.points.parts(k)[0].cell);
            let geometry = self.material.geometry.get(k).ok_or_else(|| {
                format!("stress point {k} of {} has no geometry for its measure", self.material.points.len())
            })?;
            let measure = geometry.reference_measure * self.jacobian[k];
            total[layer] += measure;
            if is_yielded {
                yielded[layer] += measure;
            }
        }
        let printed = state.top_layer() + 1;
        Ok(yielded.iter().zip(&total).take(printed).map(|(y, t)| if *t > 0.0 { y / t } else { 0.0 }).collect())
    }

    /// Whether each stress point has yielded: the law's `yielded` state field is positive (laws
    /// without that field never yield).
    pub(crate) fn yielded_points(&self) -> Vec<bool> {
        let field: Vec<Option<(usize, usize)>> = self
            .material
            .blocks
            .iter()
            .map(|b| {
                let fields = b.state_fields();
                let f = fields.iter().position(|f| f.name == "yielded")?;
                Some((fields[..f].iter().map(|f| f.components).sum(), fields.iter().map(|f| f.components).sum()))
            })
            .collect();
        let mut buffer = Vec::new();
        (0..self.material.points.len())
            .map(|k| {
                let block = self.material.points.block[k];
                field[block].is_some_and(|(offset, len)| {
                    buffer.resize(len, 0.0);
                    self.material.blocks[block].write_state(self.material.slots[k], &mut buffer);
                    buffer[offset] > 0.0
                })
            })
            .collect()
    }
}
