//! `G2`/`G3` arcs in the XY plane (G17) to [`Segment::Arc`]: centre `start + (I, J)`, clockwise
//! (`G2`, negative sweep) or counter-clockwise (`G3`), at constant Z.

use crate::process::Segment;
use nalgebra::Vector3;
use std::f64::consts::TAU;

/// Largest relative difference of the distances from the centre to the start and to the end
/// point: slicers round the end point, so it is rarely exactly on the circle; the arc ends on the
/// circle, at most this fraction of the radius from the file's end point.
pub(super) const RADIUS_TOLERANCE: f64 = 1e-3;

/// The arc from `from` to `to` (m) around `from + offset` (`offset` = (I, J) in m), clockwise
/// when `clockwise`, at `speed` (m/s). `from == to` is a full circle. Errors: a Z change (a helix),
/// a zero radius, an end point off the circle by more than [`RADIUS_TOLERANCE`].
pub(super) fn arc(
    from: Vector3<f64>,
    to: Vector3<f64>,
    offset: (f64, f64),
    clockwise: bool,
    speed: f64,
) -> Result<Segment, String> {
    if to.z != from.z {
        return Err("an arc must keep Z (a helix is not supported)".into());
    }
    let center = Vector3::new(from.x + offset.0, from.y + offset.1, from.z);
    let radius = (from - center).norm();
    if radius == 0.0 {
        return Err("I = J = 0: the arc has no radius".into());
    }
    let end_radius = (to - center).norm();
    if (end_radius - radius).abs() > RADIUS_TOLERANCE * radius {
        return Err(format!(
            "the end point is {end_radius} m from the centre, the start point {radius} m: not one circle \
             (tolerance {RADIUS_TOLERANCE} of the radius)"
        ));
    }
    let start_angle = (from.y - center.y).atan2(from.x - center.x);
    let end_angle = (to.y - center.y).atan2(to.x - center.x);
    let ccw = (end_angle - start_angle).rem_euclid(TAU);
    // a full circle when it ends where it starts (to round-off: the start may be where the
    // previous arc ended on its circle)
    let full = (to - from).norm() <= 1e-9 * radius;
    let sweep = match (full, clockwise) {
        (true, false) => TAU,
        (true, true) => -TAU,
        (false, false) => ccw,
        (false, true) => ccw - TAU,
    };
    let segment = Segment::Arc { center, radius, start_angle, sweep, speed };
    segment.validate()?;
    Ok(segment)
}
