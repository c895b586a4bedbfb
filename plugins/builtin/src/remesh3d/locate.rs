//! The old cell a new tetrahedron takes its state and block from: the old cell containing its
//! centroid (`strata::fem::recovery::CellLocator`, barycentric tolerance `INSIDE_TOLERANCE`),
//! or, for a centroid outside the old mesh (the alpha shape reaching over a concave surface,
//! particles that moved out), the old cell with the nearest centroid, as in the 2D remesher.

use super::geometry::centroid;
use super::grid::{PointGrid, bounding_box};
use nalgebra::Vector3;
use strata::fem::recovery::CellLocator;
use strata::mesh::Mesh;

/// Point location in the old mesh and a bucket grid of its cell centroids.
pub struct SourceLocator<'a> {
    cells: CellLocator<'a>,
    centroids: Vec<Vector3<f64>>,
    grid: PointGrid,
    /// Bucket edge, the starting radius of the nearest-centroid search.
    size: f64,
}

impl<'a> SourceLocator<'a> {
    /// Indexes the cells of the 3D `mesh` (buckets of about one cell's size).
    pub fn new(mesh: &'a Mesh) -> Result<Self, String> {
        let cells = CellLocator::new(mesh)?;
        let centroids: Vec<Vector3<f64>> = (0..mesh.n_cells())
            .map(|c| {
                let t = mesh.cell(c);
                centroid([t[0], t[1], t[2], t[3]].map(|n| mesh.nodes[n]))
            })
            .collect();
        let (lo, hi) = bounding_box(centroids.iter().copied());
        let size = (mesh.total_measure(&mesh.nodes).abs() / mesh.n_cells() as f64).cbrt();
        let size = if size.is_finite() && size > 0.0 { size } else { 1.0 };
        let mut grid = PointGrid::new(lo, hi, size, centroids.len());
        centroids.iter().enumerate().for_each(|(c, &x)| grid.insert(x, c));
        Ok(Self { cells, centroids, grid, size })
    }

    /// The old cell with the centroid nearest to `x` (the lowest index among equals): cubes of
    /// half-edge `r = size, 2 size, …` until the best centroid found lies within `r` (every
    /// centroid within `r` is in such a cube) or the cube covers the grid.
    fn nearest(&self, x: Vector3<f64>) -> usize {
        let mut r = self.size;
        loop {
            let mut best: Option<(usize, f64)> = None;
            self.grid.visit(x, r, |c| {
                let d = (self.centroids[c] - x).norm();
                if best.is_none_or(|b| d < b.1 || (d == b.1 && c < b.0)) {
                    best = Some((c, d));
                }
            });
            match best {
                Some((c, d)) if d <= r || self.grid.covers_all(x, r) => return c,
                _ => r *= 2.0,
            }
        }
    }

    /// Whether `x` lies in a cell of the old mesh (within the locator's tolerance).
    pub fn contains(&self, x: Vector3<f64>) -> bool {
        self.cells.locate(&x, None).distance == 0.0
    }

    /// The old cell containing `x`, else the one with the nearest centroid.
    pub fn source_cell(&self, x: Vector3<f64>) -> usize {
        let found = self.cells.locate(&x, None);
        if found.distance == 0.0 { found.cell } else { self.nearest(x) }
    }
}
