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
        Ok(Self { file, probes })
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
        for p in &self.probes {
            write!(self.file, ",{:e}", probe_value(sim, p))?;
        }
        writeln!(self.file)?;
        self.file.flush()
    }
}

/// Current value of a probe.
pub fn probe_value(sim: &Simulation, p: &Probe) -> f64 {
    match p.quantity {
        ProbeQuantity::Displacement(c) => sim.displacement[p.node][c],
        ProbeQuantity::Velocity(c) => sim.velocity[p.node * sim.dim() + c],
        ProbeQuantity::Pressure => sim.pressure[p.node],
    }
}
