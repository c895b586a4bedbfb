//! Validation in 3D: the slump of a yield-stress cylinder released on a no-slip plate, against
//! the slump–yield-stress relation of the "fifty-cent rheometer".
//!
//! **Relation.** N. Pashias, D. V. Boger, J. Summers and D. J. Glenister, "A fifty cent
//! rheometer for yield stress measurement", J. Rheol. 40 (1996) 1179–1189: a cylinder of height
//! `H` and diameter `D = H` (the geometry the relation is made for: the Paterson & Cooke slump
//! calculator, patersoncooke.com/slump-calculator-help, which implements it, asks for height =
//! diameter) of a material of shear yield stress `τ_y` and density `ρ` slumps, once the mould is
//! lifted, by `s' = s/H = 1 − 2τ'(1 − ln 2τ')`, `τ' = τ_y/(ρ g H)`. It is the 1D model of Murata
//! (1984) as corrected by Schowalter & Christensen (J. Rheol. 42, 865–870), for a cylinder: the vertical stress at
//! depth `z` is the weight above, `ρ g z`, the material is unyielded where half of it is below
//! `τ_y` (Tresca: a uniaxial stress `σ` shears by `σ/2`) and yielded, at `σ_zz = 2τ_y`, below,
//! with no shear on the plate. N. Roussel and P. Coussot, "'Fifty-cent rheometer' for yield
//! stress measurements: from slump to spreading flow", J. Rheol. 49 (2005) 705–718,
//! doi:10.1122/1.1879041 (abstract at studylib.net/doc/8885951), delimit it: it is the asymptote
//! `H ≫ R` of the slumped shape (their lubrication spread formula is the other, `H ≪ R`), and
//! experiments and predictions still disagree for conical moulds and high yield stresses. M.
//! Yarahmadi et al., Appl. Rheol. 25 (2015) 23416, find the cylinder's `H/D` negligible at low
//! yield stress and the range 0.83–1.15 reliable, and the lifting speed significant (not modelled
//! here: the mould is gone at `t = 0`). The pages found give no numerical scatter of the relation
//! against experiments, so the tolerance below is argued from the relation's own approximations.
//!
//! **Yield criterion.** The material is `fresh_concrete` without aging (`strata_tests::
//! bingham_material`): von Mises, `f = q − √3 τ0` with `q = √(3/2)|dev τ|`
//! (plugins/builtin/src/fresh_concrete.rs), so simple shear yields at a shear stress `τ0`: the
//! law's `τ0` *is* the shear yield stress `τ_y`. Uniaxial stress yields at `√3 τ0`, not at the
//! `2τ_y` of the Tresca step of the derivation. The 1D relation cannot tell the two criteria
//! apart; for a von Mises material it gives `s'(x) = 1 − x(1 − ln x)` with `x = 2τ'` (the
//! relation as published, the shear yield stress inserted) or `x = √3 τ'` (its derivation with
//! the von Mises uniaxial yield stress). The two readings differ by 2/√3 in the yield stress a
//! measured slump is read as, and by 0.047 and 0.052 in `s'` at the two yield stresses here;
//! that band is the relation's own uncertainty for this material.
//!
//! **Model.** The cylinder `R = 5 cm`, `H = 10 cm` (`cylinder_mesh`, `rings` rings, `2·rings`
//! layers: cells `R/rings` wide and high) on the sticking plate `z ≤ 0` (no slip, a rigid box,
//! engine/contact.rs), `ρ = 2000 kg/m³`, `η = 20 Pa·s`, `K = 1e8 Pa`, `G = 1e6 Pa` (the elastic
//! settling `ρ g H/(3G)` = 6.5e-4 of `H` is below the resolution of the slump), gravity along
//! `−z`, α-Bossak (`α = −0.1`), `Δt = 5 ms`, `pfem_3d` at every step at spacing `R/rings`. The
//! yield stresses `τ' = 0.2/√3` and `0.4/√3` (the von Mises reading's `x` = 0.2 and 0.4): Pashias
//! `s'` = 0.431 and 0.181 as published, 0.478 and 0.234 in the von Mises reading, slumps of the
//! slump regime, though the weaker heap (final height over radius 0.69, the stronger 1.2) is
//! nearer the middle between the two asymptotes than `H ≫ R`. The slump is read at the top,
//! `s' = 1 − z_max/H` (Pashias et al. measure it at the centre of the top face, which the
//! unyielded plug keeps flat), once the slump has arrested: the kinetic energy below [`ARREST`]
//! of its peak (`η = 20 Pa·s` stops the slump in 0.3 s; at `η = 100 Pa·s` the top was still
//! creeping at 0.6 s, at 0.67 H for `x = 0.2`, and that run was not taken to arrest, so whether
//! the inertia of the faster slump at `η = 20 Pa·s` moves the arrested slump was not measured).
//!
//! **Measured** (`cargo test -p strata-tests --test slump_3d arrest -- --ignored --nocapture`),
//! slump `s'` at arrest against the band [as published, von Mises reading]:
//! - `x = 0.2` (band 0.431–0.478): 0.405 on 3 rings (arrest at 0.240 s, 48 steps, 37 s), 0.430
//!   on 4 rings (0.485 s, 97 steps, 232 s);
//! - `x = 0.4` (band 0.181–0.234): 0.191 on 3 rings (0.280 s, 56 steps), 0.216 on 4 rings
//!   (0.280 s, 56 steps, 122 s).
//!
//! The stronger paste lies inside the band on both meshes. The weaker one lies 0.026 below it
//! on 3 rings and 0.0006 below it on 4 rings, within the resolution error the two meshes
//! estimate. The slump grows with the resolution (+0.025 at both yield stresses from 3 to 4
//! rings: the coarse cylinder resists the flow more; its sheared foot on the no-slip plate is one
//! or two cells deep, as in the 2D collapse of tests/pfem_flows.rs, whose front also grows with
//! the mesh), and two meshes do not establish convergence. Under the alpha shape alone
//! (`pfem_3d`'s `domain = alpha`, before 2026-12-21) the slumps were 0.408 and 0.442 at
//! `x = 0.2`, 0.199 and 0.218 at `x = 0.4`, and the remeshes lost up to 1.56e-3 of the volume at
//! the spreading foot; with the current domain kept they change it by at most 1.06e-3 (3 rings,
//! `x = 0.2`) and 1.8e-4 (4 rings). No step was cut, no particle entered the plate, and the worst
//! cell after a remesh is at `pfem_3d`'s quality floor 0.1.
//!
//! **Tiers.** Default (about 7 s on 2 shared cores): the first 10 steps of both materials on
//! the coarse cylinder, [`short_slumps_stay_physical`]. Ignored: `cargo test -p strata-tests
//! --test slump_3d -- --ignored --nocapture` runs both to arrest on 3 and 4 rings and the
//! example scene (examples/05_slump_3d).

use nalgebra::Vector3;
use strata::engine::{NewtonSettings, PfemBody, Plugins, Simulation};
use strata::mesh::cylinder_mesh;
use strata::model::{ContactKind, Model, RigidObstacle};
use strata_builtin::alpha_bossak::AlphaBossak;
use strata_builtin::remesh3d::pfem_3d::Pfem3d;
use strata_builtin::remesh3d::settings::Pfem3dSettings;

/// Radius of the cylinder, m.
const RADIUS: f64 = 0.05;
/// Height of the cylinder, m (`H = D`, Pashias et al.'s geometry).
const HEIGHT: f64 = 0.1;
const RHO: f64 = 2000.0;
const G_ACC: f64 = 9.81;
/// Plastic viscosity, Pa s.
const ETA: f64 = 20.0;
const BULK: f64 = 1.0e8;
const SHEAR: f64 = 1.0e6;
const BOSSAK_ALPHA: f64 = -0.1;
const DT: f64 = 5.0e-3;
/// The two materials, `√3 τ'` (the von Mises reading's `x`); `τ' = τ0/(ρ g H)`.
const VON_MISES_X: [f64; 2] = [0.2, 0.4];
/// Fraction of the peak kinetic energy below which the slump has arrested (as tests/pfem_flows.rs).
const ARREST: f64 = 1e-4;

/// `τ' = τ0/(ρ g H)` of the material whose von Mises reading has `x`.
fn tau_prime(x: f64) -> f64 {
    x / 3f64.sqrt()
}

/// `s'(x) = 1 − x(1 − ln x)` (Pashias et al. 1996, module doc).
fn pashias(x: f64) -> f64 {
    1.0 - x * (1.0 - x.ln())
}

/// Pashias `s'` as published (`x = 2τ'`) and in the von Mises reading (`x = √3 τ'`).
fn pashias_band(tau_prime: f64) -> (f64, f64) {
    (pashias(2.0 * tau_prime), pashias(3f64.sqrt() * tau_prime))
}

/// After every step: time, the top `z_max / H`, the spread `r_max / R`, the kinetic energy.
#[derive(Debug, Clone, Copy)]
struct Sample {
    t: f64,
    top: f64,
    spread: f64,
    kinetic: f64,
}

struct Run {
    history: Vec<Sample>,
    /// Largest relative change of the stress-free volume the remeshes do not report.
    unreported_mass: f64,
    /// Largest relative change of the stress-free volume by the remeshes, as they report it.
    remeshing_mass: f64,
    /// Deepest particle in the plate (positive inside), m.
    penetration: f64,
    /// Smallest cell quality after a remesh.
    min_quality: f64,
    /// First time the kinetic energy fell below [`ARREST`] of its peak.
    arrest: Option<f64>,
    steps: usize,
    cuts: usize,
    seconds: f64,
}

/// The cylinder of `rings` rings of the material `tau_prime` on the sticking plate (module doc).
fn cylinder(tau_prime: f64, rings: usize) -> Simulation {
    let mesh = cylinder_mesh([0.0; 3], RADIUS, HEIGHT, [rings, 2 * rings]).expect("a valid cylinder");
    let tau0 = tau_prime * RHO * G_ACC * HEIGHT;
    let mut model = Model::new(mesh, strata_tests::bingham_material(BULK, SHEAR, RHO, tau0, ETA));
    model.gravity = Some(Vector3::new(0.0, 0.0, -G_ACC));
    let (lower, upper) = (Vector3::new(-10.0, -10.0, -1.0) * RADIUS, Vector3::new(10.0, 10.0, 0.0) * RADIUS);
    model.process.obstacles.push(RigidObstacle::fixed("plate", lower, upper, ContactKind::Sticking));
    let remesher =
        Pfem3d::new(Pfem3dSettings { every: 1, ..Pfem3dSettings::new(RADIUS / rings as f64) }).expect("valid settings");
    let plugins = Plugins {
        integrator: Box::new(AlphaBossak::new(BOSSAK_ALPHA)),
        linear_solver: Box::new(strata::solver::FaerLu::new()),
        bodies: vec![PfemBody::whole(Box::new(remesher))],
        tying: Vec::new(),
    };
    Simulation::new(model, plugins, NewtonSettings::default()).expect("valid model")
}

fn sample(sim: &Simulation) -> Sample {
    let x = &sim.model.mesh.nodes;
    let mass = sim.lumped_mass();
    let speed2 = |a: usize| (0..3).map(|i| sim.velocity[3 * a + i].powi(2)).sum::<f64>();
    Sample {
        t: sim.time,
        top: x.iter().map(|x| x.z).fold(f64::NEG_INFINITY, f64::max) / HEIGHT,
        spread: x.iter().map(|x| x.x.hypot(x.y)).fold(0.0, f64::max) / RADIUS,
        kinetic: (0..x.len()).map(|a| 0.5 * mass[a] * speed2(a)).sum(),
    }
}

/// Runs `sim` in steps of `dt` to `t_end`, or (`to_arrest`) until the slump arrests.
fn run(mut sim: Simulation, dt: f64, t_end: f64, to_arrest: bool) -> Run {
    let mass0 = sim.stress_free_measure();
    let mut r = Run {
        history: vec![sample(&sim)],
        unreported_mass: 0.0,
        remeshing_mass: 0.0,
        penetration: f64::NEG_INFINITY,
        min_quality: f64::INFINITY,
        arrest: None,
        steps: 0,
        cuts: 0,
        seconds: 0.0,
    };
    let start = std::time::Instant::now();
    let mut peak = 0.0f64;
    while sim.time < t_end * (1.0 - 1e-12) && !(to_arrest && r.arrest.is_some()) {
        let report =
            sim.advance(dt.min(t_end - sim.time)).unwrap_or_else(|e| panic!("step at t = {} s: {e}", sim.time));
        r.steps += 1;
        r.cuts += report.cuts;
        if let Some(q) = report.remesh {
            r.min_quality = r.min_quality.min(q.min_quality);
        }
        r.penetration = sim.model.mesh.nodes.iter().map(|x| -x.z).fold(r.penetration, f64::max);
        let remeshed = sim.measure_balance.remeshing_mass;
        r.unreported_mass = r.unreported_mass.max(((sim.stress_free_measure() - remeshed) / mass0 - 1.0).abs());
        r.remeshing_mass = r.remeshing_mass.max((remeshed / mass0).abs());
        let s = sample(&sim);
        peak = peak.max(s.kinetic);
        if r.arrest.is_none() && s.kinetic < ARREST * peak {
            r.arrest = Some(s.t);
        }
        r.history.push(s);
    }
    r.seconds = start.elapsed().as_secs_f64();
    r
}

impl Run {
    fn last(&self) -> Sample {
        *self.history.last().expect("a run has samples")
    }

    fn slump(&self) -> f64 {
        1.0 - self.last().top
    }

    fn print(&self, label: &str) {
        let s = self.last();
        eprintln!(
            "{label}: {} steps in {:.1} s ({} cuts) to t = {:.3} s (arrest {:?}): slump {:.4}, spread {:.3} R; \
             stress-free volume changed by {:.1e} unreported and up to {:.2e} by the remeshes; deepest particle in \
             the plate {:.1e} m; worst quality after a remesh {:.3}",
            self.steps,
            self.seconds,
            self.cuts,
            s.t,
            self.arrest,
            self.slump(),
            s.spread,
            self.unreported_mass,
            self.remeshing_mass,
            self.penetration,
            self.min_quality,
        );
    }

    /// The checks of every run: the mass the remeshes do not report, the plate, the quality.
    fn check(&self, spacing: f64) {
        // The steps conserve the stress-free volume exactly (engine/volume.rs): what the remeshes
        // do not report is round-off, 1e-12 for ~100 steps of sums over ~1e3 cells (measured
        // 9.5e-15 and 1.7e-14 on 3 rings), as in tests/dam_break_3d.rs.
        assert!(self.unreported_mass < 1e-12, "stress-free volume changed by {:e} unreported", self.unreported_mass);
        // What the remeshes change shifts the slump by as much relative to `H` at most (a layer
        // of the heap's volume at the top); 1e-2 keeps that a fifth of the band of the relation
        // (0.047). Measured at most 1.56e-3 (3 rings, `x = 0.2`, to arrest).
        assert!(self.remeshing_mass < 1e-2, "the remeshes changed the stress-free volume by {:e}", self.remeshing_mass);
        // A free node deeper than 1e-3 of the mean cell size after a converged step is solved
        // again on the face (engine/contact.rs); 2e-3 h allows cells below the mean size
        // (measured 0 in the test's runs: the sticking plate holds the base particles on
        // `z = 0`; 8.3e-6 m = 5e-4 h in the example scene).
        assert!(self.penetration < 2e-3 * spacing, "a particle is {:e} m inside the plate", self.penetration);
        // The remesher's quality floor (`pfem_3d` `quality_floor`, default 0.1): measured 0.100,
        // the floor itself (the sliver removal stops there).
        assert!(self.min_quality >= 0.1 - 1e-12, "a remesh left a cell of quality {}", self.min_quality);
        assert_eq!(self.cuts, 0, "step cuts");
    }
}

/// Both materials on `rings` rings, in parallel, to `t_end` or (`to_arrest`) their arrest.
fn both(rings: usize, t_end: f64, to_arrest: bool) -> Vec<Run> {
    let handles =
        VON_MISES_X.map(|x| std::thread::spawn(move || run(cylinder(tau_prime(x), rings), DT, t_end, to_arrest)));
    handles.into_iter().map(|h| h.join().expect("the run finishes")).collect()
}

/// The first 10 steps (50 ms) of both materials on 3 rings: the mass, plate and quality checks,
/// and the start of the slump. The top cannot fall faster than free fall (`g t²/2` = 1.2e-2 m;
/// measured 6.0 mm and 2.8 mm), and the weaker material slumps first. About 7 s (both in
/// parallel; remeshes: quality 0.33 at worst, volume changed by 1.2e-4).
#[test]
fn short_slumps_stay_physical() {
    let runs = both(3, 10.0 * DT, false);
    for (run, x) in runs.iter().zip(VON_MISES_X) {
        run.print(&format!("x = {x}, 3 rings, 10 steps"));
        run.check(RADIUS / 3.0);
        let fall = (1.0 - run.last().top) * HEIGHT;
        assert!(fall > 0.0 && fall < 0.5 * G_ACC * run.last().t.powi(2), "the top fell by {fall} m");
    }
    assert!(runs[0].slump() > runs[1].slump(), "the weaker material slumps first");
}

/// The resolution error of the slump on 3 rings: at least its change from 3 to 4 rings (measured
/// +0.025 at `x = 0.2`, +0.019 at `x = 0.4`; +0.034 and +0.019 under the alpha shape alone),
/// rounded up. The band is widened by it for the coarse cylinder.
const RESOLUTION: f64 = 0.035;

/// Both materials to arrest on 3 and 4 rings (measured in the module doc; each mesh's two runs in
/// parallel, 4 min in all at `nice -n 10` on 2 shared cores, 13 min at a load of 12): the
/// arrested slump within the band of the relation (module doc), on 3 rings widened by
/// [`RESOLUTION`], on 4 rings by the slump's own change from 3 to 4 rings (the two meshes'
/// estimate of the finer one's discretisation error; the slump must grow with the resolution, as
/// the coarse cylinder resists the flow more). A slump outside is a model that does not arrest on
/// the curve (doubling the yield stress lowers `s'` by 0.24 to 0.25 here, five times the band).
/// `cargo test -p strata-tests --test slump_3d arrest -- --ignored --nocapture`.
#[test]
#[ignore = "runs to arrest on 3 and 4 rings, 4 to 13 min: cargo test -p strata-tests --test slump_3d arrest -- --ignored --nocapture"]
fn slumps_arrest_on_the_pashias_curve() {
    let mut slumps = Vec::new();
    for rings in [3, 4] {
        for (run, x) in both(rings, 2.0, true).iter().zip(VON_MISES_X) {
            let (published, von_mises) = pashias_band(tau_prime(x));
            run.print(&format!("x = {x}, {rings} rings"));
            eprintln!("  Pashias s' = {published:.4} as published, {von_mises:.4} in the von Mises reading");
            run.check(RADIUS / rings as f64);
            assert!(run.arrest.is_some(), "the slump arrests before t = 2 s");
            slumps.push(run.slump());
        }
    }
    eprintln!("slumps (x = 0.2, 0.4) on 3 rings {:?}, on 4 rings {:?}", &slumps[..2], &slumps[2..]);
    for (k, x) in VON_MISES_X.into_iter().enumerate() {
        let (published, von_mises) = pashias_band(tau_prime(x));
        let (coarse, fine) = (slumps[k], slumps[2 + k]);
        assert!(fine > coarse, "x = {x}: the slump falls from {coarse} on 3 rings to {fine} on 4");
        for (rings, s, widening) in [(3, coarse, RESOLUTION), (4, fine, fine - coarse)] {
            assert!(
                s > published.min(von_mises) - widening && s < published.max(von_mises) + widening,
                "x = {x}, {rings} rings: slump {s}, Pashias {published} / {von_mises} (widened by {widening})"
            );
        }
    }
}

/// The example scene (examples/05_slump_3d/scene.toml: the coarse cylinder of `x = 0.2`, built
/// as `strata run` builds it, with its default `faer_ldlt` solver) arrests within the band of the
/// relation widened by [`RESOLUTION`], as the test's model does. Measured: arrest at 0.240 s,
/// `s' = 0.4048` at 0.4 s (the test's model the same to four digits), the remeshes' volume change
/// at most 1.06e-3, no particle in the plate; 12 s in the test profile (43 s before the remesh's
/// speed-ups of docs/performance.md).
#[test]
#[ignore = "about a minute or two: cargo test -p strata-tests --test slump_3d example -- --ignored --nocapture"]
fn example_scene_slumps_on_the_pashias_curve() {
    let (sim, control) = strata_tests::scene_simulation("../examples/05_slump_3d/scene.toml", &[]);
    let run = run(sim, control.dt, control.end_time, false);
    run.print("examples/05_slump_3d");
    run.check(RADIUS / 3.0);
    let (published, von_mises) = pashias_band(tau_prime(VON_MISES_X[0]));
    eprintln!("  Pashias s' = {published:.4} as published, {von_mises:.4} in the von Mises reading");
    let s = run.slump();
    assert!(run.arrest.is_some(), "the slump arrests before the scene's end");
    assert!(s > published.min(von_mises) - RESOLUTION && s < published.max(von_mises) + RESOLUTION, "slump {s}");
}
