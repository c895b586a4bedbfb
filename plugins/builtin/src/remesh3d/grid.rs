//! A uniform bucket grid of points in space for neighbour queries: a query visits the points of
//! the buckets overlapping the query box (a superset of the points inside it).

use nalgebra::Vector3;

/// Buckets of edge `size` over the bounding box of the points; coordinates outside are clamped
/// to the border buckets.
#[derive(Debug, Clone)]
pub struct PointGrid {
    lo: Vector3<f64>,
    size: f64,
    n: [usize; 3],
    buckets: Vec<Vec<usize>>,
}

impl PointGrid {
    /// An empty grid over `[lo, hi]` with buckets of edge at least `size`, enlarged so that there
    /// are at most `2·capacity + 8` buckets (a size far below the extent would otherwise allocate
    /// without bound).
    pub fn new(lo: Vector3<f64>, hi: Vector3<f64>, size: f64, capacity: usize) -> Self {
        let extent = (hi - lo).map(|e| e.max(0.0));
        let mut size = if size.is_finite() && size > 0.0 { size } else { extent.max().max(1.0) };
        let count = |s: f64| extent.iter().map(|e| (e / s).floor() + 1.0).product::<f64>();
        while count(size) > (2 * capacity + 8) as f64 {
            size *= 1.25;
        }
        let n = [0, 1, 2].map(|a| (extent[a] / size).floor() as usize + 1);
        Self { lo, size, n, buckets: vec![Vec::new(); n[0] * n[1] * n[2]] }
    }

    fn bucket(&self, x: Vector3<f64>) -> [usize; 3] {
        [0, 1, 2].map(|a| ((x[a] - self.lo[a]) / self.size).floor().clamp(0.0, (self.n[a] - 1) as f64) as usize)
    }

    /// Stores `item` at the point `x`.
    pub fn insert(&mut self, x: Vector3<f64>, item: usize) {
        let [i, j, k] = self.bucket(x);
        self.buckets[(k * self.n[1] + j) * self.n[0] + i].push(item);
    }

    /// Calls `f` for every item stored in a bucket overlapping the cube `[x − r, x + r]`.
    pub fn visit(&self, x: Vector3<f64>, r: f64, mut f: impl FnMut(usize)) {
        let d = Vector3::repeat(r);
        let (a, b) = (self.bucket(x - d), self.bucket(x + d));
        for k in a[2]..=b[2] {
            for j in a[1]..=b[1] {
                for i in a[0]..=b[0] {
                    self.buckets[(k * self.n[1] + j) * self.n[0] + i].iter().for_each(|&item| f(item));
                }
            }
        }
    }

    /// Whether the cube `[x − r, x + r]` covers every bucket (a query cannot grow further).
    pub fn covers_all(&self, x: Vector3<f64>, r: f64) -> bool {
        let d = Vector3::repeat(r);
        self.bucket(x - d) == [0; 3] && self.bucket(x + d) == self.n.map(|n| n - 1)
    }
}

/// The bounding box `(lo, hi)` of the points (both zero when there are none).
pub fn bounding_box(points: impl IntoIterator<Item = Vector3<f64>>) -> (Vector3<f64>, Vector3<f64>) {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for p in points {
        lo = lo.inf(&p);
        hi = hi.sup(&p);
    }
    if lo.x > hi.x { (Vector3::zeros(), Vector3::zeros()) } else { (lo, hi) }
}
