//! Point location in a simplex mesh (a bucket grid, [`CellLocator`]) and barycentric
//! interpolation of nodal fields ([`interpolate_at`]).

use crate::mesh::Mesh;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// Barycentric coordinates down to `-INSIDE_TOLERANCE` count as inside (points on a shared facet
/// belong to either cell; the field is continuous there). Barycentrics are dimensionless, so this
/// is about 4500 ulps of 1.
pub const INSIDE_TOLERANCE: f64 = 1e-12;

/// Where a point is in a mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Location {
    /// The cell containing the point, or the nearest one if the point is outside the mesh.
    pub cell: usize,
    /// Barycentric coordinates with respect to the cell's nodes (first `dim + 1` entries; they sum
    /// to 1): of the point itself when inside, of its closest point in the cell when outside.
    pub barycentric: [f64; 4],
    /// Distance from the point to the cell (0 when inside).
    pub distance: f64,
}

/// A bucket grid over the cells of a mesh for point location.
///
/// Every cell is registered in the buckets of a uniform grid (about one bucket per cell, over the
/// bounding box of the cells' nodes; nodes in no cell are ignored) that its bounding box overlaps.
/// A query first tries the hint cell, then the cells of the point's bucket; a point inside the mesh
/// is always found there. A point in no cell (slightly outside the old mesh after the nodes moved,
/// or a new free-surface point) gets the *nearest cell*, the one whose closed simplex is closest,
/// found by searching rings of buckets until no unvisited bucket can hold a closer cell. Its
/// barycentric coordinates are those of the closest point of that simplex (the "clamped"
/// barycentrics: all in `[0, 1]`, zero for the vertices not on the closest face), so an
/// interpolated value is the value at the closest point of the mesh: the field is extended
/// constantly along the normal. In 2D the z coordinate of a query is ignored.
#[derive(Debug, Clone)]
pub struct CellLocator<'m> {
    mesh: &'m Mesh,
    /// Inverse of the edge matrix `[x1 − x0, x2 − x0, x3 − x0]` of every cell (2D: `e_z` third).
    inverse: Vec<Matrix3<f64>>,
    origin: Vector3<f64>,
    bucket_size: Vector3<f64>,
    counts: [usize; 3],
    offsets: Vec<usize>,
    cells: Vec<usize>,
}

impl<'m> CellLocator<'m> {
    /// Builds the grid for `mesh`. Errors if the mesh has no cells or a degenerate cell.
    pub fn new(mesh: &'m Mesh) -> Result<Self, String> {
        let dim = mesh.dim;
        if dim != 2 && dim != 3 {
            return Err(format!("point location needs a 2D or 3D mesh, got dimension {dim}"));
        }
        let n_cells = mesh.n_cells();
        if n_cells == 0 {
            return Err("point location needs a mesh with cells".into());
        }
        let mut inverse = Vec::with_capacity(n_cells);
        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        for c in 0..n_cells {
            let cell = mesh.cell(c);
            let x0 = mesh.nodes[cell[0]];
            let third = if dim == 2 { Vector3::z() } else { mesh.nodes[cell[3]] - x0 };
            let edges = Matrix3::from_columns(&[mesh.nodes[cell[1]] - x0, mesh.nodes[cell[2]] - x0, third]);
            inverse.push(edges.try_inverse().ok_or_else(|| format!("cell {c} is degenerate (zero measure)"))?);
            for &n in cell {
                lo = lo.inf(&mesh.nodes[n]);
                hi = hi.sup(&mesh.nodes[n]);
            }
        }
        let extent = hi - lo;
        let measure: f64 = extent.iter().take(dim).product();
        let size = (measure / n_cells as f64).powf(1.0 / dim as f64);
        if !(size.is_finite() && size > 0.0) {
            return Err(format!("the cells' bounding box {lo} – {hi} is flat or not finite"));
        }
        let mut counts = [1; 3];
        let mut bucket_size = Vector3::repeat(1.0);
        for a in 0..dim {
            counts[a] = ((extent[a] / size).ceil() as usize).clamp(1, 1 << 20);
            bucket_size[a] = extent[a] / counts[a] as f64;
        }
        let mut locator =
            Self { mesh, inverse, origin: lo, bucket_size, counts, offsets: Vec::new(), cells: Vec::new() };
        // Counting sort of (bucket, cell) pairs into compressed rows.
        let n_buckets = counts.iter().product::<usize>();
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        for c in 0..n_cells {
            let (mut b_lo, mut b_hi) = ([usize::MAX; 3], [0; 3]);
            for &n in mesh.cell(c) {
                let b = locator.bucket_of(&mesh.nodes[n]);
                for a in 0..3 {
                    b_lo[a] = b_lo[a].min(b[a]);
                    b_hi[a] = b_hi[a].max(b[a]);
                }
            }
            for k in b_lo[2]..=b_hi[2] {
                for j in b_lo[1]..=b_hi[1] {
                    for i in b_lo[0]..=b_hi[0] {
                        pairs.push((locator.flat([i, j, k]), c));
                    }
                }
            }
        }
        let mut offsets = vec![0; n_buckets + 1];
        for &(b, _) in &pairs {
            offsets[b + 1] += 1;
        }
        for b in 0..n_buckets {
            offsets[b + 1] += offsets[b];
        }
        let mut fill = offsets.clone();
        let mut cells = vec![0; pairs.len()];
        for &(b, c) in &pairs {
            cells[fill[b]] = c;
            fill[b] += 1;
        }
        locator.offsets = offsets;
        locator.cells = cells;
        Ok(locator)
    }

    /// The mesh the locator was built for.
    pub fn mesh(&self) -> &'m Mesh {
        self.mesh
    }

    /// The cell containing `x` (barycentrics of `x`), or, if `x` is in no cell, the nearest cell
    /// with the barycentrics of the closest point (see [`CellLocator`]). `hint` is tried first.
    /// `x` must be finite ([`interpolate_at`] checks it).
    pub fn locate(&self, x: &Vector3<f64>, hint: Option<usize>) -> Location {
        let x = if self.mesh.dim == 2 { Vector3::new(x.x, x.y, 0.0) } else { *x };
        self.containing(&x, hint).unwrap_or_else(|| self.nearest(&x, self.bucket_of(&x)))
    }

    /// The cell containing `x` (barycentrics of `x`), or `None` if `x` is in no cell: the hint
    /// cell, then the cells of the point's bucket, without the nearest-cell search of
    /// [`Self::locate`] (for a query that only asks whether `x` is in the mesh, such as a
    /// remesher's test of a candidate cell: most of its queries lie outside, and the ring search
    /// would cost far more than the answer). A cell holds `x` only if its bounding box does, so
    /// it is registered in `x`'s bucket; `x` must be finite.
    pub fn containing(&self, x: &Vector3<f64>, hint: Option<usize>) -> Option<Location> {
        let x = if self.mesh.dim == 2 { Vector3::new(x.x, x.y, 0.0) } else { *x };
        if let Some(c) = hint.filter(|&c| c < self.inverse.len())
            && let Some(found) = self.inside(c, &x)
        {
            return Some(found);
        }
        self.bucket(self.flat(self.bucket_of(&x))).iter().find_map(|&c| self.inside(c, &x))
    }

    /// Ring search for the cell closest to `x`: stops before ring `r` once the best distance is at
    /// most `(r − 1)·min bucket size`, a lower bound on the distance to anything in ring `r` or
    /// beyond.
    fn nearest(&self, x: &Vector3<f64>, b0: [usize; 3]) -> Location {
        let dim = self.mesh.dim;
        let min_size = (0..dim).map(|a| self.bucket_size[a]).fold(f64::INFINITY, f64::min);
        let max_ring = (0..dim).map(|a| self.counts[a]).max().unwrap_or(1);
        let mut best: Option<Location> = None;
        for r in 0..=max_ring {
            if let Some(b) = &best
                && b.distance <= (r as f64 - 1.0) * min_size
            {
                break;
            }
            let range = |a: usize| {
                if a < dim { (b0[a].saturating_sub(r), (b0[a] + r).min(self.counts[a] - 1)) } else { (0, 0) }
            };
            let ((i0, i1), (j0, j1), (k0, k1)) = (range(0), range(1), range(2));
            for k in k0..=k1 {
                for j in j0..=j1 {
                    for i in i0..=i1 {
                        let ring = [i.abs_diff(b0[0]), j.abs_diff(b0[1]), k.abs_diff(b0[2])];
                        if ring.iter().copied().max() != Some(r) {
                            continue;
                        }
                        for &c in self.bucket(self.flat([i, j, k])) {
                            let candidate = self.closest(c, x);
                            if best.is_none_or(|b| candidate.distance < b.distance) {
                                best = Some(candidate);
                            }
                        }
                    }
                }
            }
        }
        best.expect("the grid holds every cell")
    }

    fn bucket(&self, b: usize) -> &[usize] {
        &self.cells[self.offsets[b]..self.offsets[b + 1]]
    }

    fn bucket_of(&self, x: &Vector3<f64>) -> [usize; 3] {
        let mut b = [0; 3];
        for a in 0..self.mesh.dim {
            let t = ((x[a] - self.origin[a]) / self.bucket_size[a]).floor();
            b[a] = if t > 0.0 { (t as usize).min(self.counts[a] - 1) } else { 0 };
        }
        b
    }

    fn flat(&self, b: [usize; 3]) -> usize {
        (b[2] * self.counts[1] + b[1]) * self.counts[0] + b[0]
    }

    /// Barycentrics of `x` in cell `c`.
    fn barycentric(&self, c: usize, x: &Vector3<f64>) -> [f64; 4] {
        let cell = self.mesh.cell(c);
        let local = self.inverse[c] * (x - self.mesh.nodes[cell[0]]);
        let mut l = [0.0; 4];
        for a in 1..=self.mesh.dim {
            l[a] = local[a - 1];
        }
        l[0] = 1.0 - l[1..=self.mesh.dim].iter().sum::<f64>();
        l
    }

    fn inside(&self, c: usize, x: &Vector3<f64>) -> Option<Location> {
        let l = self.barycentric(c, x);
        let inside = l[..=self.mesh.dim].iter().all(|&v| v >= -INSIDE_TOLERANCE);
        inside.then_some(Location { cell: c, barycentric: l, distance: 0.0 })
    }

    /// Closest point of cell `c` to `x`: over the vertex subsets of every proper face (vertices,
    /// edges, in 3D triangles), the orthogonal projection onto the face's affine hull, kept if its
    /// barycentrics are non-negative; the nearest such projection. (Inside points are caught by
    /// [`Self::inside`] first.)
    fn closest(&self, c: usize, x: &Vector3<f64>) -> Location {
        let cell = self.mesh.cell(c);
        let npc = cell.len();
        let mut best = Location { cell: c, barycentric: [0.0; 4], distance: f64::INFINITY };
        if let Some(found) = self.inside(c, x) {
            return found;
        }
        for mask in 1..(1u32 << npc) - 1 {
            let face: Vec<usize> = (0..npc).filter(|&m| mask & (1 << m) != 0).collect();
            let v0 = self.mesh.nodes[cell[face[0]]];
            let s = face.len() - 1;
            let mut mu = DVector::<f64>::zeros(s);
            if s > 0 {
                let edges: Vec<Vector3<f64>> = face[1..].iter().map(|&m| self.mesh.nodes[cell[m]] - v0).collect();
                let gram = DMatrix::from_fn(s, s, |i, j| edges[i].dot(&edges[j]));
                let rhs = DVector::from_fn(s, |i, _| edges[i].dot(&(x - v0)));
                let Some(chol) = gram.cholesky() else { continue };
                mu = chol.solve(&rhs);
            }
            let mu0 = 1.0 - mu.sum();
            if mu0 < 0.0 || mu.iter().any(|&m| m < 0.0) {
                continue;
            }
            let mut l = [0.0; 4];
            l[face[0]] = mu0;
            let mut p = v0 * mu0;
            for (i, &m) in face[1..].iter().enumerate() {
                l[m] = mu[i];
                p += self.mesh.nodes[cell[m]] * mu[i];
            }
            let distance = (x - p).norm();
            if distance < best.distance {
                best = Location { cell: c, barycentric: l, distance };
            }
        }
        best
    }
}

/// The nodal field `nodal` (`components` per node, node-major) interpolated linearly at `x`:
/// `v(x) = v_0 + Σ_{a≥1} λ_a (v_a − v_0)` over the nodes of the cell located by
/// [`CellLocator::locate`] (closest point if `x` is outside; `λ_0 = 1 − Σ_{a≥1} λ_a` is implicit,
/// which keeps a uniform field bit-exact). Returns the values and the location (whose `cell` is a
/// good hint for the next, nearby point). Errors if `nodal` does not hold `components ≥ 1` values
/// per node of the locator's mesh or `x` is not finite.
pub fn interpolate_at(
    locator: &CellLocator,
    nodal: &[f64],
    components: usize,
    x: &Vector3<f64>,
    hint_cell: Option<usize>,
) -> Result<(Vec<f64>, Location), String> {
    let mesh = locator.mesh();
    if components == 0 || nodal.len() != mesh.n_nodes() * components {
        return Err(format!(
            "{} nodal values for {} nodes with {components} components each (expected {}, components ≥ 1)",
            nodal.len(),
            mesh.n_nodes(),
            mesh.n_nodes() * components
        ));
    }
    if !(x.x.is_finite() && x.y.is_finite() && x.z.is_finite()) {
        return Err(format!("cannot interpolate at the non-finite point ({}, {}, {})", x.x, x.y, x.z));
    }
    let location = locator.locate(x, hint_cell);
    let cell = mesh.cell(location.cell);
    let values = (0..components)
        .map(|i| {
            let v0 = nodal[cell[0] * components + i];
            v0 + (1..cell.len()).map(|a| location.barycentric[a] * (nodal[cell[a] * components + i] - v0)).sum::<f64>()
        })
        .collect();
    Ok((values, location))
}
