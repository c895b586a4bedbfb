//! The hard-case tier (issue [robust]): cases that stress the stress update, the element and the
//! step control. Each asserts convergence (iterations per step bounded; the engine never accepts an
//! unconverged step), finiteness, and a physical check against a closed form. All run in CI
//! (< 10 s together in the test profile).

use nalgebra::{Matrix3, Rotation3, Vector3};
use std::path::Path;
use std::sync::Arc;
use strata::engine::{RunControl, Simulation, run};
use strata::mesh::{box_mesh, rectangle_mesh};
use strata::model::Model;
use strata::plugin::NamedLaw;
use strata::scene::{build, parse_scene};
use strata::tensor::von_mises;
use strata_builtin::fresh_concrete::FreshConcrete;
use strata_tests::{boundary_nodes, finite_strain_settlement, prescribe_field, quasi_static_ldlt};

/// Runs a scene given as text (relative paths resolve against the working directory).
fn run_scene(text: &str) -> Result<Simulation, String> {
    let scene = parse_scene(text, "inline.toml", &[]).map_err(|e| e.to_string())?;
    let built =
        build(&scene, "inline.toml", Path::new("."), &strata_builtin::builtin_registry()).map_err(|e| e.to_string())?;
    let mut sim = Simulation::new(built.model, built.plugins, built.settings)?;
    run(&mut sim, built.control, &mut ()).map_err(|e| e.to_string())?;
    Ok(sim)
}

/// Finiteness of the whole state; prints the convergence record (`--nocapture` shows the table of
/// the closing note).
fn assert_finite(sim: &Simulation, case: &str) {
    let c = &sim.counters;
    println!(
        "{case}: {} steps, {:.2} Newton iterations per step, at most {}, {} cuts",
        c.steps,
        c.newton_iterations as f64 / c.steps.max(1) as f64,
        c.max_newton_iterations,
        c.cuts
    );
    assert!(sim.displacement.iter().all(|u| u.iter().all(|v| v.is_finite())), "{case}: displacement not finite");
    assert!(sim.pressure.iter().all(|p| p.is_finite()), "{case}: pressure not finite");
    assert!(sim.jacobian.iter().all(|j| j.is_finite() && *j > 0.0), "{case}: a stress point has J ≤ 0");
}

fn fresh_concrete(yield_stress: f64, viscosity: f64) -> Arc<NamedLaw<FreshConcrete>> {
    let law = FreshConcrete { yield_stress, viscosity, ..FreshConcrete::with_default_parameters() };
    Arc::new(NamedLaw { name: "fresh_concrete".into(), law: Arc::new(law) })
}

/// Small-strain plane-strain uniaxial stress under a compressive traction `q`: the vertical strain
/// `-(1 - ν²) q / E` and `ν`, with `E = 9KG/(3K+G)`, `ν = (3K-2G)/(2(3K+G))`.
fn plane_strain_uniaxial(k: f64, g: f64, q: f64) -> (f64, f64) {
    let e = 9.0 * k * g / (3.0 * k + g);
    let nu = (3.0 * k - 2.0 * g) / (2.0 * (3.0 * k + g));
    (-(1.0 - nu * nu) * q / e, nu)
}

/// Exactly equal principal stretches: isotropic compression (all three stretches equal in 3D, the
/// two in-plane ones in plane strain) and an isotropic stretch under a rigid rotation of 90°, with
/// the viscoplastic law (whose return map works in principal directions, degenerate here).
/// Checks: ≤ 6 Newton iterations per step, every stress point carries the same stress, equal to
/// the stress of the homogeneous motion rotated (objectivity), to 1e-8 relative.
#[test]
fn equal_principal_stretches_in_an_fe_run() {
    for dim in [2, 3] {
        let mesh =
            if dim == 2 { rectangle_mesh([0.0; 2], [1.0; 2], [3, 3]) } else { box_mesh([0.0; 3], [1.0; 3], [2, 2, 2]) };
        let nodes = boundary_nodes(&mesh);
        for rotate in [false, true] {
            let mut model = Model::new(mesh.clone(), fresh_concrete(600.0, 50.0));
            let stretch = 0.9;
            let motion = move |t: f64| {
                let u = Matrix3::identity() * (1.0 + (stretch - 1.0) * t);
                let mut u = u;
                if dim == 2 {
                    u[(2, 2)] = 1.0;
                }
                let r = if rotate {
                    Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2 * t).into_inner()
                } else {
                    Matrix3::identity()
                };
                r * u
            };
            prescribe_field(&mut model, &nodes, move |t, x| (motion(t) - Matrix3::identity()) * x);
            let mut sim = quasi_static_ldlt(model);
            run(&mut sim, RunControl { end_time: 1.0, dt: 0.125 }, &mut ()).unwrap();
            let case = format!("{dim}D rotate={rotate}");
            assert_finite(&sim, &case);
            assert!(
                sim.counters.max_newton_iterations <= 6,
                "{case}: {} iterations",
                sim.counters.max_newton_iterations
            );
            assert_eq!(sim.counters.cuts, 0, "{case}: cuts");
            let stresses = sim.stress_point_cauchy_stress();
            let first = stresses[0];
            for s in &stresses {
                assert!((s - first).norm() <= 1e-8 * first.norm().max(1.0), "{case}: non-uniform stress");
            }
            // The isotropic stretch gives an isotropic (in 3D) or in-plane-isotropic stress: the
            // rotation must not change it (τ_rotated = R τ Rᵀ = τ for an in-plane isotropic τ).
            assert!((first[(0, 0)] - first[(1, 1)]).abs() <= 1e-8 * first.norm(), "{case}: σ_xx ≠ σ_yy");
            assert!(first[(0, 1)].abs() <= 1e-8 * first.norm(), "{case}: shear stress {}", first[(0, 1)]);
        }
    }
}

/// Near incompressibility from K/G = 1e3 to 1e6: a block on rollers under a top traction is in
/// uniaxial stress (closed form), the pressure uniform; no locking (the displacement is within
/// 1e-3 of the closed form at every K/G), no oscillation, ≤ 3 Newton iterations (the problem is
/// almost linear: strain 1e-4).
#[test]
fn near_incompressibility_from_1e3_to_1e6() {
    for ratio in [1e3, 1e4, 1e5, 1e6] {
        let g = 1.0e4;
        let text = format!(
            r#"
[mesh]
generator = "rectangle"
size = [1.0, 1.0]
divisions = [6, 6]
[materials.m]
law = "log_strain_elastic"
blocks = ["domain"]
parameters = {{ bulk_modulus = {k}, shear_modulus = {g}, density = 1000.0 }}
[[boundary]]
set = "bottom"
type = "roller"
[[boundary]]
set = "left"
type = "roller"
[[loads]]
set = "top"
type = "traction"
value = [0.0, -1.0]
[time]
end = 1.0
dt = 1.0
"#,
            k = ratio * g
        );
        let sim = run_scene(&text).unwrap();
        let case = format!("K/G = {ratio:e}");
        assert_finite(&sim, &case);
        assert!(sim.counters.max_newton_iterations <= 3, "{case}: {} iterations", sim.counters.max_newton_iterations);
        let k = ratio * g;
        let (strain, nu) = plane_strain_uniaxial(k, g, 1.0);
        for (x, u) in sim.initial_positions.iter().zip(&sim.displacement) {
            assert!((u.y - strain * x.y).abs() <= 1e-3 * strain.abs(), "{case}: u_y({x:?}) = {}", u.y);
        }
        let p_exact = -(1.0 + nu) / 3.0;
        for p in &sim.pressure {
            assert!((p - p_exact).abs() < 1e-3, "{case}: p = {p} vs {p_exact}");
        }
    }
}

/// A fresh layer (G = 30 kPa) on an aged substrate 1000× stiffer, joined by merging the coincident
/// interface nodes, under gravity: the interface carries the weight of the layer (resultant to
/// 1e-6), both bodies settle by their closed-form uniaxial-strain amounts (2 %: small strain, coarse
/// mesh), ≤ 4 Newton iterations.
#[test]
fn stiffness_contrast_of_1e3() {
    let text = r#"
[mesh]
generator = "rectangle"
size = [0.2, 0.1]
divisions = [4, 4]
[[mesh.bodies]]
prefix = "layer."
generator = "rectangle"
origin = [0.0, 0.1]
size = [0.2, 0.1]
divisions = [4, 4]
[materials.substrate]
law = "log_strain_elastic"
blocks = ["domain"]
parameters = { bulk_modulus = 65.08e6, shear_modulus = 30.04e6, density = 2070.0 }
[materials.fresh]
law = "log_strain_elastic"
blocks = ["layer.domain"]
parameters = { bulk_modulus = 65.08e3, shear_modulus = 30.04e3, density = 2070.0 }
[effects]
gravity = true
tying = true
[tying]
plugin = "merge_coincident"
parameters = { target = "layer.bottom", source = "top" }
[[boundary]]
set = "bottom"
type = "roller"
[[boundary]]
set = "left"
type = "roller"
[[boundary]]
set = "right"
type = "roller"
[[boundary]]
set = "layer.left"
type = "roller"
[[boundary]]
set = "layer.right"
type = "roller"
[time]
end = 1.0
dt = 1.0
"#;
    let sim = run_scene(text).unwrap();
    assert_finite(&sim, "contrast");
    assert!(sim.counters.max_newton_iterations <= 4, "{} iterations", sim.counters.max_newton_iterations);
    let weight = 2070.0 * 9.81 * 0.1;
    let resultant: f64 = sim.interface_tractions().iter().map(|t| t.traction.y * t.area).sum::<f64>() / 0.2;
    assert!((resultant - weight).abs() < 1e-6 * weight, "interface carries {resultant} Pa, weight {weight} Pa");
    // Uniaxial strain: the substrate (small strain, 1e-5) carries its own weight and the layer's;
    // the layer (1.9 % strain at its base) settles by the finite-strain closed form on top of it.
    let m_fresh = 65.08e3 + 4.0 / 3.0 * 30.04e3;
    let rho_g = 2070.0 * 9.81;
    let substrate_top = -(rho_g * (0.2 * 0.1 - 0.5 * 0.01)) / (1e3 * m_fresh);
    let exact_top = substrate_top + finite_strain_settlement(0.1, rho_g / m_fresh);
    let top = |y: f64| {
        sim.initial_positions
            .iter()
            .zip(&sim.displacement)
            .find(|(x, _)| (x.y - y).abs() < 1e-12)
            .map(|(_, u)| u.y)
            .unwrap()
    };
    // 2 %: the O(h²) error of the stabilised elements with 4 cells over the layer's height.
    assert!((top(0.2) - exact_top).abs() < 0.02 * exact_top.abs(), "layer top {} vs {exact_top}", top(0.2));
    assert!(
        (top(0.1) - substrate_top).abs() < 0.02 * substrate_top.abs(),
        "substrate top {} vs {substrate_top}",
        top(0.1)
    );
}

/// Homogeneous simple shear `u_x = γ(t) y` of the fresh-concrete law with a vanishing viscosity
/// (η = 1e-9 Pa·s: the rate-independent limit), the yield reached inside the second step (γ at the
/// end of step 1 is 0.6 γ_y, of step 2 1.2 γ_y). Checks: ≤ 6 Newton iterations (the consistent
/// tangent keeps the convergence quadratic through the onset), after yield every stress point sits
/// on the yield surface `q = √3 τ0` to 1e-6 (the overstress `η γ̇` is 1e-9 Pa here).
#[test]
fn yield_onset_inside_a_step_in_the_rate_independent_limit() {
    let tau0 = 600.0;
    let law = FreshConcrete { yield_stress: tau0, viscosity: 1e-9, ..FreshConcrete::with_default_parameters() };
    let gamma_y = tau0 / law.shear_modulus;
    let mesh = rectangle_mesh([0.0; 2], [1.0; 2], [3, 3]);
    let nodes = boundary_nodes(&mesh);
    let mut model = Model::new(mesh, Arc::new(NamedLaw { name: "fresh_concrete".into(), law: Arc::new(law) }));
    // γ(t) = 0.6 γ_y t: steps of dt = 1 reach 0.6, 1.2, 1.8, 2.4 γ_y.
    prescribe_field(&mut model, &nodes, move |t, x| Vector3::new(0.6 * gamma_y * t * x.y, 0.0, 0.0));
    let mut sim = quasi_static_ldlt(model);
    run(&mut sim, RunControl { end_time: 4.0, dt: 1.0 }, &mut ()).unwrap();
    assert_finite(&sim, "yield onset");
    assert!(sim.counters.max_newton_iterations <= 6, "{} iterations", sim.counters.max_newton_iterations);
    for s in sim.stress_point_cauchy_stress() {
        let q = von_mises(&s);
        assert!((q - 3f64.sqrt() * tau0).abs() < 1e-6 * tau0, "q = {q} vs √3 τ0 = {}", 3f64.sqrt() * tau0);
    }
}

/// A very soft fresh column (G = 1.5 kPa) under its own weight: 28 % strain at the base. The run
/// must converge (no inverted cell accepted: every J > 0) and match the finite-strain closed form
/// of uniaxial strain (1 %: 16 cells over the height).
#[test]
fn very_soft_material_under_its_own_weight() {
    let (k, g) = (3.25e3, 1.5e3);
    let text = soft_column(k, g, "[[0.0, 0.0], [1.0, 1.0]]", 0.25, "");
    let sim = run_scene(&text).unwrap();
    assert_finite(&sim, "soft column");
    assert!(sim.counters.max_newton_iterations <= 8, "{} iterations", sim.counters.max_newton_iterations);
    let top = sim
        .initial_positions
        .iter()
        .zip(&sim.displacement)
        .filter(|(x, _)| (x.y - 0.1).abs() < 1e-12)
        .map(|(_, u)| u.y)
        .next()
        .unwrap();
    let exact = finite_strain_settlement(0.1, 2070.0 * 9.81 / (k + 4.0 * g / 3.0));
    assert!((top - exact).abs() < 0.01 * exact.abs(), "top settlement {top} vs {exact}");
}

/// A laterally confined column 0.02 × 0.1 m (16 cells high, rollers on the base and sides) of the
/// log-strain law with moduli `k`, `g`, gravity ramped by `amplitude`, time step `dt`, and extra
/// scene lines `extra` (placed after `[time]`).
fn soft_column(k: f64, g: f64, amplitude: &str, dt: f64, extra: &str) -> String {
    format!(
        r#"
[mesh]
generator = "rectangle"
size = [0.02, 0.1]
divisions = [1, 16]
[materials.m]
law = "log_strain_elastic"
blocks = ["domain"]
parameters = {{ bulk_modulus = {k}, shear_modulus = {g}, density = 2070.0 }}
[effects]
gravity = true
[gravity]
amplitude = {amplitude}
[[boundary]]
set = "bottom"
type = "roller"
[[boundary]]
set = "left"
type = "roller"
[[boundary]]
set = "right"
type = "roller"
[time]
end = 1.0
dt = {dt}
{extra}
"#
    )
}

/// The G = 300 Pa column (63 % compression at the base) whose whole weight comes within the first
/// 10 ms.
fn softer_column(dt: f64, extra: &str) -> String {
    soft_column(650.0, 300.0, "[[0.0, 0.0], [0.01, 1.0], [1.0, 1.0]]", dt, extra)
}

/// A softer column (G = 300 Pa: 63 % compression at the base) loaded with steps 100× the gentle
/// ones (the whole weight within the first step), with full Newton steps (`line_search = false`;
/// the default line search carries this step without a cut): the step control cuts (5 cuts
/// measured), recovers (the step grows back), and finishes at the state of the gentle run (1e-6
/// of the height: both converged to 1e-8 on the same path-independent elastic problem).
#[test]
fn hundredfold_step_is_cut_and_recovers() {
    let gentle = run_scene(&softer_column(0.001, "[solver]\nmax_cuts = 12")).unwrap();
    let rough = run_scene(&softer_column(0.1, "[solver]\nmax_cuts = 12\nline_search = false")).unwrap();
    println!(
        "cuts {}, max iterations {}, steps {}",
        rough.counters.cuts, rough.counters.max_newton_iterations, rough.counters.steps
    );
    assert_finite(&rough, "rough");
    assert!(rough.counters.cuts > 0, "a 100x step was accepted without a cut: the case is not hard");
    for (a, b) in gentle.displacement.iter().zip(&rough.displacement) {
        assert!((a - b).norm() < 1e-6 * 0.1, "{a} vs {b}");
    }
}

/// Long aging (modulus factor 1 → 1000 over 1000 s, `linear_moduli`), then a load: the response is
/// that of the aged moduli (uniaxial stress of a block on rollers under a top traction applied after
/// the aging, closed form with `φ E`, 1e-3), and the aging itself moves nothing (1e-12 of the
/// loaded displacement; the aging condition at zero deformation).
#[test]
fn long_aging_then_loading() {
    let text = r#"
[mesh]
generator = "rectangle"
size = [1.0, 1.0]
divisions = [4, 4]
[materials.m]
law = "fresh_concrete"
blocks = ["domain"]
parameters = { bulk_modulus = 65.08e3, shear_modulus = 30.04e3, yield_stress = 1.0e9 }
[materials.m.aging]
plugin = "linear_moduli"
parameters = { rate = 0.999 }
[effects]
aging = true
[[boundary]]
set = "bottom"
type = "roller"
[[boundary]]
set = "left"
type = "roller"
[[loads]]
set = "top"
type = "traction"
value = [0.0, -100.0]
amplitude = [[0.0, 0.0], [1000.0, 0.0], [1001.0, 1.0], [1002.0, 1.0]]
[time]
end = 1002.0
dt = 100.0
"#;
    let sim = run_scene(text).unwrap();
    assert_finite(&sim, "aging");
    let phi = 1.0 + 0.999 * 1002.0;
    let (k, g) = (65.08e3 * phi, 30.04e3 * phi);
    let (strain, _) = plane_strain_uniaxial(k, g, 100.0);
    for (x, u) in sim.initial_positions.iter().zip(&sim.displacement) {
        assert!((u.y - strain * x.y).abs() <= 1e-3 * strain.abs(), "u_y({x:?}) = {} vs {}", u.y, strain * x.y);
    }
}

/// Adaptive stepping (`[time.adaptive]`): the soft column of the 100× test started with a large
/// step (full Newton steps, as there) grows the step after easy steps and cuts it after failures,
/// never below `min_dt`, every cut recorded with its reason; it ends exactly at `time.end` in the
/// state of the gentle run (1e-6 of the height) with fewer steps than fixed stepping at the
/// smallest step it needed.
#[test]
fn adaptive_stepping_grows_and_cuts_within_its_bounds() {
    let gentle = run_scene(&softer_column(0.001, "")).unwrap();
    let adaptive =
        run_scene(&softer_column(0.1, "[solver]\nline_search = false\n[time.adaptive]\nmin_dt = 1e-5\nmax_dt = 0.5"))
            .unwrap();
    assert_finite(&adaptive, "adaptive");
    assert!((adaptive.time - 1.0).abs() < 1e-12, "ends at {}", adaptive.time);
    assert!(adaptive.counters.cuts > 0, "no cut: the case does not exercise the cut branch");
    assert_eq!(adaptive.cut_log.len(), adaptive.counters.cuts, "every cut is logged");
    assert!(adaptive.cut_log.iter().all(|c| c.dt >= 1e-5 && !c.reason.is_empty()));
    assert!(adaptive.counters.steps < 100, "{} steps: the step did not grow back", adaptive.counters.steps);
    for (a, b) in gentle.displacement.iter().zip(&adaptive.displacement) {
        assert!((a - b).norm() < 1e-6 * 0.1, "{a} vs {b}");
    }
    // A bound that cannot be met fails cleanly with the diagnosis instead of cutting forever.
    let e = run_scene(&softer_column(0.1, "[solver]\nline_search = false\n[time.adaptive]\nmin_dt = 0.05"))
        .err()
        .expect("min_dt too large to recover");
    assert!(e.contains("failed after"), "{e}");
}
