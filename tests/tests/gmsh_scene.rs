//! Gmsh import end to end: scenes on the committed Gmsh meshes (`tests/data/*.msh`, made with
//! Gmsh 4.15) with physical groups as block and boundary names. Checked against the closed form
//! of a uniaxial-strain settlement: with rollers on every side and the base, self-weight gives
//! `u_top = -ρ g H² / (2M)`, `M = K + 4G/3`, independent of the mesh (linear elements are nodally
//! exact for this 1D field up to the stabilisation's O(h²) term).

use std::path::Path;
use strata::engine::{Simulation, run};
use strata::scene::{build, parse_scene};

fn settle(mesh_file: &str, dim: usize) -> (Simulation, f64) {
    let up = if dim == 2 { "y" } else { "z" };
    let g = if dim == 2 { "[0.0, -9.81]" } else { "[0.0, 0.0, -9.81]" };
    let supports = if dim == 2 {
        format!(
            r#"
[[boundary]]
set = "bottom"
type = "roller"
components = ["{up}"]
[[boundary]]
set = "left"
type = "roller"
[[boundary]]
set = "right"
type = "roller"
"#
        )
    } else {
        "[[boundary]]\nset = \"bottom\"\ntype = \"fixed\"\n".to_string()
    };
    let text = format!(
        r#"
[mesh]
generator = "gmsh"
file = "{mesh_file}"
[materials.concrete]
law = "log_strain_elastic"
blocks = ["concrete"]
[materials.concrete.parameters]
bulk_modulus = 2.0e9
shear_modulus = 1.0e9
density = 2000.0
[effects]
gravity = true
[gravity]
acceleration = {g}
{supports}
[time]
end = 1.0
dt = 1.0
"#
    );
    let scene = parse_scene(&text, "inline.toml", &[]).unwrap();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    let built = build(&scene, "inline.toml", &dir, &strata_builtin::builtin_registry()).unwrap();
    let mut sim = Simulation::new(built.model, built.plugins, built.settings).unwrap();
    run(&mut sim, built.control, &mut ()).unwrap();
    let height = sim.initial_positions.iter().map(|x| x[dim - 1]).fold(f64::NEG_INFINITY, f64::max);
    (sim, height)
}

#[test]
fn gmsh_square_settles_like_the_closed_form() {
    let (sim, h) = settle("square.msh", 2);
    let m = 2.0e9 + 4.0 * 1.0e9 / 3.0;
    let exact = -2000.0 * 9.81 * h * h / (2.0 * m);
    for (x, u) in sim.initial_positions.iter().zip(&sim.displacement) {
        if (x.y - h).abs() < 1e-12 {
            // 2 %: the stabilisation's O(h²) perturbation on this coarse unstructured mesh.
            assert!((u.y - exact).abs() < 0.02 * exact.abs(), "top node at {x}: {} vs {exact}", u.y);
        }
    }
}

/// The cube's physical groups name only its base and top, so it is clamped at the base and
/// laterally free: the check is that the Gmsh blocks and facet sets are wired to the model (the
/// run converges, the top settles, the base does not move).
#[test]
fn gmsh_cube_runs_with_physical_groups() {
    let (sim, h) = settle("cube.msh", 3);
    let mut top = Vec::new();
    for (x, u) in sim.initial_positions.iter().zip(&sim.displacement) {
        if x.z.abs() < 1e-12 {
            assert!(u.norm() == 0.0, "base node moved");
        }
        if (x.z - h).abs() < 1e-12 {
            top.push(u.z);
        }
    }
    assert!(!top.is_empty() && top.iter().all(|&u| u < 0.0), "top settles: {top:?}");
}
