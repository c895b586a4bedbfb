//! The isochoric/volumetric split of the elastic left Cauchy–Green tensor used when projecting
//! material states after a remesh (numerics §10): the isochoric part `b̄_e = J_e^{-2/3} b_e`
//! (`det b̄_e = 1`) goes by nearest neighbour, the volumetric part `J_e = √det b_e` by patch
//! recovery. In plane strain `b_e` is still 3×3 (its out-of-plane component `b_33 = λ_3²` is
//! generally not 1), and the same formulas apply.

use nalgebra::Matrix3;

/// `(b̄_e, J_e)` with `J_e = √det b_e` and `b̄_e = J_e^{-2/3} b_e = (det b_e)^{-1/3} b_e`.
/// Errors unless `det b_e` is positive and finite (`b_e` must be positive definite).
pub fn split_isochoric(b_e: &Matrix3<f64>) -> Result<(Matrix3<f64>, f64), String> {
    let det = b_e.determinant();
    if !(det.is_finite() && det > 0.0) {
        return Err(format!(
            "det b_e = {det:e}: the elastic left Cauchy–Green tensor must have a positive determinant"
        ));
    }
    Ok((b_e / det.cbrt(), det.sqrt()))
}

/// `b_e = J_e^{2/3} b̄_e`, the inverse of [`split_isochoric`]. Errors unless `J_e` is positive and
/// finite.
pub fn join_isochoric(b_bar: &Matrix3<f64>, j_e: f64) -> Result<Matrix3<f64>, String> {
    if !(j_e.is_finite() && j_e > 0.0) {
        return Err(format!("J_e = {j_e:e}: the elastic volume ratio must be positive and finite"));
    }
    Ok(b_bar * (j_e * j_e).cbrt())
}
