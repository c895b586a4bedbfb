//! A uniform bucket grid for neighbour queries in the plane: every item (a point or the bounding
//! box of a segment or triangle) is stored in each bucket its box overlaps; a query visits the
//! items of the buckets overlapping the query box (a superset of the items whose boxes overlap it).

use nalgebra::Vector2;

/// Buckets of edge `size` over the box `[lo, hi]`; coordinates outside are clamped to the border
/// buckets (a monotone map, so overlapping boxes still share a bucket).
#[derive(Debug, Clone)]
pub struct Grid {
    lo: Vector2<f64>,
    size: f64,
    nx: usize,
    ny: usize,
    buckets: Vec<Vec<usize>>,
}

impl Grid {
    /// A grid over `[lo, hi]` with buckets of edge at least `size`, enlarged so that there are at
    /// most `4·capacity + 16` buckets (a spacing far below the extent would otherwise allocate
    /// without bound).
    pub fn new(lo: Vector2<f64>, hi: Vector2<f64>, size: f64, capacity: usize) -> Self {
        let extent = (hi - lo).map(|e| e.max(0.0));
        let mut size = if size.is_finite() && size > 0.0 { size } else { extent.max().max(1.0) };
        let max_buckets = (4 * capacity + 16) as f64;
        let count = |s: f64| ((extent.x / s).floor() + 1.0) * ((extent.y / s).floor() + 1.0);
        if count(size) > max_buckets {
            size *= (count(size) / max_buckets).sqrt();
            while count(size) > max_buckets {
                size *= 1.25;
            }
        }
        let nx = (extent.x / size).floor() as usize + 1;
        let ny = (extent.y / size).floor() as usize + 1;
        Self { lo, size, nx, ny, buckets: vec![Vec::new(); nx * ny] }
    }

    fn cell(&self, x: Vector2<f64>) -> (usize, usize) {
        let i = ((x.x - self.lo.x) / self.size).floor().clamp(0.0, (self.nx - 1) as f64) as usize;
        let j = ((x.y - self.lo.y) / self.size).floor().clamp(0.0, (self.ny - 1) as f64) as usize;
        (i, j)
    }

    /// Stores `item` in every bucket overlapping the box `[lo, hi]`.
    pub fn insert_box(&mut self, lo: Vector2<f64>, hi: Vector2<f64>, item: usize) {
        let ((i0, j0), (i1, j1)) = (self.cell(lo), self.cell(hi));
        for j in j0..=j1 {
            for i in i0..=i1 {
                self.buckets[j * self.nx + i].push(item);
            }
        }
    }

    /// Stores `item` at the point `x`.
    pub fn insert_point(&mut self, x: Vector2<f64>, item: usize) {
        let (i, j) = self.cell(x);
        self.buckets[j * self.nx + i].push(item);
    }

    /// Calls `f` for every item stored in a bucket overlapping the box `[lo, hi]` (a box item may
    /// be visited more than once).
    pub fn visit(&self, lo: Vector2<f64>, hi: Vector2<f64>, mut f: impl FnMut(usize)) {
        let ((i0, j0), (i1, j1)) = (self.cell(lo), self.cell(hi));
        for j in j0..=j1 {
            for i in i0..=i1 {
                self.buckets[j * self.nx + i].iter().for_each(|&item| f(item));
            }
        }
    }

    /// Whether the box `[x − r, x + r]` covers every bucket (a query cannot grow further).
    pub fn covers_all(&self, x: Vector2<f64>, r: f64) -> bool {
        let d = Vector2::new(r, r);
        self.cell(x - d) == (0, 0) && self.cell(x + d) == (self.nx - 1, self.ny - 1)
    }
}

/// The bounding box `(lo, hi)` of the points.
pub fn bounding_box(points: impl IntoIterator<Item = Vector2<f64>>) -> (Vector2<f64>, Vector2<f64>) {
    let mut lo = Vector2::repeat(f64::INFINITY);
    let mut hi = Vector2::repeat(f64::NEG_INFINITY);
    for p in points {
        lo = lo.inf(&p);
        hi = hi.sup(&p);
    }
    if lo.x > hi.x {
        return (Vector2::zeros(), Vector2::zeros());
    }
    (lo, hi)
}
