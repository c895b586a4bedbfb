//! The volume state of the stress points at the end of a step: the volume ratio `J` that the
//! equal-order mixed formulation can see (numerics §7).
//!
//! **Why not `J ← J det f` per cell.** The pressure is linear and continuous, so the weak
//! pressure law `∫ N_a [ln det f − Δp/K] dV_0 − S(Δp)_a = 0` is one equation per *node*: it
//! constrains the volume change only through its nodal, mass-weighted means. A simplex mesh has
//! about twice (2D) or five to six times (3D) as many cells as nodes, so the cell-wise `det f` has
//! a large null space that no pressure sees: cells may swell and shrink in a checkerboard while
//! every nodal mean stays exact. In a flowing, nearly incompressible material these modes are
//! excited at every step and accumulate; multiplied into a per-cell `J` they made cell volume
//! ratios spread to [0.77, 1.29] in a slumping Bingham block where the elastic volumetric strain
//! is 4e-4 (`tests/tests/pfem_remeshing.rs`; [0.997, 1.005] with the update below), and with
//! them the densities `ρ_0/J`, hence the lumped masses and the weight.
//!
//! **The update.** The volume state lives in the pressure space: with `V_0,k` the stress-free
//! measure of point `k` at the start of the step, `w_ka` its pressure weights (`Σ_a w_ka = 1`)
//! and `r_k = det f_k` its step volume ratio, per block `b`
//!
//! - nodal stress-free measure `m_a = Σ_{k∈b} w_ka V_0,k` (the lumped mass over `ρ_0`),
//! - nodal measure at the end of the step `v_a = Σ_{k∈b} w_ka V_0,k r_k`,
//! - nodal density ratio of the step `σ_a = m_a / v_a`,
//! - point step volume ratio `1/r̄_k = Σ_a w_ka σ_a`, and `J_{n+1,k} = J_{n,k} r̄_k`.
//!
//! Properties (tests below): a uniform `r` gives `r̄ = r` exactly (patch tests, rigid motions and
//! homogeneous compression are unchanged); a mode without nodal mean (`v_a = m_a` at every node)
//! gives `r̄ = 1`; and the stress-free measure of every block is conserved *exactly*, since
//! `Σ_k V_0,k r_k / r̄_k = Σ_a σ_a v_a = Σ_a m_a = Σ_k V_0,k`: per block, so that blocks of
//! different densities keep their masses. Mass then moves between neighbouring cells with the
//! flow, as the constant density of the mixed formulation requires, instead of staying in cells
//! whose area the null-space modes change.
//!
//! **Only with a remesher (PFEM).** While the mesh keeps its connectivity (Lagrangian FE: printed
//! structures, element activation, the verification cases), a cell is a material cell with a
//! lasting reference measure `V_0`, its `J` is `det F` of the displacement field, and the
//! discrete equations are the stationarity of `Σ V_0 W(F)` for a hyperelastic law, independent
//! of the load path (tests/tests/step_independence.rs); there `J_{n+1} = J_n det f` per point. A
//! remesher re-triangulates the particles, cells have no lasting reference, and `J` is a state
//! the particles carry: there the nodal update above is used. (A Lagrangian mesh of a flowing
//! material keeps the null-space modes; the PFEM is what strata offers for flows.)
//!
//! **The pressure law closes the loop.** Within a step the pressure law constrains the nodal
//! means of `ln det f`, while this state follows the logarithm of the nodal mean of `det f`; the
//! two differ by half the variance of the cell-wise step ratios (Jensen). Under a remesher the
//! pressure law is total (`p = p_law` of the state, fem/mixed_up.rs), so that difference, like
//! the projection's, is corrected in the next step instead of accumulating (with the
//! incremental law example 02's compressed layer ended 0.13 % above its stress-free area;
//! tests/tests/layer_volume.rs).
//!
//! The material state learns the change through
//! [`crate::plugin::MaterialBlock::rescale_volume`] with the factor `r̄_k / r_k` (its elastic
//! volume ratio `J_e` follows `J`, as after a remesh projection; the isochoric `b̄_e` is kept).

use super::simulation::Simulation;
use crate::fem::stress_points::{PointGeometry, StressPoints};

impl Simulation {
    /// Commits the volume state of an accepted step (called after the material states are
    /// committed): with a remesher `J_{n+1,k} = J_{n,k} r̄_k` ([`smoothed_step_ratios`]) and the
    /// material states' volume ratios by `r̄_k / r_k`; without one `J_{n+1,k} = J_{n,k} r_k`.
    pub(super) fn commit_volume_state(&mut self) {
        let step_ratio: Vec<f64> = (0..self.material.points.len())
            .map(|k| {
                self.material.inputs[self.material.points.block[k]][self.material.slots[k]]
                    .incremental_deformation_gradient
                    .determinant()
            })
            .collect();
        if !self.plugins.remeshing() {
            for (j, r) in self.jacobian.iter_mut().zip(&step_ratio) {
                *j *= r;
            }
            return;
        }
        let smoothed = smoothed_step_ratios(
            &self.material.points,
            &self.material.geometry,
            &step_ratio,
            &self.material.block_points,
            self.model.mesh.n_nodes(),
        )
        .expect("an accepted attempt has no inverted cell: the stress update rejects det f <= 0 and NaN");
        for (block, points) in self.material.block_points.iter().enumerate() {
            let ratios: Vec<f64> = points.iter().map(|&k| smoothed[k] / step_ratio[k]).collect();
            if ratios.iter().any(|&r| r != 1.0) {
                self.material.blocks[block].rescale_volume(&ratios);
            }
        }
        for (j, r) in self.jacobian.iter_mut().zip(&smoothed) {
            *j *= r;
        }
    }
}

/// The step volume ratios `r̄_k` of the module docs, for every stress point.
///
/// `geometry` holds the start-of-step measures and weights of the points, `step_ratio` their
/// `r_k = det f_k`, `block_points` the points of every block, `n_nodes` the node count. Errors if
/// a step ratio is not positive and finite (an inverted cell, which Newton rejects first).
pub(super) fn smoothed_step_ratios(
    points: &StressPoints,
    geometry: &[PointGeometry],
    step_ratio: &[f64],
    block_points: &[Vec<usize>],
    n_nodes: usize,
) -> Result<Vec<f64>, String> {
    if let Some(k) = step_ratio.iter().position(|r| !(r.is_finite() && *r > 0.0)) {
        return Err(format!("volume state: det f = {:e} at stress point {k}", step_ratio[k]));
    }
    let mut smoothed = vec![1.0; points.len()];
    let (mut stress_free, mut current) = (vec![0.0; n_nodes], vec![0.0; n_nodes]);
    for in_block in block_points {
        for &k in in_block {
            let (v0, w) = (geometry[k].reference_measure, &geometry[k].pressure_weights);
            for (a, &n) in points.nodes(k).iter().enumerate() {
                stress_free[n] += w[a] * v0;
                current[n] += w[a] * v0 * step_ratio[k];
            }
        }
        for &k in in_block {
            let w = &geometry[k].pressure_weights;
            let nodes = points.nodes(k);
            let weight: f64 = w[..nodes.len()].iter().sum();
            let inverse: f64 = nodes.iter().enumerate().map(|(a, &n)| w[a] * (stress_free[n] / current[n])).sum();
            // `Σ_a w_ka = 1` up to round-off; dividing by it keeps `r̄ = 1` exactly at rest.
            smoothed[k] = weight / inverse;
        }
        for &k in in_block {
            for &n in points.nodes(k) {
                stress_free[n] = 0.0;
                current[n] = 0.0;
            }
        }
    }
    Ok(smoothed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fem::stress_points::GradientKind;
    use crate::mesh::rectangle_mesh;

    /// A 6 × 4 rectangle of 48 triangles in two blocks (left and right half), its stress points
    /// and their start-of-step geometry at `J_n = 1`.
    fn patch(kind: GradientKind) -> (crate::mesh::Mesh, StressPoints, Vec<PointGeometry>, Vec<Vec<usize>>) {
        let mut mesh = rectangle_mesh([0.0, 0.0], [2.0, 1.5], [6, 4]);
        mesh.block_names = vec!["left".into(), "right".into()];
        for c in 0..mesh.n_cells() {
            let x = (0..3).map(|i| mesh.nodes[mesh.cell(c)[i]].x).sum::<f64>() / 3.0;
            mesh.cell_block[c] = usize::from(x > 1.0);
        }
        let points = StressPoints::new(&mesh, kind);
        let geometry: Vec<PointGeometry> = (0..points.len())
            .map(|k| points.geometry(k, &mesh, &mesh.nodes, 1.0, None).expect("valid cells"))
            .collect();
        let mut block_points = vec![Vec::new(); 2];
        for k in 0..points.len() {
            block_points[points.block[k]].push(k);
        }
        (mesh, points, geometry, block_points)
    }

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn a_uniform_step_ratio_is_kept_exactly() {
        for kind in [GradientKind::Cell, GradientKind::Smoothed] {
            let (mesh, points, geometry, blocks) = patch(kind);
            let r = vec![0.97; points.len()];
            let smoothed = smoothed_step_ratios(&points, &geometry, &r, &blocks, mesh.n_nodes()).unwrap();
            // Round-off of sums over at most a dozen terms.
            assert!(smoothed.iter().all(|s| (s - 0.97).abs() < 1e-15), "{smoothed:?}");
        }
    }

    /// Random step ratios in [0.9, 1.3]: the stress-free measure of each block is conserved to
    /// round-off (1e-14 relative: sums of some 100 terms), while the plain per-cell product
    /// changes it by the mean change of the ratios (about 0.1 here), which the test would see.
    #[test]
    fn every_block_keeps_its_stress_free_measure() {
        for kind in [GradientKind::Cell, GradientKind::Smoothed] {
            let (mesh, points, geometry, blocks) = patch(kind);
            let mut seed = 7;
            let r: Vec<f64> = (0..points.len()).map(|_| 0.9 + 0.4 * lcg(&mut seed)).collect();
            let smoothed = smoothed_step_ratios(&points, &geometry, &r, &blocks, mesh.n_nodes()).unwrap();
            for block in &blocks {
                let before: f64 = block.iter().map(|&k| geometry[k].reference_measure).sum();
                let after: f64 = block.iter().map(|&k| geometry[k].reference_measure * r[k] / smoothed[k]).sum();
                let plain: f64 = block.iter().map(|&k| geometry[k].reference_measure * r[k]).sum::<f64>();
                assert!(((after - before) / before).abs() < 1e-14, "{kind:?}: {before} -> {after}");
                assert!(((plain - before) / before).abs() > 1e-3, "the data must exercise the conservation");
            }
        }
    }

    /// A volume change without nodal means (cells swell and shrink so that every node's
    /// measure-weighted mean ratio is 1: the null space of the pressure law) leaves `J` alone.
    #[test]
    fn a_mode_without_nodal_mean_is_invisible() {
        let (mesh, points, geometry, blocks) = patch(GradientKind::Cell);
        // The nodal means of block 0 as a matrix A_ak = w_ka V_k; its null space (right singular
        // vectors of zero singular value) are the invisible modes.
        let block = &blocks[0];
        let mut a = nalgebra::DMatrix::<f64>::zeros(mesh.n_nodes(), block.len());
        for (j, &k) in block.iter().enumerate() {
            for (i, &n) in points.nodes(k).iter().enumerate() {
                a[(n, j)] += geometry[k].pressure_weights[i] * geometry[k].reference_measure;
            }
        }
        let svd = nalgebra::linalg::SVD::new(a.transpose() * &a, false, true);
        let v_t = svd.v_t.expect("computed");
        let (j_min, s_min) = svd
            .singular_values
            .iter()
            .enumerate()
            .fold((0, f64::INFINITY), |m, (j, &s)| if s < m.1 { (j, s) } else { m });
        assert!(s_min < 1e-12, "24 cells on 20 nodes have a null space: smallest singular value {s_min}");
        let mode = v_t.row(j_min);
        let amplitude = mode.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let mut r = vec![1.0; points.len()];
        for (j, &k) in block.iter().enumerate() {
            r[k] = 1.0 + 0.1 * mode[j] / amplitude;
        }
        let smoothed = smoothed_step_ratios(&points, &geometry, &r, &blocks, mesh.n_nodes()).unwrap();
        // The mode changes cells by up to 10 %; what is left is the round-off of the SVD.
        assert!(smoothed.iter().all(|s| (s - 1.0).abs() < 1e-10), "{smoothed:?}");
    }

    #[test]
    fn an_inverted_cell_is_an_error() {
        let (mesh, points, geometry, blocks) = patch(GradientKind::Cell);
        let mut r = vec![1.0; points.len()];
        r[5] = -0.1;
        let error = smoothed_step_ratios(&points, &geometry, &r, &blocks, mesh.n_nodes()).unwrap_err();
        assert!(error.contains("stress point 5"), "{error}");
    }
}
