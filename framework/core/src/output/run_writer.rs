//! The observer that writes a run's directory: `result.pvd` + `steps/step_NNNNN.vtu`,
//! `history.csv`, `summary.json` and, when the time loop asks, `checkpoints/ckpt_NNNNNN.bin`; and
//! that continues such a directory when a run resumes from a checkpoint. With
//! `[nozzle.layer_bodies]` it also writes `layers/` ([`super::layers`]).

use super::checkpoint::{Checkpoint, OutputState, clear_checkpoints, write_checkpoint};
use super::history::probe_value;
use super::scene_identity::SceneIdentity;
use super::{
    History, HistoryLayout, PvdSeries, VtuData, VtuField, VtuMesh, step_fields, summarize, write_atomic, write_vtu,
};
use crate::engine::{Observer, Simulation, StepFailure, StepReport};
use crate::plugin::LinearSolverStats;
use crate::scene::{Effects, Probe};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Writes the output of a run into a directory.
pub struct RunWriter {
    dir: PathBuf,
    every: usize,
    /// The user-named instants (`output.at`), s: a VTU frame is written at each.
    instants: Vec<f64>,
    pvd: PvdSeries,
    history: Option<History>,
    probes: Vec<Probe>,
    effects: Effects,
    plugins: Vec<(String, String)>,
    started: Instant,
    last_written: Option<usize>,
    output_seconds: f64,
    /// The scene checkpoints are written for (`None`: checkpoints are refused).
    scene: Option<SceneIdentity>,
    /// The checkpoint step and output state of a resumed run (taken by `started`).
    resume: Option<(usize, OutputState)>,
    /// The scene file and its `--set` overrides, for `summary.json`.
    source: Option<(String, Vec<String>)>,
    /// Wall time and linear-solver statistics of the run before it resumed.
    earlier_wall_seconds: f64,
    earlier_solver: LinearSolverStats,
    /// The layer post-processing of a layered print (`None` without `[nozzle.layer_bodies]`).
    layers: Option<super::layers::LayerPost>,
}

impl RunWriter {
    /// A writer into `dir` (created if missing), writing a VTU every `every` steps (0: first and
    /// last only).
    pub fn new(dir: &Path, every: usize, probes: Vec<Probe>, effects: Effects, plugins: Vec<(String, String)>) -> Self {
        Self {
            dir: dir.to_path_buf(),
            every,
            instants: Vec::new(),
            pvd: PvdSeries::new(dir.join("result.pvd")),
            history: None,
            probes,
            effects,
            plugins,
            started: Instant::now(),
            last_written: None,
            output_seconds: 0.0,
            scene: None,
            resume: None,
            source: None,
            earlier_wall_seconds: 0.0,
            earlier_solver: LinearSolverStats::default(),
            layers: None,
        }
    }

    /// Also writes a VTU frame at every instant of `instants` (s, increasing: `output.at`), on
    /// which the time loop lands a step ([`Observer::next_instant`]).
    pub fn with_instants(mut self, instants: &[f64]) -> Self {
        self.instants = instants.to_vec();
        self
    }

    /// The position in `output.at` of the named instant the step that ended at `time` landed on,
    /// if any: equal up to the round-off of summing the steps (compared to 1e-9 of the instant,
    /// at least of 1 s).
    fn named_instant(&self, time: f64) -> Option<usize> {
        self.instants.iter().position(|&t| (time - t).abs() <= 1e-9 * t.abs().max(1.0))
    }

    /// Names the scene file and its `--set` overrides in `summary.json`.
    pub fn with_source(mut self, scene: &str, overrides: &[String]) -> Self {
        self.source = Some((scene.to_string(), overrides.to_vec()));
        self
    }

    /// Lets the writer write checkpoints (when [`Observer::checkpoint`] is called) for `scene`.
    pub fn with_checkpoints(mut self, scene: SceneIdentity) -> Self {
        self.scene = Some(scene);
        self
    }

    /// Continues the directory of a run resumed from a checkpoint of step `step` instead of
    /// starting it afresh: [`Observer::started`] then keeps `history.csv` up to `step`, restores
    /// `result.pvd` to `output.pvd`, removes the checkpoints of later steps and writes no initial
    /// VTU; `summary.json` adds the wall time and solver statistics of `output` to this run's.
    pub fn resuming(mut self, step: usize, output: OutputState) -> Self {
        self.last_written = output.last_written;
        self.output_seconds = output.output_seconds;
        self.earlier_wall_seconds = output.wall_seconds;
        self.earlier_solver = output.linear_solver;
        self.resume = Some((step, output));
        self
    }

    /// The directory of the checkpoint files.
    fn checkpoint_dir(&self) -> PathBuf {
        self.dir.join("checkpoints")
    }

    /// Wall time of the whole run (before a resume included), s.
    fn wall_seconds(&self) -> f64 {
        self.earlier_wall_seconds + self.started.elapsed().as_secs_f64()
    }

    /// The linear-solver statistics of the whole run (before a resume included).
    fn solver_stats(&self, sim: &Simulation) -> LinearSolverStats {
        add_stats(&self.earlier_solver, &sim.plugins.linear_solver.stats())
    }

    fn write_step(&mut self, sim: &Simulation) -> Result<(), String> {
        let name = format!("steps/step_{:05}.vtu", sim.step);
        let fields = step_fields(sim);
        let point_data = as_vtu(&fields.point);
        let mut cell_data = as_vtu(&fields.cell);
        cell_data.push(VtuField { name: "block_id", components: 1, data: VtuData::Int32(&fields.block_id) });
        let mesh = &sim.model.mesh;
        let vtu = VtuMesh { dim: mesh.dim, points: &mesh.nodes, cells: &mesh.cells };
        let path = self.dir.join(&name);
        write_vtu(&path, &vtu, &point_data, &cell_data).map_err(|e| format!("{}: {e}", path.display()))?;
        self.pvd.push(sim.time, &name).map_err(|e| format!("{}: {e}", self.dir.join("result.pvd").display()))?;
        self.last_written = Some(sim.step);
        Ok(())
    }

    /// Writes `summary.json`; `interrupted`: with status `interrupted` (the run was stopped on
    /// request after an accepted step and can be resumed).
    fn write_summary(&self, sim: &Simulation, failure: Option<String>, interrupted: bool) -> Result<(), String> {
        let mut summary =
            summarize(sim, self.wall_seconds(), self.output_seconds, self.effects, &self.plugins, failure);
        summary.linear_solver = self.solver_stats(sim);
        summary.layers = self.layers.as_ref().map(super::layers::LayerPost::summary);
        if let Some((scene, overrides)) = &self.source {
            summary.scene = Some(scene.clone());
            summary.overrides = overrides.clone();
        }
        summary.probes = self
            .probes
            .iter()
            .map(|p| (p.name.clone(), probe_value(sim, p.quantity, p.nearest_node(&sim.initial_positions))))
            .collect();
        if interrupted {
            summary.status = "interrupted".into();
        }
        let json = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
        let path = self.dir.join("summary.json");
        write_atomic(&path, json.as_bytes()).map_err(|e| format!("{}: {e}", path.display()))
    }
}

/// Removes the temporary files that [`write_atomic`] leaves when a process is killed mid-write
/// (`.<name>.<pid>.<n>.tmp`) from `dir`.
fn remove_temporaries(dir: &Path) -> std::io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if name.starts_with('.') && name.ends_with(".tmp") && entry.file_type()?.is_file() {
            std::fs::remove_file(entry.path())?;
        }
    }
    Ok(())
}

/// An I/O error with the file it happened on.
fn at(path: &Path, e: std::io::Error) -> String {
    format!("{}: {e}", path.display())
}

/// The sum of two sets of linear-solver statistics.
fn add_stats(a: &LinearSolverStats, b: &LinearSolverStats) -> LinearSolverStats {
    let LinearSolverStats {
        symbolic_factorizations,
        numeric_factorizations,
        solves,
        symbolic_seconds,
        numeric_seconds,
        solve_seconds,
        lu_fallbacks,
    } = *a;
    LinearSolverStats {
        symbolic_factorizations: symbolic_factorizations + b.symbolic_factorizations,
        numeric_factorizations: numeric_factorizations + b.numeric_factorizations,
        solves: solves + b.solves,
        symbolic_seconds: symbolic_seconds + b.symbolic_seconds,
        numeric_seconds: numeric_seconds + b.numeric_seconds,
        solve_seconds: solve_seconds + b.solve_seconds,
        lu_fallbacks: lu_fallbacks + b.lu_fallbacks,
    }
}

/// Borrowed VTU fields of owned `(name, components, values)` arrays.
fn as_vtu(list: &[(String, usize, Vec<f64>)]) -> Vec<VtuField<'_>> {
    list.iter().map(|(n, c, v)| VtuField { name: n, components: *c, data: VtuData::Float64(v) }).collect()
}

impl Observer for RunWriter {
    fn next_instant(&self, time: f64) -> Option<f64> {
        self.instants.iter().copied().find(|&t| t > time)
    }

    fn started(&mut self, sim: &Simulation) -> Result<(), String> {
        let steps = self.dir.join("steps");
        std::fs::create_dir_all(&steps).map_err(|e| format!("{}: {e}", steps.display()))?;
        let path = self.dir.join("history.csv");
        let checkpoints = self.checkpoint_dir();
        self.started = Instant::now();
        self.layers = super::layers::LayerPost::new(sim)?;
        match self.resume.take() {
            Some((step, output)) => {
                self.history = Some(
                    History::resume(&path, self.probes.clone(), HistoryLayout::of(sim), sim.dim(), step)
                        .map_err(|e| at(&path, e))?,
                );
                let pvd = self.dir.join("result.pvd");
                self.pvd = PvdSeries::resume(&pvd, output.pvd).map_err(|e| at(&pvd, e))?;
                clear_checkpoints(&checkpoints, Some(step)).map_err(|e| at(&checkpoints, e))?;
                let layers = self.dir.join("layers");
                for dir in [&self.dir, &steps, &layers] {
                    if dir.is_dir() {
                        remove_temporaries(dir).map_err(|e| at(dir, e))?;
                    }
                }
                self.output_seconds += self.started.elapsed().as_secs_f64();
                Ok(())
            }
            None => {
                self.history = Some(
                    History::create(&path, self.probes.clone(), HistoryLayout::of(sim), sim.dim())
                        .map_err(|e| at(&path, e))?,
                );
                // Checkpoints of an earlier run in this directory no longer match its files.
                clear_checkpoints(&checkpoints, None).map_err(|e| at(&checkpoints, e))?;
                let result = self.write_step(sim);
                self.output_seconds += self.started.elapsed().as_secs_f64();
                result
            }
        }
    }

    fn step_done(&mut self, sim: &Simulation, report: &StepReport) -> Result<(), String> {
        let start = Instant::now();
        let result = self.record(sim, report);
        self.output_seconds += start.elapsed().as_secs_f64();
        result
    }

    fn finished(&mut self, sim: &Simulation, failure: Option<&StepFailure>) -> Result<(), String> {
        let start = Instant::now();
        if self.last_written != Some(sim.step) {
            self.write_step(sim)?;
        }
        self.write_layers(sim)?;
        self.output_seconds += start.elapsed().as_secs_f64();
        self.write_summary(sim, failure.map(ToString::to_string), false)
    }
    /// Writes a checkpoint (when checkpoints are on) and `summary.json` with status
    /// `interrupted`; no VTU, so that a resumed run ends with the files of an uninterrupted one.
    fn interrupted(&mut self, sim: &Simulation, next_dt: f64) -> Result<(), String> {
        if self.scene.is_some() {
            self.checkpoint(sim, next_dt)?;
        }
        self.write_layers(sim)?;
        self.write_summary(sim, None, true)
    }
    /// Writes `checkpoints/ckpt_NNNNNN.bin` (keeping the newest two); its time counts as output.
    fn checkpoint(&mut self, sim: &Simulation, next_dt: f64) -> Result<(), String> {
        let start = Instant::now();
        let scene = self.scene.clone().ok_or("checkpoints need the scene identity (RunWriter::with_checkpoints)")?;
        let checkpoint = Checkpoint {
            scene,
            step_size: next_dt,
            output: OutputState {
                pvd: self.pvd.entries().to_vec(),
                last_written: self.last_written,
                wall_seconds: self.wall_seconds(),
                output_seconds: self.output_seconds,
                linear_solver: self.solver_stats(sim),
            },
            state: sim.capture_state().map_err(|e| format!("checkpoint of step {}: {e}", sim.step))?,
        };
        let dir = self.checkpoint_dir();
        write_checkpoint(&dir, &checkpoint).map_err(|e| format!("{}: {e}", dir.display()))?;
        self.output_seconds += start.elapsed().as_secs_f64();
        Ok(())
    }
}

impl RunWriter {
    fn record(&mut self, sim: &Simulation, report: &StepReport) -> Result<(), String> {
        if let Some(h) = self.history.as_mut() {
            h.record(sim, report).map_err(|e| format!("history.csv: {e}"))?;
        }
        let named = self.named_instant(sim.time);
        if let Some(layers) = self.layers.as_mut() {
            layers.record(sim, report.dt).map_err(|e| format!("layers/: {e}"))?;
            if let Some(k) = named {
                layers.record_named(sim, k + 1).map_err(|e| format!("layers/: {e}"))?;
            }
        }
        if (self.every > 0 && sim.step.is_multiple_of(self.every)) || named.is_some() {
            self.write_step(sim)?;
        }
        Ok(())
    }
}

impl RunWriter {
    /// Writes `layers/` of a layered print (the instant of the end recorded first).
    fn write_layers(&mut self, sim: &Simulation) -> Result<(), String> {
        let Some(layers) = self.layers.as_mut() else { return Ok(()) };
        layers.finish(sim).map_err(|e| format!("layers/: {e}"))?;
        layers.write(&self.dir)
    }
}
