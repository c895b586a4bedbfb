//! Tying non-matching meshes through the engine (numerics §11): two bodies meshed independently,
//! the lower one's `top` the source surface and the upper one's `bottom` the target, joined by the
//! `transmission_matrix` plugin (or `merge_coincident`) and the engine's condensation `T̂ᵀ K T̂`.

use nalgebra::{Matrix3, Vector3};
use strata::engine::{NewtonSettings, Plugins, RunControl, Simulation, run};
use strata::mesh::{Mesh, box_mesh, rectangle_mesh};
use strata::model::{Amplitude, Model, Prescribed};
use strata::plugin::Tying;
use strata_builtin::log_strain_elastic::LogStrainElastic;
use strata_builtin::quasi_static::QuasiStatic;
use strata_builtin::tying::merge_coincident::MergeCoincident;
use strata_builtin::tying::transmission_matrix::{Multiplier, TransmissionMatrix};
use strata_tests::{elastic, homogeneous_cauchy, prescribe_field};

const LAW: LogStrainElastic = LogStrainElastic { bulk_modulus: 3.0e4, shear_modulus: 1.0e4, density: 2000.0 };
/// Stiff enough that the stack under gravity is in the small-strain regime (`ρ g H / M` = 4.5e-3).
const STIFF: LogStrainElastic = LogStrainElastic { bulk_modulus: 3.0e6, shear_modulus: 1.0e6, density: 2000.0 };

/// Two blocks `[0,1]^(d-1) × [0,½]` (divisions `lower`) and `[0,1]^(d-1) × [½,1]` (`upper`,
/// shifted along the interface by `offset`, so the interface is partly uncovered when
/// `offset ≠ 0`); the upper body's names carry the prefix `upper.`.
fn two_blocks(dim: usize, lower: usize, upper: usize, offset: f64) -> Mesh {
    let block = |n: usize, z0: f64, shift: f64| {
        if dim == 2 {
            rectangle_mesh([shift, z0], [1.0, 0.5], [n, n.div_ceil(2)])
        } else {
            box_mesh([shift, 0.0, z0], [1.0, 1.0, 0.5], [n, n, n.div_ceil(2)])
        }
    };
    let mut mesh = block(lower, 0.0, 0.0);
    mesh.append(&block(upper, 0.5, offset), "upper.").unwrap();
    mesh
}

fn transmission(multiplier: Multiplier) -> Box<dyn Tying> {
    Box::new(TransmissionMatrix {
        target: "upper.bottom".into(),
        source: "top".into(),
        gauss_points: 0,
        penetration_tolerance: 0.01,
        tie_pressure: false,
        multiplier,
    })
}

fn simulation(model: Model, tying: Option<Box<dyn Tying>>) -> Simulation {
    let tying = tying.into_iter().collect();
    let plugins = Plugins {
        integrator: Box::new(QuasiStatic),
        linear_solver: Box::new(strata::solver::FaerLdlt::new()),
        bodies: Vec::new(),
        tying,
    };
    Simulation::new(model, plugins, NewtonSettings::default()).expect("valid model")
}

/// Nodes of the named sets, without those of `except`.
fn nodes_of(mesh: &Mesh, sets: &[&str], except: &str) -> Vec<usize> {
    let skip = mesh.named_nodes(except).unwrap_or_default();
    let mut nodes: Vec<usize> = sets.iter().flat_map(|s| mesh.named_nodes(s).unwrap()).collect();
    nodes.retain(|n| !skip.contains(n));
    nodes.sort_unstable();
    nodes.dedup();
    nodes
}

/// Patch test across the interface: a homogeneous finite deformation prescribed on the outer
/// boundary of both bodies (the target nodes are free and tied) is reproduced everywhere, and
/// every stress point of both bodies carries the closed-form stress, to round-off (1e-9 relative,
/// as the single-body patch test: Newton stops at 1e-8 of the step and converges quadratically).
/// Target:source element size ratios 1:1, 1:2, 1:4 (nested) and 4:5, 4:6, 4:7 (non-nested: the
/// target nodes offset from the source nodes along the interface) in 2D; 1:1 and 1:2 in 3D. The
/// dual multiplier reproduces linear fields exactly at every tied node; in 2D the target segments
/// are integrated piece by piece between the source nodes (segment-based integration), so the force
/// transfer is exact for non-nested meshes too (without it the 4:6 case was 7.5e-3 off); in 3D the
/// Gauss-point rule is exact only for nested meshes, which are the 3D cases here. Not exact, and
/// left out: a target coarser than the source (2:1 deviates by 0.36 although `T` reproduces linear
/// fields and the mortar moments are exact: the rim (crosspoint) target nodes, whose dual rows reach
/// several source nodes, carry the side reactions of the target body into the source surface;
/// prescribing them instead breaks the moment balance of their neighbours — the mortar crosspoint
/// problem, which needs a modified multiplier at the rim: open), and a shifted block that
/// overhangs the source (then the uniform stress is not a solution: the overhang is
/// traction-free). The paper's standard
/// (lumped) multiplier reproduces linear fields only at interior nodes of uniform meshes, so it is
/// checked in the stack test below instead.
#[test]
fn patch_test_passes_through_nonmatching_interfaces() {
    for dim in [2, 3] {
        let ratios: &[(usize, usize, f64)] = if dim == 2 {
            &[(4, 4, 0.0), (4, 8, 0.0), (2, 8, 0.0), (4, 6, 0.0), (4, 5, 0.0), (4, 7, 0.0)]
        } else {
            &[(2, 2, 0.0), (2, 4, 0.0)]
        };
        for &(lower, upper, offset) in ratios {
            let mesh = two_blocks(dim, lower, upper, offset);
            let mut gradient = Matrix3::new(0.10, 0.05, 0.02, -0.03, 0.08, 0.04, 0.01, -0.02, -0.06);
            if dim == 2 {
                for i in 0..3 {
                    gradient[(2, i)] = 0.0;
                    gradient[(i, 2)] = 0.0;
                }
            }
            let sides: Vec<&str> = if dim == 2 {
                vec!["bottom", "left", "right", "upper.top", "upper.left", "upper.right"]
            } else {
                vec![
                    "bottom",
                    "left",
                    "right",
                    "front",
                    "back",
                    "upper.top",
                    "upper.left",
                    "upper.right",
                    "upper.front",
                    "upper.back",
                ]
            };
            let outer = nodes_of(&mesh, &sides, "upper.bottom");
            let mut model = Model::new(mesh, elastic(LAW.bulk_modulus, LAW.shear_modulus, LAW.density));
            prescribe_field(&mut model, &outer, move |t, x| gradient * x * t);
            let mut sim = simulation(model, Some(transmission(Multiplier::Dual)));
            run(&mut sim, RunControl { end_time: 1.0, dt: 0.5 }, &mut ()).unwrap();
            assert!(sim.counters.tied_dofs > 0, "{dim}D {lower}:{upper}: nothing tied");
            let expected = homogeneous_cauchy(&LAW, &(Matrix3::identity() + gradient));
            let worst = sim
                .stress_point_cauchy_stress()
                .iter()
                .map(|s| (s - expected).norm() / expected.norm())
                .fold(0.0, f64::max);
            assert!(worst < 1e-9, "{dim}D {lower}:{upper}: stress deviates by {worst:e}");
            for (n, x) in sim.initial_positions.iter().enumerate() {
                let exact: Vector3<f64> = gradient * x;
                assert!((sim.displacement[n] - exact).norm() < 1e-9, "{dim}D {lower}:{upper}: node {n}");
            }
        }
    }
}

/// Uniaxial strain under gravity (rollers on every side and on the base): the vertical stress is
/// `σ_yy = -ρ g (H - y)` and the interface carries the weight of the upper block. Tied stack
/// against the closed form (small-strain limit: `ρ g H/M` = 4.5e-3 of strain; 5 % of the top
/// settlement, the discretisation error of these coarse meshes), against the same stack meshed as
/// one body (2 %), the nodal tractions within 5 %, the resultant to round-off, against the same stack meshed as one body, and the
/// Newton iterations per step with tying equal those without.
#[test]
fn tied_stack_under_gravity_matches_one_body() {
    let g = 9.81;
    for dim in [2, 3] {
        let up = dim - 1;
        let configure = |mesh: Mesh| {
            let mut model = Model::new(mesh, elastic(STIFF.bulk_modulus, STIFF.shear_modulus, STIFF.density));
            let zero = || Prescribed::Displacement { value: 0.0, amplitude: Amplitude::constant() };
            let mut gravity = Vector3::zeros();
            gravity[up] = -g;
            model.gravity = Some(gravity);
            // Rollers: the base holds the vertical component, the sides of both bodies the
            // normal one; the interface and the top are free.
            let names: Vec<String> = model.mesh.facet_sets.keys().cloned().collect();
            for name in names {
                let side = name.trim_start_matches("upper.");
                let component = match side {
                    "bottom" if name == "bottom" => up,
                    "left" | "right" => 0,
                    "front" | "back" => 1,
                    _ => continue,
                };
                model.prescribe(&name, component, zero()).unwrap();
            }
            model
        };
        let single = if dim == 2 {
            rectangle_mesh([0.0; 2], [1.0, 1.0], [4, 4])
        } else {
            box_mesh([0.0; 3], [1.0; 3], [4, 4, 4])
        };
        let mut one_body = simulation(configure(single), None);
        run(&mut one_body, RunControl { end_time: 1.0, dt: 0.5 }, &mut ()).unwrap();
        for (lower, upper) in if dim == 2 { vec![(4, 4), (4, 8), (4, 16), (8, 4)] } else { vec![(4, 4), (4, 8)] } {
            for multiplier in [Multiplier::Standard, Multiplier::Dual] {
                let mut tied =
                    simulation(configure(two_blocks(dim, lower, upper, 0.0)), Some(transmission(multiplier)));
                run(&mut tied, RunControl { end_time: 1.0, dt: 0.5 }, &mut ()).unwrap();
                let case = format!("{dim}D {lower}:{upper} {multiplier:?}");
                let m = STIFF.bulk_modulus + 4.0 / 3.0 * STIFF.shear_modulus;
                let rho_g = STIFF.density * g;
                // Small-strain uniaxial strain: u_y(y) = -ρ g (H y - y²/2)/M.
                let exact = |y: f64| -rho_g * (y - 0.5 * y * y) / m;
                let top = -rho_g * 0.5 / m;
                // 5 %: the pressure stabilisation's O(h²) consistency error on these coarse meshes
                // (the one-body mesh itself is 3 % off at y = 1/4).
                for (x, u) in tied.initial_positions.iter().zip(&tied.displacement) {
                    assert!((u[up] - exact(x[up])).abs() < 0.05 * top.abs(), "{case}: u({x:?}) = {}", u[up]);
                }
                // The one-body run at the same heights (1 % of the top settlement).
                let at = |sim: &Simulation, y: f64| {
                    sim.initial_positions
                        .iter()
                        .zip(&sim.displacement)
                        .filter(|(x, _)| (x[up] - y).abs() < 1e-12)
                        .map(|(_, u)| u[up])
                        .sum::<f64>()
                        / sim.initial_positions.iter().filter(|x| (x[up] - y).abs() < 1e-12).count() as f64
                };
                for y in [0.5, 1.0] {
                    assert!(
                        (at(&tied, y) - at(&one_body, y)).abs() < 0.02 * top.abs(),
                        "{case}: y = {y}: {} vs {}",
                        at(&tied, y),
                        at(&one_body, y)
                    );
                }
                // Interface traction: σ_yy at the interface = -ρ g · ½ (compression, t·n < 0 with
                // the target's outward normal pointing down), and the resultant equals the weight
                // of the upper block.
                let tractions = tied.interface_tractions();
                assert!(!tractions.is_empty(), "{case}: no interface tractions");
                let resultant: f64 = tractions.iter().map(|t| t.traction[up] * t.area).sum();
                let weight = rho_g * 0.5;
                assert!((resultant - weight).abs() < 1e-6 * weight, "{case}: resultant {resultant} vs weight {weight}");
                for t in &tractions {
                    assert!(
                        (t.normal_traction + weight).abs() < 0.05 * weight,
                        "{case}: t_n = {} at node {}",
                        t.normal_traction,
                        t.node
                    );
                }
                assert_eq!(
                    tied.counters.max_newton_iterations, one_body.counters.max_newton_iterations,
                    "{case}: Newton iterations with tying differ"
                );
            }
        }
    }
}

/// Merging coincident nodes of matching meshes is the same as one body: equal displacements to
/// round-off (1e-9 of the settlement).
#[test]
fn merge_coincident_on_matching_meshes_equals_one_body() {
    let g = 9.81;
    let build = |mesh: Mesh, tying: Option<Box<dyn Tying>>| {
        let mut model = Model::new(mesh, elastic(LAW.bulk_modulus, LAW.shear_modulus, LAW.density));
        model.gravity = Some(Vector3::new(0.0, -g, 0.0));
        model.fix("bottom").unwrap();
        let mut sim = simulation(model, tying);
        run(&mut sim, RunControl { end_time: 1.0, dt: 1.0 }, &mut ()).unwrap();
        sim
    };
    let one = build(rectangle_mesh([0.0; 2], [1.0, 1.0], [4, 4]), None);
    let merge = MergeCoincident {
        target: "upper.bottom".into(),
        source: "top".into(),
        tolerance: 1e-6,
        penetration_tolerance: 0.01,
        tie_pressure: true,
    };
    let tied = build(two_blocks(2, 4, 4, 0.0), Some(Box::new(merge)));
    let scale = one.displacement.iter().map(|u| u.norm()).fold(0.0, f64::max);
    for (x, u) in tied.initial_positions.iter().zip(&tied.displacement) {
        let k = one.initial_positions.iter().position(|y| (y - x).norm() < 1e-12).unwrap();
        assert!((u - one.displacement[k]).norm() < 1e-9 * scale, "node at {x:?}");
    }
}

/// Both tying plugins from a scene, in 2D and 3D (`[[mesh.bodies]]` + `[tying]`): the VTU point
/// fields carry the contact traction, whose resultant over the interface (`Σ t_a D_aa`, from the
/// written `contact_traction` and the lumped areas) is the weight of the upper block to 1e-6.
#[test]
fn scenes_tie_bodies_and_write_contact_tractions() {
    for (dim, plugin) in
        [(2, "transmission_matrix"), (3, "transmission_matrix"), (2, "merge_coincident"), (3, "merge_coincident")]
    {
        let (generator, size, lower, upper, origin, gravity) = if dim == 2 {
            ("rectangle", "[1.0, 0.5]", "[4, 2]", "[6, 3]", "[0.0, 0.5]", "[0.0, -9.81]")
        } else {
            ("box", "[1.0, 1.0, 0.5]", "[2, 2, 1]", "[3, 3, 2]", "[0.0, 0.0, 0.5]", "[0.0, 0.0, -9.81]")
        };
        let text = format!(
            r#"
[mesh]
generator = "{generator}"
size = {size}
divisions = {lower}
[[mesh.bodies]]
prefix = "layer."
generator = "{generator}"
origin = {origin}
size = {size}
divisions = {upper}
[materials.m]
law = "log_strain_elastic"
blocks = ["domain", "layer.domain"]
parameters = {{ bulk_modulus = 3.0e6, shear_modulus = 1.0e6, density = 2000.0 }}
[effects]
gravity = true
tying = true
[gravity]
acceleration = {gravity}
[tying]
plugin = "{plugin}"
parameters = {{ target = "layer.bottom", source = "top" }}
[[boundary]]
set = "bottom"
type = "fixed"
[time]
end = 1.0
dt = 1.0
"#
        );
        let scene = strata::scene::parse_scene(&text, "inline.toml", &[]).unwrap();
        let built =
            strata::scene::build(&scene, "inline.toml", std::path::Path::new("."), &strata_builtin::builtin_registry())
                .unwrap_or_else(|e| panic!("{dim}D {plugin}: {e}"));
        let mut sim = Simulation::new(built.model, built.plugins, built.settings).unwrap();
        run(&mut sim, built.control, &mut ()).unwrap();
        let fields = strata::output::step_fields(&sim);
        let traction = &fields.point.iter().find(|f| f.0 == "contact_traction").expect("contact_traction written").2;
        assert!(fields.point.iter().any(|f| f.0 == "contact_normal_traction"));
        let up = dim - 1;
        let resultant: f64 = sim.interface_tractions().iter().map(|t| traction[3 * t.node + up] * t.area).sum();
        let weight = 2000.0 * 9.81 * 0.5 * 1.0;
        assert!(
            (resultant - weight).abs() < 1e-6 * weight,
            "{dim}D {plugin}: resultant {resultant} vs weight {weight}"
        );
    }
}
