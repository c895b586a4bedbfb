//! `bilinear_thixotropy`: the yield-stress build-up of Kruger, Zeranka & van Zijl (2019),
//! `τ0(t) = τ_D + R_thix t` for `t ≤ t_rf` (re-flocculation), then
//! `τ0(t) = τ_D + R_thix t_rf + A_thix (t - t_rf)` (structuration), together with linearly growing
//! moduli `φ(t) = 1 + r t` and a constant plastic viscosity.
//!
//! The defaults of `τ_D`, `R_thix`, `t_rf`, `A_thix` and `η` are **placeholders** typical of
//! printable mortars (the seed paper's calibrated values are not in our copy; see
//! `shared/reference/parameters.md`); the default `r` is Wolfs et al. 2018.

use super::linear_moduli::WOLFS_2018_RATE;
use std::sync::Arc;
use strata::plugin::{AgingLaw, Factory, ParamSpec, Registry};

/// The bilinear thixotropy law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BilinearThixotropy {
    /// Dynamic yield stress right after extrusion `τ_D`, Pa.
    pub dynamic_yield_stress: f64,
    /// Re-flocculation rate `R_thix`, Pa/s.
    pub reflocculation_rate: f64,
    /// Switch time `t_rf`, s.
    pub switch_time: f64,
    /// Structuration rate `A_thix`, Pa/s.
    pub structuration_rate: f64,
    /// Modulus growth rate `r`, 1/s.
    pub modulus_rate: f64,
    /// Plastic viscosity `η`, Pa·s.
    pub viscosity: f64,
}

impl BilinearThixotropy {
    /// The registry defaults: the placeholder values of `shared/reference/parameters.md` and the
    /// Wolfs et al. 2018 modulus rate.
    pub fn with_default_parameters() -> Self {
        Self {
            dynamic_yield_stress: 600.0,
            reflocculation_rate: 5.0,
            switch_time: 120.0,
            structuration_rate: 0.5,
            modulus_rate: WOLFS_2018_RATE,
            viscosity: 50.0,
        }
    }
}

impl AgingLaw for BilinearThixotropy {
    fn modulus_factor(&self, age: f64) -> f64 {
        1.0 + self.modulus_rate * age.max(0.0)
    }
    fn yield_stress(&self, age: f64) -> Option<f64> {
        let t = age.max(0.0);
        Some(if t <= self.switch_time {
            self.dynamic_yield_stress + self.reflocculation_rate * t
        } else {
            self.dynamic_yield_stress
                + self.reflocculation_rate * self.switch_time
                + self.structuration_rate * (t - self.switch_time)
        })
    }
    fn viscosity(&self, _age: f64) -> Option<f64> {
        Some(self.viscosity)
    }
}

/// Registers `bilinear_thixotropy`.
pub fn register(registry: &mut Registry) {
    let nonneg = |s: ParamSpec| s.non_negative();
    let d = BilinearThixotropy::with_default_parameters();
    registry.register(
        "bilinear_thixotropy",
        "Bilinear thixotropy (Kruger, Zeranka & van Zijl 2019): τ0 = τ_D + R_thix·t up to t_rf, then slope A_thix; \
         moduli φ(t) = 1 + r·t; constant viscosity. Defaults of τ_D, R_thix, t_rf, A_thix, η are placeholders.",
        vec![
            nonneg(ParamSpec::number("dynamic_yield_stress", "Pa", "τ_D, yield stress right after extrusion"))
                .default_number(d.dynamic_yield_stress),
            nonneg(ParamSpec::number("reflocculation_rate", "Pa/s", "R_thix, build-up rate before t_rf"))
                .default_number(d.reflocculation_rate),
            nonneg(ParamSpec::number("switch_time", "s", "t_rf, end of re-flocculation")).default_number(d.switch_time),
            nonneg(ParamSpec::number("structuration_rate", "Pa/s", "A_thix, build-up rate after t_rf"))
                .default_number(d.structuration_rate),
            nonneg(ParamSpec::number("modulus_rate", "1/s", "r in φ(t) = 1 + r t (default: Wolfs et al. 2018)"))
                .default_number(d.modulus_rate),
            nonneg(ParamSpec::number("viscosity", "Pa s", "plastic viscosity η")).default_number(d.viscosity),
        ],
        Factory::Aging(Box::new(|p| {
            Ok(Arc::new(BilinearThixotropy {
                dynamic_yield_stress: p.number("dynamic_yield_stress"),
                reflocculation_rate: p.number("reflocculation_rate"),
                switch_time: p.number("switch_time"),
                structuration_rate: p.number("structuration_rate"),
                modulus_rate: p.number("modulus_rate"),
                viscosity: p.number("viscosity"),
            }))
        })),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yield_stress_is_continuous_and_bilinear() {
        let law = BilinearThixotropy {
            dynamic_yield_stress: 600.0,
            reflocculation_rate: 5.0,
            switch_time: 120.0,
            structuration_rate: 0.5,
            modulus_rate: 0.0,
            viscosity: 50.0,
        };
        assert_eq!(law.yield_stress(0.0), Some(600.0));
        assert_eq!(law.yield_stress(120.0), Some(1200.0));
        assert_eq!(law.yield_stress(220.0), Some(1250.0));
        assert_eq!(law.modulus_factor(1e6), 1.0);
    }
}
