//! `strata run SCENE`: run and write the output directory.

use crate::Failure;
use crate::progress::Progress;
use std::path::{Path, PathBuf};
use strata::engine::{Observer, RunError, Simulation, StepFailure, StepReport, run as run_scene};
use strata::output::RunWriter;
use strata::plugin::Registry;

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
    fn step_done(&mut self, sim: &Simulation, report: &StepReport) -> Result<(), String> {
        self.progress.step(sim, report);
        self.writer.step_done(sim, report)
    }
    fn finished(&mut self, sim: &Simulation, failure: Option<&StepFailure>) -> Result<(), String> {
        self.progress.finish();
        self.writer.finished(sim, failure)
    }
}

/// Runs a scene.
pub fn run(path: &Path, out: Option<PathBuf>, overrides: &[String], registry: Registry) -> Result<(), Failure> {
    let built = super::build_scene(path, overrides, registry)?;
    let dir = out.unwrap_or_else(|| default_out(path));
    let end = built.control.end_time;
    let mut observer = CliObserver {
        writer: RunWriter::new(
            &dir,
            built.output_every,
            built.probes.clone(),
            built.effects,
            built.plugin_names.clone(),
        ),
        progress: Progress::new(end),
    };
    let control = built.control;
    let mut sim = Simulation::new(built.model, built.plugins, built.settings)
        .map_err(|e| Failure { status: 2, message: format!("{}: {e}", path.display()) })?;
    eprintln!("strata: {} → {}", path.display(), dir.display());
    match run_scene(&mut sim, control, &mut observer) {
        Ok(()) => {
            eprintln!(
                "done: {} steps, {} Newton iterations, {} cuts; output in {}",
                sim.counters.steps,
                sim.counters.newton_iterations,
                sim.counters.cuts,
                dir.display()
            );
            Ok(())
        }
        Err(RunError::Step(f)) => Err(Failure {
            status: 1,
            message: format!("the run stopped at t = {:e} s (results so far are in {}):\n{f}", sim.time, dir.display()),
        }),
        Err(RunError::Observer(e)) => Err(Failure { status: 1, message: format!("writing output: {e}") }),
    }
}
