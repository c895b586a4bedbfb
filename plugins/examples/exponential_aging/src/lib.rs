//! # exponential-aging
//!
//! An example compiled-in plugin: the aging law `exponential`,
//!
//! `φ(t) = 1 + a (1 - e^{-t/T})`, `τ0(t) = τ_D + Δτ (1 - e^{-t/T})`, `η(t) = η`,
//!
//! moduli and yield stress building up towards `1 + a` and `τ_D + Δτ` with the time constant `T`
//! (a saturating alternative to the linear growth of `linear_moduli`), registered as the plugin
//! group [`ExponentialPlugins`]. The binary `strata-with-exponential` is the `strata` command line
//! with this group added, so scenes and material files can name `plugin = "exponential"`.
//!
//! The defaults are **placeholders** of the order of printable mortars, not calibrated values.

use std::sync::Arc;
use strata::plugin::{AgingLaw, Factory, ParamSpec, Plugin, Registry};

/// The exponential aging law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExponentialAging {
    /// `a ≥ 0`: the modulus factor tends to `1 + a`.
    pub modulus_gain: f64,
    /// `T > 0`, s.
    pub time_constant: f64,
    /// `τ_D ≥ 0`, Pa: yield stress at deposition.
    pub initial_yield_stress: f64,
    /// `Δτ ≥ 0`, Pa: the yield stress tends to `τ_D + Δτ`.
    pub yield_stress_gain: f64,
    /// `η ≥ 0`, Pa·s.
    pub viscosity: f64,
}

impl ExponentialAging {
    /// `1 - e^{-t/T}` for `t ≥ 0` (0 before deposition), accurate for small `t/T`.
    fn growth(&self, age: f64) -> f64 {
        -(-age.max(0.0) / self.time_constant).exp_m1()
    }
}

impl AgingLaw for ExponentialAging {
    fn modulus_factor(&self, age: f64) -> f64 {
        1.0 + self.modulus_gain * self.growth(age)
    }
    fn yield_stress(&self, age: f64) -> Option<f64> {
        Some(self.initial_yield_stress + self.yield_stress_gain * self.growth(age))
    }
    fn viscosity(&self, _age: f64) -> Option<f64> {
        Some(self.viscosity)
    }
}

/// The plugin group of this crate.
#[derive(Debug, Clone, Copy, Default)]
pub struct ExponentialPlugins;

impl Plugin for ExponentialPlugins {
    fn name(&self) -> &str {
        "exponential-aging"
    }

    fn register(&self, registry: &mut Registry) {
        registry.register(
            "exponential",
            "Exponential build-up of moduli and yield stress: φ = 1 + a (1 - exp(-t/T)), \
             τ0 = τ_D + Δτ (1 - exp(-t/T)), constant η. Defaults are placeholders.",
            vec![
                ParamSpec::number("modulus_gain", "1", "a: the modulus factor tends to 1 + a")
                    .non_negative()
                    .default_number(4.0),
                ParamSpec::number("time_constant", "s", "T of the exponential build-up")
                    .positive()
                    .default_number(600.0),
                ParamSpec::number("initial_yield_stress", "Pa", "τ_D, yield stress at deposition")
                    .non_negative()
                    .default_number(600.0),
                ParamSpec::number("yield_stress_gain", "Pa", "Δτ: the yield stress tends to τ_D + Δτ")
                    .non_negative()
                    .default_number(2400.0),
                ParamSpec::number("viscosity", "Pa s", "plastic viscosity η (constant)")
                    .non_negative()
                    .default_number(50.0),
            ],
            Factory::Aging(Box::new(|p| {
                Ok(Arc::new(ExponentialAging {
                    modulus_gain: p.number("modulus_gain"),
                    time_constant: p.number("time_constant"),
                    initial_yield_stress: p.number("initial_yield_stress"),
                    yield_stress_gain: p.number("yield_stress_gain"),
                    viscosity: p.number("viscosity"),
                }))
            })),
        );
    }
}

/// The registry of `strata-with-exponential`: the `strata` binary's (built-ins and the plugin
/// library loader) plus [`ExponentialPlugins`].
pub fn registry() -> Registry {
    let mut registry = strata_cli::default_registry();
    registry.add_plugin(&ExponentialPlugins);
    registry
}
