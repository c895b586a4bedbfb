//! Checkpoint files: `checkpoints/ckpt_NNNNNN.bin` (the step number, 6 digits) in a run's
//! directory, from which `strata run SCENE --resume DIR` continues.
//!
//! Format (version [`FORMAT_VERSION`]), all integers little-endian:
//!
//! | bytes | content |
//! |---|---|
//! | 0..18 | `strata-checkpoint\n` |
//! | 18..22 | format version, `u32` |
//! | 22..30 | payload length in bytes, `u64` |
//! | 30..38 | FNV-1a 64 hash of the payload, `u64` (detects truncation and corruption) |
//! | 38.. | payload |
//!
//! The payload is a fixed sequence of fields: `u64` integers (counts, indices, lengths), `f64`
//! values as their IEEE-754 bits (lossless: NaN payloads, `-0.0` and subnormals survive),
//! strings as a `u64` length and UTF-8 bytes, sequences as a `u64` length and their elements. In
//! order: the scene identity ([`SceneIdentity`]), the step size the loop tries next, the output
//! state ([`OutputState`]) and the simulation state ([`SimulationState`]). A file with another
//! magic, another version, a wrong length or hash, or a payload that does not parse exactly to its
//! end is rejected with an error naming what is wrong; nothing in reading a file panics or
//! allocates more than the file's size.
//!
//! Files are written atomically ([`write_atomic`]); a directory keeps the newest
//! [`KEPT_CHECKPOINTS`] of them.

use super::atomic::write_atomic;
use super::scene_identity::{FNV_OFFSET, SceneIdentity, fnv1a};
use crate::engine::{
    BlockState, CutRecord, EnergyBalance, EvidenceKind, FailureEvent, FailureKind, LimitPointEvidence, LoadState,
    LocalInstability, Phase, PhaseTimes, RunCounters, SimulationState, StructureState,
};
use crate::mesh::{FacetSet, Mesh};
use crate::plugin::LinearSolverStats;
use nalgebra::Vector3;
use std::collections::BTreeMap;
use std::io;
use std::path::{Path, PathBuf};

/// Version of the checkpoint format this build writes and reads.
/// Version 3 added the cut log, the failure of the printed structure and the structure monitor's
/// state; version 4 identifies the scene by its values ([`SceneIdentity`]) instead of its text;
/// version 5 added the energy balance of the kinetic-energy bound ([`EnergyBalance`]); version 6
/// stores a contact by its obstacle's face (obstacles of any shape) instead of an axis and a side;
/// version 7 added the local instabilities of the structure monitor ([`LocalInstability`]).
/// Files of older versions are refused.
pub const FORMAT_VERSION: u32 = 7;

/// The first bytes of every checkpoint file.
const MAGIC: &[u8; 18] = b"strata-checkpoint\n";

/// Bytes before the payload: magic, version, length and hash.
const HEADER_LEN: usize = MAGIC.len() + 4 + 8 + 8;

/// How many checkpoint files a directory keeps (the newest ones): the last may be damaged (a disk
/// full, a crash of the file system), the one before is then still there.
const KEPT_CHECKPOINTS: usize = 2;

/// The output writer's state at a checkpoint, so that a resumed run continues its files.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct OutputState {
    /// Entries `(time, relative file)` of `result.pvd`.
    pub pvd: Vec<(f64, String)>,
    /// Step of the last VTU written.
    pub last_written: Option<usize>,
    /// Wall time of the run so far (all its parts), s.
    pub wall_seconds: f64,
    /// Wall time spent writing output so far, s.
    pub output_seconds: f64,
    /// Linear-solver statistics so far.
    pub linear_solver: LinearSolverStats,
}

/// A checkpoint: everything a resumed run needs.
#[derive(Debug, Clone)]
pub struct Checkpoint {
    /// The scene it was written for.
    pub scene: SceneIdentity,
    /// Step size the time loop tries next.
    pub step_size: f64,
    /// Output state.
    pub output: OutputState,
    /// Simulation state.
    pub state: SimulationState,
}

/// A checkpoint read by [`load_latest_checkpoint`].
#[derive(Debug, Clone)]
pub struct LoadedCheckpoint {
    /// The checkpoint.
    pub checkpoint: Checkpoint,
    /// Its file.
    pub path: PathBuf,
    /// Newer files that were skipped, each with why (damaged or truncated).
    pub skipped: Vec<String>,
}

/// File name of the checkpoint of step `step`.
fn file_name(step: usize) -> String {
    format!("ckpt_{step:06}.bin")
}

/// Step number of a checkpoint file name (`ckpt_NNNNNN.bin`, at least 6 digits).
fn step_of(name: &str) -> Option<usize> {
    let digits = name.strip_prefix("ckpt_")?.strip_suffix(".bin")?;
    if digits.len() < 6 || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    digits.parse().ok()
}

/// The checkpoint files of `dir` as `(step, path)`, newest first (none if `dir` does not exist).
fn list(dir: &Path) -> io::Result<Vec<(usize, PathBuf)>> {
    let entries = match std::fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(e),
    };
    let mut files = Vec::new();
    for entry in entries {
        let entry = entry?;
        if let Some(step) = entry.file_name().to_str().and_then(step_of) {
            files.push((step, entry.path()));
        }
    }
    files.sort_by_key(|f| std::cmp::Reverse(f.0));
    Ok(files)
}

/// Encodes `checkpoint`, writes it atomically as `dir/ckpt_NNNNNN.bin` (creating `dir`) and
/// removes all but the newest two checkpoint files of `dir`. Returns the path.
pub fn write_checkpoint(dir: &Path, checkpoint: &Checkpoint) -> io::Result<PathBuf> {
    std::fs::create_dir_all(dir)?;
    let path = dir.join(file_name(checkpoint.state.step));
    write_atomic(&path, &encode_checkpoint(checkpoint))?;
    for (_, old) in list(dir)?.into_iter().skip(KEPT_CHECKPOINTS) {
        std::fs::remove_file(old)?;
    }
    Ok(path)
}

/// Removes the checkpoint files of `dir` of steps after `after` (all of them for `None`), and the
/// temporary files of interrupted checkpoint writes. A missing `dir` is no error.
pub fn clear_checkpoints(dir: &Path, after: Option<usize>) -> io::Result<()> {
    for (step, path) in list(dir)? {
        if after.is_none_or(|a| step > a) {
            std::fs::remove_file(path)?;
        }
    }
    let Ok(entries) = std::fs::read_dir(dir) else { return Ok(()) };
    for entry in entries {
        let entry = entry?;
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if name.starts_with(".ckpt_") && name.ends_with(".tmp") {
            std::fs::remove_file(entry.path())?;
        }
    }
    Ok(())
}

/// Reads the newest checkpoint of `dir` that is intact. A damaged or truncated file is skipped
/// (and reported in [`LoadedCheckpoint::skipped`]) in favour of the one before. Errors, each
/// naming the directory or file: `dir` missing or unreadable, no checkpoint file in it, a file
/// of another format version, every file damaged.
pub fn load_latest_checkpoint(dir: &Path) -> Result<LoadedCheckpoint, String> {
    if !dir.is_dir() {
        return Err(format!(
            "{}: no checkpoint directory (checkpoints are written every output.checkpoint_minutes, 10 by \
             default, and every output.checkpoint_every steps)",
            dir.display()
        ));
    }
    let files = list(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    if files.is_empty() {
        return Err(format!("{}: no checkpoint file (ckpt_NNNNNN.bin) in it", dir.display()));
    }
    let mut skipped = Vec::new();
    for (_, path) in files {
        let read = std::fs::read(&path).map_err(|e| Error::Damaged(e.to_string())).and_then(|bytes| decode(&bytes));
        match read {
            Ok(checkpoint) => return Ok(LoadedCheckpoint { checkpoint, path, skipped }),
            Err(Error::Version(found)) => return Err(format!("{}: {}", path.display(), version_message(found))),
            Err(Error::Damaged(why)) => skipped.push(format!("{}: {why}", path.display())),
        }
    }
    Err(format!("{}: every checkpoint file is damaged: {}", dir.display(), skipped.join("; ")))
}

/// Why a file could not be read.
enum Error {
    /// A file of another format version.
    Version(u32),
    /// Not a checkpoint, truncated or corrupt.
    Damaged(String),
}

impl From<String> for Error {
    fn from(why: String) -> Self {
        Self::Damaged(why)
    }
}

/// The bytes of a checkpoint file.
pub fn encode_checkpoint(checkpoint: &Checkpoint) -> Vec<u8> {
    let mut w = Writer::default();
    let Checkpoint { scene, step_size, output, state } = checkpoint;
    w.str(&scene.scene);
    w.len(scene.overrides.len());
    scene.overrides.iter().for_each(|o| w.str(o));
    w.str(&scene.values);
    w.u64(scene.hash);
    w.f64(*step_size);
    write_output(&mut w, output);
    write_state(&mut w, state);
    let payload = w.bytes;
    let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&fnv1a(payload.iter().copied(), FNV_OFFSET).to_le_bytes());
    out.extend_from_slice(&payload);
    out
}

/// A checkpoint from the bytes of a file; the error says what is wrong (not a checkpoint, another
/// format version, truncated, corrupt).
pub fn decode_checkpoint(bytes: &[u8]) -> Result<Checkpoint, String> {
    decode(bytes).map_err(|e| match e {
        Error::Version(found) => version_message(found),
        Error::Damaged(why) => why,
    })
}

/// Why a checkpoint of format version `found` cannot be read.
fn version_message(found: u32) -> String {
    let hint = if found < FORMAT_VERSION {
        " (an older strata wrote it; version 5 added the energy balance, version 4 identifies the scene by its \
         values, version 3 added the cut log and the structure's failure, which a resumed run needs: run the \
         scene again from the start)"
    } else {
        ""
    };
    format!("checkpoint format version {found}; this strata reads version {FORMAT_VERSION} only{hint}")
}

fn decode(bytes: &[u8]) -> Result<Checkpoint, Error> {
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Err(Error::Damaged("not a strata checkpoint (no `strata-checkpoint` header)".into()));
    }
    let mut header = Reader { bytes: &bytes[MAGIC.len()..], at: MAGIC.len() };
    let version = header.u32().map_err(|_| Error::Damaged("truncated header".into()))?;
    if version != FORMAT_VERSION {
        return Err(Error::Version(version));
    }
    let (length, hash) = (|| Ok::<_, String>((header.u64()?, header.u64()?)))()
        .map_err(|_| Error::Damaged("truncated header".into()))?;
    let payload = &bytes[HEADER_LEN..];
    if payload.len() as u64 != length {
        let how = if (payload.len() as u64) < length { "truncated" } else { "has trailing bytes" };
        return Err(Error::Damaged(format!(
            "{how}: the header announces {length} payload bytes, the file has {}",
            payload.len()
        )));
    }
    if fnv1a(payload.iter().copied(), FNV_OFFSET) != hash {
        return Err(Error::Damaged("corrupt: the payload does not match its hash".into()));
    }
    let mut r = Reader { bytes: payload, at: HEADER_LEN };
    let scene = SceneIdentity {
        scene: r.str()?,
        overrides: {
            let n = r.len(8)?;
            (0..n).map(|_| r.str()).collect::<Result<_, _>>()?
        },
        values: r.str()?,
        hash: r.u64()?,
    };
    let step_size = r.f64()?;
    let output = read_output(&mut r)?;
    let state = read_state(&mut r)?;
    if !r.bytes.is_empty() {
        return Err(Error::Damaged(format!("{} unread bytes after the payload", r.bytes.len())));
    }
    Ok(Checkpoint { scene, step_size, output, state })
}

fn write_output(w: &mut Writer, output: &OutputState) {
    let OutputState { pvd, last_written, wall_seconds, output_seconds, linear_solver } = output;
    w.len(pvd.len());
    for (t, file) in pvd {
        w.f64(*t);
        w.str(file);
    }
    w.u64(last_written.map_or(0, |s| s as u64 + 1));
    w.f64(*wall_seconds);
    w.f64(*output_seconds);
    let LinearSolverStats {
        symbolic_factorizations,
        numeric_factorizations,
        solves,
        symbolic_seconds,
        numeric_seconds,
        solve_seconds,
        lu_fallbacks,
    } = linear_solver;
    for n in [symbolic_factorizations, numeric_factorizations, solves, lu_fallbacks] {
        w.usize(*n);
    }
    for s in [symbolic_seconds, numeric_seconds, solve_seconds] {
        w.f64(*s);
    }
}

fn read_output(r: &mut Reader) -> Result<OutputState, String> {
    let n = r.len(16)?;
    let pvd = (0..n).map(|_| Ok((r.f64()?, r.str()?))).collect::<Result<_, String>>()?;
    let last_written = r.usize()?.checked_sub(1);
    let (wall_seconds, output_seconds) = (r.f64()?, r.f64()?);
    let (symbolic_factorizations, numeric_factorizations, solves, lu_fallbacks) =
        (r.usize()?, r.usize()?, r.usize()?, r.usize()?);
    let linear_solver = LinearSolverStats {
        symbolic_factorizations,
        numeric_factorizations,
        solves,
        symbolic_seconds: r.f64()?,
        numeric_seconds: r.f64()?,
        solve_seconds: r.f64()?,
        lu_fallbacks,
    };
    Ok(OutputState { pvd, last_written, wall_seconds, output_seconds, linear_solver })
}

/// The run counters as `(name, value)` pairs (the destructuring makes a new counter a compile
/// error here until it is saved).
fn counter_entries(c: &RunCounters) -> Vec<(&'static str, usize)> {
    let RunCounters {
        steps,
        cuts,
        newton_iterations,
        max_newton_iterations,
        remeshes,
        pattern_builds,
        tying_builds,
        tied_dofs,
        prescribed_ties_dropped,
        activated_cells,
        inlet_rows,
        contact_passes,
        layers_started,
        cells_in_obstacles,
    } = *c;
    vec![
        ("steps", steps),
        ("cuts", cuts),
        ("newton_iterations", newton_iterations),
        ("max_newton_iterations", max_newton_iterations),
        ("remeshes", remeshes),
        ("pattern_builds", pattern_builds),
        ("tying_builds", tying_builds),
        ("tied_dofs", tied_dofs),
        ("prescribed_ties_dropped", prescribed_ties_dropped),
        ("activated_cells", activated_cells),
        ("inlet_rows", inlet_rows),
        ("contact_passes", contact_passes),
        ("layers_started", layers_started),
        ("cells_in_obstacles", cells_in_obstacles),
    ]
}

/// The counters from saved `(name, value)` pairs; a counter missing from the file is 0.
fn counters_from(saved: &BTreeMap<String, usize>) -> RunCounters {
    let get = |name: &str| saved.get(name).copied().unwrap_or(0);
    RunCounters {
        steps: get("steps"),
        cuts: get("cuts"),
        newton_iterations: get("newton_iterations"),
        max_newton_iterations: get("max_newton_iterations"),
        remeshes: get("remeshes"),
        pattern_builds: get("pattern_builds"),
        tying_builds: get("tying_builds"),
        tied_dofs: get("tied_dofs"),
        prescribed_ties_dropped: get("prescribed_ties_dropped"),
        activated_cells: get("activated_cells"),
        inlet_rows: get("inlet_rows"),
        contact_passes: get("contact_passes"),
        layers_started: get("layers_started"),
        cells_in_obstacles: get("cells_in_obstacles"),
    }
}

fn write_mesh(w: &mut Writer, mesh: &Mesh) {
    let Mesh { dim, nodes, cells, cell_block, block_names, node_sets, facet_sets, topology_version } = mesh;
    w.usize(*dim);
    w.vectors(nodes);
    w.usizes(cells);
    w.usizes(cell_block);
    w.len(block_names.len());
    block_names.iter().for_each(|b| w.str(b));
    w.len(node_sets.len());
    for (name, nodes) in node_sets {
        w.str(name);
        w.usizes(nodes);
    }
    w.len(facet_sets.len());
    for (name, set) in facet_sets {
        w.str(name);
        w.usize(set.nodes_per_facet);
        w.usizes(&set.facets);
    }
    w.u64(*topology_version);
}

fn read_mesh(r: &mut Reader) -> Result<Mesh, String> {
    let dim = r.usize()?;
    let nodes = r.vectors()?;
    let cells = r.usizes()?;
    let cell_block = r.usizes()?;
    let n = r.len(8)?;
    let block_names = (0..n).map(|_| r.str()).collect::<Result<_, _>>()?;
    let n = r.len(16)?;
    let node_sets = (0..n).map(|_| Ok((r.str()?, r.usizes()?))).collect::<Result<_, String>>()?;
    let n = r.len(24)?;
    let facet_sets = (0..n)
        .map(|_| Ok((r.str()?, FacetSet { nodes_per_facet: r.usize()?, facets: r.usizes()? })))
        .collect::<Result<_, String>>()?;
    let topology_version = r.u64()?;
    Ok(Mesh { dim, nodes, cells, cell_block, block_names, node_sets, facet_sets, topology_version })
}

fn write_state(w: &mut Writer, s: &SimulationState) {
    let SimulationState {
        mesh,
        time,
        step,
        initial_positions,
        displacement,
        velocity,
        acceleration,
        pressure,
        jacobian,
        deposition_time,
        materials,
        dirichlet_nodes,
        loads,
        counters,
        phase_times,
        integrator,
        process,
        contacts,
        released,
        cut_log,
        failure,
        structure,
        energy,
    } = s;
    write_mesh(w, mesh);
    w.f64(*time);
    w.usize(*step);
    w.vectors(initial_positions);
    w.vectors(displacement);
    for values in [velocity, acceleration, pressure, jacobian, deposition_time] {
        w.f64s(values);
    }
    w.len(materials.len());
    for block in materials {
        w.str(&block.law);
        w.len(block.points.len());
        block.points.iter().for_each(|p| w.f64s(p));
    }
    w.len(dirichlet_nodes.len());
    dirichlet_nodes.iter().for_each(|nodes| w.usizes(nodes));
    w.len(loads.len());
    for load in loads {
        w.usize(load.facets.nodes_per_facet);
        w.usizes(&load.facets.facets);
        w.f64s(&load.initial_measure);
    }
    let counters = counter_entries(counters);
    w.len(counters.len());
    for (name, value) in counters {
        w.str(name);
        w.usize(value);
    }
    let phases = phase_times.entries();
    w.len(phases.len());
    for (name, seconds) in phases {
        w.str(name);
        w.f64(seconds);
    }
    w.f64s(integrator);
    w.f64s(process);
    w.usizes(contacts);
    w.usizes(released);
    w.len(cut_log.len());
    for CutRecord { step, time, dt, reason } in cut_log {
        w.usize(*step);
        w.f64(*time);
        w.f64(*dt);
        w.str(reason);
    }
    write_failure(w, failure.as_ref());
    write_structure(w, structure);
    let EnergyBalance { initial_kinetic, kinetic_gain, work } = energy;
    [initial_kinetic, kinetic_gain, work].into_iter().for_each(|e| w.f64(*e));
}

/// Code of a failure kind in a checkpoint (0: no failure); the match makes a new kind a compile
/// error here until it has a code.
fn failure_code(kind: Option<FailureKind>) -> usize {
    match kind {
        None => 0,
        Some(FailureKind::LossOfStability) => 1,
        Some(FailureKind::PlasticCollapse) => 2,
        Some(FailureKind::LimitPoint) => 3,
    }
}

fn failure_of(code: usize) -> Result<Option<FailureKind>, String> {
    [None, Some(FailureKind::LossOfStability), Some(FailureKind::PlasticCollapse), Some(FailureKind::LimitPoint)]
        .get(code)
        .copied()
        .ok_or(format!("unknown failure kind code {code}"))
}

/// Code of a limit-point evidence kind in a checkpoint (0: no evidence).
fn evidence_code(kind: Option<EvidenceKind>) -> usize {
    match kind {
        None => 0,
        Some(EvidenceKind::IndefiniteTangent) => 1,
        Some(EvidenceKind::SingularTangent) => 2,
        Some(EvidenceKind::GrowingDisplacementRate) => 3,
    }
}

fn evidence_of(code: usize) -> Result<Option<EvidenceKind>, String> {
    [
        None,
        Some(EvidenceKind::IndefiniteTangent),
        Some(EvidenceKind::SingularTangent),
        Some(EvidenceKind::GrowingDisplacementRate),
    ]
    .get(code)
    .copied()
    .ok_or(format!("unknown evidence kind code {code}"))
}

fn write_failure(w: &mut Writer, failure: Option<&FailureEvent>) {
    w.usize(failure_code(failure.map(|f| f.kind)));
    let Some(FailureEvent { kind: _, time, step, layers, layer, detail, evidence, mode: _ }) = failure else { return };
    w.f64(*time);
    w.usize(*step);
    w.usize(*layers);
    w.usize(*layer);
    w.str(detail);
    w.usize(evidence_code(evidence.as_ref().map(|e| e.kind)));
    if let Some(e) = evidence {
        w.str(&e.detail);
    }
}

fn read_failure(r: &mut Reader) -> Result<Option<FailureEvent>, String> {
    let Some(kind) = failure_of(r.usize()?)? else { return Ok(None) };
    let (time, step, layers, layer, detail) = (r.f64()?, r.usize()?, r.usize()?, r.usize()?, r.str()?);
    let evidence = match evidence_of(r.usize()?)? {
        Some(kind) => Some(LimitPointEvidence { kind, detail: r.str()? }),
        None => None,
    };
    Ok(Some(FailureEvent { kind, time, step, layers, layer, detail, evidence, mode: None }))
}

fn write_structure(w: &mut Writer, s: &StructureState) {
    let StructureState {
        active_cells,
        layers,
        unstable_modes,
        yielded_fraction,
        displacement_rates,
        mean_speeds,
        local_modes,
        local_instabilities,
        stability_unchecked_steps,
    } = s;
    w.usize(*active_cells);
    w.usize(*layers);
    w.u64(unstable_modes.map_or(0, |m| m as u64 + 1));
    w.f64s(yielded_fraction);
    w.f64s(displacement_rates);
    w.f64s(mean_speeds);
    w.usize(*local_modes);
    w.usize(local_instabilities.len());
    for l in local_instabilities {
        let LocalInstability { time, step, layers, eigenvalue, participating_nodes, location, yielded_share } = l;
        w.f64(*time);
        w.usize(*step);
        w.usize(*layers);
        w.f64(*eigenvalue);
        w.f64(*participating_nodes);
        w.f64s(location);
        w.f64(*yielded_share);
    }
    w.usize(*stability_unchecked_steps);
}

fn read_structure(r: &mut Reader) -> Result<StructureState, String> {
    Ok(StructureState {
        active_cells: r.usize()?,
        layers: r.usize()?,
        unstable_modes: r.usize()?.checked_sub(1),
        yielded_fraction: r.f64s()?,
        displacement_rates: r.f64s()?,
        mean_speeds: r.f64s()?,
        local_modes: r.usize()?,
        local_instabilities: {
            let n = r.usize()?;
            (0..n).map(|_| read_local_instability(r)).collect::<Result<_, _>>()?
        },
        stability_unchecked_steps: r.usize()?,
    })
}

fn read_local_instability(r: &mut Reader) -> Result<LocalInstability, String> {
    let (time, step, layers, eigenvalue, participating_nodes) = (r.f64()?, r.usize()?, r.usize()?, r.f64()?, r.f64()?);
    let location: [f64; 3] = r
        .f64s()?
        .try_into()
        .map_err(|v: Vec<f64>| format!("a local instability's location has {} coordinates", v.len()))?;
    Ok(LocalInstability { time, step, layers, eigenvalue, participating_nodes, location, yielded_share: r.f64()? })
}

fn read_state(r: &mut Reader) -> Result<SimulationState, String> {
    let mesh = read_mesh(r)?;
    let time = r.f64()?;
    let step = r.usize()?;
    let initial_positions = r.vectors()?;
    let displacement = r.vectors()?;
    let (velocity, acceleration, pressure, jacobian, deposition_time) =
        (r.f64s()?, r.f64s()?, r.f64s()?, r.f64s()?, r.f64s()?);
    let n = r.len(16)?;
    let materials = (0..n)
        .map(|_| {
            let law = r.str()?;
            let n = r.len(8)?;
            let points = (0..n).map(|_| r.f64s()).collect::<Result<_, _>>()?;
            Ok(BlockState { law, points })
        })
        .collect::<Result<_, String>>()?;
    let n = r.len(8)?;
    let dirichlet_nodes = (0..n).map(|_| r.usizes()).collect::<Result<_, _>>()?;
    let n = r.len(24)?;
    let loads = (0..n)
        .map(|_| {
            let facets = FacetSet { nodes_per_facet: r.usize()?, facets: r.usizes()? };
            Ok(LoadState { facets, initial_measure: r.f64s()? })
        })
        .collect::<Result<_, String>>()?;
    let n = r.len(16)?;
    let counters: BTreeMap<String, usize> =
        (0..n).map(|_| Ok((r.str()?, r.usize()?))).collect::<Result<_, String>>()?;
    let n = r.len(16)?;
    let mut phase_times = PhaseTimes::default();
    for _ in 0..n {
        let (name, seconds) = (r.str()?, r.f64()?);
        // A phase this build does not have (times are informational) is dropped.
        if let Some(phase) = Phase::ALL.iter().find(|p| p.name() == name) {
            phase_times.seconds[*phase as usize] = seconds;
        }
    }
    let integrator = r.f64s()?;
    let process = r.f64s()?;
    let contacts = r.usizes()?;
    let released = r.usizes()?;
    let n = r.len(24)?;
    let cut_log = (0..n)
        .map(|_| Ok(CutRecord { step: r.usize()?, time: r.f64()?, dt: r.f64()?, reason: r.str()? }))
        .collect::<Result<_, String>>()?;
    let failure = read_failure(r)?;
    let structure = read_structure(r)?;
    let energy = EnergyBalance { initial_kinetic: r.f64()?, kinetic_gain: r.f64()?, work: r.f64()? };
    Ok(SimulationState {
        mesh,
        time,
        step,
        initial_positions,
        displacement,
        velocity,
        acceleration,
        pressure,
        jacobian,
        deposition_time,
        materials,
        dirichlet_nodes,
        loads,
        counters: counters_from(&counters),
        phase_times,
        integrator,
        process,
        contacts,
        released,
        cut_log,
        failure,
        structure,
        energy,
    })
}

/// Appends little-endian fields.
#[derive(Default)]
struct Writer {
    bytes: Vec<u8>,
}

impl Writer {
    fn u64(&mut self, v: u64) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    fn usize(&mut self, v: usize) {
        self.u64(v as u64);
    }
    fn len(&mut self, n: usize) {
        self.usize(n);
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    fn str(&mut self, s: &str) {
        self.len(s.len());
        self.bytes.extend_from_slice(s.as_bytes());
    }
    fn f64s(&mut self, v: &[f64]) {
        self.len(v.len());
        v.iter().for_each(|x| self.f64(*x));
    }
    fn usizes(&mut self, v: &[usize]) {
        self.len(v.len());
        v.iter().for_each(|x| self.usize(*x));
    }
    fn vectors(&mut self, v: &[Vector3<f64>]) {
        self.len(v.len());
        v.iter().flat_map(|x| x.iter()).for_each(|x| self.f64(*x));
    }
}

/// Reads little-endian fields; every read checks the remaining length first.
struct Reader<'a> {
    bytes: &'a [u8],
    /// Offset of `bytes` in the file, for messages.
    at: usize,
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let Some((head, rest)) = self.bytes.split_first_chunk::<N>() else {
            return Err(format!("truncated payload at byte {}", self.at));
        };
        self.bytes = rest;
        self.at += N;
        Ok(*head)
    }
    fn u32(&mut self) -> Result<u32, String> {
        self.take().map(u32::from_le_bytes)
    }
    fn u64(&mut self) -> Result<u64, String> {
        self.take().map(u64::from_le_bytes)
    }
    fn usize(&mut self) -> Result<usize, String> {
        let at = self.at;
        usize::try_from(self.u64()?).map_err(|_| format!("an index at byte {at} does not fit this machine"))
    }
    fn f64(&mut self) -> Result<f64, String> {
        self.u64().map(f64::from_bits)
    }
    /// A sequence length whose elements take at least `min_size` bytes each, checked against the
    /// bytes left (so that a damaged length cannot allocate more than the file).
    fn len(&mut self, min_size: usize) -> Result<usize, String> {
        let at = self.at;
        let n = self.usize()?;
        if n.checked_mul(min_size).is_none_or(|bytes| bytes > self.bytes.len()) {
            return Err(format!("a length of {n} at byte {at} exceeds the {} bytes left", self.bytes.len()));
        }
        Ok(n)
    }
    fn str(&mut self) -> Result<String, String> {
        let n = self.len(1)?;
        let at = self.at;
        let (text, rest) = self.bytes.split_at(n);
        let text = std::str::from_utf8(text).map_err(|_| format!("the text at byte {at} is not UTF-8"))?.to_string();
        self.bytes = rest;
        self.at += n;
        Ok(text)
    }
    fn f64s(&mut self) -> Result<Vec<f64>, String> {
        let n = self.len(8)?;
        (0..n).map(|_| self.f64()).collect()
    }
    fn usizes(&mut self) -> Result<Vec<usize>, String> {
        let n = self.len(8)?;
        (0..n).map(|_| self.usize()).collect()
    }
    fn vectors(&mut self) -> Result<Vec<Vector3<f64>>, String> {
        let n = self.len(24)?;
        (0..n).map(|_| Ok(Vector3::new(self.f64()?, self.f64()?, self.f64()?))).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::box_mesh;

    /// A state with every kind of field filled, including values decimal text would not keep.
    fn checkpoint() -> Checkpoint {
        let mesh = box_mesh([0.0; 3], [1.0, 0.5, 0.25], [2, 1, 1]);
        let n = mesh.n_nodes();
        let cells = mesh.n_cells();
        let odd = |k: usize| [0.1 + 0.2, -0.0, 5e-324, f64::NAN, 1.0 / 3.0, f64::INFINITY][k % 6] * (k + 1) as f64;
        let bottom = mesh.facet_sets["bottom"].clone();
        let mut phase_times = PhaseTimes::default();
        phase_times.seconds[1] = 0.25;
        let state = SimulationState {
            time: 0.1 + 0.2,
            step: 7,
            initial_positions: mesh.nodes.clone(),
            displacement: (0..n).map(|k| Vector3::new(odd(k), odd(k + 1), odd(k + 2))).collect(),
            velocity: (0..3 * n).map(odd).collect(),
            acceleration: (0..3 * n).map(|k| odd(k + 3)).collect(),
            pressure: (0..n).map(odd).collect(),
            jacobian: (0..cells).map(|k| 1.0 + odd(k) * 1e-3).collect(),
            deposition_time: vec![0.0; cells],
            materials: vec![BlockState {
                law: "log_strain_elastic".into(),
                points: vec![(0..9).map(odd).collect(); cells],
            }],
            dirichlet_nodes: vec![bottom.nodes(), vec![]],
            loads: vec![LoadState { initial_measure: vec![0.5; bottom.len()], facets: bottom }],
            counters: RunCounters { steps: 7, cuts: 1, newton_iterations: 20, ..RunCounters::default() },
            phase_times,
            integrator: vec![odd(4)],
            process: vec![1.0, odd(5), odd(6), odd(7), odd(8), odd(9)],
            contacts: vec![0, 0, 1, 1, 3, 0, 0, 0],
            released: vec![2, 5],
            cut_log: vec![
                CutRecord { step: 3, time: 0.1 + 0.2, dt: 0.05, reason: "linear solver: singular".into() },
                CutRecord { step: 5, time: odd(3), dt: -0.0, reason: "ünïcode".into() },
            ],
            failure: Some(FailureEvent {
                kind: FailureKind::LimitPoint,
                time: 1.0 / 3.0,
                step: 6,
                layers: 4,
                layer: 3,
                detail: "no equilibrium".into(),
                evidence: Some(LimitPointEvidence {
                    kind: EvidenceKind::GrowingDisplacementRate,
                    detail: "1 → 3 m/s".into(),
                }),
                mode: None,
            }),
            structure: StructureState {
                active_cells: cells,
                layers: 4,
                unstable_modes: Some(0),
                yielded_fraction: vec![0.5, odd(2), 0.0, 0.0],
                displacement_rates: vec![1e-3, odd(3), 5e-324],
                mean_speeds: vec![odd(7), 2e-5],
                local_modes: 1,
                local_instabilities: vec![LocalInstability {
                    time: odd(4),
                    step: 5,
                    layers: 3,
                    eigenvalue: -87.8,
                    participating_nodes: odd(5),
                    location: [0.1, odd(6), -0.0],
                    yielded_share: 0.99,
                }],
                stability_unchecked_steps: 2,
            },
            energy: EnergyBalance { initial_kinetic: odd(1), kinetic_gain: 0.1 + 0.2, work: odd(3) },
            mesh,
        };
        Checkpoint {
            scene: SceneIdentity::new(
                "scene.toml",
                &toml::from_str("[mesh]\nsize = [1.0, 2.0]\n").unwrap(),
                &["time.dt=0.1".into()],
            ),
            step_size: 0.05,
            output: OutputState {
                pvd: vec![(0.0, "steps/step_00000.vtu".into()), (0.1 + 0.2, "steps/step_00007.vtu".into())],
                last_written: Some(7),
                wall_seconds: 1.5,
                output_seconds: 0.25,
                linear_solver: LinearSolverStats { solves: 20, numeric_seconds: 1e-3, ..Default::default() },
            },
            state,
        }
    }

    /// Encoding, decoding and encoding again gives the same bytes: every field is stored
    /// losslessly (NaN, -0.0 and subnormals included).
    #[test]
    fn round_trips_bit_for_bit() {
        let bytes = encode_checkpoint(&checkpoint());
        let back = decode_checkpoint(&bytes).unwrap();
        assert_eq!(encode_checkpoint(&back), bytes);
        assert_eq!(back.scene, checkpoint().scene);
        assert_eq!(back.output, checkpoint().output);
        assert_eq!(back.state.counters, checkpoint().state.counters);
        assert_eq!(back.state.phase_times, checkpoint().state.phase_times);
        assert_eq!(back.state.failure, checkpoint().state.failure);
        assert_eq!(back.state.cut_log[0], checkpoint().state.cut_log[0]);
        assert_eq!(back.state.cut_log[1].reason, "ünïcode");
        assert_eq!(back.state.structure.stability_unchecked_steps, 2);
        assert_eq!(back.state.energy.kinetic_gain, 0.1 + 0.2);
        assert_eq!(back.state.displacement[0].y.to_bits(), (-0.0f64).to_bits());
        assert!(back.state.velocity[3].is_nan());
    }

    /// Every truncation, every flipped byte and a wrong version are rejected with a clear error,
    /// never a panic.
    #[test]
    fn rejects_damaged_files() {
        let bytes = encode_checkpoint(&checkpoint());
        for len in 0..bytes.len() {
            let e = decode_checkpoint(&bytes[..len]).unwrap_err();
            assert!(e.contains("truncated") || e.contains("not a strata checkpoint"), "truncated to {len} bytes: {e}");
        }
        for at in (0..bytes.len()).step_by(7) {
            let mut damaged = bytes.clone();
            damaged[at] ^= 0x10;
            assert!(decode_checkpoint(&damaged).is_err(), "byte {at} flipped");
        }
        let mut corrupt = bytes.clone();
        *corrupt.last_mut().unwrap() ^= 1;
        assert!(decode_checkpoint(&corrupt).unwrap_err().contains("corrupt"));
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(decode_checkpoint(&longer).unwrap_err().contains("trailing bytes"));
        let mut future = bytes.clone();
        future[MAGIC.len()..MAGIC.len() + 4].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
        assert_eq!(
            decode_checkpoint(&future).unwrap_err(),
            format!(
                "checkpoint format version {}; this strata reads version {FORMAT_VERSION} only",
                FORMAT_VERSION + 1
            )
        );
        let mut older = bytes.clone();
        older[MAGIC.len()..MAGIC.len() + 4].copy_from_slice(&(FORMAT_VERSION - 1).to_le_bytes());
        let e = decode_checkpoint(&older).unwrap_err();
        assert!(e.contains("an older strata wrote it") && e.contains("run the scene again from the start"), "{e}");
        // A damaged length inside a payload with a valid hash fails without a huge allocation.
        let mut w = Writer::default();
        w.str("scene.toml");
        w.u64(u64::MAX / 2);
        let mut header = MAGIC.to_vec();
        header.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        header.extend_from_slice(&(w.bytes.len() as u64).to_le_bytes());
        header.extend_from_slice(&fnv1a(w.bytes.iter().copied(), FNV_OFFSET).to_le_bytes());
        header.extend_from_slice(&w.bytes);
        assert!(decode_checkpoint(&header).unwrap_err().contains("exceeds"));
    }

    /// A directory keeps the newest two checkpoints; the newest intact one is loaded, a damaged
    /// newer one is skipped with its reason; a version mismatch and an empty directory are errors.
    #[test]
    fn keeps_two_and_falls_back_past_damage() {
        let dir = std::env::temp_dir().join(format!("strata_checkpoints_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        assert!(load_latest_checkpoint(&dir).unwrap_err().contains("no checkpoint directory"));
        std::fs::create_dir_all(&dir).unwrap();
        assert!(load_latest_checkpoint(&dir).unwrap_err().contains("no checkpoint file"));
        let mut c = checkpoint();
        for step in [2, 4, 6] {
            c.state.step = step;
            write_checkpoint(&dir, &c).unwrap();
        }
        let mut names: Vec<String> =
            std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        names.sort();
        assert_eq!(names, ["ckpt_000004.bin", "ckpt_000006.bin"]);
        let newest = dir.join("ckpt_000006.bin");
        let bytes = std::fs::read(&newest).unwrap();
        std::fs::write(&newest, &bytes[..bytes.len() / 2]).unwrap();
        let loaded = load_latest_checkpoint(&dir).unwrap();
        assert_eq!(loaded.checkpoint.state.step, 4);
        assert_eq!(loaded.path, dir.join("ckpt_000004.bin"));
        assert!(loaded.skipped.len() == 1 && loaded.skipped[0].contains("ckpt_000006.bin: truncated"));
        let mut future = bytes.clone();
        future[MAGIC.len()] = 9;
        std::fs::write(&newest, &future).unwrap();
        let e = load_latest_checkpoint(&dir).unwrap_err();
        assert!(e.contains("ckpt_000006.bin: checkpoint format version 9"), "{e}");
        std::fs::write(dir.join(".ckpt_000008.bin.1.0.tmp"), b"partial").unwrap();
        clear_checkpoints(&dir, Some(4)).unwrap();
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        clear_checkpoints(&dir, None).unwrap();
        assert!(load_latest_checkpoint(&dir).unwrap_err().contains("no checkpoint file"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
