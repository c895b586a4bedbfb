//! `strata check SCENE`: validate and print the plan.

use crate::Failure;
use std::path::Path;
use strata::plugin::Registry;

/// Validates the scene (plausibility warnings on stderr) and prints which plugins run at which
/// point of a step, the sizes and the size estimate.
pub fn check(path: &Path, overrides: &[String], registry: Registry, allow_large: bool) -> Result<(), Failure> {
    let (built, size) = super::build_scene(path, overrides, registry, allow_large)?;
    println!("{}: valid", path.display());
    print!("{}", strata::scene::plan(&built));
    println!("{size}");
    Ok(())
}
