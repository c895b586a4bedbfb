//! Superconvergent patch recovery (Zienkiewicz–Zhu) of stress-point values at the mesh nodes:
//! the fit, the well-posedness test, patch enlargement and the fallbacks ([`spr_nodal_values`]).

use crate::mesh::Mesh;
use nalgebra::{DMatrix, Vector3};
use rayon::prelude::*;

/// Smallest accepted `λ_min/λ_max` of the scaled normal matrix `A = VᵀV` (`V` the patch's
/// Vandermonde matrix with rows `[1, ξ_k]`): then `cond(V) = (λ_max/λ_min)^{1/2} ≤ 10³`, so the
/// fitted nodal value amplifies the spread of the sampled values by at most about a thousand.
/// Exactly collinear (coplanar) points give about `1e-16`. Measured on Kuhn box meshes: 0.12 at
/// interior nodes, 0.023 at face nodes, 0.009–0.017 at edge and corner nodes (one-sided patches),
/// so only (nearly) degenerate patches are rejected. The threshold is deliberately not a boundary
/// detector: enlarging a one-sided patch keeps it one-sided (about the same ratio), so a threshold
/// above the boundary values would send those nodes to the first-order patch mean.
pub const MIN_RECIPROCAL_CONDITION: f64 = 1e-6;

/// Maximum number of rings by which an ill-posed patch is enlarged before falling back to the mean.
pub const MAX_PATCH_RINGS: usize = 2;

/// The patch of every node for one stress point per cell (`gradient = "cell"`): the cells that
/// contain the node (point `k` is cell `k`, at its centroid). A node in no cell has an empty patch.
/// For smoothed gradients the patch of node `n` would be the points whose patch nodes
/// ([`crate::fem::stress_points::StressPoints::nodes`]) contain `n`; [`spr_nodal_values`] takes
/// either.
pub fn patches_from_cells(mesh: &Mesh) -> Vec<Vec<usize>> {
    let mut patches = vec![Vec::new(); mesh.n_nodes()];
    for c in 0..mesh.n_cells() {
        for &n in mesh.cell(c) {
            patches[n].push(c);
        }
    }
    patches
}

/// Recovered nodal values, `components` per node (node-major), from the values at the stress
/// points (`components` per point, point-major) by superconvergent patch recovery (Zienkiewicz–Zhu).
/// `patches[n]` lists the points of node `n`'s patch; coordinates beyond `mesh_dim` are ignored.
///
/// *Fit.* For node `n` with patch `P` the linear polynomial `u(x) = a + b·ξ`,
/// `ξ = (x − x_n)/h_n`, `h_n = max_{k∈P} |x_k − x_n|`, is fitted by least squares to the sampled
/// values: with `p_k = [1, ξ_k]`, `A = Σ_k p_k p_kᵀ` and `r = Σ_k p_k (v_k − v_ref)`, `A [a, b] = r`
/// (Cholesky) and the nodal value is `v_ref + a`, `v_ref` the value of the patch's first point
/// (subtracting it makes a uniform field come out bit-exact, since then `r = 0`). The scaling by
/// `h_n` makes `A` dimensionless, so its condition number measures the shape of the patch only.
///
/// *Well-posedness and enlargement.* A patch is well posed when it has at least `d + 1` points and
/// `λ_min(A)/λ_max(A) ≥` [`MIN_RECIPROCAL_CONDITION`]. Otherwise (a boundary corner with one or
/// two cells, collinear or coplanar points, a sliver) it is enlarged by rings, up to
/// [`MAX_PATCH_RINGS`] times: the patch becomes the union of the patches of all nodes that share a
/// point with it, and the fit is still evaluated at `x_n`.
///
/// *Boundary nodes* are not singled out: a boundary node's own, one-sided patch is used when it is
/// well posed (the linear fit extrapolated over a distance `O(h)` keeps the `O(h²)` accuracy; the
/// measured edge/corner errors are about twice the interior ones), otherwise its enlarged patch
/// contains the patches of its interior neighbours, as in standard SPR.
///
/// *Fallbacks.* If the enlarged patch is still ill posed (e.g. a mesh of one or two cells), the
/// nodal value is the mean over the node's own patch, `v_ref + (1/|P|) Σ_k (v_k − v_ref)`. A node
/// with an empty patch (a free particle in no cell) takes the value of the nearest point (a scan
/// over all points; such nodes are rare, and no cell interpolates them).
///
/// Reproduces every field that is linear in `x` exactly at nodes with a well-posed (possibly
/// enlarged) patch, and a uniform field bit-exactly everywhere. Nodes are processed in parallel
/// (rayon); the result does not depend on the number of threads.
///
/// Errors if the dimension is not 2 or 3, `components` is 0, the lengths of `values` and `points`
/// or of `patches` and `node_positions` disagree, a patch names a point that does not exist, or a
/// position or value is not finite.
pub fn spr_nodal_values(
    mesh_dim: usize,
    points: &[Vector3<f64>],
    values: &[f64],
    components: usize,
    node_positions: &[Vector3<f64>],
    patches: &[Vec<usize>],
) -> Result<Vec<f64>, String> {
    check_input(mesh_dim, points, values, components, node_positions, patches)?;
    let point_nodes = point_nodes(points.len(), patches);
    let mut out = vec![0.0; node_positions.len() * components];
    out.par_chunks_mut(components).enumerate().for_each(|(n, value)| {
        let own = &patches[n];
        if own.is_empty() {
            nearest_value(points, values, components, &node_positions[n], value);
            return;
        }
        let mut patch = own.clone();
        let mut rings = 0;
        loop {
            if fit(mesh_dim, points, values, components, &node_positions[n], &patch, value) {
                break;
            }
            if rings == MAX_PATCH_RINGS {
                patch_mean(values, components, own, value);
                break;
            }
            let larger = enlarge(&patch, patches, &point_nodes);
            if larger.len() == patch.len() {
                patch_mean(values, components, own, value);
                break;
            }
            patch = larger;
            rings += 1;
        }
    });
    Ok(out)
}

fn check_input(
    dim: usize,
    points: &[Vector3<f64>],
    values: &[f64],
    components: usize,
    node_positions: &[Vector3<f64>],
    patches: &[Vec<usize>],
) -> Result<(), String> {
    if dim != 2 && dim != 3 {
        return Err(format!("patch recovery needs dimension 2 or 3, got {dim}"));
    }
    if components == 0 {
        return Err("patch recovery needs at least one component per point".into());
    }
    if values.len() != points.len() * components {
        return Err(format!(
            "{} values for {} points with {components} components each (expected {})",
            values.len(),
            points.len(),
            points.len() * components
        ));
    }
    if patches.len() != node_positions.len() {
        return Err(format!(
            "{} patches for {} nodes (one patch per node expected)",
            patches.len(),
            node_positions.len()
        ));
    }
    if let Some(k) = points.iter().position(|x| !(x.x.is_finite() && x.y.is_finite() && x.z.is_finite())) {
        return Err(format!("stress point {k} has a non-finite position"));
    }
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(format!("stress point {} has a non-finite value (component {})", i / components, i % components));
    }
    for (n, patch) in patches.iter().enumerate() {
        if let Some(&k) = patch.iter().find(|&&k| k >= points.len()) {
            return Err(format!("the patch of node {n} names point {k}, but there are {} points", points.len()));
        }
    }
    if points.is_empty() && patches.iter().any(|p| p.is_empty()) {
        return Err("patch recovery needs at least one stress point".into());
    }
    Ok(())
}

/// The nodes whose patches contain each point (the inverse of `patches`).
fn point_nodes(n_points: usize, patches: &[Vec<usize>]) -> Vec<Vec<usize>> {
    let mut out = vec![Vec::new(); n_points];
    for (n, patch) in patches.iter().enumerate() {
        for &k in patch {
            out[k].push(n);
        }
    }
    out
}

/// One ring more: the union of the patches of all nodes that share a point with `patch`.
fn enlarge(patch: &[usize], patches: &[Vec<usize>], point_nodes: &[Vec<usize>]) -> Vec<usize> {
    let mut out: Vec<usize> = patch.iter().flat_map(|&k| &point_nodes[k]).flat_map(|&m| &patches[m]).copied().collect();
    out.extend_from_slice(patch);
    out.sort_unstable();
    out.dedup();
    out
}

/// The least-squares fit of [`spr_nodal_values`] at `x_n`; writes the nodal value and returns
/// `true` if the patch is well posed, returns `false` (and writes nothing) otherwise.
fn fit(
    dim: usize,
    points: &[Vector3<f64>],
    values: &[f64],
    components: usize,
    x_n: &Vector3<f64>,
    patch: &[usize],
    out: &mut [f64],
) -> bool {
    let m = dim + 1;
    if patch.len() < m {
        return false;
    }
    let h = patch.iter().map(|&k| (points[k] - x_n).norm()).fold(0.0, f64::max);
    if h == 0.0 {
        return false;
    }
    let reference = &values[patch[0] * components..(patch[0] + 1) * components];
    let mut a = DMatrix::<f64>::zeros(m, m);
    let mut r = DMatrix::<f64>::zeros(m, components);
    let mut p = vec![1.0; m];
    for &k in patch {
        let xi = (points[k] - x_n) / h;
        p[1..m].copy_from_slice(&xi.as_slice()[..dim]);
        for i in 0..m {
            for j in 0..m {
                a[(i, j)] += p[i] * p[j];
            }
            for c in 0..components {
                r[(i, c)] += p[i] * (values[k * components + c] - reference[c]);
            }
        }
    }
    let eigen = a.clone().symmetric_eigenvalues();
    let (lo, hi) = eigen.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &l| (lo.min(l), hi.max(l)));
    if lo.is_nan() || lo < MIN_RECIPROCAL_CONDITION * hi {
        return false;
    }
    let Some(cholesky) = a.cholesky() else { return false };
    let coefficients = cholesky.solve(&r);
    for c in 0..components {
        out[c] = reference[c] + coefficients[(0, c)];
    }
    true
}

/// `v_ref + (1/|P|) Σ_k (v_k − v_ref)` over the node's own patch.
fn patch_mean(values: &[f64], components: usize, patch: &[usize], out: &mut [f64]) {
    let first = patch[0];
    for c in 0..components {
        let reference = values[first * components + c];
        let sum: f64 = patch.iter().map(|&k| values[k * components + c] - reference).sum();
        out[c] = reference + sum / patch.len() as f64;
    }
}

/// The value of the point nearest to `x` (first one on ties).
fn nearest_value(points: &[Vector3<f64>], values: &[f64], components: usize, x: &Vector3<f64>, out: &mut [f64]) {
    let nearest = (0..points.len())
        .min_by(|&a, &b| (points[a] - x).norm_squared().total_cmp(&(points[b] - x).norm_squared()))
        .expect("checked: at least one point");
    out.copy_from_slice(&values[nearest * components..(nearest + 1) * components]);
}
