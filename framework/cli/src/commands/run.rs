//! `strata run SCENE`: run and write the output directory, with checkpoints (every 10 wall
//! minutes unless the scene says otherwise, and on an interrupt); `--resume DIR` continues a run
//! from the newest intact checkpoint in `DIR`.

use crate::Failure;
use crate::exit::{INTERRUPTED, INVALID_INPUT, RUN_STOPPED};
use crate::progress::Progress;
use std::path::{Path, PathBuf};
use strata::engine::{CheckpointPolicy, Observer, RunError, RunOptions, Simulation, StepFailure, StepReport, run_with};
use strata::output::{RESUMABLE_KEYS, RunWriter, SceneIdentity, load_latest_checkpoint};
use strata::plugin::Registry;
use strata::scene::{load_scene, load_scene_table};

/// Default output directory: `out/<stem>/`, with the parent directory's name for files called
/// `scene.toml` (so `examples/01_elastic_wall/scene.toml` → `out/01_elastic_wall/`).
fn default_out(scene: &Path) -> PathBuf {
    strata::output::default_out_dir(scene, "scene")
}

/// Writer and progress display together.
struct CliObserver {
    writer: RunWriter,
    progress: Progress,
}

impl Observer for CliObserver {
    fn started(&mut self, sim: &Simulation) -> Result<(), String> {
        self.writer.started(sim)
    }
    fn next_instant(&self, time: f64) -> Option<f64> {
        self.writer.next_instant(time)
    }
    fn step_done(&mut self, sim: &Simulation, report: &StepReport) -> Result<(), String> {
        self.progress.step(sim, report);
        self.writer.step_done(sim, report)
    }
    fn finished(&mut self, sim: &Simulation, failure: Option<&StepFailure>) -> Result<(), String> {
        self.progress.finish();
        self.writer.finished(sim, failure)
    }
    fn checkpoint(&mut self, sim: &Simulation, next_dt: f64) -> Result<(), String> {
        self.writer.checkpoint(sim, next_dt)
    }
    fn stop_requested(&self) -> bool {
        crate::interrupt::requested()
    }
    fn interrupted(&mut self, sim: &Simulation, next_dt: f64) -> Result<(), String> {
        self.progress.finish();
        self.writer.interrupted(sim, next_dt)
    }
}

/// Invalid input: exit status 2.
fn invalid(message: String) -> Failure {
    Failure { status: INVALID_INPUT, message }
}

/// `Some(time reached)` when `dir/summary.json` says the run there completed.
fn completed_run(dir: &Path) -> Option<f64> {
    let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    let summary: serde_json::Value = serde_json::from_str(&text).ok()?;
    (summary["status"] == "completed").then(|| summary["time_reached"].as_f64().unwrap_or(f64::NAN))
}

/// The command that continues the run of `path` with `overrides` in `dir`.
fn resume_command(path: &Path, overrides: &[String], dir: &Path) -> String {
    let sets: String = overrides.iter().map(|o| format!(" --set {o}")).collect();
    format!("strata run {} --resume {}{sets}", path.display(), dir.display())
}

/// Runs a scene into `out` (default: [`default_out`]), or, with `resume`, continues the run in
/// that directory from its newest intact checkpoint. Invalid input, a missing directory or
/// checkpoint, a checkpoint of another format version or of other scene values (the changed keys
/// are listed) → status 2; a run that stops → status 1; an interrupt → status 130, after a
/// checkpoint and `summary.json`. Resuming a run whose `summary.json` says it completed does
/// nothing and says so.
pub fn run(
    path: &Path,
    out: Option<PathBuf>,
    resume: Option<PathBuf>,
    overrides: &[String],
    registry: Registry,
    allow_large: bool,
) -> Result<(), Failure> {
    if let Some(dir) = &resume
        && !dir.is_dir()
    {
        return Err(invalid(format!(
            "{}: no such directory (--resume takes the output directory of an earlier run)",
            dir.display()
        )));
    }
    if let Some(dir) = &resume
        && let Some(time) = completed_run(dir)
    {
        eprintln!(
            "strata: the run in {} already completed (summary.json: status `completed`, t = {time:e} s): nothing \
             to resume",
            dir.display()
        );
        return Ok(());
    }
    crate::interrupt::install("a checkpoint and summary.json");
    let (built, _) = super::build_scene(path, overrides, registry, allow_large)?;
    let output = load_scene(path, overrides).map_err(|e| invalid(e.to_string()))?.output;
    let mut policy = CheckpointPolicy::new(output.checkpoint_every, output.checkpoint_minutes())
        .map_err(|e| invalid(format!("{}: output.checkpoint_minutes {e}", path.display())))?;
    let table = load_scene_table(path, overrides).map_err(|e| invalid(e.to_string()))?;
    let scene = SceneIdentity::new(&path.display().to_string(), &table, overrides);
    let dir = resume.clone().or(out).unwrap_or_else(|| default_out(path));
    let control = built.control;
    let mut sim = Simulation::new(built.model, built.plugins, built.settings)
        .map_err(|e| invalid(format!("{}: {e}", path.display())))?;
    let mut writer =
        RunWriter::new(&dir, built.output_every, built.probes.clone(), built.effects, built.plugin_names.clone())
            .with_source(&path.display().to_string(), overrides)
            .with_instants(&built.output_at);
    let mut step_size = None;
    if resume.is_some() {
        let loaded = load_latest_checkpoint(&dir.join("checkpoints")).map_err(invalid)?;
        for skipped in &loaded.skipped {
            eprintln!("warning: skipping damaged checkpoint {skipped}");
        }
        let file = loaded.path.display();
        let checkpoint = loaded.checkpoint;
        if checkpoint.scene.hash != scene.hash {
            let changes = checkpoint.scene.changes(&scene);
            return Err(invalid(format!(
                "{file}: the checkpoint was written for {}, and the scene values differ now ({}):\n  {}\nresume with \
                 the values of the checkpoint's run (comments, formatting and {} may differ)",
                checkpoint.scene.describe(),
                scene.describe(),
                changes.join("\n  "),
                RESUMABLE_KEYS.join(", ")
            )));
        }
        let h = checkpoint.step_size;
        if !(h > 0.0 && h <= control.dt) {
            return Err(invalid(format!("{file}: step size {h:e} is not in (0, time.dt = {:e}]", control.dt)));
        }
        let step = checkpoint.state.step;
        sim.restore_state(checkpoint.state).map_err(|e| invalid(format!("{file}: {e}")))?;
        eprintln!("strata: resuming from {file} (step {step}, t = {:e} s)", sim.time);
        writer = writer.resuming(step, checkpoint.output);
        step_size = Some(h);
    }
    // Every run can write checkpoints (periodic ones by `policy`, and one on an interrupt) unless
    // a material law cannot save its states; that is an error only when the scene asks for them.
    let checkpoints = sim.capture_state().map(|_| ());
    let saved = if checkpoints.is_ok() {
        format!("checkpoint in {}", dir.join("checkpoints").display())
    } else {
        "no checkpoint: a material law cannot save its states".to_string()
    };
    match checkpoints {
        Ok(()) => writer = writer.with_checkpoints(scene),
        Err(e) if output.checkpoints_requested() => {
            return Err(invalid(format!("{}: output.checkpoint_every/checkpoint_minutes: {e}", path.display())));
        }
        Err(e) => {
            eprintln!("warning: this run writes no checkpoints (an interrupted run cannot be resumed): {e}");
            policy = CheckpointPolicy::default();
        }
    }
    let mut observer = CliObserver { writer, progress: Progress::new(sim.time, control.end_time) };
    eprintln!("strata: {} → {}", path.display(), dir.display());
    match run_with(&mut sim, control, RunOptions { checkpoints: policy, step_size }, &mut observer) {
        Ok(()) => {
            for w in sim.structure_warnings() {
                eprintln!("WARNING: {w}");
            }
            if let Some(f) = &sim.failure {
                eprintln!(
                    "the structure failed (a physical result, not an error): {} at t = {:.6e} s with {} layers printed \
                     (layer {}): {}",
                    f.kind.name(),
                    f.time,
                    f.layers,
                    f.layer,
                    f.detail
                );
                if let Some(e) = &f.evidence {
                    eprintln!("evidence of the limit point ({}): {}", e.kind.name(), e.detail);
                }
                if let Some(m) = &f.mode {
                    eprintln!(
                        "buckling mode: {} ({:.0} nodes take part, {:.0} % of its deformation in yielded \
                         material), the VTU point field `buckling_mode` of the last step (eigenvalue of the tangent \
                         {:.3e} N/m after {} Lanczos steps)",
                        m.mechanism.name(),
                        m.participating_nodes,
                        100.0 * m.yielded_share,
                        m.eigenvalue,
                        m.iterations
                    );
                }
            }
            eprintln!(
                "done: {} steps, {} Newton iterations, {} cuts; output in {}",
                sim.counters.steps,
                sim.counters.newton_iterations,
                sim.counters.cuts,
                dir.display()
            );
            Ok(())
        }
        Err(RunError::Step(f)) => {
            for w in sim.structure_warnings() {
                eprintln!("WARNING: {w}");
            }
            Err(Failure {
                status: RUN_STOPPED,
                message: format!(
                    "the run stopped at t = {:e} s (results so far are in {}):\n{f}",
                    sim.time,
                    dir.display()
                ),
            })
        }
        Err(RunError::Observer(e)) => Err(Failure { status: RUN_STOPPED, message: format!("writing output: {e}") }),
        Err(RunError::Interrupted(time)) => Err(Failure {
            status: INTERRUPTED,
            message: format!(
                "interrupted at t = {time:e} s of {:e} s, step {} (summary.json: status `interrupted`, {saved}); \
                 continue with: {}",
                control.end_time,
                sim.step,
                resume_command(path, overrides, &dir)
            ),
        }),
    }
}
