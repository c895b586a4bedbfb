//! Failures of printed structures named for what they are (docs/architecture.md, Failure
//! handling): a step of an activation run that cannot be solved is a limit point of the
//! structure (a result) only with evidence of one; a failing linear solver, a failing process
//! script or Newton failing without evidence is a numerical failure (`RunError`). A cut attempt
//! is set up for its own end: it activates only the cells due by then and detects contact with
//! the obstacles where they are then.

use nalgebra::Vector3;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use strata::engine::{NewtonSettings, Plugins, RunControl, RunError, Simulation, StepFailureKind, run};
use strata::mesh::rectangle_mesh;
use strata::model::{Activation, ContactKind, FailureCriteria, Model, RigidObstacle};
use strata::plugin::{LinearSolver, LinearSolverStats};
use strata::process::NozzleMotion;
use strata::solver::{FaerLdlt, FaerLu, SparsePattern};
use strata_builtin::quasi_static::QuasiStatic;
use strata_tests::elastic;

const GRAVITY: f64 = 9.81;
const DENSITY: f64 = 2000.0;

/// A plane-strain strip 0.1 m wide, `nx` cells across, one row of cells 0.02 m high per layer,
/// layer `k` activated at `times[k]`, clamped at the bed, under gravity, of a stiff elastic
/// material (E ≈ 50 MPa: the strip stands).
fn strip(times: &[f64], nx: usize) -> Model {
    let h = 0.02;
    let mesh = rectangle_mesh([-0.05, 0.0], [0.1, h * times.len() as f64], [nx, times.len()]);
    let cell_layer: Vec<usize> = (0..mesh.n_cells())
        .map(|c| {
            let y = mesh.cell(c).iter().map(|&n| mesh.nodes[n].y).sum::<f64>() / 3.0;
            (y / h).floor() as usize
        })
        .collect();
    let cell_time = cell_layer.iter().map(|&l| times[l]).collect();
    let mut model = Model::new(mesh, elastic(4.17e7, 1.92e7, DENSITY));
    model.fix("bottom").expect("bottom set");
    model.gravity = Some(Vector3::new(0.0, -GRAVITY, 0.0));
    model.activation = Some(Activation { cell_time, cell_layer, failure: FailureCriteria::default() });
    model
}

/// A quasi-static simulation of `model` with `linear_solver`.
fn simulation(model: Model, linear_solver: Box<dyn LinearSolver>) -> Simulation {
    let plugins = Plugins { integrator: Box::new(QuasiStatic), linear_solver, bodies: Vec::new(), tying: Vec::new() };
    Simulation::new(model, plugins, NewtonSettings::default()).expect("valid model")
}

/// A test plugin: the LDLᵀ solver, whose factorizations fail while `fail` is set (and, with
/// `once`, clear it when they do).
struct SwitchedSolver {
    inner: FaerLdlt,
    fail: Arc<AtomicBool>,
    once: bool,
}

impl LinearSolver for SwitchedSolver {
    fn name(&self) -> &str {
        "switched"
    }
    fn analyze(&mut self, pattern: &SparsePattern) -> Result<(), String> {
        self.inner.analyze(pattern)
    }
    fn factorize(&mut self, pattern: &SparsePattern, values: &[f64]) -> Result<(), String> {
        if self.fail.load(Ordering::SeqCst) {
            if self.once {
                self.fail.store(false, Ordering::SeqCst);
            }
            return Err("test solver: factorization refused".into());
        }
        self.inner.factorize(pattern, values)
    }
    fn solve(&mut self, rhs: &mut [f64]) -> Result<(), String> {
        self.inner.solve(rhs)
    }
    fn stats(&self) -> LinearSolverStats {
        self.inner.stats()
    }
    fn inertia(&self) -> Option<strata::plugin::Inertia> {
        self.inner.inertia()
    }
}

/// A switched solver and its switch.
fn switched(once: bool) -> (Box<dyn LinearSolver>, Arc<AtomicBool>) {
    let fail = Arc::new(AtomicBool::new(false));
    (Box::new(SwitchedSolver { inner: FaerLdlt::new(), fail: fail.clone(), once }), fail)
}

/// The step failure of a run that must stop with an error, and the time it stopped at.
fn run_error(sim: &mut Simulation, end_time: f64) -> strata::engine::StepFailure {
    match run(sim, RunControl { end_time, dt: 10.0 }, &mut ()) {
        Err(RunError::Step(f)) => f,
        other => panic!("expected a step failure, got {other:?} (structure failure {:?})", sim.failure),
    }
}

/// A linear solver that fails after the first accepted step ends the run with a linear-solver
/// error: not a limit point of a strip that stands.
#[test]
fn a_failing_linear_solver_is_an_error_not_a_limit_point() {
    let (solver, fail) = switched(false);
    let mut sim = simulation(strip(&[0.0, 10.0, 20.0, 30.0], 4), solver);
    sim.advance(10.0).expect("the first step");
    fail.store(true, Ordering::SeqCst);
    let f = run_error(&mut sim, 40.0);
    println!("{f}");
    assert_eq!(f.kind, StepFailureKind::LinearSolver);
    assert!(f.to_string().contains("factorization refused"), "{f}");
    assert!(sim.failure.is_none(), "recorded as a structure failure: {:?}", sim.failure);
    assert_eq!(sim.time, 10.0);
}

/// A nozzle path (here: an obstacle's motion) whose script fails at t > 15 s.
struct FailingScript;

impl NozzleMotion for FailingScript {
    fn position(&self, t: f64) -> Result<Vector3<f64>, String> {
        if t > 15.0 { Err(format!("script error: no position at t = {t} s")) } else { Ok(Vector3::zeros()) }
    }
}

/// A process script that fails in the second step ends the run with an error naming it (the
/// contact detection that calls it is part of the step's set-up), not a limit point.
#[test]
fn a_failing_script_is_an_error_not_a_limit_point() {
    let mut model = strip(&[0.0, 10.0, 20.0, 30.0], 4);
    let mut obstacle = RigidObstacle::fixed(
        "far",
        Vector3::new(1.0, 1.0, 0.0),
        Vector3::new(2.0, 2.0, 0.0),
        ContactKind::Frictionless,
    );
    obstacle.motion = Some(Arc::new(FailingScript));
    model.process.obstacles.push(obstacle);
    let mut sim = simulation(model, Box::new(FaerLdlt::new()));
    let f = run_error(&mut sim, 40.0);
    println!("{f}");
    assert_eq!(f.kind, StepFailureKind::SetUp);
    assert!(f.to_string().contains("script error: no position at t = 20 s"), "{f}");
    assert!(sim.failure.is_none(), "recorded as a structure failure: {:?}", sim.failure);
    assert_eq!(sim.time, 10.0);
}

/// Newton that cannot converge (capped at one iteration after the first step) on a strip that
/// stands: the tangent stays positive definite and the displacement rate does not grow, so there
/// is no evidence of a limit point and the run stops with an error ("no convergence").
#[test]
fn no_convergence_without_evidence_is_an_error() {
    let mut sim = simulation(strip(&[0.0, 10.0, 20.0, 30.0], 4), Box::new(FaerLdlt::new()));
    sim.advance(10.0).expect("the first step");
    sim.settings.max_iterations = 1;
    let f = run_error(&mut sim, 40.0);
    println!("{f}");
    assert_eq!(f.kind, StepFailureKind::NoEquilibrium);
    assert_eq!(f.evidence, None);
    assert!(f.to_string().contains("no evidence of a limit point"), "{f}");
    assert!(sim.failure.is_none(), "recorded as a structure failure: {:?}", sim.failure);
    // The failed step's cells are deactivated again: the state is the last accepted one.
    assert_eq!(sim.model.mesh.n_cells(), 2 * 4 * 2, "layers 0 and 1");
}

/// A cut attempt ends earlier, so it activates only the cells due by its own end: the second
/// step is tried to 20 s (layer 2 is due at 16 s), its factorization is refused once, and the
/// cut attempt to 15 s must run without layer 2. Checked by the mesh, the activation counter,
/// the measure bookkeeping and the support reactions, which carry exactly the weight of the
/// layers 0 and 1 (tolerance 1e-4 as in tests/tests/activation.rs: the weight is integrated on
/// the cells' measure at activation, strained by ρ g H / E ≈ 1e-5 relative to the initial one).
#[test]
fn a_cut_attempt_activates_only_the_cells_due_by_its_end() {
    let nx = 4;
    let (solver, fail) = switched(true);
    let mut sim = simulation(strip(&[0.0, 10.0, 16.0, 30.0], nx), solver);
    sim.advance(10.0).expect("the first step");
    let created = sim.measure_balance.created;
    fail.store(true, Ordering::SeqCst);
    let report = sim.advance(10.0).expect("the cut attempt converges");
    assert_eq!((report.cuts, report.dt, sim.time), (1, 5.0, 15.0));
    assert!(report.cut_reasons[0].1.contains("factorization refused"));
    let layer_cells = 2 * nx;
    assert_eq!(sim.model.mesh.n_cells(), 2 * layer_cells, "layer 2 (due at 16 s) is not active at 15 s");
    assert_eq!(sim.counters.activated_cells, layer_cells, "layer 1 activated, layer 2 undone");
    // Round-off of adding and taking back the same measure.
    let taken_back = (sim.measure_balance.created - created).abs();
    assert!(taken_back <= 1e-12 * created, "the undone layer's measure is taken back: {taken_back:e}");
    let weight = DENSITY * GRAVITY * 0.1 * 0.04;
    let reaction: f64 = sim.reactions().iter().map(|r| r.y).sum();
    assert!((reaction - weight).abs() < 1e-4 * weight, "reaction {reaction} vs the weight of 2 layers {weight}");
    // The next step activates it.
    sim.advance(10.0).expect("the third step");
    assert_eq!(sim.model.mesh.n_cells(), 3 * layer_cells);
    let reaction: f64 = sim.reactions().iter().map(|r| r.y).sum();
    assert!((reaction - 1.5 * weight).abs() < 1e-4 * weight, "reaction {reaction} vs 3 layers");
}

/// An obstacle moving down at 0.03 m/s, 0.02 m above the top of a block.
struct Descending;

impl NozzleMotion for Descending {
    fn position(&self, t: f64) -> Result<Vector3<f64>, String> {
        Ok(Vector3::new(0.0, -0.03 * t, 0.0))
    }
}

/// A cut attempt detects contact where the obstacles are at its own end. A plate descends onto
/// an unloaded elastic block (1 m, fixed at the bottom, no gravity): at 1 s it is 0.01 m into the
/// block's top, at 0.5 s still 0.005 m above it. The step to 1 s is refused once by the solver;
/// the cut attempt to 0.5 s must find no contact and leave the block at rest (exactly: nothing
/// loads it). Detected with the full step, the top nodes would be held on the plate's face at
/// 0.5 s, i.e. pulled 0.005 m up. The next step, to 1.5 s, presses the top down onto the face.
#[test]
fn a_cut_attempt_detects_contact_for_its_own_end() {
    let mesh = rectangle_mesh([0.0, 0.0], [1.0, 1.0], [4, 4]);
    let mut model = Model::new(mesh, elastic(4.17e7, 1.92e7, DENSITY));
    model.fix("bottom").expect("bottom set");
    let lower = Vector3::new(-1.0, 1.02, 0.0);
    let mut plate = RigidObstacle::fixed("plate", lower, Vector3::new(2.0, 2.0, 0.0), ContactKind::Frictionless);
    plate.motion = Some(Arc::new(Descending));
    model.process.obstacles.push(plate);
    let (solver, fail) = switched(true);
    let mut sim = simulation(model, solver);
    fail.store(true, Ordering::SeqCst);
    let report = sim.advance(1.0).expect("the cut attempt converges");
    assert_eq!((report.cuts, report.dt), (1, 0.5));
    assert!(report.cut_reasons[0].1.contains("factorization refused"));
    let moved = sim.displacement.iter().map(|u| u.norm()).fold(0.0, f64::max);
    assert_eq!(moved, 0.0, "the block moved by {moved:e} m");
    assert_eq!(sim.obstacle_contact_counts(), [0]);
    sim.advance(1.0).expect("the next step");
    let top = sim.model.mesh.nodes.iter().map(|x| x.y).fold(f64::NEG_INFINITY, f64::max);
    // The face is at 1.02 − 0.03 · 1.5 = 0.975 m; positions to round-off.
    assert!((top - 0.975).abs() < 1e-12, "top at {top} m");
    assert_eq!(sim.obstacle_contact_counts(), [5]);
}

/// `activation.stability = true` with a solver that reports no inertia (LU) cannot check loss of
/// stability: every accepted step is counted and the summary and the terminal get a warning
/// naming the solver; with LDLᵀ nothing is unchecked.
#[test]
fn stability_without_inertia_is_warned() {
    let mut sim = simulation(strip(&[0.0, 10.0, 20.0], 4), Box::new(FaerLu::new()));
    run(&mut sim, RunControl { end_time: 30.0, dt: 10.0 }, &mut ()).expect("runs");
    assert_eq!(sim.structure.stability_unchecked_steps, 3);
    let warnings = sim.structure_warnings();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    let warning = warnings[0].clone();
    println!("{warning}");
    assert!(warning.contains("NOT checked at 3 of 3") && warning.contains("faer_lu"), "{warning}");
    let summary = strata::output::summarize(&sim, 0.0, 0.0, Default::default(), &[], None);
    assert_eq!(summary.warnings, [warning]);
    let mut sim = simulation(strip(&[0.0, 10.0, 20.0], 4), Box::new(FaerLdlt::new()));
    run(&mut sim, RunControl { end_time: 30.0, dt: 10.0 }, &mut ()).expect("runs");
    assert_eq!(sim.structure.stability_unchecked_steps, 0);
    assert!(sim.structure_warnings().is_empty());
}

/// A genuine limit point: the free-standing viscoplastic column of
/// `weak_column_collapses_where_rho_g_h_equals_sqrt3_tau0` (tests/tests/activation.rs) with the
/// plastic-collapse and stability checks off, so that it is printed past `ρ g H = √3 τ0` until its steps find
/// no equilibrium. That is a result (`Ok`, a `limit_point` failure of the structure) because of
/// the evidence, which must be there and name itself.
#[test]
fn an_overloaded_column_reaches_a_limit_point_with_evidence() {
    let (tau0, h, layers, width) = (1000.0, 0.005, 30, 0.02);
    let critical = 3f64.sqrt() * tau0 / (DENSITY * GRAVITY);
    let mut mesh = strata::mesh::box_mesh([0.0; 3], [width, width, h * layers as f64], [2, 2, layers]);
    let find = |mesh: &strata::mesh::Mesh, x: Vector3<f64>| {
        (0..mesh.n_nodes()).find(|&n| (mesh.nodes[n] - x).norm() < 1e-12).expect("corner node")
    };
    let (origin, on_x) = (find(&mesh, Vector3::zeros()), find(&mesh, Vector3::new(width, 0.0, 0.0)));
    mesh.node_sets.insert("origin".into(), vec![origin]);
    mesh.node_sets.insert("on_x".into(), vec![on_x]);
    let cell_layer: Vec<usize> = (0..mesh.n_cells())
        .map(|c| (mesh.cell(c).iter().map(|&n| mesh.nodes[n].z).sum::<f64>() / 4.0 / h).floor() as usize)
        .collect();
    let cell_time = cell_layer.iter().map(|&l| l as f64 * 10.0).collect();
    let law = strata_builtin::fresh_concrete::FreshConcrete {
        yield_stress: tau0,
        viscosity: 10.0,
        bulk_modulus: 2e6,
        shear_modulus: 1e6,
        density: DENSITY,
        ..strata_builtin::fresh_concrete::FreshConcrete::with_default_parameters()
    };
    let mut model =
        Model::new(mesh, Arc::new(strata::plugin::NamedLaw { name: "fresh_concrete".into(), law: Arc::new(law) }));
    use strata::model::{Amplitude, Prescribed};
    let zero = || Prescribed::Displacement { value: 0.0, amplitude: Amplitude::constant() };
    model.prescribe("bottom", 2, zero()).expect("bed");
    model.prescribe("origin", 0, zero()).expect("origin");
    model.prescribe("origin", 1, zero()).expect("origin");
    model.prescribe("on_x", 1, zero()).expect("rotation");
    model.gravity = Some(Vector3::new(0.0, 0.0, -GRAVITY));
    let failure = FailureCriteria { stability: false, collapse_fraction: None, ..FailureCriteria::default() };
    model.activation = Some(Activation { cell_time, cell_layer, failure });
    let mut sim = simulation(model, Box::new(FaerLdlt::new()));
    let end = 10.0 * layers as f64;
    let outcome = run(&mut sim, RunControl { end_time: end, dt: 10.0 }, &mut ());
    let failure = sim.failure.clone();
    println!(
        "outcome {outcome:?}\nfailure {failure:?}\nH_c = {critical:.4} m, rates {:?}, yielded {:?}",
        sim.structure.displacement_rates,
        &sim.structure.yielded_fraction[..4]
    );
    outcome.expect("a limit point is a result");
    let failure = failure.expect("the column fails");
    assert_eq!(failure.kind, strata::engine::FailureKind::LimitPoint);
    let evidence = failure.evidence.expect("a limit point has evidence");
    assert!(!evidence.detail.is_empty());
    // Where plasticity puts it: within [H_c, H_c + 3h], the bracket of the plastic-collapse test
    // (H_c + 2h: viscous overstress, 90 % yielded) and one layer more for the mechanism to run
    // away until no step finds equilibrium. Measured: 20 layers, H = 0.100 m, H_c = 0.0883 m.
    let height = failure.layers as f64 * h;
    assert!(height >= critical && height <= critical + 3.0 * h, "H = {height} vs H_c = {critical}");
}

/// Example 03's box (1 cm/s, rectangular layer) fails by a plastic mechanism in its lower
/// layers, after about 13 layers (README): either a plastic collapse, measured directly, or a
/// `limit_point`, which must come with its evidence. Measured: `plastic_collapse` with 13 layers
/// at t = 1555 s (layer 5 90 % yielded). Long: about a minute in release, 6 minutes in the test
/// profile on a busy machine:
/// `cargo test --release -p strata-tests --test activation_failures -- --ignored`.
#[test]
#[ignore]
fn example_03_box_fails_with_evidence() {
    use strata::engine::FailureKind;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/03_box_collapse/scene.toml");
    let scene = strata::scene::load_scene(&path, &[]).expect("scene");
    let dir = strata::scene::scene_dir(&path);
    let built = strata::scene::build(&scene, "scene.toml", &dir, &strata_builtin::builtin_registry()).expect("built");
    let mut sim = Simulation::new(built.model, built.plugins, built.settings).expect("simulation");
    run(&mut sim, built.control, &mut ()).expect("a failure of the box is a result");
    let f = sim.failure.clone().expect("the box fails");
    println!(
        "{} with {} layers at t = {:.1} s: {}; evidence {:?}; rates {:?}; yielded {:?}; {} steps, {} cuts",
        f.kind.name(),
        f.layers,
        f.time,
        f.detail,
        f.evidence,
        sim.structure.displacement_rates,
        &sim.structure.yielded_fraction[..3],
        sim.counters.steps,
        sim.counters.cuts
    );
    assert!(matches!(f.kind, FailureKind::LimitPoint | FailureKind::PlasticCollapse), "{f:?}");
    assert_eq!(f.kind == FailureKind::LimitPoint, f.evidence.is_some());
    assert!((11..=15).contains(&f.layers), "{} layers (README: 13)", f.layers);
}
