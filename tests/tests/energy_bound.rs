//! The kinetic-energy bound of accepted steps (framework/core/src/engine/energy.rs): a dynamic
//! run's kinetic energy, as its steps made it, stays within twice the energy supplied (initial
//! kinetic energy, work of the loads and of the prescribed motions).
//!
//! Both sides are checked: a blown-up run ends as a numerical failure of kind `EnergyGrowth`,
//! and physical runs, in which every joule of kinetic energy comes from gravity, a traction or a
//! moving support, keep `K ≤ K_0 + W` (a missing or mis-signed work term would break these).

use nalgebra::Vector3;
use strata::engine::{RunControl, RunError, Simulation, StepFailureKind, run};
use strata::mesh::rectangle_mesh;
use strata::model::{Amplitude, Model, Prescribed};
use strata_tests::{add_traction, dynamic, elastic};

const GRAVITY: f64 = 9.81;

/// A 0.1 m square of soft elastic material (K = 1 MPa, G = 0.1 MPa, ρ = 1000 kg/m³; 4 × 4
/// squares), α-Bossak with parameter `alpha`.
fn block(alpha: f64, set_up: impl FnOnce(&mut Model)) -> Simulation {
    let mesh = rectangle_mesh([0.0, 0.0], [0.1, 0.1], [4, 4]);
    let mut model = Model::new(mesh, elastic(1.0e6, 1.0e5, 1000.0));
    set_up(&mut model);
    dynamic(model, alpha)
}

/// The block clamped at its base under gravity.
fn clamped_under_gravity(model: &mut Model) {
    model.fix("bottom").unwrap();
    model.gravity = Some(Vector3::new(0.0, -GRAVITY, 0.0));
}

/// `K / (K_0 + W)` of the run so far.
fn energy_ratio(sim: &Simulation) -> f64 {
    let balance = sim.energy_balance();
    balance.kinetic() / balance.supplied()
}

/// α = +0.1 is outside Bossak's range `[−1/3, 0]`: negative numerical damping, the modes with
/// `ω Δt ≫ 1` grow instead of decaying. Under gravity with Δt = 10 ms (`ω Δt` ≈ 20 for the
/// cell-size modes) the clamped block's kinetic energy grows while gravity does no net work (the
/// block is thrown up and down). Newton converges at every step: before the energy bound every
/// step was accepted (measured with the bound switched off: 93 steps to t = 0.537 s, the kinetic
/// energy growing to 4.7e4 J/m while the energy supplied stayed below 0.03 J/m, then no
/// convergence at any step size). Now the step from t = 0.09 s, which would bring the kinetic
/// energy to 2.2e-3 J/m against −1.1e-3 J/m supplied, fails with the kind and the reason of the
/// bound, without cuts. The same block with α = −0.3 runs to the end with `K ≤ W`.
#[test]
fn amplifying_integrator_ends_as_energy_growth() {
    let control = RunControl { end_time: 1.0, dt: 1.0e-2 };
    let mut stable = block(-0.3, clamped_under_gravity);
    run(&mut stable, control, &mut ()).expect("α = −0.3 is stable");
    eprintln!("α = −0.3: K/W = {}", energy_ratio(&stable));
    assert!(energy_ratio(&stable) <= 1.0, "K/W = {}", energy_ratio(&stable));

    let mut amplified = block(0.1, clamped_under_gravity);
    let outcome = run(&mut amplified, control, &mut ());
    let ratio = energy_ratio(&amplified);
    let Err(RunError::Step(failure)) = outcome else {
        panic!("the amplified run must stop: {outcome:?} at t = {}, K/W = {ratio:e}", amplified.time)
    };
    eprintln!("{failure}\nafter step {}, K/W = {ratio}", amplified.step);
    assert_eq!(failure.kind, StepFailureKind::EnergyGrowth);
    assert!(failure.to_string().starts_with("numerical failure (kinetic energy the loads did not supply)"));
    assert_eq!(failure.attempts.len(), 1, "an energy growth is not cut: {failure}");
    let (_, why) = &failure.attempts[0];
    assert!(why.starts_with("converged, but the kinetic energy"), "{failure}");
    assert!(failure.time > 0.0 && failure.time < 0.5, "t = {}", failure.time);
    // The last accepted state is within the bound, by definition of the check.
    assert!(ratio <= 2.0, "K/W = {ratio}");
}

/// A free body under gravity: all of the work of gravity becomes kinetic energy, `K = W` up to
/// the lag of the first step (α = 0 starts from `a_0 = 0`: `v_n = (n − ½) g Δt` against the
/// exact `n g Δt`, measured `K/W` = 0.9999 after 50 steps). A missing or mis-signed gravity work
/// fails this.
#[test]
fn free_fall_turns_the_work_of_gravity_into_kinetic_energy() {
    let mut sim = block(0.0, |model| model.gravity = Some(Vector3::new(0.0, -GRAVITY, 0.0)));
    run(&mut sim, RunControl { end_time: 0.05, dt: 1.0e-3 }, &mut ()).expect("free fall");
    let ratio = energy_ratio(&sim);
    eprintln!("free fall: K/W = {ratio}");
    assert!(ratio > 0.99 && ratio <= 1.0, "K/W = {ratio}");
}

/// The block pushed by its left edge at 0.1 m/s (a prescribed velocity, no gravity) gains its
/// kinetic energy from the support alone: without the work of the prescribed dofs the energy
/// supplied would be zero and the first step would fail. Part of the work is stored elastically
/// (the compression waves that run through the block), so `K < W`: measured `K/W` = 0.27 at
/// 0.05 s, at most 0.97 over the steps (1.25 when the pushed nodes' ringing velocity counted,
/// framework/core/src/engine/energy.rs).
#[test]
fn a_moving_support_supplies_the_kinetic_energy_it_gives() {
    let mut sim = block(-0.1, |model| {
        let push = Prescribed::Velocity { value: 0.1, amplitude: Amplitude::constant() };
        model.prescribe("left", 0, push).unwrap();
    });
    run(&mut sim, RunControl { end_time: 0.05, dt: 1.0e-3 }, &mut ()).expect("pushed block");
    let ratio = energy_ratio(&sim);
    eprintln!("pushed: K/W = {ratio}");
    assert!(ratio > 0.2 && ratio <= 1.0, "K/W = {ratio}");
}

/// A free block pulled by a traction of 100 Pa on its right edge: the surface load's work is
/// the energy supplied, and nearly all of it is kinetic (rigid acceleration; measured `K/W` =
/// 0.994 at 0.05 s).
#[test]
fn a_traction_supplies_the_kinetic_energy_it_gives() {
    let mut sim = block(-0.1, |model| add_traction(model, "right", Vector3::new(100.0, 0.0, 0.0)));
    run(&mut sim, RunControl { end_time: 0.05, dt: 1.0e-3 }, &mut ()).expect("pulled block");
    let ratio = energy_ratio(&sim);
    eprintln!("pulled: K/W = {ratio}");
    assert!(ratio > 0.5 && ratio <= 1.0, "K/W = {ratio}");
}
