//! Point location in the old mesh (before the remesh): the old cell containing a point, with its
//! barycentric coordinates, or else the old cell with the nearest centroid.

use super::geometry::{barycentric, centroid};
use super::grid::{Grid, bounding_box};
use nalgebra::Vector2;
use strata::mesh::Mesh;

/// Barycentric tolerance of containment: a point on a shared edge or vertex gets coordinates
/// `≥ −1e-12` from round-off (O(1) relative error of `A(x, b, c) / A(a, b, c)` times machine
/// epsilon, with margin); anything lower is outside.
const CONTAINMENT_TOLERANCE: f64 = 1e-12;

/// The old cells in a bucket grid (by bounding box) with their centroids.
pub struct CellLocator<'a> {
    mesh: &'a Mesh,
    grid: Grid,
    centroids: Vec<Vector2<f64>>,
    /// Bucket size, the starting radius of the nearest-centroid search.
    size: f64,
}

fn xy(mesh: &Mesh, n: usize) -> Vector2<f64> {
    Vector2::new(mesh.nodes[n].x, mesh.nodes[n].y)
}

impl<'a> CellLocator<'a> {
    /// Indexes the cells of a 2D `mesh`, buckets of the root-mean-square cell diameter.
    pub fn new(mesh: &'a Mesh) -> Self {
        let corners = |c: usize| mesh.cell(c).iter().map(|&n| xy(mesh, n)).collect::<Vec<_>>();
        let (lo, hi) = bounding_box((0..mesh.n_nodes()).map(|n| xy(mesh, n)));
        let mean_area = mesh.total_measure(&mesh.nodes).abs() / mesh.n_cells().max(1) as f64;
        let size = (2.0 * mean_area).sqrt();
        let mut grid = Grid::new(lo, hi, size, mesh.n_cells());
        let mut centroids = Vec::with_capacity(mesh.n_cells());
        for c in 0..mesh.n_cells() {
            let x = corners(c);
            let (a, b) = bounding_box(x.iter().copied());
            grid.insert_box(a, b, c);
            centroids.push(centroid(x[0], x[1], x[2]));
        }
        Self { mesh, grid, centroids, size: if size > 0.0 { size } else { 1.0 } }
    }

    fn barycentric(&self, c: usize, x: Vector2<f64>) -> [f64; 3] {
        let n = self.mesh.cell(c);
        barycentric(xy(self.mesh, n[0]), xy(self.mesh, n[1]), xy(self.mesh, n[2]), x)
    }

    /// The old cell containing `x` (the candidate with the largest smallest barycentric
    /// coordinate, if that is `≥ −1e-12`) and the coordinates of `x` in it.
    pub fn containing(&self, x: Vector2<f64>) -> Option<(usize, [f64; 3])> {
        let mut best: Option<(usize, [f64; 3], f64)> = None;
        self.grid.visit(x, x, |c| {
            let l = self.barycentric(c, x);
            let worst = l[0].min(l[1]).min(l[2]);
            if best.is_none_or(|b| worst > b.2) {
                best = Some((c, l, worst));
            }
        });
        best.filter(|b| b.2 >= -CONTAINMENT_TOLERANCE).map(|(c, l, _)| (c, l))
    }

    /// The old cell with the centroid nearest to `x`: boxes of radius `r = size, 2 size, …` until
    /// the best centroid found lies within `r` (every centroid within `r` is in such a box, since
    /// a cell's box holds its centroid) or the box covers the grid.
    pub fn nearest(&self, x: Vector2<f64>) -> usize {
        let mut r = self.size;
        loop {
            let d = Vector2::new(r, r);
            let mut best: Option<(usize, f64)> = None;
            self.grid.visit(x - d, x + d, |c| {
                let dist = (self.centroids[c] - x).norm();
                if best.is_none_or(|b| dist < b.1 || (dist == b.1 && c < b.0)) {
                    best = Some((c, dist));
                }
            });
            match best {
                Some((c, dist)) if dist <= r || self.grid.covers_all(x, r) => return c,
                None if self.grid.covers_all(x, r) => return 0,
                _ => r *= 2.0,
            }
        }
    }

    /// The old cell a point takes its state from: the one containing it, else the nearest.
    pub fn source_cell(&self, x: Vector2<f64>) -> usize {
        self.containing(x).map_or_else(|| self.nearest(x), |(c, _)| c)
    }

    /// Interpolation weights of `x` over old nodes: the barycentric coordinates in the containing
    /// cell (exact for linear fields); outside the old mesh, those of the nearest cell clamped to
    /// `≥ 0` and renormalised (a bounded extension instead of an extrapolation).
    pub fn weights(&self, x: Vector2<f64>) -> Vec<(usize, f64)> {
        let (cell, l) = self.containing(x).unwrap_or_else(|| {
            let c = self.nearest(x);
            let l = self.barycentric(c, x).map(|v| v.max(0.0));
            let sum: f64 = l.iter().sum();
            (c, if sum > 0.0 { l.map(|v| v / sum) } else { [1.0 / 3.0; 3] })
        });
        self.mesh.cell(cell).iter().zip(l).map(|(&n, w)| (n, w)).collect()
    }
}
