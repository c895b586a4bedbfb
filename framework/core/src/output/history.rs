//! `history.csv`: one row per accepted step, appended and flushed as the run goes (a run that is
//! cut off keeps every row it wrote).

use crate::engine::{Simulation, StepReport};
use crate::scene::{Probe, ProbeQuantity};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// Every column of `history.csv` in file order, as `(name, unit, meaning)`; a name with `<…>`
/// stands for a family of columns (`<probe>`: each probe's name; `<k>`: 0, 1, …; `<obstacle>`:
/// each obstacle's name; `<axis>`: x, y and in 3D z). "measure" is an area per unit depth
/// (m²/m) in 2D and a volume (m³) in 3D. docs/output.md lists the same table; a test keeps them
/// equal, and another checks that [`History::create`]'s header matches it.
pub const COLUMNS: &[(&str, &str, &str)] = &[
    ("step", "-", "accepted step number, from 1"),
    ("time", "s", "simulated time at the end of the step"),
    ("dt", "s", "size of the accepted step"),
    ("newton_iterations", "-", "Newton iterations of the step, rejected attempts included"),
    ("residual", "N (N/m in 2D)", "final norm of the displacement residual ‖R_u‖"),
    ("cuts", "-", "step cuts before the step was accepted"),
    ("<probe>", "m, m/s or Pa", "a `[[probes]]` value: displacement (m), velocity (m/s) or pressure (Pa) at its node"),
    ("layers", "-", "element activation: layers printed"),
    (
        "unstable_modes",
        "-",
        "element activation: negative pivots beyond the pressure equations (empty: the solver gave no inertia, not checked)",
    ),
    (
        "yielded_layer_<k>",
        "-",
        "element activation: yielded volume fraction of layer k (empty while layer k is not printed)",
    ),
    ("<obstacle>_force_<axis>", "N (N/m in 2D)", "contact: force the obstacle exerts on the material"),
    ("<obstacle>_contacts", "-", "contact: nodes in contact with the obstacle"),
    ("remeshed", "-", "remeshing: 1 when the step remeshed, else 0 (the next three columns empty)"),
    ("remesh_min_quality", "-", "remeshing: smallest cell quality after the remesh (1: equilateral)"),
    ("remesh_mean_quality", "-", "remeshing: mean cell quality after the remesh"),
    ("remesh_area_change", "measure", "remeshing: measure after − before the remesh"),
    ("area", "measure", "remeshing or inlet: measure of the domain"),
    ("stress_free_area", "measure", "remeshing or inlet: stress-free measure Σ V/J (mass over reference density)"),
    ("extruded_area", "measure", "remeshing or inlet: measure extruded through the inlet, ∫ Q dt"),
    ("remeshing_stress_free_area", "measure", "remeshing or inlet: accumulated change of Σ V/J by the remeshes"),
];

/// The optional column groups of a run's history, from its effects.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct HistoryLayout {
    /// With element activation: the number of lowest layers whose yielded fraction is written.
    pub structure: Option<usize>,
    /// Names of the rigid obstacles (effect `contact`): force on the material and contact nodes.
    pub obstacles: Vec<String>,
    /// Whether the domain measure and the extruded measure are written (effect `inlet`).
    pub inlet: bool,
    /// Whether the remesh report of the step is written (effect `remeshing`).
    pub remeshing: bool,
}

impl HistoryLayout {
    /// The layout of `sim`'s effects.
    pub fn of(sim: &Simulation) -> Self {
        let process = &sim.model.process;
        Self {
            structure: sim.monitored_layers(),
            obstacles: process.obstacles.iter().map(|o| o.name.clone()).collect(),
            inlet: process.inlet.is_some(),
            remeshing: sim.plugins.remeshing(),
        }
    }
}

/// The history writer.
pub struct History {
    file: BufWriter<File>,
    probes: Vec<Probe>,
    layout: HistoryLayout,
    /// Probe nodes, resolved for the mesh topology version in the first entry.
    nodes: Option<(u64, Vec<usize>)>,
}

impl History {
    /// Creates the file and writes the header: `step,time,dt,newton_iterations,residual,cuts`,
    /// one column per probe and, with `structure = Some(n)` (element activation), the structure
    /// monitor's `layers,unstable_modes,yielded_layer_0,…,yielded_layer_{n-1}`
    /// (`unstable_modes` empty when the solver does not report its inertia, `yielded_layer_k`
    /// empty while layer `k` is not printed); per rigid obstacle
    /// `<name>_force_x,<name>_force_y[,<name>_force_z],<name>_contacts` (the force it exerts on
    /// the material, N per unit depth in 2D, and its number of contact nodes); with a remesher
    /// `remeshed,remesh_min_quality,remesh_mean_quality,remesh_area_change` (1 and the report
    /// of the step's remesh, or 0 and empty fields); with a remesher or an inlet
    /// `area,stress_free_area,extruded_area,remeshing_stress_free_area` (the domain measure,
    /// `Σ V/J`, `∫ Q dt` and the accumulated change of `Σ V/J` by the remeshes).
    pub fn create(path: &Path, probes: Vec<Probe>, layout: HistoryLayout, dim: usize) -> std::io::Result<Self> {
        let mut file = BufWriter::new(File::create(path)?);
        file.write_all(header_line(&probes, &layout, dim).as_bytes())?;
        file.flush()?;
        Ok(Self { file, probes, layout, nodes: None })
    }

    /// Continues the file at `path` of a run resumed at accepted step `step`: keeps the header
    /// and the rows of steps `1..=step` (rows written after the checkpoint, including a partly
    /// written last line, are dropped; the kept part is rewritten atomically), then appends. An
    /// `InvalidData` error when the header does not match `probes` or a row up to `step` is
    /// missing.
    pub fn resume(
        path: &Path,
        probes: Vec<Probe>,
        layout: HistoryLayout,
        dim: usize,
        step: usize,
    ) -> std::io::Result<Self> {
        let text = std::fs::read_to_string(path)?;
        let invalid = |why: String| std::io::Error::new(std::io::ErrorKind::InvalidData, why);
        let header = header_line(&probes, &layout, dim);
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
        Ok(Self { file, probes, layout, nodes: None })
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
        if let Some(n) = self.layout.structure {
            let s = &sim.structure;
            let modes = s.unstable_modes.map_or(String::new(), |m| m.to_string());
            write!(self.file, ",{},{modes}", s.layers)?;
            for layer in 0..n {
                match s.yielded_fraction.get(layer) {
                    Some(f) => write!(self.file, ",{f:e}")?,
                    None => write!(self.file, ",")?,
                }
            }
        }
        for (force, contacts) in sim.obstacle_forces().iter().zip(sim.obstacle_contact_counts()) {
            for k in 0..sim.dim() {
                write!(self.file, ",{:e}", force[k])?;
            }
            write!(self.file, ",{contacts}")?;
        }
        if self.layout.remeshing {
            match &report.remesh {
                Some(r) => write!(
                    self.file,
                    ",1,{:e},{:e},{:e}",
                    r.min_quality,
                    r.mean_quality,
                    r.measure_after - r.measure_before
                )?,
                None => write!(self.file, ",0,,,")?,
            }
        }
        if self.layout.remeshing || self.layout.inlet {
            let mesh = &sim.model.mesh;
            let b = &sim.measure_balance;
            let area = mesh.total_measure(&mesh.nodes);
            write!(self.file, ",{area:e},{:e},{:e},{:e}", sim.stress_free_measure(), b.extruded, b.remeshing_mass)?;
        }
        writeln!(self.file)?;
        self.file.flush()
    }
}

/// The header line (with its newline): `step,time,dt,newton_iterations,residual,cuts`, the
/// probe names, the structure, obstacle and inlet columns.
fn header_line(probes: &[Probe], layout: &HistoryLayout, dim: usize) -> String {
    let mut line = String::from("step,time,dt,newton_iterations,residual,cuts");
    for p in probes {
        line.push(',');
        line.push_str(&p.name);
    }
    if let Some(n) = layout.structure {
        line.push_str(",layers,unstable_modes");
        for layer in 0..n {
            line.push_str(&format!(",yielded_layer_{layer}"));
        }
    }
    for name in &layout.obstacles {
        for axis in ["x", "y", "z"].iter().take(dim) {
            line.push_str(&format!(",{name}_force_{axis}"));
        }
        line.push_str(&format!(",{name}_contacts"));
    }
    if layout.remeshing {
        line.push_str(",remeshed,remesh_min_quality,remesh_mean_quality,remesh_area_change");
    }
    if layout.remeshing || layout.inlet {
        line.push_str(",area,stress_free_area,extruded_area,remeshing_stress_free_area");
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Whether header column `name` is an instance of the pattern `pattern` of [`COLUMNS`].
    fn matches(pattern: &str, name: &str, probes: &[&str], obstacles: &[&str]) -> bool {
        let expand = |p: &str| -> Vec<String> {
            let mut names = vec![p.to_string()];
            for (key, values) in [
                ("<probe>", probes.to_vec()),
                ("<obstacle>", obstacles.to_vec()),
                ("<axis>", vec!["x", "y", "z"]),
                ("<k>", vec!["0", "1", "2"]),
            ] {
                names = names
                    .iter()
                    .flat_map(|n| {
                        if n.contains(key) {
                            values.iter().map(|v| n.replace(key, v)).collect()
                        } else {
                            vec![n.clone()]
                        }
                    })
                    .collect();
            }
            names
        };
        expand(pattern).iter().any(|n| n == name)
    }

    /// The header of a run with every column group (two probes, 2 monitored layers, an obstacle,
    /// remeshing and an inlet, 3D) is [`COLUMNS`] expanded, in order, using every entry.
    #[test]
    fn the_header_is_the_documented_column_table() {
        let probe =
            |name: &str| Probe { name: name.into(), quantity: ProbeQuantity::Pressure, point: Default::default() };
        let layout = HistoryLayout { structure: Some(2), obstacles: vec!["bed".into()], inlet: true, remeshing: true };
        let header = header_line(&[probe("top"), probe("base")], &layout, 3);
        let mut patterns = COLUMNS.iter().map(|c| c.0).peekable();
        let mut used = Vec::new();
        for name in header.trim_end().split(',') {
            while let Some(p) = patterns.peek() {
                if matches(p, name, &["top", "base"], &["bed"]) {
                    break;
                }
                patterns.next();
            }
            let p = patterns.peek().unwrap_or_else(|| panic!("column `{name}` is not in COLUMNS (or out of order)"));
            used.push(*p);
        }
        for (pattern, _, _) in COLUMNS {
            assert!(used.contains(pattern), "COLUMNS entry `{pattern}` is not in the header {header}");
        }
    }

    /// docs/output.md's history table is [`COLUMNS`], row for row.
    #[test]
    fn docs_list_the_columns() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/output.md");
        let docs = std::fs::read_to_string(path).expect("docs/output.md");
        let rows: Vec<String> = docs
            .lines()
            .skip_while(|l| !l.starts_with("| column | unit | meaning |"))
            .skip(2)
            .take_while(|l| l.starts_with('|'))
            .map(str::to_string)
            .collect();
        let expected: Vec<String> =
            COLUMNS.iter().map(|(name, unit, meaning)| format!("| `{name}` | {unit} | {meaning} |")).collect();
        assert_eq!(rows, expected, "docs/output.md's history table differs from output::history::COLUMNS");
    }
}
