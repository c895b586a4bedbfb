//! Globalisation of Newton by the backtracking line search (`NewtonSettings::line_search`,
//! engine/settings.rs) on a Bingham column that flows everywhere.
//!
//! The column of the fresh-concrete law as a Bingham fluid (`τ0` = 1 or 5 Pa, `η` = 10 Pa s,
//! `K/G = 100`) between roller walls on a fixed bed, under gravity, `Δt` = 0.1 s, 10 × 20 cells,
//! remeshed by `pfem_2d` at every step. The elastic deviator of the first step (`q ≈ 160 Pa`) is
//! far above `√3 τ0`, so every point flows, and the flow direction `N = dev τ / |dev τ|` turns
//! within a strain of order `√3 τ0 / 2G` ≈ 1e-5, far less than a Newton correction: with full
//! Newton steps the residual stalls at ~1e-3 of the first one and cycles until the iteration cap
//! (the tangent is consistent: along the Newton direction it matches central differences of the
//! global residual to 1e-8 relative), and the steps are cut until the run gives up. With the
//! line search every step converges without a cut, and the pressure is the hydrostatic closed
//! form of the column at rest (tests/tests/pfem_remeshing.rs, test 3).

use strata::engine::{NewtonSettings, PfemBody, Plugins, Simulation, StepReport};
use strata_builtin::quasi_static::QuasiStatic;
use strata_builtin::remesh::pfem_2d::Pfem2d;
use strata_builtin::remesh::settings::Pfem2dSettings;

const RHO: f64 = strata_tests::FLUID_DENSITY;
const G_ACC: f64 = 9.81;
/// Nearly incompressible: `K/G = 100`.
const BULK: f64 = strata_tests::FLUID_BULK_MODULUS;
const VISCOSITY: f64 = 10.0;
const WIDTH: f64 = 0.2;
const HEIGHT: f64 = 0.4;
/// Node spacing of the mesh and target spacing of the remesher, m (10 × 20 cells).
const SPACING: f64 = 0.02;
const DT: f64 = 0.1;
/// Steps: the column is at rest (predictor exact, no Newton iteration) from about step 6 on.
const STEPS: usize = 8;

/// The Bingham column of yield stress `tau0` with the given Newton settings.
fn column(tau0: f64, settings: NewtonSettings) -> Simulation {
    let model = strata_tests::walled_column(strata_tests::bingham_fluid(tau0, VISCOSITY), WIDTH, HEIGHT, SPACING);
    let remesher = Pfem2d::new(Pfem2dSettings { every: 1, ..Pfem2dSettings::new(SPACING) }).expect("valid settings");
    let plugins = Plugins {
        integrator: Box::new(QuasiStatic),
        linear_solver: Box::new(strata::solver::FaerLu::new()),
        bodies: vec![PfemBody::whole(Box::new(remesher))],
        tying: Vec::new(),
    };
    Simulation::new(model, plugins, settings).expect("valid model")
}

/// Runs `STEPS` steps; stops at the first step that fails (after its cuts).
fn run(sim: &mut Simulation) -> Result<Vec<StepReport>, String> {
    (0..STEPS).map(|_| sim.advance(DT).map_err(|e| format!("{:?}", e.attempts.last()))).collect()
}

/// With the default settings (line search on) the column converges in every step without a
/// cut, in few Newton iterations, and ends at the hydrostatic pressure.
#[test]
fn flowing_bingham_column_converges_without_cuts() {
    assert!(NewtonSettings::default().line_search.is_some(), "the line search is on by default");
    for tau0 in [1.0, 5.0] {
        let mut sim = column(tau0, NewtonSettings::default());
        let reports = run(&mut sim).unwrap_or_else(|e| panic!("τ0 = {tau0}: a step failed: {e}"));
        let iterations: Vec<usize> = reports.iter().map(StepReport::newton_iterations).collect();
        let backtracks: usize = reports.iter().flat_map(|r| &r.iterations).map(|i| i.backtracks).sum();
        eprintln!(
            "τ0 = {tau0} Pa: Newton iterations per step {iterations:?}, {} in all, {backtracks} backtracks, {} cuts",
            sim.counters.newton_iterations, sim.counters.cuts
        );
        assert_eq!(sim.counters.cuts, 0, "τ0 = {tau0}: steps were cut: {:?}", sim.cut_log);
        // Measured: at most 16 iterations per step (τ0 = 5; 13 before the PFEM's total pressure
        // law of fem/mixed_up.rs, whose tangent is exact: the symmetric K_pu gives the same
        // counts); the cap is 25. 20 leaves a margin while catching a return to stalling, where
        // steps run into the cap.
        assert!(iterations.iter().all(|&n| n <= 20), "τ0 = {tau0}: iterations {iterations:?}");
        // The accepted iterates were reached by damped steps: the line search did the work.
        assert!(backtracks > 0, "τ0 = {tau0}: no backtrack, the test no longer exercises the line search");
        // At rest, as in pfem_remeshing's viscoplastic column: `p = -ρ0 g (H - Y)` up to the
        // deviator on the yield surface ((2/3)√3 τ0), the factor J (ρ0 g H)²/K and the
        // discretisation (1 % of ρ0 g H), in the interior (O(h) layers at the top and the bed).
        let weight = RHO * G_ACC * HEIGHT;
        // The consistent stabilisation of the remeshed domain adds nothing for a hydrostatic
        // pressure (fem/mixed_up.rs; the plain Dohrmann–Bochev term measured 106 Pa here at
        // τ0 = 5, beyond this bound).
        let bound = 2.0 / 3.0 * 3f64.sqrt() * tau0 + weight * weight / BULK + 0.01 * weight;
        let worst = sim
            .initial_positions
            .iter()
            .enumerate()
            .filter(|(_, x0)| x0.y >= 2.0 * SPACING && x0.y <= HEIGHT - 2.0 * SPACING)
            .map(|(node, x0)| (sim.pressure[node] + RHO * G_ACC * (HEIGHT - x0.y)).abs())
            .fold(0.0, f64::max);
        eprintln!("τ0 = {tau0}: largest interior |p + ρ0 g (H - Y)| = {worst:.3e} Pa (bound {bound:.3e} Pa)");
        assert!(worst < bound, "τ0 = {tau0}: pressure off the hydrostatic closed form by {worst} Pa (bound {bound})");
    }
}

/// Without the line search the same column stalls and is cut: the failure the line search fixes
/// (if this starts converging, the first test no longer shows that the line search is needed).
#[test]
fn full_newton_steps_stall_on_the_flowing_column() {
    for tau0 in [1.0, 5.0] {
        let mut sim = column(tau0, NewtonSettings { line_search: None, ..NewtonSettings::default() });
        let outcome = run(&mut sim);
        eprintln!(
            "τ0 = {tau0} Pa without line search: {} cuts, outcome {:?}",
            sim.counters.cuts,
            outcome.as_ref().err()
        );
        assert!(sim.counters.cuts > 0, "τ0 = {tau0}: full Newton steps converged without a cut");
        assert!(sim.cut_log.iter().all(|c| c.reason.contains("iteration cap")), "{:?}", sim.cut_log);
    }
}
