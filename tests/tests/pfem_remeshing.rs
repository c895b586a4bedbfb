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
//!    (A Bingham fluid with a small yield stress in the same walls did not converge in the first
//!    step: Newton stagnates at |R_u| ≈ 1–5 N, probably points switching between yield and no
//!    yield.) Remeshing at every step must not make the column drift: the end state equals the
//!    state right after the first remesh, is within the discretisation error of the run without
//!    remeshing, and the domain area is unchanged by the remeshes.
//! 2. **Slumping Bingham block**: a block with a low yield stress on a no-slip bed, free sides
//!    and top, quasi-static (Stokes-like viscoplastic flow), remeshed at every step while its
//!    height drops by more than 10 %. The remeshes themselves keep the area (round-off), the
//!    report states the areas and quality of the meshes, and the total area change stays within
//!    measured bounds (it exceeds the elastic `ρ0 g H / K`: see the comments at the assertions).

use nalgebra::Vector3;
use std::sync::Arc;
use strata::engine::{NewtonSettings, Plugins, Simulation, StepReport};
use strata::fem::simplex::quality;
use strata::mesh::{Mesh, rectangle_mesh};
use strata::model::{Amplitude, Model, Prescribed};
use strata::plugin::{NamedLaw, Remesher};
use strata_builtin::fresh_concrete::FreshConcrete;
use strata_builtin::quasi_static::QuasiStatic;
use strata_builtin::remesh::pfem_2d::Pfem2d;
use strata_builtin::remesh::settings::Pfem2dSettings;

const RHO: f64 = 2070.0;
const G_ACC: f64 = 9.81;
/// Nearly incompressible: `K/G = 100`.
const BULK: f64 = 1.0e7;
const SHEAR: f64 = 1.0e5;
/// Node spacing of the meshes and target spacing of the remesher, m.
const SPACING: f64 = 0.02;

/// The fresh-concrete law as a Bingham fluid (no aging) with yield stress `tau0` and viscosity `eta`.
fn bingham(tau0: f64, eta: f64) -> Arc<NamedLaw<FreshConcrete>> {
    let law = FreshConcrete {
        bulk_modulus: BULK,
        shear_modulus: SHEAR,
        density: RHO,
        yield_stress: tau0,
        viscosity: eta,
        ..FreshConcrete::with_default_parameters()
    };
    Arc::new(NamedLaw { name: "fresh_concrete".into(), law: Arc::new(law) })
}

/// Fixes component `c` of the nodes of set `set`.
fn fix(model: &mut Model, set: &str, c: usize) {
    model.prescribe(set, c, Prescribed::Displacement { value: 0.0, amplitude: Amplitude::constant() }).unwrap();
}

/// A quasi-static simulation, with the `pfem_2d` remesher (every step, default factors) if asked.
fn simulation(model: Model, remesh: bool) -> Simulation {
    let remesher: Option<Box<dyn Remesher>> = remesh.then(|| Box::new(remesher()) as Box<dyn Remesher>);
    let plugins = Plugins {
        integrator: Box::new(QuasiStatic),
        linear_solver: Box::new(strata::solver::FaerLu::new()),
        remesher,
        tying: None,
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
    let mesh = rectangle_mesh(
        [0.0, 0.0],
        [COLUMN_WIDTH, COLUMN_HEIGHT],
        [(COLUMN_WIDTH / SPACING).round() as usize, (COLUMN_HEIGHT / SPACING).round() as usize],
    );
    let mut model = Model::new(mesh, bingham(COLUMN_TAU0, COLUMN_ETA));
    model.gravity = Some(Vector3::new(0.0, -G_ACC, 0.0));
    fix(&mut model, "left", 0);
    fix(&mut model, "right", 0);
    fix(&mut model, "bottom", 0);
    fix(&mut model, "bottom", 1);
    let mut sim = simulation(model, remesh);
    let reports = (0..steps).map(|_| sim.advance(COLUMN_DT).expect("column step converges")).collect();
    (sim, reports)
}

#[test]
fn hydrostatic_column_stays_at_rest_over_many_remeshes() {
    let (reference, _) = column(false, COLUMN_STEPS);
    let (sim, reports) = column(true, COLUMN_STEPS);
    // The same run stopped after its first remesh (step 1 of 0, 1).
    let (first, _) = column(true, 2);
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
    // 1 % of ρ0 g H for the discretisation.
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
        "column: vs no remeshing |Δu| {:.3e} m (max |u| {u_scale:.3e} m), |Δp| {:.3e} Pa; drift from the first \
         remesh to the 29th |Δu| {:.3e} m, |Δp| {:.3e} Pa",
        offset.0, offset.1, drift.0, drift.1
    );
    // The first remesh replaces the alternating diagonals of the structured mesh by the
    // Delaunay choice and carries the states by nearest neighbour: a one-time change of the
    // discretisation, of the size of its error (1 % of the scales; measured 0.2 % and 0.1 %).
    assert!(offset.0 < 1e-2 * u_scale, "displacement differs from the run without remeshing by {} m", offset.0);
    assert!(offset.1 < 1e-2 * weight, "pressure differs from the run without remeshing by {} Pa", offset.1);
    // No drift: the later remeshes find the same particles at rest, rebuild the same cells and
    // carry the states exactly, so 28 more remeshes change nothing beyond the Newton tolerance
    // (rtol 1e-8 of the increments; 1e-8 of the scales leaves a margin for 28 steps).
    assert!(drift.0 < 1e-8 * u_scale, "displacement drifted by {} m over the remeshes", drift.0);
    assert!(drift.1 < 1e-8 * weight, "pressure drifted by {} Pa over the remeshes", drift.1);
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
    // The elastic volumetric strain is at most ρ0 g H / K = 4e-4. The stabilised linear elements
    // enforce the volume constraint only weakly (cell J spreads to [0.77, 1.29] in the plain
    // run), so the flowing block without remeshing changes its area by 1.1e-3 (measured); with
    // remeshing by 3.6e-3 (measured): a new cell takes `J_n` of the nearest old cell, which does
    // not conserve the stress-free area `Σ A_c/J_c` (measured -8.4e-3 over the run, exactly
    // conserved without remeshing). The bounds (2e-3 and 5e-3) flag a doubling of the plain
    // error and a 40 % growth of the remeshed one.
    assert!(plain_change.abs() < 2e-3, "area changed by {plain_change:e} relative without remeshing");
    assert!(change.abs() < 5e-3, "area changed by {change:e} relative with remeshing");
    // Quality floor 0.3 (measured 0.53 after 40 steps of shear): the remesher must keep the cells
    // well shaped while the block spreads.
    assert!(q_min > 0.3, "mesh quality after a remesh fell to {q_min}");
}
