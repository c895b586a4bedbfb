//! `summary.json`: what ran, how long each phase took, Newton and linear-solver statistics.

use crate::engine::{RunCounters, Simulation};
use crate::plugin::LinearSolverStats;
use crate::scene::Effects;
use serde::Serialize;
use std::collections::BTreeMap;

/// The run summary (its fields are listed in docs/output.md, tested against a run's file).
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// Version of strata that ran it.
    pub version: String,
    /// The scene file as given on the command line (`None` for a programmatic model).
    pub scene: Option<String>,
    /// The `--set` overrides, in order.
    pub overrides: Vec<String>,
    /// `completed`, `failed`, or `interrupted` (stopped on request, e.g. Ctrl-C, after an accepted
    /// step; resumable from its checkpoint).
    pub status: String,
    /// Diagnosis when the run failed.
    pub failure: Option<String>,
    /// The failure of the printed structure (element activation runs): kind, time, layers.
    pub structure_failure: Option<crate::engine::FailureEvent>,
    /// The structure at the last accepted step (element activation runs).
    pub structure: Option<crate::engine::StructureState>,
    /// What the run could not check although the scene asked for it (e.g. loss of stability
    /// without a solver that reports the inertia of the tangent).
    pub warnings: Vec<String>,
    /// Domain measure (area in 2D, volume in 3D) bookkeeping: what the inlet and activation
    /// added, what the remeshes changed, and the material's net change.
    pub measure: MeasureSummary,
    /// Force and contact nodes of every rigid obstacle at the last accepted step.
    pub obstacles: Vec<ObstacleSummary>,
    /// The layer post-processing of a layered print (`layers/summary.json`), `None` otherwise.
    pub layers: Option<super::layers::LayersSummary>,
    /// Simulated time reached, s.
    pub time_reached: f64,
    /// The value of every probe at the last accepted step (the last row of `history.csv`), in
    /// the probe's unit (m, m/s or Pa).
    pub probes: BTreeMap<String, f64>,
    /// Wall time of the whole run, s.
    pub wall_seconds: f64,
    /// Wall time per phase of the step, s.
    pub phase_seconds: BTreeMap<String, f64>,
    /// Wall time of the phases that exist only for an effect, s: `remeshing` (remesh), `tying`
    /// (building the constraint), `activation`, `inlet` (creating rows), `contact` (detection and
    /// the penetration check), `gravity_and_inertia` (the loads phase, surface loads included).
    /// Aging and viscoplasticity run inside the stress update and cost what the law spends there
    /// (docs/effects.md measures them by switching them off).
    pub effect_seconds: BTreeMap<String, f64>,
    /// Step, cut and iteration counters.
    pub counters: RunCounters,
    /// Every cut (the first 1000) with its step, time, size and reason.
    pub cuts: Vec<crate::engine::CutRecord>,
    /// Newton iterations (linear solves, rejected attempts included) per accepted step.
    pub newton_iterations_per_step: f64,
    /// Mean wall time per accepted step, s.
    pub seconds_per_step: f64,
    /// Mean wall time of stress update + assembly + loads + solve per Newton iteration, s.
    pub seconds_per_newton_iteration: f64,
    /// Linear-solver statistics.
    pub linear_solver: LinearSolverStats,
    /// Problem sizes.
    pub sizes: BTreeMap<String, usize>,
    /// Effects that ran.
    pub effects: Effects,
    /// Plugins used, by role.
    pub plugins: BTreeMap<String, String>,
}

/// The domain measure balance of a run (area per unit depth in 2D).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct MeasureSummary {
    /// At the start.
    pub initial: f64,
    /// At the last accepted step.
    pub current: f64,
    /// Extruded through the inlet, `∫ Q dt`.
    pub extruded: f64,
    /// Of the cells added (inlet rows, activated cells).
    pub created: f64,
    /// Accumulated change by the remeshes, `Σ (after − before)`.
    pub remeshing: f64,
    /// Measure cut from the layers the nozzle left (layered prints, engine/layers.rs).
    pub cut: f64,
    /// The material's net change, `current − initial − created + cut`.
    pub net_change: f64,
    /// `net_change / (initial + created)`.
    pub relative_net_change: f64,
    /// Stress-free measure of the material, `Σ V/J` (mass over reference density).
    pub stress_free: f64,
    /// Stress-free measure of the created material (inlet rows at the inlet's pressure,
    /// activated cells), `Σ V/J` over the new cells when they were made.
    pub created_mass: f64,
    /// Stress-free measure of the cut material.
    pub cut_mass: f64,
    /// Relative mass change, `(stress_free − initial − created_mass + cut_mass) / (initial +
    /// created_mass)`.
    pub relative_mass_change: f64,
    /// Change of the stress-free measure by the remeshes (material a new boundary left out or
    /// took in, and the projection error of `J`), accumulated.
    pub remeshing_mass: f64,
    /// Relative mass change that neither the inlet, the activation nor the remeshes explain,
    /// `(stress_free − initial − created_mass + cut_mass − remeshing_mass) / (initial + created_mass)`: the time
    /// steps conserve the stress-free measure exactly (engine/volume.rs), so this is round-off
    /// unless something loses or gains material unreported.
    pub relative_unexplained_mass_change: f64,
}

/// One rigid obstacle at the last accepted step.
#[derive(Debug, Clone, Serialize)]
pub struct ObstacleSummary {
    /// Name.
    pub name: String,
    /// Force it exerts on the material, N (per unit depth in 2D).
    pub force: Vec<f64>,
    /// Nodes in contact with it.
    pub contacts: usize,
}

/// Summary of `sim` after `wall_seconds` of running, `output_seconds` of which went to writing
/// files.
pub fn summarize(
    sim: &Simulation,
    wall_seconds: f64,
    output_seconds: f64,
    effects: Effects,
    plugins: &[(String, String)],
    failure: Option<String>,
) -> RunSummary {
    use crate::engine::Phase;
    let c = &sim.counters;
    let t = &sim.phase_times;
    let newton = t.get(Phase::StressUpdate) + t.get(Phase::Assemble) + t.get(Phase::Loads) + t.get(Phase::Solve);
    let mesh = &sim.model.mesh;
    let sizes = BTreeMap::from([
        ("nodes".to_string(), mesh.n_nodes()),
        ("cells".to_string(), mesh.n_cells()),
        ("stress_points".to_string(), sim.stress_points().len()),
        ("unknowns".to_string(), mesh.n_nodes() * (mesh.dim + 1)),
        ("equations".to_string(), sim.n_equations()),
        ("dimension".to_string(), mesh.dim),
    ]);
    let balance = sim.measure_balance;
    let current = mesh.total_measure(&mesh.nodes);
    let stress_free = sim.stress_free_measure();
    let measure = MeasureSummary {
        initial: balance.initial,
        current,
        extruded: balance.extruded,
        created: balance.created,
        remeshing: balance.remeshing,
        cut: balance.cut,
        net_change: balance.net_change(current),
        relative_net_change: balance.net_change(current) / (balance.initial + balance.created),
        stress_free,
        created_mass: balance.created_mass,
        cut_mass: balance.cut_mass,
        relative_mass_change: balance.mass_change(stress_free) / (balance.initial + balance.created_mass),
        remeshing_mass: balance.remeshing_mass,
        relative_unexplained_mass_change: (balance.mass_change(stress_free) - balance.remeshing_mass)
            / (balance.initial + balance.created_mass),
    };
    let obstacles = sim
        .model
        .process
        .obstacles
        .iter()
        .zip(sim.obstacle_forces().iter().zip(sim.obstacle_contact_counts()))
        .map(|(o, (f, &contacts))| ObstacleSummary {
            name: o.name.clone(),
            force: f.as_slice()[..mesh.dim].to_vec(),
            contacts,
        })
        .collect();
    RunSummary {
        version: env!("CARGO_PKG_VERSION").to_string(),
        scene: None,
        overrides: Vec::new(),
        probes: BTreeMap::new(),
        measure,
        obstacles,
        layers: None,
        status: if failure.is_some() { "failed" } else { "completed" }.into(),
        failure,
        structure_failure: sim.failure.clone(),
        structure: sim.has_activation().then(|| sim.structure.clone()),
        warnings: sim.structure_warnings(),
        time_reached: sim.time,
        wall_seconds,
        phase_seconds: t
            .entries()
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .chain([("output".to_string(), output_seconds)])
            .collect(),
        effect_seconds: BTreeMap::from([
            ("remeshing".to_string(), t.get(Phase::Remesh)),
            ("tying".to_string(), t.get(Phase::Tying)),
            ("activation".to_string(), t.get(Phase::Activation)),
            ("inlet".to_string(), t.get(Phase::Inlet)),
            ("contact".to_string(), t.get(Phase::Contact)),
            ("gravity_and_inertia".to_string(), t.get(Phase::Loads)),
        ]),
        counters: c.clone(),
        cuts: sim.cut_log.clone(),
        newton_iterations_per_step: c.newton_iterations as f64 / c.steps.max(1) as f64,
        seconds_per_step: t.total() / c.steps.max(1) as f64,
        seconds_per_newton_iteration: newton / c.newton_iterations.max(1) as f64,
        linear_solver: sim.plugins.linear_solver.stats(),
        sizes,
        effects,
        plugins: plugins.iter().cloned().collect(),
    }
}
