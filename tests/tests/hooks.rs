//! The engine calls the remeshing and tying extension points at their place in the step, and
//! rebuilds the sparse pattern only when the connectivity changes.
//!
//! A test remesher flips every diagonal of a structured rectangle mesh at step 2 (a different
//! triangulation of the same particles) and carries the stress-point states over by nearest
//! cell centroid. Under a homogeneous deformation the state is uniform, so the projected run
//! must still end on the closed-form stress — and the pattern must have been built exactly
//! twice (once at the start, once after the remesh). A test tying returns no constraint and
//! counts its calls: once per step.

use nalgebra::{Matrix3, Vector3};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use strata::engine::{NewtonSettings, PfemBody, Plugins, Simulation};
use strata::mesh::{Mesh, rectangle_mesh};
use strata::model::Model;
use strata::plugin::{LinearConstraints, RemeshReport, Remeshed, Remesher, Tying};
use strata_builtin::log_strain_elastic::LogStrainElastic;
use strata_builtin::quasi_static::QuasiStatic;
use strata_tests::{boundary_nodes, elastic, homogeneous_cauchy, prescribe_field};

const N: usize = 4;
const LAW: LogStrainElastic = LogStrainElastic { bulk_modulus: 3.0e4, shear_modulus: 1.0e4, density: 2000.0 };

struct FlipDiagonals;

impl Remesher for FlipDiagonals {
    fn name(&self) -> &str {
        "flip_diagonals"
    }
    fn is_due(&self, step: usize, _min_quality: f64) -> bool {
        step == 2
    }
    fn remesh(&mut self, mesh: &Mesh) -> Result<Remeshed, String> {
        let id = |i: usize, j: usize| j * (N + 1) + i;
        let mut cells = Vec::new();
        for j in 0..N {
            for i in 0..N {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                // The opposite choice of `rectangle_mesh`.
                if (i + j) % 2 == 1 {
                    cells.extend_from_slice(&[a, b, c, a, c, d]);
                } else {
                    cells.extend_from_slice(&[a, b, d, b, c, d]);
                }
            }
        }
        let mut new = mesh.clone();
        new.cells = cells;
        new.cell_block = vec![0; new.n_cells()];
        let centroid = |m: &Mesh, c: usize| m.cell(c).iter().map(|&n| m.nodes[n]).sum::<Vector3<f64>>() / 3.0;
        let cell_source = (0..new.n_cells())
            .map(|c| {
                let x = centroid(&new, c);
                (0..mesh.n_cells())
                    .min_by(|&a, &b| (centroid(mesh, a) - x).norm().total_cmp(&(centroid(mesh, b) - x).norm()))
            })
            .collect();
        let report = RemeshReport {
            min_quality: 0.0,
            mean_quality: 0.0,
            measure_before: mesh.total_measure(&mesh.nodes),
            measure_after: new.total_measure(&new.nodes),
        };
        Ok(Remeshed {
            node_source: (0..mesh.n_nodes()).map(Some).collect(),
            node_parents: vec![Vec::new(); mesh.n_nodes()],
            cell_source,
            mesh: new,
            report,
        })
    }
}

struct CountingTying(Arc<AtomicUsize>);

impl Tying for CountingTying {
    fn name(&self) -> &str {
        "counting"
    }
    fn build(&mut self, _mesh: &Mesh, _dofs_per_node: usize) -> Result<LinearConstraints, String> {
        self.0.fetch_add(1, Ordering::SeqCst);
        Ok(LinearConstraints::default())
    }
}

#[test]
fn remesh_and_tying_are_called_and_the_pattern_follows_the_connectivity() {
    let mesh = rectangle_mesh([0.0, 0.0], [1.0, 1.0], [N, N]);
    let gradient = Matrix3::new(0.10, 0.05, 0.0, -0.03, 0.08, 0.0, 0.0, 0.0, 0.0);
    let nodes = boundary_nodes(&mesh);
    let mut model = Model::new(mesh, elastic(LAW.bulk_modulus, LAW.shear_modulus, LAW.density));
    prescribe_field(&mut model, &nodes, move |t, x| gradient * x * t / 4.0);
    let calls = Arc::new(AtomicUsize::new(0));
    let plugins = Plugins {
        integrator: Box::new(QuasiStatic),
        linear_solver: Box::new(strata::solver::FaerLu::new()),
        bodies: vec![PfemBody::whole(Box::new(FlipDiagonals))],
        tying: vec![Box::new(CountingTying(calls.clone()))],
    };
    let mut sim = Simulation::new(model, plugins, NewtonSettings::default()).unwrap();
    let cells_before = sim.model.mesh.cells.clone();
    let mut reports = Vec::new();
    for _ in 0..4 {
        reports.push(sim.advance(1.0).unwrap());
    }
    assert!(reports.iter().map(|r| r.remesh.is_some()).eq([false, false, true, false]));
    let remesh = reports[2].remesh.unwrap();
    assert!((remesh.measure_after - remesh.measure_before).abs() < 1e-14);
    assert_ne!(sim.model.mesh.cells, cells_before, "the connectivity changed");
    assert_eq!(sim.counters.remeshes, 1);
    assert_eq!(sim.counters.pattern_builds, 2, "pattern rebuilt only when the connectivity changed");
    assert_eq!(calls.load(Ordering::SeqCst), 4, "tying built once per step");
    let expected = homogeneous_cauchy(&LAW, &(Matrix3::identity() + gradient));
    for s in sim.cauchy_stress() {
        // 1e-9: as in the patch test; a wrongly carried state would be off by the whole stress.
        assert!((s - expected).norm() < 1e-9 * expected.norm(), "{s} vs {expected}");
    }
}
