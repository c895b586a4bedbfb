//! The aging extension point: how material properties evolve with age.
//!
//! An [`AgingLaw`] is a pure function of the age `t` (time since deposition) and its parameters.
//! Material laws that age (the fresh-concrete law of the material issue) hold one; laws that do
//! not use [`NoAging`], which the optimiser removes entirely.

/// Evolution of the properties of fresh concrete with age `t` in seconds.
///
/// Contract: `modulus_factor(0) = 1`, `modulus_factor` is non-decreasing (the aging model of the
/// seed paper is valid only for `φ̇ ≥ 0`) and at least 1; yield stress and viscosity are
/// non-negative. Laws check their parameters against this at construction.
pub trait AgingLaw: Send + Sync + 'static {
    /// Modulus factor `φ(t)`: moduli are `φ(t) K0`, `φ(t) G0`.
    fn modulus_factor(&self, age: f64) -> f64;
    /// Rheological (shear) yield stress `τ0(t)` in Pa, if the law defines one.
    fn yield_stress(&self, _age: f64) -> Option<f64> {
        None
    }
    /// Plastic viscosity `η(t)` in Pa·s, if the law defines one.
    fn viscosity(&self, _age: f64) -> Option<f64> {
        None
    }
}

/// Properties that do not change with age: `φ ≡ 1`.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoAging;

impl AgingLaw for NoAging {
    fn modulus_factor(&self, _age: f64) -> f64 {
        1.0
    }
}
