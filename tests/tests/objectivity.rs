//! Objectivity under a large rigid rotation: a block is first stretched (pre-stressed), then
//! rotated by 90° in 10 steps of 9° with the stretch held. The Cauchy stress after the rotation
//! must equal `R σ_0 Rᵀ`, with `σ_0` the stress before the rotation (itself checked against the
//! closed form of the homogeneous stretch). A non-objective update (e.g. adding stress rates
//! without the rotation) would be off by O(1) at 90°.

use nalgebra::{Matrix3, Rotation3, Vector3};
use std::f64::consts::FRAC_PI_2;
use strata::engine::{RunControl, run};
use strata::mesh::{box_mesh, rectangle_mesh};
use strata::model::Model;
use strata_builtin::log_strain_elastic::LogStrainElastic;
use strata_tests::{elastic, homogeneous_cauchy, prescribe_field, quasi_static};

const LAW: LogStrainElastic = LogStrainElastic { bulk_modulus: 5.0e4, shear_modulus: 2.0e4, density: 2000.0 };

fn objectivity(dim: usize) {
    let mesh = if dim == 2 {
        rectangle_mesh([0.0, 0.0], [1.0, 0.5], [4, 2])
    } else {
        box_mesh([0.0; 3], [1.0, 0.5, 0.5], [2, 1, 1])
    };
    let stretch = if dim == 2 {
        Matrix3::from_diagonal(&Vector3::new(1.2, 0.9, 1.0))
    } else {
        Matrix3::new(1.2, 0.05, 0.0, 0.05, 0.9, 0.02, 0.0, 0.02, 1.1)
    };
    let axis = if dim == 2 { Vector3::z() } else { Vector3::new(1.0, 2.0, 2.0) / 3.0 };
    let rotation = move |t: f64| Rotation3::from_scaled_axis(axis * FRAC_PI_2 * (t - 1.0).clamp(0.0, 1.0)).into_inner();
    let deformation = move |t: f64| {
        let s = Matrix3::identity() + (stretch - Matrix3::identity()) * t.min(1.0);
        rotation(t) * s
    };
    let nodes: Vec<usize> = (0..mesh.n_nodes()).collect();
    let mut model = Model::new(mesh, elastic(LAW.bulk_modulus, LAW.shear_modulus, LAW.density));
    prescribe_field(&mut model, &nodes, move |t, x| deformation(t) * x - x);
    let mut sim = quasi_static(model);
    run(&mut sim, RunControl { end_time: 1.0, dt: 0.25 }, &mut ()).unwrap();
    let sigma_0 = sim.cauchy_stress();
    let closed_form = homogeneous_cauchy(&LAW, &stretch);
    let scale = closed_form.norm();
    for s in &sigma_0 {
        // 1e-9: Newton round-off (see the patch test).
        assert!((s - closed_form).norm() < 1e-9 * scale, "{dim}D pre-stress {s} vs {closed_form}");
    }
    run(&mut sim, RunControl { end_time: 2.0, dt: 0.1 }, &mut ()).unwrap();
    let r = rotation(2.0);
    for (s, s0) in sim.cauchy_stress().iter().zip(&sigma_0) {
        let expected = r * s0 * r.transpose();
        // 1e-9 relative: ten steps of round-off; an error in the rotation of the stress would be O(1).
        assert!((s - expected).norm() < 1e-9 * scale, "{dim}D rotated {s} vs {expected}");
    }
}

#[test]
fn rotated_prestress_2d() {
    objectivity(2);
}

#[test]
fn rotated_prestress_3d() {
    objectivity(3);
}
