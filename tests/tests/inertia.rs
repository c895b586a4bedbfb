//! Inertia of the LDLᵀ factorization of the mixed u–p matrix of an axially compressed column.
//!
//! A plane-strain column of thickness `t` and height `L`, clamped at the base, with the top edge
//! pushed down by a prescribed vertical displacement and free to sway, stays on the straight
//! (trivial) branch, where Newton converges. Its tangent has, besides the `n_p` negative pivots of
//! the pressure equations (quasi-definite matrix), one negative pivot per Euler buckling mode whose
//! load the compression exceeds. For this clamped–guided column (`w'(0) = w'(L) = 0`, no shear at
//! the top) the buckling equation is `sin kL = 0`, so the critical loads are `n² P_E` with
//! `P_E = π² E' I / L²`, i.e. the critical strains are `n² ε_E` with `ε_E = π² t² / (12 L²)`.

use strata::engine::{NewtonSettings, Plugins, RunControl, Simulation, run};
use strata::mesh::rectangle_mesh;
use strata::model::{Amplitude, Model, Prescribed};
use strata::plugin::{Inertia, LinearSolver};
use strata_builtin::quasi_static::QuasiStatic;
use strata_tests::elastic;

const THICKNESS: f64 = 0.05;
const HEIGHT: f64 = 1.0;
/// 4 × 80 squares, two triangles each: 5 × 81 = 405 nodes.
const DIVISIONS: [usize; 2] = [4, 80];

/// Euler's critical compressive strain `ε_E = π² t² / (12 L²)` of the first (sway) mode.
fn euler_strain() -> f64 {
    std::f64::consts::PI.powi(2) * THICKNESS * THICKNESS / (12.0 * HEIGHT * HEIGHT)
}

/// The column compressed to `multiple · ε_E` in one quasi-static step.
fn compressed_column(multiple: f64, solver: Box<dyn LinearSolver>) -> Simulation {
    let mesh = rectangle_mesh([0.0, 0.0], [THICKNESS, HEIGHT], DIVISIONS);
    let mut model = Model::new(mesh, elastic(1.0e6, 6.0e5, 1000.0));
    model.fix("bottom").unwrap();
    let shortening = -multiple * euler_strain() * HEIGHT;
    model
        .prescribe("top", 1, Prescribed::Displacement { value: shortening, amplitude: Amplitude::constant() })
        .unwrap();
    let plugins =
        Plugins { integrator: Box::new(QuasiStatic), linear_solver: solver, bodies: Vec::new(), tying: Vec::new() };
    let mut sim = Simulation::new(model, plugins, NewtonSettings::default()).unwrap();
    run(&mut sim, RunControl { end_time: 1.0, dt: 1.0 }, &mut ()).unwrap();
    sim
}

/// Below the first critical load the matrix is quasi-definite: exactly one negative pivot per
/// pressure equation. Above `n² ε_E` (and below `(n+1)² ε_E`) there are `n` more. The compressions
/// 0.5, 2.5 and 6 `ε_E` keep a margin from the Euler loads 1, 4, 9 `ε_E` larger than the
/// discretisation's stiffening (measured: the extra negative pivots appear between 1.0 and 1.2
/// `ε_E` and between 4.0 and 4.5 `ε_E`).
#[test]
fn negative_pivots_count_pressure_equations_plus_buckling_modes() {
    for (multiple, modes) in [(0.5, 0), (2.5, 1), (6.0, 2)] {
        let sim = compressed_column(multiple, Box::new(strata::solver::FaerLdlt::new()));
        let nodes = sim.model.mesh.nodes.len();
        // No pressure is prescribed: every node has a pressure equation. The base (5 nodes, both
        // components) and the top (5 nodes, vertical) hold 15 displacement dofs.
        let pressure_equations = nodes;
        let top_and_base = DIVISIONS[0] + 1;
        assert_eq!(sim.n_equations(), 3 * nodes - 3 * top_and_base);
        let expected = Inertia {
            positive: sim.n_equations() - pressure_equations - modes,
            negative: pressure_equations + modes,
            zero: 0,
        };
        assert_eq!(sim.plugins.linear_solver.inertia(), Some(expected), "compression {multiple} ε_E");
    }
}

/// A solver that does not know the inertia (LU) reports none.
#[test]
fn lu_reports_no_inertia() {
    let sim = compressed_column(0.5, Box::new(strata::solver::FaerLu::new()));
    assert_eq!(sim.plugins.linear_solver.inertia(), None);
}
