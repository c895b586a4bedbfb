//! The observer that writes a run's directory: `result.pvd` + `steps/step_NNNNN.vtu`,
//! `history.csv` and `summary.json`.

use super::{History, PvdSeries, VtuData, VtuField, VtuMesh, step_fields, summarize, write_atomic, write_vtu};
use crate::engine::{Observer, Simulation, StepFailure, StepReport};
use crate::scene::{Effects, Probe};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Writes the output of a run into a directory.
pub struct RunWriter {
    dir: PathBuf,
    every: usize,
    pvd: PvdSeries,
    history: Option<History>,
    probes: Vec<Probe>,
    effects: Effects,
    plugins: Vec<(String, String)>,
    started: Instant,
    last_written: Option<usize>,
    output_seconds: f64,
}

impl RunWriter {
    /// A writer into `dir` (created if missing), writing a VTU every `every` steps (0: first and
    /// last only).
    pub fn new(dir: &Path, every: usize, probes: Vec<Probe>, effects: Effects, plugins: Vec<(String, String)>) -> Self {
        Self {
            dir: dir.to_path_buf(),
            every,
            pvd: PvdSeries::new(dir.join("result.pvd")),
            history: None,
            probes,
            effects,
            plugins,
            started: Instant::now(),
            last_written: None,
            output_seconds: 0.0,
        }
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

    fn write_summary(&self, sim: &Simulation, failure: Option<String>) -> Result<(), String> {
        let summary = summarize(
            sim,
            self.started.elapsed().as_secs_f64(),
            self.output_seconds,
            self.effects,
            &self.plugins,
            failure,
        );
        let json = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
        let path = self.dir.join("summary.json");
        write_atomic(&path, json.as_bytes()).map_err(|e| format!("{}: {e}", path.display()))
    }
}

/// Borrowed VTU fields of owned `(name, components, values)` arrays.
fn as_vtu(list: &[(String, usize, Vec<f64>)]) -> Vec<VtuField<'_>> {
    list.iter().map(|(n, c, v)| VtuField { name: n, components: *c, data: VtuData::Float64(v) }).collect()
}

impl Observer for RunWriter {
    fn started(&mut self, sim: &Simulation) -> Result<(), String> {
        let steps = self.dir.join("steps");
        std::fs::create_dir_all(&steps).map_err(|e| format!("{}: {e}", steps.display()))?;
        let path = self.dir.join("history.csv");
        self.history =
            Some(History::create(&path, self.probes.clone()).map_err(|e| format!("{}: {e}", path.display()))?);
        self.started = Instant::now();
        let result = self.write_step(sim);
        self.output_seconds += self.started.elapsed().as_secs_f64();
        result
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
        self.output_seconds += start.elapsed().as_secs_f64();
        self.write_summary(sim, failure.map(ToString::to_string))
    }
}

impl RunWriter {
    fn record(&mut self, sim: &Simulation, report: &StepReport) -> Result<(), String> {
        if let Some(h) = self.history.as_mut() {
            h.record(sim, report).map_err(|e| format!("history.csv: {e}"))?;
        }
        if self.every > 0 && sim.step.is_multiple_of(self.every) {
            self.write_step(sim)?;
        }
        Ok(())
    }
}
