//! Elastic column under self-weight, small-strain limit, against the closed form.
//!
//! Lateral rollers and a roller base make the state uniaxial strain, so the exact displacement is
//! `u_v(s) = -(ρ g / M) (H s - s²/2)` with `s` the height above the base and `M = K + 4G/3` the
//! constrained modulus, in 2D (plane strain) and 3D alike. The strain is kept at ~1e-5 so that the
//! finite-strain terms (relative size ~1e-5) stay well below the discretisation error.

use nalgebra::Vector3;
use strata::engine::{RunControl, run};
use strata::mesh::{box_mesh, rectangle_mesh};
use strata::model::{Amplitude, Model, Prescribed};
use strata_tests::{displacement_l2_error, elastic, observed_orders, quasi_static};

const H: f64 = 1.0;
const RHO: f64 = 2000.0;
const G_ACC: f64 = 9.81;
const K: f64 = 2.0e9;
const G: f64 = 1.0e9;

fn roller(model: &mut Model, set: &str, component: usize) {
    model.prescribe(set, component, Prescribed::Displacement { value: 0.0, amplitude: Amplitude::constant() }).unwrap();
}

fn column_error(dim: usize, n: usize) -> f64 {
    let (mesh, up) = if dim == 2 {
        (rectangle_mesh([0.0, 0.0], [0.25, H], [n / 4, n]), 1)
    } else {
        (box_mesh([0.0; 3], [0.25, 0.25, H], [n / 4, n / 4, n]), 2)
    };
    let mut model = Model::new(mesh, elastic(K, G, RHO));
    let mut g = Vector3::zeros();
    g[up] = -G_ACC;
    model.gravity = Some(g);
    roller(&mut model, "left", 0);
    roller(&mut model, "right", 0);
    if dim == 3 {
        roller(&mut model, "front", 1);
        roller(&mut model, "back", 1);
    }
    roller(&mut model, "bottom", up);
    let mut sim = quasi_static(model);
    run(&mut sim, RunControl { end_time: 1.0, dt: 1.0 }, &mut ()).unwrap();
    let m = K + 4.0 * G / 3.0;
    displacement_l2_error(&sim, |x| {
        let s = x[up];
        let mut u = Vector3::zeros();
        u[up] = -(RHO * G_ACC / m) * (H * s - s * s / 2.0);
        u
    })
}

/// Observed order of the L2 displacement error under uniform refinement is 2 (linear elements),
/// and the error on the finest mesh is below 1 % of the exact displacement's L2 norm (measured:
/// 0.06 %).
fn check(dim: usize) {
    let ns = [4, 8, 16];
    let errors: Vec<f64> = ns.iter().map(|&n| column_error(dim, n)).collect();
    let h: Vec<f64> = ns.iter().map(|&n| H / n as f64).collect();
    let orders = observed_orders(&h, &errors);
    // Exact field's L2 norm over the column cross-section area/volume.
    let m = K + 4.0 * G / 3.0;
    let scale = RHO * G_ACC / m * H * H * (2.0f64 / 15.0).sqrt() * if dim == 2 { 0.25f64.sqrt() } else { 0.25 };
    eprintln!("{dim}D: L2 errors {errors:?}, observed orders {orders:?}");
    // The last refinement is asymptotic (measured: 2.05 in 2D, 1.97 in 3D): within 0.1 of 2.
    // The first may be pre-asymptotic on 4 cells over the height (1.77 in 3D): within 0.3.
    assert!((orders[1] - 2.0).abs() < 0.1, "{dim}D: observed orders {orders:?}");
    assert!((orders[0] - 2.0).abs() < 0.3, "{dim}D: observed orders {orders:?}");
    assert!(errors[2] / scale < 1e-2, "{dim}D: relative error {}", errors[2] / scale);
}

#[test]
fn column_under_self_weight_2d() {
    check(2);
}

#[test]
fn column_under_self_weight_3d() {
    check(3);
}
