//! Plausibility of a valid scene: values that parse and validate but are very likely a mistake
//! (a unit slip, a typo of an exponent), each reported as a [`Warning`] with the estimate that
//! makes it implausible. `strata check` and `strata run` print them; none stops a run.
//!
//! - [`weight`]: the self-weight strain `ρ|g|H/G`, a yield stress the weight cannot reach
//!   (`τ0 / (ρ|g|L)`), the magnitude of gravity against Earth's;
//! - [`geometry`]: a body of more than [`geometry::MAX_EXTENT`] (millimetres typed as metres), a
//!   probe far from every node of the mesh (it would silently read the nearest one);
//! - [`output`]: the number of VTU files and of steps a scene asks for;
//! - [`process`]: a nozzle that runs into its print bed or leaves it while extruding.

pub mod geometry;
pub mod output;
pub mod process;
pub mod weight;

use super::{BuiltScene, Scene};
use crate::plugin::Registry;

/// A value that is valid but implausible.
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    /// The key path of the value (e.g. `materials.concrete.parameters.shear_modulus`).
    pub key: String,
    /// What is implausible, with the estimate and what was probably meant.
    pub message: String,
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "`{}`: {}", self.key, self.message)
    }
}

/// Every plausibility warning of `scene`, built as `built` with the plugins of `registry`.
pub fn plausibility(scene: &Scene, built: &BuiltScene, registry: &Registry) -> Vec<Warning> {
    let mut warnings = weight::check(scene, built, registry);
    warnings.extend(geometry::check(built));
    warnings.extend(output::check(built));
    warnings.extend(process::check(built));
    warnings
}
