//! Stress points and their integration domains (numerics §8).
//!
//! A stress point carries one deformation gradient, one material state and one volume ratio `J`.
//! Two layouts are selectable (`[formulation] gradient` in a scene):
//!
//! - [`GradientKind::Cell`]: one point per cell; its domain is the cell, its gradient the cell's
//!   constant `∇N_e`.
//! - [`GradientKind::Smoothed`]: one point per edge (2D) or face (3D); its smoothing domain joins
//!   the facet's nodes to the centroids of the one or two cells sharing it, so each cell is split
//!   into `d + 1` sub-simplices of measure `V_e/(d+1)`, one per facet. The smoothed gradient is the
//!   measure-weighted average `∇N_k = (1/V_k) Σ_e (V_e/(d+1)) ∇N_e`, `V_k = Σ_e V_e/(d+1)`, over
//!   the patch of nodes of the sharing cells. Smoothing domains do not cross block boundaries: a
//!   facet between two blocks carries one point per side, each with its own material.
//!
//! Pressure terms are integrated exactly over the sub-simplices (the pressure is linear per cell):
//! with vertex values `g_i`, `h_i` of two linear functions on a simplex `s`,
//! `∫_s g = V_s/(d+1) Σ g_i` and `∫_s g h = V_s/((d+1)(d+2)) [Σ g_i h_i + (Σ g_i)(Σ h_i)]`.

use super::simplex::shape_gradients;
use crate::mesh::Mesh;
use nalgebra::Vector3;
use std::collections::HashMap;

/// Largest patch: the 5 nodes of two tetrahedra sharing a face (4 in 2D).
pub const MAX_PATCH_NODES: usize = 5;

/// Where the stress points sit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GradientKind {
    /// One point per cell (the standard formulation).
    Cell,
    /// One point per edge (2D) or face (3D), gradients smoothed over the sharing cells.
    Smoothed,
}

impl GradientKind {
    /// The scene word: `cell` or `smoothed`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Cell => "cell",
            Self::Smoothed => "smoothed",
        }
    }

    /// Parses the scene word.
    pub fn parse(word: &str) -> Option<Self> {
        match word {
            "cell" => Some(Self::Cell),
            "smoothed" => Some(Self::Smoothed),
            _ => None,
        }
    }
}

/// The part of a cell that belongs to one stress point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Part {
    /// The cell.
    pub cell: usize,
    /// `None`: the whole cell; `Some(j)`: the sub-simplex joining the facet opposite local node
    /// `j` to the centroid.
    pub opposite: Option<usize>,
}

/// Geometry of one stress point in the configuration at the start of the step.
#[derive(Debug, Clone, Copy)]
pub struct PointGeometry {
    /// `∇_n N_a` of the patch nodes (smoothed or cell gradient).
    pub gradients_n: [Vector3<f64>; MAX_PATCH_NODES],
    /// Stress-free measure `V_0 = V_n / J_n` of the domain.
    pub reference_measure: f64,
    /// `w_a = (1/V_0) ∫ N_a dV_0` (they sum to 1): the mean pressure is `p̄ = Σ w_a p_a`, and
    /// `ρ_0 V_0 w_a` is the point's share of the lumped mass of node `a`.
    pub pressure_weights: [f64; MAX_PATCH_NODES],
    /// `∫ N_a N_b dV_0` over the domain.
    pub pressure_mass: [[f64; MAX_PATCH_NODES]; MAX_PATCH_NODES],
    /// `∫ (N_a - Π0 N_a)(N_b - Π0 N_b) dV_0`, `Π0` the mean over each cell (Dohrmann–Bochev).
    pub stabilization: [[f64; MAX_PATCH_NODES]; MAX_PATCH_NODES],
    /// `o_a = ∫ (N_a - Π0 N_a) ξ̄_e·(x - x_e) dV_0`: the stabilisation form applied to the field
    /// that is linear in each cell `e` with the cell's reference gradient `ξ̄_e`
    /// (fem/pressure_projection.rs; `x_e` the centroid), so that `Σ_b S_ab p_b − o_a` is the
    /// consistent stabilisation of fem/mixed_up.rs. Zero when no reference gradients are given.
    pub stabilization_offset: [f64; MAX_PATCH_NODES],
}

/// The stress points of one mesh connectivity.
#[derive(Debug, Clone)]
pub struct StressPoints {
    /// Layout.
    pub kind: GradientKind,
    dim: usize,
    /// Mesh block of every point.
    pub block: Vec<usize>,
    node_offsets: Vec<usize>,
    nodes: Vec<usize>,
    part_offsets: Vec<usize>,
    parts: Vec<Part>,
    /// Points of every cell: `points_per_cell` entries per cell (for `Smoothed`, entry `j` is the
    /// point of the facet opposite local node `j`).
    cell_points: Vec<usize>,
}

impl StressPoints {
    /// The points of `mesh` in the layout `kind`.
    pub fn new(mesh: &Mesh, kind: GradientKind) -> Self {
        let npc = mesh.nodes_per_cell();
        let mut points = Self {
            kind,
            dim: mesh.dim,
            block: Vec::new(),
            node_offsets: vec![0],
            nodes: Vec::new(),
            part_offsets: vec![0],
            parts: Vec::new(),
            cell_points: Vec::with_capacity(mesh.n_cells() * npc),
        };
        match kind {
            GradientKind::Cell => {
                for c in 0..mesh.n_cells() {
                    points.cell_points.push(c);
                    points.push(mesh.cell_block[c], mesh.cell(c), &[Part { cell: c, opposite: None }]);
                }
            }
            GradientKind::Smoothed => {
                // Facets keyed by their sorted nodes and the block of the cell.
                let mut facets: Vec<(Vec<usize>, Vec<Part>)> = Vec::new();
                let mut index: HashMap<([usize; 3], usize), usize> = HashMap::new();
                for c in 0..mesh.n_cells() {
                    let cell = mesh.cell(c);
                    for j in 0..npc {
                        let facet: Vec<usize> = (0..npc).filter(|&m| m != j).map(|m| cell[m]).collect();
                        let mut key = [usize::MAX; 3];
                        key[..facet.len()].copy_from_slice(&facet);
                        key[..facet.len()].sort_unstable();
                        let k = *index.entry((key, mesh.cell_block[c])).or_insert_with(|| {
                            facets.push((facet.clone(), Vec::new()));
                            facets.len() - 1
                        });
                        facets[k].1.push(Part { cell: c, opposite: Some(j) });
                        points.cell_points.push(k);
                    }
                }
                for (facet, parts) in &facets {
                    let mut patch = facet.clone();
                    patch.extend(parts.iter().map(|p| mesh.cell(p.cell)[p.opposite.expect("smoothed part")]));
                    points.push(mesh.cell_block[parts[0].cell], &patch, parts);
                }
            }
        }
        points
    }

    fn push(&mut self, block: usize, nodes: &[usize], parts: &[Part]) {
        self.block.push(block);
        self.nodes.extend_from_slice(nodes);
        self.node_offsets.push(self.nodes.len());
        self.parts.extend_from_slice(parts);
        self.part_offsets.push(self.parts.len());
    }

    /// Number of stress points.
    pub fn len(&self) -> usize {
        self.block.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.block.is_empty()
    }

    /// Patch nodes of point `k` (the nodes its gradient depends on).
    pub fn nodes(&self, k: usize) -> &[usize] {
        &self.nodes[self.node_offsets[k]..self.node_offsets[k + 1]]
    }

    /// Cell parts of point `k`.
    pub fn parts(&self, k: usize) -> &[Part] {
        &self.parts[self.part_offsets[k]..self.part_offsets[k + 1]]
    }

    /// Points per cell: 1 (`Cell`) or `d + 1` (`Smoothed`).
    pub fn points_per_cell(&self) -> usize {
        match self.kind {
            GradientKind::Cell => 1,
            GradientKind::Smoothed => self.dim + 1,
        }
    }

    /// Points of cell `c`; each owns an equal share `V_e / points_per_cell` of the cell.
    pub fn points_of_cell(&self, c: usize) -> &[usize] {
        let n = self.points_per_cell();
        &self.cell_points[c * n..(c + 1) * n]
    }

    /// Cell values as the mean of the values of the cell's points (exact volume average, since the
    /// points' shares of a cell are equal); `comps` values per point.
    pub fn cell_average(&self, per_point: &[f64], comps: usize) -> Vec<f64> {
        let n_cells = self.cell_points.len() / self.points_per_cell();
        let mut out = vec![0.0; n_cells * comps];
        for c in 0..n_cells {
            let points = self.points_of_cell(c);
            for &k in points {
                for i in 0..comps {
                    out[c * comps + i] += per_point[k * comps + i] / points.len() as f64;
                }
            }
        }
        out
    }

    /// Location of point `k`: the cell centroid (`Cell`) or the facet centroid (`Smoothed`).
    pub fn location(&self, k: usize, x: &[Vector3<f64>]) -> Vector3<f64> {
        let nodes = match self.kind {
            GradientKind::Cell => self.nodes(k),
            GradientKind::Smoothed => &self.nodes(k)[..self.dim],
        };
        nodes.iter().map(|&n| x[n]).sum::<Vector3<f64>>() / nodes.len() as f64
    }

    /// Geometry of point `k` at coordinates `x` with volume ratio `jacobian` (`J_n`), and the
    /// stabilisation offset of the cells' `reference_gradients` (by cell; `None`: zero).
    pub fn geometry(
        &self,
        k: usize,
        mesh: &Mesh,
        x: &[Vector3<f64>],
        jacobian: f64,
        reference_gradients: Option<&[Vector3<f64>]>,
    ) -> Result<PointGeometry, String> {
        let dim = self.dim;
        let npc = dim + 1;
        let patch = self.nodes(k);
        let mut g = PointGeometry {
            gradients_n: [Vector3::zeros(); MAX_PATCH_NODES],
            reference_measure: 0.0,
            pressure_weights: [0.0; MAX_PATCH_NODES],
            pressure_mass: [[0.0; MAX_PATCH_NODES]; MAX_PATCH_NODES],
            stabilization: [[0.0; MAX_PATCH_NODES]; MAX_PATCH_NODES],
            stabilization_offset: [0.0; MAX_PATCH_NODES],
        };
        let mut measure = 0.0;
        let centroid_value = 1.0 / npc as f64;
        for part in self.parts(k) {
            let cell = mesh.cell(part.cell);
            let mut xc = [Vector3::zeros(); 4];
            for (m, &n) in cell.iter().enumerate() {
                xc[m] = x[n];
            }
            let (grads, v_e) = shape_gradients(dim, &xc[..npc])
                .filter(|(_, v)| *v > 0.0)
                .ok_or_else(|| format!("cell {} is inverted", part.cell))?;
            let local_to_patch: Vec<usize> =
                cell.iter().map(|n| patch.iter().position(|p| p == n).expect("cell node in patch")).collect();
            // Values of N_m at the vertices of the part: the cell's nodes, or the facet's nodes and
            // the centroid.
            let mut vertex_values = [[0.0; 4]; 4];
            let v_s = match part.opposite {
                None => {
                    for m in 0..npc {
                        vertex_values[m][m] = 1.0;
                    }
                    v_e
                }
                Some(j) => {
                    for (i, m) in (0..npc).filter(|&m| m != j).enumerate() {
                        vertex_values[i][m] = 1.0;
                    }
                    vertex_values[dim] = [centroid_value; 4];
                    v_e / npc as f64
                }
            };
            measure += v_s;
            let sums: Vec<f64> = (0..npc).map(|m| (0..npc).map(|i| vertex_values[i][m]).sum()).collect();
            let quad = v_s / (npc * (npc + 1)) as f64;
            // ξ̄_e·(x_l − x_e) at the cell's nodes: S annihilates constants, so the centroid only
            // keeps the products small.
            let centroid = xc[..npc].iter().sum::<Vector3<f64>>() / npc as f64;
            let reference: [f64; 4] = match reference_gradients {
                Some(xi) => std::array::from_fn(|l| if l < npc { xi[part.cell].dot(&(xc[l] - centroid)) } else { 0.0 }),
                None => [0.0; 4],
            };
            for m in 0..npc {
                let a = local_to_patch[m];
                g.gradients_n[a] += grads[m] * v_s;
                g.pressure_weights[a] += v_s / npc as f64 * sums[m];
                for l in 0..npc {
                    let b = local_to_patch[l];
                    let dot: f64 = (0..npc).map(|i| vertex_values[i][m] * vertex_values[i][l]).sum();
                    g.pressure_mass[a][b] += quad * (dot + sums[m] * sums[l]);
                    // N - 1/(d+1): vertex values shifted, sums shifted by (d+1)/(d+1) = 1.
                    let dot_shifted: f64 = (0..npc)
                        .map(|i| (vertex_values[i][m] - centroid_value) * (vertex_values[i][l] - centroid_value))
                        .sum();
                    let s_ml = quad * (dot_shifted + (sums[m] - 1.0) * (sums[l] - 1.0));
                    g.stabilization[a][b] += s_ml;
                    g.stabilization_offset[a] += s_ml * reference[l];
                }
            }
        }
        for a in 0..patch.len() {
            g.gradients_n[a] /= measure;
            g.pressure_weights[a] /= measure;
            for b in 0..patch.len() {
                g.pressure_mass[a][b] /= jacobian;
                g.stabilization[a][b] /= jacobian;
            }
            g.stabilization_offset[a] /= jacobian;
        }
        g.reference_measure = measure / jacobian;
        Ok(g)
    }

    /// For every point of `self` (a new connectivity), the point of `old` it inherits its state
    /// from: among the points of the old cell `cell_source` names for the point's first cell, the
    /// nearest by [`StressPoints::location`]. `None` for points in new cells.
    pub fn sources(
        &self,
        x: &[Vector3<f64>],
        old: &StressPoints,
        old_x: &[Vector3<f64>],
        cell_source: &[Option<usize>],
    ) -> Vec<Option<usize>> {
        (0..self.len())
            .map(|k| {
                let at = self.location(k, x);
                let old_cell = cell_source[self.parts(k)[0].cell]?;
                old.points_of_cell(old_cell).iter().copied().min_by(|&a, &b| {
                    let da = (old.location(a, old_x) - at).norm_squared();
                    let db = (old.location(b, old_x) - at).norm_squared();
                    da.total_cmp(&db)
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{box_mesh, rectangle_mesh};

    fn meshes() -> Vec<Mesh> {
        let mut square = rectangle_mesh([0.0, 0.0], [1.0, 0.7], [3, 2]);
        // Distort the interior so the gradients differ between cells.
        for x in &mut square.nodes {
            let (a, b) = (x.x, x.y);
            x.x += 0.05 * (3.0 * b).sin() * a * (1.0 - a);
        }
        let cube = box_mesh([0.0; 3], [1.0, 0.8, 0.6], [2, 2, 1]);
        vec![square, cube]
    }

    /// Counts: one point per interior edge/face and per boundary facet; every cell has `d + 1`.
    #[test]
    fn smoothed_points_are_the_facets() {
        for mesh in meshes() {
            let points = StressPoints::new(&mesh, GradientKind::Smoothed);
            let npc = mesh.nodes_per_cell();
            let boundary = crate::mesh::boundary_facets(mesh.dim, &mesh.cells, &mesh.nodes).len();
            // Each cell has npc facets; interior facets are shared by two cells.
            let interior = (mesh.n_cells() * npc - boundary) / 2;
            assert_eq!(points.len(), interior + boundary, "dim {}", mesh.dim);
            for k in 0..points.len() {
                let n_parts = points.parts(k).len();
                assert!(n_parts == 1 || n_parts == 2);
                assert_eq!(points.nodes(k).len(), mesh.dim + n_parts);
            }
        }
    }

    /// The domains tile the mesh (`Σ V_k = V`), the weights sum to one, the pressure mass sums to
    /// the measure (`Σ_ab ∫ N_a N_b = V`), and the stabilisation annihilates constants
    /// (`Σ_b S_ab = 0`): round-off tolerances 1e-12 on O(1) sums.
    #[test]
    fn domains_tile_the_mesh_and_integrals_are_consistent() {
        for mesh in meshes() {
            let total = mesh.total_measure(&mesh.nodes);
            for kind in [GradientKind::Cell, GradientKind::Smoothed] {
                let points = StressPoints::new(&mesh, kind);
                let mut sum = 0.0;
                for k in 0..points.len() {
                    let g = points.geometry(k, &mesh, &mesh.nodes, 1.0, None).unwrap();
                    let n = points.nodes(k).len();
                    sum += g.reference_measure;
                    let w: f64 = g.pressure_weights[..n].iter().sum();
                    assert!((w - 1.0).abs() < 1e-12);
                    let m: f64 =
                        (0..n).flat_map(|a| (0..n).map(move |b| (a, b))).map(|(a, b)| g.pressure_mass[a][b]).sum();
                    assert!((m - g.reference_measure).abs() < 1e-12 * total);
                    for a in 0..n {
                        let s: f64 = (0..n).map(|b| g.stabilization[a][b]).sum();
                        assert!(s.abs() < 1e-12 * total, "{kind:?}: {s}");
                    }
                }
                assert!((sum - total).abs() < 1e-12 * total, "{kind:?}: {sum} vs {total}");
            }
        }
    }

    /// The stabilisation offset is the stabilisation of the cell-wise linear reference field: for a
    /// pressure linear over the mesh and its own gradient as every cell's reference gradient,
    /// `Σ_b S_ab p_b = o_a` at every point of both layouts, 2D and 3D, so the consistent
    /// stabilisation `S p − o` vanishes (tolerance: round-off, 1e-12 of `|S| |p|`). With no
    /// reference gradients the offset is zero.
    #[test]
    fn the_offset_cancels_the_stabilisation_of_a_linear_pressure() {
        let grad = Vector3::new(-0.4, 2.3, 1.1);
        for mesh in meshes() {
            let g = if mesh.dim == 2 { Vector3::new(grad.x, grad.y, 0.0) } else { grad };
            let reference = vec![g; mesh.n_cells()];
            let p: Vec<f64> = mesh.nodes.iter().map(|x| 5.0 + g.dot(x)).collect();
            for kind in [GradientKind::Cell, GradientKind::Smoothed] {
                let points = StressPoints::new(&mesh, kind);
                for k in 0..points.len() {
                    let geo = points.geometry(k, &mesh, &mesh.nodes, 1.3, Some(&reference)).unwrap();
                    let plain = points.geometry(k, &mesh, &mesh.nodes, 1.3, None).unwrap();
                    let nodes = points.nodes(k);
                    for a in 0..nodes.len() {
                        let sp: f64 = nodes.iter().enumerate().map(|(b, &n)| geo.stabilization[a][b] * p[n]).sum();
                        let scale: f64 = (0..nodes.len()).map(|b| geo.stabilization[a][b].abs()).sum::<f64>() * 8.0;
                        assert!(
                            (sp - geo.stabilization_offset[a]).abs() < 1e-12 * scale,
                            "{kind:?} point {k}: {sp} vs {}",
                            geo.stabilization_offset[a]
                        );
                        assert!(sp.abs() > 1e-6 * scale, "{kind:?} point {k}: the test field is not stabilised at all");
                        assert_eq!(plain.stabilization_offset[a], 0.0);
                    }
                }
            }
        }
    }

    /// Smoothed gradients reproduce linear fields exactly (`Σ_a (g·x_a) ∇N_a = g`, each cell
    /// gradient does and the average is convex), and `Σ_k V_k ∇N_k,a = Σ_e V_e ∇N_e,a`
    /// (the smoothing redistributes, it does not change, the integral of each gradient).
    #[test]
    fn smoothed_gradients_reproduce_linear_fields_and_conserve_integrals() {
        let grad = Vector3::new(0.7, -1.3, 2.1);
        for mesh in meshes() {
            let expect = if mesh.dim == 2 { Vector3::new(grad.x, grad.y, 0.0) } else { grad };
            let points = StressPoints::new(&mesh, GradientKind::Smoothed);
            let mut integral = vec![Vector3::zeros(); mesh.n_nodes()];
            for k in 0..points.len() {
                let g = points.geometry(k, &mesh, &mesh.nodes, 1.0, None).unwrap();
                let mut rec = Vector3::zeros();
                for (a, &n) in points.nodes(k).iter().enumerate() {
                    rec += g.gradients_n[a] * grad.dot(&mesh.nodes[n]);
                    integral[n] += g.gradients_n[a] * g.reference_measure;
                }
                assert!((rec - expect).norm() < 1e-12, "{rec} vs {expect}");
            }
            let mut cell_integral = vec![Vector3::zeros(); mesh.n_nodes()];
            for c in 0..mesh.n_cells() {
                let x: Vec<_> = mesh.cell(c).iter().map(|&n| mesh.nodes[n]).collect();
                let (grads, v) = shape_gradients(mesh.dim, &x).unwrap();
                for (m, &n) in mesh.cell(c).iter().enumerate() {
                    cell_integral[n] += grads[m] * v;
                }
            }
            for (a, b) in integral.iter().zip(&cell_integral) {
                assert!((a - b).norm() < 1e-12);
            }
        }
    }

    /// The whole-cell layout gives the classical P1 integrals: `∫ N_a N_b = V(1+δ_ab)/((d+1)(d+2))`
    /// and the projection term `M_ab - V/(d+1)²`.
    #[test]
    fn cell_layout_matches_the_p1_formulas() {
        for mesh in meshes() {
            let points = StressPoints::new(&mesh, GradientKind::Cell);
            let npc = mesh.nodes_per_cell();
            let g = points.geometry(0, &mesh, &mesh.nodes, 2.0, None).unwrap();
            let v = mesh.cell_measure(0, &mesh.nodes) / 2.0;
            for a in 0..npc {
                assert!((g.pressure_weights[a] - 1.0 / npc as f64).abs() < 1e-14);
                for b in 0..npc {
                    let m = v * if a == b { 2.0 } else { 1.0 } / (npc * (npc + 1)) as f64;
                    assert!((g.pressure_mass[a][b] - m).abs() < 1e-14);
                    assert!((g.stabilization[a][b] - (m - v / (npc * npc) as f64)).abs() < 1e-14);
                }
            }
        }
    }
}
