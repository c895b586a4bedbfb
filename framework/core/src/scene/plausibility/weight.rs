//! Self-weight estimates of each material against its moduli and yield stress, and the
//! magnitude of gravity.
//!
//! With `ρ` the density, `g` the gravitational acceleration, `H` the height of the mesh along
//! `g` and `L` its largest extent:
//!
//! - **self-weight strain** `ε ≈ ρ|g|H / G`: the stress at the base of a column of height `H`
//!   over the shear modulus. Fresh concrete is soft (`G` ≈ 30 kPa, `ε` ≈ 0.1 for a 20 cm wall),
//!   but `ε` > [`MAX_WEIGHT_STRAIN`] means the body cannot carry its own weight elastically: a
//!   modulus typed in kPa or MPa as if it were Pa;
//! - **yield stress out of reach** `τ0 / (ρ|g|L)` > [`MAX_YIELD_RATIO`]: no stress the weight
//!   (or a body force `ρg`) causes anywhere in the body reaches the yield stress, so the material
//!   never flows: a yield stress typed in the wrong unit or exponent;
//! - **gravity** `|g|` more than [`GRAVITY_FACTOR`] times off Earth's `g0` = 9.81 m/s²: an
//!   acceleration in mm/s² (9810) or a typo.

use super::Warning;
use crate::plugin::{PluginKind, Registry};
use crate::scene::{BuiltScene, Scene};

/// Largest plausible self-weight strain `ρ|g|H/G`.
pub const MAX_WEIGHT_STRAIN: f64 = 1.0;

/// Largest plausible ratio of the yield stress to the weight stress `ρ|g|L`.
pub const MAX_YIELD_RATIO: f64 = 100.0;

/// Earth's gravitational acceleration, m/s².
pub const EARTH_GRAVITY: f64 = 9.81;

/// How far (as a factor either way) `|g|` may be from [`EARTH_GRAVITY`] without a warning.
pub const GRAVITY_FACTOR: f64 = 10.0;

/// The warnings of every material of `scene` and of its gravity.
pub fn check(scene: &Scene, built: &BuiltScene, registry: &Registry) -> Vec<Warning> {
    let Some(g) = built.model.gravity else { return Vec::new() };
    let magnitude = g.norm();
    let mut warnings = Vec::new();
    if magnitude > 0.0 && !(EARTH_GRAVITY / GRAVITY_FACTOR..=EARTH_GRAVITY * GRAVITY_FACTOR).contains(&magnitude) {
        warnings.push(Warning {
            key: "gravity.acceleration".into(),
            message: format!(
                "|g| = {magnitude:.4e} m/s² is {:.3e} × Earth's {EARTH_GRAVITY} m/s²: strata works in SI units \
                 (an acceleration in mm/s² is 1000 × too large)",
                magnitude / EARTH_GRAVITY
            ),
        });
    }
    if magnitude == 0.0 {
        return warnings;
    }
    let mesh = &built.model.mesh;
    let along = g / magnitude;
    let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut min, mut max) = (mesh.nodes[0], mesh.nodes[0]);
    for x in &mesh.nodes {
        let h = x.dot(&along);
        (low, high) = (low.min(h), high.max(h));
        min = min.inf(x);
        max = max.sup(x);
    }
    let height = high - low;
    let extent = (max - min).max();
    for (name, spec) in &scene.materials {
        let Ok((info, _)) = registry.get(PluginKind::Material, &spec.law) else { continue };
        let Ok(params) = info.validate(Some(&spec.parameters), "") else { continue };
        let Some(density) = params.get_number("density") else { continue };
        let weight = density * magnitude;
        let key = |p: &str| format!("materials.{name}.parameters.{p}");
        if let Some(shear) = params.get_number("shear_modulus") {
            let strain = weight * height / shear;
            if strain > MAX_WEIGHT_STRAIN {
                warnings.push(Warning {
                    key: key("shear_modulus"),
                    message: format!(
                        "G = {shear:e} Pa gives a self-weight strain ρ|g|H/G = {density:e} kg/m³ × {magnitude:.4e} m/s² × \
                         {height:.3e} m / G = {strain:.3e} (> {MAX_WEIGHT_STRAIN}): the body cannot carry its weight; \
                         moduli are in Pa (30 kPa = 3.0e4)"
                    ),
                });
            }
        }
        if let Some(yield_stress) = params.get_number("yield_stress") {
            let ratio = yield_stress / (weight * extent);
            if ratio > MAX_YIELD_RATIO {
                warnings.push(Warning {
                    key: key("yield_stress"),
                    message: format!(
                        "τ0 = {yield_stress:e} Pa is {ratio:.3e} × the largest weight stress ρ|g|L = {:.3e} Pa \
                         (L = {extent:.3e} m): the material cannot yield anywhere and will not flow; stresses are in Pa",
                        weight * extent
                    ),
                });
            }
        }
    }
    warnings
}
