//! The G-code interpreter: commands in file order to the moves of the nozzle, with the modal
//! state (units, absolute/relative coordinates and E, feed rate, current position and layer).

use super::arc::arc;
use super::lexer::{COMMANDS, Command, parse_line};
use crate::process::{LayeredSegment, Segment};
use nalgebra::Vector3;

/// Metres per inch (G20).
pub(super) const INCH: f64 = 0.0254;
/// Metres per millimetre (G21).
pub(super) const MM: f64 = 0.001;

/// How G-code coordinates `(X, Y, Z)` become positions of the path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plane {
    /// 3D: `(x, y, z) = (X, Y, Z)`.
    Space,
    /// A 2D longitudinal section (plane strain, y up): `(x, y) = (X, Z)`; Y must keep the value
    /// it has on the first move.
    Section,
}

/// One move of the toolpath with the G-code line it comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Move {
    /// The segment (a line or a dwell) and its layer.
    pub segment: LayeredSegment,
    /// E advanced over the move (units of E as written; 0 for a travel or a dwell).
    pub extrusion: f64,
    /// 1-based line number in the file.
    pub line: usize,
}

struct State {
    /// Metres per length unit (G20/G21; initially the scene's).
    unit: f64,
    absolute: bool,
    absolute_e: bool,
    /// Feed rate, m/s.
    feed: Option<f64>,
    /// Position in G-code axes (X, Y, Z), m; `None` until the first move places the nozzle.
    position: Option<Vector3<f64>>,
    e: f64,
    layer: usize,
    layer_z: f64,
    layer_has_move: bool,
    plane: Plane,
    section_y: f64,
}

/// Reads `source` into moves. `unit`: metres per length unit before any G20/G21. Errors are
/// `file:line: message` and name what is allowed.
pub(super) fn interpret(source: &str, file: &str, unit: f64, plane: Plane) -> Result<Vec<Move>, String> {
    let mut s = State {
        unit,
        absolute: true,
        absolute_e: true,
        feed: None,
        position: None,
        e: 0.0,
        layer: 0,
        layer_z: 0.0,
        layer_has_move: false,
        plane,
        section_y: 0.0,
    };
    let mut moves = Vec::new();
    for (i, text) in source.lines().enumerate() {
        let line = i + 1;
        let at = |e: String| format!("{file}:{line}: {e}");
        let Some(c) = parse_line(text).map_err(at)? else { continue };
        if let Some(m) = s.apply(&c, line).map_err(at)? {
            moves.push(m);
        }
    }
    if !moves.iter().any(|m| m.segment.segment.is_motion()) {
        return Err(format!("{file}: no G0/G1 move that moves the nozzle; a toolpath needs at least one"));
    }
    Ok(moves)
}

/// The allowed words of each command, for messages.
fn allowed(c: &Command) -> Option<&'static str> {
    Some(match (c.letter, c.number) {
        ('G', 0) => "XYZF",
        ('G', 1) => "XYZEF",
        ('G', 2 | 3) => "XYZIJEF",
        ('G', 4) => "PS",
        ('G', 92) => "E",
        ('G', 20 | 21 | 90 | 91) | ('M', 82 | 83) => "",
        _ => return None,
    })
}

impl State {
    fn apply(&mut self, c: &Command, line: usize) -> Result<Option<Move>, String> {
        let Some(letters) = allowed(c) else {
            return Err(format!("`{}` is not supported; allowed are {COMMANDS}", c.name()));
        };
        if let Some((l, _)) = c.words.iter().find(|(l, _)| !letters.contains(*l)) {
            let list: Vec<String> = letters.chars().map(String::from).collect();
            let what = if list.is_empty() { "no parameters".to_string() } else { list.join(", ") };
            let hint = match c.name().as_str() {
                "G92" => " (G92 resets E only; a shift of X, Y or Z is not supported)",
                "G0" => " (G0 is a travel move: use G1 to extrude)",
                "G2" | "G3" => " (arcs by their centre offset I, J; the R form is not supported)",
                _ => "",
            };
            return Err(format!("`{}` does not take `{l}`; allowed: {what}{hint}", c.name()));
        }
        match (c.letter, c.number) {
            ('G', 0..=3) => self.motion(c, line),
            ('G', 4) => dwell(c, self.layer, line),
            ('G', 20) => self.set(|s| s.unit = INCH),
            ('G', 21) => self.set(|s| s.unit = MM),
            ('G', 90) => self.set(|s| s.absolute = true),
            ('G', 91) => self.set(|s| s.absolute = false),
            ('M', 82) => self.set(|s| s.absolute_e = true),
            ('M', 83) => self.set(|s| s.absolute_e = false),
            ('G', 92) => self.set(|s| s.e = c.get('E').unwrap_or(0.0)),
            _ => unreachable!("allowed() lists every command"),
        }
    }

    fn set(&mut self, f: impl FnOnce(&mut Self)) -> Result<Option<Move>, String> {
        f(self);
        Ok(None)
    }

    /// Path position of G-code axes `p`.
    fn mapped(&self, p: Vector3<f64>) -> Vector3<f64> {
        match self.plane {
            Plane::Space => p,
            Plane::Section => Vector3::new(p.x, p.z, 0.0),
        }
    }

    fn motion(&mut self, c: &Command, line: usize) -> Result<Option<Move>, String> {
        if let Some(f) = c.get('F') {
            if f <= 0.0 {
                return Err(format!("`F{f}`: the feed rate must be > 0 (length units per minute)"));
            }
            self.feed = Some(f * self.unit / 60.0);
        }
        let axis = |k: usize| c.get(['X', 'Y', 'Z'][k]).map(|v| v * self.unit);
        let Some(from) = self.position else {
            // The first move places the nozzle: where the path starts (it takes no time).
            let (Some(x), Some(y), Some(z)) = (axis(0), axis(1), axis(2)) else {
                return Err(format!(
                    "`{}`: the first move places the nozzle where the path starts and must give X, Y and Z",
                    c.name()
                ));
            };
            if !self.absolute {
                return Err("the first move places the nozzle and must be absolute (G90), not relative (G91)".into());
            }
            if c.get('E').is_some() {
                return Err(
                    "the first move places the nozzle (it takes no time) and cannot extrude: leave out E".into()
                );
            }
            self.position = Some(Vector3::new(x, y, z));
            self.section_y = y;
            self.layer_z = z;
            return Ok(None);
        };
        let mut to = from;
        for k in 0..3 {
            if let Some(v) = axis(k) {
                to[k] = if self.absolute { v } else { from[k] + v };
            }
        }
        let extrusion = match c.get('E') {
            None => 0.0,
            Some(e) if self.absolute_e => e - self.e,
            Some(e) => e,
        };
        if extrusion < 0.0 {
            return Err(format!(
                "E goes back by {} (a retraction): the inlet rate must be ≥ 0; remove retractions",
                -extrusion
            ));
        }
        if let Some(e) = c.get('E') {
            self.e = if self.absolute_e { e } else { self.e + e };
        }
        if self.plane == Plane::Section && to.y != self.section_y {
            return Err(format!(
                "Y = {} m, but a 2D scene reads the G-code as a longitudinal section (x = X, y = Z) at the \
                 first move's Y = {} m: Y must not change",
                to.y, self.section_y
            ));
        }
        if to == from && c.number < 2 {
            if extrusion > 0.0 {
                return Err("E advances without a move of X, Y or Z: an extruder-only move is not a nozzle move".into());
            }
            return Ok(None);
        }
        let speed = self.feed.ok_or("no feed rate yet: give F (length units per minute) on this or an earlier move")?;
        if to.z != self.layer_z {
            if self.layer_has_move {
                self.layer += 1;
            }
            self.layer_z = to.z;
        }
        self.layer_has_move = true;
        let segment = if c.number >= 2 {
            if self.plane == Plane::Section {
                return Err(format!(
                    "`{}`: an arc in the XY plane has no place in a 2D section (x = X, y = Z)",
                    c.name()
                ));
            }
            let offset = (c.get('I').unwrap_or(0.0) * self.unit, c.get('J').unwrap_or(0.0) * self.unit);
            let a = arc(from, to, offset, c.number == 2, speed).map_err(|e| format!("`{}`: {e}", c.name()))?;
            // the arc ends on its circle: the next move starts there
            to = a.end().unwrap_or(to);
            a
        } else {
            Segment::Line { from: self.mapped(from), to: self.mapped(to), speed }
        };
        self.position = Some(to);
        segment.validate().map_err(|e| format!("`{}`: {e}", c.name()))?;
        Ok(Some(Move { segment: LayeredSegment { segment, layer: self.layer }, extrusion, line }))
    }
}

/// `G4 P<ms>` or `G4 S<s>`: a pause of the nozzle (none for a zero duration).
fn dwell(c: &Command, layer: usize, line: usize) -> Result<Option<Move>, String> {
    let duration = match (c.get('P'), c.get('S')) {
        (Some(ms), None) => ms / 1000.0,
        (None, Some(s)) => s,
        _ => return Err("`G4` takes one of P (milliseconds) or S (seconds)".into()),
    };
    if duration < 0.0 {
        return Err(format!("`G4`: dwell of {duration} s, expected ≥ 0"));
    }
    if duration == 0.0 {
        return Ok(None);
    }
    Ok(Some(Move { segment: LayeredSegment { segment: Segment::Dwell { duration }, layer }, extrusion: 0.0, line }))
}
