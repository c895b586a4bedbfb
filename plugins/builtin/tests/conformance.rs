//! The material conformance suite (strata::conformance) on every built-in law.

use std::sync::Arc;
use strata::conformance::Options;
use strata_builtin::aging::bilinear_thixotropy::BilinearThixotropy;
use strata_builtin::fresh_concrete::FreshConcrete;
use strata_builtin::log_strain_elastic::LogStrainElastic;

fn elastic() -> LogStrainElastic {
    LogStrainElastic { bulk_modulus: 65.08e3, shear_modulus: 30.04e3, density: 2070.0 }
}

/// Von Mises Bingham law with the registry defaults (placeholder τ0 = 600 Pa, η = 50 Pa·s): the
/// 10 % increments of the suite yield (q^tr ≈ 3G·0.1 ≫ √3 τ0), the 0.1 % ones do not.
fn von_mises() -> FreshConcrete {
    FreshConcrete::with_default_parameters()
}

/// Non-associative Drucker–Prager variant (α ≠ β: unsymmetric tangent) of an older concrete
/// (τ0 = 3 kPa), so that the suite's 10 % increments yield on the cone: the apex return is not
/// implemented (a clean `MaterialFailure`), and a weaker material would reach it in tension.
fn drucker_prager() -> FreshConcrete {
    FreshConcrete { friction: 0.2, dilatancy: 0.1, yield_stress: 3000.0, ..von_mises() }
}

/// With bilinear thixotropy (registry defaults) and growing moduli, at an age of 100 s.
fn aging() -> FreshConcrete {
    FreshConcrete { aging: Some(Arc::new(BilinearThixotropy::with_default_parameters())), ..von_mises() }
}

strata::material_conformance_tests!(log_strain_elastic, elastic(), Options::for_shear_modulus(30.04e3));
strata::material_conformance_tests!(fresh_concrete_von_mises, von_mises(), Options::for_shear_modulus(30.04e3));
strata::material_conformance_tests!(
    fresh_concrete_drucker_prager,
    drucker_prager(),
    Options::for_shear_modulus(30.04e3)
);
strata::material_conformance_tests!(
    fresh_concrete_aging,
    aging(),
    Options { age: 100.0, ..Options::for_shear_modulus(30.04e3) }
);
