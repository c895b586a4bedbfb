//! The kinetic-energy bound of a dynamic run: a step is accepted only if the kinetic energy the
//! steps have given the body stays within twice the energy that was supplied to it.
//!
//! Newton's test is relative to the step's first residual (engine/newton.rs), so it cannot tell a
//! converged step of a blown-up state from a physical one: when grid-scale noise makes the
//! velocities large, the inertia of the predictor makes the first residual as large, and a step is
//! accepted whatever its state. Energy can tell. Over the steps of a run, the work of the loads
//! and of the prescribed motions `W` goes into kinetic energy `K`, stored energy `Ψ ≥ 0` and
//! dissipation `D ≥ 0` (the material is elastic-viscoplastic and starts stress-free; α-Bossak with
//! `α ≤ 0` dissipates too): `K − K_0 = W − Ψ − D ≤ W`. A state whose kinetic energy exceeds
//! `K_0 + W` has been given energy by the numerics.
//!
//! Only the changes over the steps, the solution of the equations of motion, are summed: the
//! kinetic energy a remesh, the inlet's new rows, element activation or the contact settling
//! change between steps is not (a remesh or the inlet also changes the mass, so `K` changes
//! without a force doing work). What a remesh does to the stored energy (a volume state projected
//! out of agreement with the pressure) is not measured either; a step that turns it into motion is
//! counted, which is how a remeshed run that blows up is caught.
//!
//! The balance is summed at the end of every accepted step over the free dofs, the motion the
//! equations of motion determine: `ΔK = ½ Σ_free m (v_{n+1}² − v_n²)` with the step's lumped mass
//! `m`, and `W = Σ Δu · f_ext + Σ_c Δu_c (s_c − m_c a_int,c)` with the loads `f_ext` (gravity, body
//! force, surface loads) at the end of the step and, at the prescribed dofs `c` (Dirichlet
//! conditions, contact, inlet), the force the support exerts on the material,
//! `s_c − m_c a_int,c = f_int,c − f_ext,c`: the reaction of the last residual
//! ([`Simulation::support_forces`]) without the support node's own inertia. A prescribed node's velocity is the integrator's update
//! of a motion it did not solve for and rings about the prescribed one (engine/contact.rs);
//! counted, it put the kinetic energy of an impulsively pushed block at 1.25 times the work
//! (tests/tests/energy_bound.rs). Under gravity the work `m g · Δu` is exact; the end-of-step
//! forces make the work of moving supports and time-dependent loads first order in the step.

use super::newton::NewtonFailure;
use super::simulation::Simulation;

/// The kinetic energy and the work summed over the accepted steps of a dynamic run (zero for a
/// quasi-static one). Energies are in J (J/m in 2D).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EnergyBalance {
    /// Kinetic energy at the start of the first step, `K_0`.
    pub initial_kinetic: f64,
    /// Sum over the accepted steps of the change of kinetic energy over the step.
    pub kinetic_gain: f64,
    /// Sum over the accepted steps of the work of the loads and of the prescribed motions.
    pub work: f64,
}

/// What an accepted attempt adds to the [`EnergyBalance`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct StepEnergy {
    /// Kinetic energy at the start of the step.
    start: f64,
    /// Change of kinetic energy over the step.
    gain: f64,
    /// Work of the loads and of the prescribed motions over the step.
    work: f64,
}

impl EnergyBalance {
    /// Kinetic energy as the steps made it, `K_0 + Σ ΔK`.
    pub fn kinetic(&self) -> f64 {
        self.initial_kinetic + self.kinetic_gain
    }

    /// Energy supplied to the body, `K_0 + W`.
    pub fn supplied(&self) -> f64 {
        self.initial_kinetic + self.work
    }

    /// The balance after `step`; the first step of a run sets `K_0`.
    fn after(self, step: StepEnergy, first: bool) -> Self {
        Self {
            initial_kinetic: if first { step.start } else { self.initial_kinetic },
            kinetic_gain: self.kinetic_gain + step.gain,
            work: self.work + step.work,
        }
    }
}

/// Largest ratio of the kinetic energy to the energy supplied, `K_0 + Σ ΔK ≤ 2 (K_0 + W)`.
/// Physically the ratio is at most 1 (module docs); the discrete one exceeds 1 by the first-order
/// error of the end-of-step work of moving supports and the stored energy the remeshes change.
/// Measured largest ratios: 0.9984 on the no-slip dam break at α = −0.3, 0.9996 and 0.9998 on
/// the frictionless one at `a/10` and `a/20`, 1.0007 on the no-slip one at α = −0.1 before its tip blows up
/// (tests/tests/dam_break.rs), 0.97 on a block pushed impulsively by a support
/// (tests/tests/energy_bound.rs). A state above twice the supply has been given as much energy
/// again as the loads supplied, which no discretisation error of a run that resolves its motion
/// does; the blown-up α = −0.1 dam break passes 1.03, 1.08, 1.40, 1.95 and 3.0 within 2 ms, and
/// without the bound its kinetic energy reached 1.6e8 J/m (docs/robustness.md).
const KINETIC_ENERGY_FACTOR: f64 = 2.0;

/// Whether `balance` breaks the bound [`KINETIC_ENERGY_FACTOR`], with `floor` the energy below
/// which kinetic energy is round-off (a body at rest without loads supplies nothing).
fn energy_created(balance: &EnergyBalance, floor: f64) -> bool {
    let bound = KINETIC_ENERGY_FACTOR * balance.supplied().max(0.0) + floor;
    // A kinetic energy that is NaN breaks it too.
    balance.kinetic().is_nan() || balance.kinetic() > bound
}

impl Simulation {
    /// The energy of the converged attempt of size `dt` (at the current unknowns, with
    /// [`Simulation::support_forces`] from its last residual); an [`NewtonFailure::EnergyGrowth`]
    /// when it would break the bound [`KINETIC_ENERGY_FACTOR`]. Quasi-static runs have no kinetic
    /// energy: nothing to check.
    pub(crate) fn check_energy(&mut self, time: f64, dt: f64) -> Result<StepEnergy, NewtonFailure> {
        if !self.plugins.integrator.has_inertia() {
            return Ok(StepEnergy::default());
        }
        let step = self.step_energy(time, dt);
        let balance = self.energy.after(step, self.step == 0);
        // The energy of the model's scales (force `G L^(d-1)` times length `L`): the absolute
        // tolerance of Newton's test in energy.
        let floor = self.settings.absolute_tolerance * self.scales.force * self.scales.length;
        if energy_created(&balance, floor) {
            return Err(NewtonFailure::EnergyGrowth { kinetic: balance.kinetic(), supplied: balance.supplied() });
        }
        Ok(step)
    }

    /// Adds the energy of the accepted step to the run's balance.
    pub(crate) fn record_energy(&mut self, step: StepEnergy) {
        self.energy = self.energy.after(step, self.step == 0);
    }

    /// The run's energy balance at the last accepted step.
    pub fn energy_balance(&self) -> EnergyBalance {
        self.energy
    }

    /// Kinetic energy of the free dofs at the start of a step of size `dt` ending at `time` and at
    /// the current unknowns, its change over the step, and the work done on them (module docs).
    fn step_energy(&mut self, time: f64, dt: f64) -> StepEnergy {
        let dim = self.dim();
        let per = dim + 1;
        let mass = self.lumped_mass();
        let kinematics = self.end_of_step_kinematics(dt);
        let loads = self.external_forces(time, &mass);
        let system = self.attempt.system.as_ref().expect("system built");
        let (mut start, mut end, mut work) = (0.0, 0.0, 0.0);
        for (node, m) in mass.iter().enumerate() {
            for i in 0..dim {
                let (k, d) = (node * dim + i, node * per + i);
                work += self.attempt.unknowns[d] * loads[d];
                if system.prescribed[d] {
                    work += self.attempt.unknowns[d] * (self.reactions.supports[d] - m * kinematics.inertia[k]);
                } else {
                    start += 0.5 * m * self.velocity[k] * self.velocity[k];
                    end += 0.5 * m * kinematics.velocity[k] * kinematics.velocity[k];
                }
            }
        }
        StepEnergy { start, gain: end - start, work }
    }

    /// The loads `f_ext` at every dof at `time` (gravity on the lumped `mass`, the body force, the
    /// surface loads at the current unknowns), from the terms the assembly adds to the residual.
    fn external_forces(&mut self, time: f64, mass: &[f64]) -> Vec<f64> {
        let dim = self.dim();
        let per = dim + 1;
        let mut residual = vec![0.0; self.attempt.unknowns.len()];
        self.add_body_force(time, &mut residual);
        let g = self.gravity(time);
        for (node, m) in mass.iter().enumerate() {
            for i in 0..dim {
                residual[node * per + i] -= m * g[i];
            }
        }
        let mut system = self.attempt.system.take().expect("system built");
        self.add_surface_loads(time, &mut residual, &mut system, false);
        self.attempt.system = Some(system);
        residual.iter().map(|r| -r).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::{EnergyBalance, StepEnergy, energy_created};

    /// Kinetic energy up to twice the energy supplied passes, above it fails; a run without
    /// supply (no loads, at rest) fails only above the floor; negative work (supports that
    /// brake the body) supplies nothing; NaN fails. The first step sets the initial kinetic
    /// energy, which counts as supplied: a body launched with `K_0 = 5` that keeps it passes.
    #[test]
    fn kinetic_energy_is_bounded_by_twice_the_energy_supplied() {
        let balance = |kinetic_gain: f64, work: f64| EnergyBalance { initial_kinetic: 0.0, kinetic_gain, work };
        let floor = 1e-9;
        assert!(!energy_created(&balance(2.0 * 3.0, 3.0), floor), "K = 2 W");
        assert!(energy_created(&balance(2.0 * 3.0 + 2e-9, 3.0), floor), "K above 2 W + floor");
        assert!(!energy_created(&balance(0.5e-9, 0.0), floor), "round-off at rest");
        assert!(energy_created(&balance(2e-9, 0.0), floor), "above the floor without supply");
        assert!(energy_created(&balance(1.0, -3.0), floor), "braking supplies nothing");
        assert!(energy_created(&balance(f64::NAN, 3.0), floor), "NaN");
        let launched = EnergyBalance::default().after(StepEnergy { start: 5.0, gain: -0.1, work: 0.0 }, true);
        assert_eq!(launched, EnergyBalance { initial_kinetic: 5.0, kinetic_gain: -0.1, work: 0.0 });
        assert!(!energy_created(&launched, floor));
        let later = launched.after(StepEnergy { start: 99.0, gain: 5.0, work: 0.0 }, false);
        assert_eq!(later.initial_kinetic, 5.0, "K_0 is set by the first step only");
        assert!(!energy_created(&later, floor), "K = 9.9 ≤ 2 K_0");
        assert!(energy_created(&later.after(StepEnergy { start: 0.0, gain: 0.2, work: 0.0 }, false), floor));
    }
}
