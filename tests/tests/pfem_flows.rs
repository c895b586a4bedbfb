//! Validation of the 2D PFEM on a free-surface flow that breaks methods like ours: the collapse
//! of a Bingham block on no-slip walls (the case of issue [pfem-trust]).
//!
//! **Case.** A block `0.2 m × 0.14 m` of a Bingham material stands against a vertical wall
//! (`x ≤ 0`) on a floor (`y ≤ 0`), both rigid and sticking (no slip), and collapses under gravity:
//! `ρ = 1550 kg/m³`, `η = 1 Pa·s`, `τ0 = 100 Pa`, the fresh-concrete law without aging with
//! `K = 1e8 Pa`, `G = 1e6 Pa`; α-Bossak (`α = −0.1`), `Δt = 1 ms`, `pfem_2d` at every step with
//! its defaults at spacing `h = 0.2/24` (24 × 17 rectangle, 816 triangles) or `h = 0.2/48`.
//!
//! **What must hold, at every step** (each bound argued at its check, [`FlowRun::check`]):
//! - the volume state is physical: `|ln J − p̄/K|` of every cell within the compliance of the
//!   weak pressure law (engine/volume.rs, fem/mixed_up.rs);
//! - no spurious pressure: `|p|` within a small multiple of the hydrostatic plus dynamic
//!   estimate `ρ g H + ρ v_max² + 2τ0` in the interior, and below the hydrostatic plus
//!   water-hammer pressure `ρ c v_max` of the impacts at the walls;
//! - honest mass: the stress-free area `Σ A/J` changes only by what the remeshes report
//!   (`MeasureBalance::remeshing_mass`), to round-off, and that report is small;
//! - the remesher's quality floor after every remesh; no step cuts.
//!
//! The run to arrest on both meshes (mesh convergence of the front and comparison with the
//! arrested state) is the ignored test at the end.

use nalgebra::Vector3;
use std::sync::Arc;
use strata::engine::{NewtonSettings, PfemBody, Plugins, Simulation};
use strata::mesh::rectangle_mesh;
use strata::model::{ContactKind, Model, RigidObstacle};
use strata::plugin::NamedLaw;
use strata_builtin::alpha_bossak::AlphaBossak;
use strata_builtin::fresh_concrete::FreshConcrete;
use strata_builtin::remesh::pfem_2d::Pfem2d;
use strata_builtin::remesh::settings::Pfem2dSettings;

const WIDTH: f64 = 0.2;
const HEIGHT: f64 = 0.14;
const RHO: f64 = 1550.0;
const ETA: f64 = 1.0;
const TAU0: f64 = 100.0;
const BULK: f64 = 1.0e8;
const SHEAR: f64 = 1.0e6;
const G_ACC: f64 = 9.81;
const DT: f64 = 1.0e-3;

/// The Bingham material of the case.
fn bingham() -> Arc<NamedLaw<FreshConcrete>> {
    strata_tests::bingham_material(BULK, SHEAR, RHO, TAU0, ETA)
}

/// Worst values over a run, in the interior (every node at least two spacings from the walls)
/// or next to the walls (the rest).
#[derive(Debug, Default, Clone, Copy)]
struct Zone {
    /// Largest `|ln J|` of a cell.
    log_j: f64,
    /// Largest `|ln J − p̄/K|` of a cell (`p̄` the mean of its nodal pressures).
    law_mismatch: f64,
    /// Largest `|p|` of a node, Pa.
    pressure: f64,
}

/// What a run measured, step by step and in the worst case.
#[derive(Debug, Default)]
struct FlowRun {
    /// `(t, front x_f, height at the wall, kinetic energy)` after every step.
    history: Vec<(f64, f64, f64, f64)>,
    interior: Zone,
    walls: Zone,
    /// Largest speed, m/s.
    speed: f64,
    /// Largest `|Σ A/J − (A_0 + remeshing_mass)| / A_0`.
    unexplained_mass: f64,
    /// `remeshing_mass / A_0` at the end.
    remeshing_mass: f64,
    /// Smallest cell quality after a remesh.
    min_quality: f64,
    steps: usize,
    cuts: usize,
    spacing: f64,
    /// First time the kinetic energy fell below the arrest fraction of its peak.
    arrest: Option<f64>,
    /// Velocity `(v_x, v_y)` of the particles that start at [`KRATOS_POINTS`], at 3, 6 and 9 ms.
    early: Vec<[(f64, f64); 3]>,
}

/// Initial positions of three particles of the Kratos case (module docs of
/// [`early_velocities_agree_with_an_independent_pfem_code`]): the top corner, the middle of the
/// free face and the foot of the free face.
const KRATOS_POINTS: [[f64; 2]; 3] = [[0.2, 0.14], [0.2, 0.07], [0.2, 0.00875]];
/// Their velocities `(v_x, v_y)` in m/s at t = 3, 6 and 9 ms in the Kratos results.
const KRATOS_VELOCITIES: [[(f64, f64); 3]; 3] = [
    [(0.0010, -0.0169), (0.0041, -0.0338), (0.0083, -0.0513)],
    [(0.0118, -0.0124), (0.0263, -0.0267), (0.0406, -0.0409)],
    [(0.0392, 0.0015), (0.0769, -0.0022), (0.1158, -0.0045)],
];

/// The block of `divisions` cells, walls of `contact`, run until `t_end`, noting when the kinetic
/// energy first fell below `arrest` times its peak (after t = 0.1 s).
fn bingham_block(divisions: [usize; 2], contact: ContactKind, t_end: f64, arrest: f64) -> FlowRun {
    let mesh = rectangle_mesh([0.0, 0.0], [WIDTH, HEIGHT], divisions);
    let mut model = Model::new(mesh, bingham());
    model.gravity = Some(Vector3::new(0.0, -G_ACC, 0.0));
    let floor = RigidObstacle::fixed("floor", Vector3::new(-1.0, -1.0, 0.0), Vector3::new(5.0, 0.0, 0.0), contact);
    let wall = RigidObstacle::fixed("wall", Vector3::new(-1.0, -1.0, 0.0), Vector3::new(0.0, 5.0, 0.0), contact);
    model.process.obstacles.extend([floor, wall]);
    let h = WIDTH / divisions[0] as f64;
    let plugins = Plugins {
        integrator: Box::new(AlphaBossak::new(-0.1)),
        linear_solver: Box::new(strata::solver::FaerLu::new()),
        bodies: vec![PfemBody::whole(Box::new(
            Pfem2d::new(Pfem2dSettings {
                alpha_shape: strata_builtin::remesh::settings::AlphaShapeUse::Every,
                ..Pfem2dSettings::new(h)
            })
            .expect("valid remesher settings"),
        ))],
        tying: Vec::new(),
    };
    let mut sim = Simulation::new(model, plugins, NewtonSettings::default()).expect("valid model");
    let area0 = sim.stress_free_measure();
    let mut run = FlowRun { min_quality: f64::INFINITY, spacing: h, ..Default::default() };
    let mut peak = 0.0f64;
    while sim.time < t_end * (1.0 - 1e-12) {
        let report = sim.advance(DT).unwrap_or_else(|e| panic!("step from t = {} s: {e}", sim.time));
        run.steps += 1;
        run.cuts += report.cuts;
        if let Some(r) = report.remesh {
            run.min_quality = run.min_quality.min(r.min_quality);
        }
        run.measure(&sim, area0);
        if [3, 6, 9].contains(&run.steps) {
            let velocity = |p: &[f64; 2]| {
                let x0 = Vector3::new(p[0], p[1], 0.0);
                let node = (0..sim.model.mesh.n_nodes())
                    .min_by(|&a, &b| {
                        (sim.initial_positions[a] - x0).norm().total_cmp(&(sim.initial_positions[b] - x0).norm())
                    })
                    .expect("nodes");
                (sim.velocity[2 * node], sim.velocity[2 * node + 1])
            };
            run.early.push(KRATOS_POINTS.map(|p| velocity(&p)));
        }
        let kinetic = run.history.last().expect("measured").3;
        peak = peak.max(kinetic);
        if run.arrest.is_none() && sim.time > 0.1 && kinetic < arrest * peak {
            run.arrest = Some(sim.time);
        }
    }
    run.remeshing_mass = sim.measure_balance.remeshing_mass / area0;
    run
}

impl FlowRun {
    /// The front at time `t`, linear between the steps (cut steps make the step times of two
    /// runs differ).
    fn front_at(&self, t: f64) -> f64 {
        let k = self.history.partition_point(|h| h.0 < t).clamp(1, self.history.len() - 1);
        let ((t0, x0, _, _), (t1, x1, _, _)) = (self.history[k - 1], self.history[k]);
        x0 + (x1 - x0) * ((t - t0) / (t1 - t0)).clamp(0.0, 1.0)
    }

    fn measure(&mut self, sim: &Simulation, area0: f64) {
        let mesh = &sim.model.mesh;
        let dim = 2;
        let front = mesh.nodes.iter().map(|x| x.x).fold(f64::NEG_INFINITY, f64::max);
        // The heap's height one spacing from the wall (a film may hang on the no-slip wall).
        let near_wall = |x: f64| (x - self.spacing).abs() < 0.5 * self.spacing;
        let h_wall = mesh.nodes.iter().filter(|x| near_wall(x.x)).map(|x| x.y).fold(0.0, f64::max);
        let mass = sim.lumped_mass();
        let speed2: Vec<f64> =
            (0..mesh.n_nodes()).map(|a| (0..dim).map(|i| sim.velocity[a * dim + i].powi(2)).sum()).collect();
        let kinetic: f64 = mass.iter().zip(&speed2).map(|(m, v2)| 0.5 * m * v2).sum();
        self.history.push((sim.time, front, h_wall, kinetic));
        self.speed = speed2.iter().fold(self.speed, |m, &v| m.max(v.sqrt()));
        let interior = |n: usize| mesh.nodes[n].x > 2.0 * self.spacing && mesh.nodes[n].y > 2.0 * self.spacing;
        for (n, p) in sim.pressure.iter().enumerate() {
            let zone = if interior(n) { &mut self.interior } else { &mut self.walls };
            zone.pressure = zone.pressure.max(p.abs());
        }
        for c in 0..mesh.n_cells() {
            let log_j = sim.jacobian[c].ln();
            let p_mean = mesh.cell(c).iter().map(|&n| sim.pressure[n]).sum::<f64>() / 3.0;
            let zone = if mesh.cell(c).iter().all(|&n| interior(n)) { &mut self.interior } else { &mut self.walls };
            zone.log_j = zone.log_j.max(log_j.abs());
            zone.law_mismatch = zone.law_mismatch.max((log_j - p_mean / BULK).abs());
        }
        let explained = area0 + sim.measure_balance.remeshing_mass;
        self.unexplained_mass = self.unexplained_mass.max(((sim.stress_free_measure() - explained) / area0).abs());
    }

    fn print(&self, label: &str) {
        let last = self.history.last().copied().unwrap_or_default();
        eprintln!(
            "{label}: {} steps ({} cuts) to t = {:.3} s: front {:.4} m, height at the wall {:.4} m, max speed {:.3} \
             m/s; interior {:?}; at the walls {:?}; mass: remeshing {:.2e}, unexplained {:.1e}; min quality after a \
             remesh {:.3}",
            self.steps,
            self.cuts,
            last.0,
            last.1,
            last.2,
            self.speed,
            self.interior,
            self.walls,
            self.remeshing_mass,
            self.unexplained_mass,
            self.min_quality
        );
    }

    /// The checks that hold at every step of any run of the case (module docs). The numbers
    /// quoted were measured on the 24 × 17 mesh to t = 0.25 s; before this changes the
    /// same run had cell J in [0.48, 3.99] and |p| up to 1.3e5 Pa, and stopped at 0.37 s.
    /// `remeshing_mass` bounds the mass the remeshes report as changed (relative), `cuts` the
    /// step cuts.
    fn check(&self, remeshing_mass: f64, cuts: usize) {
        let hydrostatic = RHO * G_ACC * HEIGHT;
        let estimate = hydrostatic + RHO * self.speed.powi(2) + 2.0 * TAU0;
        // Interior (two spacings from the walls): measured 1.50e4 Pa (24 × 17) and 1.46e4 Pa
        // (48 × 34), 2.0 and 2.1 times the hydrostatic plus dynamic estimate (7.5e3 and 6.3e3
        // Pa): the impact pulses below reach into the block. (1.03e4 Pa on the coarse mesh
        // before the stabilisation was made consistent; 1.7e4 Pa, 2.5 times, with the
        // incremental pressure law, whose volume state drifted from the pressure.) Bound 2.5x.
        assert!(
            self.interior.pressure < 2.5 * estimate,
            "interior pressure {} Pa, estimate {estimate} Pa",
            self.interior.pressure
        );
        // At the walls the front folds onto the floor and particles land on it: an impact on a
        // rigid wall gives the compressible model's water-hammer pressure `ρ c v` (`c` the
        // longitudinal wave speed, `v` the normal impact velocity), which bounds the wall
        // pressure with the largest speed (6.7e5 Pa here). Measured 5.6e4 Pa on the 24 × 17 mesh
        // and 6.5e4 Pa on the 48 × 34 mesh (7.3e4 and 8.4e4 before the stabilisation was made
        // consistent, 7.1e4 and 7.2e4 with the incremental pressure law):
        // nearly independent of the mesh, as an acoustic pressure is and a discretisation
        // artefact would not be. Checked: the physical bound, and 1e5 Pa as a regression bound
        // (the code before issue [pfem-trust] reached 1.3e5 Pa).
        let wave_speed = ((BULK + 4.0 * SHEAR / 3.0) / RHO).sqrt();
        let water_hammer = RHO * wave_speed * self.speed;
        assert!(
            self.walls.pressure < hydrostatic + water_hammer && self.walls.pressure < 1e5,
            "pressure at the walls {} Pa, hydrostatic + water hammer {} Pa",
            self.walls.pressure,
            hydrostatic + water_hammer
        );
        // The volume state: the total pressure law `ln J_e = p/K` (fem/mixed_up.rs) is imposed
        // weakly, with the consistent stabilisation's compliance, so a cell's `ln J` may leave
        // `p̄/K` by up to the pressure's departure from linear across a cell over G, bounded by
        // the largest pressure over G (interior 1.5e-2, walls 5.6e-2); measured to 0.25 s 1.2e-3
        // and 3.0e-3, to 1 s 1.4e-3 and 3.0e-3 (24 × 17), 1.6e-3 and 5.1e-3 (48 × 34); with the
        // plain Dohrmann–Bochev term 1.8e-3 and 4.0e-3, 2.2e-3 and 7.7e-3. With the incremental
        // law, whose compliance accumulated over the steps, it was 5.9e-3 and 1.8e-2 to 0.25 s.
        // The cells' own det f (the per-cell J of a Lagrangian mesh) spread to ±25 % in such a
        // flow.
        for (zone, name) in [(&self.interior, "interior"), (&self.walls, "walls")] {
            assert!(
                zone.law_mismatch < zone.pressure / SHEAR,
                "{name}: |ln J - p/K| up to {:e}, compliance bound {:e}",
                zone.law_mismatch,
                zone.pressure / SHEAR
            );
            assert!(zone.log_j < zone.pressure / SHEAR + zone.pressure / BULK, "{name}: |ln J| up to {:e}", zone.log_j);
        }
        // Mass: the steps conserve Σ A/J exactly (engine/volume.rs), so what the remeshes do not
        // report is round-off: 1e-10 for ~1e3 steps of sums over ~1e3 cells (measured 1.8e-14).
        assert!(self.unexplained_mass < 1e-10, "unreported mass change {:e}", self.unexplained_mass);
        // What the remeshes change (material the alpha shape leaves out or takes in, slivers,
        // the projection of J) is reported, within the caller's bound.
        assert!(
            self.remeshing_mass.abs() < remeshing_mass,
            "the remeshes changed the mass by {:e}",
            self.remeshing_mass
        );
        // The remesher's quality floor (pfem_2d `quality_floor`, default 0.15); measured 0.34 to
        // 0.37.
        assert!(self.min_quality >= 0.15, "a remesh left a cell of quality {}", self.min_quality);
        assert!(self.cuts <= cuts, "{} step cuts (at most {cuts})", self.cuts);
    }
}

/// The coarse block on no-slip walls through its fast phase (0.25 s: the front has run out by
/// more than the block's width and folded over the stuck bottom row), in the default tier.
#[test]
fn bingham_block_on_no_slip_walls_stays_physical() {
    let run = bingham_block([24, 17], ContactKind::Sticking, 0.25, 0.0);
    run.print("24 x 17, sticking");
    // Mass the remeshes changed: measured +1.74e-3 to 0.25 s, in three remeshes (0.208, 0.219
    // and 0.229 s, +5e-4, +4.9e-4, +7.5e-4; the rest under 2e-5 each), where the nose folding
    // onto the floor trapped a gap that the alpha shape then filled: each time the current area
    // grew by 1.4e-5 to 2.1e-5 m², 0.2 to 0.3 of a cell's `h²`. Trapped air is outside what a
    // one-phase PFEM can keep, and the remesh reports it, as it must; before the consistent
    // stabilisation the front folded without closing a gap and the term was −2.6e-5. Bound: one
    // cell area `h²/A_0` (2.5e-3), i.e. a handful of such closings. No cuts.
    let h = WIDTH / 24.0;
    run.check(h * h / (WIDTH * HEIGHT), 0);
    let (_, front, _, _) = *run.history.last().expect("ran");
    assert!(front > 1.5 * WIDTH, "the block collapses: front at {front} m");
}

/// Arrest of the block (kinetic energy below 1e-4 of its peak) on both meshes, run on to 1 s
/// (1000 steps, the hard-case tier of docs/robustness.md), against the
/// arrested state of a Bingham slump on a no-slip floor and against each other.
///
/// **Reference.** In the shallow, slow limit the arrested profile is at yield everywhere,
/// `h² = 2B (x_f − x)`, `B = τ0/(ρ g)` (Liu & Mei 1989, J. Fluid Mech. 207; Balmforth et al.
/// 2006, J. Non-Newtonian Fluid Mech. 139; Matson & Hogg 2007, J. Non-Newtonian Fluid Mech. 142),
/// which with the block's area `A` gives `x_f = (3A / (2√(2B)))^(2/3) = 0.512 m` and
/// `h(0) = √(2B x_f) = 0.082 m`. Every static shallow profile has `h² ≤ 2B (x_f − x)`, so for a
/// given area this is the *shortest* runout and the *highest* heap: inertia (here `Re ≈ 260`)
/// can only carry the front further and lower the heap. The wall does not enter the lubrication
/// balance (it imposes zero flux; its shear is vertical). Checked: `x_f ≥ 0.512 m` and
/// `h ≤ 0.082 m` one spacing from the wall, each within the resolution of the heap (one spacing).
/// A depth-averaged model with inertia (a helper's estimate, not a reference) gave 0.68 m and
/// 0.060 m; printed, not asserted.
///
/// **Mesh convergence.** The fronts of the two meshes agree within 5 % at every instant:
/// measured at most 3.3 %, 0.86 % at 0.15 s (0.3022 m and 0.3049 m), 0.13 % at 0.2 s, 1.9 % at
/// 0.3 s (0.4420 m and 0.4504 m), 2.4 % at the end (0.560 m and 0.574 m). Before the pressure
/// stabilisation was made consistent (fem/mixed_up.rs): 1.6 % at 0.15 s, at most 4.1 %, 3.0 %
/// at the end. Issue [pfem-trust] asks for 1.2 % to the end: met to about 0.25 s, not after.
/// Where the difference comes from: `strata run tests/data/bingham_block/scene.toml --set
/// time.end=0.4 --set output.every=10` on both meshes (the fine one with `--set
/// mesh.divisions=[48,34] --set remeshing.parameters.spacing=0.004166666666666667`), with and
/// without `--set obstacles.0.contact=frictionless`, the front the largest `x` of each VTU's
/// points:
/// - it is the no-slip floor: on a frictionless floor the two meshes agree within 0.66 % at
///   every output instant; on the no-slip floor they differ by up to 2.35 % (at 0.39 s),
///   growing as the layer thins;
/// - at 0.3 s that layer is 4 to 5 coarse cells deep, and linear elements carry a sheared
///   layer's flux with an error of order `(h/H)²`, about 1 % there, growing as `H` falls. A
///   spacing graded finer only at the held particles was tried and not kept: it closed a
///   quarter of the gap;
/// - the finer pair converges: see [`bingham_block_front_converges_with_the_mesh`].
///
/// Measured (test profile, one thread, both meshes, every other check passing): 24 × 17: arrest
/// at 0.755 s, front 0.560 m, heap 0.064 m, 4 cuts; 48 × 34: arrest at 0.742 s, front 0.574 m,
/// heap 0.059 m, no cut; 16 min for both.
#[test]
#[ignore = "runs to arrest on both meshes, several minutes: cargo test --release -p strata-tests --test pfem_flows -- --ignored --nocapture"]
fn bingham_block_arrests_beyond_the_lubrication_runout_on_both_meshes() {
    let b = TAU0 / (RHO * G_ACC);
    let x_f = (3.0 * WIDTH * HEIGHT / (2.0 * (2.0 * b).sqrt())).powf(2.0 / 3.0);
    let h0 = (2.0 * b * x_f).sqrt();
    let mut fronts = Vec::new();
    for divisions in [[24, 17], [48, 34]] {
        let run = bingham_block(divisions, ContactKind::Sticking, 1.0, 1e-4);
        run.print(&format!("{} x {}, sticking, to arrest", divisions[0], divisions[1]));
        // Over the whole run the alpha shapes taken where the front's surface folds onto the
        // floor take in the gaps between its particles: measured +3.0e-3 of the mass on the
        // coarse mesh and 7.8e-4 on the fine one (+2.6e-3 and 7.3e-4 before the stabilisation
        // was made consistent; reported as `remeshing_mass`); bound 5e-3, two cells' `h²/A_0`
        // of the coarse mesh. Cuts measured: 4 (24 × 17, at the landing front; 5 before) and 0
        // (48 × 34); bound 5.
        run.check(5e-3, 5);
        let arrest = run.arrest.expect("the kinetic energy decays to 1e-4 of its peak before t = 1 s");
        let (t, front, height, _) = *run.history.last().expect("ran");
        eprintln!("  arrest (kinetic energy 1e-4 of its peak) at t = {arrest:.3} s");
        eprintln!(
            "  lubrication arrest: x_f = {x_f:.4} m, h(0) = {h0:.4} m; model at t = {t:.3} s: {front:.4} m, {height:.4} m"
        );
        assert!(run.steps >= 1000, "1000+ steps without a crash: {} steps", run.steps);
        assert!(front > x_f - run.spacing, "front {front} m short of the lubrication runout {x_f} m");
        assert!(height < h0 + run.spacing, "heap {height} m above the lubrication height {h0} m");
        fronts.push(run);
    }
    let (coarse, fine) = (&fronts[0], &fronts[1]);
    let mut worst = 0.0f64;
    for &(t, front, _, _) in &coarse.history {
        let other = fine.front_at(t);
        worst = worst.max((front / other - 1.0).abs());
        assert!((front / other - 1.0).abs() < 0.05, "at t = {t:.3} s the fronts differ: {front} m vs {other} m");
    }
    eprintln!("largest relative difference of the fronts of the two meshes: {worst:.4}");
}

/// The first 9 ms against an independent PFEM code on the same case: the Kratos Multiphysics
/// regression test `PfemFluidDynamicsApplication/tests/fluid_element_tests/Test_2D_Bingham`
/// (the block [0, 0.2] × [0, 0.14] on a no-slip floor against a no-slip wall, ρ = 1550, η = 1,
/// τ0 = 100, Δt = 1 ms; a velocity–pressure PFEM with Papanastasiou regularisation, m = 1000 s,
/// K = 2.1e9 Pa, particle spacing 8.75 mm), whose results file gives the velocities of a few
/// particles at 3, 6 and 9 ms. The formulations differ (regularised Bingham fluid there, an
/// elasto-viscoplastic solid with G = 1e6 Pa here, whose shear waves cross the block in 6 ms),
/// so only the 9 ms values are compared, each velocity component above 1 cm/s within 15 %
/// (measured: 3.3 % to 11.3 %; our foot particle starts at y = h = 8.3 mm, Kratos' at 8.75 mm).
#[test]
fn early_velocities_agree_with_an_independent_pfem_code() {
    let run = bingham_block([24, 17], ContactKind::Sticking, 0.009, 0.0);
    for (p, point) in KRATOS_POINTS.iter().enumerate() {
        for (t, time) in [3, 6, 9].iter().enumerate() {
            let (ours, theirs) = (run.early[t][p], KRATOS_VELOCITIES[p][t]);
            eprintln!(
                "particle at ({:.3}, {:.5}), t = {time} ms: v = ({:+.4}, {:+.4}) m/s, Kratos ({:+.4}, {:+.4})",
                point[0], point[1], ours.0, ours.1, theirs.0, theirs.1
            );
        }
        let (ours, theirs) = (run.early[2][p], KRATOS_VELOCITIES[p][2]);
        for (a, b) in [(ours.0, theirs.0), (ours.1, theirs.1)] {
            if b.abs() > 0.01 {
                assert!((a / b - 1.0).abs() < 0.15, "particle at {point:?}: {a} m/s at 9 ms, Kratos {b} m/s");
            }
        }
    }
}

/// Mesh convergence of the front in the fast phase on three meshes (h, h/2, h/4: 24 × 17,
/// 48 × 34, 96 × 68, to t = 0.3 s, where the fronts of the two coarser meshes differ most).
/// The no-slip layer is one cell thick, while the physical boundary layer `√(η t / ρ)` is
/// 1.4 cm at 0.3 s, between one and three spacings: the front converges at first order, so the
/// difference between successive meshes must shrink by about half. Checked: at every
/// instant from 0.1 s, `|x_f(h/2) − x_f(h/4)|` at most 0.75 of `|x_f(h) − x_f(h/2)|` plus one
/// fine spacing (the resolution of a front that advances by particles landing on the floor).
/// Its cost is the 96 × 68 run (13k triangles, 300 steps; 68 min in all here, one thread, a
/// loaded machine). Measured fronts (h, h/2, h/4), m, before the pressure stabilisation was made
/// consistent: 0.3003, 0.3051, 0.3047 at 0.15 s; 0.3522, 0.3584, 0.3577 at 0.2 s; 0.4395,
/// 0.4503, 0.4519 at 0.3 s (the largest ratio of the checked differences 0.64). With it, the
/// CLI runs above to 0.3 s (the scene's default `alpha_shape = auto`; 96 × 68: `--set
/// mesh.divisions=[96,68] --set remeshing.parameters.spacing=0.0020833333333333333`, 17 min,
/// 306 steps, 10 cuts; fronts interpolated linearly in time between the outputs): 0.3022, 0.3050, 0.3048 at 0.15 s; 0.3928, 0.3996,
/// 0.3985 at 0.24 s; 0.4433, 0.4490, 0.4525 at 0.3 s. The coarse pair differs by up to 1.69 %,
/// the finer pair by up to 0.76 % (at 0.3 s): the 1.2 % holds between `h/2` and `h/4`.
#[test]
#[ignore = "three meshes to 0.3 s, about half an hour: cargo test --release -p strata-tests --test pfem_flows converge -- --ignored --nocapture"]
fn bingham_block_front_converges_with_the_mesh() {
    let runs: Vec<FlowRun> =
        [[24, 17], [48, 34], [96, 68]].map(|d| bingham_block(d, ContactKind::Sticking, 0.3, 0.0)).into();
    let fine_spacing = runs[2].spacing;
    let mut worst_ratio = 0.0f64;
    let times: Vec<f64> = runs[0].history.iter().map(|h| h.0).filter(|&t| t >= 0.1).collect();
    for (k, &t) in times.iter().enumerate() {
        let [coarse, middle, fine] = [0, 1, 2].map(|r| runs[r].front_at(t));
        if k % 50 == 0 {
            eprintln!("t = {t:.3} s: fronts {coarse:.4} {middle:.4} {fine:.4} m");
        }
        let (first, second) = ((coarse - middle).abs(), (middle - fine).abs());
        worst_ratio = worst_ratio.max(second / first.max(fine_spacing));
        assert!(
            second <= 0.75 * first + fine_spacing,
            "t = {t:.3} s: fronts {coarse} (h), {middle} (h/2), {fine} (h/4) m"
        );
    }
    eprintln!("largest |x_f(h/2) - x_f(h/4)| / max(|x_f(h) - x_f(h/2)|, h/4): {worst_ratio:.3}");
}
