//! A nozzle path made of segments, organised in layers: position, velocity and arc length as
//! functions of time, and the inverse of the arc length.

use super::segment::{Segment, show_point};
use nalgebra::Vector3;

/// Relative tolerance of the continuity check: within a layer, a segment must start within
/// `CONTINUITY_TOLERANCE · max(path length, largest |coordinate|)` of where the previous moving
/// segment ended.
pub const CONTINUITY_TOLERANCE: f64 = 1e-9;

/// Relative time (of the path's duration, at least 1 s) within which a time just after a jump to
/// a new layer still counts as the jump's instant for [`NozzlePath::position_before`]: far above
/// the round-off of a few thousand accumulated step sizes (1e-13 relative), far below a step.
pub const JUMP_TOLERANCE: f64 = 1e-9;

/// A segment and the index of the layer it belongs to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayeredSegment {
    /// The segment.
    pub segment: Segment,
    /// Its layer (0-based).
    pub layer: usize,
}

/// Where and when one layer of a path is printed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayerSpan {
    /// Layer index.
    pub index: usize,
    /// Its segments are `segments[first_segment..end_segment]` of the path (dwells included).
    pub first_segment: usize,
    /// One past its last segment.
    pub end_segment: usize,
    /// Time the nozzle starts moving along the layer (after a leading dwell), s.
    pub start_time: f64,
    /// Time the nozzle finishes the layer's last move (before a trailing dwell), s.
    pub end_time: f64,
    /// Arc length of the whole path at the start of the layer, m.
    pub start_arc_length: f64,
    /// Length of the layer, m.
    pub length: f64,
    /// Whether the layer ends where it starts (within the continuity tolerance).
    pub closed: bool,
}

/// A segment with its place on the path.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Piece {
    segment: Segment,
    layer: usize,
    /// Start time relative to the path's start time, s.
    t0: f64,
    /// Arc length of the path at the segment's start, m.
    s0: f64,
    /// Start point (for a dwell: where the nozzle rests).
    start: Vector3<f64>,
    /// End point (for a dwell: where the nozzle rests).
    end: Vector3<f64>,
}

/// A nozzle path: segments traversed one after the other from `start_time`, grouped in layers.
///
/// Within a layer consecutive moving segments join (see [`CONTINUITY_TOLERANCE`]); between
/// layers the nozzle jumps **instantaneously** from the end of one layer to the start of the next,
/// at the start time of the next layer's first segment (the vertical move takes no time, so the
/// time gap between layers is exactly the dwells placed there). A dwell rests at the end of the
/// previous moving segment of its layer, or, when it leads the layer, at the start of the next.
/// Before `start_time` the nozzle rests at the start point and after the end at the end point,
/// with zero velocity. At a joint time the later segment applies.
#[derive(Debug, Clone, PartialEq)]
pub struct NozzlePath {
    start_time: f64,
    pieces: Vec<Piece>,
    layers: Vec<LayerSpan>,
    length: f64,
    duration: f64,
}

impl NozzlePath {
    /// A one-layer path starting at time 0 (see [`from_layers`](Self::from_layers)).
    pub fn new(segments: Vec<Segment>) -> Result<Self, String> {
        Self::from_layers(segments.into_iter().map(|segment| LayeredSegment { segment, layer: 0 }).collect())
    }

    /// A path starting at time 0 from layered segments. Checks: at least one segment; every
    /// segment valid ([`Segment::validate`]); layer indices start at 0 and grow by 0 or 1 from one
    /// segment to the next; every layer has a moving segment; within a layer each moving segment
    /// starts where the previous one ended (within [`CONTINUITY_TOLERANCE`]). Messages name the
    /// segment (0-based index and kind) and the offending value.
    pub fn from_layers(segments: Vec<LayeredSegment>) -> Result<Self, String> {
        if segments.is_empty() {
            return Err("a nozzle path needs at least one segment".into());
        }
        for (i, s) in segments.iter().enumerate() {
            s.segment.validate().map_err(|e| format!("segment {i} ({}): {e}", s.segment.kind()))?;
        }
        check_layer_indices(&segments)?;
        let length: f64 = segments.iter().map(|s| s.segment.length()).sum();
        let extent = segments
            .iter()
            .filter_map(|s| Some(s.segment.start()?.norm().max(s.segment.end()?.norm())))
            .fold(length, f64::max);
        let tolerance = CONTINUITY_TOLERANCE * extent;

        let mut pieces = Vec::with_capacity(segments.len());
        let (mut t, mut s) = (0.0, 0.0);
        for (i, ls) in segments.iter().enumerate() {
            let (start, end) = match (ls.segment.start(), ls.segment.end()) {
                (Some(a), Some(b)) => (a, b),
                _ => {
                    let rest = resting_point(&segments, i);
                    (rest, rest)
                }
            };
            pieces.push(Piece { segment: ls.segment, layer: ls.layer, t0: t, s0: s, start, end });
            t += ls.segment.duration();
            s += ls.segment.length();
        }
        check_continuity(&pieces, tolerance)?;
        let layers = layer_spans(&pieces, tolerance);
        Ok(Self { start_time: 0.0, pieces, layers, length, duration: t })
    }

    /// The same path starting at `start_time` (s, finite).
    pub fn with_start_time(mut self, start_time: f64) -> Result<Self, String> {
        if !start_time.is_finite() {
            return Err(format!("start time = {start_time} s, expected a finite number"));
        }
        let shift = start_time - self.start_time;
        self.start_time = start_time;
        for l in &mut self.layers {
            l.start_time += shift;
            l.end_time += shift;
        }
        Ok(self)
    }

    /// The segments with their layers, in order.
    pub fn segments(&self) -> Vec<LayeredSegment> {
        self.pieces.iter().map(|p| LayeredSegment { segment: p.segment, layer: p.layer }).collect()
    }

    /// Number of segments (dwells included).
    pub fn segment_count(&self) -> usize {
        self.pieces.len()
    }

    /// The layers, in order.
    pub fn layers(&self) -> &[LayerSpan] {
        &self.layers
    }

    /// Time at which the path starts, s.
    pub fn start_time(&self) -> f64 {
        self.start_time
    }

    /// Time at which the path ends: `start_time + duration`, s.
    pub fn end_time(&self) -> f64 {
        self.start_time + self.duration
    }

    /// Sum of the segment durations (moves and dwells), s.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Sum of the segment lengths, m (the instantaneous jumps between layers are not counted).
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Start point of the path.
    pub fn start_point(&self) -> Vector3<f64> {
        self.pieces[0].start
    }

    /// End point of the path.
    pub fn end_point(&self) -> Vector3<f64> {
        self.pieces[self.pieces.len() - 1].end
    }

    /// `(from, to)` of every dwell, absolute times in s (e.g. to pause the inlet between layers).
    pub fn dwell_intervals(&self) -> Vec<(f64, f64)> {
        let t0 = self.start_time;
        self.pieces
            .iter()
            .filter(|p| !p.segment.is_motion())
            .map(|p| (t0 + p.t0, t0 + p.t0 + p.segment.duration()))
            .collect()
    }

    /// Index of the segment active at path-relative time `tau ∈ (0, duration)`: the last one
    /// starting at or before `tau`.
    fn piece_at(&self, tau: f64) -> &Piece {
        &self.pieces[self.pieces.partition_point(|p| p.t0 <= tau).saturating_sub(1)]
    }

    /// Nozzle position at time `t`: the active segment's position at local time `t − t_start`
    /// (the resting point during a dwell, the start point before the start, the end point after
    /// the end). Within [`JUMP_TOLERANCE`] of the path's duration before the nozzle jumps to a
    /// new layer, the new layer's start: a run that lands a step on the jump reaches it up to the
    /// round-off of its accumulated step sizes, from below as well as from above
    /// ([`position_before`](Self::position_before) is the other side).
    pub fn position(&self, t: f64) -> Vector3<f64> {
        let tau = t - self.start_time;
        if tau <= 0.0 {
            return self.start_point();
        }
        if tau >= self.duration {
            return self.end_point();
        }
        if let Some(next) = self.jump_ahead(tau) {
            return next.start;
        }
        let p = self.piece_at(tau);
        p.segment.position_at(tau - p.t0).unwrap_or(p.start)
    }

    /// The first segment of a new layer when it starts less than [`JUMP_TOLERANCE`] of the
    /// path's duration after the path-relative time `tau` (see [`position`](Self::position)).
    fn jump_ahead(&self, tau: f64) -> Option<&Piece> {
        let slack = JUMP_TOLERANCE * self.duration.max(1.0);
        let i = self.pieces.partition_point(|p| p.t0 <= tau);
        let next = self.pieces.get(i)?;
        (i > 0 && next.layer != self.pieces[i - 1].layer && next.t0 - tau <= slack).then_some(next)
    }

    /// The limit of the position from before `t`: the same as [`position`](Self::position) except
    /// at the instant the nozzle jumps to a new layer, where it is the end of the layer it leaves
    /// (a step that ends there sees no jump; the next one starts on the new layer). "At" is
    /// within [`JUMP_TOLERANCE`] of the path's duration after the jump: the round-off of the
    /// accumulated step sizes of a run that lands a step on it.
    pub fn position_before(&self, t: f64) -> Vector3<f64> {
        let tau = t - self.start_time;
        if tau <= 0.0 {
            return self.start_point();
        }
        if tau > self.duration {
            return self.end_point();
        }
        let slack = JUMP_TOLERANCE * self.duration.max(1.0);
        let i = self.pieces.partition_point(|p| p.t0 < tau).saturating_sub(1);
        let i = match (i.checked_sub(1), self.pieces[i]) {
            (Some(j), p) if p.layer != self.pieces[j].layer && tau - p.t0 <= slack => j,
            _ => i,
        };
        let p = &self.pieces[i];
        p.segment.position_at((tau - p.t0).min(p.segment.duration())).unwrap_or(p.end)
    }

    /// The instants the nozzle jumps to layers 1, 2, …: the start times of their first segments
    /// (a leading dwell included), s.
    pub fn layer_change_times(&self) -> Vec<f64> {
        self.layers[1..].iter().map(|l| self.start_time + self.pieces[l.first_segment].t0).collect()
    }

    /// Nozzle velocity at time `t`: the active segment's (zero during a dwell, before the start
    /// and from the end on; at the start time, the first segment's).
    pub fn velocity(&self, t: f64) -> Vector3<f64> {
        let tau = t - self.start_time;
        if !(tau >= 0.0 && tau < self.duration) {
            return Vector3::zeros();
        }
        let p = self.piece_at(tau);
        p.segment.velocity_at(tau - p.t0)
    }

    /// Arc length travelled by time `t`: `s(t) = s_0 + v (t − t_0)` on the active move, constant
    /// during a dwell, 0 before the start and [`length`](Self::length) after the end.
    pub fn arc_length(&self, t: f64) -> f64 {
        let tau = t - self.start_time;
        if tau <= 0.0 {
            return 0.0;
        }
        if tau >= self.duration {
            return self.length;
        }
        let p = self.piece_at(tau);
        p.s0 + (p.segment.speed() * (tau - p.t0)).min(p.segment.length())
    }

    /// First time at which the arc length reaches `s` (clamped to `[0, length]`): the inverse of
    /// [`arc_length`](Self::arc_length), `t = t_0 + (s − s_0)/v` on the segment holding `s`; at
    /// the arc length of a dwell, the time the dwell starts.
    pub fn time_at_arc_length(&self, s: f64) -> f64 {
        let s = s.clamp(0.0, self.length);
        let i = self.pieces.partition_point(|p| p.s0 + p.segment.length() < s).min(self.pieces.len() - 1);
        let p = &self.pieces[i];
        let local = if p.segment.is_motion() { ((s - p.s0) / p.segment.speed()).max(0.0) } else { 0.0 };
        self.start_time + p.t0 + local.min(p.segment.duration())
    }

    /// Layer the nozzle is on at time `t` (layer 0 before the start, the last layer after the end;
    /// during a dwell between layers, the layer it follows).
    pub fn layer_of(&self, t: f64) -> usize {
        let tau = t - self.start_time;
        if tau <= 0.0 {
            return 0;
        }
        if tau >= self.duration {
            return self.layers.len() - 1;
        }
        self.piece_at(tau).layer
    }

    /// Segment `i` with its layer, start time (absolute, s) and start arc length (m).
    pub(super) fn piece(&self, i: usize) -> (Segment, usize, f64, f64) {
        let p = &self.pieces[i];
        (p.segment, p.layer, self.start_time + p.t0, p.s0)
    }

    /// The path moved by `offset`.
    pub fn translated(&self, offset: Vector3<f64>) -> Self {
        let mut out = self.clone();
        for p in &mut out.pieces {
            p.segment = p.segment.translated(offset);
            p.start += offset;
            p.end += offset;
        }
        out
    }

    /// This path followed by `other`, whose first layer continues this path's last layer (so
    /// `other` must start where this path ends) and whose later layers follow. `other`'s start
    /// time is ignored; the result starts when this path does.
    pub fn append(&self, other: &NozzlePath) -> Result<Self, String> {
        let last = self.layers.len() - 1;
        self.joined(other, last, None)
    }

    /// This path followed by a dwell of `time_gap` s (none if 0) and then `other` as new layers:
    /// `other`'s layer 0 becomes layer `layer_count`; the nozzle jumps to `other`'s start.
    pub fn stack(&self, other: &NozzlePath, time_gap: f64) -> Result<Self, String> {
        if !(time_gap.is_finite() && time_gap >= 0.0) {
            return Err(format!("time gap = {time_gap} s, expected a finite number ≥ 0"));
        }
        let gap = (time_gap > 0.0).then_some(Segment::Dwell { duration: time_gap });
        self.joined(other, self.layers.len(), gap)
    }

    /// This path followed by a dwell of `duration` s in its last layer.
    pub fn then_dwell(&self, duration: f64) -> Result<Self, String> {
        let mut segments = self.segments();
        let layer = self.layers.len() - 1;
        segments.push(LayeredSegment { segment: Segment::Dwell { duration }, layer });
        Self::from_layers(segments).and_then(|p| p.with_start_time(self.start_time))
    }

    fn joined(&self, other: &NozzlePath, first_layer: usize, gap: Option<Segment>) -> Result<Self, String> {
        let mut segments = self.segments();
        let last = self.layers.len() - 1;
        segments.extend(gap.map(|segment| LayeredSegment { segment, layer: last }));
        segments.extend(other.segments().into_iter().map(|s| LayeredSegment { layer: s.layer + first_layer, ..s }));
        Self::from_layers(segments).and_then(|p| p.with_start_time(self.start_time))
    }
}

/// Where the nozzle rests during the dwell `i`: the end of the previous moving segment of its
/// layer, else the start of the next one (a layer always has one: [`check_layer_indices`]).
fn resting_point(segments: &[LayeredSegment], i: usize) -> Vector3<f64> {
    let layer = segments[i].layer;
    let before = segments[..i].iter().rev().take_while(|s| s.layer == layer).find_map(|s| s.segment.end());
    let after = || segments[i + 1..].iter().take_while(|s| s.layer == layer).find_map(|s| s.segment.start());
    before.or_else(after).unwrap_or_else(Vector3::zeros)
}

/// Layers start at 0, grow by 0 or 1, and each has a moving segment.
fn check_layer_indices(segments: &[LayeredSegment]) -> Result<(), String> {
    if segments[0].layer != 0 {
        return Err(format!(
            "segment 0 ({}): layer {}, expected the first layer to be 0",
            segments[0].segment.kind(),
            segments[0].layer
        ));
    }
    for (i, w) in segments.windows(2).enumerate() {
        let (a, b) = (w[0].layer, w[1].layer);
        if b != a && b != a + 1 {
            return Err(format!(
                "segment {} ({}): layer {b} after layer {a}, expected layer {a} or {}",
                i + 1,
                w[1].segment.kind(),
                a + 1
            ));
        }
    }
    let layers = segments[segments.len() - 1].layer + 1;
    for layer in 0..layers {
        if !segments.iter().any(|s| s.layer == layer && s.segment.is_motion()) {
            return Err(format!("layer {layer} has no line or arc (only dwells), expected at least one move"));
        }
    }
    Ok(())
}

/// Consecutive moving segments of a layer join within `tolerance`.
fn check_continuity(pieces: &[Piece], tolerance: f64) -> Result<(), String> {
    let mut previous: Option<(usize, &Piece)> = None;
    for (i, p) in pieces.iter().enumerate() {
        if !p.segment.is_motion() {
            continue;
        }
        if let Some((j, q)) = previous.filter(|(_, q)| q.layer == p.layer) {
            let gap = (p.start - q.end).norm();
            if gap > tolerance {
                return Err(format!(
                    "segment {i} ({}) starts at {}, {gap:.3e} m from the end {} of segment {j} ({}) in layer {}; \
                     consecutive segments of a layer must join (tolerance {tolerance:.1e} m); \
                     only a new layer may start elsewhere",
                    p.segment.kind(),
                    show_point(&p.start),
                    show_point(&q.end),
                    q.segment.kind(),
                    p.layer
                ));
            }
        }
        previous = Some((i, p));
    }
    Ok(())
}

fn layer_spans(pieces: &[Piece], tolerance: f64) -> Vec<LayerSpan> {
    let mut spans: Vec<LayerSpan> = Vec::new();
    let mut first = 0;
    for i in 0..pieces.len() {
        if i + 1 < pieces.len() && pieces[i + 1].layer == pieces[i].layer {
            continue;
        }
        let range = &pieces[first..=i];
        let moves: Vec<&Piece> = range.iter().filter(|p| p.segment.is_motion()).collect();
        let (a, b) = (moves[0], moves[moves.len() - 1]);
        spans.push(LayerSpan {
            index: pieces[i].layer,
            first_segment: first,
            end_segment: i + 1,
            start_time: a.t0,
            end_time: b.t0 + b.segment.duration(),
            start_arc_length: a.s0,
            length: moves.iter().map(|p| p.segment.length()).sum(),
            closed: (a.start - b.end).norm() <= tolerance,
        });
        first = i + 1;
    }
    spans
}
