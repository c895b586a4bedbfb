//! Bad input (docs/robustness.md, "Bad input"): every entry of the corpus `tests/data/bad/` is
//! given to the real `strata` binary (`check` and `run` for scenes, `study` for scripts, `point`
//! for material-point files and path tables), each command in a fresh, empty working directory with
//! `--out` inside it. For every command the test asserts:
//! - the exit status is exactly 2 (invalid input);
//! - stderr names the offending file (its file name) and the place (line/column, `FILE:LINE`, or
//!   the key path), and contains the case's key phrase;
//! - stderr contains no "panicked";
//! - nothing was written outside the output folder (the working directory holds nothing else
//!   afterwards), and the corpus folder is byte-for-byte unchanged.

mod common;

use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// What a case runs.
enum Input {
    /// A scene file: `strata check FILE` and `strata run FILE --out OUT`.
    Scene(&'static str),
    /// A study script: `strata study FILE --jobs 1 --out OUT`.
    Study(&'static str),
    /// `strata point MATERIAL ARGS... --out OUT/point.csv`; `{bad}` in the arguments stands for
    /// the corpus folder.
    Point(&'static str, &'static [&'static str]),
}

/// One corpus entry and what stderr must say about it.
struct Case {
    input: Input,
    /// File name of the offending file, which stderr must contain.
    file: &'static str,
    /// The place: line/column, `FILE:LINE:` or the key path.
    place: &'static str,
    /// The key phrase of the message.
    phrase: &'static str,
}

const fn scene(name: &'static str, file: &'static str, place: &'static str, phrase: &'static str) -> Case {
    Case { input: Input::Scene(name), file, place, phrase }
}

const fn study(name: &'static str, file: &'static str, place: &'static str, phrase: &'static str) -> Case {
    Case { input: Input::Study(name), file, place, phrase }
}

const fn point(
    material: &'static str,
    args: &'static [&'static str],
    file: &'static str,
    place: &'static str,
    phrase: &'static str,
) -> Case {
    Case { input: Input::Point(material, args), file, place, phrase }
}

/// Arguments of a valid uniaxial drive, for the material-file cases.
const UNIAXIAL: &[&str] = &["--path", "uniaxial", "--stretch", "1.1", "--duration", "1", "--steps", "2"];

/// The corpus: one row per broken input (the first line of a scene, script or material file
/// says the same).
const CASES: &[Case] = &[
    // --- scenes -------------------------------------------------------------------------------
    // Missing file: the scene itself does not exist.
    scene("no_such_scene.toml", "no_such_scene.toml", "no_such_scene.toml: cannot read", "No such file"),
    // TOML syntax error: the `[time` header is not closed.
    scene("scene_syntax_error.toml", "scene_syntax_error.toml", "line 20, column 6", "unclosed table"),
    // Wrong type: `time.dt = "0.5"` is a string.
    scene("scene_wrong_type.toml", "scene_wrong_type.toml", "line 22, column 6", "invalid type: string"),
    // Unknown key: `output.evry` (a typo of `every`).
    scene("scene_unknown_key.toml", "scene_unknown_key.toml", "line 25, column 1", "unknown field `evry`"),
    // Unknown plugin parameter: `poisson_ratio` is not a parameter of log_strain_elastic.
    scene(
        "scene_unknown_parameter.toml",
        "scene_unknown_parameter.toml",
        "materials.paste.parameters.poisson_ratio",
        "allowed: bulk_modulus, shear_modulus, density",
    ),
    // Missing required table: no `[time]`.
    scene("scene_missing_time.toml", "scene_missing_time.toml", "line 1, column 1", "missing field `time`"),
    // Negative modulus: `shear_modulus < 0`.
    scene(
        "scene_negative_modulus.toml",
        "scene_negative_modulus.toml",
        "materials.paste.parameters.shear_modulus",
        "must be > 0",
    ),
    // Zero modulus: `bulk_modulus = 0`.
    scene(
        "scene_zero_modulus.toml",
        "scene_zero_modulus.toml",
        "materials.paste.parameters.bulk_modulus",
        "must be > 0",
    ),
    // NaN modulus: `shear_modulus = nan`.
    scene(
        "scene_nan_modulus.toml",
        "scene_nan_modulus.toml",
        "materials.paste.parameters.shear_modulus",
        "= NaN is out of range",
    ),
    // Process (effects contact and inlet): an obstacle with its corners swapped.
    scene(
        "scene_obstacle_inverted.toml",
        "scene_obstacle_inverted.toml",
        "`obstacles[0]`",
        "must lie below upper corner",
    ),
    // A key of another shape (a box given a plane's normal).
    scene(
        "scene_obstacle_stray_key.toml",
        "scene_obstacle_stray_key.toml",
        "`obstacles[0].normal`",
        "is a key of a `plane` obstacle",
    ),
    // A plane without its normal.
    scene(
        "scene_obstacle_plane_without_normal.toml",
        "scene_obstacle_plane_without_normal.toml",
        "`obstacles[0].normal`",
        "a `plane` obstacle needs it",
    ),
    // A contact word that does not exist.
    scene(
        "scene_obstacle_contact_word.toml",
        "scene_obstacle_contact_word.toml",
        "`obstacles[0].contact`",
        "allowed are frictionless, sticking, symmetry",
    ),
    // A nozzle while the inlet effect is off.
    scene(
        "scene_nozzle_without_inlet.toml",
        "scene_nozzle_without_inlet.toml",
        "`[nozzle]`",
        "is given but `effects.inlet` = false",
    ),
    // The inlet row is not where the nozzle's inlet is.
    scene(
        "scene_inlet_row_off_level.toml",
        "scene_inlet_row_off_level.toml",
        "`nozzle.inlet_set`",
        "is not on the inlet line",
    ),
    // The 3D round nozzle's inlet disk is wider than its bore.
    scene(
        "scene_round_nozzle_disk_outside_bore.toml",
        "scene_round_nozzle_disk_outside_bore.toml",
        "`nozzle.inlet_set`",
        "within the bore r ≤ d/2 = 0.02",
    ),
    // The half model of the round nozzle is cut by the plane y = origin[1] only.
    scene(
        "scene_round_nozzle_symmetry_word.toml",
        "scene_round_nozzle_symmetry_word.toml",
        "`nozzle.symmetry`",
        "allowed is \"y\"",
    ),
    // The rate script defines a path but no rate.
    scene("scene_rate_script_without_rate.toml", "rate_without_rate.rhai", "`nozzle.rate`", "defines no inlet rate"),
    // `nozzle.speed` with a scripted path (ambiguous: the rate follows the path's own speed).
    scene("scene_nozzle_speed_with_script.toml", "path_at_rest.rhai", "`nozzle.speed`", "has its own speed"),
    // Time step 0.
    scene("scene_zero_dt.toml", "scene_zero_dt.toml", "`time.dt` = 0", "must be in (0, time.end = 1]"),
    // Negative time step.
    scene("scene_negative_dt.toml", "scene_negative_dt.toml", "`time.dt` = -0.5", "must be in (0, time.end = 1]"),
    // Output instants out of order, and after the end of the run.
    scene(
        "scene_output_at_decreasing.toml",
        "scene_output_at_decreasing.toml",
        "`output.at[1]` = 0.4",
        "must be later than `output.at[0]` = 0.6",
    ),
    scene(
        "scene_output_at_beyond_end.toml",
        "scene_output_at_beyond_end.toml",
        "`output.at[0]` = 1.5",
        "must be in (0, time.end = 1]",
    ),
    // Non-finite mesh origin (was accepted by `check`, and `run` failed on a NaN cell).
    scene("scene_nan_origin.toml", "scene_nan_origin.toml", "`mesh.origin`", "every coordinate must be finite"),
    // The 2D remesher on a 3D mesh (passed `check` and failed at step 2 with status 1).
    scene("scene_pfem_2d_on_3d.toml", "scene_pfem_2d_on_3d.toml", "`remeshing.plugin`", "remeshes 2D meshes only"),
    // The 3D remesher on a 2D mesh, refused the same way.
    scene("scene_pfem_3d_on_2d.toml", "scene_pfem_3d_on_2d.toml", "`remeshing.plugin`", "remeshes 3D meshes only"),
    // A mesh too large to allocate (was an out-of-memory abort, status 134): refused from its
    // size estimate before it is built (with --no-size-limit: at most 1e8 cells are allowed).
    scene("scene_huge_mesh.toml", "scene_huge_mesh.toml", "`mesh`: about 2.000e12 cells", "--no-size-limit"),
    // Decreasing aging factor, parametric: `linear_moduli` with a negative rate.
    scene(
        "scene_decreasing_aging_rate.toml",
        "scene_decreasing_aging_rate.toml",
        "materials.paste.aging.parameters.rate",
        "must be >= 0",
    ),
    // Decreasing aging factor, tabulated: the modulus factor of aging_decreasing.csv drops on line 4.
    scene(
        "scene_decreasing_aging_table.toml",
        "aging_decreasing.csv",
        "aging_decreasing.csv:4:",
        "the modulus factor decreases",
    ),
    // NaN in a CSV table: the yield stress of aging_nan.csv, line 3.
    scene(
        "scene_nan_aging_table.toml",
        "aging_nan.csv",
        "aging_nan.csv:3: column `yield_stress`",
        "`NaN` is not a finite number",
    ),
    // Missing file: the aging table does not exist.
    scene("scene_missing_aging_table.toml", "no_such_table.csv", "materials.paste.aging", "cannot read"),
    // --- Gmsh meshes (each through a scene of the same stem) ------------------------------------
    // Missing file: the mesh does not exist.
    scene("mesh_missing.toml", "mesh_missing.msh", "`mesh.file`", "cannot read the mesh file"),
    // Empty (zero-byte) mesh file.
    scene("mesh_zero_bytes.toml", "mesh_zero_bytes.msh", "`mesh.file`", "the file is empty"),
    // Empty mesh: valid sections, no nodes and no elements.
    scene("mesh_empty.toml", "mesh_empty.msh", "`mesh.file`", "no triangles or tetrahedra"),
    // Inverted element: triangle 2 is clockwise and overlaps triangle 3 (was accepted: the reader
    // reoriented it and the run went on with overlapping cells).
    scene("mesh_inverted.toml", "mesh_inverted.msh", "mesh_inverted.msh:34:", "triangle 2 is inverted"),
    // Degenerate element: triangle 2 has zero area.
    scene("mesh_degenerate.toml", "mesh_degenerate.msh", "mesh_degenerate.msh:34:", "degenerate (zero measure)"),
    // Syntax error: a node coordinate is `x`.
    scene("mesh_syntax_error.toml", "mesh_syntax_error.msh", "mesh_syntax_error.msh:27:", "found `x`"),
    // NaN node coordinate.
    scene("mesh_nan_coordinate.toml", "mesh_nan_coordinate.msh", "mesh_nan_coordinate.msh:27:", "found `nan`"),
    // Truncated file: it ends inside $Nodes.
    scene("mesh_truncated.toml", "mesh_truncated.msh", "mesh_truncated.msh:20:", "ends inside section $Nodes"),
    // Wrong element type: a 4-node quadrangle.
    scene("mesh_quadrangle.toml", "mesh_quadrangle.msh", "mesh_quadrangle.msh:33:", "4-node quadrangle"),
    // --- study scripts ----------------------------------------------------------------------------
    // Syntax error: the map opened on line 3 is not closed.
    study("study_syntax_error.rhai", "study_syntax_error.rhai", "study_syntax_error.rhai:5:1:", "Expecting"),
    // A script that loops forever: the sandbox's operation limit stops it.
    study("study_infinite_loop.rhai", "study_infinite_loop.rhai", "study_infinite_loop.rhai:6:", "Too many operations"),
    // Run-time error: `linspace` called with a string.
    study("study_runtime_error.rhai", "study_runtime_error.rhai", "study_runtime_error.rhai:3:", "must be a number"),
    // Wrong type: `base` is a number.
    study("study_wrong_type.rhai", "study_wrong_type.rhai", "`base`", "expected the scene path"),
    // Missing file: the base scene does not exist.
    study("study_missing_base.rhai", "no_such_scene.toml", "study_missing_base.rhai: base scene", "cannot read"),
    // A run with a negative time step: the script, the run's label and the key are named.
    study("study_invalid_run.rhai", "study_invalid_run.rhai", "run `negative_dt`", "`time.dt` = -0.1 must be in"),
    // A run overriding an unknown key.
    study("study_unknown_key.rhai", "study_unknown_key.rhai", "at key `mesh.sise`", "unknown field `sise`"),
    // --- material-point driver --------------------------------------------------------------------
    // Negative modulus in a material file.
    point("point_negative_modulus.toml", UNIAXIAL, "point_negative_modulus.toml", "parameters.shear_modulus", "> 0"),
    // Unknown key in a material file.
    point("point_unknown_key.toml", UNIAXIAL, "point_unknown_key.toml", "line 3, column 1", "unknown field `model`"),
    // NaN in the aging table of a material file.
    point(
        "point_nan_aging_table.toml",
        UNIAXIAL,
        "aging_nan.csv",
        "aging_nan.csv:3: column `yield_stress`",
        "not a finite number",
    ),
    // NaN in a deformation-path table (with a valid material file).
    point(
        "../../../examples/materials/fresh_concrete_kruger2019.toml",
        &["--path", "csv:{bad}/point_path_nan.csv"],
        "point_path_nan.csv",
        "point_path_nan.csv:3: column `F12`",
        "not a finite number",
    ),
    // An inverted deformation gradient (det F < 0) in a path table.
    point(
        "../../../examples/materials/fresh_concrete_kruger2019.toml",
        &["--path", "csv:{bad}/point_path_inverted.csv"],
        "point_path_inverted.csv",
        "point_path_inverted.csv:3:",
        "det F = -1e0",
    ),
];

/// Longest time one command may take; the infinite-loop script stops in about a second.
const TIMEOUT: Duration = Duration::from_secs(120);

/// The corpus folder, `tests/data/bad/` of the workspace (shared with the parser mutation test
/// and the fuzz targets).
fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/bad")
}

/// The `strata` binary that cargo builds for this crate's integration tests.
fn strata_binary() -> &'static Path {
    Path::new(env!("CARGO_BIN_EXE_strata"))
}

/// Every file under `root` (relative path → contents).
fn snapshot(root: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<PathBuf, Vec<u8>>) {
        let mut entries: Vec<_> =
            std::fs::read_dir(dir).expect("list a directory").map(|e| e.unwrap().path()).collect();
        entries.sort();
        for path in entries {
            let relative = path.strip_prefix(root).expect("below the root").to_path_buf();
            if path.is_dir() {
                out.insert(relative.join(""), Vec::new());
                walk(root, &path, out);
            } else {
                out.insert(relative, std::fs::read(&path).expect("read a file"));
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(root, root, &mut out);
    out
}

/// Runs `strata ARGS` in `dir` and returns its status and stderr; fails after [`TIMEOUT`].
fn run_strata(dir: &Path, args: &[String]) -> (ExitStatus, String) {
    let mut child = Command::new(strata_binary())
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start the strata binary");
    let mut pipe = child.stderr.take().expect("stderr is piped");
    let reader = std::thread::spawn(move || {
        let mut text = String::new();
        pipe.read_to_string(&mut text).map(|_| text)
    });
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait for strata") {
            break status;
        }
        if started.elapsed() > TIMEOUT {
            child.kill().expect("kill strata");
            panic!("strata {args:?} did not finish within {TIMEOUT:?}");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    (status, reader.join().expect("read stderr").unwrap_or_else(|e| format!("<stderr is not UTF-8: {e}>")))
}

/// The commands of a case, each as its arguments (`OUT` is the output folder).
fn commands(input: &Input, bad: &Path, out: &Path) -> Vec<Vec<String>> {
    let path = |name: &str| bad.join(name).display().to_string();
    let out_arg = |o: &Path| o.display().to_string();
    match input {
        Input::Scene(name) => {
            vec![vec!["check".into(), path(name)], vec!["run".into(), path(name), "--out".into(), out_arg(out)]]
        }
        Input::Study(name) => {
            vec![vec!["study".into(), path(name), "--jobs".into(), "1".into(), "--out".into(), out_arg(out)]]
        }
        Input::Point(material, args) => {
            let mut command = vec!["point".into(), path(material)];
            command.extend(args.iter().map(|a| a.replace("{bad}", &bad.display().to_string())));
            command.extend(["--out".into(), out_arg(&out.join("point.csv"))]);
            vec![command]
        }
    }
}

/// What is wrong with the outcome of one command (empty when it is right).
fn problems(case: &Case, status: ExitStatus, stderr: &str) -> Vec<String> {
    let mut found = Vec::new();
    if status.code() != Some(2) {
        found.push(format!("exit status {status}, expected 2"));
    }
    if stderr.contains("panicked") {
        found.push("stderr reports a panic".into());
    }
    for (what, text) in [("file", case.file), ("place", case.place), ("phrase", case.phrase)] {
        if !stderr.contains(text) {
            found.push(format!("stderr does not contain the {what} {text:?}"));
        }
    }
    found
}

#[test]
fn every_corpus_entry_is_rejected_with_status_2_naming_the_file_and_the_place() {
    let bad = corpus();
    let before = snapshot(&bad);
    let mut failures = Vec::new();
    let mut commands_run = 0;
    for (i, case) in CASES.iter().enumerate() {
        let dir = work_dir(&format!("case{i}"));
        let out = dir.join("out");
        for args in commands(&case.input, &bad, &out) {
            let (status, stderr) = run_strata(&dir, &args);
            commands_run += 1;
            let mut found = problems(case, status, &stderr);
            let stray: Vec<PathBuf> = snapshot(&dir).into_keys().filter(|p| !p.starts_with("out")).collect::<Vec<_>>();
            if !stray.is_empty() {
                found.push(format!("wrote outside the output folder: {stray:?}"));
            }
            if snapshot(&bad) != before {
                found.push("changed the corpus folder".into());
            }
            if !found.is_empty() {
                failures.push(format!("strata {}\n  {}\n  stderr: {stderr}", args.join(" "), found.join("\n  ")));
            }
        }
        std::fs::remove_dir_all(&dir).expect("remove the working directory");
    }
    assert!(failures.is_empty(), "{} of {commands_run} commands went wrong:\n{}", failures.len(), failures.join("\n"));
}

/// Every file of the corpus is used by a case, and every file a case names exists (or is meant
/// to be missing): the table and the folder cannot drift apart.
#[test]
fn the_table_covers_the_corpus() {
    let bad = corpus();
    let mut used: Vec<String> = Vec::new();
    for case in CASES {
        match &case.input {
            Input::Scene(name) | Input::Study(name) | Input::Point(name, _) => used.push((*name).to_string()),
        }
        if let Input::Point(_, args) = &case.input {
            used.extend(args.iter().filter_map(|a| a.strip_prefix("csv:{bad}/")).map(str::to_string));
        }
        used.push(case.file.to_string());
    }
    let missing_on_purpose = ["no_such_scene.toml", "mesh_missing.msh", "no_such_table.csv"];
    for name in &used {
        assert!(
            bad.join(name).is_file() || missing_on_purpose.contains(&name.as_str()),
            "a case names {name}, which is not in {}",
            bad.display()
        );
    }
    for name in &missing_on_purpose {
        assert!(!bad.join(name).exists(), "{name} must not exist: a case needs it missing");
    }
    for entry in std::fs::read_dir(&bad).expect("list the corpus") {
        let name = entry.expect("a corpus entry").file_name().to_string_lossy().into_owned();
        assert!(used.contains(&name), "{name} is in the corpus but no case uses it");
    }
}

/// A fresh, empty working directory for one command.
fn work_dir(name: &str) -> PathBuf {
    common::temp_dir("bad-input", name)
}
