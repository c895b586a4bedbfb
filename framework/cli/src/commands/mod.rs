//! The subcommands.

pub mod accuracy;
pub mod check;
pub mod plugins;
pub mod point;
pub mod run;
mod size;
pub mod study;

use crate::Failure;
use std::path::Path;
use strata::plugin::Registry;
use strata::scene::{BuiltScene, build, estimate_size, load_libraries, load_scene, plausibility, scene_dir};

/// Loads a scene, loads its plugin libraries into `registry`, estimates its size (refused above
/// the machine's memory unless `allow_large`), then validates and builds it and prints its
/// plausibility warnings to stderr; invalid input (including a library that cannot be loaded)
/// → status 2. Returns the scene and the size line of the plan.
pub fn build_scene(
    path: &Path,
    overrides: &[String],
    mut registry: Registry,
    allow_large: bool,
) -> Result<(BuiltScene, String), Failure> {
    let invalid = |e: strata::scene::SceneError| Failure { status: crate::exit::INVALID_INPUT, message: e.to_string() };
    let scene = load_scene(path, overrides).map_err(invalid)?;
    let (file, dir) = (path.display().to_string(), scene_dir(path));
    load_libraries(&scene.libraries, &file, &dir, &mut registry).map_err(invalid)?;
    let estimate = estimate_size(&scene.mesh, &dir, &registry);
    size::check_size(estimate, &file, allow_large)?;
    let built = build(&scene, &file, &dir, &registry).map_err(invalid)?;
    for warning in plausibility(&scene, &built, &registry) {
        eprintln!("warning: {file}: {warning}");
    }
    Ok((built, size::describe(estimate)))
}
