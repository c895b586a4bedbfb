//! Paths of common shapes: lines, polylines, arcs, circles, rounded rectangles, and layers of a
//! one-layer loop.

use super::path::{LayeredSegment, NozzlePath};
use super::segment::Segment;
use nalgebra::Vector3;
use std::f64::consts::{FRAC_PI_2, PI};

/// A straight move from `from` to `to` at `speed` (m/s).
pub fn line(from: Vector3<f64>, to: Vector3<f64>, speed: f64) -> Result<NozzlePath, String> {
    NozzlePath::new(vec![Segment::Line { from, to, speed }])
}

/// Straight moves through `points` in order at `speed` (m/s); at least two points, consecutive
/// points distinct.
pub fn polyline(points: &[Vector3<f64>], speed: f64) -> Result<NozzlePath, String> {
    if points.len() < 2 {
        return Err(format!("a polyline needs at least 2 points, got {}", points.len()));
    }
    NozzlePath::new(points.windows(2).map(|w| Segment::Line { from: w[0], to: w[1], speed }).collect())
}

/// A circular arc in the plane `z = center.z`: `x(θ) = center + r (cos θ, sin θ, 0)` for `θ`
/// from `start_angle` to `start_angle + sweep` (rad; positive sweep is counter-clockwise seen
/// from +z), at `speed` (m/s).
pub fn arc(center: Vector3<f64>, radius: f64, start_angle: f64, sweep: f64, speed: f64) -> Result<NozzlePath, String> {
    NozzlePath::new(vec![Segment::Arc { center, radius, start_angle, sweep, speed }])
}

/// A full counter-clockwise circle in the plane `z = center.z`, starting and ending at
/// `center + (radius, 0, 0)`; length `2π r`.
pub fn circle(center: Vector3<f64>, radius: f64, speed: f64) -> Result<NozzlePath, String> {
    arc(center, radius, 0.0, 2.0 * PI, speed)
}

/// A closed, counter-clockwise (seen from +z) rectangle of outer size `size_x × size_y` centred
/// on `center` in the plane `z = center.z`, with corners rounded to `corner_radius`
/// (`0 ≤ r ≤ min(size_x, size_y)/2`; 0 gives sharp corners). It starts and ends at the middle of
/// the `+x` side, `center + (size_x/2, 0, 0)`, moving in `+y`; the segments are: half the `+x`
/// side, corner, `+y` side, corner, `−x` side, corner, `−y` side, corner, other half of the `+x`
/// side (straight parts of zero length are left out). Length `2(a + b) − (8 − 2π) r`.
pub fn rounded_rectangle(
    center: Vector3<f64>,
    size_x: f64,
    size_y: f64,
    corner_radius: f64,
    speed: f64,
) -> Result<NozzlePath, String> {
    for (name, v) in [("size_x", size_x), ("size_y", size_y)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(format!("rounded_rectangle: {name} = {v} m, expected a finite size > 0"));
        }
    }
    let r = corner_radius;
    let (hx, hy) = (size_x / 2.0, size_y / 2.0);
    if !(r.is_finite() && r >= 0.0 && r <= hx.min(hy)) {
        return Err(format!(
            "rounded_rectangle: corner radius = {r} m, expected 0 ≤ r ≤ min(size_x, size_y)/2 = {} m",
            hx.min(hy)
        ));
    }
    let c = center;
    let at = |x: f64, y: f64| c + Vector3::new(x, y, 0.0);
    // Corner centres counter-clockwise from the (+x, +y) corner, and the straight sides between.
    let corners = [at(hx - r, hy - r), at(-hx + r, hy - r), at(-hx + r, -hy + r), at(hx - r, -hy + r)];
    let tiny = 1e-12 * (size_x + size_y);
    let mut segments = Vec::new();
    let straight = |from: Vector3<f64>, to: Vector3<f64>, segments: &mut Vec<Segment>| {
        if (to - from).norm() > tiny {
            segments.push(Segment::Line { from, to, speed });
        }
    };
    straight(at(hx, 0.0), at(hx, hy - r), &mut segments);
    let side_ends = [at(-hx + r, hy), at(-hx, -hy + r), at(hx - r, -hy), at(hx, 0.0)];
    for (k, corner) in corners.iter().enumerate() {
        if r > 0.0 {
            let start_angle = k as f64 * FRAC_PI_2;
            segments.push(Segment::Arc { center: *corner, radius: r, start_angle, sweep: FRAC_PI_2, speed });
        }
        let angle = (k + 1) as f64 * FRAC_PI_2;
        let side_start = corner + Vector3::new(r * angle.cos(), r * angle.sin(), 0.0);
        straight(side_start, side_ends[k], &mut segments);
    }
    NozzlePath::new(segments)
}

/// `n` copies of the one-layer path `layer`, copy `k` raised by `k·dz` (m) and numbered layer
/// `k`, with a dwell of `time_gap` s (none if 0) at the end of every layer but the last. The
/// vertical move between layers is instantaneous, at the start of the next layer (see
/// [`NozzlePath`]), so layer `k + 1` starts exactly `time_gap` after layer `k` ends (plus any
/// dwell `layer` itself ends with). The result starts when `layer` does.
pub fn layers(layer: &NozzlePath, n: usize, dz: f64, time_gap: f64) -> Result<NozzlePath, String> {
    if layer.layers().len() != 1 {
        return Err(format!("layers: the path to repeat has {} layers, expected one", layer.layers().len()));
    }
    if n == 0 {
        return Err("layers: n = 0, expected at least one layer".into());
    }
    if !dz.is_finite() {
        return Err(format!("layers: dz = {dz} m, expected a finite number"));
    }
    if !(time_gap.is_finite() && time_gap >= 0.0) {
        return Err(format!("layers: time gap = {time_gap} s, expected a finite number ≥ 0"));
    }
    let one = layer.segments();
    let mut segments = Vec::with_capacity(n * (one.len() + 1));
    for k in 0..n {
        let offset = Vector3::new(0.0, 0.0, k as f64 * dz);
        segments.extend(one.iter().map(|s| LayeredSegment { segment: s.segment.translated(offset), layer: k }));
        if k + 1 < n && time_gap > 0.0 {
            segments.push(LayeredSegment { segment: Segment::Dwell { duration: time_gap }, layer: k });
        }
    }
    NozzlePath::from_layers(segments)?.with_start_time(layer.start_time())
}
