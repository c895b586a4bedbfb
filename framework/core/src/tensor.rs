//! Symmetric tensors in the Mandel (Kelvin) 6-vector convention.
//!
//! A symmetric 3x3 tensor `A` maps to `[A11, A22, A33, √2 A23, √2 A13, √2 A12]`, so that the
//! double contraction `A : B` equals the dot product of the 6-vectors and a fourth-order tensor
//! with minor symmetries maps to a 6x6 matrix `C` with `(C : A)_M = C_M A_M`. Tangents returned by
//! material laws are in this convention.

use nalgebra::{Matrix3, SMatrix, SVector};

/// A symmetric second-order tensor as a Mandel 6-vector.
pub type Mandel6 = SVector<f64, 6>;
/// A fourth-order tensor with minor symmetries as a Mandel 6x6 matrix.
pub type Tangent6 = SMatrix<f64, 6, 6>;

const SQRT2: f64 = std::f64::consts::SQRT_2;

/// Mandel vector of the symmetric part of `a`.
pub fn to_mandel(a: &Matrix3<f64>) -> Mandel6 {
    Mandel6::new(
        a[(0, 0)],
        a[(1, 1)],
        a[(2, 2)],
        SQRT2 * 0.5 * (a[(1, 2)] + a[(2, 1)]),
        SQRT2 * 0.5 * (a[(0, 2)] + a[(2, 0)]),
        SQRT2 * 0.5 * (a[(0, 1)] + a[(1, 0)]),
    )
}

/// Symmetric 3x3 tensor of a Mandel vector.
pub fn from_mandel(v: &Mandel6) -> Matrix3<f64> {
    let (a23, a13, a12) = (v[3] / SQRT2, v[4] / SQRT2, v[5] / SQRT2);
    Matrix3::new(v[0], a12, a13, a12, v[1], a23, a13, a23, v[2])
}

/// Mandel vector of the identity.
pub fn identity_mandel() -> Mandel6 {
    Mandel6::new(1.0, 1.0, 1.0, 0.0, 0.0, 0.0)
}

/// Deviatoric part `dev A = A - tr(A)/3 I`.
pub fn deviator(a: &Matrix3<f64>) -> Matrix3<f64> {
    a - Matrix3::identity() * (a.trace() / 3.0)
}

/// Von Mises equivalent stress `√(3/2 dev σ : dev σ)`.
pub fn von_mises(sigma: &Matrix3<f64>) -> f64 {
    let s = deviator(sigma);
    (1.5 * s.component_mul(&s).sum()).sqrt()
}

/// Mandel vector of the symmetric dyad `sym(a ⊗ b)`.
pub fn sym_dyad_mandel(a: &nalgebra::Vector3<f64>, b: &nalgebra::Vector3<f64>) -> Mandel6 {
    to_mandel(&(a * b.transpose()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mandel_preserves_double_contraction() {
        let a = Matrix3::new(1.0, 2.0, 3.0, 2.0, 5.0, 6.0, 3.0, 6.0, 9.0);
        let b = Matrix3::new(-1.0, 0.5, 0.25, 0.5, 2.0, -3.0, 0.25, -3.0, 4.0);
        let direct = a.component_mul(&b).sum();
        // 1e-12: a dozen flops on O(10) numbers.
        assert!((to_mandel(&a).dot(&to_mandel(&b)) - direct).abs() < 1e-12);
        assert!((from_mandel(&to_mandel(&a)) - a).norm() < 1e-14);
    }
}
