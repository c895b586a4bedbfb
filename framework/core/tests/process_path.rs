//! Nozzle paths and inlet rates (strata::process) against closed forms.

use nalgebra::Vector3;
use std::f64::consts::{FRAC_PI_2, PI};
use strata::process::{
    LayeredSegment, NozzleMotion, NozzlePath, RateSchedule, Segment, arc, chord_error_bound, circle, flow_rate, layers,
    line, polyline, round_inlet_velocity, rounded_rectangle, slot_inlet_velocity, stations_by_time,
};

/// Closed forms are evaluated with a few flops of rounding on numbers of order 1: 1e-12 relative
/// leaves a margin of ~10⁴ over the round-off and still catches any wrong formula.
const CLOSED_FORM: f64 = 1e-12;

fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z)
}

fn assert_close(a: Vector3<f64>, b: Vector3<f64>, scale: f64, what: &str) {
    assert!((a - b).norm() <= CLOSED_FORM * scale, "{what}: {a:?} vs {b:?} (|diff| = {:e})", (a - b).norm());
}

#[test]
fn line_position_and_velocity_match_the_closed_form() {
    let (a, b, speed, t0) = (v(0.1, -0.2, 0.01), v(0.7, 0.6, 0.01), 0.05, 2.0);
    let path = line(a, b, speed).unwrap().with_start_time(t0).unwrap();
    let length = (b - a).norm();
    let direction = (b - a) / length;
    assert!((path.duration() - length / speed).abs() <= CLOSED_FORM * path.duration());
    for k in 0..=20 {
        let tau = path.duration() * k as f64 / 20.0;
        let t = t0 + tau;
        assert_close(path.position(t), a + direction * (speed * tau), 1.0, &format!("position at t = {t}"));
        if k < 20 {
            assert_close(path.velocity(t), direction * speed, speed, &format!("velocity at t = {t}"));
        }
    }
    // Rest before the start and after the end.
    assert_eq!(path.position(t0 - 1.0), a);
    assert_eq!(path.position(path.end_time() + 1.0), b);
    assert_eq!(path.velocity(t0 - 1.0), Vector3::zeros());
    assert_eq!(path.velocity(path.end_time() + 1.0), Vector3::zeros());
}

#[test]
fn arc_position_and_velocity_match_the_closed_form() {
    // Clockwise (negative sweep) arc of 3/4 turn.
    let (c, r, a0, sweep, speed) = (v(0.3, 0.4, 0.02), 0.25, 0.3, -1.5 * PI, 0.08);
    let path = arc(c, r, a0, sweep, speed).unwrap();
    assert!((path.length() - r * sweep.abs()).abs() <= CLOSED_FORM * path.length());
    for k in 0..=30 {
        let t = path.duration() * k as f64 / 30.0;
        let theta = a0 - speed * t / r;
        let x = c + v(r * theta.cos(), r * theta.sin(), 0.0);
        assert_close(path.position(t), x, 1.0, &format!("arc position at t = {t}"));
        if k < 30 {
            let u = -v(-theta.sin(), theta.cos(), 0.0) * speed;
            assert_close(path.velocity(t), u, speed, &format!("arc velocity at t = {t}"));
        }
    }
}

#[test]
fn rounded_rectangle_length_area_and_orientation() {
    let (a, b, z, speed) = (0.6, 0.4, 0.015, 0.05);
    let center = v(1.0, 2.0, z);
    for r in [0.0, 0.05, 0.2] {
        let path = rounded_rectangle(center, a, b, r, speed).unwrap();
        let expected = 2.0 * (a + b) - (8.0 - 2.0 * PI) * r;
        assert!((path.length() - expected).abs() <= CLOSED_FORM * expected, "r = {r}: {} vs {expected}", path.length());
        // Starts mid-way along the +x side, moving in +y, and is closed.
        assert_close(path.start_point(), center + v(a / 2.0, 0.0, 0.0), 1.0, "start point");
        assert_close(path.velocity(0.0), v(0.0, speed, 0.0), speed, "initial velocity");
        assert!(path.layers()[0].closed);
        // Counter-clockwise: the shoelace area of the stations is positive and, the polygon being
        // inscribed, smaller than the exact area a·b − (4 − π) r² by at most perimeter × chord error.
        let spacing = 0.01;
        let stations = path.stations(spacing).unwrap();
        let p = &stations[0].stations;
        let area: f64 =
            p.windows(2).map(|w| w[0].position.x * w[1].position.y - w[1].position.x * w[0].position.y).sum::<f64>()
                / 2.0;
        let exact = a * b - (4.0 - PI) * r * r;
        let deficit = if r > 0.0 { expected * chord_error_bound(r, spacing) } else { 0.0 };
        // The shoelace sum of ~100 terms of order 2 m² rounds at ~1e-13 m².
        let rounding = 1e-12;
        assert!(
            area <= exact + rounding && area >= exact - deficit - rounding,
            "r = {r}: area {area} vs {exact} (deficit ≤ {deficit:e})"
        );
    }
    assert!(rounded_rectangle(center, a, b, 0.21, speed).unwrap_err().contains("corner radius = 0.21"));
}

#[test]
fn layers_stack_the_loop_with_the_time_gap() {
    let (z0, dz, gap, n, speed) = (0.01, 0.008, 5.0, 4, 0.05);
    let one = circle(v(0.0, 0.0, z0), 0.1, speed).unwrap().with_start_time(1.0).unwrap();
    let path = layers(&one, n, dz, gap).unwrap();
    let t_layer = one.duration();
    assert_eq!(path.layers().len(), n);
    assert!((path.duration() - (n as f64 * t_layer + (n - 1) as f64 * gap)).abs() <= CLOSED_FORM * path.duration());
    for (k, span) in path.layers().iter().enumerate() {
        let z = z0 + k as f64 * dz;
        let start = 1.0 + k as f64 * (t_layer + gap);
        assert_eq!(span.index, k);
        assert!((span.start_time - start).abs() <= CLOSED_FORM * start, "layer {k} starts at {}", span.start_time);
        assert!((span.end_time - (start + t_layer)).abs() <= CLOSED_FORM * start);
        assert!(span.closed);
        let mid = start + t_layer / 3.0;
        assert_eq!(path.layer_of(mid), k);
        assert!((path.position(mid).z - z).abs() <= CLOSED_FORM, "layer {k} at z = {}", path.position(mid).z);
        if k + 1 < n {
            // During the gap: at rest at the end of layer k, still layer k.
            let during = span.end_time + gap / 2.0;
            assert_eq!(path.velocity(during), Vector3::zeros());
            assert_eq!(path.layer_of(during), k);
            assert_close(path.position(during), v(0.1, 0.0, z), 1.0, "resting point");
            assert!((path.layers()[k + 1].start_time - span.end_time - gap).abs() <= CLOSED_FORM * start);
        }
    }
    let dwells = path.dwell_intervals();
    assert_eq!(dwells.len(), n - 1);
    assert!((dwells[0].1 - dwells[0].0 - gap).abs() <= CLOSED_FORM * gap);
    assert!(layers(&path, 2, dz, gap).unwrap_err().contains("has 4 layers, expected one"));
}

#[test]
fn time_at_arc_length_inverts_arc_length() {
    let rect = rounded_rectangle(v(0.0, 0.0, 0.0), 0.5, 0.3, 0.05, 0.04).unwrap();
    let path = layers(&rect, 3, 0.01, 7.0).unwrap().with_start_time(-3.0).unwrap();
    let dwells = path.dwell_intervals();
    for k in 0..=500 {
        let s = path.length() * k as f64 / 500.0;
        let t = path.time_at_arc_length(s);
        assert!(
            (path.arc_length(t) - s).abs() <= CLOSED_FORM * path.length(),
            "s = {s}: arc_length(t) = {}",
            path.arc_length(t)
        );
        let t = path.start_time() + path.duration() * k as f64 / 500.0;
        if !dwells.iter().any(|&(a, b)| t > a && t < b) {
            let back = path.time_at_arc_length(path.arc_length(t));
            assert!((back - t).abs() <= CLOSED_FORM * path.end_time(), "t = {t}: {back}");
        }
    }
    // At the arc length of a dwell, the time the dwell starts.
    let s_end_0 = path.layers()[0].length;
    assert!((path.time_at_arc_length(s_end_0) - dwells[0].0).abs() <= CLOSED_FORM * path.end_time());
}

#[test]
fn stations_are_spaced_within_the_request_and_within_the_chord_bound() {
    let (r, spacing) = (0.08, 0.013);
    let rect = rounded_rectangle(v(0.2, 0.1, 0.005), 0.5, 0.3, r, 0.04).unwrap();
    let path = layers(&rect, 2, 0.01, 3.0).unwrap();
    let all = path.stations(spacing).unwrap();
    assert_eq!(all.len(), 2);
    let bound = chord_error_bound(r, spacing);
    let mut worst: f64 = 0.0;
    for (k, layer) in all.iter().enumerate() {
        let s = &layer.stations;
        assert!(layer.closed && layer.layer == k);
        assert_eq!(s[0].arc_length, 0.0);
        assert!((s[s.len() - 1].arc_length - path.layers()[k].length).abs() <= CLOSED_FORM);
        assert_close(s[0].position, s[s.len() - 1].position, 1.0, "closed layer");
        for st in s {
            assert_eq!(st.layer, k);
            assert!((st.tangent.norm() - 1.0).abs() <= CLOSED_FORM && st.tangent.z == 0.0);
            assert_close(st.position, path.position(st.time), 1.0, "station position vs time");
            // Stations sit on the layer, at z0 + k dz.
            assert!((st.position.z - (0.005 + 0.01 * k as f64)).abs() <= CLOSED_FORM);
        }
        for w in s.windows(2) {
            // Equal division of a segment: ≤ spacing up to rounding (1e-12 relative).
            assert!(
                w[1].arc_length - w[0].arc_length <= spacing * (1.0 + CLOSED_FORM),
                "step {}",
                w[1].arc_length - w[0].arc_length
            );
            assert!(w[1].arc_length > w[0].arc_length);
            // Chord error: the true path at mid-time against the chord (for a circle the farthest
            // point from the chord is the mid-point).
            let mid = path.position((w[0].time + w[1].time) / 2.0);
            let d = w[1].position - w[0].position;
            let off = mid - w[0].position;
            let error = (off - d * (off.dot(&d) / d.norm_squared())).norm();
            worst = worst.max(error);
            assert!(error <= bound * (1.0 + 1e-9) + 1e-15, "chord error {error:e} > bound {bound:e}");
        }
    }
    // The bound is tight: the corner arcs (length π r/2 = 0.126 m, 10 intervals of 0.0126 m)
    // have a sagitta within 10% of it.
    assert!(worst >= 0.9 * bound, "worst chord error {worst:e} vs bound {bound:e}");
    // A sharp corner is a station with the mitre tangent.
    let square = polyline(&[v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(1.0, 1.0, 0.0)], 0.1).unwrap();
    let s = &square.stations(0.3).unwrap()[0];
    assert!(!s.closed);
    let corner = s.stations.iter().find(|st| (st.position - v(1.0, 0.0, 0.0)).norm() < 1e-15).unwrap();
    assert_close(corner.tangent, v(1.0, 1.0, 0.0).normalize(), 1.0, "mitre tangent");
    // Each leg: ceil(1/0.3) = 4 intervals, 5 stations; the corner is shared.
    assert_eq!(s.stations.len(), 5 + 5 - 1);
}

#[test]
fn invalid_segments_are_named_in_the_error() {
    let e = line(v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), 0.0).unwrap_err();
    assert!(e.contains("segment 0 (line)") && e.contains("speed = 0"), "{e}");
    let e = arc(v(0.0, 0.0, 0.0), f64::NAN, 0.0, 1.0, 0.1).unwrap_err();
    assert!(e.contains("segment 0 (arc)") && e.contains("radius = NaN"), "{e}");
    let e = line(v(0.0, f64::NAN, 0.0), v(1.0, 0.0, 0.0), 0.1).unwrap_err();
    assert!(e.contains("from = (0, NaN, 0)"), "{e}");
    let e = NozzlePath::new(vec![
        Segment::Line { from: v(0.0, 0.0, 0.0), to: v(1.0, 0.0, 0.0), speed: 0.1 },
        Segment::Dwell { duration: 2.0 },
        Segment::Line { from: v(1.0, 0.001, 0.0), to: v(2.0, 0.0, 0.0), speed: 0.1 },
    ])
    .unwrap_err();
    assert!(e.contains("segment 2 (line) starts at (1, 0.001, 0)") && e.contains("segment 0 (line)"), "{e}");
    let e = NozzlePath::new(vec![Segment::Dwell { duration: -1.0 }]).unwrap_err();
    assert!(e.contains("segment 0 (dwell): duration = -1"), "{e}");
    // A new layer may start elsewhere; skipping a layer index may not.
    let seg = |x: f64| Segment::Line { from: v(x, 0.0, 0.0), to: v(x + 1.0, 0.0, 0.0), speed: 0.1 };
    assert!(
        NozzlePath::from_layers(vec![
            LayeredSegment { segment: seg(0.0), layer: 0 },
            LayeredSegment { segment: seg(5.0), layer: 1 }
        ])
        .is_ok()
    );
    let e = NozzlePath::from_layers(vec![
        LayeredSegment { segment: seg(0.0), layer: 0 },
        LayeredSegment { segment: seg(1.0), layer: 2 },
    ])
    .unwrap_err();
    assert!(e.contains("segment 1 (line): layer 2 after layer 0"), "{e}");
    // Stations need horizontal tangents.
    let e = line(v(0.0, 0.0, 0.0), v(0.0, 0.0, 1.0), 0.1).unwrap().stations(0.1).unwrap_err();
    assert!(e.contains("vertical"), "{e}");
    assert!(circle(v(0.0, 0.0, 0.0), 1.0, 1.0).unwrap().stations(0.0).unwrap_err().contains("spacing = 0"));
}

#[test]
fn append_and_stack_number_the_layers() {
    let a = line(v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), 0.5).unwrap();
    let b = arc(v(1.0, 0.5, 0.0), 0.5, -FRAC_PI_2, PI, 0.5).unwrap();
    let joined = a.append(&b).unwrap();
    assert_eq!(joined.layers().len(), 1);
    assert!((joined.length() - (1.0 + 0.5 * PI)).abs() <= CLOSED_FORM);
    let stacked = joined.stack(&joined.translated(v(0.0, 0.0, 0.01)), 4.0).unwrap();
    assert_eq!(stacked.layers().len(), 2);
    assert!((stacked.layers()[1].start_time - stacked.layers()[0].end_time - 4.0).abs() <= CLOSED_FORM * 10.0);
    let e = b.append(&a).unwrap_err();
    assert!(e.contains("must join"), "{e}");
}

/// At a jump between layers (no time gap), a time within `JUMP_TOLERANCE` of the path's duration
/// on either side of the change is the jump's instant: `position` is the new layer's start and
/// `position_before` the old layer's end, whether the run's accumulated time reached the change
/// from below or from above by round-off; a time further away (1e-6 s, far beyond the round-off
/// of a run's sum of steps, ~1e-15 s per step) is on its own layer.
#[test]
fn a_time_at_a_jump_up_to_round_off_is_the_jump() {
    let first = line(v(0.0, 0.0, 0.02), v(0.2, 0.0, 0.02), 0.05).unwrap();
    let path = first.stack(&first.translated(v(0.0, 0.0, 0.02)), 0.0).unwrap().with_start_time(0.6).unwrap();
    let change = path.layer_change_times()[0];
    let (old_end, new_start) = (v(0.2, 0.0, 0.02), v(0.0, 0.0, 0.04));
    for round_off in [-4e-15, 0.0, 4e-15] {
        let t = change + round_off;
        assert_close(path.position(t), new_start, 1.0, &format!("position at change {round_off:+e} s"));
        assert_close(path.position_before(t), old_end, 1.0, &format!("position before change {round_off:+e} s"));
    }
    let before = path.position(change - 1e-6);
    assert!((before - old_end).norm() < 1e-6 && before.x < 0.2, "1e-6 s before the jump: {before:?}");
    let after = path.position_before(change + 1e-6);
    assert!((after - new_start).norm() < 1e-6 && after.x > 0.0, "1e-6 s after the jump: {after:?}");
}

/// A helix as a plain function of time, for the default (central-difference) velocity.
struct Helix;

impl NozzleMotion for Helix {
    fn position(&self, t: f64) -> Result<Vector3<f64>, String> {
        Ok(v(t.cos(), t.sin(), 0.1 * t))
    }
}

#[test]
fn default_velocity_and_stations_by_time() {
    for t in [0.0, 0.7, 3.0, 40.0] {
        let u = Helix.velocity(t).unwrap();
        // Central difference with h ≈ 6e-6 max(|t|, 1): truncation h²/6 |x'''| ≈ 6e-12 max(t², 1)
        // plus rounding ε/h ≈ 4e-11; 1e-9 max(t², 1) bounds both.
        let tolerance = 1e-9 * t.abs().max(1.0).powi(2);
        assert!((u - v(-t.sin(), t.cos(), 0.1)).norm() <= tolerance, "t = {t}: {u:?}");
    }
    let path = line(v(0.0, 0.0, 0.0), v(0.0, 2.0, 0.0), 0.5).unwrap();
    let s = stations_by_time(&path, -1.0, 5.0, 0.25).unwrap();
    assert_eq!(s.len(), 25);
    // At rest before 0 and after 4: the tangent is carried over from the moving stations.
    assert!(s.iter().all(|st| st.tangent == v(0.0, 1.0, 0.0)));
    assert!((s[24].arc_length - 2.0).abs() <= CLOSED_FORM);
    assert!(stations_by_time(&path, 6.0, 7.0, 0.1).unwrap_err().contains("does not move horizontally"));
}

#[test]
fn rate_schedule_ramps_pauses_and_stops() {
    let q = 2e-4;
    let rate = RateSchedule::new(1.0, 20.0, 2.0, q).unwrap().with_pause(8.0, 10.0).unwrap();
    let expected = [
        (0.5, 0.0),
        (1.0, 0.0),
        (2.0, 0.5 * q),
        (3.0, q),
        (7.9, q),
        (8.0, 0.0),
        (9.9, 0.0),
        (10.5, 0.25 * q),
        (12.5, q),
        (19.9, q),
        (20.0, 0.0),
    ];
    for (t, want) in expected {
        let got = rate.at(t);
        assert!((got - want).abs() <= CLOSED_FORM * q, "Q({t}) = {got}, expected {want}");
    }
    assert_eq!(RateSchedule::constant(3.0).unwrap().at(-1e9), 3.0);
    assert!(RateSchedule::new(0.0, 1.0, 0.0, -1.0).unwrap_err().contains("rate = -1"));
    assert!(RateSchedule::new(2.0, 1.0, 0.0, 1.0).unwrap_err().contains("stop = 1"));
    // numerics §12: Q = k_Q v h d, v_in = Q/d (slot), Q/(π d²/4) (round).
    let qf = flow_rate(1.2, 0.05, 0.01, 0.02);
    assert!((qf - 1.2e-5).abs() <= CLOSED_FORM * qf);
    assert!((slot_inlet_velocity(qf, 0.02) - 6e-4).abs() <= CLOSED_FORM * 6e-4);
    let round = round_inlet_velocity(PI * 0.01, 0.2);
    assert!((round - 1.0).abs() <= CLOSED_FORM);
}
