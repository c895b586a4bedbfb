//! Aging laws (`AgingLaw`): how moduli, yield stress and viscosity of fresh concrete evolve
//! with the age `t` of a material point (time since deposition, s). One plugin per file.

pub mod bilinear_thixotropy;
pub mod constant;
pub mod linear_moduli;
pub mod tabulated;

use strata::plugin::Registry;

/// Registers every aging law of this module.
pub fn register(registry: &mut Registry) {
    constant::register(registry);
    linear_moduli::register(registry);
    bilinear_thixotropy::register(registry);
    tabulated::register(registry);
}
