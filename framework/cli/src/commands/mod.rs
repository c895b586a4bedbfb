//! The subcommands.

pub mod accuracy;
pub mod check;
pub mod plugins;
pub mod point;
pub mod run;
pub mod study;

use crate::Failure;
use std::path::Path;
use strata::plugin::Registry;
use strata::scene::{BuiltScene, build, load_libraries, load_scene, scene_dir};

/// Loads a scene, loads its plugin libraries into `registry`, then validates and builds it;
/// invalid input (including a library that cannot be loaded) → status 2.
pub fn build_scene(path: &Path, overrides: &[String], mut registry: Registry) -> Result<BuiltScene, Failure> {
    let invalid = |e: strata::scene::SceneError| Failure { status: crate::exit::INVALID_INPUT, message: e.to_string() };
    let scene = load_scene(path, overrides).map_err(invalid)?;
    let (file, dir) = (path.display().to_string(), scene_dir(path));
    load_libraries(&scene.libraries, &file, &dir, &mut registry).map_err(invalid)?;
    build(&scene, &file, &dir, &registry).map_err(invalid)
}
