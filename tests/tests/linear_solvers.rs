//! The LDLᵀ solver gives the LU solver's answer, and falls back to LU by itself where the
//! matrix is unsymmetric (follower pressure).

use strata::engine::{NewtonSettings, Plugins, RunControl, Simulation, run};
use strata::mesh::rectangle_mesh;
use strata::model::{Amplitude, Model, Neumann};
use strata::plugin::LinearSolver;
use strata_builtin::quasi_static::QuasiStatic;
use strata_tests::elastic;

fn block(pressure_load: bool, solver: Box<dyn LinearSolver>) -> Simulation {
    let mut model = Model::new(rectangle_mesh([0.0, 0.0], [1.0, 1.0], [6, 6]), elastic(5.0e4, 2.0e4, 2000.0));
    model.fix("bottom").unwrap();
    model.gravity = Some(nalgebra::Vector3::new(0.0, -9.81, 0.0));
    if pressure_load {
        let facets = model.mesh.facet_sets["top"].clone();
        model.neumann.push(Neumann::Pressure {
            set: "top".into(),
            facets,
            value: 2.0e3,
            amplitude: Amplitude::constant(),
        });
    }
    let plugins =
        Plugins { integrator: Box::new(QuasiStatic), linear_solver: solver, bodies: Vec::new(), tying: Vec::new() };
    let mut sim = Simulation::new(model, plugins, NewtonSettings::default()).unwrap();
    run(&mut sim, RunControl { end_time: 1.0, dt: 0.5 }, &mut ()).unwrap();
    sim
}

fn max_difference(a: &Simulation, b: &Simulation) -> (f64, f64) {
    let scale = a.displacement.iter().fold(0.0f64, |m, u| m.max(u.norm()));
    let diff = a.displacement.iter().zip(&b.displacement).fold(0.0f64, |m, (x, y)| m.max((x - y).norm()));
    (diff, scale)
}

#[test]
fn ldlt_matches_lu_and_falls_back_when_unsymmetric() {
    for pressure_load in [false, true] {
        let lu = block(pressure_load, Box::new(strata::solver::FaerLu::new()));
        let ldlt = block(pressure_load, Box::new(strata::solver::FaerLdlt::new()));
        let (diff, scale) = max_difference(&lu, &ldlt);
        // 1e-9: both converge Newton to relative corrections of 1e-8, quadratically.
        assert!(diff < 1e-9 * scale, "pressure load {pressure_load}: {diff:e} of {scale:e}");
        let fallbacks = ldlt.plugins.linear_solver.stats().lu_fallbacks;
        if pressure_load {
            assert!(fallbacks > 0, "a follower pressure makes the matrix unsymmetric");
        } else {
            assert_eq!(fallbacks, 0, "gravity and Dirichlet conditions keep it symmetric quasi-definite");
        }
    }
}
