//! Projection of stress-point values after a remesh (numerics §10).
//!
//! A PFEM remesh keeps the particles (nodes) and rebuilds the connectivity, so the internal
//! variables of the old stress points must be carried to the new ones. The volumetric part of the
//! elastic deformation, `J_e`, is projected by superconvergent patch recovery
//! ([`spr_nodal_values`]): the old point values are recovered at the old mesh's nodes by local
//! linear least-squares fits, and that continuous, piecewise-linear field is interpolated at the
//! new points ([`interpolate_at`]). For smooth fields this is second-order accurate in the mesh
//! size, where copying the nearest old value is first order. `J_e` is recovered through `ln J_e`,
//! which keeps it positive ([`project_jacobian_spr`]). The isochoric part `b̄_e` (and the age) go
//! by nearest neighbour ([`split_isochoric`], [`join_isochoric`]; the nearest-point map is
//! [`crate::fem::stress_points::StressPoints::sources`]).
//!
//! Old point positions and old mesh nodes must be given in the same configuration (the particle
//! positions at the remesh). Only one stress point per cell has a ready-made patch builder
//! ([`patches_from_cells`]); smoothed gradients work through [`project_spr`] with the patches
//! "points whose patch nodes contain the node".

mod isochoric;
mod locate;
mod spr;

pub use isochoric::{join_isochoric, split_isochoric};
pub use locate::{CellLocator, INSIDE_TOLERANCE, Location, interpolate_at};
pub use spr::{MAX_PATCH_RINGS, MIN_RECIPROCAL_CONDITION, patches_from_cells, spr_nodal_values};

use crate::mesh::Mesh;
use nalgebra::Vector3;

/// Values at `new_points` (`components` each, point-major) of the field given at `old_points`:
/// [`spr_nodal_values`] at the nodes of `old_mesh` with the given `patches`, then
/// [`interpolate_at`] (nearest cell and closest point for new points outside the old mesh).
pub fn project_spr(
    old_mesh: &Mesh,
    old_points: &[Vector3<f64>],
    old_values: &[f64],
    components: usize,
    patches: &[Vec<usize>],
    new_points: &[Vector3<f64>],
) -> Result<Vec<f64>, String> {
    let nodal = spr_nodal_values(old_mesh.dim, old_points, old_values, components, &old_mesh.nodes, patches)?;
    let locator = CellLocator::new(old_mesh)?;
    let mut out = Vec::with_capacity(new_points.len() * components);
    let mut hint = None;
    for x in new_points {
        let (values, location) = interpolate_at(&locator, &nodal, components, x, hint)?;
        out.extend_from_slice(&values);
        hint = Some(location.cell);
    }
    Ok(out)
}

/// [`project_spr`] of one scalar per cell (`gradient = "cell"`: point `k` is cell `k` of `old_mesh`,
/// at `old_point_positions[k]`, normally its centroid), patches from [`patches_from_cells`].
pub fn project_scalar_spr(
    old_mesh: &Mesh,
    old_point_positions: &[Vector3<f64>],
    old_values: &[f64],
    new_point_positions: &[Vector3<f64>],
) -> Result<Vec<f64>, String> {
    if old_point_positions.len() != old_mesh.n_cells() {
        return Err(format!(
            "{} old stress points for {} cells: the cell-wise projection needs one point per cell",
            old_point_positions.len(),
            old_mesh.n_cells()
        ));
    }
    project_spr(old_mesh, old_point_positions, old_values, 1, &patches_from_cells(old_mesh), new_point_positions)
}

/// The volume ratio `J_e` at the new points, recovered as `ln J_e` so that it stays positive:
/// `J = J_ref exp(P[ln(J/J_ref)])`, `P` the [`project_spr`] projection, `J_ref` the first old value
/// (a uniform `J` is kept bit-exactly, since `ln 1 = 0`). On the logarithm a linear fit is a
/// geometric mean in place of an arithmetic one; both are second order for a smooth `J`. Errors
/// unless every old `J` is positive and finite.
pub fn project_jacobian_spr(
    old_mesh: &Mesh,
    old_points: &[Vector3<f64>],
    old_j: &[f64],
    patches: &[Vec<usize>],
    new_points: &[Vector3<f64>],
) -> Result<Vec<f64>, String> {
    if let Some(k) = old_j.iter().position(|j| !(j.is_finite() && *j > 0.0)) {
        return Err(format!("J = {:e} at old stress point {k}: volume ratios must be positive and finite", old_j[k]));
    }
    let Some(&reference) = old_j.first() else {
        return Err("no old stress points to project J from".into());
    };
    let logs: Vec<f64> = old_j.iter().map(|j| (j / reference).ln()).collect();
    let projected = project_spr(old_mesh, old_points, &logs, 1, patches, new_points)?;
    Ok(projected.into_iter().map(|l| reference * l.exp()).collect())
}
