//! Layer cross-sections for the swept mesh generator ([`super::sweep`]): a closed polygon in the
//! layer's local coordinates `(w, z)` and its triangulation.
//!
//! `w` runs across the layer, positive to the left of the print direction (along the normal
//! `n = e_z × t` of the path tangent `t`); `z` runs up from the layer's bottom, so the section
//! rests on `z = 0` and its top is at `z = height`. Where `w = 0` lies is the caller's choice: it
//! is the path (the nozzle's centre line), e.g. the middle of a symmetric layer.
//!
//! Layers are stacked with shared nodes, so the bottom edge (`z = 0`, the contact with the layer
//! below) and the top edge (`z = height`) must be straight horizontal segments with the same node
//! distribution: the same `w` coordinates on both. A section is checked for this when it is built.
//!
//! Triangulation: [`Section::rectangle`] is structured (the alternating-diagonal split of
//! [`super::rectangle_mesh`]); a general polygon ([`Section::from_polygon`],
//! [`Section::from_csv`]) gets a constrained Delaunay triangulation of its boundary points with
//! Ruppert–Chew refinement (the `spade` crate): interior points are inserted until every triangle
//! has a smallest angle of at least 25° and an area of at most `√3/4 ℓ²`, with `ℓ` the median
//! boundary edge length, while the boundary edges are never split (so the bottom and top node
//! distributions stay as given). Triangles touching the boundary can stay below 25° where the
//! boundary spacing is uneven; a section whose smallest angle is below 10° is rejected.
//!
//! CSV format: two columns `w,z` (comma, semicolon or blank separated), one point a line, in
//! boundary order (clockwise or counter-clockwise; stored counter-clockwise), with an optional
//! header line and `#` comment lines; a last point repeating the first is dropped.
//! `examples/sections/oval.csv` is the documented oval layer (flat contact width `c = 0.6 w` at
//! the bottom and the top, half-elliptic sides reaching the full width `w` at mid-height); a 3D
//! deposition run writes its simulated layer in this format (`layers/sweep_section.csv`,
//! `output/layers/sweep_section.rs`).

use super::rectangle_mesh;
use spade::{AngleLimit, ConstrainedDelaunayTriangulation, Point2, RefinementParameters, Triangulation};
use std::collections::{HashMap, HashSet};
use std::path::Path;

/// Smallest triangle angle asked of the Delaunay refinement (degrees; Ruppert's algorithm
/// terminates for limits up to about 30°).
const REFINEMENT_ANGLE_DEG: f64 = 25.0;
/// Smallest triangle angle a section may keep (degrees); below it the boundary sampling is too
/// uneven for the refinement, which never splits boundary edges.
const MIN_ANGLE_DEG: f64 = 10.0;
/// Relative tolerance (of the section size) for points on the bottom (`z = 0`) and top
/// (`z = height`) edges and for matching their `w` coordinates.
const EDGE_TOLERANCE: f64 = 1e-9;

/// A triangulated layer cross-section in local coordinates `(w, z)` (see the module docs).
#[derive(Debug, Clone)]
pub struct Section {
    points: Vec<[f64; 2]>,
    triangles: Vec<[usize; 3]>,
    boundary: Vec<usize>,
    bottom: Vec<usize>,
    top: Vec<usize>,
    height: f64,
}

impl Section {
    /// The idealized rectangular layer `w ∈ [-width/2, width/2]`, `z ∈ [0, height]`, split into
    /// `divisions_w × divisions_z` squares of two triangles each (alternating diagonals).
    pub fn rectangle(width: f64, height: f64, divisions_w: usize, divisions_z: usize) -> Result<Section, String> {
        if !(width > 0.0 && width.is_finite() && height > 0.0 && height.is_finite()) {
            return Err(format!(
                "a rectangular section needs a positive, finite width and height, got {width} × {height}"
            ));
        }
        if divisions_w == 0 || divisions_z == 0 {
            return Err(format!(
                "a rectangular section needs at least one division across and up, got {divisions_w} × {divisions_z}"
            ));
        }
        let grid = rectangle_mesh([-0.5 * width, 0.0], [width, height], [divisions_w, divisions_z]);
        let id = |i: usize, j: usize| j * (divisions_w + 1) + i;
        let points: Vec<[f64; 2]> = grid.nodes.iter().map(|x| [x.x, x.y]).collect();
        let triangles = grid.cells.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        let mut boundary: Vec<usize> = (0..=divisions_w).map(|i| id(i, 0)).collect();
        boundary.extend((1..=divisions_z).map(|j| id(divisions_w, j)));
        boundary.extend((0..divisions_w).rev().map(|i| id(i, divisions_z)));
        boundary.extend((1..divisions_z).rev().map(|j| id(0, j)));
        let bottom = (0..=divisions_w).map(|i| id(i, 0)).collect();
        let top = (0..=divisions_w).map(|i| id(i, divisions_z)).collect();
        let section = Section { points, triangles, boundary, bottom, top, height };
        section.check_triangles()?;
        Ok(section)
    }

    /// A section from the boundary polygon `polygon` (points `[w, z]` in boundary order, either
    /// orientation; a last point equal to the first is dropped). Errors name the vertex index.
    pub fn from_polygon(polygon: &[[f64; 2]]) -> Result<Section, String> {
        let labels = (0..polygon.len()).map(|i| format!("vertex {i}")).collect();
        Section::from_labelled(polygon.to_vec(), labels)
    }

    /// A section from a CSV file (format in the module docs). Errors name the file and line.
    pub fn from_csv(path: impl AsRef<Path>) -> Result<Section, String> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read section {}: {e}", path.display()))?;
        Section::parse_csv(&text, &path.display().to_string())
    }

    /// A section from CSV text; `source` (e.g. the file name) prefixes the line numbers in errors.
    pub fn parse_csv(text: &str, source: &str) -> Result<Section, String> {
        let mut points = Vec::new();
        let mut labels = Vec::new();
        let mut header_allowed = true;
        for (k, line) in text.lines().enumerate() {
            let label = format!("{source}:{}", k + 1);
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = line.split([',', ';', ' ', '\t']).filter(|f| !f.is_empty()).collect();
            let numbers: Result<Vec<f64>, _> = fields.iter().map(|f| f.parse::<f64>()).collect();
            match numbers {
                Ok(v) if v.len() == 2 => {
                    points.push([v[0], v[1]]);
                    labels.push(label);
                }
                Err(_) if header_allowed && fields.len() == 2 => {}
                _ => return Err(format!("{label}: expected two numbers `w,z`, got `{line}`")),
            }
            header_allowed = false;
        }
        Section::from_labelled(points, labels).map_err(|e| format!("section {source}: {e}"))
    }

    /// All points `[w, z]`: the boundary points first (counter-clockwise), then interior points.
    pub fn points(&self) -> &[[f64; 2]] {
        &self.points
    }

    /// Triangles (indices into [`Section::points`]), counter-clockwise in the `(w, z)` plane.
    pub fn triangles(&self) -> &[[usize; 3]] {
        &self.triangles
    }

    /// The boundary polygon, counter-clockwise (indices into [`Section::points`]).
    pub fn boundary(&self) -> &[usize] {
        &self.boundary
    }

    /// Points of the bottom edge (`z = 0`), by increasing `w`.
    pub fn bottom(&self) -> &[usize] {
        &self.bottom
    }

    /// Points of the top edge (`z = height`), by increasing `w`: `top()[i]` is straight above
    /// `bottom()[i]`.
    pub fn top(&self) -> &[usize] {
        &self.top
    }

    /// Height of the section (= the layer height).
    pub fn height(&self) -> f64 {
        self.height
    }

    /// Smallest and largest `w` of the section.
    pub fn w_range(&self) -> [f64; 2] {
        self.points.iter().fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], p| [lo.min(p[0]), hi.max(p[0])])
    }

    /// Area `A = Σ` of the triangle areas.
    pub fn area(&self) -> f64 {
        self.triangles.iter().map(|t| self.triangle_area(t)).sum()
    }

    /// Centroid offset `w̄ = (1/A) ∫ w dA` (the distance of the section's centroid to the path, to
    /// the left; Pappus: a swept volume is `A` times the length of the centroid's path).
    pub fn centroid_w(&self) -> f64 {
        let moment: f64 = self
            .triangles
            .iter()
            .map(|t| self.triangle_area(t) * t.iter().map(|&i| self.points[i][0]).sum::<f64>() / 3.0)
            .sum();
        moment / self.area()
    }

    /// Smallest interior angle of the triangles, in degrees.
    pub fn min_angle_degrees(&self) -> f64 {
        self.triangles.iter().map(|t| self.triangle_min_angle(t)).fold(180.0, f64::min)
    }

    fn triangle_area(&self, t: &[usize; 3]) -> f64 {
        let [a, b, c] = t.map(|i| self.points[i]);
        0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
    }

    /// Smallest angle of a triangle: `min_a atan2(|e1 × e2|, e1 · e2)` over its corners (degrees).
    fn triangle_min_angle(&self, t: &[usize; 3]) -> f64 {
        (0..3)
            .map(|k| {
                let [a, b, c] = [t[k], t[(k + 1) % 3], t[(k + 2) % 3]].map(|i| self.points[i]);
                let (e1, e2) = ([b[0] - a[0], b[1] - a[1]], [c[0] - a[0], c[1] - a[1]]);
                (e1[0] * e2[1] - e1[1] * e2[0]).abs().atan2(e1[0] * e2[0] + e1[1] * e2[1]).to_degrees()
            })
            .fold(180.0, f64::min)
    }

    /// Every triangle counter-clockwise with its smallest angle at least [`MIN_ANGLE_DEG`].
    fn check_triangles(&self) -> Result<(), String> {
        for t in &self.triangles {
            let area = self.triangle_area(t);
            let angle = self.triangle_min_angle(t);
            if area.is_nan() || area <= 0.0 || angle < MIN_ANGLE_DEG {
                let c = t.map(|i| self.points[i]);
                return Err(format!(
                    "the section's triangle {c:?} has a smallest angle of {angle:.2}° (area {area:e}); at least \
                     {MIN_ANGLE_DEG}° is needed: space the boundary points more evenly"
                ));
            }
        }
        Ok(())
    }

    /// Validates the polygon (`labels[i]` names point `i` in errors), orients it counter-clockwise,
    /// finds and matches its bottom and top edges, and triangulates it.
    fn from_labelled(mut points: Vec<[f64; 2]>, mut labels: Vec<String>) -> Result<Section, String> {
        if points.len() > 1 && points.first() == points.last() {
            points.pop();
            labels.pop();
        }
        if points.len() < 3 {
            return Err(format!("a section polygon needs at least 3 points, got {}", points.len()));
        }
        if let Some(i) = points.iter().position(|p| !(p[0].is_finite() && p[1].is_finite())) {
            return Err(format!("{}: the point ({}, {}) is not finite", labels[i], points[i][0], points[i][1]));
        }
        let n = points.len();
        if let Some(i) = (0..n).find(|&i| points[i] == points[(i + n - 1) % n]) {
            return Err(format!("{}: the point {:?} repeats the previous one", labels[i], points[i]));
        }
        let signed_area = shoelace(&points);
        if signed_area == 0.0 {
            return Err("the section polygon has zero area".into());
        }
        if signed_area < 0.0 {
            points.reverse();
            labels.reverse();
        }
        check_simple(&points, &labels)?;
        let ContactEdges { bottom, top, height } = contact_edges(&mut points, &labels)?;
        let Triangulated { points, triangles } = triangulate(&points)?;
        let section = Section { points, triangles, boundary: (0..n).collect(), bottom, top, height };
        let area = section.area();
        if ((area - signed_area.abs()) / signed_area.abs()).abs() > 1e-9 {
            return Err(format!(
                "internal error: the triangulation covers an area of {area:e}, the polygon {:e}",
                signed_area.abs()
            ));
        }
        section.check_triangles()?;
        Ok(section)
    }
}

/// Signed polygon area `½ Σ (w_i z_{i+1} − w_{i+1} z_i)` (positive counter-clockwise).
fn shoelace(points: &[[f64; 2]]) -> f64 {
    let n = points.len();
    0.5 * (0..n).map(|i| points[i][0] * points[(i + 1) % n][1] - points[(i + 1) % n][0] * points[i][1]).sum::<f64>()
}

/// `(b − a) × (c − a)`: positive if `a, b, c` turn counter-clockwise.
fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Whether `p`, known to be collinear with segment `ab`, lies within its bounding box.
fn within(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> bool {
    p[0] >= a[0].min(b[0]) && p[0] <= a[0].max(b[0]) && p[1] >= a[1].min(b[1]) && p[1] <= a[1].max(b[1])
}

/// Whether the closed segments `pq` and `rs` share a point (crossing or touching).
fn segments_meet(p: [f64; 2], q: [f64; 2], r: [f64; 2], s: [f64; 2]) -> bool {
    let (d1, d2, d3, d4) = (orient(r, s, p), orient(r, s, q), orient(p, q, r), orient(p, q, s));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)) {
        return true;
    }
    (d1 == 0.0 && within(r, s, p))
        || (d2 == 0.0 && within(r, s, q))
        || (d3 == 0.0 && within(p, q, r))
        || (d4 == 0.0 && within(p, q, s))
}

/// Rejects a polygon whose edges cross or touch (other than neighbours at their common vertex)
/// or that folds back on itself at a vertex. `O(n²)` pair test.
fn check_simple(points: &[[f64; 2]], labels: &[String]) -> Result<(), String> {
    let n = points.len();
    let edge = |i: usize| (points[i], points[(i + 1) % n]);
    let name = |i: usize| format!("{}–{}", labels[i], labels[(i + 1) % n]);
    for i in 0..n {
        let (a, b) = edge(i);
        let c = points[(i + 2) % n];
        if orient(a, b, c) == 0.0 && (c[0] - b[0]) * (a[0] - b[0]) + (c[1] - b[1]) * (a[1] - b[1]) > 0.0 {
            return Err(format!("the section polygon folds back on itself at {}", labels[(i + 1) % n]));
        }
        for j in i + 2..n {
            if (j + 1) % n == i {
                continue;
            }
            let (p, q) = edge(j);
            if segments_meet(a, b, p, q) {
                return Err(format!("the section polygon intersects itself: edge {} meets edge {}", name(i), name(j)));
            }
        }
    }
    Ok(())
}

/// One contiguous run (in cyclic order) of the points for which `on` holds: its indices in order.
fn single_run(on: &[bool], labels: &[String], what: &str) -> Result<Vec<usize>, String> {
    let n = on.len();
    let starts: Vec<usize> = (0..n).filter(|&i| on[i] && !on[(i + n - 1) % n]).collect();
    if starts.len() != 1 {
        let stray = starts.get(1).map_or("", |&i| labels[i].as_str());
        return Err(format!(
            "the section touches {what} in several places (again at {stray}): {what} must be one straight segment"
        ));
    }
    let run: Vec<usize> = (0..n).map(|k| (starts[0] + k) % n).take_while(|&i| on[i]).collect();
    if run.len() < 2 {
        return Err(format!(
            "the section touches {what} in a single point ({}): it must be a horizontal edge of positive width \
             (the contact between stacked layers)",
            labels[run[0]]
        ));
    }
    Ok(run)
}

/// The bottom and top edges of a section polygon, each sorted by `w`, and its height.
struct ContactEdges {
    bottom: Vec<usize>,
    top: Vec<usize>,
    height: f64,
}

/// Finds the bottom edge (`z = 0`, run left to right in counter-clockwise order) and the top edge
/// (`z = max z`, right to left), checks that they carry the same `w` coordinates and snaps them
/// onto `z = 0`, `z = height` and common `w`.
fn contact_edges(points: &mut [[f64; 2]], labels: &[String]) -> Result<ContactEdges, String> {
    let (mut w_lo, mut w_hi, mut z_hi) = (f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
    let mut lowest = 0;
    for (i, p) in points.iter().enumerate() {
        (w_lo, w_hi, z_hi) = (w_lo.min(p[0]), w_hi.max(p[0]), z_hi.max(p[1]));
        if p[1] < points[lowest][1] {
            lowest = i;
        }
    }
    let tol = EDGE_TOLERANCE * (w_hi - w_lo).max(z_hi - points[lowest][1]);
    if points[lowest][1].abs() > tol {
        return Err(format!(
            "the section must rest on z = 0 (its bottom edge is the contact with the layer below), but its lowest \
             point is at z = {} ({})",
            points[lowest][1], labels[lowest]
        ));
    }
    let height = z_hi;
    let on_bottom: Vec<bool> = points.iter().map(|p| p[1].abs() <= tol).collect();
    let on_top: Vec<bool> = points.iter().map(|p| (p[1] - height).abs() <= tol).collect();
    let bottom = single_run(&on_bottom, labels, "the bottom z = 0")?;
    let mut top = single_run(&on_top, labels, &format!("the top z = {height}"))?;
    for pair in bottom.windows(2) {
        if points[pair[1]][0] <= points[pair[0]][0] {
            return Err(format!("the bottom edge goes back at {}", labels[pair[1]]));
        }
    }
    top.reverse();
    let w_of = |run: &[usize]| run.iter().map(|&i| points[i][0]).collect::<Vec<f64>>();
    let (w_bottom, w_top) = (w_of(&bottom), w_of(&top));
    if w_bottom.len() != w_top.len() || w_bottom.iter().zip(&w_top).any(|(a, b)| (a - b).abs() > tol) {
        return Err(format!(
            "the bottom edge (z = 0) has points at w = {w_bottom:?} but the top edge (z = {height}) at w = {w_top:?}: \
             stacked layers share these nodes, so both edges need the same points"
        ));
    }
    for (&b, &t) in bottom.iter().zip(&top) {
        points[b][1] = 0.0;
        points[t] = [points[b][0], height];
    }
    Ok(ContactEdges { bottom, top, height })
}

/// Points (the polygon's first, in order, then the inserted interior points) and counter-clockwise
/// triangles of a triangulated polygon.
struct Triangulated {
    points: Vec<[f64; 2]>,
    triangles: Vec<[usize; 3]>,
}

/// Constrained Delaunay triangulation of a simple counter-clockwise polygon with Ruppert–Chew
/// refinement that never splits the boundary (module docs).
fn triangulate(polygon: &[[f64; 2]]) -> Result<Triangulated, String> {
    let n = polygon.len();
    let mut cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::new();
    let mut handles = Vec::with_capacity(n);
    for p in polygon {
        let h = cdt.insert(Point2::new(p[0], p[1])).map_err(|e| format!("cannot triangulate the point {p:?}: {e}"))?;
        if h.index() != handles.len() {
            return Err(format!("the point {p:?} coincides with an earlier point of the section"));
        }
        handles.push(h);
    }
    for i in 0..n {
        let (a, b) = (handles[i], handles[(i + 1) % n]);
        if !cdt.can_add_constraint(a, b) {
            return Err(format!("the section edge {:?}–{:?} crosses another edge", polygon[i], polygon[(i + 1) % n]));
        }
        cdt.add_constraint(a, b);
    }
    let mut lengths: Vec<f64> = (0..n)
        .map(|i| (polygon[(i + 1) % n][0] - polygon[i][0]).hypot(polygon[(i + 1) % n][1] - polygon[i][1]))
        .collect();
    lengths.sort_by(f64::total_cmp);
    let spacing = lengths[n / 2];
    let max_area = 3f64.sqrt() / 4.0 * spacing * spacing;
    let expected = (shoelace(polygon) / max_area).ceil() as usize;
    let params = RefinementParameters::<f64>::new()
        .exclude_outer_faces(true)
        .keep_constraint_edges()
        .with_angle_limit(AngleLimit::from_deg(REFINEMENT_ANGLE_DEG))
        .with_max_allowed_area(max_area)
        .with_max_additional_vertices(10 * (n + expected));
    let result = cdt.refine(params);
    if !result.refinement_complete {
        return Err(format!(
            "the refinement of the section did not finish within {} added points: space the boundary points more evenly",
            10 * (n + expected)
        ));
    }
    let excluded: HashSet<_> = result.excluded_faces.into_iter().collect();
    let mut renumber: HashMap<usize, usize> = (0..n).map(|i| (i, i)).collect();
    let mut points = polygon.to_vec();
    let mut triangles = Vec::new();
    for face in cdt.inner_faces().filter(|f| !excluded.contains(&f.fix())) {
        let t = face.vertices().map(|v| {
            *renumber.entry(v.fix().index()).or_insert_with(|| {
                let p = v.position();
                points.push([p.x, p.y]);
                points.len() - 1
            })
        });
        triangles.push(if orient(points[t[0]], points[t[1]], points[t[2]]) < 0.0 { [t[0], t[2], t[1]] } else { t });
    }
    check_boundary_kept(n, &triangles)?;
    Ok(Triangulated { points, triangles })
}

/// The triangulation's boundary edges (used by one triangle) are exactly the polygon's edges
/// `(i, i+1)`, each once and counter-clockwise: no boundary edge was split, none is missing.
fn check_boundary_kept(n: usize, triangles: &[[usize; 3]]) -> Result<(), String> {
    let mut uses: HashMap<[usize; 2], usize> = HashMap::new();
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *uses.entry([a.min(b), a.max(b)]).or_default() += 1;
        }
    }
    let boundary: Vec<[usize; 2]> = uses.iter().filter(|(_, c)| **c == 1).map(|(e, _)| *e).collect();
    let polygon_edge = |e: &[usize; 2]| e[1] < n && (e[0] + 1 == e[1] || (e[0] == 0 && e[1] == n - 1));
    if boundary.len() != n || !boundary.iter().all(polygon_edge) || uses.values().any(|&c| c > 2) {
        return Err("internal error: the section triangulation does not keep the polygon's edges".into());
    }
    Ok(())
}
