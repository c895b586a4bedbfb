//! Checkpoints and `strata run SCENE --resume DIR`.
//!
//! A run killed with SIGKILL after it wrote a checkpoint and resumed with `--resume` ends with the
//! same `history.csv`, `result.pvd` and VTU files, byte for byte, as the same run done without
//! interruption: every value of the state is saved as its f64 bits, and the engine is
//! deterministic for a given thread count (rayon's parallel parts write into per-point buffers and
//! are scattered serially, docs/architecture.md), so no tolerance is needed. `history.csv` holds no
//! wall-clock column; `summary.json` does (wall and phase times), so only its counters are
//! compared. Three scenes: the example wall (log-strain elasticity, quasi-static); the same with
//! every step cut, so that the saved step size matters; and a wall of aging, viscoplastic fresh
//! concrete with inertia (α-Bossak), in which about half the cells flow, so that the material
//! states and the velocities and accelerations matter.
//!
//! In-process tests check that capture → file → restore reproduces a simulation state exactly
//! (also for a law loaded from a plugin library) and that the resumed simulation then advances
//! bit for bit like the original. The file format's rejection of truncated and corrupt files is
//! unit-tested in `framework/core/src/output/checkpoint.rs`; here the CLI's handling of them.

mod common;

use common::{assert_status, history_rows, interrupt_after_rows, stderr};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};
use strata::engine::{
    CutRecord, EvidenceKind, FailureEvent, FailureKind, LimitPointEvidence, PhaseTimes, Simulation, SimulationState,
};
use strata::output::{Checkpoint, FORMAT_VERSION, OutputState, SceneIdentity, decode_checkpoint, encode_checkpoint};
use strata::scene::{build, load_libraries, load_scene, scene_dir};

/// The example scene shipped with the repository.
fn example_scene() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/01_elastic_wall/scene.toml")
}

/// Overrides of the example: a coarse mesh, 24 steps, a VTU every 4 steps, a checkpoint every 2.
fn wall_overrides() -> Vec<String> {
    ["mesh.divisions=[12,2,6]", "time.end=2.4", "output.every=4", "output.checkpoint_every=2"]
        .iter()
        .map(|s| s.to_string())
        .collect()
}

/// A wall of aging (`wolfs2018`), viscoplastic fresh concrete settling under its self-weight with
/// inertia: 24 steps, no cuts; at the end 168 of its 384 cells have flowed (γ up to 7 %).
const FRESH_SCENE: &str = r#"
title = "resume test: aging, viscoplastic fresh concrete wall under self-weight, with inertia"

[mesh]
generator = "box"
size = [0.4, 0.05, 0.2]
divisions = [8, 2, 4]

[materials.concrete]
law = "fresh_concrete"
blocks = ["domain"]
[materials.concrete.parameters]
yield_stress = 1500.0
viscosity = 50.0
[materials.concrete.aging]
plugin = "wolfs2018"

[effects]
gravity = true
inertia = true
aging = true
viscoplasticity = true

[gravity]
amplitude = [[0.0, 0.0], [1.0, 1.0]]

[[boundary]]
set = "bottom"
type = "fixed"

[time]
integrator = "alpha_bossak"
end = 2.4
dt = 0.1

[output]
every = 4
checkpoint_every = 2

[[probes]]
name = "top_settlement"
quantity = "displacement"
component = "z"
point = [0.2, 0.025, 0.2]

[[probes]]
name = "top_velocity"
quantity = "velocity"
component = "z"
point = [0.2, 0.025, 0.2]
"#;

/// A fresh, empty directory of this test alone (tests run in parallel).
fn temp_dir(test: &str) -> PathBuf {
    common::temp_dir("resume", test)
}

/// `strata run SCENE` with `args` after the scene and the overrides.
fn run_command(scene: &Path, overrides: &[String], args: &[&str]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_strata"));
    command.arg("run").arg(scene).args(args);
    for o in overrides {
        command.args(["--set", o]);
    }
    command
}

/// Runs `command` to its end.
fn output(mut command: Command) -> Output {
    command.output().expect("start the strata binary")
}

/// The checkpoint files in `dir/checkpoints`, sorted.
fn checkpoints(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir.join("checkpoints"))
        .map(|entries| {
            entries
                .filter_map(|e| e.ok()?.file_name().into_string().ok())
                .filter(|n| n.starts_with("ckpt_") && n.ends_with(".bin"))
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

/// The files of `dir` that are not hidden (temporaries of atomic writes are), sorted.
fn visible_files(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| !n.starts_with('.'))
        .collect();
    names.sort();
    names
}

/// Asserts that the runs in `a` and `b` wrote the same `history.csv`, `result.pvd` and VTU files,
/// byte for byte, and the same step, cut and iteration counts.
fn assert_same_results(a: &Path, b: &Path) {
    for file in ["history.csv", "result.pvd"] {
        let (x, y) = (std::fs::read(a.join(file)).unwrap(), std::fs::read(b.join(file)).unwrap());
        assert!(x == y, "{file} differs:\n{}\nvs\n{}", String::from_utf8_lossy(&x), String::from_utf8_lossy(&y));
    }
    let steps = visible_files(&a.join("steps"));
    assert_eq!(steps, visible_files(&b.join("steps")));
    assert!(steps.len() >= 7, "{steps:?}");
    for file in &steps {
        let (x, y) =
            (std::fs::read(a.join("steps").join(file)).unwrap(), std::fs::read(b.join("steps").join(file)).unwrap());
        assert!(x == y, "steps/{file} differs");
    }
    let summary = |dir: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
    };
    let (x, y) = (summary(a), summary(b));
    assert_eq!(y["status"], "completed");
    for counter in ["steps", "cuts", "newton_iterations", "max_newton_iterations"] {
        assert_eq!(x["counters"][counter], y["counters"][counter], "{counter}");
    }
}

/// Runs `scene` uninterrupted into `root/A`; into `root/B`, killed with SIGKILL once a checkpoint
/// and a few history rows exist, then resumed; and compares the two directories.
fn kill_and_resume(scene: &Path, overrides: &[String], root: &Path) {
    let (a, b) = (root.join("A"), root.join("B"));
    let start = Instant::now();
    assert_status(&output(run_command(scene, overrides, &["--out", a.to_str().unwrap()])), 0);
    let uninterrupted = start.elapsed();
    let rows = history_rows(&a);
    assert!(rows >= 20, "{rows} steps");

    let mut child = run_command(scene, overrides, &["--out", b.to_str().unwrap()])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("start the strata binary");
    let deadline = Instant::now() + Duration::from_secs(120);
    while checkpoints(&b).is_empty() || history_rows(&b) < 3 {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status}) before it could be killed: make the scene slower");
        }
        assert!(Instant::now() < deadline, "no checkpoint after 120 s");
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().expect("SIGKILL the run");
    child.wait().unwrap();
    let killed_at = history_rows(&b);
    assert!(killed_at < rows && !b.join("summary.json").exists(), "killed after {killed_at} of {rows} steps");

    let start = Instant::now();
    let resumed = output(run_command(scene, overrides, &["--resume", b.to_str().unwrap()]));
    assert_status(&resumed, 0);
    eprintln!(
        "{}: uninterrupted {uninterrupted:.2?}; killed after {killed_at} steps; resumed in {:.2?}",
        scene.display(),
        start.elapsed()
    );
    assert!(stderr(&resumed).contains("resuming from"), "{}", stderr(&resumed));
    assert_same_results(&a, &b);
    assert_eq!(checkpoints(&b), checkpoints(&a), "the resumed run keeps the same last two checkpoints");
}

/// Ctrl-C (SIGINT) during a run without periodic checkpoints (the default interval, 10 minutes,
/// is never reached): the run stops after the step it is computing with status 130, writes
/// `summary.json` (status `interrupted`) and a checkpoint of that step, and tells how to resume;
/// the resumed run ends with the files of an uninterrupted one.
#[test]
fn interrupted_run_writes_summary_and_checkpoint_and_resumes_to_identical_results() {
    let root = temp_dir("sigint");
    let scene = example_scene();
    let overrides: Vec<String> = wall_overrides().into_iter().filter(|o| !o.starts_with("output.checkpoint")).collect();
    let (a, b) = (root.join("A"), root.join("B"));
    assert_status(&output(run_command(&scene, &overrides, &["--out", a.to_str().unwrap()])), 0);
    assert!(checkpoints(&a).is_empty(), "a short run writes no checkpoint: {:?}", checkpoints(&a));
    let rows = history_rows(&a);

    let interrupted =
        interrupt_after_rows(&mut run_command(&scene, &overrides, &["--out", b.to_str().unwrap()]), &b, 3);
    assert_status(&interrupted, 130);
    let text = stderr(&interrupted);
    let stopped_at = history_rows(&b);
    assert!(stopped_at < rows, "interrupted after {stopped_at} of {rows} steps: {text}");
    assert!(text.contains("strata: interrupt: stopping after the current step"), "{text}");
    assert!(text.contains("(summary.json: status `interrupted`, checkpoint in"), "{text}");
    assert!(
        text.contains(&format!("continue with: strata run {} --resume {}", scene.display(), b.display())),
        "{text}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(b.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "interrupted");
    assert_eq!(summary["counters"]["steps"], stopped_at);
    assert_eq!(checkpoints(&b), [format!("ckpt_{stopped_at:06}.bin")]);

    let resumed = output(run_command(&scene, &overrides, &["--resume", b.to_str().unwrap()]));
    assert_status(&resumed, 0);
    assert!(stderr(&resumed).contains(&format!("(step {stopped_at}, t = ")), "{}", stderr(&resumed));
    assert_same_results(&a, &b);
    std::fs::remove_dir_all(root).unwrap();
}

#[test]
fn killed_elastic_run_resumes_to_identical_results() {
    let root = temp_dir("elastic");
    kill_and_resume(&example_scene(), &wall_overrides(), &root);
    std::fs::remove_dir_all(root).unwrap();
}

/// With at most 3 Newton iterations the example needs 4 at `dt` = 0.1 and 3 at 0.025: every step
/// is cut, and the step the loop tries next (0.05, the last accepted step doubled) differs from
/// `time.dt`, so the resumed run must start from the saved step size to cut the same way.
#[test]
fn killed_run_with_step_cuts_resumes_to_identical_results() {
    let root = temp_dir("cuts");
    let mut overrides = wall_overrides();
    overrides[1] = "time.end=0.4".into();
    overrides.push("solver.max_iterations=3".into());
    kill_and_resume(&example_scene(), &overrides, &root);
    let newest = root.join("A/checkpoints").join(checkpoints(&root.join("A")).pop().unwrap());
    let checkpoint = decode_checkpoint(&std::fs::read(newest).unwrap()).unwrap();
    assert!(checkpoint.step_size < 0.1, "the next step size {} is time.dt", checkpoint.step_size);
    let history = std::fs::read_to_string(root.join("A/history.csv")).unwrap();
    // Every step is cut but the last, shortened to land on the end time.
    let uncut = history.lines().skip(1).filter(|row| row.split(',').nth(5) == Some("0")).count();
    assert!(uncut <= 1, "{uncut} steps without a cut:\n{history}");
    std::fs::remove_dir_all(root).unwrap();
}

#[test]
fn killed_fresh_concrete_run_resumes_to_identical_results() {
    let root = temp_dir("fresh");
    let scene = root.join("fresh.toml");
    std::fs::write(&scene, FRESH_SCENE).unwrap();
    kill_and_resume(&scene, &[], &root);
    std::fs::remove_dir_all(root).unwrap();
}

/// The PFEM print of example 02 (remeshing every step, contact with the bed and the moving
/// nozzle walls, inlet rows, scripted path and rate) resumes to identical results: the contact
/// set, the released nodes, the measure balance and the remesher's history (its alpha shape on
/// the first remesh only) are in the checkpoint.
#[test]
fn killed_pfem_print_resumes_to_identical_results() {
    let root = temp_dir("pfem");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/02_single_layer_2d/scene.toml");
    let overrides: Vec<String> =
        ["time.end=2.0", "output.every=10", "output.checkpoint_every=5"].iter().map(|s| s.to_string()).collect();
    kill_and_resume(&scene, &overrides, &root);
    std::fs::remove_dir_all(root).unwrap();
}

/// A layered print (example 04's study base, two short layers of 5 cm: the change at 1 s), killed
/// after checkpoints on both sides of the change, resumes to identical results: the layer plan,
/// the bodies (one not printed yet at the first checkpoints) and the cut state come back.
#[test]
fn killed_layered_print_resumes_to_identical_results() {
    let root = temp_dir("layers");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/04_three_layers_2d/study_base.toml");
    let overrides: Vec<String> =
        ["nozzle.length=0.05", "nozzle.layers=2", "time.end=1.5", "output.every=10", "output.checkpoint_every=20"]
            .iter()
            .map(|s| s.to_string())
            .collect();
    kill_and_resume(&scene, &overrides, &root);
    std::fs::remove_dir_all(root).unwrap();
}

/// A damaged newest checkpoint is skipped with a warning in favour of the one before, and the
/// result is still identical; resuming a completed run does nothing and says so; a comment-only
/// edit and another checkpoint interval resume; a checkpoint of another format version or of
/// other scene values (the changed keys named), a missing directory or no checkpoint at all are
/// invalid input (status 2).
#[test]
fn damaged_and_mismatched_checkpoints() {
    let root = temp_dir("damaged");
    let scene = example_scene();
    let overrides = wall_overrides();
    let (a, b) = (root.join("A"), root.join("B"));
    assert_status(&output(run_command(&scene, &overrides, &["--out", a.to_str().unwrap()])), 0);
    assert_eq!(checkpoints(&a), ["ckpt_000020.bin", "ckpt_000022.bin"]);
    copy_dir(&a, &b);
    // B is a run that was killed after its last checkpoint (it has no summary.json).
    let killed = || std::fs::remove_file(b.join("summary.json")).unwrap();
    killed();
    let newest = b.join("checkpoints/ckpt_000022.bin");
    let bytes = std::fs::read(&newest).unwrap();
    std::fs::write(&newest, &bytes[..bytes.len() - 100]).unwrap();
    let resumed = output(run_command(&scene, &overrides, &["--resume", b.to_str().unwrap()]));
    assert_status(&resumed, 0);
    let text = stderr(&resumed);
    assert!(
        text.contains("warning: skipping damaged checkpoint") && text.contains("ckpt_000022.bin: truncated"),
        "{text}"
    );
    assert!(text.contains("resuming from") && text.contains("ckpt_000020.bin (step 20"), "{text}");
    assert_same_results(&a, &b);

    // Resuming a completed run does nothing and says so.
    let history = std::fs::read(b.join("history.csv")).unwrap();
    let again = output(run_command(&scene, &overrides, &["--resume", b.to_str().unwrap()]));
    assert_status(&again, 0);
    assert!(
        stderr(&again).contains("already completed (summary.json: status `completed`, t = 2.4e0 s)"),
        "{}",
        stderr(&again)
    );
    assert_eq!(std::fs::read(b.join("history.csv")).unwrap(), history);
    killed();

    let resume = |overrides: &[String], dir: &Path| {
        let o = output(run_command(&scene, overrides, &["--resume", dir.to_str().unwrap()]));
        assert_status(&o, 2);
        stderr(&o)
    };
    // Other overrides: the changed key is named with both values.
    let mut other = overrides.clone();
    other[1] = "time.end=3.0".into();
    let e = resume(&other, &b);
    assert!(e.contains("ckpt_000022.bin: the checkpoint was written for") && e.contains("--set time.end=2.4"), "{e}");
    assert!(e.contains("the scene values differ now") && e.contains("--set time.end=3.0"), "{e}");
    assert!(e.contains("`time.end`: 2.4 → 3.0") && !e.contains("`mesh"), "{e}");
    // A comment-only edit of the scene file and another checkpoint interval resume.
    let copy = root.join("scene.toml");
    std::fs::write(&copy, std::fs::read_to_string(&scene).unwrap() + "\n# edited\n").unwrap();
    let mut interval = overrides.clone();
    interval[3] = "output.checkpoint_every=3".into();
    let o = output(run_command(&copy, &interval, &["--resume", b.to_str().unwrap()]));
    assert_status(&o, 0);
    assert!(stderr(&o).contains("resuming from"), "{}", stderr(&o));
    assert_same_results(&a, &b);
    killed();
    // A changed value in the scene file is named.
    let edited = std::fs::read_to_string(&scene).unwrap().replacen("density = 2070.0", "density = 2100.0", 1);
    std::fs::write(&copy, edited).unwrap();
    let o = output(run_command(&copy, &overrides, &["--resume", b.to_str().unwrap()]));
    assert_status(&o, 2);
    assert!(stderr(&o).contains("`materials.concrete.parameters.density`: 2070.0 → 2100.0"), "{}", stderr(&o));
    // Another format version.
    let newest = b.join("checkpoints").join(checkpoints(&b).pop().unwrap());
    let mut future = std::fs::read(&newest).unwrap();
    future[18] = FORMAT_VERSION as u8 + 1;
    std::fs::write(&newest, &future).unwrap();
    let e = resume(&overrides, &b);
    let reads = format!("this strata reads version {FORMAT_VERSION} only");
    assert!(e.contains(&format!("checkpoint format version {}; {reads}", FORMAT_VERSION + 1)), "{e}");
    // An older one.
    future[18] = FORMAT_VERSION as u8 - 1;
    std::fs::write(&newest, future).unwrap();
    let e = resume(&overrides, &b);
    assert!(e.contains(&format!("version {}; {reads} (an older strata wrote it", FORMAT_VERSION - 1)), "{e}");
    // Every checkpoint damaged.
    for name in checkpoints(&b) {
        std::fs::write(b.join("checkpoints").join(&name), b"strata-checkpoint\n").unwrap();
    }
    let e = resume(&overrides, &b);
    assert!(e.contains("every checkpoint file is damaged") && e.contains("truncated header"), "{e}");
    // No checkpoints, no directory.
    std::fs::remove_dir_all(b.join("checkpoints")).unwrap();
    assert!(resume(&overrides, &b).contains("checkpoints: no checkpoint directory"));
    let missing = root.join("missing");
    assert!(resume(&overrides, &missing).contains("missing: no such directory"));
    // --resume names the output directory: --out with it is a usage error.
    let o = output(run_command(&scene, &overrides, &["--resume", a.to_str().unwrap(), "--out", "x"]));
    assert_status(&o, 2);
    assert!(stderr(&o).contains("cannot be used with"), "{}", stderr(&o));
    // A fresh run into a directory removes the old run's checkpoints.
    assert_status(&output(run_command(&scene, &overrides[..3], &["--out", a.to_str().unwrap()])), 0);
    assert!(checkpoints(&a).is_empty());
    // A negative interval is invalid input.
    let o = output(run_command(&scene, &["output.checkpoint_minutes=-1".into()], &["--out", a.to_str().unwrap()]));
    assert_status(&o, 2);
    assert!(
        stderr(&o).contains("output.checkpoint_minutes must be a number of minutes >= 0 (and at most 3e17), got -1")
    );
    std::fs::remove_dir_all(root).unwrap();
}

/// Copies the files of `from` (and its subdirectories) into `to`.
fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).unwrap();
        }
    }
}

/// The simulation of scene file `path` with `overrides`, at t = 0.
fn simulation(path: &Path, overrides: &[String]) -> Simulation {
    let scene = load_scene(path, overrides).unwrap();
    let (file, dir) = (path.display().to_string(), scene_dir(path));
    let mut registry = strata_cli::default_registry();
    load_libraries(&scene.libraries, &file, &dir, &mut registry).unwrap();
    let built = build(&scene, &file, &dir, &registry).unwrap();
    Simulation::new(built.model, built.plugins, built.settings).unwrap()
}

/// The bytes of `state` in a checkpoint file, without its phase times (wall-clock measurements)
/// and pattern builds (a restored simulation builds its linear system once more).
fn state_bytes(mut state: SimulationState) -> Vec<u8> {
    state.phase_times = PhaseTimes::default();
    state.counters.pattern_builds = 0;
    let scene = SceneIdentity::new("scene.toml", &Default::default(), &[]);
    encode_checkpoint(&Checkpoint { scene, step_size: 0.1, output: OutputState::default(), state })
}

/// Advances `sim` by `steps` steps of `dt`.
fn advance(sim: &mut Simulation, steps: usize, dt: f64) {
    for _ in 0..steps {
        sim.advance(dt).unwrap();
    }
}

/// After `steps` steps of the scene: capture → encode → decode → restore into a new simulation
/// of the same scene gives back the same state, bit for bit, and both then advance identically.
fn assert_state_round_trips(path: &Path, overrides: &[String], steps: usize, dt: f64) -> SimulationState {
    let mut original = simulation(path, overrides);
    advance(&mut original, steps, dt);
    let state = original.capture_state().unwrap();
    let bytes = state_bytes(state.clone());
    let decoded = decode_checkpoint(&state_bytes(state.clone())).unwrap();
    let mut restored = simulation(path, overrides);
    restored.restore_state(decoded.state).unwrap();
    assert!(state_bytes(restored.capture_state().unwrap()) == bytes, "{}: restore changed the state", path.display());
    advance(&mut original, 3, dt);
    advance(&mut restored, 3, dt);
    assert!(
        state_bytes(original.capture_state().unwrap()) == state_bytes(restored.capture_state().unwrap()),
        "{}: the restored simulation advanced differently",
        path.display()
    );
    state
}

/// The cut log and a recorded failure of the structure (a run that goes on after it) survive
/// capture → file → restore: a resumed run keeps reporting them.
#[test]
fn failure_and_cut_log_round_trip() {
    let mut original = simulation(&example_scene(), &wall_overrides());
    advance(&mut original, 2, 0.1);
    original.cut_log.push(CutRecord { step: 2, time: 0.1, dt: 0.05, reason: "linear solver: singular".into() });
    original.failure = Some(FailureEvent {
        kind: FailureKind::LimitPoint,
        time: 0.2,
        step: 2,
        layers: 3,
        layer: 2,
        detail: "no equilibrium after 7 attempts".into(),
        evidence: Some(LimitPointEvidence {
            kind: EvidenceKind::GrowingDisplacementRate,
            detail: "1e-3 → 2e-3 → 5e-3 m/s".into(),
        }),
        mode: None,
    });
    original.structure.displacement_rates = vec![1e-3, 2e-3, 5e-3];
    original.structure.stability_unchecked_steps = 1;
    let decoded = decode_checkpoint(&state_bytes(original.capture_state().unwrap())).unwrap();
    let mut restored = simulation(&example_scene(), &wall_overrides());
    restored.restore_state(decoded.state).unwrap();
    assert_eq!(restored.cut_log, original.cut_log);
    assert_eq!(restored.failure, original.failure);
    assert_eq!(restored.structure, original.structure);
}

#[test]
fn simulation_state_round_trips_exactly() {
    let root = temp_dir("state");
    assert_state_round_trips(&example_scene(), &wall_overrides(), 4, 0.1);
    let fresh = root.join("fresh.toml");
    std::fs::write(&fresh, FRESH_SCENE).unwrap();
    let state = assert_state_round_trips(&fresh, &[], 14, 0.1);
    // The state that was saved has flowed (γ > 0, `yielded`) and aged (φ > 1) at some points.
    let points = &state.materials[0].points;
    assert!(points.iter().any(|p| p[12] > 0.0) && points.iter().any(|p| p[13] == 1.0), "no point flowed");
    assert!(points.iter().all(|p| p[10] > 1.0), "the moduli did not age");
    assert!(state.acceleration.iter().any(|a| *a != 0.0));

    // A law loaded from a plugin library (its state: the plugin's values and F).
    let library = strata_dylib::testing::cdylib("rust_abi_elastic").expect("the Rust example plugin");
    let name = strata_dylib::testing::library_file_name("rust_abi_elastic");
    std::fs::copy(library, root.join(&name)).unwrap();
    let scene = std::fs::read_to_string(example_scene())
        .unwrap()
        .replacen("law = \"log_strain_elastic\"", "law = \"rust_log_strain_elastic\"", 1)
        .replacen("[mesh]", &format!("libraries = [\"{name}\"]\n\n[mesh]"), 1);
    let plugin_scene = root.join("plugin.toml");
    std::fs::write(&plugin_scene, scene).unwrap();
    let state = assert_state_round_trips(&plugin_scene, &wall_overrides(), 4, 0.1);
    assert_eq!(state.materials[0].law, "rust_log_strain_elastic");
    assert_eq!(state.materials[0].points[0].len(), 18, "9 values of F and the plugin's 9");
    std::fs::remove_dir_all(root).unwrap();
}
