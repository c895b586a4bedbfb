//! `linear_moduli` and its preset `wolfs2018`: moduli growing linearly with age,
//! `φ(t) = 1 + r t`.
//!
//! Wolfs, Bos & Salet (2018, Cem. Concr. Res. 106:103–116) measured
//! `E(t) = 0.0781 MPa + 0.0012 MPa/min · t` for a printable mortar, i.e.
//! `r = 0.0012 / (0.0781 · 60 s) = 1/3905 s⁻¹`; `wolfs2018` is that rate.

use std::sync::Arc;
use strata::plugin::{AgingLaw, Factory, ParamSpec, Registry};

/// `φ(t) = 1 + rate · t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearModuli {
    /// Growth rate `r` of the modulus factor, 1/s (≥ 0).
    pub rate: f64,
}

/// Modulus growth rate of Wolfs, Bos & Salet 2018, 1/s.
pub const WOLFS_2018_RATE: f64 = 0.0012 / (0.0781 * 60.0);

impl AgingLaw for LinearModuli {
    fn modulus_factor(&self, age: f64) -> f64 {
        1.0 + self.rate * age.max(0.0)
    }
}

/// Registers `linear_moduli` and `wolfs2018`.
pub fn register(registry: &mut Registry) {
    registry.register(
        "linear_moduli",
        "Moduli growing linearly with age: φ(t) = 1 + rate·t. Yield stress and viscosity from the material.",
        vec![ParamSpec::number("rate", "1/s", "growth rate of the modulus factor").non_negative()],
        Factory::Aging(Box::new(|p| Ok(Arc::new(LinearModuli { rate: p.number("rate") })))),
    );
    registry.register(
        "wolfs2018",
        "Preset: the modulus growth measured by Wolfs, Bos & Salet 2018, E(t) = 0.0781 MPa + 0.0012 MPa/min·t, \
         i.e. φ(t) = 1 + t / 3905 s. Yield stress and viscosity from the material.",
        vec![],
        Factory::Aging(Box::new(|_| Ok(Arc::new(LinearModuli { rate: WOLFS_2018_RATE })))),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The preset reproduces the published fit: E(60 min) / E(0) = (0.0781 + 0.072) / 0.0781.
    #[test]
    fn wolfs_preset_matches_the_published_fit() {
        let law = LinearModuli { rate: WOLFS_2018_RATE };
        let expected = (0.0781 + 0.0012 * 60.0) / 0.0781;
        assert!((law.modulus_factor(3600.0) - expected).abs() < 1e-12);
        assert!((1.0 / WOLFS_2018_RATE - 3905.0).abs() < 1e-9);
    }
}
