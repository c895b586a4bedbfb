//! The scene file format (serde types). Every table rejects unknown keys.

use serde::Deserialize;
use std::collections::BTreeMap;

/// A whole scene.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Free-text title.
    #[serde(default)]
    pub title: String,
    /// Plugin libraries (shared objects with the C ABI of `strata-dylib`), relative to the scene
    /// file; loaded before the rest of the scene is validated, their laws registered under the
    /// names they export.
    #[serde(default)]
    pub libraries: Vec<String>,
    /// The domain.
    pub mesh: MeshSpec,
    /// Materials by name.
    pub materials: BTreeMap<String, MaterialSpec>,
    /// Which physical effects run.
    #[serde(default)]
    pub effects: Effects,
    /// Gravity settings (used when `effects.gravity`).
    #[serde(default)]
    pub gravity: GravitySpec,
    /// Dirichlet conditions.
    #[serde(default)]
    pub boundary: Vec<BoundarySpec>,
    /// Surface loads.
    #[serde(default)]
    pub loads: Vec<LoadSpec>,
    /// Time span, step and integrator.
    pub time: TimeSpec,
    /// Nonlinear and linear solver settings.
    #[serde(default)]
    pub solver: SolverSpec,
    /// Discretisation options.
    #[serde(default)]
    pub formulation: FormulationSpec,
    /// Output settings.
    #[serde(default)]
    pub output: OutputSpec,
    /// Quantities recorded in `history.csv` at every step.
    #[serde(default)]
    pub probes: Vec<ProbeSpec>,
    /// The remesher and the PFEM bodies (used when `effects.remeshing`).
    pub remeshing: Option<RemeshingSpec>,
    /// The tying pairs (used when `effects.tying`): one `[tying]` table or several `[[tying]]`.
    #[serde(default, deserialize_with = "one_or_many")]
    pub tying: Vec<PluginSpec>,
    /// Element activation and failure detection (used when `effects.activation`).
    pub activation: Option<ActivationSpec>,
    /// Rigid obstacles: print bed, formwork, walls (used when `effects.contact`).
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// The nozzle of a 2D print: path, slot, walls and inlet (used when `effects.inlet`).
    pub nozzle: Option<NozzleSpec>,
    /// What `strata accuracy` measures the error of (the engine ignores this table).
    pub verification: Option<VerificationSpec>,
}

/// How the mesh is made.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshSpec {
    /// `rectangle` (2D), `quadrilateral` (2D, a mapped mesh of a convex quadrilateral), `box` (3D),
    /// `cylinder` (3D, a circular cylinder standing on `z = origin[2]`) or `gmsh` (a `.msh` 4.1
    /// ASCII file).
    pub generator: String,
    /// Lower corner of a generated rectangle/box, centre of the bottom face of a cylinder
    /// (default: the origin).
    pub origin: Option<Vec<f64>>,
    /// Edge lengths of a generated rectangle/box, m.
    pub size: Option<Vec<f64>>,
    /// Number of divisions per direction of a generated rectangle/box; `[rings, layers]` of a
    /// cylinder.
    pub divisions: Option<Vec<usize>>,
    /// Radius of a `cylinder`, m.
    pub radius: Option<f64>,
    /// Height of a `cylinder`, m.
    pub height: Option<f64>,
    /// Only the half `y ≥ origin[1]` of a `cylinder` (the half model of a print with a symmetry
    /// plane through the nozzle axis; facet set `symmetry` on the cut), default false.
    pub half: Option<bool>,
    /// Path of a Gmsh file, relative to the scene file.
    pub file: Option<String>,
    /// Corners `[[x, y], ...]` (4, counter-clockwise) of a `quadrilateral`; its facet sets are
    /// `bottom` (corners 1–2), `right` (2–3), `top` (4–3), `left` (1–4).
    pub corners: Option<Vec<[f64; 2]>>,
    /// Further bodies, meshed independently and not connected to this one (join them with a
    /// `[tying]` plugin); their block and set names get the body's `prefix`.
    #[serde(default)]
    pub bodies: Vec<BodySpec>,
    /// The printed structure of generator `swept` (3D) or `stacked` (2D).
    pub sweep: Option<SweepSpec>,
}

/// `[mesh.sweep]`: a layer cross-section swept along a nozzle path for `layers` layers (3D,
/// generator `swept`: tetrahedra; 2D, generator `stacked`: the plane-strain cross-section of a
/// straight wall). The mesh has one block `wall`, the facet set `bed` (under layer 0) and the
/// cells know their layer and the time the nozzle passes them.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// `rectangle`, or a CSV file of the polygon `w, z` (relative to the scene).
    pub section: String,
    /// Width of a rectangular section, m.
    pub width: Option<f64>,
    /// Layer height, m (the section's height).
    pub height: f64,
    /// Cells of a rectangular section `[across, up]` (default [2, 1]).
    pub divisions: Option<[usize; 2]>,
    /// Nozzle path: `straight`, `circle`, `rounded_rectangle`, a `.rhai` script (relative to
    /// the scene) that builds the path of all layers, or a G-code file (`.gcode`, `.gco`, `.nc`;
    /// its extruding moves are the layers, the travel between them the pauses).
    pub path: String,
    /// Length unit of a G-code `path` before any G20/G21: `mm` (default), `cm`, `m` or `in`.
    pub gcode_units: Option<String>,
    /// Length of a straight path, m.
    pub length: Option<f64>,
    /// Outer size `[x, y]` of a rounded rectangle, m.
    pub size: Option<[f64; 2]>,
    /// Radius of a circle, or the corner radius of a rounded rectangle, m.
    pub radius: Option<f64>,
    /// Printing speed of a built-in path, m/s.
    pub speed: Option<f64>,
    /// Number of layers.
    pub layers: usize,
    /// Pause between layers, s.
    #[serde(default)]
    pub time_gap: f64,
    /// Cell length along the path, m (3D).
    pub spacing: Option<f64>,
    /// Start of the path = centre of the bottom of layer 0's section, m (default the origin).
    pub origin: Option<[f64; 3]>,
    /// Sideways (+x) imperfection at the top, m: nodes move by `δ (z/H)²`.
    #[serde(default)]
    pub imperfection: f64,
}

/// `[activation]`: what counts as a failure of the printed structure.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActivationSpec {
    /// Detect loss of stability by the inertia of the LDLᵀ factorization (default true).
    #[serde(default = "yes")]
    pub stability: bool,
    /// Yielded volume fraction of a layer that counts as plastic collapse (default 0.9; 0: off).
    #[serde(default = "default_collapse_fraction")]
    pub collapse_fraction: f64,
    /// Displacement rate (m/s) that counts as plastic collapse by flow (default: the build speed
    /// of the print, its height over its printing time; 0: off).
    #[serde(default)]
    pub collapse_speed: Option<f64>,
    /// Stop the run at the first failure (default true).
    #[serde(default = "yes")]
    pub stop: bool,
    /// Lowest layers whose yielded fraction goes to `history.csv` (default 3).
    #[serde(default = "default_monitored_layers")]
    pub monitored_layers: usize,
}

impl Default for ActivationSpec {
    fn default() -> Self {
        Self { stability: true, collapse_fraction: 0.9, collapse_speed: None, stop: true, monitored_layers: 3 }
    }
}

fn yes() -> bool {
    true
}

fn default_collapse_fraction() -> f64 {
    0.9
}

fn default_monitored_layers() -> usize {
    3
}

/// `[[obstacles]]`: a rigid body the material cannot enter: an axis-aligned box, the half-space
/// behind a plane of any orientation, or a (hollow) circular cylinder.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Name (history columns `<name>_force_x`, …).
    pub name: String,
    /// `"box"` (default: `lower`, `upper`), `"plane"` (`point`, `normal`) or `"cylinder"`
    /// (`base`, `axis`, `length`, `radius`, `inner_radius`).
    #[serde(default = "box_shape")]
    pub shape: String,
    /// Box: lower corner, m (`dim` numbers).
    pub lower: Option<Vec<f64>>,
    /// Box: upper corner, m (`dim` numbers).
    pub upper: Option<Vec<f64>>,
    /// Plane: a point of the plane, m (`dim` numbers).
    pub point: Option<Vec<f64>>,
    /// Plane: its normal, pointing out of the obstacle into the material (`dim` numbers, any
    /// length > 0; normalised).
    pub normal: Option<Vec<f64>>,
    /// Cylinder: centre of its base, m (`dim` numbers).
    pub base: Option<Vec<f64>>,
    /// Cylinder (3D): direction of its axis from the base (3 numbers, any length > 0;
    /// normalised). A 2D cylinder is a disc or ring, its axis along z.
    pub axis: Option<Vec<f64>>,
    /// Cylinder (3D): length along the axis, m.
    pub length: Option<f64>,
    /// Cylinder: outer radius, m.
    pub radius: Option<f64>,
    /// Cylinder: inner radius, m (default 0: solid; > 0: a tube whose bore the material fills,
    /// e.g. a round nozzle open at both ends).
    pub inner_radius: Option<f64>,
    /// `"frictionless"` (default), `"sticking"` (no slip) or `"symmetry"` (frictionless and
    /// bilateral: a symmetry plane).
    #[serde(default = "frictionless")]
    pub contact: String,
    /// Whether it moves with the nozzle (`[nozzle]` path; default false: fixed).
    #[serde(default)]
    pub moves_with_nozzle: bool,
}

fn box_shape() -> String {
    "box".into()
}

fn frictionless() -> String {
    "frictionless".into()
}

/// `[nozzle]`: a 2D plane-strain slot nozzle, or a 3D round nozzle. Its outlet centre follows
/// `path`; in 2D its two walls (rigid obstacles moving with it) bound the slot of `width`, in 3D a
/// tube (a hollow cylinder moving with it) the bore of diameter `width`; the inlet (node set
/// `inlet_set` of the initial mesh, at `inlet_height` above the outlet: a row across the slot, a
/// disk across the bore) is pushed down at `v_in = Q/A` (`A = d` per unit depth in 2D, the disk's
/// area in 3D).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NozzleSpec {
    /// `"straight"` (along +x, `length` at `speed`), a `.rhai` process script defining the path
    /// (and possibly the rate), or a G-code file (`.gcode`, `.gco`, `.nc`: a longitudinal section,
    /// x = X, y = Z), relative to the scene file.
    pub path: String,
    /// Outlet centre at `t = 0`, m (`[x, y]` in 2D, `[x, y, z]` in 3D).
    pub origin: Vec<f64>,
    /// Length of a straight path, m.
    pub length: Option<f64>,
    /// Printing speed `v` of a straight path, m/s (also the `v` of `Q = k_Q v h`).
    pub speed: Option<f64>,
    /// Layers of a straight path (default 1): layer `k` is the line raised by `k·k_Q h`, the
    /// nozzle jumping back to its start after `time_gap`.
    pub layers: Option<usize>,
    /// Pause before every layer after the first of a straight path, s (default 0).
    pub time_gap: Option<f64>,
    /// Slot width (2D) or nozzle diameter (3D) `d`, m.
    pub width: f64,
    /// 3D only: `"y"` for the half model cut by the symmetry plane `y = origin[1]` through the
    /// nozzle axis (the model at `y ≥ origin[1]`, `Q` the half model's rate); default: the whole
    /// nozzle.
    pub symmetry: Option<String>,
    /// Standoff `h`: height of the outlet above the print bed, m (the `h` of `Q = k_Q v h`).
    pub standoff: f64,
    /// Height of the inlet (the 2D row, the 3D disk) above the outlet, m.
    pub inlet_height: f64,
    /// Height of a new row of cells at the inlet, m (the remesher's spacing is a good choice).
    pub spacing: f64,
    /// Thickness of each wall, m (default: the slot width).
    pub wall_thickness: Option<f64>,
    /// Height of the walls above the outlet, m (default: twice the inlet height).
    pub wall_height: Option<f64>,
    /// Contact on the walls: `"frictionless"` (default) or `"sticking"`.
    #[serde(default = "frictionless")]
    pub walls: String,
    /// Flow-rate factor `k_Q` of `Q = k_Q v h` (per unit depth; default 1: the layer height is `h`).
    pub flow_factor: Option<f64>,
    /// Time over which the rate ramps up from 0, s (default 0).
    pub ramp_time: Option<f64>,
    /// A `.rhai` script defining `fn rate(t)` (m²/s per unit depth in 2D, m³/s in 3D), or the G-code file of `path`
    /// (the rate from its E axis), instead of `k_Q v h`.
    pub rate: Option<String>,
    /// Length unit of a G-code `path` before any G20/G21: `mm` (default), `cm`, `m` or `in`; F is
    /// in this unit per minute.
    pub gcode_units: Option<String>,
    /// Area deposited per unit of E of a G-code `path` in the section (m² per unit of E, per unit
    /// depth): `Q = volume_per_e · ΔE / duration` when `rate` names the G-code file.
    pub volume_per_e: Option<f64>,
    /// Node set of the initial mesh holding the inlet row (2D) or disk (3D) (default `top`).
    #[serde(default = "default_inlet_set")]
    pub inlet_set: String,
    /// Every layer of the path its own PFEM body, tied to the layer below.
    pub layer_bodies: Option<LayerBodiesSpec>,
}

/// `[nozzle.layer_bodies]`: the tying of every layer to the one below.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayerBodiesSpec {
    /// Registry name of the tying plugin (`transmission_matrix`: the seed paper).
    pub tying: String,
    /// Its parameters except `target` and `source` (set to `layer_k.surface` and
    /// `layer_{k-1}.surface`).
    #[serde(default)]
    pub parameters: toml::Table,
}

fn default_inlet_set() -> String {
    "top".into()
}

/// One more body of the mesh: a mesh specification like `[mesh]` and a name prefix.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Prefix of the body's block and set names (e.g. `"layer2."`: its `bottom` becomes
    /// `layer2.bottom`); names that then coincide with existing ones are merged.
    pub prefix: String,
    /// As `mesh.generator`.
    pub generator: String,
    /// As `mesh.origin`.
    pub origin: Option<Vec<f64>>,
    /// As `mesh.size`.
    pub size: Option<Vec<f64>>,
    /// As `mesh.divisions`.
    pub divisions: Option<Vec<usize>>,
    /// As `mesh.radius`.
    pub radius: Option<f64>,
    /// As `mesh.height`.
    pub height: Option<f64>,
    /// As `mesh.file`.
    pub file: Option<String>,
    /// As `mesh.corners`.
    pub corners: Option<Vec<[f64; 2]>>,
}

/// One material and where it applies.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Registry name of the material law.
    pub law: String,
    /// Mesh blocks made of this material.
    pub blocks: Vec<String>,
    /// Parameters, validated against the law's schema.
    #[serde(default)]
    pub parameters: toml::Table,
    /// The aging law (`plugin` and `parameters`), used when `effects.aging` is on.
    pub aging: Option<PluginSpec>,
}

/// The physical effects of a scene. The engine builds only what is enabled.
#[derive(Debug, Clone, Copy, Default, Deserialize, serde::Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Effects {
    /// Inertia (needs a dynamic integrator such as `alpha_bossak`).
    #[serde(default)]
    pub inertia: bool,
    /// Self-weight.
    #[serde(default)]
    pub gravity: bool,
    /// Evolution of properties with age.
    #[serde(default)]
    pub aging: bool,
    /// Viscoplastic flow.
    #[serde(default)]
    pub viscoplasticity: bool,
    /// PFEM remeshing (needs `[remeshing]`).
    #[serde(default)]
    pub remeshing: bool,
    /// Tying of non-matching meshes (needs `[tying]`).
    #[serde(default)]
    pub tying: bool,
    /// Extrusion through the inlet of a moving nozzle (needs `[nozzle]` and `contact`).
    #[serde(default)]
    pub inlet: bool,
    /// Non-penetration of rigid obstacles (needs `[[obstacles]]` or `[nozzle]`).
    #[serde(default)]
    pub contact: bool,
    /// Element activation along the nozzle path.
    #[serde(default)]
    pub activation: bool,
}

/// Gravity.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GravitySpec {
    /// Gravitational acceleration vector, m/s² (default: 9.81 m/s² along -y in 2D, -z in 3D).
    pub acceleration: Option<Vec<f64>>,
    /// Time amplitude `[[t, s], ...]` of gravity (default: constant 1).
    pub amplitude: Option<Vec<[f64; 2]>>,
}

/// A Dirichlet condition.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundarySpec {
    /// Node or facet set.
    pub set: String,
    /// `fixed` (all components zero), `roller` (zero normal component; `components` names it, or
    /// it is taken from the set's plane), `displacement` or `velocity` (prescribed `value`s).
    #[serde(rename = "type")]
    pub kind: String,
    /// Components (`x`, `y`, `z`) for `roller`, `displacement`, `velocity`.
    pub components: Option<Vec<String>>,
    /// One value per component (m or m/s).
    pub value: Option<Vec<f64>>,
    /// Time amplitude `[[t, s], ...]` scaling the values (default: constant 1).
    pub amplitude: Option<Vec<[f64; 2]>>,
}

/// A surface load.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadSpec {
    /// Facet set.
    pub set: String,
    /// `traction` (vector, Pa, per initial area, fixed direction) or `pressure` (scalar, Pa,
    /// normal to the current surface, positive into the body).
    #[serde(rename = "type")]
    pub kind: String,
    /// Traction vector or pressure value.
    pub value: toml::Value,
    /// Time amplitude `[[t, s], ...]` (default: constant 1).
    pub amplitude: Option<Vec<[f64; 2]>>,
}

/// Time span, step and integrator.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    /// End time, s.
    pub end: f64,
    /// Nominal step, s.
    pub dt: f64,
    /// Registry name of the integrator (default `quasi_static`).
    #[serde(default = "default_integrator")]
    pub integrator: String,
    /// Integrator parameters.
    #[serde(default)]
    pub parameters: toml::Table,
    /// Adaptive time stepping (absent: the nominal step `dt`, halved on failure and doubled back).
    pub adaptive: Option<AdaptiveSpec>,
}

/// `[time.adaptive]`: grow the step after easy convergence, cut after a failure.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdaptiveSpec {
    /// Smallest step, s (> 0).
    pub min_dt: f64,
    /// Largest step, s (default: 10 × `dt`).
    pub max_dt: Option<f64>,
    /// Growth factor after an easy step (> 1, default 1.5).
    #[serde(default = "default_growth")]
    pub growth: f64,
    /// Newton iterations of an easy step (default 4).
    #[serde(default = "default_easy_iterations")]
    pub easy_iterations: usize,
}

fn default_growth() -> f64 {
    1.5
}
fn default_easy_iterations() -> usize {
    4
}

fn default_integrator() -> String {
    "quasi_static".into()
}

/// Solver settings.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// Registry name of the linear solver (default `faer_ldlt`, which falls back to LU by itself).
    #[serde(default = "default_linear")]
    pub linear: String,
    /// Relative tolerance of residual and increment norms.
    #[serde(default = "default_rtol")]
    pub relative_tolerance: f64,
    /// Absolute floors relative to the model scales.
    #[serde(default = "default_atol")]
    pub absolute_tolerance: f64,
    /// Newton iteration cap.
    #[serde(default = "default_max_iterations")]
    pub max_iterations: usize,
    /// Consecutive step cuts before the run stops.
    #[serde(default = "default_max_cuts")]
    pub max_cuts: usize,
    /// Step factor of a cut.
    #[serde(default = "default_cut_factor")]
    pub cut_factor: f64,
    /// Backtracking line search on the Newton corrections (false: full Newton steps).
    #[serde(default = "default_true")]
    pub line_search: bool,
    /// Largest number of step-length reductions per Newton correction.
    #[serde(default = "default_max_backtracks")]
    pub max_backtracks: usize,
}

fn default_linear() -> String {
    "faer_ldlt".into()
}
fn default_rtol() -> f64 {
    1e-8
}
fn default_atol() -> f64 {
    1e-12
}
fn default_max_iterations() -> usize {
    25
}
fn default_max_cuts() -> usize {
    6
}
fn default_cut_factor() -> f64 {
    0.5
}
fn default_max_backtracks() -> usize {
    crate::engine::LineSearch::default().max_backtracks
}

impl Default for SolverSpec {
    fn default() -> Self {
        Self {
            linear: default_linear(),
            relative_tolerance: default_rtol(),
            absolute_tolerance: default_atol(),
            max_iterations: default_max_iterations(),
            max_cuts: default_max_cuts(),
            cut_factor: default_cut_factor(),
            line_search: true,
            max_backtracks: default_max_backtracks(),
        }
    }
}

/// Discretisation options.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FormulationSpec {
    /// Gradient choice: `cell` (one stress point and gradient per cell) or `smoothed` (one stress
    /// point per edge in 2D / face in 3D, gradients averaged over the cells sharing it).
    #[serde(default = "default_gradient")]
    pub gradient: String,
    /// Polynomial pressure projection stabilisation.
    #[serde(default = "default_true")]
    pub pressure_stabilization: bool,
}

fn default_gradient() -> String {
    "cell".into()
}
fn default_true() -> bool {
    true
}

impl Default for FormulationSpec {
    fn default() -> Self {
        Self { gradient: default_gradient(), pressure_stabilization: true }
    }
}

/// Output settings.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Write a VTU file every this many steps (0: only the initial and final states).
    #[serde(default = "default_every")]
    pub every: usize,
    /// Instants at which the state is written as well, s (strictly increasing, within
    /// `(0, time.end]`): the time loop lands a step on each, which writes a VTU frame and, in a
    /// layered print, the layer profiles (`layers/profile_at_<k>.csv`).
    #[serde(default)]
    pub at: Vec<f64>,
    /// `strata run` writes a checkpoint every this many steps (0: not by step count).
    #[serde(default)]
    pub checkpoint_every: usize,
    /// `strata run` writes a checkpoint after this many wall-clock minutes (0: not by time);
    /// unset: [`DEFAULT_CHECKPOINT_MINUTES`] (see [`OutputSpec::checkpoint_minutes`]).
    #[serde(default)]
    pub checkpoint_minutes: Option<f64>,
}

/// Wall-clock minutes between checkpoints when a scene does not set `output.checkpoint_minutes`:
/// a long run can always be resumed, and a short one (under 10 minutes) writes none.
pub const DEFAULT_CHECKPOINT_MINUTES: f64 = 10.0;

impl OutputSpec {
    /// Wall-clock minutes between checkpoints: `output.checkpoint_minutes`, or
    /// [`DEFAULT_CHECKPOINT_MINUTES`] when it is not set.
    pub fn checkpoint_minutes(&self) -> f64 {
        self.checkpoint_minutes.unwrap_or(DEFAULT_CHECKPOINT_MINUTES)
    }

    /// Whether the scene itself asks for checkpoints (`checkpoint_every` or `checkpoint_minutes`
    /// set and not 0), as opposed to the default.
    pub fn checkpoints_requested(&self) -> bool {
        self.checkpoint_every > 0 || self.checkpoint_minutes.is_some_and(|m| m != 0.0)
    }
}

fn default_every() -> usize {
    1
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self { every: 1, at: Vec::new(), checkpoint_every: 0, checkpoint_minutes: None }
    }
}

/// A quantity recorded at every step.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeSpec {
    /// Column name in `history.csv`.
    pub name: String,
    /// `displacement`, `velocity` or `pressure`.
    pub quantity: String,
    /// Component (`x`, `y`, `z`) of a vector quantity.
    pub component: Option<String>,
    /// Point in the initial configuration; the probe reads the nearest node.
    pub point: Vec<f64>,
}

/// `[remeshing]`: the remesher plugin and the bodies it remeshes one by one.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RemeshingSpec {
    /// Registry name of the remesher.
    pub plugin: String,
    /// Parameters, validated against the remesher's schema.
    #[serde(default)]
    pub parameters: toml::Table,
    /// The PFEM bodies, each remeshed from its own particles by its own remesher (empty: the
    /// whole mesh is one body).
    #[serde(default)]
    pub bodies: Vec<RemeshBodySpec>,
}

/// One entry of `remeshing.bodies`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RemeshBodySpec {
    /// Name of the body; its boundary is the facet set `<name>.surface`.
    pub name: String,
    /// Mesh blocks of the body.
    pub blocks: Vec<String>,
}

/// One table or an array of tables (`[tying]` or `[[tying]]`), as a list.
fn one_or_many<'de, D: serde::Deserializer<'de>>(deserializer: D) -> Result<Vec<PluginSpec>, D::Error> {
    struct Visitor;
    impl<'de> serde::de::Visitor<'de> for Visitor {
        type Value = Vec<PluginSpec>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a table with `plugin` or an array of such tables")
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
            PluginSpec::deserialize(serde::de::value::MapAccessDeserializer::new(map)).map(|p| vec![p])
        }
        fn visit_seq<A: serde::de::SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
            Vec::deserialize(serde::de::value::SeqAccessDeserializer::new(seq))
        }
    }
    deserializer.deserialize_any(Visitor)
}

/// A plugin chosen by name, with parameters.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PluginSpec {
    /// Registry name.
    pub plugin: String,
    /// Parameters, validated against the plugin's schema.
    #[serde(default)]
    pub parameters: toml::Table,
}

/// The error measure of `strata accuracy`: the final values (last row of `history.csv`) of some
/// columns, compared with closed-form values when the scene has them. Only `strata accuracy`
/// reads this table; the engine ignores it.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VerificationSpec {
    /// `history.csv` columns (probe names) whose values at the final step are compared.
    pub columns: Vec<String>,
    /// The closed-form final values, one per column. Without them the error of each run is
    /// measured against the finest run of the comparison.
    pub exact: Option<Vec<f64>>,
    /// The closed form and its source (free text, copied into `accuracy.json`).
    #[serde(default)]
    pub description: String,
}
