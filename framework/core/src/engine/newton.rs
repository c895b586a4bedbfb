//! Newton–Raphson on `(Δu, p)` for one attempt of one time step.

use super::assemble::{EvaluationFailure, StepContext};
use super::simulation::Simulation;
use super::stats::Phase;
use serde::Serialize;
use std::time::Instant;

/// Norms of one Newton iterate, split by field.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct IterationNorms {
    /// Euclidean norm of the momentum residual over the free displacement equations.
    pub residual_u: f64,
    /// Norm of the pressure-equation residual over the free pressure equations.
    pub residual_p: f64,
    /// Norm of the displacement correction solved from this residual (0 at the last iterate).
    pub correction_u: f64,
    /// Norm of the pressure correction.
    pub correction_p: f64,
}

/// Why an attempt failed.
#[derive(Debug, Clone, PartialEq)]
pub enum NewtonFailure {
    /// Inverted cell or material failure.
    Evaluation(EvaluationFailure),
    /// NaN or infinity in the residual.
    NotFinite,
    /// Residual grew beyond the divergence factor.
    Diverged {
        /// Residual norm reached.
        residual: f64,
        /// First residual norm.
        first: f64,
    },
    /// The iteration cap was reached.
    IterationCap {
        /// Last residual norms.
        last: IterationNorms,
    },
    /// The linear solver failed.
    LinearSolver(String),
    /// A process function (nozzle path, inlet rate, obstacle motion) failed.
    Process(String),
}

impl std::fmt::Display for NewtonFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Evaluation(e) => write!(f, "{e}"),
            Self::NotFinite => write!(f, "residual is not finite (NaN or infinity)"),
            Self::Diverged { residual, first } => {
                write!(f, "residual grew from {first:.3e} to {residual:.3e}: diverging")
            }
            Self::IterationCap { last } => write!(
                f,
                "no convergence within the iteration cap (last |R_u| = {:.3e}, |R_p| = {:.3e}, |du| = {:.3e})",
                last.residual_u, last.residual_p, last.correction_u
            ),
            Self::LinearSolver(e) => write!(f, "linear solver: {e}"),
            Self::Process(e) => write!(f, "process: {e}"),
        }
    }
}

/// Outcome of a converged attempt.
#[derive(Debug, Clone, PartialEq)]
pub struct NewtonReport {
    /// Norms per iterate (the last one is the accepted state).
    pub iterations: Vec<IterationNorms>,
}

impl NewtonReport {
    /// Number of linear solves.
    pub fn solves(&self) -> usize {
        self.iterations.len().saturating_sub(1)
    }
}

fn norms(residual: &[f64], system: &super::system::LinearSystem) -> (f64, f64) {
    let (mut u, mut p) = (0.0, 0.0);
    for (d, eq) in system.dofs.equation.iter().enumerate() {
        if eq.is_some() {
            let r2 = residual[d] * residual[d];
            if system.dofs.is_pressure(d) { p += r2 } else { u += r2 }
        }
    }
    (u.sqrt(), p.sqrt())
}

impl Simulation {
    /// Newton iterations from the predicted unknowns; the first correction also applies the
    /// pending Dirichlet increments (linearised predictor). Converged when, for both fields, the
    /// residual is below `rtol ×` the first residual (or the absolute floor) and the last
    /// correction is below `rtol ×` the size of the step's solution (or the floor). The residual is
    /// always evaluated at the accepted iterate, so the stored stresses belong to it.
    pub(crate) fn newton(&mut self, ctx: StepContext) -> Result<NewtonReport, NewtonFailure> {
        let s = self.settings;
        let floor = |scale: f64| s.absolute_tolerance * scale;
        let n_dofs = self.unknowns.len();
        let mut residual = vec![0.0; n_dofs];
        let mut iterations: Vec<IterationNorms> = Vec::new();
        let mut first: Option<(f64, f64)> = None;
        let mut last_correction = (f64::INFINITY, f64::INFINITY);
        let pending = std::mem::take(&mut self.pending_dirichlet);
        let mut has_pending = pending.iter().any(|d| *d != 0.0);
        for _ in 0..=s.max_iterations {
            self.update_stresses(ctx, true).map_err(NewtonFailure::Evaluation)?;
            self.assemble(ctx, &mut residual, true, has_pending.then_some(pending.as_slice()));
            let system = self.system.as_ref().expect("system built");
            let (ru, rp) = norms(&residual, system);
            if !ru.is_finite() || !rp.is_finite() {
                return Err(NewtonFailure::NotFinite);
            }
            let (ru0, rp0) = *first.get_or_insert((ru, rp));
            let ok_res_u = ru <= (s.relative_tolerance * ru0).max(floor(self.scales.force));
            let ok_res_p = rp <= (s.relative_tolerance * rp0).max(floor(self.scales.volume));
            let (size_u, size_p) = self.solution_size(system);
            let ok_cor_u = last_correction.0 <= (s.relative_tolerance * size_u).max(floor(self.scales.length));
            let ok_cor_p = last_correction.1 <= (s.relative_tolerance * size_p).max(floor(self.scales.pressure));
            let predictor_exact =
                iterations.is_empty() && ru <= floor(self.scales.force) && rp <= floor(self.scales.volume);
            iterations.push(IterationNorms { residual_u: ru, residual_p: rp, correction_u: 0.0, correction_p: 0.0 });
            if (ok_res_u && ok_res_p && ok_cor_u && ok_cor_p) || predictor_exact {
                self.support_forces = residual;
                return Ok(NewtonReport { iterations });
            }
            let r_total = ru.hypot(rp);
            let r_first = ru0.hypot(rp0);
            if iterations.len() > 1 && r_total > s.divergence_factor * r_first.max(floor(self.scales.force)) {
                return Err(NewtonFailure::Diverged { residual: r_total, first: r_first });
            }
            if iterations.len() > s.max_iterations {
                break;
            }
            let correction = self.solve_correction(&residual)?;
            if has_pending {
                for (u, d) in self.unknowns.iter_mut().zip(&pending) {
                    *u += d;
                }
                has_pending = false;
            }
            if let Some(cond) = &self.condensation {
                cond.expand_unknowns(&mut self.unknowns);
            }
            last_correction = correction;
            let last = iterations.last_mut().expect("pushed above");
            last.correction_u = correction.0;
            last.correction_p = correction.1;
            self.counters.newton_iterations += 1;
        }
        // The last iterate was not solved: report the correction that led to it.
        let mut last = *iterations.last().expect("at least one iterate");
        (last.correction_u, last.correction_p) = last_correction;
        Err(NewtonFailure::IterationCap { last })
    }

    /// Norms of the free part of the step's solution: `|Δu|` and `|p|`.
    fn solution_size(&self, system: &super::system::LinearSystem) -> (f64, f64) {
        let (mut u, mut p) = (0.0, 0.0);
        for (d, eq) in system.dofs.equation.iter().enumerate() {
            if eq.is_some() {
                let x2 = self.unknowns[d] * self.unknowns[d];
                if system.dofs.is_pressure(d) { p += x2 } else { u += x2 }
            }
        }
        (u.sqrt(), p.sqrt())
    }

    /// Factorizes the effective matrix, solves `K δ = -R` and applies `δ`; returns `(|δu|, |δp|)`.
    fn solve_correction(&mut self, residual: &[f64]) -> Result<(f64, f64), NewtonFailure> {
        let start = Instant::now();
        let system = self.system.as_ref().expect("system built");
        let mut rhs = vec![0.0; system.dofs.n_equations];
        for (d, eq) in system.dofs.equation.iter().enumerate() {
            if let Some(e) = eq {
                rhs[*e] = -residual[d];
            }
        }
        let solver = &mut self.plugins.linear_solver;
        let result = solver.factorize(&system.pattern, &system.values).and_then(|()| solver.solve(&mut rhs));
        self.phase_times.add(Phase::Solve, start);
        result.map_err(NewtonFailure::LinearSolver)?;
        let (mut du, mut dp) = (0.0, 0.0);
        for (d, eq) in system.dofs.equation.iter().enumerate() {
            if let Some(e) = eq {
                self.unknowns[d] += rhs[*e];
                if system.dofs.is_pressure(d) { dp += rhs[*e] * rhs[*e] } else { du += rhs[*e] * rhs[*e] }
            }
        }
        Ok((du.sqrt(), dp.sqrt()))
    }
}
