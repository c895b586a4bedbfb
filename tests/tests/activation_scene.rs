//! Element activation from scene files: the `stacked` (2D) and `swept` (3D) generators, the
//! `[activation]` table, the structure columns of `history.csv` and `structure_failure` in
//! `summary.json`, and the errors of inconsistent scenes.

use std::path::Path;
use strata::engine::{FailureKind, Mechanism, Simulation, run};
use strata::output::RunWriter;
use strata::scene::{build, parse_scene};

/// A 2D plane-strain cross-section of a straight wall printed at 1 cm/s along 0.5 m (a layer
/// every 50 s), 4 cm wide, 1 cm layers, constant modulus: the Greenhill height of
/// tests/tests/activation.rs scaled to this wall, `H_cr = (7.837 E' e² / (12 ρ g))^(1/3)`.
const WALL: &str = r#"
[mesh]
generator = "stacked"
[mesh.sweep]
section = "rectangle"
width = 0.04
height = 0.01
divisions = [6, 1]
path = "straight"
length = 0.5
speed = 0.01
layers = 40
[materials.wall]
law = "log_strain_elastic"
blocks = ["wall"]
parameters = { bulk_modulus = 583083.0, shear_modulus = 269115.0, density = 2000.0 }
[effects]
gravity = true
activation = true
[activation]
monitored_layers = 2
[[boundary]]
set = "bed"
type = "fixed"
[time]
end = 2000.0
dt = 50.0
"#;

fn built(text: &str) -> Result<strata::scene::BuiltScene, String> {
    let scene = parse_scene(text, "inline.toml", &[]).map_err(|e| e.to_string())?;
    build(&scene, "inline.toml", Path::new("."), &strata_builtin::builtin_registry()).map_err(|e| e.to_string())
}

/// The scene runs until the wall buckles, stops there without an error, and writes the failure
/// and the monitor columns. Expected: the first layer above `H_cr` (E = 699.7 kPa, ν = 0.3,
/// e = 4 cm: `H_cr` = 0.345 m) within the 3 % of the Greenhill test plus one layer (2.9 %).
#[test]
fn stacked_wall_scene_buckles_and_reports_it() {
    let b = built(WALL).expect("valid scene");
    let dir = std::env::temp_dir().join(format!("strata-activation-scene-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut writer = RunWriter::new(&dir, 0, b.probes, b.effects, b.plugin_names);
    let mut sim = Simulation::new(b.model, b.plugins, b.settings).expect("simulation");
    run(&mut sim, b.control, &mut writer).expect("a failure of the structure is not an error");
    let failure = sim.failure.clone().expect("the wall buckles");
    let (young, nu, e) = (699_700.0f64, 0.3f64, 0.04f64);
    let critical = (7.837 * young / (1.0 - nu * nu) * e * e / (12.0 * 2000.0 * 9.81)).cbrt();
    let height = failure.layers as f64 * 0.01;
    println!("{failure:?}: H = {height} m vs H_cr = {critical:.4} m");
    assert_eq!(failure.kind, FailureKind::LossOfStability);
    assert!(height - 0.01 <= 1.03 * critical && height >= 0.97 * critical);
    // The buckling mode of a heavy cantilever (Greenhill): sideways (x, across the 4 cm wall),
    // growing monotonically from the bed to the top. The Lanczos iteration converges to the
    // tolerance of engine/buckling_mode.rs; its eigenvalue is negative (the tangent has one
    // negative pivot beyond the pressure equations, checked below).
    let mode = failure.mode.as_ref().expect("a loss of stability comes with its mode");
    println!(
        "buckling mode: eigenvalue {:e} N/m after {} Lanczos steps (residual {:e}), {} (yielded share {}, \
         participation {})",
        mode.eigenvalue,
        mode.iterations,
        mode.residual,
        mode.mechanism.name(),
        mode.yielded_share,
        mode.participation
    );
    assert!(mode.eigenvalue < 0.0 && mode.residual < 1e-8, "{mode:?}");
    // An elastic law never yields: the mode is an elastic bifurcation, with no yielded share. The
    // whole wall sways: far more than the 1 % of the nodes below which a mode is local.
    assert_eq!((mode.mechanism, mode.yielded_share), (Mechanism::ElasticBuckling, 0.0), "{mode:?}");
    assert!(mode.participation > 0.1, "{mode:?}");
    let mesh = &sim.model.mesh;
    let mut active = vec![false; mesh.n_nodes()];
    mesh.cells.iter().for_each(|&n| active[n] = true);
    let mut by_height: Vec<(f64, f64, f64)> = (0..mesh.n_nodes())
        .filter(|&a| active[a])
        .map(|a| (mesh.nodes[a].y, mode.shape[a].x.abs(), mode.shape[a].y.abs()))
        .collect();
    by_height.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (top, bottom) = (by_height.last().expect("nodes"), by_height[0]);
    assert!(top.1 > 0.9 && top.2 < 0.2 * top.1, "the top moves sideways: {top:?}");
    assert_eq!(bottom.1, 0.0, "the bed holds the bottom row");
    let mut level_means: Vec<f64> = Vec::new();
    // Rows of nodes: the layer interfaces at multiples of 1 cm (the self-weight settles them by
    // far less than half a layer).
    for chunk in by_height.chunk_by(|a, b| (a.0 / 0.01).round() == (b.0 / 0.01).round()) {
        level_means.push(chunk.iter().map(|c| c.1).sum::<f64>() / chunk.len() as f64);
    }
    assert!(level_means.windows(2).all(|w| w[1] >= w[0]), "the sideways mode grows with height: {level_means:?}");
    // Layer k appears when the nozzle passes the middle of the wall: t = 50 k + 25 s.
    assert!((failure.time - 50.0 * (failure.layers as f64 - 1.0) - 25.0).abs() <= 50.0);

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).expect("summary")).expect("json");
    assert_eq!(summary["status"], "completed");
    assert_eq!(summary["structure_failure"]["kind"], "loss_of_stability");
    assert_eq!(summary["structure_failure"]["layers"], failure.layers);
    let history = std::fs::read_to_string(dir.join("history.csv")).expect("history");
    let header = history.lines().next().expect("header");
    assert!(header.ends_with(",layers,unstable_modes,yielded_layer_0,yielded_layer_1"), "{header}");
    let last = history.lines().last().expect("rows");
    let columns: Vec<&str> = last.split(',').collect();
    assert_eq!(columns[columns.len() - 4], failure.layers.to_string());
    assert_eq!(columns[columns.len() - 3], "1", "one unstable mode at the failure: {last}");
    // Layers not printed yet have no yielded fraction: an empty field, not 0 (a row with one layer).
    let one_layer =
        history.lines().skip(1).find(|row| row.split(',').rev().nth(3) == Some("1")).expect("a one-layer row");
    assert!(one_layer.ends_with(','), "yielded_layer_1 of an unprinted layer must be empty: {one_layer}");
    let fractions = summary["structure"]["yielded_fraction"].as_array().expect("yielded fractions");
    assert_eq!(fractions.len(), summary["structure"]["layers"].as_u64().expect("layers") as usize);
    let vtu = std::fs::read_dir(dir.join("steps"))
        .expect("steps")
        .filter_map(Result::ok)
        .map(|e| e.path())
        .max()
        .expect("a vtu");
    let bytes = std::fs::read(&vtu).expect("vtu");
    let name = b"Name=\"buckling_mode\"";
    assert!(bytes.windows(name.len()).any(|w| w == name), "the last VTU has the mode: {}", vtu.display());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A swept 3D wall builds: cells in every layer, activation times increasing along the path.
#[test]
fn swept_scene_builds_a_layered_structure() {
    let text = WALL
        .replace("generator = \"stacked\"", "generator = \"swept\"")
        .replace("layers = 40", "layers = 3\nspacing = 0.05")
        .replace("divisions = [6, 1]", "divisions = [2, 1]");
    let b = built(&text).expect("valid swept scene");
    let a = b.model.activation.as_ref().expect("activation schedule");
    assert_eq!(b.model.mesh.dim, 3);
    assert_eq!(a.n_layers(), 3);
    // 10 path segments × 4 section triangles × 3 tetrahedra per layer.
    assert_eq!(b.model.mesh.n_cells(), 3 * 10 * 4 * 3);
    let last_time = a.cell_time.iter().copied().fold(0.0, f64::max);
    assert!((last_time - 150.0).abs() < 5.0, "the last cell is printed at the end of layer 3: {last_time}");
    // The default collapse speed is the build speed: 3 layers of 1 cm over the last activation.
    let speed = a.failure.collapse_speed.expect("on by default");
    assert!((speed - 0.03 / last_time).abs() < 1e-12 * speed, "{speed} m/s");
    let off = built(&text.replace("[activation]", "[activation]\ncollapse_speed = 0.0")).expect("valid");
    assert_eq!(off.model.activation.expect("schedule").failure.collapse_speed, None);
}

/// Inconsistent scenes are refused with the key named.
#[test]
fn inconsistent_activation_scenes_are_refused() {
    let cases = [
        (WALL.replace("activation = true", "activation = false"), "`[activation]` is given"),
        (WALL.replace("generator = \"stacked\"", "generator = \"rectangle\""), "`[mesh.sweep]` belongs to"),
        (WALL.replace("path = \"straight\"", "path = \"circle\"\nradius = 0.2"), "must be \"straight\""),
        (WALL.replace("[activation]", "[activation]\ncollapse_fraction = 1.5"), "collapse_fraction"),
        (WALL.replace("[activation]", "[activation]\ncollapse_speed = -1e-3"), "`activation.collapse_speed` = -0.001"),
        (WALL.replace("speed = 0.01", "speed = -1.0"), "mesh.sweep.speed"),
        (WALL.replace("path = \"straight\"", "path = \"path.rhai\""), "no script host"),
        (
            WALL.replace("section = \"rectangle\"", "section = \"missing.csv\"").replace("divisions = [6, 1]", ""),
            "missing.csv",
        ),
        (WALL.replace("section = \"rectangle\"", "section = \"oval.csv\""), "`mesh.sweep.divisions` belongs to"),
    ];
    for (text, expected) in cases {
        let err = built(&text).err().unwrap_or_else(|| panic!("accepted a scene that should fail with {expected}"));
        assert!(err.contains(expected), "`{err}` does not mention {expected}");
    }
}

/// The scenes of examples/07 print at the experiments' times per layer (docs/structure_experiments.md):
/// the last cell of layer 0 is activated within one cell's passage (`spacing / speed`) of `T_l`,
/// and the scene covers more layers than the experiment stood.
#[test]
fn example_07_scenes_print_at_the_experiments_layer_times() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/07_printed_until_failure");
    for (file, layer_time, observed) in [
        ("suiker2020_small_square.toml", 9.6, 23),
        ("suiker2020_large_square.toml", 19.2, 28),
        ("wolfs2018_cylinder.toml", 18.85, 31),
    ] {
        let path = root.join(file);
        let text = std::fs::read_to_string(&path).expect("scene");
        let scene = parse_scene(&text, file, &[]).expect("parses");
        let b = build(&scene, file, &root, &strata_builtin::builtin_registry()).expect("builds");
        let a = b.model.activation.as_ref().expect("activation schedule");
        let passage = 0.04 / scene.mesh.sweep.as_ref().expect("sweep").speed.expect("speed");
        let last_of_first =
            (0..a.cell_time.len()).filter(|&c| a.cell_layer[c] == 0).map(|c| a.cell_time[c]).fold(0.0, f64::max);
        assert!((last_of_first - layer_time).abs() < passage, "{file}: layer 0 ends at {last_of_first} s");
        assert!(a.n_layers() > observed + 5, "{file}: {} layers", a.n_layers());
    }
}
