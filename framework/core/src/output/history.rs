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
    /// With element activation: the number of lowest layers whose yielded fraction is written.
    structure: Option<usize>,
    /// Probe nodes, resolved for the mesh topology version in the first entry.
    nodes: Option<(u64, Vec<usize>)>,
}

impl History {
    /// Creates the file and writes the header: `step,time,dt,newton_iterations,residual,cuts`,
    /// one column per probe and, with `structure = Some(n)` (element activation), the structure
    /// monitor's `layers,unstable_modes,yielded_layer_0,…,yielded_layer_{n-1}`
    /// (`unstable_modes` is -1 when the solver does not report its inertia).
    pub fn create(path: &Path, probes: Vec<Probe>, structure: Option<usize>) -> std::io::Result<Self> {
        let mut file = BufWriter::new(File::create(path)?);
        file.write_all(header_line(&probes, structure).as_bytes())?;
        file.flush()?;
        Ok(Self { file, probes, structure, nodes: None })
    }

    /// Continues the file at `path` of a run resumed at accepted step `step`: keeps the header
    /// and the rows of steps `1..=step` (rows written after the checkpoint, including a partly
    /// written last line, are dropped; the kept part is rewritten atomically), then appends. An
    /// `InvalidData` error when the header does not match `probes` or a row up to `step` is
    /// missing.
    pub fn resume(path: &Path, probes: Vec<Probe>, structure: Option<usize>, step: usize) -> std::io::Result<Self> {
        let text = std::fs::read_to_string(path)?;
        let invalid = |why: String| std::io::Error::new(std::io::ErrorKind::InvalidData, why);
        let header = header_line(&probes, structure);
        let mut lines = text.split_inclusive('\n');
        if lines.next() != Some(header.as_str()) {
            return Err(invalid(format!("its header is not `{}`", header.trim_end())));
        }
        let mut kept = header.clone();
        for expected in 1..=step {
            let row = lines.next().filter(|l| l.ends_with('\n')).ok_or_else(|| {
                invalid(format!("it ends before the row of step {expected}, which the checkpoint of step {step} needs"))
            })?;
            if row.split(',').next() != Some(expected.to_string().as_str()) {
                return Err(invalid(format!("row {expected} is `{}`, not the row of step {expected}", row.trim_end())));
            }
            kept.push_str(row);
        }
        if kept.len() != text.len() {
            super::write_atomic(path, kept.as_bytes())?;
        }
        let file = BufWriter::new(std::fs::OpenOptions::new().append(true).open(path)?);
        Ok(Self { file, probes, structure, nodes: None })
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
        if let Some(n) = self.structure {
            let s = &sim.structure;
            write!(self.file, ",{},{}", s.layers, s.unstable_modes.map_or(-1, |m| m as i64))?;
            for layer in 0..n {
                write!(self.file, ",{:e}", s.yielded_fraction.get(layer).copied().unwrap_or(0.0))?;
            }
        }
        writeln!(self.file)?;
        self.file.flush()
    }
}

/// The header line (with its newline): `step,time,dt,newton_iterations,residual,cuts`, the
/// probe names and the structure columns.
fn header_line(probes: &[Probe], structure: Option<usize>) -> String {
    let mut line = String::from("step,time,dt,newton_iterations,residual,cuts");
    for p in probes {
        line.push(',');
        line.push_str(&p.name);
    }
    if let Some(n) = structure {
        line.push_str(",layers,unstable_modes");
        for layer in 0..n {
            line.push_str(&format!(",yielded_layer_{layer}"));
        }
    }
    line.push('\n');
    line
}

/// Current value of a probe quantity at `node`.
pub fn probe_value(sim: &Simulation, quantity: ProbeQuantity, node: usize) -> f64 {
    match quantity {
        ProbeQuantity::Displacement(c) => sim.displacement[node][c],
        ProbeQuantity::Velocity(c) => sim.velocity[node * sim.dim() + c],
        ProbeQuantity::Pressure => sim.pressure[node],
    }
}
