//! Element activation (issue [activation]): printed strips whose layers enter the computation
//! one after the other. Checked against closed forms: the support reactions carry the weight of
//! the active material, aging at constant load keeps the stress, each layer's modulus follows its
//! age, a constant-modulus strip buckles at Greenhill's self-weight height, and a weak column
//! collapses plastically where `ρ g H = √3 τ0`.

use nalgebra::Vector3;
use std::sync::Arc;
use strata::engine::{FailureKind, Observer, RunControl, Simulation, StepReport, run};
use strata::mesh::{Mesh, box_mesh, rectangle_mesh};
use strata::model::{Activation, FailureCriteria, Model};
use strata::plugin::NamedLaw;
use strata_builtin::aging::linear_moduli::LinearModuli;
use strata_builtin::fresh_concrete::FreshConcrete;
use strata_tests::{elastic, quasi_static_ldlt};

const GRAVITY: f64 = 9.81;

/// Layer of every cell of a mesh of stacked layers of height `h` along axis `up`.
fn layers_by_height(mesh: &Mesh, up: usize, h: f64) -> Vec<usize> {
    (0..mesh.n_cells())
        .map(|c| {
            let centroid: f64 =
                mesh.cell(c).iter().map(|&n| mesh.nodes[n][up]).sum::<f64>() / mesh.cell(c).len() as f64;
            (centroid / h).floor() as usize
        })
        .collect()
}

/// A plane-strain strip `thickness × layers·h`, `nx` cells across, one row of cells per layer,
/// layer `k` activated at `k · period`, clamped at the bed (`bottom`), under gravity.
fn strip(
    material: Arc<dyn strata::plugin::MaterialModel>,
    thickness: f64,
    h: f64,
    layers: usize,
    nx: usize,
    period: f64,
) -> Model {
    let mesh = rectangle_mesh([-thickness / 2.0, 0.0], [thickness, h * layers as f64], [nx, layers]);
    let cell_layer = layers_by_height(&mesh, 1, h);
    let cell_time = cell_layer.iter().map(|&l| l as f64 * period).collect();
    let mut model = Model::new(mesh, material);
    model.fix("bottom").expect("bottom set");
    model.gravity = Some(Vector3::new(0.0, -GRAVITY, 0.0));
    model.activation = Some(Activation { cell_time, cell_layer, failure: FailureCriteria::default() });
    model
}

/// Moduli of an isotropic material from Young's modulus and Poisson's ratio.
fn moduli(young: f64, poisson: f64) -> (f64, f64) {
    (young / (3.0 * (1.0 - 2.0 * poisson)), young / (2.0 * (1.0 + poisson)))
}

/// Checks after every step that the vertical support reactions carry the weight of the active
/// cells, `W = ρ g Σ A_c` over the cells activated by then (areas in the initial configuration).
struct WeightCheck {
    density: f64,
    full: Mesh,
    cell_time: Vec<f64>,
    worst: f64,
    steps: usize,
    equations: Vec<usize>,
}

impl Observer for WeightCheck {
    fn step_done(&mut self, sim: &Simulation, _report: &StepReport) -> Result<(), String> {
        let weight: f64 = (0..self.full.n_cells())
            .filter(|&c| self.cell_time[c] <= sim.time + 1e-9)
            .map(|c| self.density * GRAVITY * self.full.cell_measure(c, &self.full.nodes))
            .sum();
        let reaction: f64 = sim.reactions().iter().map(|r| r.y).sum();
        self.worst = self.worst.max((reaction - weight).abs() / weight);
        self.steps += 1;
        self.equations.push(sim.n_equations());
        Ok(())
    }
}

/// The supports carry exactly the active weight at every step, and inactive cells add no
/// equations. Tolerance 1e-4: the weight is integrated over each cell's measure when it is
/// activated, which differs from its initial measure by the strain of the layers below at that
/// moment (ρ g H / E ≈ 3e-5 here); equilibrium itself is converged to 1e-8.
#[test]
fn support_reactions_carry_the_active_weight() {
    let (bulk, shear) = moduli(5e7, 0.3);
    let (thickness, h, layers, nx) = (0.1, 0.02, 6, 4);
    let model = strip(elastic(bulk, shear, 2000.0), thickness, h, layers, nx, 10.0);
    let full = model.mesh.clone();
    let cell_time = model.activation.as_ref().expect("activation").cell_time.clone();
    let mut sim = quasi_static_ldlt(model);
    let mut check = WeightCheck { density: 2000.0, full, cell_time, worst: 0.0, steps: 0, equations: Vec::new() };
    run(&mut sim, RunControl { end_time: 50.0, dt: 10.0 }, &mut check).expect("runs");
    println!(
        "{} steps, worst relative reaction error {:.2e}, equations {:?}",
        check.steps, check.worst, check.equations
    );
    assert_eq!(check.steps, 5);
    assert!(check.worst < 1e-4, "reactions differ from the active weight by {:.2e}", check.worst);
    // Layer k active: (k + 2) rows of nx + 1 nodes; the bed row has only its pressure unknown.
    for (step, &eq) in check.equations.iter().enumerate() {
        let rows = step + 3;
        assert_eq!(eq, 3 * (nx + 1) * rows - 2 * (nx + 1), "equations at step {}", step + 1);
    }
    assert!(sim.failure.is_none(), "a stiff short strip does not fail: {:?}", sim.failure);
}

fn aging_concrete(rate: f64, viscoplastic: bool) -> Arc<NamedLaw<FreshConcrete>> {
    let law = FreshConcrete {
        aging: Some(Arc::new(LinearModuli { rate })),
        viscoplastic,
        yield_stress: 1e9,
        ..FreshConcrete::with_default_parameters()
    };
    Arc::new(NamedLaw { name: "fresh_concrete".into(), law: Arc::new(law) })
}

/// One printed layer at constant load keeps its stress while it ages (numerics §3: the elastic
/// strain shrinks as the moduli grow, `b_e ← b_e^(φ_n/φ_n+1)`), and its displacement with it.
/// Tolerance 1e-9 relative: Newton's 1e-8 residual tolerance on a state that does not change.
#[test]
fn an_aging_layer_at_constant_load_keeps_its_stress() {
    let model = strip(aging_concrete(1e-2, false), 0.1, 0.02, 2, 4, 1e9);
    let mut sim = quasi_static_ldlt(model);
    run(&mut sim, RunControl { end_time: 1.0, dt: 1.0 }, &mut ()).expect("first step");
    let sigma0 = sim.cauchy_stress();
    let u0 = sim.displacement.clone();
    run(&mut sim, RunControl { end_time: 500.0, dt: 50.0 }, &mut ()).expect("aging");
    let scale = sigma0.iter().map(|s| s.norm()).fold(0.0, f64::max);
    let drift = sim.cauchy_stress().iter().zip(&sigma0).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max) / scale;
    let u_scale = u0.iter().map(|u| u.norm()).fold(0.0, f64::max);
    let u_drift = sim.displacement.iter().zip(&u0).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max) / u_scale;
    println!("stress drift {drift:.2e}, displacement drift {u_drift:.2e} over φ = 1 → 6");
    assert_eq!(sim.model.mesh.n_cells(), 8, "only the first layer is active");
    assert!(drift < 1e-9 && u_drift < 1e-9, "stress drift {drift:e}, displacement drift {u_drift:e}");
}

/// Every layer's modulus factor is `φ(t − t_k)` of its own activation time `t_k` (first and last
/// layer), to 1e-12: the state stores φ of the age the engine passed.
#[test]
fn each_layer_ages_from_its_activation() {
    let rate = 1e-3;
    let period = 20.0;
    let layers = 4;
    let model = strip(aging_concrete(rate, false), 0.1, 0.02, layers, 2, period);
    let mut sim = quasi_static_ldlt(model);
    let end = 100.0;
    run(&mut sim, RunControl { end_time: end, dt: 10.0 }, &mut ()).expect("runs");
    let fields = strata::output::step_fields(&sim);
    let phi = &fields.cell.iter().find(|(n, _, _)| n == "modulus_factor").expect("modulus_factor field").2;
    let layer = &fields.cell.iter().find(|(n, _, _)| n == "layer").expect("layer field").2;
    for probe in [0, layers - 1] {
        let expected = 1.0 + rate * (end - probe as f64 * period);
        let cells: Vec<usize> = (0..layer.len()).filter(|&c| layer[c] == probe as f64).collect();
        assert!(!cells.is_empty());
        for c in cells {
            assert!((phi[c] - expected).abs() < 1e-12, "layer {probe}: φ = {} vs {expected}", phi[c]);
        }
    }
}

/// Greenhill: a free-standing strip of constant modulus, clamped at the base, buckles under its
/// own weight at `q L³ / (E' I) = 7.837` (`q = ρ g e` per unit depth, `I = e³/12`, plane strain
/// `E' = E / (1 − ν²)`), i.e. `H_cr = (7.837 E' e² / (12 ρ g))^(1/3)` = 0.40 m here. The stability
/// test (negative pivots of the LDLᵀ beyond the pressure equations) fires at the first printed
/// height `H_n = n h` at which the strip is unstable, so `H_cr` lies in `(H_{n-1}, H_n]`; that
/// bracket must hold within 3 %: a 2D continuum of slenderness e/H = 1/8 is softer than the
/// Euler–Bernoulli beam by O((e/H)²) ≈ 1.5 % (shear), and linear triangles are stiffer in bending
/// (the cube root divides a stiffness error by 3). Measured: n = 42 with 4 cells across, 41 with
/// 8, 12 and 16 (H_cr = 0.400 m).
#[test]
fn constant_modulus_strip_buckles_at_greenhill_height() {
    let (young, poisson, density, thickness, h) = (699_700.0, 0.3, 2000.0, 0.05, 0.01);
    let plane_strain = young / (1.0 - poisson * poisson);
    let critical = (7.837 * plane_strain * thickness * thickness / (12.0 * density * GRAVITY)).cbrt();
    let (bulk, shear) = moduli(young, poisson);
    let layers = 50;
    let model = strip(elastic(bulk, shear, density), thickness, h, layers, 8, 1.0);
    let mut sim = quasi_static_ldlt(model);
    run(&mut sim, RunControl { end_time: layers as f64, dt: 1.0 }, &mut ()).expect("runs");
    let failure = sim.failure.clone().expect("the strip buckles before it is printed to 0.5 m");
    let height = failure.layers as f64 * h;
    println!(
        "buckled with {} layers: H = {height:.3} m vs Greenhill {critical:.3} m ({})",
        failure.layers, failure.detail
    );
    assert_eq!(failure.kind, FailureKind::LossOfStability);
    let stable = height - h;
    assert!(
        stable <= 1.03 * critical && height >= 0.97 * critical,
        "stable at {stable} m, unstable at {height} m, H_cr = {critical} m"
    );
}

/// The free-standing column of [`weak_column_collapses_where_rho_g_h_equals_sqrt3_tau0`]: 30
/// layers of `h` = 5 mm, one every 10 s, τ0 = 1 kPa, ρ = 2000 kg/m³, run to the end under
/// `failure`; returns the failure, the simulation, `H_c = √3 τ0 / (ρ g)` and `h`.
fn weak_column(failure: FailureCriteria) -> (strata::engine::FailureEvent, Simulation, f64, f64) {
    let (tau0, density, h) = (1000.0, 2000.0, 0.005);
    let critical = 3f64.sqrt() * tau0 / (density * GRAVITY);
    let layers = 30;
    let width = 0.02;
    let mut mesh = box_mesh([0.0; 3], [width, width, h * layers as f64], [2, 2, layers]);
    let origin = (0..mesh.n_nodes()).find(|&n| mesh.nodes[n].norm() < 1e-12).expect("origin node");
    let on_x = (0..mesh.n_nodes())
        .find(|&n| (mesh.nodes[n] - Vector3::new(width, 0.0, 0.0)).norm() < 1e-12)
        .expect("corner node");
    mesh.node_sets.insert("origin".into(), vec![origin]);
    mesh.node_sets.insert("on_x".into(), vec![on_x]);
    let cell_layer = layers_by_height(&mesh, 2, h);
    let cell_time = cell_layer.iter().map(|&l| l as f64 * 10.0).collect();
    let law = FreshConcrete {
        yield_stress: tau0,
        viscosity: 10.0,
        bulk_modulus: 2e6,
        shear_modulus: 1e6,
        density,
        ..FreshConcrete::with_default_parameters()
    };
    let mut model = Model::new(mesh, Arc::new(NamedLaw { name: "fresh_concrete".into(), law: Arc::new(law) }));
    use strata::model::{Amplitude, Prescribed};
    let zero = || Prescribed::Displacement { value: 0.0, amplitude: Amplitude::constant() };
    model.prescribe("bottom", 2, zero()).expect("bed");
    model.prescribe("origin", 0, zero()).expect("origin");
    model.prescribe("origin", 1, zero()).expect("origin");
    model.prescribe("on_x", 1, zero()).expect("rotation");
    model.gravity = Some(Vector3::new(0.0, 0.0, -GRAVITY));
    model.activation = Some(Activation { cell_time, cell_layer, failure });
    let mut sim = quasi_static_ldlt(model);
    run(&mut sim, RunControl { end_time: 10.0 * layers as f64, dt: 10.0 }, &mut ()).expect("runs");
    let failure = sim.failure.clone().expect("the column collapses");
    println!(
        "{} with {} layers: H = {:.4} m vs √3 τ0/(ρ g) = {critical:.4} m ({}); yielded fractions {:?}",
        failure.kind.name(),
        failure.layers,
        failure.layers as f64 * h,
        failure.detail,
        &sim.structure.yielded_fraction[..4]
    );
    (failure, sim, critical, h)
}

/// Plastic collapse: a free-standing column (3D, square section, frictionless bed) of
/// viscoplastic material with yield stress τ0 is in uniaxial stress `σ_zz = −ρ g (H − z)`, so its
/// bottom yields through once `ρ g H` exceeds `√3 τ0` by the weight of one layer (the bottom layer's
/// points sit up to one layer above the bed). Expected failure within `[H_c, H_c + 2h]`,
/// `H_c = √3 τ0 / (ρ g)` (the second layer height allows for the viscous overstress and the
/// collapse fraction of 90 %).
#[test]
fn weak_column_collapses_where_rho_g_h_equals_sqrt3_tau0() {
    let (failure, _, critical, h) = weak_column(FailureCriteria::default());
    let height = failure.layers as f64 * h;
    assert_eq!(failure.kind, FailureKind::PlasticCollapse);
    assert_eq!(failure.layer, 0, "the bottom layer yields through");
    assert!(height >= critical && height <= critical + 2.0 * h, "H = {height} vs H_c = {critical}");
}

/// The same column with the flow criterion alone (no yielded fraction), at its build speed
/// `h / 10 s` = 5e-4 m/s: it flows once its bottom has yielded through, so it collapses where the
/// yielded fraction says, plus the 3 accepted steps (one layer each) the criterion waits, at most
/// 2 more layers: within `[H_c, H_c + 4h]` (measured: 20 layers, 19 by the yielded fraction,
/// flowing at 0.1–0.18 m/s, 200× the build speed). A criterion that fired early (a standing
/// column settles by its elastic strain only) or never fails this.
#[test]
fn weak_column_collapses_by_flow_where_rho_g_h_equals_sqrt3_tau0() {
    let criteria =
        FailureCriteria { collapse_fraction: None, collapse_speed: Some(0.005 / 10.0), ..FailureCriteria::default() };
    let (failure, _, critical, h) = weak_column(criteria);
    let height = failure.layers as f64 * h;
    assert_eq!(failure.kind, FailureKind::PlasticCollapse);
    assert!(failure.detail.starts_with("the structure flows"), "{}", failure.detail);
    assert!(height >= critical && height <= critical + 4.0 * h, "H = {height} vs H_c = {critical}");
}
