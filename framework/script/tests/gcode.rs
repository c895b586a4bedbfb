//! G-code toolpaths (strata::process::parse_gcode) against the equivalent rhai process script:
//! the same positions, velocities, layers and rates at sampled times (to round-off), the same
//! extruded amounts over steps; a dwell deposits nothing; the 2D section mapping; bad G-code is a
//! `file:line:` error naming what is allowed.

use strata::process::{GcodeOptions, InletRate, NozzleMotion, Plane, ProcessPath, ProcessProgram, Travel, parse_gcode};
use strata_script::load_process_source;

/// Positions in m of order 0.1 from mm × 0.001 on one side and rhai literals on the other, times
/// from sums of a few quotients: equal to a few roundings; 1e-13 absolute (m, s, m³) is a margin
/// of ~10² over them and far below any real difference.
const ROUND_OFF: f64 = 1e-13;

/// Two layers: an L with a dwell at its corner and a faster leg back, then a move up by 10 mm and
/// a last leg in relative coordinates; E at 50 per second on every printing move, so the rate is
/// one constant `Q = 50 · volume_per_e` with the inlet closed during the dwell and the travel.
const GCODE: &str = "\
; two layers, mm
G21
G90
M82
G0 X0 Y0 Z10 F3000          ; places the nozzle (no time)
G1 X100 Y0 E100             ; 0.1 m at 0.05 m/s: 0-2 s
G1 Y50 E150                 ; 0.05 m: 2-3 s
G4 P500                     ; dwell 3-3.5 s
G92 E0
G1 X0 E50 F6000             ; 0.1 m at 0.1 m/s: 3.5-4.5 s
G0 Z20 F600                 ; up 10 mm at 0.01 m/s: 4.5-5.5 s, starts layer 1
G91
M83
G1 X50 E50 F3000            ; 0.05 m: 5.5-6.5 s
";

/// The same toolpath built by the rhai helpers.
const RHAI: &str = "\
let a = line([0.0, 0.0, 0.01], [0.1, 0.0, 0.01], 0.05) + line([0.1, 0.0, 0.01], [0.1, 0.05, 0.01], 0.05);
let a = a.dwell(0.5) + line([0.1, 0.05, 0.01], [0.0, 0.05, 0.01], 0.1);
let b = line([0.0, 0.05, 0.01], [0.0, 0.05, 0.02], 0.01) + line([0.0, 0.05, 0.02], [0.05, 0.05, 0.02], 0.05);
let path = stack(a, b, 0.0);
let rate = ramp(0.0, 6.5, 0.0, 50.0 * 2e-9).pause(3.0, 3.5).pause(4.5, 5.5);
";

/// m³ per unit of E (a 2 mm² filament, E in mm).
const VOLUME_PER_E: f64 = 2e-9;

fn rhai() -> ProcessProgram {
    load_process_source(RHAI, "same.rhai").unwrap()
}

fn times() -> Vec<f64> {
    let mut t: Vec<f64> = (-50..=700).map(|k| k as f64 * 0.01 + 0.003).collect();
    t.extend([0.0, 2.0, 3.0, 3.5, 4.5, 5.5, 6.5, 7.0]);
    t
}

#[test]
fn gcode_path_and_rate_equal_the_rhai_ones() {
    let g = parse_gcode(GCODE, "two.gcode", GcodeOptions::new(Plane::Space)).unwrap();
    let program = rhai();
    let Some(ProcessPath::Segments(r)) = &program.path else { panic!("a segment path") };
    let p = g.path();
    assert_eq!(p.segment_count(), r.segment_count());
    assert_eq!(p.layers().len(), 2);
    assert_eq!(r.layers().len(), 2);
    assert!((p.duration() - 6.5).abs() < ROUND_OFF && (p.length() - r.length()).abs() < ROUND_OFF);
    let q = g.rate(VOLUME_PER_E).unwrap();
    let rr = program.rate.as_ref().unwrap();
    for t in times() {
        let (a, b) = (p.position(t), r.position(t));
        assert!((a - b).norm() < ROUND_OFF, "t = {t}: G-code at {a:?}, rhai at {b:?}");
        assert!((p.velocity(t) - r.velocity(t)).norm() < ROUND_OFF, "t = {t}: velocity");
        assert_eq!(p.layer_of(t), r.layer_of(t), "t = {t}: layer");
        let (qa, qb) = (q.rate(t).unwrap(), rr.rate(t).unwrap());
        assert!((qa - qb).abs() < ROUND_OFF * 1e-6, "t = {t}: rate {qa} against {qb}");
    }
    // over steps of 0.07 s (some hold a joint, the dwell's ends or the travel's)
    let mut total = 0.0;
    for k in 0..100 {
        let (t0, t1) = (k as f64 * 0.07 - 0.2, (k + 1) as f64 * 0.07 - 0.2);
        let (a, b) = (q.extruded(t0, t1).unwrap(), rr.extruded(t0, t1).unwrap());
        assert!((a - b).abs() < ROUND_OFF * 1e-6, "[{t0}, {t1}]: {a} against {b}");
        total += a;
    }
    let e_total = 100.0 + 50.0 + 50.0 + 50.0;
    assert!((total - e_total * VOLUME_PER_E).abs() < ROUND_OFF * 1e-6, "{total}");
    assert_eq!(g.total_extrusion(), e_total);
}

#[test]
fn a_dwell_and_a_travel_deposit_nothing() {
    let g = parse_gcode(GCODE, "two.gcode", GcodeOptions::new(Plane::Space)).unwrap();
    let q = g.rate(VOLUME_PER_E).unwrap();
    assert_eq!(g.path().dwell_intervals(), vec![(3.0, 3.5)]);
    assert_eq!(q.extruded(3.0, 3.5).unwrap(), 0.0);
    assert_eq!(q.extruded(4.5, 5.5).unwrap(), 0.0);
    assert_eq!(q.rate(3.2).unwrap(), 0.0);
    assert_eq!(g.path().travelled(3.0, 3.5).unwrap(), 0.0);
    assert_eq!(g.path().position(3.2), g.path().position(3.0));
}

#[test]
fn units_and_the_2d_section() {
    // inches by G20, F in inches per minute; the section maps (X, Z) to (x, y)
    let g = parse_gcode("G20\nG0 X0 Y1 Z1\nG1 X10 F60 E2\nG4 S1.5\n", "in.gcode", GcodeOptions::new(Plane::Section))
        .unwrap();
    let p = g.path();
    assert!((p.end_point() - strata::process::Vector3::new(0.254, 0.0254, 0.0)).norm() < ROUND_OFF);
    assert!((p.duration() - (10.0 + 1.5)).abs() < ROUND_OFF, "10 in at 1 in/s, then 1.5 s");
    // the scene's unit before any G20/G21
    let mut metres = GcodeOptions::new(Plane::Space);
    metres.unit = GcodeOptions::unit_from_word("m").unwrap();
    let g = parse_gcode("G0 X0 Y0 Z0\nG1 X0.2 F3\n", "m.gcode", metres).unwrap();
    assert!((g.path().length() - 0.2).abs() < ROUND_OFF && (g.path().duration() - 4.0).abs() < ROUND_OFF);
}

#[test]
fn bad_gcode_names_file_line_and_what_is_allowed() {
    let place = "G0 X0 Y0 Z0 F600\n";
    for (body, plane, says) in [
        (
            "G28\n",
            Plane::Space,
            "bad.gcode:2: `G28` is not supported; allowed are G0, G1 (moves), G2/G3 (arcs in XY by I, J), G4 (dwell)",
        ),
        ("M104 S200\n", Plane::Space, "bad.gcode:2: `M104` is not supported; allowed are G0, G1"),
        ("G5 X1 Y1\n", Plane::Space, "bad.gcode:2: `G5` is not supported"),
        ("G1 X1.2.3\n", Plane::Space, "bad.gcode:2: `X1.2.3`: `1.2.3` is not a number"),
        ("G1 X1,5\n", Plane::Space, "bad.gcode:2: `X1,5`: `1,5` is not a number"),
        ("G1 X10 Q5\n", Plane::Space, "bad.gcode:2: `G1` does not take `Q`; allowed: X, Y, Z, E, F"),
        (
            "G0 X10 E1\n",
            Plane::Space,
            "bad.gcode:2: `G0` does not take `E`; allowed: X, Y, Z, F (G0 is a travel move: use G1 to extrude)",
        ),
        ("G1 X10 E5\nG1 X20 E4\n", Plane::Space, "bad.gcode:3: E goes back by 1 (a retraction)"),
        ("G1 E5\n", Plane::Space, "bad.gcode:2: E advances without a move"),
        ("G92 X0\n", Plane::Space, "bad.gcode:2: `G92` does not take `X`; allowed: E (G92 resets E only"),
        ("G4 P1 S1\n", Plane::Space, "bad.gcode:2: `G4` takes one of P (milliseconds) or S (seconds)"),
        ("G1 X10 F0\n", Plane::Space, "bad.gcode:2: `F0`: the feed rate must be > 0"),
        (
            "G1 X10 Y5\n",
            Plane::Section,
            "bad.gcode:2: Y = 0.005 m, but a 2D scene reads the G-code as a longitudinal section",
        ),
        ("G1 X10 (unclosed\n", Plane::Space, "bad.gcode:2: comment `(` not closed"),
        ("G90 G1 X10\n", Plane::Space, "bad.gcode:2: `G1`: one command per line"),
    ] {
        let source = format!("{place}{body}");
        let e = parse_gcode(&source, "bad.gcode", GcodeOptions::new(plane)).unwrap_err();
        assert!(e.contains(says), "{body:?}: {e}");
    }
    for (source, says) in [
        (
            "G1 X10 F600\n",
            "bad.gcode:1: `G1`: the first move places the nozzle where the path starts and must give X, Y and Z",
        ),
        ("G0 X0 Y0 Z0\nG1 X10\n", "bad.gcode:2: no feed rate yet: give F"),
        ("; nothing\nG21\n", "bad.gcode: no G0/G1 move that moves the nozzle"),
    ] {
        let e = parse_gcode(source, "bad.gcode", GcodeOptions::new(Plane::Space)).unwrap_err();
        assert!(e.contains(says), "{source:?}: {e}");
    }
}

/// Two layers of a 0.2 × 0.1 m rectangle at 5 cm/s, 10 mm apart, after a leading pause of 0.5 s,
/// with the travel between them (up at 1 cm/s: 1 s): as pauses ([`Travel::Pause`]) this is
/// `layers(polyline(...), 2, 0.01, 1.0).start_at(0.5)`.
const LAYERS_GCODE: &str = "\
G0 X0 Y0 Z10 F3000
G4 S0.5                 ; a leading pause
M83
G1 X200 E1
G1 Y100 E1
G1 X0 E1
G1 Y0 E1
G0 Z20 F600             ; 1 s up: the pause between the layers
G1 X200 E1 F3000
G1 Y100 E1
G1 X0 E1
G1 Y0 E1
";

#[test]
fn travel_as_pauses_equals_rhai_layers() {
    let options = GcodeOptions { travel: Travel::Pause, ..GcodeOptions::new(Plane::Space) };
    let g = parse_gcode(LAYERS_GCODE, "layers.gcode", options).unwrap();
    let rhai = load_process_source(
        "let one = polyline([[0.0, 0.0, 0.01], [0.2, 0.0, 0.01], [0.2, 0.1, 0.01], [0.0, 0.1, 0.01], [0.0, 0.0, 0.01]], 0.05);\n\
         let path = layers(one, 2, 0.01, 1.0).start_at(0.5);",
        "layers.rhai",
    )
    .unwrap();
    let Some(ProcessPath::Segments(r)) = &rhai.path else { panic!("a segment path") };
    let p = g.path();
    assert_eq!(p.layers().len(), 2);
    assert!(p.layers().iter().all(|l| l.closed));
    // the rhai path starts at 0.5 s; the G-code one at 0 with a leading pause of 0.5 s
    assert!((p.end_time() - r.end_time()).abs() < ROUND_OFF);
    for t in times().into_iter().map(|t| t * 2.0).filter(|&t| t >= 0.5) {
        assert!(
            (p.position(t) - r.position(t)).norm() < ROUND_OFF,
            "t = {t}: {:?} against {:?}",
            p.position(t),
            r.position(t)
        );
        assert_eq!(p.layer_of(t), r.layer_of(t), "t = {t}");
    }
    for (a, b) in p.layers().iter().zip(r.layers()) {
        assert!((a.start_time - b.start_time).abs() < ROUND_OFF && (a.end_time - b.end_time).abs() < ROUND_OFF);
    }
    // as moves, the same file has the move up in layer 1
    let moves = parse_gcode(LAYERS_GCODE, "layers.gcode", GcodeOptions::new(Plane::Space)).unwrap();
    assert_eq!(moves.path().layers()[1].length, 0.6 + 0.01);
    // travel within a layer is an error there
    let island = "G0 X0 Y0 Z10 F3000\nG1 X100 E1\nG0 X150\nG1 X200 E2\n";
    let e = parse_gcode(island, "island.gcode", options).unwrap_err();
    assert!(e.contains("island.gcode:3: a move without E within layer 0"), "{e}");
}

#[test]
fn arcs_equal_the_rhai_arcs() {
    // a half circle G3 (counter-clockwise seen from +z) around (50, 0) mm, a straight leg, three
    // quarters G2 (clockwise) around (150, 50), a full circle G2 around (100, 0); 10 then 20 mm/s
    let source =
        "G0 X0 Y0 Z10 F600\nG3 X100 Y0 I50 J0 E10\nG1 Y50 E15\nG2 X150 Y0 I50 J0 E20 F1200\nG2 X150 Y0 I-50 J0 E30\n";
    let g = parse_gcode(source, "arcs.gcode", GcodeOptions::new(Plane::Space)).unwrap();
    let rhai = load_process_source(
        "let pi = PI();\n\
         let path = arc([0.05, 0.0, 0.01], 0.05, pi, pi, 0.01) + line([0.1, 0.0, 0.01], [0.1, 0.05, 0.01], 0.01)\n\
             + arc([0.15, 0.05, 0.01], 0.05, pi, -1.5 * pi, 0.02) + arc([0.1, 0.0, 0.01], 0.05, 0.0, -2.0 * pi, 0.02);",
        "arcs.rhai",
    )
    .unwrap();
    let Some(ProcessPath::Segments(r)) = &rhai.path else { panic!("a segment path") };
    let p = g.path();
    assert_eq!(p.segment_count(), 4);
    assert!((p.length() - r.length()).abs() < ROUND_OFF && (p.duration() - r.duration()).abs() < 1e-12);
    for k in 0..=400 {
        let t = p.duration() * k as f64 / 400.0;
        assert!(
            (p.position(t) - r.position(t)).norm() < 1e-12,
            "t = {t}: {:?} against {:?}",
            p.position(t),
            r.position(t)
        );
        assert!((p.velocity(t) - r.velocity(t)).norm() < 1e-12, "t = {t}: velocity");
    }
    // counter-clockwise: from (0, 0) around (0.05, 0) the G3 passes (0.05, −0.05)
    let t_mid = 0.05 * std::f64::consts::FRAC_PI_2 / 0.01;
    assert!((p.position(t_mid) - strata::process::Vector3::new(0.05, -0.05, 0.01)).norm() < ROUND_OFF);
    for (body, says) in [
        (
            "G2 X100 Y0 R50\n",
            "arcs.gcode:2: `G2` does not take `R`; allowed: X, Y, Z, I, J, E, F (arcs by their centre offset I, J",
        ),
        ("G2 X100 Y10 I50 J0\n", "arcs.gcode:2: `G2`: the end point is"),
        ("G3 X100 Y0 Z20 I50 J0\n", "arcs.gcode:2: `G3`: an arc must keep Z"),
    ] {
        let e = parse_gcode(&format!("G0 X0 Y0 Z10 F600\n{body}"), "arcs.gcode", GcodeOptions::new(Plane::Space))
            .unwrap_err();
        assert!(e.contains(says), "{body:?}: {e}");
    }
    let e = parse_gcode("G0 X0 Y0 Z10 F600\nG2 X100 Z10 I50\n", "arcs.gcode", GcodeOptions::new(Plane::Section))
        .unwrap_err();
    assert!(e.contains("arcs.gcode:2: `G2`: an arc in the XY plane has no place in a 2D section"), "{e}");
}
