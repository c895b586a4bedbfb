//! Bingham flow of the fresh-concrete law (elasto-viscoplastic, von Mises, `η' = 3η`) in a channel
//! that is periodic along the flow (the right edge tied to the left one by the `periodic` tying
//! plugin through the engine's constraint condensation), quasi-static, for both gradient choices. Closed forms (Bingham's law
//! `τ_xy = τ0 + η γ̇` in simple shear, the small-elastic-strain limit of the law, numerics §4):
//!
//! - Couette: bottom plate fixed, top plate moving at `V`: uniform shear rate `V/h` and stress
//!   `τ0 + η V/h`, linear velocity profile.
//! - Poiseuille: walls fixed, body force `ρ g` along the channel: `τ_xy = ρ g (H - y)`, a plug of
//!   half-width `y0 = τ0/(ρ g)` around the centre line, and
//!   `v(s) = ρ g/(2η) [(H - y0)² - (s - y0)²]` at distance `s ≥ y0` from it (plug velocity at
//!   `s = y0`).

use nalgebra::Vector3;
use std::sync::Arc;
use strata::engine::{NewtonSettings, Plugins, RunControl, Simulation, run};
use strata::fem::stress_points::GradientKind;
use strata::mesh::rectangle_mesh;
use strata::model::{Amplitude, Model, Prescribed};
use strata::plugin::NamedLaw;
use strata_builtin::fresh_concrete::FreshConcrete;
use strata_builtin::quasi_static::QuasiStatic;
use strata_builtin::tying::periodic::Periodic;

const RHO: f64 = 2070.0;
const TAU0: f64 = 600.0;
const ETA: f64 = 50.0;
const SHEAR: f64 = 30.04e3;
const BULK: f64 = 65.08e3;

fn concrete() -> Arc<NamedLaw<FreshConcrete>> {
    strata_tests::bingham_material(BULK, SHEAR, RHO, TAU0, ETA)
}

/// A periodic channel `[0, width] × [0, height]` with fixed bottom, `top` prescribed by the
/// caller; returns the simulation.
fn channel(height: f64, ny: usize, kind: GradientKind, top: Option<Prescribed>, body_force: Option<f64>) -> Simulation {
    let width = 2.0 * height / ny as f64;
    let mesh = rectangle_mesh([0.0, 0.0], [width, height], [2, ny]);
    let mut model = Model::new(mesh, concrete());
    model.formulation.gradient = kind;
    let zero = || Prescribed::Displacement { value: 0.0, amplitude: Amplitude::constant() };
    for c in 0..2 {
        model.prescribe("bottom", c, zero()).unwrap();
    }
    match top {
        Some(moving) => {
            model.prescribe("top", 0, moving).unwrap();
            model.prescribe("top", 1, zero()).unwrap();
        }
        None => {
            for c in 0..2 {
                model.prescribe("top", c, zero()).unwrap();
            }
        }
    }
    if let Some(g) = body_force {
        model.gravity = Some(Vector3::new(g, 0.0, 0.0));
    }
    // Right edge tied to the left one; the wall nodes keep their Dirichlet conditions.
    let periodic = Periodic {
        target: "right".into(),
        source: "left".into(),
        offset: Vector3::new(width, 0.0, 0.0),
        tolerance: 1e-6,
    };
    let plugins = Plugins {
        integrator: Box::new(QuasiStatic),
        linear_solver: Box::new(strata::solver::FaerLdlt::new()),
        bodies: Vec::new(),
        tying: vec![Box::new(periodic)],
    };
    Simulation::new(model, plugins, NewtonSettings::default()).expect("valid model")
}

/// `(y, v_x)` of the nodes on the left edge, sorted by `y` (initial positions).
fn profile(sim: &Simulation) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = (0..sim.model.mesh.n_nodes())
        .filter(|&n| sim.initial_positions[n].x.abs() < 1e-12)
        .map(|n| (sim.initial_positions[n].y, sim.velocity[2 * n]))
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// Couette: after the elastic start-up (yield at `γ = τ0/G`, i.e. `t = τ0 h/(G V)` = 40 ms) and
/// the overstress relaxation (`T = η/G` = 1.7 ms, run to 100 ms), the profile is linear and the shear stress is
/// Bingham's `τ0 + η V/h`. Tolerances: the profile is linear to round-off (uniform stress state:
/// the patch test of the flow), 1e-6 of `V`; the stress within 0.1 % (finite elastic strain
/// `0.6 (τ/G)²` = 0.03 %, nothing left of the relaxation after 35 T).
#[test]
fn couette_profile_is_linear_and_the_stress_is_binghams() {
    let (height, speed) = (0.2, 0.1);
    for kind in [GradientKind::Cell, GradientKind::Smoothed] {
        let top = Prescribed::Velocity { value: speed, amplitude: Amplitude::constant() };
        let mut sim = channel(height, 8, kind, Some(top), None);
        run(&mut sim, RunControl { end_time: 0.1, dt: 2e-3 }, &mut ()).unwrap();
        for (y, v) in profile(&sim) {
            assert!((v - speed * y / height).abs() < 1e-6 * speed, "{kind:?}: v({y}) = {v}");
        }
        let expected = TAU0 + ETA * speed / height;
        let worst_stress =
            sim.stress_point_cauchy_stress().iter().map(|s| (s[(0, 1)] - expected).abs()).fold(0.0, f64::max);
        // Measured: 1.8e-4 relative for both formulations.
        assert!(worst_stress < 1e-3 * expected, "{kind:?}: τ_xy deviates by {worst_stress} from {expected}");
    }
}

/// Poiseuille: velocity profile against the closed form, max error below 2 % of the plug
/// velocity on 40 cells across (the plug edge cuts a cell: the rate is piecewise constant per
/// stress point, a local O(h) error in the slope that integrates to O(h²) ≈ 0.4 % in velocity;
/// plus the finite-elastic-strain error ~0.6 (τ_wall/G)² = 0.3 %); the plug (points that did not
/// yield) has the half-width `y0` within one cell.
#[test]
fn poiseuille_plug_and_profile_match_the_closed_form() {
    let (height, ny, g) = (0.2, 40, 9.81);
    let half = height / 2.0;
    let y0 = TAU0 / (RHO * g);
    let exact = |y: f64| {
        let s = (y - half).abs().max(y0);
        RHO * g / (2.0 * ETA) * ((half - y0).powi(2) - (s - y0).powi(2))
    };
    let plug_velocity = exact(half);
    for kind in [GradientKind::Cell, GradientKind::Smoothed] {
        let mut sim = channel(height, ny, kind, None, Some(g));
        run(&mut sim, RunControl { end_time: 0.01, dt: 1e-3 }, &mut ()).unwrap();
        let worst = profile(&sim).iter().map(|&(y, v)| (v - exact(y)).abs()).fold(0.0, f64::max);
        println!("{kind:?}: plug velocity {plug_velocity:.4} m/s, worst error {:.3e}", worst / plug_velocity);
        assert!(worst < 0.02 * plug_velocity, "{kind:?}: worst velocity error {worst} (plug {plug_velocity})");
        // No pressure oscillation: along the left edge the nodal pressure deviates from the mean
        // of its two neighbours by much less than τ0 (the smooth second-order normal-stress
        // effect of the finite elastic shear makes |p| reach ~0.2 τ0; a checkerboard alternates
        // node to node).
        let mut edge: Vec<(f64, f64)> = (0..sim.model.mesh.n_nodes())
            .filter(|&n| sim.initial_positions[n].x.abs() < 1e-12)
            .map(|n| (sim.initial_positions[n].y, sim.pressure[n]))
            .collect();
        edge.sort_by(|a, b| a.0.total_cmp(&b.0));
        let wiggle = edge.windows(3).map(|w| (w[1].1 - 0.5 * (w[0].1 + w[2].1)).abs()).fold(0.0, f64::max);
        println!("{kind:?}: largest pressure wiggle / τ0 = {:.3e}", wiggle / TAU0);
        // Measured: 0.027 (cell), 0.006 (smoothed).
        assert!(wiggle < 0.05 * TAU0, "{kind:?}: pressure wiggles by {wiggle} Pa node to node");
        let fields = strata::output::step_fields(&sim);
        let yielded = &fields.cell.iter().find(|f| f.0 == "yielded").expect("yielded field").2;
        let mesh = &sim.model.mesh;
        let plug_half_width = (0..mesh.n_cells())
            .filter(|&c| yielded[c] < 0.5)
            .map(|c| {
                let y: f64 = mesh.cell(c).iter().map(|&n| sim.initial_positions[n].y).sum::<f64>() / 3.0;
                (y - half).abs()
            })
            .fold(0.0, f64::max);
        let h = height / ny as f64;
        assert!((plug_half_width - y0).abs() < h, "{kind:?}: plug half-width {plug_half_width} vs {y0}");
    }
}
