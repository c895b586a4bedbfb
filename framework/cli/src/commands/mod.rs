//! The subcommands.

pub mod check;
pub mod plugins;
pub mod point;
pub mod run;

use crate::Failure;
use std::path::Path;
use strata::scene::{BuiltScene, build, load_scene, scene_dir};

/// Loads, validates and builds a scene with the built-in plugins; invalid input → status 2.
pub fn build_scene(path: &Path, overrides: &[String]) -> Result<BuiltScene, Failure> {
    let invalid = |e: strata::scene::SceneError| Failure { status: 2, message: e.to_string() };
    let scene = load_scene(path, overrides).map_err(invalid)?;
    let registry = strata_builtin::builtin_registry();
    build(&scene, &path.display().to_string(), &scene_dir(path), &registry).map_err(invalid)
}
