//! `strata check SCENE`: validate and print the plan.

use crate::Failure;
use std::path::Path;
use strata::plugin::Registry;

/// Validates the scene and prints which plugins run at which point of a step, and the sizes.
pub fn check(path: &Path, overrides: &[String], registry: Registry) -> Result<(), Failure> {
    let built = super::build_scene(path, overrides, registry)?;
    println!("{}: valid", path.display());
    print!("{}", strata::scene::plan(&built));
    Ok(())
}
