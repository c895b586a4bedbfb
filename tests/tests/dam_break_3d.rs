//! Validation in 3D: the Newtonian dam break of tests/dam_break.rs (Martin & Moyce 1952, `n² = 2`)
//! extruded across a channel with frictionless side walls, remeshed at every step by `pfem_3d`
//! (plugins/builtin/src/remesh3d/), α-Bossak, frictionless box obstacles (engine/contact.rs);
//! and the half model with a frictionless symmetry plane against the full model.
//!
//! **Experiment, data, normalisation, material, `K`, `G`, `η`, α-Bossak**: those of
//! tests/dam_break.rs (its module doc cites the source of every value; both take them from
//! `strata_tests::martin_moyce`). Martin & Moyce measured in a channel whose side walls make the flow plane, which is
//! what frictionless side walls reproduce: between them the flow does not depend on `y`.
//!
//! **Model.** The column `[0, a] × [0, w] × [0, 2a]` (`y` across the channel, gravity along
//! `−z`) of the structured tetrahedral mesh (`box_mesh`, six tetrahedra per cube) of spacing
//! `h = a/6`, `w = 2h` (two cells across: the fewest with a row of particles off the walls; the
//! plane flow has nothing to resolve across), on the bed `z ≤ 0` against the wall `x ≤ 0`,
//! between the side walls `y ≤ 0` and `y ≥ w`, all frictionless. `Δt = 3 ms`: a front speed of
//! 1.4 m/s moves a particle by 0.44 h per step, the 2D test's `≈ h/2`. `pfem_3d` at every step
//! with its defaults (`α = 1.3`, quality floor 0.1, dihedral bound 5°).
//!
//! **Checks** (as in 2D): the front `x_f(t)` is the largest `x` of the particles; the model's time
//! is shifted so that `T = 1.19` where `Z = 1.44` (the source's normalisation), and the shifted
//! arrival times at the later positions of Table 2 must match the table within
//! [`ARRIVAL_TOLERANCE`]; the shift is a lead of less than `T = 0.5`; the stress-free volume
//! changes only by what the remeshes report; no particle enters an obstacle; and the reported
//! change is bounded ([`MASS_BOUND`]).
//!
//! **Measured** (a/6, 2 across, to `T = 3.2`): shifted arrivals −2.4 % to +0.6 % of the table
//! (shift 0.27); the 2D model at the same `h = a/6` and `Δt` is within −2.4 % to +0.8 %
//! (tests/dam_break.rs, `refined_dam_break_is_resolved`). The remeshes change the volume by
//! −6.5e-4 by `T = 3.2` ([`dam_break_3d_keeps_its_mass`], bound 2 %; the history of that figure,
//! from −16 % under the alpha shape alone, is in its doc).
//!
//! **Tiers.** Default (≈ 13 s on 2 cores at `nice -n 19`): the first 27 steps against the table,
//! and the half model against the full one. Ignored (≈ 55 s):
//! `cargo test -p strata-tests --test dam_break_3d -- --ignored --nocapture` runs the whole dam
//! break, its mass check and the half model of a spreading column (all pass); `… --test dam_break_3d follows -- --ignored --nocapture` the first alone.

use nalgebra::Vector3;
use std::sync::{Arc, Mutex, OnceLock};
use strata::engine::{NewtonSettings, PfemBody, Plugins, Simulation};
use strata::mesh::{Mesh, box_mesh};
use strata::model::{ContactKind, Model, RigidObstacle};
use strata::plugin::{NamedLaw, Remeshed, Remesher};
use strata_builtin::alpha_bossak::AlphaBossak;
use strata_builtin::fresh_concrete::FreshConcrete;
use strata_builtin::remesh3d::pfem_3d::{Pfem3d, RemeshCounts};
use strata_builtin::remesh3d::settings::Pfem3dSettings;
use strata_tests::martin_moyce::{
    A, BOSSAK_ALPHA, BULK, ETA, G_ACC, N_SQUARED, NORMALISATION, RHO, SHEAR, TABLE_2_T, TABLE_2_Z,
};

/// Cells across `a` (in `x`; `2 × DIVISIONS` in `z`).
const DIVISIONS: usize = 6;
/// Cells across the channel of the dam break (and of the half model).
const ACROSS: usize = 2;
const DT: f64 = 3.0e-3;
/// Spacing `h`, m.
const H: f64 = A / DIVISIONS as f64;

/// Relative tolerance of the shifted arrival times: the scatter of the single runs of Table 2
/// about their mean (standard deviation up to 4.5 % of `T`, at `Z = 3.89`) plus the resolution
/// error at `h = a/6` (the 2D model's shifted arrivals at `a/6` and `a/20` differ by up to 3.6 %,
/// `refined_dam_break_is_resolved` in tests/dam_break.rs): 8.1 %, rounded up. Measured −2.4 % to
/// +0.6 % (the largest at `Z = 2.11`; −4.6 % under the alpha shape alone). A front 14 % too fast or too slow after the normalisation point misses `Z = 4.11` by
/// more than 8.5 %.
const ARRIVAL_TOLERANCE: f64 = 0.085;

/// Bound on the stress-free volume the remeshes change (relative): the shallow-water front speed
/// `2√(g H)` (Ritter) scales with the square root of the column's height, so a volume change `δ`
/// moves the front by at most `δ/2` relative; 2 % keeps that below 1 %, a quarter of the
/// experiment's scatter.
const MASS_BOUND: f64 = 0.02;

/// End of the full runs in `T`: the front is then at `Z ≈ 4.3` (2D: 4.9), past the last checked
/// position.
const T_END: f64 = 3.2;
/// End of the short runs in `T`: past `Z = 2.11` (27 steps, none cut).
const T_SHORT: f64 = 1.5;
/// End of the repeated start of the short run ([`remeshed_run_is_deterministic`]): 15 steps.
const T_DETERMINISM: f64 = 0.8;

fn water() -> Arc<NamedLaw<FreshConcrete>> {
    let law = FreshConcrete {
        bulk_modulus: BULK,
        shear_modulus: SHEAR,
        density: RHO,
        yield_stress: 0.0,
        viscosity: ETA,
        ..FreshConcrete::with_default_parameters()
    };
    Arc::new(NamedLaw { name: "fresh_concrete".into(), law: Arc::new(law) })
}

/// A fixed frictionless wall `x_axis ≤ at` (`below`) or `x_axis ≥ at`: a box far beyond the flow.
fn wall(name: &str, axis: usize, at: f64, below: bool) -> RigidObstacle {
    let (mut lower, mut upper) = (Vector3::from_element(-30.0 * A), Vector3::from_element(30.0 * A));
    if below {
        upper[axis] = at;
    } else {
        lower[axis] = at;
    }
    RigidObstacle::fixed(name, lower, upper, ContactKind::Frictionless)
}

/// The column `[0, a] × [y0, y1] × [0, n² a]` with `across` cells in `y`, on the bed against the
/// back wall, with side walls `(y, below)`, run to `t_end` (in `T`).
struct Setup {
    y: [f64; 2],
    across: usize,
    side_walls: Vec<(f64, bool)>,
    t_end: f64,
    /// Seed of a random displacement of the interior particles by up to `5e-7 h` per component
    /// (`None`: the lattice as it is).
    perturbation: Option<u64>,
}

/// Moves every node off the mesh's bounding box by up to `5e-7 h` per component, from a linear
/// congruential sequence seeded by `seed` (Knuth's MMIX constants): a perturbation far below any
/// physical scale, of the round-off a different machine or operation order could give the
/// lattice's ties.
fn perturb(mesh: &mut strata::mesh::Mesh, seed: u64) {
    let lo = mesh.nodes.iter().fold(Vector3::repeat(f64::INFINITY), |m, x| m.inf(x));
    let hi = mesh.nodes.iter().fold(Vector3::repeat(f64::NEG_INFINITY), |m, x| m.sup(x));
    let mut state = seed;
    for x in mesh.nodes.iter_mut() {
        for k in 0..3 {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let r = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            if x[k] > lo[k] + 1e-12 && x[k] < hi[k] - 1e-12 {
                x[k] += 1e-6 * H * r;
            }
        }
    }
}

/// `pfem_3d` with the volume changes of its remeshes summed by cause (its [`RemeshCounts`]), so
/// that a run can say where its volume went.
struct Recording {
    inner: Pfem3d,
    totals: Arc<Mutex<VolumeByCause>>,
}

/// Volume changed by the remeshes so far, by cause, m³.
#[derive(Debug, Clone, Copy, Default)]
struct VolumeByCause {
    /// The alpha shape of the particles instead of the current domain.
    shape: f64,
    /// Boundary slivers peeled.
    boundary_slivers: f64,
    /// Interior tetrahedra below the floor removed as voids.
    slivers_left: f64,
    /// Tetrahedra removed as voids.
    voids: usize,
    /// Particles removed to repair interior slivers.
    repaired: usize,
}

impl Remesher for Recording {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn is_due(&self, step: usize, min_quality: f64) -> bool {
        self.inner.is_due(step, min_quality)
    }
    fn dimensions(&self) -> &'static [usize] {
        self.inner.dimensions()
    }
    fn remesh(&mut self, mesh: &Mesh) -> Result<Remeshed, String> {
        let remeshed = self.inner.remesh(mesh)?;
        let c: RemeshCounts = self.inner.last_counts().expect("a successful remesh has counts");
        let mut t = self.totals.lock().expect("one thread records");
        t.shape += c.volume_shape;
        t.boundary_slivers += c.volume_boundary_slivers;
        t.slivers_left += c.volume_slivers_left;
        t.voids += c.slivers_left;
        t.repaired += c.repaired;
        Ok(remeshed)
    }
}

/// After every step: `T`, the front `Z = x_f/a`, the side front `Y = y_max/a`, the volume per
/// width (m²), the stress-free volume changed by the remeshes so far (relative).
#[derive(Debug, Clone, Copy)]
struct Sample {
    t: f64,
    z: f64,
    y: f64,
    area: f64,
    remeshed: f64,
}

struct Run {
    history: Vec<Sample>,
    /// Largest relative change of the stress-free volume the remeshes do not report.
    unreported_mass: f64,
    /// Largest relative change of the stress-free volume by the remeshes, as they report it.
    remeshing_mass: f64,
    /// Deepest position of a particle inside an obstacle (positive inside), m.
    penetration: f64,
    /// Largest `|ln J − p̄/K|` of a cell after a step (`p̄` the mean of its nodal pressures).
    law_mismatch: f64,
    /// Largest `|ln J|` of a cell after a step.
    log_j: f64,
    /// Largest `|p|` of a node after a step, Pa.
    pressure: f64,
    steps: usize,
    cuts: usize,
    seconds: f64,
    /// Volume changed by the remeshes, by cause, m³.
    by_cause: VolumeByCause,
    /// Initial stress-free volume, m³.
    volume0: f64,
}

fn run(s: &Setup) -> Run {
    let nz = (N_SQUARED * DIVISIONS as f64) as usize;
    let width = s.y[1] - s.y[0];
    let mut mesh = box_mesh([0.0, s.y[0], 0.0], [A, width, N_SQUARED * A], [DIVISIONS, s.across, nz]);
    if let Some(seed) = s.perturbation {
        perturb(&mut mesh, seed);
    }
    let mut model = Model::new(mesh, water());
    model.gravity = Some(Vector3::new(0.0, 0.0, -G_ACC));
    model.process.obstacles.extend([wall("bed", 2, 0.0, true), wall("back", 0, 0.0, true)]);
    for (k, &(at, below)) in s.side_walls.iter().enumerate() {
        model.process.obstacles.push(wall(&format!("side {k}"), 1, at, below));
    }
    let inner = Pfem3d::new(Pfem3dSettings { every: 1, ..Pfem3dSettings::new(H) }).expect("valid settings");
    let totals = Arc::new(Mutex::new(VolumeByCause::default()));
    let remesher = Recording { inner, totals: totals.clone() };
    let plugins = Plugins {
        integrator: Box::new(AlphaBossak::new(BOSSAK_ALPHA)),
        linear_solver: Box::new(strata::solver::FaerLu::new()),
        bodies: vec![PfemBody::whole(Box::new(remesher))],
        tying: Vec::new(),
    };
    let mut sim = Simulation::new(model, plugins, NewtonSettings::default()).expect("valid model");
    let time_scale = (N_SQUARED * G_ACC / A).sqrt();
    let t_end = s.t_end / time_scale;
    let mass0 = sim.stress_free_measure();
    let sample = |sim: &Simulation| {
        let x = &sim.model.mesh.nodes;
        let max = |f: fn(&Vector3<f64>) -> f64| x.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
        let area = sim.model.mesh.total_measure(x) / width;
        let remeshed = sim.measure_balance.remeshing_mass / mass0;
        Sample { t: sim.time * time_scale, z: max(|x| x.x) / A, y: max(|x| x.y) / A, area, remeshed }
    };
    let start = std::time::Instant::now();
    let mut r = Run {
        history: vec![sample(&sim)],
        unreported_mass: 0.0,
        remeshing_mass: 0.0,
        penetration: f64::NEG_INFINITY,
        law_mismatch: 0.0,
        log_j: 0.0,
        pressure: 0.0,
        steps: 0,
        cuts: 0,
        seconds: 0.0,
        by_cause: VolumeByCause::default(),
        volume0: mass0,
    };
    while sim.time < t_end * (1.0 - 1e-12) {
        let report =
            sim.advance(DT.min(t_end - sim.time)).unwrap_or_else(|e| panic!("step at t = {} s: {e}", sim.time));
        let x = &sim.model.mesh.nodes;
        let mut depth = |d: f64| r.penetration = r.penetration.max(d);
        x.iter().for_each(|x| depth((-x.x).max(-x.z)));
        for &(at, below) in &s.side_walls {
            x.iter().for_each(|x| depth(if below { at - x.y } else { x.y - at }));
        }
        let (law_mismatch, log_j) = strata_tests::volume_state_mismatch(&sim, BULK);
        (r.law_mismatch, r.log_j) = (r.law_mismatch.max(law_mismatch), r.log_j.max(log_j));
        r.pressure = sim.pressure.iter().fold(r.pressure, |m, p| m.max(p.abs()));
        let remeshed = sim.measure_balance.remeshing_mass;
        r.unreported_mass = r.unreported_mass.max(((sim.stress_free_measure() - remeshed) / mass0 - 1.0).abs());
        r.remeshing_mass = r.remeshing_mass.max((remeshed / mass0).abs());
        r.history.push(sample(&sim));
        r.steps += 1;
        r.cuts += report.cuts;
    }
    r.seconds = start.elapsed().as_secs_f64();
    r.by_cause = *totals.lock().expect("the run is over");
    r
}

impl Run {
    /// The time `T` at which the front first reaches `z` (linear between steps).
    fn arrival(&self, z: f64) -> f64 {
        let w = self
            .history
            .windows(2)
            .find(|w| w[0].z < z && w[1].z >= z)
            .unwrap_or_else(|| panic!("the front never reached Z = {z} (last {:?})", self.history.last()));
        w[0].t + (w[1].t - w[0].t) * (z - w[0].z) / (w[1].z - w[0].z)
    }

    /// The source's normalisation: the shift that puts the model at `T = 1.19` where `Z = 1.44`.
    fn shift(&self) -> f64 {
        TABLE_2_T[NORMALISATION] - self.arrival(TABLE_2_Z[NORMALISATION])
    }

    /// `(Z, T measured, T of the model shifted)` at the positions of Table 2 after the
    /// normalisation that the front reached.
    fn shifted_arrivals(&self) -> Vec<(f64, f64, f64)> {
        let (shift, reached) = (self.shift(), self.history.last().expect("a run has samples").z);
        let later = (NORMALISATION + 1..TABLE_2_Z.len()).filter(|&k| TABLE_2_Z[k] < reached);
        later.map(|k| (TABLE_2_Z[k], TABLE_2_T[k], self.arrival(TABLE_2_Z[k]) + shift)).collect()
    }

    /// The sample at `t` (linear between steps).
    fn at(&self, t: f64) -> Sample {
        let w = self.history.windows(2).find(|w| w[1].t >= t).unwrap_or_else(|| panic!("no sample at T = {t}"));
        let s = (t - w[0].t) / (w[1].t - w[0].t);
        let lerp = |a: f64, b: f64| a + s * (b - a);
        let (z, y, area) = (lerp(w[0].z, w[1].z), lerp(w[0].y, w[1].y), lerp(w[0].area, w[1].area));
        Sample { t, z, y, area, remeshed: lerp(w[0].remeshed, w[1].remeshed) }
    }

    fn print(&self, label: &str) {
        eprintln!(
            "{label}: {} steps in {:.1} s ({} cuts); stress-free volume changed by {:.2e} unreported and {:.2e} by \
             the remeshes (relative), deepest particle in an obstacle {:.1e} m",
            self.steps, self.seconds, self.cuts, self.unreported_mass, self.remeshing_mass, self.penetration,
        );
        eprintln!(
            "  volume state: |ln J − p/K| up to {:.2e}, |ln J| up to {:.2e}, |p| up to {:.3e} Pa (bound p/G = {:.2e})",
            self.law_mismatch,
            self.log_j,
            self.pressure,
            self.pressure / SHEAR
        );
        let c = &self.by_cause;
        eprintln!(
            "  volume changed by cause (relative): alpha shape {:+.2e}, boundary slivers {:+.2e}, {} interior voids \
             {:+.2e} ({} particles removed to repair interior slivers)",
            c.shape / self.volume0,
            c.boundary_slivers / self.volume0,
            c.voids,
            c.slivers_left / self.volume0,
            c.repaired
        );
        let last = self.history.last().expect("a run has samples");
        let times = [1.5, 2.0, T_END].into_iter().filter(|&t| t <= last.t * (1.0 + 1e-9));
        for t in times {
            eprintln!("  T = {t}: volume changed by the remeshes {:+.2e} (relative)", self.at(t.min(last.t)).remeshed);
        }
        if last.z < TABLE_2_Z[NORMALISATION] {
            return;
        }
        eprintln!("  time shift {:.3}", self.shift());
        for (z, t_exp, t) in self.shifted_arrivals() {
            eprintln!("  Z = {z:.2}: T measured {t_exp:.2}, model {t:.3}, error {:+.1} %", 100.0 * (t / t_exp - 1.0));
        }
    }
}

/// The dam break of the module doc (half of the full model of [`half_model_equals_full_model`]).
fn dam_break(t_end: f64) -> Setup {
    let w = ACROSS as f64 * H;
    Setup { y: [0.0, w], across: ACROSS, side_walls: vec![(0.0, true), (w, false)], t_end, perturbation: None }
}

/// The short run, shared by the tests of the default tier.
fn short_run() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| run(&dam_break(T_SHORT)))
}

/// Determinism: the start of the short run again, in the same process (every hash map of the
/// remesher with its own random keys), gives the short run's history to the last bit: the front,
/// the volume and the volume the remeshes changed after every step. `pfem_3d` took the clusters of
/// its kept old cells (remesh3d/reuse.rs) in the order of a hash map's union-find roots until
/// 2026-12-21, and the 3D dam break's volume loss by `T = 3.2` then differed between runs of the
/// same binary by up to 17 % (2.22e-2 to 2.61e-2); this test then failed at the third step.
#[test]
fn remeshed_run_is_deterministic() {
    let again = run(&dam_break(T_DETERMINISM));
    let first = short_run();
    assert!(again.history.len() > 10, "{} samples", again.history.len());
    // The last step of the repeat is cut to end at `T_DETERMINISM`.
    let common = &again.history[..again.history.len() - 1];
    for (a, b) in common.iter().zip(&first.history) {
        let bits = |s: &Sample| [s.t, s.z, s.y, s.area, s.remeshed].map(f64::to_bits);
        assert_eq!(bits(a), bits(b), "the runs differ at T = {}: {a:?} and {b:?}", a.t);
    }
}

/// The full run, shared by the ignored tests.
fn full_run() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| run(&dam_break(T_END)))
}

/// The arrivals, the time shift, the unreported mass and non-penetration.
fn check_front(run: &Run) {
    for (z, t_exp, t) in run.shifted_arrivals() {
        assert!((t / t_exp - 1.0).abs() < ARRIVAL_TOLERANCE, "front at Z = {z} at T = {t}, measured {t_exp}");
    }
    // The model leads the unshifted experiment (measured 0.285 to 0.289); more than 0.5 (27 ms) is no
    // release delay but a wrong start (as in 2D).
    let shift = run.shift();
    assert!(shift > 0.0 && shift < 0.5, "time shift {shift} to the source's normalisation");
    // The steps conserve the stress-free volume exactly (engine/volume.rs): what the remeshes do
    // not report is round-off, bound 1e-12 for ~100 steps of sums over ~1500 cells (measured 1.1e-14).
    assert!(run.unreported_mass < 1e-12, "stress-free volume changed by {:e} unreported", run.unreported_mass);
    // A free node deeper than 1e-3 of the mean cell size after a converged step is solved again
    // on the face (engine/contact.rs); 2e-3 h allows cells below the mean size (measured 5.1e-6 m
    // = 5.4e-4 h).
    assert!(run.penetration < 2e-3 * H, "a particle is {:e} m inside an obstacle", run.penetration);
    // The volume state after the remeshes' projection (issue [pfem-trust] in 3D): the total
    // pressure law `ln J_e = p/K` (fem/mixed_up.rs) holds weakly, with the consistent
    // stabilisation's compliance, so a cell's `ln J` may leave `p̄/K` by up to the pressure's
    // departure from linear across it over G, bounded by the largest pressure over G (the 2D
    // argument of tests/pfem_flows.rs), and `|ln J|` by that plus `p/K`: a projection that let
    // `J` and the pressure drift apart, or an unphysical `J`, fails it. Measured to `T = 1.5`:
    // `|ln J − p/K|` 4.5e-4 against the bound 1.0e-2, `|ln J|` 4.8e-4; to `T = 3.2`: up to
    // 8.7e-3 against 9.6e-2 over the four full runs (the impacts on the wall raise the pressure).
    assert!(
        run.law_mismatch < run.pressure / SHEAR,
        "|ln J − p/K| up to {:e}, compliance bound {:e}",
        run.law_mismatch,
        run.pressure / SHEAR
    );
    assert!(run.log_j < run.pressure / SHEAR + run.pressure / BULK, "|ln J| up to {:e}", run.log_j);
}

/// The first 27 steps (to `T = 1.5`, ≈ 11 s): the shifted arrivals at `Z = 1.67` to `2.11`
/// (measured −1.7 %, −1.9 %, −2.4 %), the shift, the masses (remeshes: measured 1.1e-4 against
/// [`MASS_BOUND`]) and non-penetration.
#[test]
fn short_dam_break_3d_follows_martin_and_moyce() {
    let run = short_run();
    run.print("3D dam break a/6, 2 across, to T = 1.5");
    assert!(run.shifted_arrivals().len() >= 3, "the short run passes Z = 2.11");
    check_front(run);
    assert!(run.remeshing_mass < MASS_BOUND, "the remeshes changed the stress-free volume by {:e}", run.remeshing_mass);
}

/// The full run (to `T = 3.2`: 60 steps and 8 rejected attempts, for inverted cells, Newton's
/// iteration cap and contact passes; 19 s at `nice -n 10` on 2 cores): the checks of
/// [`check_front`] at every later position of Table 2, measured −2.4 % to +0.6 %. `cargo test -p strata-tests --test dam_break_3d -- --ignored --nocapture`.
#[test]
#[ignore = "about 25 s: cargo test -p strata-tests --test dam_break_3d -- --ignored --nocapture"]
fn dam_break_3d_follows_martin_and_moyce() {
    let run = full_run();
    run.print("3D dam break a/6, 2 across, to T = 3.2");
    assert_eq!(run.shifted_arrivals().len(), TABLE_2_Z.len() - NORMALISATION - 1, "the front passes Z = 4.11");
    check_front(run);
}

/// The stress-free volume the remeshes change stays within [`MASS_BOUND`].
///
/// Measured with the defaults (`domain = current`, the interior repair): −6.5e-4 at `T = 3.2`
/// (alpha shape +5.6e-3, boundary slivers −6.2e-3, no void, 21 particles removed by the repair);
/// the three perturbed runs of [`dam_break_3d_from_perturbed_particles_follows_martin_and_moyce`]
/// −1.16e-3, −0.80e-3 and −0.98e-3. The unreported change is round-off.
///
/// History, at `T = 3.2` (each with the changes before it):
/// - the alpha shape alone without spacing control (`insert_factor` 10): −16 %; the particles
///   move apart along the flow and its stretched free surface, and every remesh's alpha shape
///   left out the tetrahedra the step stretched past `α h`;
/// - with the insertion on long edges (`insert_factor` 2): −1.85e-2;
/// - with the old cells of particles at rest kept (remesh3d/reuse.rs): −2.29e-2 (alpha shape
///   −1.53e-2, boundary slivers −3.5e-3, 110 interior voids −4.2e-3), and over seven runs with
///   the particles perturbed by up to `5e-7 h` 1.84e-2 to 2.72e-2 (mean 2.27e-2): this test
///   failed, and the single-run bound was not robust under the alpha shape alone;
/// - the interior repair alone (a free particle of an interior sliver removed): −2.68e-2 and
///   −2.20e-2, −2.71e-2, −1.80e-2 perturbed (no void left; the alpha shape took what the voids
///   gave back: the loss is where the front thins to a cell or two);
/// - the current domain kept (`domain = current`) without the repair: −1.2e-3, perturbed −1.9e-3
///   and −1.0e-3 (alpha shape +1.0e-2, boundary slivers −6.7e-3, voids −5.1e-3);
/// - both (today's defaults): the figures above, a tenth of the bound in every run.
///
/// The 2D dam break (`pfem_2d`, which keeps its boundary and refines its free surface) changes by
/// 3.0e-5 (a/6; 1.1e-5 at a/10).
/// This is the known effect of standard PFEM remeshing on the volume (A. Franci and M. Cremonesi,
/// "On the effect of standard PFEM remeshing on volume conservation in free-surface fluid flow
/// problems", Comp. Part. Mech. 4 (2017) 331–343, doi:10.1007/s40571-016-0124-5), which spacing
/// control (Delaunay refinement) reduces (T. Leyssens et al., arXiv:2403.18416).
#[test]
#[ignore = "about 25 s: cargo test -p strata-tests --test dam_break_3d keeps_its_mass -- --ignored --nocapture"]
fn dam_break_3d_keeps_its_mass() {
    let run = full_run();
    run.print("3D dam break a/6, 2 across, to T = 3.2");
    assert!(run.remeshing_mass < MASS_BOUND, "the remeshes changed the stress-free volume by {:e}", run.remeshing_mass);
}

/// Largest differences of the front `Z`, the side front `Y` and the volume per width (relative)
/// between two runs, at the steps of the first.
fn differences(a: &Run, b: &Run) -> (f64, f64, f64) {
    let (mut dz, mut dy, mut da) = (0.0f64, 0.0f64, 0.0f64);
    for s in &a.history {
        let o = b.at(s.t);
        (dz, dy, da) = (dz.max((s.z - o.z).abs()), dy.max((s.y - o.y).abs()), da.max((s.area / o.area - 1.0).abs()));
    }
    (dz, dy, da)
}

/// Agreement of two models that differ only in the particle sets the remesher meshes: the fronts
/// within one spacing (a particle front is resolved to one particle; the two remeshes drop the
/// tip's particles at different steps), the volume per width within one lattice cell of the half
/// model (the remeshes remove different tetrahedra from the two meshes).
fn check_agreement(full: &Run, half: &Run, half_volume: f64) -> (f64, f64, f64) {
    let (dz, dy, da) = differences(full, half);
    eprintln!("full vs half: |ΔZ| ≤ {dz:.4}, |ΔY| ≤ {dy:.4}, volume per width ≤ {da:.2e} (relative)");
    assert!(dz < H / A, "the fronts differ by {dz} a");
    assert!(da < H.powi(3) / half_volume, "the volumes per width differ by {da:e}");
    (dz, dy, da)
}

/// **Half model = full model.** The dam break of the module doc (`[0, w]`, side walls at `y = 0`
/// and `w`) is the half of the channel `[−w, w]` (4 cells across, side walls at `±w`) cut at its
/// centre plane `y = 0` by a frictionless wall: an axis-aligned frictionless wall holds the
/// normal velocity at zero and carries no shear, the conditions of a symmetry plane. Both to
/// `T = 1.5` (8 s and 13 s, in parallel). The two meshes hold different particles (the full one
/// also those at `y < 0`), so the Delaunay tetrahedralisations of their nearly cubic lattices
/// differ (the remesher's choices on degenerate lattices, remesh3d/mod.rs) and so do the
/// discretisations. Measured: the fronts within 0.011 a (0.06 h), the volumes per width within
/// 7.0e-5 (bound: one lattice cell of the half, `h³/(2a² · 2h)` = 6.9e-3).
#[test]
fn half_model_equals_full_model() {
    let w = ACROSS as f64 * H;
    let full = run(&Setup {
        y: [-w, w],
        across: 2 * ACROSS,
        side_walls: vec![(-w, true), (w, false)],
        t_end: T_SHORT,
        perturbation: None,
    });
    let half = short_run();
    full.print("full channel, 4 across");
    half.print("half channel, 2 across");
    check_agreement(&full, half, N_SQUARED * A * A * w);
}

/// **Half model = full model, in a flow that crosses the plane's neighbourhood in 3D**: the
/// column `[0, a] × [−a/2, a/2] × [0, 2a]` (6 cells across) against the back wall, free on its
/// sides (no side walls: it also spreads in `±y`), against its half `[0, a/2]` (3 cells) on the
/// symmetry wall `y ≤ 0`, to `T = 1.2` (22 s and 9 s). Here the plane carries a 3D flow: the
/// side fronts `Y` must agree as well (bound one spacing). Measured: `|ΔZ| ≤ 0.012`,
/// `|ΔY| ≤ 0.032`, the volumes per width within 7.8e-4 (bound one lattice cell of the half,
/// `h³/a³` = 4.6e-3); the remeshes change the volume by 1.6e-3 (full) and 1.9e-3 (half) by then
/// (3.3 % without spacing control).
#[test]
#[ignore = "about 30 s: cargo test -p strata-tests --test dam_break_3d -- --ignored --nocapture"]
fn half_model_equals_full_model_of_a_spreading_column() {
    let (b, t_end) = (0.5 * A, 1.2);
    let full = run(&Setup { y: [-b, b], across: DIVISIONS, side_walls: Vec::new(), t_end, perturbation: None });
    let half =
        run(&Setup { y: [0.0, b], across: DIVISIONS / 2, side_walls: vec![(0.0, true)], t_end, perturbation: None });
    full.print("spreading column, full");
    half.print("spreading column, half");
    let (_, dy, _) = check_agreement(&full, &half, N_SQUARED * A * A * b);
    assert!(dy < H / A, "the side fronts differ by {dy} a");
}

/// Robustness to the lattice's ties: the whole dam break from particles moved at random by up to
/// `5e-7 h` ([`perturb`], seeds 1 to 3) passes every check of [`check_front`] (arrivals, shift,
/// unreported volume, penetration, volume state), and the spread of the volume the remeshes
/// change stays within [`MASS_BOUND`] in each. Measured: all three pass, arrivals −2.3 % to
/// +0.8 %, the volume changed by −1.16e-3, −0.80e-3 and −0.98e-3 (the unperturbed run −6.5e-4);
/// 57 s. Under the alpha shape alone (`domain = alpha`) the three gave −1.8e-2 to −2.5e-2 and
/// seven such runs up to −2.72e-2 ([`dam_break_3d_keeps_its_mass`]).
#[test]
#[ignore = "three full runs, about 3 min: cargo test -p strata-tests --test dam_break_3d perturbed -- --ignored --nocapture"]
fn dam_break_3d_from_perturbed_particles_follows_martin_and_moyce() {
    let mut changes = Vec::new();
    for seed in 1..=3 {
        let run = run(&Setup { perturbation: Some(seed), ..dam_break(T_END) });
        run.print(&format!("3D dam break a/6, 2 across, to T = 3.2, particles perturbed (seed {seed})"));
        assert_eq!(run.shifted_arrivals().len(), TABLE_2_Z.len() - NORMALISATION - 1, "the front passes Z = 4.11");
        check_front(&run);
        assert!(
            run.remeshing_mass < MASS_BOUND,
            "seed {seed}: the remeshes changed the volume by {:e}",
            run.remeshing_mass
        );
        changes.push(run.history.last().expect("a run has samples").remeshed);
    }
    eprintln!("volume changed by the remeshes by T = 3.2, perturbed runs: {changes:?}");
}
