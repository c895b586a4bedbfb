//! Sampling a path into stations (position, horizontal tangent, time, arc length, layer) for a
//! mesh swept along it.

use super::motion::NozzleMotion;
use super::path::NozzlePath;
use super::segment::Segment;
use nalgebra::Vector3;
use std::f64::consts::PI;

/// Largest angle an arc turns between two consecutive stations, rad (π/16 = 11.25°).
pub const MAX_ARC_STEP_ANGLE: f64 = PI / 16.0;

/// Most stations one call may produce (guards against a spacing far below the path length).
pub const MAX_STATIONS: usize = 10_000_000;

/// A point of a path where a swept mesh puts a cross-section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Station {
    /// Nozzle position, m.
    pub position: Vector3<f64>,
    /// Unit horizontal tangent (z = 0) in the direction of motion. At a joint of two segments it is
    /// the normalised mean of the tangents on either side (the mitre direction; the outgoing
    /// tangent at a reversal).
    pub tangent: Vector3<f64>,
    /// Time the nozzle is there (the first time, if it dwells there), s.
    pub time: f64,
    /// Arc length from the start of the layer, m.
    pub arc_length: f64,
    /// Layer index.
    pub layer: usize,
}

/// The stations of one layer.
#[derive(Debug, Clone, PartialEq)]
pub struct LayerStations {
    /// Layer index.
    pub layer: usize,
    /// Whether the layer ends where it starts; the first and last stations then coincide and
    /// share the mitre tangent of the closing joint.
    pub closed: bool,
    /// Stations from the start to the end of the layer, both included.
    pub stations: Vec<Station>,
}

/// Largest distance between an arc of `radius` and the chord joining two consecutive stations
/// of [`NozzlePath::stations`] with `spacing`: the sagitta `r (1 − cos(Δθ/2))` of the largest
/// step `Δθ = min(spacing/r, MAX_ARC_STEP_ANGLE)` (`≈ min(spacing²/(8r), 0.0048 r)`).
pub fn chord_error_bound(radius: f64, spacing: f64) -> f64 {
    let step = (spacing / radius).min(MAX_ARC_STEP_ANGLE);
    radius * (1.0 - (step / 2.0).cos())
}

/// Number of equal intervals of a moving segment: `ceil(length/spacing)`, and for an arc at
/// least `ceil(|sweep| / MAX_ARC_STEP_ANGLE)`.
fn intervals(segment: &Segment, spacing: f64) -> f64 {
    let by_length = (segment.length() / spacing).ceil().max(1.0);
    match segment {
        Segment::Arc { sweep, .. } => by_length.max((sweep.abs() / MAX_ARC_STEP_ANGLE).ceil()),
        _ => by_length,
    }
}

/// Normalised mean of two unit tangents; `outgoing` when they are opposite.
fn mitre(incoming: Vector3<f64>, outgoing: Vector3<f64>) -> Vector3<f64> {
    let sum = incoming + outgoing;
    if sum.norm() > 1e-9 { sum.normalize() } else { outgoing }
}

impl NozzlePath {
    /// The stations of every layer: within each moving segment equally spaced in arc length at
    /// most `spacing` apart (`ceil(length/spacing)` intervals; arcs also turn at most
    /// [`MAX_ARC_STEP_ANGLE`] per interval, so a chord is within [`chord_error_bound`] of the
    /// arc), every segment end included (corners are kept exactly), both ends of the layer
    /// included. Dwells add no station. Errors: `spacing` not finite and > 0, more than
    /// [`MAX_STATIONS`] stations, or a vertical line (no horizontal tangent).
    pub fn stations(&self, spacing: f64) -> Result<Vec<LayerStations>, String> {
        if !(spacing.is_finite() && spacing > 0.0) {
            return Err(format!("station spacing = {spacing} m, expected a finite spacing > 0"));
        }
        let total = self.station_intervals(spacing);
        if total > MAX_STATIONS as f64 {
            return Err(format!(
                "station spacing = {spacing} m gives {total} stations on a path of length {} m, \
                 more than {MAX_STATIONS}",
                self.length()
            ));
        }
        self.layers().iter().map(|span| self.layer_stations(span.index, spacing)).collect()
    }

    /// The number of station intervals [`NozzlePath::stations`] makes at `spacing` (> 0), over
    /// all layers, counted without making them (a mesh size estimate: one prism per section
    /// triangle and interval).
    pub fn station_intervals(&self, spacing: f64) -> f64 {
        (0..self.segment_count())
            .map(|i| self.piece(i).0)
            .filter(Segment::is_motion)
            .map(|s| intervals(&s, spacing))
            .sum()
    }

    fn layer_stations(&self, layer: usize, spacing: f64) -> Result<LayerStations, String> {
        let span = self.layers()[layer];
        let moves: Vec<usize> =
            (span.first_segment..span.end_segment).filter(|&i| self.piece(i).0.is_motion()).collect();
        let tangent = |i: usize, tau: f64| {
            self.piece(i).0.horizontal_tangent(tau).ok_or_else(|| {
                format!("segment {i} (line) of layer {layer} is vertical: it has no horizontal tangent for stations")
            })
        };
        let mut stations = Vec::new();
        for (m, &i) in moves.iter().enumerate() {
            let (segment, _, t0, s0) = self.piece(i);
            let n = intervals(&segment, spacing) as usize;
            let duration = segment.duration();
            for j in usize::from(m > 0)..=n {
                let tau = if j == n { duration } else { duration * j as f64 / n as f64 };
                let mut direction = tangent(i, tau)?;
                if j == n && m + 1 < moves.len() {
                    direction = mitre(direction, tangent(moves[m + 1], 0.0)?);
                }
                let along = if j == n { segment.length() } else { segment.length() * j as f64 / n as f64 };
                stations.push(Station {
                    position: segment.position_at(tau).unwrap_or_default(),
                    tangent: direction,
                    time: t0 + tau,
                    arc_length: s0 - span.start_arc_length + along,
                    layer,
                });
            }
        }
        if span.closed {
            let last = stations.len() - 1;
            let closing = mitre(stations[last].tangent, stations[0].tangent);
            stations[0].tangent = closing;
            stations[last].tangent = closing;
        }
        Ok(LayerStations { layer, closed: span.closed, stations })
    }
}

/// Stations of a motion given as a function of time, equally spaced in time from `t0` to `t1`
/// (`ceil((t1 − t0)/dt)` intervals, both ends included): the position, the horizontal part of
/// the velocity normalised as tangent (where the nozzle does not move horizontally, the tangent of
/// the nearest earlier station, or of the first later one), the arc length as the sum of the chords
/// from `t0`, and layer 0. Errors: bad times, too many stations, a failing motion, or no
/// horizontal motion at all.
pub fn stations_by_time(motion: &dyn NozzleMotion, t0: f64, t1: f64, dt: f64) -> Result<Vec<Station>, String> {
    if !(t0.is_finite() && t1.is_finite() && t1 > t0) {
        return Err(format!("stations by time: from t0 = {t0} s to t1 = {t1} s, expected finite times with t1 > t0"));
    }
    if !(dt.is_finite() && dt > 0.0) {
        return Err(format!("stations by time: dt = {dt} s, expected a finite step > 0"));
    }
    let n = ((t1 - t0) / dt).ceil().max(1.0);
    if n >= MAX_STATIONS as f64 {
        return Err(format!("stations by time: dt = {dt} s gives {n} intervals, more than {MAX_STATIONS}"));
    }
    let n = n as usize;
    let mut stations: Vec<Station> = Vec::with_capacity(n + 1);
    let mut tangents: Vec<Option<Vector3<f64>>> = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let time = if k == n { t1 } else { t0 + (t1 - t0) * k as f64 / n as f64 };
        let position = motion.position(time)?;
        let v = motion.velocity(time)?;
        let horizontal = Vector3::new(v.x, v.y, 0.0);
        tangents.push((horizontal.norm() > 1e-12 * v.norm().max(f64::MIN_POSITIVE)).then(|| horizontal.normalize()));
        let arc_length = stations.last().map_or(0.0, |p| p.arc_length + (position - p.position).norm());
        stations.push(Station { position, tangent: Vector3::zeros(), time, arc_length, layer: 0 });
    }
    let first = tangents.iter().flatten().next().copied().ok_or_else(|| {
        format!("stations by time: the nozzle does not move horizontally between t = {t0} s and {t1} s")
    })?;
    let mut current = first;
    for (station, tangent) in stations.iter_mut().zip(&tangents) {
        current = tangent.unwrap_or(current);
        station.tangent = current;
    }
    Ok(stations)
}
