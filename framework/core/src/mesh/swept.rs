//! Swept layer meshes for structural-scale runs (element activation): a layer cross-section
//! ([`Section`]) swept along the nozzle path, layer after layer, into one conforming mesh whose
//! cells know their layer, their path coordinate and the time the nozzle passes them.
//!
//! # Input
//! The path arrives sampled: one [`SweepLayer`] per layer, each a list of [`SweepStation`]s. A
//! station's `position` is the centre of the bottom edge of the layer's cross-section (`w = 0`,
//! `z = 0` of the section), so the layer rests on `z = position.z`; `arc_length` and `time` are
//! the nozzle's path coordinate and clock there (non-decreasing times, increasing arc lengths,
//! each layer starting no earlier than the previous one ends). Stacked layers share nodes, so
//! every layer must be sampled at layer 0's plan positions `(x, y)` (same count, same `closed`
//! flag), lie in a horizontal plane, and rest on the top of the layer below: `z_k = z_0 + k·h` to
//! `1e-9·h`. A layer may visit the positions in layer 0's order or backwards (printing back and
//! forth), and a closed layer may start at any of them (a staggered seam). A layer that runs
//! against the one below mirrors the section in the plan (`w` is to the left of the print
//! direction), so it needs the bottom and top edge points to be symmetric about `w = 0`.
//!
//! # Geometry (mitered rings)
//! The section is placed at every station in a vertical plane ("ring"): the section point
//! `(w, z)` goes to `P_i + w·m_i + z·e_z` (`− w·m_i` on a layer running against layer 0). The ring frame is recomputed from the station
//! positions; the given tangents are only checked to be horizontal unit vectors pointing along
//! the path. With the chord directions `d_j = (P_{j+1} − P_j)/ℓ_j` and their left normals
//! `n_j = e_z × d_j`, the offset vector is `m = n_j` at an open end and the miter
//! `m_i = (n_a + n_b)/(1 + n_a·n_b)` at an interior station (or any station of a closed loop)
//! between the incoming `a` and outgoing `b` chords: `m_i·n_a = m_i·n_b = 1`, so the ring lies in
//! the bisector plane and the wall keeps its width across a corner, as a mitered polyline wall.
//! Every section point then moves parallel to `d_j` from ring `j` to ring `j+1`, over the length
//! `ℓ_j + w (m_{j+1} − m_j)·d_j`; the generator errors if that is not positive for the extreme
//! plan offsets of the section (the path turns too sharply for the wall's width there, e.g. a corner
//! radius below the distance from the path to the inner face). Because the lateral edges are
//! parallel, each swept triangle is an exact truncated prism: the mesh volume is that of the
//! mitered polygonal wall, `Σ_j A (ℓ_j + w̄ Δκ_j)` (`w̄` the section's centroid offset, `A` its
//! area), i.e. `A` times the length of the polygon traced by the centroid (Pappus), and exactly
//! `A·L` on a straight path.
//!
//! # Tetrahedra
//! Between consecutive rings each section triangle sweeps into a prism, split into three
//! tetrahedra by the rule of Dompierre et al. (1999, "How to subdivide pyramids, prisms and
//! hexahedra into tetrahedra"): each quadrilateral face is cut along the diagonal through its
//! vertex of smallest global node index. Neighbouring prisms (in the section, along the path and
//! across layers, where the top quads of layer `k−1` are the bottom quads of layer `k`) therefore
//! cut their shared faces alike, and the three diagonals never form a cycle, so the split exists.
//! Every tetrahedron is made positive by swapping two nodes when needed, and the mesh is checked
//! with [`Mesh::validate`]. A closed layer reuses its first ring at the seam.
//!
//! # Output
//! One block [`WALL_BLOCK`] (the layer of a cell is in [`SweptMesh::cell_layer`]). Facet sets:
//! `bed` (bottom faces of layer 0), `top` (top faces of the last layer), `start` and `end` (the
//! end faces of an open path, at layer 0's first and last station) and `surface` (every other
//! boundary face); they are disjoint and together the whole boundary. Node set `bed`. Cells are
//! numbered layer by layer in print order. A cell's path coordinate and activation time
//! interpolate its layer's station arc lengths and times linearly at the projection of its
//! centroid `c` onto its chord from station `i` to `i+1`:
//! `λ = clamp((c − P_i)·(P_{i+1} − P_i) / ℓ², 0, 1)`, `s = s_i + λ (s_{i+1} − s_i)`, likewise `t`.
//!
//! 2D counterparts: [`stack_sections_2d`] (plane-strain cross-section of a straight wall, the
//! sections stacked in the `(x = w, y = z)` plane) and [`straight_wall_2d_longitudinal`] (the
//! longitudinal section of a straight wall, `x` along the path).

use super::{FacetSet, Mesh, Section, boundary::boundary_facets, rectangle_mesh};
use crate::fem::simplex::signed_measure;
use nalgebra::Vector3;
use std::collections::BTreeMap;

/// Name of the single block of a swept mesh.
pub const WALL_BLOCK: &str = "wall";
/// Relative tolerance (of the layer height, or of the plan size) for station positions.
const POSITION_TOLERANCE: f64 = 1e-9;
/// Tolerance on the length of a station tangent (it must be a unit vector).
const TANGENT_TOLERANCE: f64 = 1e-6;

/// One sampled point of the nozzle path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepStation {
    /// Nozzle position = centre of the bottom edge of the layer's cross-section (`w = 0`, `z = 0`).
    pub position: Vector3<f64>,
    /// Unit horizontal path tangent (print direction); only checked, the ring frame is mitered
    /// from the positions (module docs).
    pub tangent: Vector3<f64>,
    /// Time the nozzle passes the station.
    pub time: f64,
    /// Path coordinate (arc length along the layer) of the station.
    pub arc_length: f64,
}

/// The stations of one layer, in print order.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepLayer {
    /// At least 2 stations (4 for a closed layer, whose last station repeats the first position).
    pub stations: Vec<SweepStation>,
    /// Whether the layer is a closed loop: the last station then coincides with the first and
    /// the mesh closes up on the first ring of nodes.
    pub closed: bool,
}

/// A swept mesh with its per-cell activation data.
#[derive(Debug, Clone)]
pub struct SweptMesh {
    /// The mesh: one block [`WALL_BLOCK`], the facet and node sets of the module docs.
    pub mesh: Mesh,
    /// Layer of every cell (0 = on the bed).
    pub cell_layer: Vec<usize>,
    /// Arc length of the cell centroid along its layer's path.
    pub cell_path_coordinate: Vec<f64>,
    /// Time the nozzle passes the cell centroid (station times interpolated at its arc length).
    pub cell_activation_time: Vec<f64>,
    /// Lowest layer every node belongs to.
    pub node_layer: Vec<usize>,
}

/// Plan geometry shared by all layers (taken from layer 0): chords and mitered offset vectors.
struct Plan {
    /// Station positions of layer 0.
    positions: Vec<Vector3<f64>>,
    /// Unit chord directions `d_j`, one per segment.
    directions: Vec<Vector3<f64>>,
    /// Chord lengths `ℓ_j`.
    lengths: Vec<f64>,
    /// Offset vector `m_r` of every ring (a closed layer has one ring fewer than stations).
    miters: Vec<Vector3<f64>>,
    closed: bool,
    /// Distance below which two plan positions are the same point.
    tolerance: f64,
}

impl Plan {
    fn n_segments(&self) -> usize {
        self.directions.len()
    }

    fn n_rings(&self) -> usize {
        self.miters.len()
    }

    /// Ring at the end of segment `j` (the first ring again at the seam of a closed layer).
    fn ring_after(&self, j: usize) -> usize {
        (j + 1) % self.n_rings()
    }
}

/// Where a layer's stations lie on the plan.
struct LayerRings {
    /// Ring of every station.
    rings: Vec<usize>,
    /// Whether the layer runs against layer 0; its section is then mirrored in the plan
    /// (`w ↦ −w`, since `w` is measured to the left of the print direction).
    reversed: bool,
}

/// Left normal `n = e_z × d` of a horizontal direction.
fn left_normal(d: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(-d.y, d.x, 0.0)
}

/// Checks one layer's stations: finite, in a horizontal plane, horizontal unit tangents, strictly
/// increasing arc length, non-decreasing time.
fn check_stations(k: usize, layer: &SweepLayer, height: f64) -> Result<(), String> {
    let s = &layer.stations;
    let min_stations = if layer.closed { 4 } else { 2 };
    if s.len() < min_stations {
        let kind = if layer.closed { "closed" } else { "open" };
        return Err(format!("layer {k}: an {kind} layer needs at least {min_stations} stations, got {}", s.len()));
    }
    for (i, st) in s.iter().enumerate() {
        let finite = st.position.iter().chain(st.tangent.iter()).all(|v| v.is_finite())
            && st.time.is_finite()
            && st.arc_length.is_finite();
        if !finite {
            return Err(format!("layer {k}, station {i}: non-finite position, tangent, time or arc length"));
        }
        if (st.position.z - s[0].position.z).abs() > POSITION_TOLERANCE * height {
            return Err(format!(
                "layer {k}, station {i}: z = {} but the layer starts at z = {}: a layer must be horizontal",
                st.position.z, s[0].position.z
            ));
        }
        if st.tangent.z.abs() > TANGENT_TOLERANCE || (st.tangent.norm() - 1.0).abs() > TANGENT_TOLERANCE {
            return Err(format!(
                "layer {k}, station {i}: the tangent {:?} is not a horizontal unit vector",
                st.tangent
            ));
        }
        if i > 0 {
            if st.arc_length <= s[i - 1].arc_length {
                return Err(format!(
                    "layer {k}, station {i}: the arc length {} does not increase (previous {})",
                    st.arc_length,
                    s[i - 1].arc_length
                ));
            }
            if st.time < s[i - 1].time {
                return Err(format!(
                    "layer {k}, station {i}: the time {} is before the previous station's {}",
                    st.time,
                    s[i - 1].time
                ));
            }
        }
    }
    Ok(())
}

/// Checks every layer's stations, the stacking (same station count and closedness, `z_k = z_0 +
/// k h`, layer `k` not starting before layer `k − 1` ends) and builds the plan from layer 0.
fn build_plan(layers: &[SweepLayer], height: f64) -> Result<Plan, String> {
    let first = layers.first().ok_or("a swept mesh needs at least one layer")?;
    for (k, layer) in layers.iter().enumerate() {
        check_stations(k, layer, height)?;
    }
    let positions: Vec<Vector3<f64>> = first.stations.iter().map(|s| s.position).collect();
    let n = positions.len();
    let (lo, hi) = positions.iter().fold((positions[0], positions[0]), |(lo, hi), p| (lo.inf(p), hi.sup(p)));
    let tolerance = POSITION_TOLERANCE * (hi - lo).norm().max(height);
    let z0 = positions[0].z;
    for (k, layer) in layers.iter().enumerate().skip(1) {
        if layer.stations.len() != n || layer.closed != first.closed {
            return Err(format!(
                "layer {k} has {} stations (closed: {}) but layer 0 has {n} (closed: {}): stacked layers share nodes, so \
                 every layer must be sampled at the same plan positions",
                layer.stations.len(),
                layer.closed,
                first.closed
            ));
        }
        let z_expected = z0 + k as f64 * height;
        let z = layer.stations[0].position.z;
        if (z - z_expected).abs() > POSITION_TOLERANCE * height {
            return Err(format!(
                "layer {k} rests on z = {z}, but the top of layer {} is at z = {z_expected} (layer height {height})",
                k - 1
            ));
        }
        let (prev_end, start) = (layers[k - 1].stations[n - 1].time, layer.stations[0].time);
        if start < prev_end {
            return Err(format!("layer {k} starts at t = {start}, before layer {} ends (t = {prev_end})", k - 1));
        }
    }
    let closed = first.closed;
    if closed && (positions[n - 1] - positions[0]).norm() > tolerance {
        return Err(format!(
            "layer 0 is closed but its last station {:?} differs from its first {:?}",
            positions[n - 1],
            positions[0]
        ));
    }
    let mut directions = Vec::with_capacity(n - 1);
    let mut lengths = Vec::with_capacity(n - 1);
    for j in 0..n - 1 {
        let chord = positions[j + 1] - positions[j];
        let length = chord.norm();
        if length <= tolerance {
            return Err(format!("layer 0: stations {j} and {} coincide at {:?}", j + 1, positions[j]));
        }
        directions.push(chord / length);
        lengths.push(length);
    }
    let n_rings = if closed { n - 1 } else { n };
    let mut miters = Vec::with_capacity(n_rings);
    for r in 0..n_rings {
        let incoming = if r > 0 {
            r - 1
        } else if closed {
            n - 2
        } else {
            0
        };
        let outgoing = if r < n - 1 { r } else { n - 2 };
        let (na, nb) = (left_normal(&directions[incoming]), left_normal(&directions[outgoing]));
        let cos_turn = na.dot(&nb);
        if cos_turn <= -1.0 + 1e-12 {
            return Err(format!("layer 0, station {r}: the path reverses its direction"));
        }
        // At an open end incoming = outgoing, and the miter is the chord's normal.
        miters.push((na + nb) / (1.0 + cos_turn));
    }
    Ok(Plan { positions, directions, lengths, miters, closed, tolerance })
}

/// Maps a layer's stations onto the plan's rings: in layer 0's order or reversed, and for a
/// closed layer starting at any ring (a staggered seam).
fn layer_rings(plan: &Plan, k: usize, layer: &SweepLayer) -> Result<LayerRings, String> {
    let n_rings = plan.n_rings();
    let s = &layer.stations;
    let at = |r: usize, i: usize| (plan.positions[r].xy() - s[i].position.xy()).norm() <= plan.tolerance;
    let mismatch = |i: usize| {
        format!(
            "layer {k}, station {i} at (x, y) = ({}, {}) does not follow layer 0's stations: every layer must be sampled \
             at layer 0's plan positions, in the same or the reverse order (a closed layer may start at any of them)",
            s[i].position.x, s[i].position.y
        )
    };
    let start = (0..n_rings).find(|&r| at(r, 0)).ok_or_else(|| mismatch(0))?;
    let reversed = if plan.closed {
        !at((start + 1) % n_rings, 1)
    } else if start == 0 || start == n_rings - 1 {
        start != 0
    } else {
        return Err(mismatch(0));
    };
    let rings: Vec<usize> = (0..s.len())
        .map(|i| if reversed { (start + n_rings - i % n_rings) % n_rings } else { (start + i) % n_rings })
        .collect();
    if let Some(i) = (0..s.len()).find(|&i| !at(rings[i], i)) {
        return Err(mismatch(i));
    }
    Ok(LayerRings { rings, reversed })
}

/// Each given tangent must point along the layer's path: `t_i · (d_in + d_out) > 0` with the
/// layer's own chord directions.
fn check_tangents(k: usize, layer: &SweepLayer) -> Result<(), String> {
    let s = &layer.stations;
    let n = s.len();
    for i in 0..n {
        let mut along = Vector3::zeros();
        if i > 0 {
            along += (s[i].position - s[i - 1].position).normalize();
        }
        if i < n - 1 {
            along += (s[i + 1].position - s[i].position).normalize();
        }
        if s[i].tangent.dot(&along) <= 0.0 {
            return Err(format!(
                "layer {k}, station {i}: the tangent {:?} points against the path (chord direction {:?})",
                s[i].tangent, along
            ));
        }
    }
    Ok(())
}

/// Every section point must advance from ring `j` to ring `j+1`: `ℓ_j + w (m_{j+1} − m_j)·d_j > 0`
/// at the extreme plan offsets `w` of the section (module docs).
fn check_folds(plan: &Plan, offsets: &[f64]) -> Result<(), String> {
    for j in 0..plan.n_segments() {
        let d = plan.directions[j];
        let dk = (plan.miters[plan.ring_after(j)] - plan.miters[j]).dot(&d);
        for &w in offsets {
            let side = plan.lengths[j] + w * dk;
            if side <= POSITION_TOLERANCE * plan.lengths[j] {
                return Err(format!(
                    "segment {j} of the path (from {:?}) folds the wall: at {} across the path the swept side would be \
                     {side:e} long (chord {:e}); the path turns too sharply for the section's width (a corner radius must \
                     exceed the distance {} from the path to the inner face)",
                    plan.positions[j],
                    w,
                    plan.lengths[j],
                    w.abs()
                ));
            }
        }
    }
    Ok(())
}

/// Splits the prism with end triangles `a` and `b` (`b[i]` swept from `a[i]`) into three
/// tetrahedra by the smallest-index rule of Dompierre et al.: with `v` the vertex of smallest
/// index, rotated to `c[0]` of its end triangle `c` (`o` the other end), the tetrahedra are
/// `(c0, o0, o1, o2)` and the two cones from `c0` over the quad `c1 c2 o2 o1`, cut along `c1–o2`
/// if `min(c1, o2) < min(c2, o1)`, else along `c2–o1`. Orientation is not fixed here.
fn split_prism(a: [usize; 3], b: [usize; 3]) -> [[usize; 4]; 3] {
    let all = [a[0], a[1], a[2], b[0], b[1], b[2]];
    let smallest = (1..6).fold(0, |m, i| if all[i] < all[m] { i } else { m });
    let (cap, other) = if smallest < 3 { (a, b) } else { (b, a) };
    let r = smallest % 3;
    let c = [cap[r], cap[(r + 1) % 3], cap[(r + 2) % 3]];
    let o = [other[r], other[(r + 1) % 3], other[(r + 2) % 3]];
    let cone = [c[0], o[0], o[1], o[2]];
    if c[1].min(o[2]) < c[2].min(o[1]) {
        [cone, [c[0], c[1], c[2], o[2]], [c[0], c[1], o[2], o[1]]]
    } else {
        [cone, [c[0], c[1], c[2], o[1]], [c[0], c[2], o[2], o[1]]]
    }
}

/// The section's height must be the layer height.
fn check_height(section: &Section, layer_height: f64) -> Result<(), String> {
    if !(layer_height > 0.0 && layer_height.is_finite())
        || (section.height() - layer_height).abs() > POSITION_TOLERANCE * layer_height
    {
        return Err(format!(
            "the layer height is {layer_height} but the section is {} tall: they must agree (the top edge of a layer is \
             the bottom edge of the next)",
            section.height()
        ));
    }
    Ok(())
}

/// Position of a section point in the bottom edge list, or `None`.
fn bottom_positions(section: &Section) -> Vec<Option<usize>> {
    let mut of = vec![None; section.points().len()];
    for (i, &b) in section.bottom().iter().enumerate() {
        of[b] = Some(i);
    }
    of
}

/// Marks the section points of the top edge.
fn top_flags(section: &Section) -> Vec<bool> {
    let mut on = vec![false; section.points().len()];
    for &t in section.top() {
        on[t] = true;
    }
    on
}

/// The nodes of a swept mesh: coordinates, the node of every (layer, ring, section point) and
/// the per-node flags the facet sets are classified by.
struct SweptNodes {
    coords: Vec<Vector3<f64>>,
    /// Node of `(k, r, p)` at `(k · n_rings + r) · n_points + p`.
    table: Vec<usize>,
    n_rings: usize,
    n_points: usize,
    layer: Vec<usize>,
    ring: Vec<usize>,
    bed: Vec<bool>,
    top: Vec<bool>,
}

impl SweptNodes {
    /// Places section point `p = (w, z)` of layer `k` at ring `r` on `P_r ± w m_r + (z_0 + k h + z) e_z`
    /// (`−` for a reversed layer); the bottom edge of layer `k > 0` reuses the top edge nodes of
    /// layer `k − 1` (mirrored partners when exactly one of the two layers is reversed).
    fn place(section: &Section, plan: &Plan, placement: &[LayerRings], height: f64) -> SweptNodes {
        let (n_rings, n_points) = (plan.n_rings(), section.points().len());
        let bottom_of = bottom_positions(section);
        let on_top = top_flags(section);
        let (z0, last, nb) = (plan.positions[0].z, placement.len() - 1, section.bottom().len());
        let mut nodes = SweptNodes {
            coords: Vec::new(),
            table: vec![usize::MAX; placement.len() * n_rings * n_points],
            n_rings,
            n_points,
            layer: Vec::new(),
            ring: Vec::new(),
            bed: Vec::new(),
            top: Vec::new(),
        };
        for (k, rings) in placement.iter().enumerate() {
            let sign = if rings.reversed { -1.0 } else { 1.0 };
            for r in 0..n_rings {
                for (p, &[w, z]) in section.points().iter().enumerate() {
                    let slot = nodes.slot(k, r, p);
                    if let (Some(i), true) = (bottom_of[p], k > 0) {
                        let partner = if rings.reversed == placement[k - 1].reversed { i } else { nb - 1 - i };
                        nodes.table[slot] = nodes.id(k - 1, r, section.top()[partner]);
                        continue;
                    }
                    nodes.table[slot] = nodes.coords.len();
                    let base = plan.positions[r];
                    let x = Vector3::new(base.x, base.y, z0 + k as f64 * height + z) + plan.miters[r] * (sign * w);
                    nodes.coords.push(x);
                    nodes.layer.push(k);
                    nodes.ring.push(r);
                    nodes.bed.push(k == 0 && bottom_of[p].is_some());
                    nodes.top.push(k == last && on_top[p]);
                }
            }
        }
        nodes
    }

    fn slot(&self, k: usize, r: usize, p: usize) -> usize {
        (k * self.n_rings + r) * self.n_points + p
    }

    /// Node of section point `p` of layer `k` at ring `r`.
    fn id(&self, k: usize, r: usize, p: usize) -> usize {
        self.table[self.slot(k, r, p)]
    }
}

/// A layer reversed relative to the one below mirrors the section in the plan, so its bottom edge
/// meets the lower top edge only if the edge points are symmetric about `w = 0`.
fn check_mirrored_contact(section: &Section, placement: &[LayerRings]) -> Result<(), String> {
    let w: Vec<f64> = section.bottom().iter().map(|&i| section.points()[i][0]).collect();
    let [lo, hi] = section.w_range();
    let symmetric = (0..w.len()).all(|i| (w[i] + w[w.len() - 1 - i]).abs() <= POSITION_TOLERANCE * (hi - lo));
    match (1..placement.len()).find(|&k| placement[k].reversed != placement[k - 1].reversed) {
        Some(k) if !symmetric => Err(format!(
            "layer {k} runs against layer {}, which mirrors the section in the plan (w ↦ −w): its bottom and top edge \
             points, at w = {w:?}, must then be symmetric about w = 0",
            k - 1
        )),
        _ => Ok(()),
    }
}

/// Sweeps `section` along the stations of `layers` (module docs) into a conforming tetrahedral
/// mesh. `layer_height` must equal the section's height; layer `k` rests on `z_0 + k·h`.
pub fn sweep(section: &Section, layers: &[SweepLayer], layer_height: f64) -> Result<SweptMesh, String> {
    check_height(section, layer_height)?;
    let plan = build_plan(layers, layer_height)?;
    let mut placement = Vec::with_capacity(layers.len());
    for (k, layer) in layers.iter().enumerate() {
        placement.push(layer_rings(&plan, k, layer)?);
        check_tangents(k, layer)?;
    }
    let [w_lo, w_hi] = section.w_range();
    let offsets = if placement.iter().any(|l| l.reversed) { vec![w_lo, w_hi, -w_lo, -w_hi] } else { vec![w_lo, w_hi] };
    check_folds(&plan, &offsets)?;
    check_mirrored_contact(section, &placement)?;
    let nodes = SweptNodes::place(section, &plan, &placement, layer_height);
    let mut cells = Vec::new();
    let (mut cell_layer, mut cell_path_coordinate, mut cell_activation_time) = (Vec::new(), Vec::new(), Vec::new());
    for (k, (layer, rings)) in layers.iter().zip(&placement).enumerate() {
        for (i, pair) in layer.stations.windows(2).enumerate() {
            let (r0, r1) = (rings.rings[i], rings.rings[i + 1]);
            let (p0, chord) = (plan.positions[r0], plan.positions[r1] - plan.positions[r0]);
            for tri in section.triangles() {
                let a = tri.map(|p| nodes.id(k, r0, p));
                let b = tri.map(|p| nodes.id(k, r1, p));
                for mut tet in split_prism(a, b) {
                    if signed_measure(3, &tet, &nodes.coords) < 0.0 {
                        tet.swap(2, 3);
                    }
                    let centroid = tet.iter().map(|&n| nodes.coords[n]).sum::<Vector3<f64>>() / 4.0;
                    let lambda = ((centroid - p0).dot(&chord) / chord.norm_squared()).clamp(0.0, 1.0);
                    cells.extend_from_slice(&tet);
                    cell_layer.push(k);
                    cell_path_coordinate.push(pair[0].arc_length + lambda * (pair[1].arc_length - pair[0].arc_length));
                    cell_activation_time.push(pair[0].time + lambda * (pair[1].time - pair[0].time));
                }
            }
        }
    }
    let sets = classify_facets(&cells, &nodes, plan.closed);
    finish(3, nodes.coords, cells, sets, cell_layer, cell_path_coordinate, cell_activation_time, nodes.layer)
}

/// The facet sets of a swept mesh: `bed`, `top`, for an open path `start` (ring 0, where layer 0
/// starts) and `end` (the last ring), and `surface` for the rest of the boundary.
fn classify_facets(cells: &[usize], nodes: &SweptNodes, closed: bool) -> BTreeMap<String, FacetSet> {
    let boundary = boundary_facets(3, cells, &nodes.coords);
    let names: &[&str] = if closed { &["bed", "top", "surface"] } else { &["bed", "top", "start", "end", "surface"] };
    let mut sets: BTreeMap<String, FacetSet> = names.iter().map(|n| (n.to_string(), FacetSet::new(3))).collect();
    let last_ring = nodes.n_rings - 1;
    for f in 0..boundary.len() {
        let facet = boundary.facet(f);
        let name = if facet.iter().all(|&n| nodes.bed[n]) {
            "bed"
        } else if facet.iter().all(|&n| nodes.top[n]) {
            "top"
        } else if !closed && facet.iter().all(|&n| nodes.ring[n] == 0) {
            "start"
        } else if !closed && facet.iter().all(|&n| nodes.ring[n] == last_ring) {
            "end"
        } else {
            "surface"
        };
        if let Some(set) = sets.get_mut(name) {
            set.facets.extend_from_slice(facet);
        }
    }
    sets
}

/// Assembles the [`SweptMesh`] (one block [`WALL_BLOCK`], node set `bed` from the facet set) and
/// validates it.
fn finish(
    dim: usize,
    nodes: Vec<Vector3<f64>>,
    cells: Vec<usize>,
    facet_sets: BTreeMap<String, FacetSet>,
    cell_layer: Vec<usize>,
    cell_path_coordinate: Vec<f64>,
    cell_activation_time: Vec<f64>,
    node_layer: Vec<usize>,
) -> Result<SweptMesh, String> {
    let n_cells = cells.len() / (dim + 1);
    let mut node_sets = BTreeMap::new();
    if let Some(bed) = facet_sets.get("bed") {
        node_sets.insert("bed".to_string(), bed.nodes());
    }
    let mesh = Mesh {
        dim,
        nodes,
        cells,
        cell_block: vec![0; n_cells],
        block_names: vec![WALL_BLOCK.to_string()],
        node_sets,
        facet_sets,
        topology_version: 0,
    };
    mesh.validate().map_err(|e| format!("the swept mesh is invalid: {e}"))?;
    Ok(SweptMesh { mesh, cell_layer, cell_path_coordinate, cell_activation_time, node_layer })
}

/// Plane-strain cross-section of a straight wall: `n_layers` copies of `section` stacked in the
/// `(x = w, y = z)` plane (layer `k` on `y = k·h`, sharing the nodes of its bottom edge with the
/// top edge of layer `k − 1`), triangles. The whole section of layer `k` appears when the nozzle
/// passes the cross-section: its cells' activation time is `layer_times[k]` (non-decreasing),
/// their path coordinate 0. Facet sets `bed` (y = 0), `top` (top of the last layer), `surface`
/// (the sides); node set `bed`; block [`WALL_BLOCK`].
pub fn stack_sections_2d(
    section: &Section,
    n_layers: usize,
    layer_height: f64,
    layer_times: &[f64],
) -> Result<SweptMesh, String> {
    check_height(section, layer_height)?;
    if n_layers == 0 || layer_times.len() != n_layers {
        return Err(format!(
            "{n_layers} layers need as many layer times (and at least one), got {}",
            layer_times.len()
        ));
    }
    if let Some(k) =
        (0..n_layers).find(|&k| !layer_times[k].is_finite() || (k > 0 && layer_times[k] < layer_times[k - 1]))
    {
        return Err(format!("layer time {k} ({}) is not finite or before the previous layer's", layer_times[k]));
    }
    let n_points = section.points().len();
    let bottom_of = bottom_positions(section);
    let on_top = top_flags(section);
    let mut node_of = vec![usize::MAX; n_layers * n_points];
    let (mut nodes, mut node_layer, mut bed_node, mut top_node) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for k in 0..n_layers {
        for (p, &[w, z]) in section.points().iter().enumerate() {
            if let (Some(i), true) = (bottom_of[p], k > 0) {
                node_of[k * n_points + p] = node_of[(k - 1) * n_points + section.top()[i]];
                continue;
            }
            node_of[k * n_points + p] = nodes.len();
            nodes.push(Vector3::new(w, z + k as f64 * layer_height, 0.0));
            node_layer.push(k);
            bed_node.push(k == 0 && bottom_of[p].is_some());
            top_node.push(k == n_layers - 1 && on_top[p]);
        }
    }
    let mut cells = Vec::with_capacity(3 * n_layers * section.triangles().len());
    let mut cell_layer = Vec::new();
    for k in 0..n_layers {
        for tri in section.triangles() {
            cells.extend(tri.iter().map(|&p| node_of[k * n_points + p]));
            cell_layer.push(k);
        }
    }
    let boundary = boundary_facets(2, &cells, &nodes);
    let mut sets: BTreeMap<String, FacetSet> =
        ["bed", "top", "surface"].iter().map(|n| (n.to_string(), FacetSet::new(2))).collect();
    for f in 0..boundary.len() {
        let facet = boundary.facet(f);
        let name = if facet.iter().all(|&n| bed_node[n]) {
            "bed"
        } else if facet.iter().all(|&n| top_node[n]) {
            "top"
        } else {
            "surface"
        };
        if let Some(set) = sets.get_mut(name) {
            set.facets.extend_from_slice(facet);
        }
    }
    let times = cell_layer.iter().map(|&k| layer_times[k]).collect();
    let n_cells = cell_layer.len();
    finish(2, nodes, cells, sets, cell_layer, vec![0.0; n_cells], times, node_layer)
}

/// Longitudinal plane-strain section of a straight wall: `x ∈ [0, length]` along the path,
/// `y ∈ [0, n_layers·h]` up, each layer `divisions[0] × divisions[1]` squares of two triangles
/// (the alternating split of [`rectangle_mesh`]). The nozzle prints every layer from `x = 0` at
/// `speed`, layer `k` starting at `t = k·layer_interval` (`layer_interval ≥ length/speed`, so a
/// layer is finished before the next starts): a cell with centroid `(x_c, y_c)` in layer `k` is
/// activated at `k·layer_interval + x_c/speed` and has path coordinate `x_c`. Facet sets `bed`
/// (y = 0), `top`, `start` (x = 0), `end` (x = length); node set `bed`; block [`WALL_BLOCK`].
pub fn straight_wall_2d_longitudinal(
    length: f64,
    layer_height: f64,
    n_layers: usize,
    divisions: [usize; 2],
    speed: f64,
    layer_interval: f64,
) -> Result<SweptMesh, String> {
    let positive = |v: f64| v > 0.0 && v.is_finite();
    if !(positive(length) && positive(layer_height) && positive(speed)) || n_layers == 0 || divisions.contains(&0) {
        return Err(format!(
            "a longitudinal wall needs a positive length ({length}), layer height ({layer_height}), speed ({speed}), \
             layer count ({n_layers}) and divisions ({divisions:?})"
        ));
    }
    if !(layer_interval.is_finite() && layer_interval >= length / speed) {
        return Err(format!(
            "the layer interval {layer_interval} is shorter than the time to print one layer, {} (length / speed)",
            length / speed
        ));
    }
    let [nx, nz] = divisions;
    let grid = rectangle_mesh([0.0, 0.0], [length, n_layers as f64 * layer_height], [nx, nz * n_layers]);
    let row = |n: usize| n / (nx + 1);
    let node_layer = (0..grid.n_nodes()).map(|n| row(n).saturating_sub(1) / nz).collect();
    let mut cell_layer = Vec::with_capacity(grid.n_cells());
    let mut cell_path_coordinate = Vec::with_capacity(grid.n_cells());
    let mut cell_activation_time = Vec::with_capacity(grid.n_cells());
    for c in 0..grid.n_cells() {
        let cell = grid.cell(c);
        let k = cell.iter().map(|&n| row(n)).min().unwrap_or(0) / nz;
        let x = cell.iter().map(|&n| grid.nodes[n].x).sum::<f64>() / 3.0;
        cell_layer.push(k);
        cell_path_coordinate.push(x);
        cell_activation_time.push(k as f64 * layer_interval + x / speed);
    }
    let renamed = [("bottom", "bed"), ("top", "top"), ("left", "start"), ("right", "end")];
    let sets = renamed.iter().filter_map(|(from, to)| grid.facet_sets.get(*from).map(|s| (to.to_string(), s.clone())));
    finish(
        2,
        grid.nodes,
        grid.cells,
        sets.collect(),
        cell_layer,
        cell_path_coordinate,
        cell_activation_time,
        node_layer,
    )
}
