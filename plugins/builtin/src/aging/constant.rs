//! `constant`: no aging, `φ ≡ 1`; yield stress and viscosity come from the material.

use std::sync::Arc;
use strata::plugin::{Factory, NoAging, Registry};

/// Registers `constant`.
pub fn register(registry: &mut Registry) {
    registry.register(
        "constant",
        "No aging: φ(t) = 1; the material's own yield stress and viscosity apply at every age.",
        vec![],
        Factory::Aging(Box::new(|_| Ok(Arc::new(NoAging)))),
    );
}
