//! Scenes: the TOML description of a run, its validation, and the plan it builds.
//!
//! A scene names the mesh, the materials of its blocks, boundary conditions and loads, the
//! effects that run, the time integrator and span, the solver and the output. Unknown keys are
//! rejected; every error names the file and the line/column or the key path, and what is allowed.

mod build;
mod gcode;
mod layers;
mod load;
mod obstacle_shape;
mod overrides;
mod plan;
pub mod plausibility;
mod process;
mod round_nozzle;
mod schema;
mod size;
mod structure;
pub mod suggest;

pub(crate) use build::check_libraries_loaded;
pub use build::{BuiltScene, Probe, ProbeQuantity, build, build_material, load_libraries};
pub use layers::layer_name;
pub(crate) use load::describe;
pub use load::{SceneError, load_scene, load_scene_table, parse_scene, scene_dir};
pub use overrides::apply_override;
pub use plan::plan;
pub use plausibility::{Warning, plausibility};
pub use schema::*;
pub use size::{SizeEstimate, estimate_size};
