//! Interior spacing: removal of interior nodes closer than `d_min` to another node or to the
//! boundary, and insertion of nodes into cells larger than the target (at the circumcentre, or
//! the centroid when the circumcentre is not admissible), keeping every inserted node at least
//! `d_min` from the others and from the boundary.

use super::geometry::{centroid, circumcentre, segment_distance, signed_area};
use super::grid::{Grid, bounding_box};
use super::locate::CellLocator;
use super::provenance::Work;
use super::triangulate::Cdt;
use nalgebra::Vector2;

/// Passes of interior insertion (each inserts at most one node per too large cell and then
/// retriangulates). Circumcentre insertion shrinks the largest cells geometrically, so a cell
/// that is `s` times too large needs about `log₃ s²` passes: 16 covers `s ≈ 6500`.
const MAX_PASSES: usize = 16;

/// Distances and areas of the interior spacing.
#[derive(Debug, Clone, Copy)]
pub struct InteriorRules {
    /// Target spacing `h` (bucket size of the searches).
    pub spacing: f64,
    /// Smallest admissible distance of an interior node to another node or to the boundary.
    pub min_distance: f64,
    /// Cells with a larger area get a node.
    pub max_area: f64,
}

/// The boundary edges (their end points) in a bucket grid, for distance queries.
struct Segments {
    ends: Vec<(Vector2<f64>, Vector2<f64>)>,
    grid: Grid,
}

impl Segments {
    fn new(work: &Work, edges: &[[usize; 2]], lo: Vector2<f64>, hi: Vector2<f64>, size: f64) -> Self {
        let mut grid = Grid::new(lo, hi, size, edges.len());
        let ends: Vec<_> = edges.iter().map(|&[p, q]| (work.x[p], work.x[q])).collect();
        for (e, &(p, q)) in ends.iter().enumerate() {
            grid.insert_box(p.inf(&q), p.sup(&q), e);
        }
        Self { ends, grid }
    }

    /// Whether a boundary edge passes closer than `d` to `x` (`d = 0`: never).
    fn within(&self, x: Vector2<f64>, d: f64) -> bool {
        let mut near = false;
        let r = Vector2::new(d, d);
        self.grid.visit(x - r, x + r, |e| near |= segment_distance(self.ends[e].0, self.ends[e].1, x) < d);
        near
    }
}

/// Points in a bucket grid, for distance queries.
struct Points {
    x: Vec<Vector2<f64>>,
    grid: Grid,
}

impl Points {
    fn new(lo: Vector2<f64>, hi: Vector2<f64>, size: f64, capacity: usize) -> Self {
        Self { x: Vec::with_capacity(capacity), grid: Grid::new(lo, hi, size, capacity) }
    }

    fn add(&mut self, x: Vector2<f64>) {
        self.grid.insert_point(x, self.x.len());
        self.x.push(x);
    }

    /// Whether a stored point lies closer than `d` to `x` (`d = 0`: never).
    fn within(&self, x: Vector2<f64>, d: f64) -> bool {
        let mut near = false;
        let r = Vector2::new(d, d);
        self.grid.visit(x - r, x + r, |k| near |= (self.x[k] - x).norm() < d);
        near
    }
}

/// Removes the interior nodes (alive, not on the boundary, unprotected) that lie closer than
/// `d_min` to a boundary edge or to a node kept before them. Boundary and protected nodes are
/// kept first, then the other interior nodes in index order (greedy thinning, deterministic).
/// Returns the number removed.
pub fn thin_interior(work: &mut Work, boundary: &[[usize; 2]], rules: &InteriorRules) -> usize {
    let d = rules.min_distance;
    if d <= 0.0 {
        return 0;
    }
    let (lo, hi) = bounding_box(work.alive_nodes().map(|i| work.x[i]));
    let size = rules.spacing.max(d);
    let mut kept = Points::new(lo, hi, size, work.len());
    let fixed = |w: &Work, i: usize| w.on_boundary[i] || w.protected[i];
    for i in work.alive_nodes().filter(|&i| fixed(work, i)) {
        kept.add(work.x[i]);
    }
    let segments = Segments::new(work, boundary, lo, hi, size);
    let candidates: Vec<usize> = work.alive_nodes().filter(|&i| !fixed(work, i)).collect();
    let mut removed = 0;
    for i in candidates {
        let x = work.x[i];
        if segments.within(x, d) || kept.within(x, d) {
            work.alive[i] = false;
            removed += 1;
        } else {
            kept.add(x);
        }
    }
    removed
}

/// Inserts interior nodes until no inside cell has an area above `max_area` or no admissible
/// position is left (at most [`MAX_PASSES`] passes). Per pass the too large cells are visited
/// largest first; a cell's node goes to its circumcentre, or else its centroid, whichever first
/// lies strictly inside the domain and at least `d_min` from every node (also those accepted in
/// this pass) and from the boundary. Inserted nodes interpolate from the old cell containing them
/// ([`CellLocator::weights`]). Returns the number inserted.
pub fn refine_interior(
    work: &mut Work,
    cdt: &mut Cdt,
    boundary: &[[usize; 2]],
    rules: &InteriorRules,
    old: &CellLocator,
) -> Result<usize, String> {
    let d = rules.min_distance;
    let (lo, hi) = bounding_box(work.alive_nodes().map(|i| work.x[i]));
    let size = rules.spacing.max(d);
    let mut nodes = Points::new(lo, hi, size, 2 * work.len());
    for i in work.alive_nodes() {
        nodes.add(work.x[i]);
    }
    let segments = Segments::new(work, boundary, lo, hi, size);
    let mut inserted = 0;
    for _ in 0..MAX_PASSES {
        let mut large: Vec<([usize; 3], f64)> = cdt
            .inside_triangles()
            .into_iter()
            .map(|t| (t, signed_area(work.x[t[0]], work.x[t[1]], work.x[t[2]])))
            .filter(|(_, a)| *a > rules.max_area)
            .collect();
        if large.is_empty() {
            break;
        }
        large.sort_by(|a, b| b.1.total_cmp(&a.1));
        let mut accepted = Vec::new();
        for (t, _) in &large {
            let [a, b, c] = t.map(|n| work.x[n]);
            let admissible = |x: Vector2<f64>| cdt.strictly_inside(x) && !segments.within(x, d) && !nodes.within(x, d);
            let position = circumcentre(a, b, c).filter(|&x| admissible(x)).or_else(|| {
                let x = centroid(a, b, c);
                admissible(x).then_some(x)
            });
            if let Some(x) = position {
                nodes.add(x);
                accepted.push(x);
            }
        }
        if accepted.is_empty() {
            break;
        }
        for x in accepted {
            let i = work.insert(x, old.weights(x));
            if cdt.insert(work, i)?.is_none() {
                inserted += 1;
            }
        }
        cdt.classify(work, boundary)?;
    }
    Ok(inserted)
}
