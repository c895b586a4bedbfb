//! `history.csv`: one row per accepted step, appended and flushed as the run goes (a run that is
//! cut off keeps every row it wrote).

use crate::engine::{Simulation, StepReport};
use crate::scene::{Probe, ProbeQuantity};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// The history writer.
pub struct History {
    file: BufWriter<File>,
    probes: Vec<Probe>,
    /// Probe nodes, resolved for the mesh topology version in the first entry.
    nodes: Option<(u64, Vec<usize>)>,
}

impl History {
    /// Creates the file and writes the header: `step,time,dt,newton_iterations,residual,cuts` and
    /// one column per probe.
    pub fn create(path: &Path, probes: Vec<Probe>) -> std::io::Result<Self> {
        let mut file = BufWriter::new(File::create(path)?);
        write!(file, "step,time,dt,newton_iterations,residual,cuts")?;
        for p in &probes {
            write!(file, ",{}", p.name)?;
        }
        writeln!(file)?;
        file.flush()?;
        Ok(Self { file, probes, nodes: None })
    }

    /// Appends the row of an accepted step.
    pub fn record(&mut self, sim: &Simulation, report: &StepReport) -> std::io::Result<()> {
        write!(
            self.file,
            "{},{:e},{:e},{},{:e},{}",
            report.step,
            report.time,
            report.dt,
            report.newton_iterations(),
            report.residual(),
            report.cuts
        )?;
        let version = sim.model.mesh.topology_version;
        if self.nodes.as_ref().is_none_or(|(v, _)| *v != version) {
            let nodes = self.probes.iter().map(|p| p.nearest_node(&sim.initial_positions)).collect();
            self.nodes = Some((version, nodes));
        }
        let (_, nodes) = self.nodes.as_ref().expect("resolved above");
        for (p, &node) in self.probes.iter().zip(nodes) {
            write!(self.file, ",{:e}", probe_value(sim, p.quantity, node))?;
        }
        writeln!(self.file)?;
        self.file.flush()
    }
}

/// Current value of a probe quantity at `node`.
pub fn probe_value(sim: &Simulation, quantity: ProbeQuantity, node: usize) -> f64 {
    match quantity {
        ProbeQuantity::Displacement(c) => sim.displacement[node][c],
        ProbeQuantity::Velocity(c) => sim.velocity[node * sim.dim() + c],
        ProbeQuantity::Pressure => sim.pressure[node],
    }
}
