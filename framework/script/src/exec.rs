//! Executing runs in-process: one scene per run, `jobs` runs at a time on their own threads,
//! each inside a rayon pool of `max(1, cores / jobs)` threads, panics caught; and the per-run
//! `run.json` that resume reads.

use crate::plan::RunSpec;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Instant;
use strata::engine::{Observer, RunError, Simulation, StepFailure, StepReport, run};
use strata::output::{RunWriter, write_atomic};
use strata::plugin::Registry;
use strata::scene::{build, load_libraries, load_scene, scene_dir};

/// Whether the user asked the study to stop (SIGINT or SIGTERM): polled after every accepted
/// step of a run and before a worker starts the next run.
pub type StopRequest = fn() -> bool;

/// A [`StopRequest`] that never asks (library use, tests).
pub fn never_stop() -> bool {
    false
}

/// How a run ended.
#[derive(Debug, Clone)]
pub(crate) struct Outcome {
    /// `None`: completed.
    pub error: Option<String>,
    /// Stopped on a [`StopRequest`] after an accepted step (`error` says when); its
    /// `summary.json` says `interrupted` and a later invocation runs it again from the start.
    pub interrupted: bool,
    /// Wall time of load, build and run, s.
    pub wall_seconds: f64,
}

/// Folder of a run.
pub(crate) fn run_dir(out: &Path, label: &str) -> PathBuf {
    out.join("runs").join(label)
}

/// Writes `run.json`: label, overrides, hash, and the status (`running`, `completed`, `failed`,
/// `interrupted`).
pub(crate) fn write_run_json(dir: &Path, base: &Path, spec: &RunSpec, status: &str, outcome: Option<&Outcome>) {
    let set: serde_json::Map<String, serde_json::Value> =
        spec.set.iter().map(|(k, v)| (k.clone(), crate::host::toml_to_json(v))).collect();
    let json = serde_json::json!({
        "label": spec.label,
        "base": base.display().to_string(),
        "set": set,
        "overrides": spec.overrides,
        "hash": spec.hash,
        "status": status,
        "wall_seconds": outcome.map(|o| o.wall_seconds),
        "error": outcome.and_then(|o| o.error.clone()),
    });
    let text = serde_json::to_string_pretty(&json).unwrap_or_default();
    if let Err(e) = write_atomic(&dir.join("run.json"), text.as_bytes()) {
        eprintln!("strata study: {}: cannot write run.json: {e}", dir.display());
    }
}

/// `Some(wall_seconds)` when `dir` holds a run of the same hash whose `run.json` and
/// `summary.json` both say `completed`.
pub(crate) fn completed_before(dir: &Path, spec: &RunSpec) -> Option<f64> {
    let read = |name: &str| -> Option<serde_json::Value> {
        serde_json::from_str(&std::fs::read_to_string(dir.join(name)).ok()?).ok()
    };
    let record = read("run.json")?;
    let summary = read("summary.json")?;
    let same = record["hash"].as_str() == Some(spec.hash.as_str())
        && record["status"] == "completed"
        && summary["status"] == "completed";
    same.then(|| record["wall_seconds"].as_f64().unwrap_or(f64::NAN))
}

/// The run's writer, stopping the run when the study is asked to stop.
struct StudyObserver {
    writer: RunWriter,
    stop: StopRequest,
}

impl Observer for StudyObserver {
    fn started(&mut self, sim: &Simulation) -> Result<(), String> {
        self.writer.started(sim)
    }
    fn next_instant(&self, time: f64) -> Option<f64> {
        self.writer.next_instant(time)
    }
    fn step_done(&mut self, sim: &Simulation, report: &StepReport) -> Result<(), String> {
        self.writer.step_done(sim, report)
    }
    fn finished(&mut self, sim: &Simulation, failure: Option<&StepFailure>) -> Result<(), String> {
        self.writer.finished(sim, failure)
    }
    fn stop_requested(&self) -> bool {
        (self.stop)()
    }
    fn interrupted(&mut self, sim: &Simulation, next_dt: f64) -> Result<(), String> {
        self.writer.interrupted(sim, next_dt)
    }
}

/// How [`execute`] failed.
enum Stopped {
    /// Invalid scene, failed step, output error: the message.
    Failed(String),
    /// Interrupted at this time, s.
    Interrupted(f64),
}

/// Loads, builds and runs one scene into `dir`.
fn execute(
    base: &Path,
    spec: &RunSpec,
    dir: &Path,
    registry: &(dyn Fn() -> Registry + Sync),
    stop: StopRequest,
) -> Result<(), Stopped> {
    let file = base.display().to_string();
    let scene_dir = scene_dir(base);
    let scene = load_scene(base, &spec.overrides).map_err(|e| Stopped::Failed(e.to_string()))?;
    let mut registry = registry();
    load_libraries(&scene.libraries, &file, &scene_dir, &mut registry).map_err(|e| Stopped::Failed(e.to_string()))?;
    let built = build(&scene, &file, &scene_dir, &registry).map_err(|e| Stopped::Failed(e.to_string()))?;
    let writer = RunWriter::new(dir, built.output_every, built.probes, built.effects, built.plugin_names)
        .with_source(&file, &spec.overrides)
        .with_instants(&built.output_at);
    let mut observer = StudyObserver { writer, stop };
    let control = built.control;
    let mut sim = Simulation::new(built.model, built.plugins, built.settings)
        .map_err(|e| Stopped::Failed(format!("{file}: {e}")))?;
    match run(&mut sim, control, &mut observer) {
        Ok(()) => Ok(()),
        Err(RunError::Step(f)) => Err(Stopped::Failed(format!("the run stopped at t = {:e} s: {f}", sim.time))),
        Err(RunError::Observer(e)) => Err(Stopped::Failed(format!("writing output: {e}"))),
        Err(RunError::Interrupted(t)) => Err(Stopped::Interrupted(t)),
    }
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".into())
}

/// One run from a clean folder to its final `run.json`.
pub(crate) fn run_one(
    base: &Path,
    out: &Path,
    spec: &RunSpec,
    registry: &(dyn Fn() -> Registry + Sync),
    stop: StopRequest,
) -> Outcome {
    let start = Instant::now();
    let dir = run_dir(out, &spec.label);
    let prepared = (|| {
        if dir.exists() {
            std::fs::remove_dir_all(&dir)?;
        }
        std::fs::create_dir_all(&dir)
    })();
    if let Err(e) = prepared {
        return Outcome { error: Some(format!("{}: {e}", dir.display())), interrupted: false, wall_seconds: 0.0 };
    }
    write_run_json(&dir, base, spec, "running", None);
    let result = catch_unwind(AssertUnwindSafe(|| execute(base, spec, &dir, registry, stop)))
        .unwrap_or_else(|p| Err(Stopped::Failed(format!("panic: {}", panic_message(p.as_ref())))));
    let wall_seconds = start.elapsed().as_secs_f64();
    let (outcome, status) = match result {
        Ok(()) => (Outcome { error: None, interrupted: false, wall_seconds }, "completed"),
        Err(Stopped::Failed(e)) => (Outcome { error: Some(e), interrupted: false, wall_seconds }, "failed"),
        Err(Stopped::Interrupted(t)) => {
            let error = Some(format!("interrupted at t = {t:e} s"));
            (Outcome { error, interrupted: true, wall_seconds }, "interrupted")
        }
    };
    write_run_json(&dir, base, spec, status, Some(&outcome));
    outcome
}

/// Rayon threads for each of `jobs` concurrent runs on `cores` cores.
pub(crate) fn threads_per_job(cores: usize, jobs: usize) -> usize {
    (cores / jobs.max(1)).max(1)
}

/// Runs `todo` (indices into `specs`) with `jobs` worker threads, each with a rayon pool of
/// `threads` threads; calls `done(index, outcome)` on the calling thread as runs finish. After
/// `stop` says so, the running runs stop after their current step and no further run starts
/// (those get no `done` call).
pub(crate) fn execute_all(
    base: &Path,
    out: &Path,
    specs: &[RunSpec],
    todo: &[usize],
    jobs: usize,
    threads: usize,
    registry: &(dyn Fn() -> Registry + Sync),
    stop: StopRequest,
    mut done: impl FnMut(usize, Outcome),
) {
    let next = AtomicUsize::new(0);
    let (tx, rx) = mpsc::channel::<(usize, Outcome)>();
    std::thread::scope(|s| {
        for w in 0..jobs.min(todo.len()) {
            let tx = tx.clone();
            let next = &next;
            s.spawn(move || {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .thread_name(move |i| format!("study-{w}-{i}"))
                    .build();
                while !stop() {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&index) = todo.get(k) else { break };
                    let spec = &specs[index];
                    let outcome = match &pool {
                        Ok(pool) => pool.install(|| run_one(base, out, spec, registry, stop)),
                        Err(e) => Outcome {
                            error: Some(format!("cannot start a thread pool: {e}")),
                            interrupted: false,
                            wall_seconds: 0.0,
                        },
                    };
                    if tx.send((index, outcome)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        for (index, outcome) in rx {
            done(index, outcome);
        }
    });
}
