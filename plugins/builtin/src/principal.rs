//! Spectral helpers shared by the log-strain laws.

use nalgebra::{Matrix3, Vector3};

/// Eigenvalues and eigenvectors (columns) of a symmetric positive-definite tensor, or `None` if
/// it is not positive definite or not finite. nalgebra's symmetric eigensolver stays accurate
/// for repeated eigenvalues (closed-form Cardano solvers lose the log strain there).
pub fn spectral(b: &Matrix3<f64>) -> Option<(Vector3<f64>, Matrix3<f64>)> {
    if !b.iter().all(|x| x.is_finite()) {
        return None;
    }
    let eig = b.symmetric_eigen();
    if eig.eigenvalues.iter().any(|&l| l <= 0.0) {
        return None;
    }
    Some((eig.eigenvalues, eig.eigenvectors))
}

/// `Δ coth Δ`, with its series `1 + Δ²/3 - Δ⁴/45` for `|Δ| < 1e-4` (limit 1 at `Δ = 0`), which
/// makes the shear terms of the log-strain tangent exact at every eigenvalue gap.
pub fn delta_coth_delta(delta: f64) -> f64 {
    if delta.abs() < 1e-4 {
        let d2 = delta * delta;
        1.0 + d2 / 3.0 - d2 * d2 / 45.0
    } else {
        delta / delta.tanh()
    }
}
