//! The remeshed domain stays out of the rigid obstacles: a new cell that reaches into an obstacle
//! is removed.
//!
//! Contact holds the nodes (engine/contact.rs), not the cells: a convex edge of an obstacle (the
//! lip of a nozzle, where the bore meets the outlet face) can run into a cell between a node below
//! it and nodes on the bore above, none of them inside. The remesher does not know the obstacles,
//! and its domain (the current mesh and the alpha shape, remesh3d) keeps such a cell at every
//! remesh and splits its long edges (remesh3d `insertion`) into particles inside the wall, which
//! the contact then pushes out on the wall's far side: a moving nozzle's wall cuts ever deeper
//! through the material it drags along, carries material over its outlet face, and a cell ends up
//! inverted. A cell is removed when one of its samples, the centroid `(1/(d+1)) Σ x_i` and the
//! edge midpoints `(x_i + x_j)/2` (where the remesher would insert a particle), is deeper in an
//! obstacle `B(t)` (at its translation `o(t)` at the time of the remesh) than the depth the
//! contact lets a node be (`PENETRATION · h`, engine/contact.rs): `depth_B(x − o(t)) > 1e-3 h`.
//! Between remeshes a cell can still reach into an obstacle by the relative motion of a step.
//! A cell with a face on the inlet disk is never removed: the disk must stay whole for the next
//! layer of the inlet (a 1 cm standoff lost a disk triangle to the removal and stopped the print).
//! 3D meshes only: `pfem_2d` keeps the current boundary edge by edge and inserts no particle on a
//! cell's edge, and the 2D slot nozzle's layer carries `Q/v` within 1 % without the removal
//! (tests/tests/inlet.rs), where removing its cells at the lip at every remesh took 3–4 % of the
//! layer's area.
//! The removed volume is the report's `measure_after − measure_before` like the remesher's own
//! changes; facets of the named facet sets that are no longer a face of a cell are dropped with
//! the cells; the nodes stay (a node of no cell is skipped by the solver).

use super::simulation::Simulation;
use crate::mesh::Mesh;
use crate::model::Shape;
use crate::plugin::{RemeshReport, Remeshed};
use nalgebra::Vector3;
use std::collections::HashSet;

/// Whether each cell of `mesh` is kept: its centroid and edge midpoints are no deeper than
/// `tolerance` in any of the `obstacles` (a shape and its translation).
pub(crate) fn cells_outside(mesh: &Mesh, obstacles: &[(&Shape, Vector3<f64>)], tolerance: f64) -> Vec<bool> {
    let per = mesh.nodes_per_cell();
    (0..mesh.n_cells())
        .map(|c| {
            let x: Vec<Vector3<f64>> = mesh.cell(c).iter().map(|&n| mesh.nodes[n]).collect();
            let mut samples = vec![x.iter().sum::<Vector3<f64>>() / per as f64];
            for i in 0..per {
                samples.extend((i + 1..per).map(|j| (x[i] + x[j]) / 2.0));
            }
            samples.iter().all(|p| {
                obstacles.iter().all(|(shape, offset)| shape.nearest_face(&(p - offset), mesh.dim).depth <= tolerance)
            })
        })
        .collect()
}

/// Marks as kept every cell of `mesh` with a face on the inlet disk `disk` (three of its nodes in
/// the node set).
fn keep_disk_cells(mesh: &Mesh, disk: &[usize], kept: &mut [bool]) {
    let mut on_disk = vec![false; mesh.n_nodes()];
    disk.iter().for_each(|&n| on_disk[n] = true);
    for (c, keep) in kept.iter_mut().enumerate() {
        *keep |= mesh.cell(c).iter().filter(|&&n| on_disk[n]).count() >= 3;
    }
}

/// `remeshed` without the cells not `kept`, its facet sets without the facets of no kept cell,
/// and its report measured again over the kept cells (`measure_before` is the remesher's).
fn keep_cells(mut remeshed: Remeshed, kept: &[bool]) -> Remeshed {
    let mesh = &mut remeshed.mesh;
    let per = mesh.nodes_per_cell();
    let cells: Vec<usize> = (0..mesh.n_cells()).filter(|&c| kept[c]).collect();
    mesh.cells = cells.iter().flat_map(|&c| mesh.cell(c).to_vec()).collect();
    mesh.cell_block = cells.iter().map(|&c| mesh.cell_block[c]).collect();
    mesh.topology_version += 1;
    remeshed.cell_source = cells.iter().map(|&c| remeshed.cell_source[c]).collect();
    let sorted = |f: &[usize]| {
        let mut f = f.to_vec();
        f.sort_unstable();
        f
    };
    let faces: HashSet<Vec<usize>> = mesh
        .cells
        .chunks(per)
        .flat_map(|t| (0..per).map(move |skip| sorted(&[&t[..skip], &t[skip + 1..]].concat())))
        .collect();
    for set in mesh.facet_sets.values_mut() {
        let k = set.nodes_per_facet;
        set.facets = set.facets.chunks(k).filter(|f| faces.contains(&sorted(f))).flatten().copied().collect();
    }
    let before = remeshed.report.measure_before;
    remeshed.report = RemeshReport { measure_before: before, ..RemeshReport::between(mesh, mesh) };
    remeshed
}

impl Simulation {
    /// `remeshed` without its cells in the obstacles (module doc; a 3D mesh); how many were
    /// removed. A cell with a face on the inlet disk (three nodes of the inlet's node set) is
    /// kept: the nozzle prescribes the disk inside its bore, and the next layer of the inlet is
    /// built on the disk's boundary triangles (engine/inlet/disk.rs), which the removal would cut
    /// out of the disk (a cell under the disk whose other node the step pushed into the wall).
    pub(crate) fn remove_cells_in_obstacles(&self, remeshed: Remeshed) -> Result<(Remeshed, usize), String> {
        let obstacles = &self.model.process.obstacles;
        if self.dim() != 3 || obstacles.is_empty() {
            return Ok((remeshed, 0));
        }
        let offsets = self.offsets_at(self.time)?;
        let shapes: Vec<(&Shape, Vector3<f64>)> = obstacles.iter().map(|o| &o.shape).zip(offsets).collect();
        let mut kept = cells_outside(&remeshed.mesh, &shapes, self.penetration_tolerance());
        if let Some(disk) = self.model.process.inlet.as_ref().and_then(|i| remeshed.mesh.node_sets.get(&i.set)) {
            keep_disk_cells(&remeshed.mesh, disk, &mut kept);
        }
        let removed = kept.iter().filter(|&&k| !k).count();
        Ok(if removed == 0 { (remeshed, 0) } else { (keep_cells(remeshed, &kept), removed) })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::box_mesh;

    /// The unit cube of 6 Kuhn tetrahedra (`0 ≤ x_σ1 ≤ x_σ2 ≤ x_σ3 ≤ 1`, one per permutation σ,
    /// vertices `0`, `e_σ3`, `e_σ3 + e_σ2`, `1`) and the box obstacle `x ≥ 0.6` (`x ≥ 0.5` moved by
    /// the offset 0.1): where `x` is not the smallest coordinate (`σ1 ≠ x`), two vertices at
    /// `x = 1` make an edge midpoint at `x = 1`, 0.4 deep, and the cell is removed (4 cells); where
    /// it is, the vertices' `x` are `0, 0, 0, 1`, the deepest sample is a midpoint at `x = 1/2`,
    /// outside, and the cell (centroid `x = 1/4`) is kept. With the tolerance 0.5 none is removed.
    #[test]
    fn a_box_removes_the_cells_it_reaches_into() {
        let cube = box_mesh([0.0; 3], [1.0; 3], [1, 1, 1]);
        assert_eq!(cube.n_cells(), 6);
        let obstacle = Shape::Box { lower: Vector3::new(0.5, -1.0, -1.0), upper: Vector3::new(2.0, 2.0, 2.0) };
        let shapes = [(&obstacle, Vector3::new(0.1, 0.0, 0.0))];
        let kept = cells_outside(&cube, &shapes, 1e-12);
        for (c, &k) in kept.iter().enumerate() {
            let x = cube.cell(c).iter().map(|&n| cube.nodes[n].x).sum::<f64>() / 4.0;
            assert_eq!(k, (x - 0.25).abs() < 1e-12, "cell {c}: centroid x = {x}");
        }
        assert_eq!(kept.iter().filter(|&&k| !k).count(), 4);
        assert!(cells_outside(&cube, &shapes, 0.5).iter().all(|&k| k));
    }

    /// The cells of the cube that would be removed keep only where they have a face on the
    /// "disk" (here the face `x = 1`'s nodes 1, 3, 5, 7 of the box numbering: the cells with three
    /// nodes at `x = 1`); the cells with at most two disk nodes stay removed.
    #[test]
    fn a_cell_on_the_inlet_disk_is_kept() {
        let cube = box_mesh([0.0; 3], [1.0; 3], [1, 1, 1]);
        let obstacle = Shape::Box { lower: Vector3::new(0.5, -1.0, -1.0), upper: Vector3::new(2.0, 2.0, 2.0) };
        let mut kept = cells_outside(&cube, &[(&obstacle, Vector3::new(0.1, 0.0, 0.0))], 1e-12);
        let disk: Vec<usize> = (0..cube.n_nodes()).filter(|&n| cube.nodes[n].x == 1.0).collect();
        assert_eq!(disk.len(), 4);
        let on_disk = |c: usize| cube.cell(c).iter().filter(|n| disk.contains(n)).count();
        let removed_before: Vec<usize> = (0..6).filter(|&c| !kept[c]).collect();
        keep_disk_cells(&cube, &disk, &mut kept);
        for c in removed_before {
            assert_eq!(kept[c], on_disk(c) >= 3, "cell {c} with {} disk nodes", on_disk(c));
        }
        assert!((0..6).any(|c| on_disk(c) >= 3) && (0..6).any(|c| !kept[c]), "both cases occur");
    }

    /// The lip of a nozzle: the tube `1 ≤ r ≤ 2`, `0 ≤ z ≤ 1` (bore of radius 1 above the outlet
    /// face `z = 0`) and a tetrahedron from a node below the outlet face under the wall,
    /// `(1.6, 0, −0.1)`, to three nodes on the bore at `z = 0.5`, `0.6` (angles 0 and ±0.2): no
    /// node is inside the wall (depths ≤ 0), but the centroid `((2.6 + 2 cos 0.2)/4, 0, 0.375)`
    /// is, at `r = 1.140`, 0.140 deep: the cell is removed. A tetrahedron in the bore is kept.
    #[test]
    fn a_tube_removes_a_cell_across_its_lip_whose_nodes_are_outside() {
        let (a, b) = (0.2f64.cos(), 0.2f64.sin());
        let nodes = vec![
            Vector3::new(1.6, 0.0, -0.1),
            Vector3::new(1.0, 0.0, 0.6),
            Vector3::new(a, b, 0.5),
            Vector3::new(a, -b, 0.5),
            Vector3::new(0.0, 0.0, 0.5),
        ];
        let mesh = Mesh {
            dim: 3,
            nodes,
            cells: vec![0, 1, 2, 3, 4, 1, 2, 3],
            cell_block: vec![0, 0],
            block_names: vec!["domain".into()],
            node_sets: Default::default(),
            facet_sets: Default::default(),
            topology_version: 0,
        };
        let tube = Shape::Cylinder {
            base: Vector3::zeros(),
            axis: Vector3::z(),
            length: 1.0,
            inner_radius: 1.0,
            outer_radius: 2.0,
        };
        for x in &mesh.nodes {
            assert!(tube.nearest_face(x, 3).depth <= 1e-12, "node {x:?} is in the wall");
        }
        let centroid = Vector3::new((2.6 + 2.0 * a) / 4.0, 0.0, 0.375);
        assert!((tube.nearest_face(&centroid, 3).depth - (centroid.x - 1.0)).abs() < 1e-12);
        assert_eq!(cells_outside(&mesh, &[(&tube, Vector3::zeros())], 1e-12), vec![false, true]);
    }
}
