//! End-to-end tests of the `strata` binary: `check`, `plugins` and `run`, their output and their
//! exit statuses (0 success, 1 a run that stopped, 2 invalid input).

mod common;

use common::{assert_status, stderr};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The example scene shipped with the repository.
fn example_scene() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/01_elastic_wall/scene.toml")
}

/// The example scene's text.
fn example_text() -> String {
    std::fs::read_to_string(example_scene()).expect("read the example scene")
}

/// Writes `text` as `name` in `dir` and returns its path.
fn write_scene(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write the scene");
    path
}

/// `text` with `from` replaced by `to`, which must occur.
fn edited(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "the example scene no longer contains {from:?}");
    text.replacen(from, to, 1)
}

/// Runs `strata` with `args`.
fn strata<I, S>(args: I) -> Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    Command::new(env!("CARGO_BIN_EXE_strata")).args(args).output().expect("start the strata binary")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The number printed before `what` on the `sizes:` line of a plan (`sizes: 3D, 459 nodes, ...`).
fn plan_size(plan: &str, what: &str) -> usize {
    let line = plan.lines().find(|l| l.starts_with("sizes:")).unwrap_or_else(|| panic!("no sizes line in\n{plan}"));
    let words: Vec<&str> = line.split([' ', ',']).filter(|w| !w.is_empty()).collect();
    let i = words.iter().position(|w| *w == what).unwrap_or_else(|| panic!("no `{what}` in {line:?}"));
    words[i - 1].parse().unwrap_or_else(|e| panic!("size before `{what}` in {line:?}: {e}"))
}

/// Whether `needle` occurs in the bytes `haystack`.
fn contains_bytes(haystack: &[u8], needle: &[u8]) -> bool {
    haystack.windows(needle.len()).any(|w| w == needle)
}

/// A 2D rectangle under gravity without any Dirichlet condition: quasi-statically singular.
const UNSUPPORTED_SCENE: &str = r#"
title = "unsupported rectangle under gravity"

[mesh]
generator = "rectangle"
size = [1.0, 0.5]
divisions = [4, 2]

[materials.m]
law = "log_strain_elastic"
blocks = ["domain"]
[materials.m.parameters]
bulk_modulus = 65.08e3
shear_modulus = 30.04e3
density = 2070.0

[effects]
gravity = true

[time]
integrator = "quasi_static"
end = 1.0
dt = 0.5
"#;

/// `check` on the example scene succeeds and prints the plan: validity, sizes, unknowns and
/// equations, and the step sequence naming the integrator, linear solver and material plugins.
#[test]
fn check_example_prints_the_plan() {
    let o = strata([Path::new("check"), &example_scene()]);
    assert_status(&o, 0);
    let out = stdout(&o);
    assert!(out.contains("valid"), "{out}");
    // divisions [16, 2, 8] → 17 × 3 × 9 nodes; tetrahedra: a multiple of the 256 hexahedra.
    assert_eq!(plan_size(&out, "nodes"), 17 * 3 * 9, "{out}");
    let cells = plan_size(&out, "cells");
    assert!(cells > 0 && cells.is_multiple_of(16 * 2 * 8), "{out}");
    assert!(out.contains(&format!("unknowns: {}", 459 * 4)), "{out}");
    assert!(out.contains("equations"), "{out}");
    let sequence = out.split("step sequence:").nth(1).unwrap_or_else(|| panic!("no step sequence in\n{out}"));
    for plugin in ["quasi_static", "faer_ldlt"] {
        assert!(sequence.contains(plugin), "step sequence does not name {plugin}:\n{out}");
    }
    assert!(out.contains("log_strain_elastic"), "{out}");
}

/// A misspelled material parameter (`shear_modulos`) is rejected with status 2, naming the key
/// and the file.
#[test]
fn check_rejects_misspelled_parameter() {
    let dir = temp_dir("misspelled-parameter");
    let scene = write_scene(&dir, "scene.toml", &edited(&example_text(), "shear_modulus =", "shear_modulos ="));
    let o = strata([Path::new("check"), &scene]);
    assert_status(&o, 2);
    let err = stderr(&o);
    assert!(err.contains("shear_modulos"), "{err}");
    assert!(err.contains(&scene.display().to_string()), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A misspelled key of a top-level table (`dtt` in `[time]`) is rejected with status 2, naming
/// the key, the file and the line.
#[test]
fn check_rejects_misspelled_table_key_with_line() {
    let dir = temp_dir("misspelled-time-key");
    let scene = write_scene(&dir, "scene.toml", &edited(&example_text(), "\ndt = 0.1", "\ndtt = 0.1"));
    let o = strata([Path::new("check"), &scene]);
    assert_status(&o, 2);
    let err = stderr(&o);
    assert!(err.contains("dtt"), "{err}");
    assert!(err.contains(&scene.display().to_string()), "{err}");
    assert!(err.contains("line"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A negative shear modulus is rejected with status 2, naming the full key path and the range.
#[test]
fn check_rejects_negative_modulus() {
    let dir = temp_dir("negative-modulus");
    let text = edited(&example_text(), "shear_modulus = 30.04e3", "shear_modulus = -30.04e3");
    let scene = write_scene(&dir, "scene.toml", &text);
    let o = strata([Path::new("check"), &scene]);
    assert_status(&o, 2);
    let err = stderr(&o);
    assert!(err.contains("materials.concrete.parameters.shear_modulus"), "{err}");
    assert!(err.contains("> 0"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--set` overrides are validated like the file (a negative bulk modulus → status 2 naming the
/// key) and change the plan (`mesh.divisions=[8,2,4]` → 9 × 3 × 5 nodes).
#[test]
fn check_applies_set_overrides() {
    let scene = example_scene();
    let o = strata([
        Path::new("check"),
        &scene,
        Path::new("--set"),
        Path::new("materials.concrete.parameters.bulk_modulus=-1"),
    ]);
    assert_status(&o, 2);
    let err = stderr(&o);
    assert!(err.contains("materials.concrete.parameters.bulk_modulus"), "{err}");

    let o = strata([Path::new("check"), &scene, Path::new("--set"), Path::new("mesh.divisions=[8,2,4]")]);
    assert_status(&o, 0);
    assert_eq!(plan_size(&stdout(&o), "nodes"), 9 * 3 * 5, "{}", stdout(&o));
}

/// `plugins` lists the built-in plugins; `plugins alpha_bossak` prints its parameter table
/// (`alpha`, unit, allowed range, default -0.1); an unknown name exits with status 2.
#[test]
fn plugins_lists_and_describes() {
    let o = strata(["plugins"]);
    assert_status(&o, 0);
    let out = stdout(&o);
    for name in ["log_strain_elastic", "quasi_static", "alpha_bossak", "faer_lu", "faer_ldlt"] {
        assert!(out.lines().any(|l| l.split_whitespace().nth(1) == Some(name)), "{name} not listed:\n{out}");
    }

    let o = strata(["plugins", "alpha_bossak"]);
    assert_status(&o, 0);
    let out = stdout(&o);
    let header = out.lines().find(|l| l.starts_with("parameter")).unwrap_or_else(|| panic!("no table in\n{out}"));
    for column in ["unit", "allowed", "default"] {
        assert!(header.contains(column), "{header}");
    }
    let row = out.lines().find(|l| l.starts_with("alpha ")).unwrap_or_else(|| panic!("no `alpha` row in\n{out}"));
    let words: Vec<&str> = row.split_whitespace().collect();
    assert_eq!(words.get(1), Some(&"1"), "unit of alpha: {row}");
    assert!(row.contains("[-0.333") && row.contains(", 0]"), "allowed range of alpha: {row}");
    assert!(words.contains(&"-0.1"), "default of alpha: {row}");

    let o = strata(["plugins", "nonexistent"]);
    assert_status(&o, 2);
    assert!(stderr(&o).contains("nonexistent"), "{}", stderr(&o));
}

/// `run` on a coarse, two-step version of the example writes the whole output directory:
/// the `.pvd` series (initial state + 2 steps), the VTU files with their arrays, `history.csv`
/// with one row per step and a settling top, and `summary.json` of a completed run.
#[test]
fn run_writes_the_output_directory() {
    let dir = temp_dir("run-example");
    let out_dir = dir.join("out");
    let o = strata([
        Path::new("run"),
        &example_scene(),
        Path::new("--out"),
        &out_dir,
        Path::new("--set"),
        Path::new("mesh.divisions=[4,1,2]"),
        Path::new("--set"),
        Path::new("time.dt=0.5"),
    ]);
    assert_status(&o, 0);

    let pvd = std::fs::read_to_string(out_dir.join("result.pvd")).expect("result.pvd");
    let datasets: Vec<&str> = pvd.lines().filter(|l| l.contains("<DataSet")).collect();
    assert_eq!(datasets.len(), 3, "{pvd}");
    assert!(datasets.iter().all(|l| l.contains("timestep=")), "{pvd}");

    for step in ["steps/step_00000.vtu", "steps/step_00002.vtu"] {
        let vtu = std::fs::read(out_dir.join(step)).unwrap_or_else(|e| panic!("{step}: {e}"));
        assert!(vtu.starts_with(b"<?xml") || vtu.starts_with(b"<VTKFile"), "{step} is not VTK XML");
        assert!(contains_bytes(&vtu, b"AppendedData"), "{step} has no AppendedData");
        for array in ["displacement", "pressure", "cauchy_stress", "von_mises", "block_id"] {
            assert!(contains_bytes(&vtu, format!("Name=\"{array}\"").as_bytes()), "{step} has no `{array}` array");
        }
    }

    let history = std::fs::read_to_string(out_dir.join("history.csv")).expect("history.csv");
    let mut lines = history.lines();
    let header = lines.next().expect("history header");
    assert_eq!(header, "step,time,dt,newton_iterations,residual,cuts,top_settlement,side_bulge,base_pressure");
    let column = header.split(',').position(|c| c == "top_settlement").expect("top_settlement column");
    let rows: Vec<&str> = lines.filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(rows.len(), 2, "{history}");
    for row in rows {
        let settlement: f64 = row.split(',').nth(column).expect("top_settlement value").parse().expect("a number");
        assert!(settlement < 0.0, "the top should settle: {row}");
    }

    let summary = std::fs::read_to_string(out_dir.join("summary.json")).expect("summary.json");
    assert!(summary.contains("\"status\": \"completed\""), "{summary}");
    assert!(summary.contains("\"steps\": 2"), "{summary}");
    assert!(summary.contains("phase_seconds"), "{summary}");
    let json: serde_json::Value = serde_json::from_str(&summary).expect("summary.json is JSON");
    assert_eq!(json["scene"], example_scene().display().to_string());
    assert_eq!(json["overrides"], serde_json::json!(["mesh.divisions=[4,1,2]", "time.dt=0.5"]));
    assert_eq!(json["version"], env!("CARGO_PKG_VERSION"));
    // The probes' final values are the last row of history.csv.
    let last: Vec<&str> = history.lines().last().unwrap().split(',').collect();
    for (i, name) in header.split(',').enumerate().skip(6) {
        assert_eq!(json["probes"][name].as_f64(), Some(last[i].parse::<f64>().unwrap()), "{name}");
    }
    // docs/output.md lists exactly the top-level keys of summary.json.
    let docs = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/output.md")).unwrap();
    let documented: Vec<&str> = docs
        .lines()
        .skip_while(|l| !l.starts_with("| key | meaning |"))
        .skip(2)
        .take_while(|l| l.starts_with("| `"))
        .filter_map(|l| l.split('`').nth(1))
        .collect();
    let keys: Vec<&str> = json.as_object().unwrap().keys().map(String::as_str).collect();
    let mut sorted = documented.clone();
    sorted.sort_unstable();
    assert_eq!(keys, sorted, "docs/output.md's summary.json table differs from the file's keys");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs the unsupported (singular) scene into a fresh directory; returns the output, the output
/// directory and the test directory.
fn run_unsupported(test: &str) -> (Output, PathBuf, PathBuf) {
    let dir = temp_dir(test);
    let scene = write_scene(&dir, "unsupported.toml", UNSUPPORTED_SCENE);
    let out_dir = dir.join("out");
    let o = strata([Path::new("run"), &scene, Path::new("--out"), &out_dir]);
    (o, out_dir, dir)
}

/// A run that cannot converge (no Dirichlet condition, gravity on) stops with status 1, says
/// which step failed, and keeps what it wrote: the initial state and a summary marked failed.
#[test]
fn run_that_stops_exits_1_and_keeps_its_output() {
    let (o, out_dir, dir) = run_unsupported("run-stops");
    assert_status(&o, 1);
    let err = stderr(&o);
    assert!(err.contains("the run stopped"), "{err}");
    assert!(err.contains("failed after"), "{err}");
    assert!(out_dir.join("steps/step_00000.vtu").is_file(), "initial state not kept");
    assert!(out_dir.join("result.pvd").is_file(), "result.pvd not kept");
    let summary = std::fs::read_to_string(out_dir.join("summary.json")).expect("summary.json kept");
    assert!(summary.contains("\"status\": \"failed\""), "{summary}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The diagnosis of the unsupported scene points at the cause: a singular matrix, i.e. missing
/// Dirichlet conditions (the advice of a linear-solver failure), not a material collapse.
#[test]
fn run_without_supports_diagnoses_a_singular_matrix() {
    let (o, _, dir) = run_unsupported("run-singular");
    assert_status(&o, 1);
    let err = stderr(&o);
    assert!(err.contains("singular"), "{err}");
    assert!(err.contains("Dirichlet"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A scene whose Gmsh mesh file does not exist is rejected with status 2 naming `mesh.file`.
#[test]
fn check_rejects_missing_gmsh_file() {
    let dir = temp_dir("missing-gmsh");
    let text = r#"
[mesh]
generator = "gmsh"
file = "missing.msh"

[materials.m]
law = "log_strain_elastic"
blocks = ["domain"]
[materials.m.parameters]
bulk_modulus = 65.08e3
shear_modulus = 30.04e3
density = 2070.0

[time]
end = 1.0
dt = 0.5
"#;
    let scene = write_scene(&dir, "scene.toml", text);
    let o = strata([Path::new("check"), &scene]);
    assert_status(&o, 2);
    let err = stderr(&o);
    assert!(err.contains("mesh.file"), "{err}");
    assert!(err.contains("missing.msh"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A `--set` under a material the scene does not have names the scene's materials and the
/// closest one (it said "missing field `law`").
#[test]
fn a_mistyped_material_name_is_named_with_a_suggestion() {
    let scene = example_scene();
    let o = strata([
        "check".as_ref(),
        scene.as_os_str(),
        "--set".as_ref(),
        "materials.concret.parameters.shear_modulus=3e4".as_ref(),
    ]);
    assert_status(&o, 2);
    assert!(
        stderr(&o).contains(
            "--set materials.concret.parameters.shear_modulus=3e4: the scene has no material `concret` (its materials: \
             concrete); did you mean `concrete`?"
        ),
        "{}",
        stderr(&o)
    );
}

/// A mesh too large for the machine is refused from its estimate before it is built (it took
/// 5–8 GB and minutes), unless `--no-size-limit`; `check` prints the estimate.
#[test]
fn a_mesh_too_large_for_the_machine_is_refused_before_it_is_built() {
    let scene = example_scene();
    let started = std::time::Instant::now();
    let o = strata(["check".as_ref(), scene.as_os_str(), "--set".as_ref(), "mesh.divisions=[400,100,400]".as_ref()]);
    assert_status(&o, 2);
    let e = stderr(&o);
    assert!(e.contains("`mesh`: about 9.600e7 cells, which need about") && e.contains("--no-size-limit"), "{e}");
    assert!(started.elapsed() < std::time::Duration::from_secs(10), "took {:?}", started.elapsed());
    let o = strata(["check".as_ref(), scene.as_os_str()]);
    assert_status(&o, 0);
    assert!(stdout(&o).contains("size estimate: about 1.536e3 cells, about 0.04 GB to run"), "{}", stdout(&o));
}

/// Plausibility warnings are printed by `check` (and `run`) and do not stop it.
#[test]
fn check_prints_plausibility_warnings() {
    let scene = example_scene();
    let o = strata([
        "check".as_ref(),
        scene.as_os_str(),
        "--set".as_ref(),
        "materials.concrete.parameters.shear_modulus=30.04".as_ref(),
    ]);
    assert_status(&o, 0);
    assert!(
        stderr(&o).contains(
            "scene.toml: `materials.concrete.parameters.shear_modulus`: G = 3.004e1 Pa gives a self-weight strain"
        ),
        "{}",
        stderr(&o)
    );
}

/// A fresh, empty directory of this test alone (tests run in parallel).
fn temp_dir(test: &str) -> PathBuf {
    common::temp_dir("cli", test)
}
