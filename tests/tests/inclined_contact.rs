//! Obstacles beyond axis-aligned boxes (model/obstacle.rs, engine/contact.rs,
//! engine/contact_holds.rs): planes of any orientation and cylinders, whose frictionless contacts
//! are affine rows of the condensation instead of Dirichlet conditions.
//!
//! 1. **Slide down a frictionless incline** (2D, α-Bossak): the only forces along the incline are
//!    gravity's, so the centre of mass of an elastic block released on it moves down the slope
//!    by exactly what the α-Bossak recursion gives a point under the constant acceleration
//!    `g sin θ` (independent of the block's vibration: internal forces sum to zero, the lumped
//!    masses are constant and the contact forces are normal); its normal force averages
//!    `m g cos θ`; no node enters the incline.
//! 2. **Rotation invariance** (3D, quasi-static): a column on a frictionless bed between four
//!    frictionless walls (uniaxial strain) gives the same pressures whether the walls are
//!    axis-aligned boxes (Dirichlet conditions) or planes turned about the vertical (affine rows;
//!    the column's vertical edges touch two inclined planes, its bottom corners three faces).
//! 3. **Faces that move** with a path carry their contacts: a block in a turned corner pushed up
//!    the slope ends translated, with the fixed corner's pressures.
//! 4. **A column in a frictionless tube** (3D, quasi-static, a cylinder with `inner_radius`): the
//!    bed carries the whole weight, and the interior pressure is that of uniaxial strain (the
//!    lateral earth pressure at rest).
//! 5. **A symmetry plane** holds the material that pulls away from it (bilateral), where a
//!    frictionless plane releases it.

use nalgebra::{Rotation3, Vector3};
use std::sync::Arc;
use strata::engine::Simulation;
use strata::mesh::{box_mesh, rectangle_mesh};
use strata::model::{ContactKind, Model, RigidObstacle, Shape};
use strata::process::polyline;
use strata_tests::{dynamic, elastic, quasi_static};

const K: f64 = 1.0e6;
const G: f64 = 4.0e5;
const RHO: f64 = 2000.0;
const G_ACC: f64 = 9.81;

/// The obstacle of a half-space behind the plane through `point` with unit normal `normal`.
fn plane(name: &str, point: Vector3<f64>, normal: Vector3<f64>, contact: ContactKind) -> RigidObstacle {
    RigidObstacle::fixed_shape(name, Shape::HalfSpace { point, normal }, contact)
}

/// Total mass and the centres of mass of the initial and the current configuration (after a
/// step: the lumped masses are those of the stress points' geometry).
fn centre_of_mass(sim: &Simulation) -> (f64, Vector3<f64>, Vector3<f64>) {
    let mass = sim.lumped_mass();
    let total: f64 = mass.iter().sum();
    let centre = |x: &[Vector3<f64>]| x.iter().zip(&mass).map(|(x, m)| x * *m).sum::<Vector3<f64>>() / total;
    (total, centre(&sim.initial_positions), centre(&sim.model.mesh.nodes))
}

/// Test 1 (module docs). The block `1 m × 0.5 m` (8 × 4 cells) lies on the plane through the
/// origin rising at `θ = 25°`, turned so that its bottom is on the plane; 60 steps of 10 ms with
/// α = −0.1.
///
/// **The recursion** of a point with `a_int = (1 − α) a_{n+1} + α a_n = A`, `A = g sin θ`, from
/// rest with `a_0 = 0` (the engine's start): `u_{n+1} = u_n + Δt v_n + Δt² ((½ − β) a_n + β
/// a_{n+1})`, `v_{n+1} = v_n + Δt ((1 − γ) a_n + γ a_{n+1})`, `β = (1 − α)²/4`, `γ = ½ − α`.
/// Tolerance 1e-6 of the slide: the Newton tolerance (relative 1e-8 of the residual, absolute
/// floors) leaves the momentum balance of each step unbalanced by far less (measured: 5.6e-16 m
/// of 0.734 m). The normal force oscillates with the block's vibration about `m g cos θ`; its
/// mean over the last 40 steps is checked within 2 % (the vibration's amplitude decays under
/// α-Bossak's damping; measured: 0.21 % low).
#[test]
fn a_block_slides_down_a_frictionless_incline_as_the_recursion_says() {
    let theta = 25f64.to_radians();
    let (dt, steps, alpha) = (0.01, 60, -0.1);
    let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), theta);
    let mut mesh = rectangle_mesh([0.0, 0.0], [1.0, 0.5], [8, 4]);
    mesh.nodes.iter_mut().for_each(|x| *x = turn * *x);
    let mut model = Model::new(mesh, elastic(K, G, RHO));
    model.gravity = Some(Vector3::new(0.0, -G_ACC, 0.0));
    let normal = Vector3::new(-theta.sin(), theta.cos(), 0.0);
    let down = Vector3::new(-theta.cos(), -theta.sin(), 0.0);
    model.process.obstacles.push(plane("incline", Vector3::zeros(), normal, ContactKind::Frictionless));
    let mut sim = dynamic(model, alpha);
    let (beta, gamma) = ((1.0 - alpha) * (1.0 - alpha) / 4.0, 0.5 - alpha);
    let accel = G_ACC * theta.sin();
    let (mut u, mut v, mut a) = (0.0f64, 0.0f64, 0.0f64);
    let (mut worst, mut normal_forces) = (0.0f64, Vec::new());
    for step in 0..steps {
        sim.advance(dt).unwrap_or_else(|e| panic!("step {step}: {e}"));
        let a_next = (accel - alpha * a) / (1.0 - alpha);
        u += dt * v + dt * dt * ((0.5 - beta) * a + beta * a_next);
        v += dt * ((1.0 - gamma) * a + gamma * a_next);
        a = a_next;
        let (_, start, now) = centre_of_mass(&sim);
        let slide = (now - start).dot(&down);
        worst = worst.max((slide - u).abs());
        normal_forces.push(sim.obstacle_forces()[0].dot(&normal));
        let deepest = sim.model.mesh.nodes.iter().map(|x| -normal.dot(x)).fold(f64::NEG_INFINITY, f64::max);
        assert!(deepest < 1e-3 * 0.125, "step {step}: a node is {deepest} m inside the incline");
    }
    let mean = normal_forces[20..].iter().sum::<f64>() / (steps - 20) as f64;
    let weight = centre_of_mass(&sim).0 * G_ACC * theta.cos();
    eprintln!(
        "slide after {steps} steps: recursion {u:.6} m (closed form ½ g sin θ t² = {:.6} m), largest difference \
         {worst:.3e} m; mean normal force {mean:.2} N/m vs m g cos θ = {weight:.2} N/m",
        0.5 * accel * (dt * steps as f64).powi(2)
    );
    assert!(worst < 1e-6 * u, "the centre of mass is {worst} m off the recursion's {u} m");
    assert!((mean / weight - 1.0).abs() < 0.02, "mean normal force {mean} N/m, weight's part {weight} N/m");
}

/// The column of test 2: `0.2 × 0.2 × 0.4 m`, 2 × 2 × 4 cubes of six tetrahedra, turned about
/// the vertical by `phi`, on the frictionless bed `z ≤ 0`, between four frictionless walls —
/// boxes for `phi = 0`, planes otherwise — after one quasi-static step under gravity.
fn walled_column(phi: f64) -> Simulation {
    let (w, h) = (0.2, 0.4);
    let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), phi);
    let mut mesh = box_mesh([0.0; 3], [w, w, h], [2, 2, 4]);
    mesh.nodes.iter_mut().for_each(|x| *x = turn * *x);
    let mut model = Model::new(mesh, elastic(K, G, RHO));
    model.gravity = Some(Vector3::new(0.0, 0.0, -G_ACC));
    let frictionless = ContactKind::Frictionless;
    let bed = RigidObstacle::fixed("bed", Vector3::new(-1.0, -1.0, -1.0), Vector3::new(1.0, 1.0, 0.0), frictionless);
    model.process.obstacles.push(bed);
    let (ex, ey) = (turn * Vector3::x(), turn * Vector3::y());
    let walls = [
        ("left", Vector3::zeros(), ex),
        ("right", ex * w, -ex),
        ("front", Vector3::zeros(), ey),
        ("back", ey * w, -ey),
    ];
    for (name, point, normal) in walls {
        let wall = if phi == 0.0 {
            // The same plane as the face of a box 1 m thick behind it.
            let axis = normal.iamax();
            let (mut lower, mut upper) = (Vector3::repeat(-1.0), Vector3::repeat(2.0));
            let behind = point[axis] - normal[axis];
            (lower[axis], upper[axis]) = (point[axis].min(behind), point[axis].max(behind));
            RigidObstacle::fixed(name, lower, upper, frictionless)
        } else {
            plane(name, point, normal, frictionless)
        };
        model.process.obstacles.push(wall);
    }
    let mut sim = quasi_static(model);
    sim.advance(1.0).expect("the column under gravity converges");
    sim
}

/// Test 2 (module docs), turned by 30° and by 45° (where both walls of an edge have normals of
/// equal components). Pressures node by node within 1e-7 of `ρ g H` (the Newton tolerance
/// between two solves of the same equations written in two frames; measured: 2.7e-10 Pa and
/// 4.0e-10 Pa of 7848 Pa), the
/// bed's force equal to the weight within 1e-9 (the walls are frictionless and their forces
/// horizontal by construction, `λ n`, so equilibrium leaves the weight to the bed).
#[test]
fn a_walled_column_is_the_same_in_turned_frames() {
    let reference = walled_column(0.0);
    let weight = centre_of_mass(&reference).0 * G_ACC;
    let scale = RHO * G_ACC * 0.4;
    for degrees in [30.0f64, 45.0] {
        let turned = walled_column(degrees.to_radians());
        let worst = reference.pressure.iter().zip(&turned.pressure).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        eprintln!("column turned by {degrees}°: largest pressure difference {worst:.3e} Pa (ρ g H = {scale:.1} Pa)");
        assert!(worst < 1e-7 * scale, "turned by {degrees}°: pressures differ by {worst} Pa");
        let bed = turned.obstacle_forces()[0];
        assert!((bed.z / weight - 1.0).abs() < 1e-9, "the bed carries {} N of {weight} N", bed.z);
    }
}

/// Test 4 (module docs). The column of radius `R = 0.1 m` and height `H = 0.4 m` (a box mesh of
/// 6 × 6 × 8 cubes mapped onto the disc by `(x, y) ↦ R (x √(1 − y²/2), y √(1 − x²/2))`, which
/// puts the square's edges on the circle) in the frictionless tube `r_i = R`, `r_o = 2R` on the
/// frictionless bed, one quasi-static step under gravity.
///
/// **Closed form.** Uniaxial strain (the tube holds `u_r = 0`, nothing holds `u_z` but the bed):
/// `σ_zz = −ρ g (H − z)`, `σ_rr = σ_θθ = K0 σ_zz` with `K0 = (K − 2G/3)/(K + 4G/3)`, the mean
/// stress `p = (1 + 2 K0)/3 σ_zz` (without the tube `σ_rr = 0` and `p = σ_zz/3`, half as much).
/// Checked at the nodes at least `H/4` from the bed and the top (the boundary layers of the
/// lumped gravity): within the discretisation error of the walled square column of test 2 at a
/// similar spacing, measured in the test, plus 1.1 % of `ρ g H` for the polygonal wall (24
/// segments: its perimeter is 1.1 % short of `2πR`). Measured: 2.15 % of `ρ g H` in the tube,
/// 4.01 % in the square column. Exactly (1e-9): the bed carries the weight (the tube's force is
/// radial by construction, so this is equilibrium); and no node leaves the bore by more than `s²/(2R)` of its sliding `s` along the wall
/// (measured: 2.09e-9 m for `s` = 2.0e-5 m, at the bound).
#[test]
fn a_column_in_a_frictionless_tube_is_in_uniaxial_strain() {
    let (r, h) = (0.1, 0.4);
    let mut mesh = box_mesh([-1.0, -1.0, 0.0], [2.0, 2.0, h], [6, 6, 8]);
    for x in mesh.nodes.iter_mut() {
        let (a, b) = (x.x, x.y);
        (x.x, x.y) = (r * a * (1.0 - b * b / 2.0).sqrt(), r * b * (1.0 - a * a / 2.0).sqrt());
    }
    let mut model = Model::new(mesh, elastic(K, G, RHO));
    model.gravity = Some(Vector3::new(0.0, 0.0, -G_ACC));
    let frictionless = ContactKind::Frictionless;
    let bed = RigidObstacle::fixed("bed", Vector3::new(-1.0, -1.0, -1.0), Vector3::new(1.0, 1.0, 0.0), frictionless);
    let tube = Shape::Cylinder {
        base: Vector3::new(0.0, 0.0, -0.1),
        axis: Vector3::z(),
        length: h + 0.2,
        inner_radius: r,
        outer_radius: 2.0 * r,
    };
    model.process.obstacles.extend([bed, RigidObstacle::fixed_shape("tube", tube, frictionless)]);
    let mut sim = quasi_static(model);
    sim.advance(1.0).expect("the column in the tube converges");
    let weight = centre_of_mass(&sim).0 * G_ACC;
    let forces = sim.obstacle_forces();
    eprintln!("tube: bed {:?} N, tube {:?} N, weight {weight:.3} N", forces[0], forces[1]);
    assert!((forces[0].z / weight - 1.0).abs() < 1e-9, "the bed carries {} N of {weight} N", forces[0].z);
    // The tangent plane of the mantle holds a node that slides by `s` along it `s²/(2R)` off
    // the surface (engine/contact.rs): bounded by the largest sliding of a wall node.
    let (mut outside, mut sliding) = (f64::NEG_INFINITY, 0.0f64);
    for (x, x0) in sim.model.mesh.nodes.iter().zip(&sim.initial_positions) {
        outside = outside.max(x.x.hypot(x.y) - r);
        if (x0.x.hypot(x0.y) - r).abs() < 1e-12 {
            let radial = Vector3::new(x0.x, x0.y, 0.0) / r;
            let u = x - x0;
            sliding = sliding.max((Vector3::new(u.x, u.y, 0.0) - radial * radial.dot(&u)).norm());
        }
    }
    let bound = sliding * sliding / (2.0 * r);
    eprintln!(
        "tube: largest sliding along the wall {sliding:.3e} m, largest excursion {outside:.3e} m (bound {bound:.3e} m)"
    );
    assert!(outside <= bound * (1.0 + 1e-6) + 1e-15, "a node is {outside} m outside the bore");
    assert!(sim.obstacle_contact_counts()[1] >= 24 * 9, "every wall node touches the tube");
    let k0 = (K - 2.0 * G / 3.0) / (K + 4.0 * G / 3.0);
    let scale = RHO * G_ACC * h;
    let mut worst = 0.0f64;
    for (x0, p) in sim.initial_positions.iter().zip(&sim.pressure) {
        if x0.z < h / 4.0 || x0.z > 3.0 * h / 4.0 {
            continue;
        }
        let exact = -(1.0 + 2.0 * k0) / 3.0 * RHO * G_ACC * (h - x0.z);
        worst = worst.max((p - exact).abs());
    }
    let square = walled_column(0.0);
    let mut worst_square = 0.0f64;
    for (x0, p) in square.initial_positions.iter().zip(&square.pressure) {
        if x0.z < 0.1 || x0.z > 0.3 {
            continue;
        }
        worst_square = worst_square.max((p + (1.0 + 2.0 * k0) / 3.0 * RHO * G_ACC * (0.4 - x0.z)).abs());
    }
    eprintln!(
        "tube: largest interior |p − p_exact| = {worst:.3e} Pa = {:.2} % of ρ g H; walled square column {:.2} %",
        100.0 * worst / scale,
        100.0 * worst_square / scale
    );
    let bound = worst_square + 0.011 * scale;
    assert!(worst < bound, "the column in the tube is {worst} Pa off uniaxial strain (bound {bound} Pa)");
}

/// The block of test 1 in the corner between the incline and the frictionless wall normal to it
/// through the block's lower end (a 2D corner of two inclined faces: both components of the
/// corner node prescribed, the others on affine rows), quasi-static under gravity, after four
/// steps to `t = 1 s`; with `moving` both faces translate by 5 cm up the incline over that time
/// (the incline slides along itself, the wall pushes the block up the slope).
fn block_in_a_turned_corner(moving: bool) -> Simulation {
    let theta = 25f64.to_radians();
    let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), theta);
    let mut mesh = rectangle_mesh([0.0, 0.0], [1.0, 0.5], [8, 4]);
    mesh.nodes.iter_mut().for_each(|x| *x = turn * *x);
    let mut model = Model::new(mesh, elastic(K, G, RHO));
    model.gravity = Some(Vector3::new(0.0, -G_ACC, 0.0));
    let shift = turn * Vector3::x() * 0.05;
    let path = Arc::new(polyline(&[Vector3::zeros(), shift], shift.norm()).expect("a path"));
    for (name, normal) in [("incline", turn * Vector3::y()), ("wall", turn * Vector3::x())] {
        let mut face = plane(name, Vector3::zeros(), normal, ContactKind::Frictionless);
        if moving {
            face.motion = Some(path.clone());
        }
        model.process.obstacles.push(face);
    }
    let mut sim = quasi_static(model);
    for _ in 0..4 {
        sim.advance(0.25).expect("the block in the corner converges");
    }
    sim
}

/// Faces carried by a motion (`RigidObstacle::motion`, a scene's `moves_with_nozzle`) carry
/// their contacts with them: the block in the moving corner ends translated by the motion's
/// 5 cm up the slope with the pressures of the fixed corner (translation invariance; 1e-7 of
/// `ρ g H` and 1e-9 m, the Newton tolerance of two solves of the same equations; measured:
/// 3.2e-10 Pa and 5e-17 m), and the faces' forces are the same. In equilibrium the faces' forces
/// add up to the weight (1e-9): the corner node, held by both faces, gives its reaction once,
/// split between them along their normals.
#[test]
fn faces_moving_with_a_path_carry_the_block_along() {
    let (fixed, moved) = (block_in_a_turned_corner(false), block_in_a_turned_corner(true));
    let shift = Rotation3::from_axis_angle(&Vector3::z_axis(), 25f64.to_radians()) * Vector3::x() * 0.05;
    let dp = fixed.pressure.iter().zip(&moved.pressure).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let du =
        fixed.displacement.iter().zip(&moved.displacement).map(|(a, b)| (b - a - shift).norm()).fold(0.0, f64::max);
    eprintln!("moving corner: largest pressure difference {dp:.3e} Pa, displacement off the translation {du:.3e} m");
    assert!(dp < 1e-7 * RHO * G_ACC * 0.5, "pressures differ by {dp} Pa");
    assert!(du < 1e-9, "the moved block is {du} m off the fixed one translated");
    for (a, b) in fixed.obstacle_forces().iter().zip(moved.obstacle_forces()) {
        assert!((a - b).norm() < 1e-7 * a.norm(), "faces' forces {a:?} and {b:?}");
    }
    let weight = Vector3::new(0.0, centre_of_mass(&fixed).0 * G_ACC, 0.0);
    let total: Vector3<f64> = fixed.obstacle_forces().iter().sum();
    assert!((total - weight).norm() < 1e-9 * weight.norm(), "the faces carry {total:?}, the weight is {weight:?}");
}

/// A scene's `shape = "plane"` and `shape = "cylinder"` obstacles build into the shapes they
/// describe (the normal given at any length is normalised; a 2D cylinder is a disc along z) and
/// hold: the block on the sticking plane carries its weight into it (1e-9), the disc it does not
/// touch carries nothing.
#[test]
fn scene_planes_and_cylinders_build_and_hold() {
    let text = r#"
[mesh]
generator = "rectangle"
size = [1.0, 0.5]
divisions = [8, 4]
[materials.m]
law = "log_strain_elastic"
blocks = ["domain"]
parameters = { bulk_modulus = 1.0e6, shear_modulus = 4.0e5, density = 2000.0 }
[effects]
gravity = true
contact = true
[[obstacles]]
name = "bed"
shape = "plane"
point = [0.0, 0.0]
normal = [0.0, 2.0]
contact = "sticking"
[[obstacles]]
name = "post"
shape = "cylinder"
base = [2.0, 0.25]
radius = 0.1
inner_radius = 0.05
[time]
end = 1.0
dt = 1.0
"#;
    let scene = strata::scene::parse_scene(text, "inline.toml", &[]).expect("parses");
    let registry = strata_builtin::builtin_registry();
    let built = strata::scene::build(&scene, "inline.toml", std::path::Path::new("."), &registry).expect("builds");
    let obstacles = &built.model.process.obstacles;
    assert_eq!(obstacles[0].shape, Shape::HalfSpace { point: Vector3::zeros(), normal: Vector3::y() });
    assert_eq!(
        obstacles[1].shape,
        Shape::Cylinder {
            base: Vector3::new(2.0, 0.25, 0.0),
            axis: Vector3::z(),
            length: 1.0,
            inner_radius: 0.05,
            outer_radius: 0.1
        }
    );
    let mut sim = Simulation::new(built.model, built.plugins, built.settings).expect("valid model");
    sim.advance(1.0).expect("the block on the plane converges");
    let weight = centre_of_mass(&sim).0 * G_ACC;
    assert!((sim.obstacle_forces()[0].y / weight - 1.0).abs() < 1e-9, "bed force {:?}", sim.obstacle_forces()[0]);
    assert_eq!(sim.obstacle_contact_counts()[1], 0);
}

/// Test 5: a **symmetry plane** (`ContactKind::Symmetry`) is bilateral. The half `0 ≤ x ≤ a` of
/// a block stretched by a body force `ρ g` pointing away from its mirror plane (the whole block
/// `−a ≤ x ≤ a` under `±ρ g` pulled apart from the middle, quasi-static), with `ν = 0` (`K = 2G/3`)
/// and the bottom `y = 0` a symmetry plane too: uniaxial stress `σ_xx = ρ g (a − x)`, tension, so
/// the mirror plane pulls the material with the whole body force, `−ρ g a b` per unit depth, and
/// `u_x(x) = ρ g (a x − x²/2)/E`, `E = 2G`: the free end moves `ρ g a²/(2E)`, to the mixed
/// element's discretization error (measured 2.0e-3 on 8 × 4 cells, 6.8e-4 on 16 × 8; bound 5e-3)
/// and the finite strain `ε ≈ ρ g a / E` = 2.5e-4. The plane's force is the whole body force to
/// Newton's tolerance (equilibrium; bound 1e-6). In the frame turned by 30° (the planes then are
/// affine rows) the same holds. A
/// frictionless plane releases the material it pulls after the first step (`λ < 0`): the half
/// model would separate from its mirror plane.
#[test]
fn a_symmetry_plane_holds_the_material_that_pulls_away() {
    let (a, b, g) = (1.0, 0.5, 9.81);
    let shear = 4.0e7;
    let e = 2.0 * shear;
    for phi in [0.0f64, 30f64.to_radians()] {
        let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), phi);
        let half = |kind: ContactKind| {
            let mut mesh = rectangle_mesh([0.0, 0.0], [a, b], [8, 4]);
            mesh.nodes.iter_mut().for_each(|x| *x = turn * *x);
            let mut model = Model::new(mesh, elastic(2.0 * shear / 3.0, shear, RHO));
            model.gravity = Some(turn * Vector3::new(g, 0.0, 0.0));
            model.process.obstacles.push(plane("mirror", Vector3::zeros(), turn * Vector3::x(), kind));
            model.process.obstacles.push(plane("bottom", Vector3::zeros(), turn * Vector3::y(), ContactKind::Symmetry));
            quasi_static(model)
        };
        let mut sim = half(ContactKind::Symmetry);
        for step in 0..2 {
            sim.advance(0.5).unwrap_or_else(|err| panic!("φ = {phi}, step {step}: {err}"));
        }
        let force = turn.inverse() * sim.obstacle_forces()[0];
        let pull = -RHO * g * a * b;
        let end = ((0..sim.model.mesh.n_nodes()).filter(|&n| (turn.inverse() * sim.initial_positions[n]).x > a - 1e-9))
            .map(|n| (turn.inverse() * (sim.model.mesh.nodes[n] - sim.initial_positions[n])).x)
            .fold(0.0f64, f64::max);
        let exact = RHO * g * a * a / (2.0 * e);
        eprintln!(
            "φ = {:.0}°: mirror plane force {:.2} N/m (−ρ g a b = {pull:.2}), contacts {}, free end {end:.5e} m \
             (closed form {exact:.5e})",
            phi.to_degrees(),
            force.x,
            sim.obstacle_contact_counts()[0]
        );
        assert_eq!(sim.obstacle_contact_counts()[0], 5, "φ = {phi}: the 5 nodes of the mirror plane stay on it");
        assert!((force.x / pull - 1.0).abs() < 1e-6, "φ = {phi}: the plane pulls with {} N/m", force.x);
        assert!((end / exact - 1.0).abs() < 5e-3, "φ = {phi}: the free end moved {end} m, closed form {exact} m");
        let mut free = half(ContactKind::Frictionless);
        free.advance(0.5).expect("the first step holds on the plane");
        let second = free.advance(0.5);
        eprintln!(
            "φ = {:.0}°, frictionless mirror: second step {}, contacts {}",
            phi.to_degrees(),
            if second.is_ok() { "converged" } else { "failed" },
            free.obstacle_contact_counts()[0]
        );
        assert!(
            second.is_err() || free.obstacle_contact_counts()[0] == 0,
            "φ = {phi}: a frictionless plane releases the material it pulls"
        );
    }
}
