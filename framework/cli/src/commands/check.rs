//! `strata check SCENE`: validate and print the plan.

use crate::Failure;
use std::path::Path;

/// Validates the scene and prints which plugins run at which point of a step, and the sizes.
pub fn check(path: &Path, overrides: &[String]) -> Result<(), Failure> {
    let built = super::build_scene(path, overrides)?;
    println!("{}: valid", path.display());
    print!("{}", strata::scene::plan(&built));
    Ok(())
}
