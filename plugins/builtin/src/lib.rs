//! # strata-builtin
//!
//! The seed paper's implementations as strata plugins, one plugin per file, registered as one
//! group by [`BuiltinPlugins`]:
//!
//! | kind | name | file |
//! |---|---|---|
//! | material | `log_strain_elastic` | [`log_strain_elastic`] |
//! | material | `fresh_concrete` | [`fresh_concrete`] |
//! | aging | `constant`, `linear_moduli`, `wolfs2018`, `bilinear_thixotropy`, `tabulated` | [`aging`] |
//! | integrator | `quasi_static` | [`quasi_static`] |
//! | integrator | `alpha_bossak` | [`alpha_bossak`] |
//! | linear solver | `faer_lu` | `strata::solver::FaerLu` |
//! | linear solver | `faer_ldlt` | `strata::solver::FaerLdlt` |
//! | tying | `transmission_matrix` | [`tying::transmission_matrix`] |
//! | tying | `merge_coincident` | [`tying::merge_coincident`] |
//! | tying | `periodic` | [`tying::periodic`] |
//! | remesher | `pfem_2d` | [`remesh::pfem_2d`] |
//! | remesher | `pfem_3d` | [`remesh3d::pfem_3d`] |

pub mod aging;
pub mod alpha_bossak;
pub mod fresh_concrete;
pub mod log_strain_elastic;
pub mod principal;
pub mod quasi_static;
pub mod remesh;
pub mod remesh3d;
pub mod tying;

use std::sync::Arc;
use strata::plugin::{Factory, NamedLaw, ParamSpec, Plugin, Registry};

/// The built-in plugin group.
#[derive(Debug, Clone, Copy, Default)]
pub struct BuiltinPlugins;

impl Plugin for BuiltinPlugins {
    fn name(&self) -> &str {
        "strata-builtin"
    }

    fn register(&self, registry: &mut Registry) {
        fresh_concrete::register(registry);
        aging::register(registry);
        tying::register(registry);
        remesh::register(registry);
        remesh3d::register(registry);
        registry.register(
            "log_strain_elastic",
            "Log-strain (Hencky) hyperelasticity with constant moduli (numerics §2, φ = 1): \
             τ_A = K Σ ε_B + 2G (dev ε)_A in principal elastic log strains.",
            vec![
                ParamSpec::number("bulk_modulus", "Pa", "bulk modulus K").positive(),
                ParamSpec::number("shear_modulus", "Pa", "shear modulus G").positive(),
                ParamSpec::number("density", "kg/m^3", "mass density in the stress-free state").positive(),
            ],
            Factory::Material(Box::new(|p, context| {
                if context.aging.is_some() {
                    return Err("log_strain_elastic has constant moduli and takes no aging law".into());
                }
                Ok(Arc::new(NamedLaw {
                    name: "log_strain_elastic".into(),
                    law: Arc::new(log_strain_elastic::LogStrainElastic {
                        bulk_modulus: p.number("bulk_modulus"),
                        shear_modulus: p.number("shear_modulus"),
                        density: p.number("density"),
                    }),
                }))
            })),
        );
        registry.register(
            "quasi_static",
            "Quasi-static stepping: no inertia; the time only drives loads and aging.",
            vec![],
            Factory::Integrator(Box::new(|_| Ok(Box::new(quasi_static::QuasiStatic)))),
        );
        registry.register(
            "alpha_bossak",
            "α-Bossak implicit dynamics (numerics §9): β = (1-α)²/4, γ = 1/2 - α.",
            vec![
                ParamSpec::number("alpha", "1", "Bossak parameter α (0: trapezoidal rule; < 0 damps high frequencies)")
                    .within(-1.0 / 3.0, 0.0)
                    .default_number(-0.1),
            ],
            Factory::Integrator(Box::new(|p| Ok(Box::new(alpha_bossak::AlphaBossak::new(p.number("alpha")))))),
        );
        registry.register(
            "faer_lu",
            "Sparse direct LU (faer, supernodal, partial pivoting) with the symbolic analysis reused while \
             the pattern does not change.",
            vec![],
            Factory::LinearSolver(Box::new(|_| Ok(Box::new(strata::solver::FaerLu::new())))),
        );
        registry.register(
            "faer_ldlt",
            "Sparse direct LDLT (faer, AMD ordering, no pivoting) for the symmetric quasi-definite mixed u-p matrix, with symbolic reuse; falls back to LU when the matrix is unsymmetric or a solve is inaccurate.",
            vec![],
            Factory::LinearSolver(Box::new(|_| Ok(Box::new(strata::solver::FaerLdlt::new())))),
        );
    }
}

/// A registry holding the built-in group.
pub fn builtin_registry() -> Registry {
    let mut r = Registry::new();
    r.add_plugin(&BuiltinPlugins);
    r
}
