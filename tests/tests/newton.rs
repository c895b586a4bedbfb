//! Quadratic convergence of Newton's method on a hyperelastic large-deformation case: a block
//! clamped at its base and pushed down by 30 % of its height at the top in one step (with a
//! lateral shear of 10 %). With the consistent tangent, the residual ratios satisfy
//! `log(r_{k+1}) / log(r_k) → 2` (normalised by the first residual) in the asymptotic range.

use strata::engine::NewtonSettings;
use strata::mesh::{box_mesh, rectangle_mesh};
use strata::model::{Amplitude, Model, Prescribed};
use strata_tests::{elastic, quasi_static};

fn residual_history(dim: usize) -> Vec<f64> {
    let mesh =
        if dim == 2 { rectangle_mesh([0.0, 0.0], [1.0, 1.0], [6, 6]) } else { box_mesh([0.0; 3], [1.0; 3], [3, 3, 3]) };
    let mut model = Model::new(mesh, elastic(5.0e4, 2.0e4, 2000.0));
    model.fix("bottom").unwrap();
    let up = dim - 1;
    let push = |v: f64| Prescribed::Displacement { value: v, amplitude: Amplitude::constant() };
    model.prescribe("top", up, push(-0.3)).unwrap();
    model.prescribe("top", 0, push(0.1)).unwrap();
    let mut sim = quasi_static(model);
    // Tighter than the default so that the asymptotic range has several iterates.
    sim.settings = NewtonSettings { relative_tolerance: 1e-13, ..NewtonSettings::default() };
    let report = sim.advance(1.0).expect("converges");
    report.iterations.iter().map(|i| i.residual_u.hypot(i.residual_p)).collect()
}

fn check(dim: usize) {
    let r = residual_history(dim);
    let r0 = r[0];
    let rel: Vec<f64> = r.iter().map(|x| x / r0).collect();
    eprintln!("{dim}D relative residuals {rel:?}");
    // Asymptotic range: relative residuals between 1e-1 and 1e-11 (above the round-off floor).
    let rates: Vec<f64> =
        rel.windows(2).filter(|w| w[0] < 1e-1 && w[1] > 1e-13).map(|w| w[1].ln() / w[0].ln()).collect();
    eprintln!("{dim}D convergence rates {rates:.3?}");
    assert!(!rates.is_empty(), "{dim}D: no iterate in the asymptotic range: {rel:?}");
    // Measured: 1.95–2.12 (2D), 2.04–2.25 (3D), five solves to 1e-15.
    // 1.8: quadratic up to the constant of the Newton bound; a tangent with an O(1) error in one
    // term gives rates near 1.
    assert!(rates.iter().all(|&q| q > 1.8), "{dim}D: rates {rates:?} from residuals {rel:?}");
    assert!(rel.len() <= 10, "{dim}D: {} iterations", rel.len());
}

#[test]
fn newton_converges_quadratically_2d() {
    check(2);
}

#[test]
fn newton_converges_quadratically_3d() {
    check(3);
}
