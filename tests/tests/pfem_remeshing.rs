//! PFEM runs through the engine with the `pfem_2d` remesher (plugins/builtin/src/remesh/),
//! remeshing at the start of every step, with the fresh-concrete law (von Mises, `η' = 3η`,
//! docs/theory/material.md).
//!
//! 1. **Hydrostatic column at rest**: the law with a yield stress far above the stresses (it
//!    does not flow: hyperelastic), confined by roller walls (x fixed on the sides) on a fixed
//!    bed, under gravity. Rollers make the state uniaxial strain, so vertical equilibrium gives
//!    `σ_yy = -ρ0 g (H - Y)` exactly (the weight of the material above, per unit width; `Y` the
//!    initial height), and in the small-strain limit `σ_xx = σ_zz = λ ε_yy`, so the mean stress
//!    is `σ_m = K/(K + 4G/3) σ_yy`, i.e. hydrostatic up to `4G/(3K)` = 1.3 % for `K/G = 100`.
//!    `p` is the Kirchhoff mean stress (docs/theory.md: tension positive, so compression is
//!    negative): `p = J σ_m`, and `J`, like the finite-strain corrections, differs from 1 by
//!    `ε ≤ ρ0 g H/(K + 4G/3)` ≈ 8e-4. The closed form is `p = -K/(K + 4G/3) ρ0 g (H - Y)`.
//!    Remeshing at every step must not make the column drift: the end state equals the
//!    state right after the first remesh, is within the discretisation error of the run without
//!    remeshing, and the domain area is unchanged by the remeshes.
//! 2. **Slumping Bingham block**: a block with a low yield stress on a no-slip bed, free sides
//!    and top, quasi-static (Stokes-like viscoplastic flow), remeshed at every step while its
//!    height drops by more than 10 %. The remeshes themselves keep the area (round-off), the
//!    report states the areas and quality of the meshes, and the total area change stays within
//!    measured bounds (it exceeds the elastic `ρ0 g H / K`: see the comments at the assertions),
//!    while the stress-free area `Σ A/J` (the mass) is conserved to round-off by the projection.
//! 3. **Viscoplastic column at rest**: the column of a Bingham fluid (`τ0 = 10 Pa`): hydrostatic
//!    pressure `-ρ0 g (H - Y)` and no drift over 20 remeshes at rest.
//! 4. **Projection** (engine/projection.rs): a uniform state is kept bit for bit, a linear `ln J`
//!    is carried exactly up to the mass repair, the material's `J_e` follows the projected `J`,
//!    and nodes inserted on a fixed boundary edge take the Dirichlet conditions of their set.

use nalgebra::Vector3;
use std::sync::Arc;
use strata::engine::{NewtonSettings, PfemBody, Plugins, Simulation, StepReport};
use strata::fem::simplex::quality;
use strata::mesh::{Mesh, rectangle_mesh};
use strata::model::{Amplitude, Model, Prescribed};
use strata::plugin::{NamedLaw, Remesher};
use strata_builtin::fresh_concrete::FreshConcrete;
use strata_builtin::quasi_static::QuasiStatic;
use strata_builtin::remesh::pfem_2d::Pfem2d;
use strata_builtin::remesh::settings::Pfem2dSettings;

const RHO: f64 = strata_tests::FLUID_DENSITY;
const G_ACC: f64 = 9.81;
/// Nearly incompressible: `K/G = 100`.
const BULK: f64 = strata_tests::FLUID_BULK_MODULUS;
const SHEAR: f64 = strata_tests::FLUID_SHEAR_MODULUS;
/// Node spacing of the meshes and target spacing of the remesher, m.
const SPACING: f64 = 0.02;

/// The fresh-concrete law as a Bingham fluid (no aging) with yield stress `tau0` and viscosity `eta`.
fn bingham(tau0: f64, eta: f64) -> Arc<NamedLaw<FreshConcrete>> {
    strata_tests::bingham_fluid(tau0, eta)
}

/// Fixes component `c` of the nodes of set `set`.
fn fix(model: &mut Model, set: &str, c: usize) {
    model.prescribe(set, c, Prescribed::Displacement { value: 0.0, amplitude: Amplitude::constant() }).unwrap();
}

/// A quasi-static simulation, with the `pfem_2d` remesher (every step, default factors) if asked.
fn simulation(model: Model, remesh: bool) -> Simulation {
    let bodies = if remesh { vec![PfemBody::whole(Box::new(remesher()))] } else { Vec::new() };
    let plugins = Plugins {
        integrator: Box::new(QuasiStatic),
        linear_solver: Box::new(strata::solver::FaerLu::new()),
        bodies,
        tying: Vec::new(),
    };
    Simulation::new(model, plugins, NewtonSettings::default()).expect("valid model")
}

/// `pfem_2d` with the schema defaults for `h = SPACING`, due at every step.
fn remesher() -> Pfem2d {
    Pfem2d::new(Pfem2dSettings { every: 1, ..Pfem2dSettings::new(SPACING) }).expect("valid settings")
}

/// Domain area `Σ_c A_c` at the current positions.
fn area(mesh: &Mesh) -> f64 {
    mesh.total_measure(&mesh.nodes)
}

/// Smallest cell quality of the mesh (1 = equilateral).
fn min_quality(mesh: &Mesh) -> f64 {
    (0..mesh.n_cells()).map(|c| quality(2, mesh.cell(c), &mesh.nodes)).fold(f64::INFINITY, f64::min)
}

/// The node of `positions` nearest to `x`, and its distance.
fn nearest(positions: &[Vector3<f64>], x: &Vector3<f64>) -> (usize, f64) {
    positions
        .iter()
        .enumerate()
        .map(|(i, y)| (i, (y - x).norm()))
        .fold((usize::MAX, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a })
}

const COLUMN_WIDTH: f64 = 0.2;
const COLUMN_HEIGHT: f64 = 0.4;
const COLUMN_STEPS: usize = 30;
/// Yield stress of the column: the largest deviatoric stress is `q = 2G/(K + 4G/3) ρ0 g H`
/// ≈ 160 Pa, so 1 MPa never yields.
const COLUMN_TAU0: f64 = 1.0e6;
/// Viscosity (unused below yield).
const COLUMN_ETA: f64 = 10.0;
const COLUMN_DT: f64 = 0.1;

/// The column run over `steps` steps; returns the simulation and the step reports.
fn column(remesh: bool, steps: usize) -> (Simulation, Vec<StepReport>) {
    column_of(COLUMN_TAU0, remesh, steps)
}

/// The column of yield stress `tau0` (viscosity [`COLUMN_ETA`]) run over `steps` steps.
fn column_of(tau0: f64, remesh: bool, steps: usize) -> (Simulation, Vec<StepReport>) {
    let model = strata_tests::walled_column(bingham(tau0, COLUMN_ETA), COLUMN_WIDTH, COLUMN_HEIGHT, SPACING);
    let mut sim = simulation(model, remesh);
    let reports = (0..steps).map(|_| sim.advance(COLUMN_DT).expect("column step converges")).collect();
    (sim, reports)
}

#[test]
fn hydrostatic_column_stays_at_rest_over_many_remeshes() {
    let (reference, _) = column(false, COLUMN_STEPS);
    let (sim, reports) = column(true, COLUMN_STEPS);
    // The same run stopped at step 10, after which the column is at rest up to the jitter of
    // the stabilisation on a remeshed grid (see the drift bound below).
    let (first, _) = column(true, 10);
    let remeshes = reports.iter().filter(|r| r.remesh.is_some()).count();
    // `every = 1` is due at every step after the first (`step > 0`).
    assert_eq!(remeshes, COLUMN_STEPS - 1);
    assert_eq!(sim.counters.remeshes, COLUMN_STEPS - 1);

    // The boundary is kept: every remesh leaves the area unchanged up to round-off of the
    // summed cell areas (~1e-16 relative per remesh).
    let a0 = COLUMN_WIDTH * COLUMN_HEIGHT;
    let remesh_change: f64 = reports.iter().filter_map(|r| r.remesh).map(|r| r.measure_after - r.measure_before).sum();
    let q_min = reports.iter().filter_map(|r| r.remesh).map(|r| r.min_quality).fold(f64::INFINITY, f64::min);
    eprintln!(
        "column: {remeshes} remeshes, accumulated remesh area change {:.3e} (relative), min quality {q_min:.3}, \
         nodes {} -> {}",
        remesh_change / a0,
        reference.model.mesh.n_nodes(),
        sim.model.mesh.n_nodes()
    );
    assert!(remesh_change.abs() < 1e-10 * a0, "area changed by {remesh_change:e} m² over the remeshes");

    // Closed form, interior nodes (at least 2h from the top and the bed, where the lumped
    // gravity and the pressure stabilisation of the linear elements make O(h) boundary-layer
    // errors). Bound: 2ε ρ0 g H (ε ≈ 8e-4, the factor J and the finite-strain terms) plus
    // 1 % of ρ0 g H for the discretisation. The consistent stabilisation of the total pressure
    // law (fem/mixed_up.rs) does not see a linear pressure, so nothing is added for it: measured
    // 7.4 Pa; the plain Dohrmann–Bochev term measured 118 Pa here, [`projection_error`].
    let weight = RHO * G_ACC * COLUMN_HEIGHT;
    let constrained = BULK + 4.0 * SHEAR / 3.0;
    let bound = 2.0 * weight / constrained * weight + 0.01 * weight;
    let mut worst = 0.0f64;
    for (node, x0) in sim.initial_positions.iter().enumerate() {
        if x0.y < 2.0 * SPACING || x0.y > COLUMN_HEIGHT - 2.0 * SPACING {
            continue;
        }
        let exact = -BULK / constrained * RHO * G_ACC * (COLUMN_HEIGHT - x0.y);
        worst = worst.max((sim.pressure[node] - exact).abs());
    }
    eprintln!("column: largest interior |p - p_exact| = {worst:.3e} Pa (bound {bound:.3e} Pa)");
    assert!(worst < bound, "pressure off the hydrostatic closed form by {worst} Pa");

    // Particle by particle (matched by initial position, since remeshing renumbers the nodes):
    // `offset` compares with the run without remeshing, `drift` with the remeshed run stopped
    // after its first remesh.
    let mut offset = (0.0f64, 0.0f64);
    let mut drift = (0.0f64, 0.0f64);
    for (node, x0) in sim.initial_positions.iter().enumerate() {
        let (r, distance) = nearest(&reference.initial_positions, x0);
        assert!(distance < 1e-12, "node {node} at {x0:?} is no particle of the reference run");
        let (f, distance) = nearest(&first.initial_positions, x0);
        assert!(distance < 1e-12, "node {node} at {x0:?} is no particle of the two-step run");
        offset.0 = offset.0.max((sim.displacement[node] - reference.displacement[r]).norm());
        offset.1 = offset.1.max((sim.pressure[node] - reference.pressure[r]).abs());
        drift.0 = drift.0.max((sim.displacement[node] - first.displacement[f]).norm());
        drift.1 = drift.1.max((sim.pressure[node] - first.pressure[f]).abs());
    }
    let u_scale = reference.displacement.iter().map(|u| u.norm()).fold(0.0, f64::max);
    eprintln!(
        "column: vs no remeshing |Δu| {:.3e} m (max |u| {u_scale:.3e} m), |Δp| {:.3e} Pa; drift from step 10 \
         to the 30th |Δu| {:.3e} m, |Δp| {:.3e} Pa",
        offset.0, offset.1, drift.0, drift.1
    );
    // The first remesh replaces the alternating diagonals of the structured mesh by the
    // Delaunay choice and carries the states by nearest neighbour: a change of the
    // discretisation, of the size of its error: 1 % of the scales plus the error of the
    // reference itself, whose incremental law keeps the Dohrmann–Bochev offset of its first
    // step, [`projection_error`] (measured 5.3e-6 m, 3 % of |u|, and 120 Pa).
    let jitter_u = RHO * G_ACC * SPACING * SPACING / SHEAR;
    assert!(
        offset.0 < 1e-2 * u_scale + jitter_u,
        "displacement differs from the run without remeshing by {} m",
        offset.0
    );
    assert!(
        offset.1 < 1e-2 * weight + projection_error(),
        "pressure differs from the run without remeshing by {} Pa",
        offset.1
    );
    assert_rest_jitter_bounded(drift);
}

/// The consistency error of the plain Dohrmann–Bochev stabilisation (the polynomial pressure
/// projection) for a hydrostatic pressure, Pa: it gives a node the volume offset `S(p)_a/G`; for
/// a linear `p` it is `∇p·Σ_c (x_a − x_c) V_c/(12 G)` over the node's cells, which cancels on
/// symmetric interior patches and leaves `O(ρ0 g h)` of pressure on Delaunay patches and at
/// boundaries. Measured (largest interior error of the remeshed elastic column before the total
/// law's stabilisation was made consistent): 118 Pa at `h = 0.02` (0.29 `ρ0 g h`) and 64 Pa at
/// `h = 0.01` (0.31 `ρ0 g h`): first order, as argued. Bound `0.5 ρ0 g h`. The Lagrangian
/// reference run still carries it (its incremental law is exact while moduli age).
fn projection_error() -> f64 {
    0.5 * RHO * G_ACC * SPACING
}

/// At rest a remeshed column stays still: each remesh re-triangulates near-cocircular particles
/// (the structured grid's squares) and flips diagonals, but the consistent stabilisation of a
/// linear pressure is zero on any triangulation, so what is left is the nearest-neighbour
/// transfer of the states and the lag of the projected gradient (measured from step 10 to 30:
/// |Δu| 7.7e-8 m and |Δp| 1.5 Pa elastic, 2.8e-7 m and 6.5 Pa viscoplastic). With the plain
/// Dohrmann–Bochev term every flipped diagonal changed the offset `S(p)/G` of its nodes and the
/// particles jittered by 4.4e-5 m and 200 Pa. Bounds: 5 % of that jitter's scales, the pressure
/// change across a cell `ρ0 g h` (406 Pa) and the displacement its offset gives a cell,
/// `ρ0 g h² / G` (8.1e-5 m): 20 Pa and 4.1e-6 m.
fn assert_rest_jitter_bounded((du, dp): (f64, f64)) {
    let cell_pressure = RHO * G_ACC * SPACING;
    assert!(du < 0.05 * cell_pressure * SPACING / SHEAR, "displacement drifted by {du} m over the remeshes");
    assert!(dp < 0.05 * cell_pressure, "pressure drifted by {dp} Pa over the remeshes");
}

const BLOCK_SIZE: f64 = 0.2;
/// Yield stress: the bed shear stress of the block, ~ ρ0 g H/2 ≈ 2 kPa, is far above it.
const BLOCK_TAU0: f64 = 50.0;
/// Viscosity: velocities ~ ρ0 g H²/η ≈ 0.4 m/s, so a step moves the particles by ~ 0.1 h.
const BLOCK_ETA: f64 = 200.0;
const BLOCK_DT: f64 = 0.005;
const BLOCK_STEPS: usize = 40;

/// The block run, remeshed or not; returns the simulation, the number of remeshes, the summed
/// remesh area changes and the smallest quality after a remesh. With remeshing, every report is
/// checked against an independent copy of the remesher, called on the same mesh before each
/// remeshing step (the remesh is deterministic, so its mesh is the one the engine continued with).
fn block(remesh: bool) -> (Simulation, usize, f64, f64) {
    let n = (BLOCK_SIZE / SPACING).round() as usize;
    let mesh = rectangle_mesh([0.0, 0.0], [BLOCK_SIZE, BLOCK_SIZE], [n, n]);
    let mut model = Model::new(mesh, bingham(BLOCK_TAU0, BLOCK_ETA));
    model.gravity = Some(Vector3::new(0.0, -G_ACC, 0.0));
    fix(&mut model, "bottom", 0);
    fix(&mut model, "bottom", 1);
    let mut sim = simulation(model, remesh);
    let mut shadow = remesher();
    let a0 = area(&sim.model.mesh);
    let (mut remeshes, mut remesh_change, mut q_min) = (0, 0.0, f64::INFINITY);
    for step in 0..BLOCK_STEPS {
        let before = sim.model.mesh.clone();
        let report = sim.advance(BLOCK_DT).unwrap_or_else(|e| panic!("step {step}: {e}"));
        let Some(r) = report.remesh else { continue };
        let remeshed = shadow.remesh(&before).expect("the shadow remesh succeeds");
        remeshes += 1;
        remesh_change += r.measure_after - r.measure_before;
        q_min = q_min.min(r.min_quality);
        // The report states the areas and quality of the meshes (summation order only: 1e-12).
        assert!((r.measure_before - area(&before)).abs() < 1e-12 * a0, "step {step}: measure_before");
        assert!((r.measure_after - area(&remeshed.mesh)).abs() < 1e-12 * a0, "step {step}: measure_after");
        assert!((r.min_quality - min_quality(&remeshed.mesh)).abs() < 1e-12, "step {step}: min_quality");
        assert_eq!(remeshed.mesh.cells, sim.model.mesh.cells, "step {step}: the engine's mesh is the remesh");
    }
    (sim, remeshes, remesh_change, q_min)
}

/// The range of the cell Jacobians `J_n` and the stress-free area `Σ_c A_c / J_c` (the mass over
/// `ρ0`), with one stress point per cell (the default `gradient = "cell"`).
fn reference_volume(sim: &Simulation) -> (f64, f64, f64) {
    let mesh = &sim.model.mesh;
    assert_eq!(sim.jacobian.len(), mesh.n_cells(), "one stress point per cell");
    let j_min = sim.jacobian.iter().copied().fold(f64::INFINITY, f64::min);
    let j_max = sim.jacobian.iter().copied().fold(0.0, f64::max);
    let v0 = (0..mesh.n_cells()).map(|c| mesh.cell_measure(c, &mesh.nodes) / sim.jacobian[c]).sum();
    (j_min, j_max, v0)
}

#[test]
fn slumping_bingham_block_keeps_its_area_through_remeshing() {
    let a0 = BLOCK_SIZE * BLOCK_SIZE;
    let (sim, remeshes, remesh_change, q_min) = block(true);
    let (plain, _, _, _) = block(false);
    for (name, run) in [("remeshed", &sim), ("plain", &plain)] {
        let (j_min, j_max, v0) = reference_volume(run);
        eprintln!(
            "block, {name}: cell J in [{j_min:.3}, {j_max:.3}], stress-free area Σ A_c/J_c changed by {:.3e} (relative)",
            (v0 - a0) / a0
        );
    }
    let height = sim.model.mesh.nodes.iter().map(|x| x.y).fold(f64::NEG_INFINITY, f64::max);
    let change = (area(&sim.model.mesh) - a0) / a0;
    let plain_change = (area(&plain.model.mesh) - a0) / a0;
    eprintln!(
        "block: {BLOCK_STEPS} steps, {remeshes} remeshes, area change {change:.3e} (relative; by the remeshes \
         {:.3e}; without remeshing {plain_change:.3e}), min quality after a remesh {q_min:.3}, height {BLOCK_SIZE} \
         -> {height:.4} m, nodes {} -> {}",
        remesh_change / a0,
        plain.model.mesh.n_nodes(),
        sim.model.mesh.n_nodes()
    );
    assert_eq!(remeshes, BLOCK_STEPS - 1, "`every = 1` is due at every step after the first");
    assert!(height < 0.9 * BLOCK_SIZE, "the block slumps by more than 10 %: height {height} m");
    // The remeshes keep the boundary: round-off only.
    assert!(remesh_change.abs() < 1e-10 * a0, "the remeshes changed the area by {remesh_change:e} m²");
    // Mass: the steps conserve the stress-free area `Σ A_c/J_c` (the mass over `ρ0`) exactly
    // (engine/volume.rs); the remeshes change it by the projection error of `J`, which is
    // reported (`remeshing_mass`) and never rescaled away. Unreported change: round-off of 40
    // steps of sums over 200 cells (1e-12). Reported: measured -2.4e-5 (with the per-cell
    // `J = J det f`, the same projection lost 7.3e-3, as the cell J had spread by ±25 %); the
    // bound 1e-4 flags a fourfold growth.
    let (j_min, j_max, v0) = reference_volume(&sim);
    let remeshed_mass = sim.measure_balance.remeshing_mass;
    let unexplained = (v0 - a0 - remeshed_mass) / a0;
    assert!(unexplained.abs() < 1e-12, "stress-free area changed by {unexplained:e} relative, unreported");
    assert!(remeshed_mass.abs() < 1e-4 * a0, "the remeshes changed the stress-free area by {remeshed_mass:e} m²");
    // The volume state: the elastic volumetric strain is at most ρ0 g H / K = 4e-4. The
    // stabilised linear elements constrain the volume change only through its nodal means, so
    // the cell-wise `det f` has modes no pressure sees; without remeshing (a Lagrangian mesh,
    // where J stays the cell's det F) they accumulate to cell J in [0.77, 1.29] (measured: the
    // test requires a spread above 0.1, so it sees whether the contrast is real). With the
    // remesher the volume state is the nodal density of engine/volume.rs: cell J in
    // [0.993, 1.011] (measured; [0.992, 1.013] before the stabilisation was made consistent):
    // the elastic strain plus the stabilisation's volume offset of the total pressure law
    // (fem/mixed_up.rs), of the pressure's departure from linear across a cell over `G`, at most
    // `ρ0 g h / G = 4.1e-3`. The bound `|ln J| < 5 ρ0 g h / G` (2e-2) leaves 1.8 times the
    // measured spread; the incremental law's accumulated offsets measured [0.997, 1.005] here
    // but 1.85e-2 in the flow of pfem_flows.rs.
    let (plain_min, plain_max, _) = reference_volume(&plain);
    assert!(plain_max - plain_min > 0.1, "the Lagrangian block's cell J spread by only {}", plain_max - plain_min);
    let offset = 5.0 * RHO * G_ACC * SPACING / SHEAR;
    assert!(j_min.ln() > -offset && j_max.ln() < offset, "cell J of the PFEM block in [{j_min}, {j_max}]");
    // The area: without remeshing it changes by 1.1e-3 (measured), with remeshing by 8.6e-5
    // (measured; 3.7e-3 with the per-cell J). The bounds 2e-3 and 3e-4 flag a doubling of the
    // plain error and a threefold growth of the remeshed one.
    assert!(plain_change.abs() < 2e-3, "area changed by {plain_change:e} relative without remeshing");
    assert!(change.abs() < 3e-4, "area changed by {change:e} relative with remeshing");
    // Quality floor 0.3 (measured 0.53 after 40 steps of shear): the remesher must keep the cells
    // well shaped while the block spreads.
    assert!(q_min > 0.3, "mesh quality after a remesh fell to {q_min}");
}

/// Yield stress of the viscoplastic column: far below the elastic deviatoric stress of the
/// column (`q ≈ 160 Pa` at the bed), so every point flows in the first step and the deviatoric
/// stress relaxes to the yield surface, `q = √3 τ0`.
const FLUID_TAU0: f64 = 10.0;
const FLUID_STEPS: usize = 30;

/// The column of a Bingham fluid (`τ0 = 10 Pa`, `η = 10 Pa s`) at rest between roller walls.
/// Once the overstress has relaxed (time constant `η/G = 1e-4 s`, a thousandth of a step), the
/// deviator is at most `q = √3 τ0`, so in uniaxial strain `|σ_m - σ_yy| ≤ (2/3) q` and the pressure
/// is hydrostatic: `p = J σ_m = -ρ0 g (H - Y)` up to `(2/3)√3 τ0 = 11.5 Pa`, the factor `J`
/// (`ε ρ0 g H`, `ε ≤ ρ0 g H / K = 8e-4`) and the discretisation (1 % of `ρ0 g H`, as for the
/// elastic column; measured 24 Pa in all). Remeshing at every step must
/// not make it drift: from step 10 on the state is at rest up to the jitter of the elastic
/// column.
#[test]
fn viscoplastic_column_is_hydrostatic_and_does_not_drift() {
    let (sim, reports) = column_of(FLUID_TAU0, true, FLUID_STEPS);
    let (early, _) = column_of(FLUID_TAU0, true, 10);
    assert_eq!(reports.iter().filter(|r| r.remesh.is_some()).count(), FLUID_STEPS - 1);
    let weight = RHO * G_ACC * COLUMN_HEIGHT;
    let bound = 2.0 / 3.0 * 3f64.sqrt() * FLUID_TAU0 + weight * weight / BULK + 0.01 * weight;
    let mut worst = 0.0f64;
    for (node, x0) in sim.initial_positions.iter().enumerate() {
        // Interior nodes, as for the elastic column (O(h) boundary layers at the top and bed).
        if x0.y < 2.0 * SPACING || x0.y > COLUMN_HEIGHT - 2.0 * SPACING {
            continue;
        }
        worst = worst.max((sim.pressure[node] + RHO * G_ACC * (COLUMN_HEIGHT - x0.y)).abs());
    }
    let (mut du, mut dp) = (0.0f64, 0.0f64);
    for (node, x0) in sim.initial_positions.iter().enumerate() {
        let (e, distance) = nearest(&early.initial_positions, x0);
        assert!(distance < 1e-12, "node {node} at {x0:?} is no particle of the 10-step run");
        du = du.max((sim.displacement[node] - early.displacement[e]).norm());
        dp = dp.max((sim.pressure[node] - early.pressure[e]).abs());
    }
    let u_scale = sim.displacement.iter().map(|u| u.norm()).fold(0.0, f64::max);
    let iterations: Vec<usize> = reports.iter().map(|r| r.newton_iterations()).collect();
    eprintln!(
        "viscoplastic column: largest interior |p + ρ0 g (H - Y)| = {worst:.3e} Pa (bound {bound:.3e} Pa); drift \
         from step 10 to {FLUID_STEPS}: |Δu| {du:.3e} m (max |u| {u_scale:.3e} m), |Δp| {dp:.3e} Pa; Newton \
         iterations {iterations:?}"
    );
    assert!(worst < bound, "pressure off the hydrostatic closed form by {worst} Pa");
    assert_rest_jitter_bounded((du, dp));
}

/// The elastic volume ratio of a fresh-concrete state, `J_e = √det b_e` (`b_e` from the output
/// fields, row-major first).
fn elastic_volume_ratios(sim: &Simulation) -> Vec<f64> {
    state_values(sim).iter().map(|out| nalgebra::Matrix3::from_row_slice(&out[..9]).determinant().sqrt()).collect()
}

/// The material state learns the projected volume ratio: for the non-aging, isochorically flowing
/// law `J_e = J` at every point (both start at 1 and are multiplied by `det f` at every step), and
/// a remesh that projects `J` must rescale `b_e` so that this still holds (nearest-neighbour
/// `b_e` with a projected `J` would break it by the projection's change of `J`, up to 1e-4 here).
/// Tolerance 1e-12: round-off of `det` and of the rescaling.
#[test]
fn remeshed_states_keep_their_elastic_volume_equal_to_j() {
    for (tau0, steps) in [(COLUMN_TAU0, 3), (FLUID_TAU0, 3)] {
        let (sim, _) = column_of(tau0, true, steps);
        let j_e = elastic_volume_ratios(&sim);
        let (mut worst, mut spread) = (0.0f64, 0.0f64);
        for (k, (&j, &je)) in sim.jacobian.iter().zip(&j_e).enumerate() {
            worst = worst.max((je / j - 1.0).abs());
            spread = spread.max((j - sim.jacobian[0]).abs());
            assert!(j.is_finite() && j > 0.0, "point {k}: J = {j}");
        }
        eprintln!("τ0 = {tau0}: max |J_e/J - 1| = {worst:.3e} after {steps} steps (J spread {spread:.3e})");
        assert!(spread > 1e-6, "the test needs a non-uniform J (spread {spread})");
        assert!(worst < 1e-12, "J_e differs from the projected J by {worst} (relative)");
    }
}

/// A uniform state is kept bit for bit by a remesh that changes the cells: `J` (set uniform by
/// hand, 0.97) and the material states (fresh, uniform: `b_e = I`). The first, unloaded step keeps `f = I`
/// exactly; the second step remeshes the structured mesh (its alternating diagonals are flipped to
/// the Delaunay choice).
#[test]
fn a_uniform_state_is_kept_exactly_by_a_remesh() {
    let mesh = rectangle_mesh([0.0, 0.0], [0.1, 0.1], [5, 5]);
    let mut model = Model::new(mesh, bingham(COLUMN_TAU0, COLUMN_ETA));
    fix(&mut model, "bottom", 0);
    fix(&mut model, "bottom", 1);
    let mut sim = simulation(model, true);
    let j0 = 0.97;
    sim.jacobian.iter_mut().for_each(|j| *j = j0);
    let state_before = state_values(&sim);
    let cells_before = sim.model.mesh.cells.clone();
    sim.advance(0.1).expect("unloaded step");
    let report = sim.advance(0.1).expect("unloaded step with a remesh");
    assert!(report.remesh.is_some(), "the second step remeshes");
    assert_ne!(sim.model.mesh.cells, cells_before, "the remesh changes the cells");
    assert!(sim.jacobian.iter().all(|j| j.to_bits() == j0.to_bits()), "J not kept exactly: {:?}", sim.jacobian);
    // The states age with the steps (age, modulus factor), so compare them with each other, and
    // `b_e` with the initial one.
    let after = state_values(&sim);
    let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
    assert!(after.iter().all(|s| same(s, &after[0])), "the states are no longer uniform");
    assert!(same(&after[0][..9], &state_before[0][..9]), "b_e changed: {:?}", &after[0][..9]);
}

/// The output values of the committed state of every stress point.
fn state_values(sim: &Simulation) -> Vec<Vec<f64>> {
    let points = sim.stress_points();
    (0..points.len())
        .map(|k| {
            let block = &sim.material_blocks()[points.block[k]];
            let mut out = vec![0.0; block.state_fields().iter().map(|f| f.components).sum()];
            block.write_state(sim.point_slot(k), &mut out);
            out
        })
        .collect()
}

/// A linear `ln J` (set by hand over the cell centroids, `ln J = 0.05 (x + 2y)/L`) is carried by
/// the projection exactly (the recovery reproduces a linear field: 1e-12, round-off of its
/// least-squares fits), where the nearest value is off by the field's change over the distance
/// between the new and the old point, up to 0.05·h/L ≈ 1e-2. Nothing rescales it: the
/// stress-free area `Σ A/J` changes by the centroid rule's error on the new cells (of order
/// `(h |∇ln J|)²/24 = 2e-5`; measured 4.9e-7), exactly what the engine reports as
/// `remeshing_mass` (1e-12 relative: round-off of 50 summed cells).
#[test]
fn a_linear_log_volume_ratio_is_projected_exactly_and_its_mass_change_reported() {
    let size = 0.1;
    let mesh = rectangle_mesh([0.0, 0.0], [size, size], [5, 5]);
    // Every particle is held: the hand-set `J` is an inelastic volume (the law's `J_e` is 1),
    // which the projection's increments would turn into an elastic one that the total pressure
    // law then relaxes by a deformation; held particles keep `det f = 1`, so that the `J` after
    // the step is the projected one.
    let mut mesh = mesh;
    mesh.node_sets.insert("all".into(), (0..mesh.n_nodes()).collect());
    let mut model = Model::new(mesh, bingham(COLUMN_TAU0, COLUMN_ETA));
    fix(&mut model, "all", 0);
    fix(&mut model, "all", 1);
    let mut sim = simulation(model, true);
    let field = |x: &Vector3<f64>| (0.05 * (x.x + 2.0 * x.y) / size).exp();
    let centroid = |mesh: &Mesh, c: usize| mesh.cell(c).iter().map(|&n| mesh.nodes[n]).sum::<Vector3<f64>>() / 3.0;
    let n = sim.model.mesh.n_cells();
    sim.jacobian = (0..n).map(|c| field(&centroid(&sim.model.mesh, c))).collect();
    let stress_free = |sim: &Simulation| -> f64 {
        let mesh = &sim.model.mesh;
        (0..mesh.n_cells()).map(|c| mesh.cell_measure(c, &mesh.nodes) / sim.jacobian[c]).sum()
    };
    sim.advance(0.1).expect("unloaded step");
    let before = stress_free(&sim);
    let reported_before = sim.measure_balance.remeshing_mass;
    sim.advance(0.1).expect("unloaded step with a remesh");
    let after = stress_free(&sim);
    let reported = sim.measure_balance.remeshing_mass - reported_before;
    let mesh = &sim.model.mesh;
    let worst =
        (0..mesh.n_cells()).map(|c| (sim.jacobian[c] / field(&centroid(mesh, c)) - 1.0).abs()).fold(0.0, f64::max);
    eprintln!(
        "linear ln J: largest |J/J_exact - 1| {worst:.1e}; stress-free area {before:.6e} -> {after:.6e}, reported          change {reported:.3e}"
    );
    assert!(worst < 1e-12, "the projected J is not the linear field (relative error {worst})");
    assert!(
        (after - before - reported).abs() < 1e-12 * before,
        "stress-free area {before} -> {after}, reported {reported}"
    );
    assert!((after - before).abs() < 2e-5 * before, "the remesh changed the stress-free area by {}", after - before);
}

/// Nodes the remesher inserts on a fixed boundary edge join its Dirichlet conditions: a 5×5 mesh
/// of spacing 0.04 remeshed with the target spacing 0.02 splits every bottom edge (longer than
/// 1.5 h); the inserted nodes belong to the set `bottom` (both edge ends do), and every node on
/// the bed must be fixed in both directions.
#[test]
fn inserted_boundary_nodes_take_the_dirichlet_conditions_of_their_set() {
    let mesh = rectangle_mesh([0.0, 0.0], [0.2, 0.2], [5, 5]);
    let mut model = Model::new(mesh, bingham(COLUMN_TAU0, COLUMN_ETA));
    model.gravity = Some(Vector3::new(0.0, -G_ACC, 0.0));
    fix(&mut model, "bottom", 0);
    fix(&mut model, "bottom", 1);
    let old_bed = model.dirichlet[0].nodes.len();
    let mut sim = splitting_simulation(model);
    sim.advance(0.01).expect("first step");
    let report = sim.advance(0.01).expect("step with a remesh");
    assert!(report.remesh.is_some());
    let bed: Vec<usize> = (0..sim.model.mesh.n_nodes()).filter(|&i| sim.initial_positions[i].y.abs() < 1e-12).collect();
    for d in &sim.model.dirichlet {
        for node in &bed {
            assert!(d.nodes.contains(node), "bed node {node} is free in component {}", d.component);
        }
    }
    eprintln!("bed nodes: {old_bed} -> {}", bed.len());
    assert!(bed.len() > old_bed, "the remesh inserted no bed nodes ({old_bed} -> {})", bed.len());
    // The fixed nodes stayed on the bed: no displacement there.
    for node in &bed {
        assert!(sim.displacement[*node].norm() < 1e-15, "bed node {node} moved by {:?}", sim.displacement[*node]);
    }
}

/// A dead load keeps its reference measure through remeshes: a traction on the top of the block
/// acts per unit *initial* length. The block, fixed at the bottom, is pulled up by 5 kPa
/// (`G = 1e5 Pa`: the top contracts sideways by about 1 %), then remeshed at half its spacing,
/// which splits every top edge. The facets' initial measures must still add up to the initial
/// width (1e-12: round-off of the split points' interpolated initial positions), while their
/// current lengths do not (the test requires a difference above 1e-4, so it sees whether the
/// reference measure was replaced by the current one, as before issue [pfem-trust]).
#[test]
fn a_dead_load_keeps_its_initial_measure_through_remeshes() {
    let width = 0.2;
    let mesh = rectangle_mesh([0.0, 0.0], [width, width], [5, 5]);
    let mut model = Model::new(mesh, bingham(COLUMN_TAU0, COLUMN_ETA));
    fix(&mut model, "bottom", 0);
    fix(&mut model, "bottom", 1);
    strata_tests::add_traction(&mut model, "top", Vector3::new(0.0, 5.0e3, 0.0));
    let mut sim = splitting_simulation(model);
    sim.advance(0.01).expect("loaded step");
    let report = sim.advance(0.01).expect("step with a remesh");
    assert!(report.remesh.is_some());
    let strata::model::Neumann::Traction { facets, initial_measure, .. } = &sim.model.neumann[0] else {
        panic!("the load is a traction")
    };
    let mesh = &sim.model.mesh;
    let reference: f64 = initial_measure.iter().sum();
    let current: f64 = (0..facets.len()).map(|f| strata::mesh::facet_measure(2, facets.facet(f), &mesh.nodes)).sum();
    eprintln!("top: {} facets, initial measure {reference:.15} m, current {current:.6} m", facets.len());
    assert!(facets.len() > 5, "the remesh split the top edges ({} facets)", facets.len());
    assert!((reference - width).abs() < 1e-12 * width, "initial measure {reference} m, expected {width} m");
    assert!((current - width).abs() > 1e-4 * width, "the top did not deform: {current} m");
}

/// The quasi-static simulation of a 5 × 5 mesh of spacing 0.04 with `pfem_2d` at the target
/// spacing 0.02, which splits every boundary edge at its first remesh (alpha 3: the structured
/// cells, circumradius 0.028, are kept by the first alpha shape).
fn splitting_simulation(model: Model) -> Simulation {
    let settings = Pfem2dSettings { every: 1, alpha: 3.0, ..Pfem2dSettings::new(0.02) };
    let plugins = Plugins {
        integrator: Box::new(QuasiStatic),
        linear_solver: Box::new(strata::solver::FaerLu::new()),
        bodies: vec![PfemBody::whole(Box::new(Pfem2d::new(settings).expect("valid settings")))],
        tying: Vec::new(),
    };
    Simulation::new(model, plugins, NewtonSettings::default()).expect("valid model")
}
