//! G-code toolpaths: a slicer's G-code file read as a nozzle path ([`NozzlePath`]) and, from
//! its E axis, an inlet rate ([`PiecewiseConstantRate`]): the same objects a process script
//! builds.
//!
//! **What is read.** One command per line; `;` and `( ... )` comments; an optional leading line
//! number `N..`; letters in either case. Commands:
//!
//! | command | meaning |
//! |---|---|
//! | `G0 X Y Z F` | travel move (a straight line at the feed rate, no extrusion) |
//! | `G1 X Y Z E F` | move, extruding what E advances |
//! | `G2`/`G3 X Y I J E F` | clockwise/counter-clockwise arc in the XY plane around `start + (I, J)` at constant Z (a full circle when it ends where it starts) |
//! | `G4 P<ms>` / `G4 S<s>` | dwell: the nozzle rests, nothing is extruded |
//! | `G20` / `G21` | lengths (X, Y, Z, F) in inches / millimetres |
//! | `G90` / `G91` | absolute / relative X, Y, Z |
//! | `M82` / `M83` | absolute / relative E |
//! | `G92 E<e>` | set the E position (e.g. `G92 E0`) |
//!
//! Anything else (the R form of arcs, helices, homing G28, a G92 shift of X/Y/Z, temperatures,
//! fans, ...) is an error `file:line: ...` naming what is allowed, as are numbers that are not
//! plain decimals.
//!
//! **Units.** Lengths are in the length unit: millimetres unless the scene says otherwise
//! ([`GcodeOptions::unit`]), switched by `G20`/`G21`; F is in length units per minute and becomes
//! m/s (`F1200` in mm is 0.02 m/s); G4 `P` is in ms and `S` in s. E is a count in the file's own
//! unit (filament length, pump turns, volume, ...): the scene gives the volume per unit of E,
//! and the rate of a move is `Q = volume_per_e · ΔE / (move duration)`.
//!
//! **Mapping.** The first G0/G1 places the nozzle where the path starts (X, Y and Z absolute;
//! it takes no time and cannot extrude); time 0 is then. Every later move that changes the
//! position is a [`Segment::Line`] at the modal feed rate (an arc a [`Segment::Arc`], ending on
//! its circle even where the file's end point is off it by up to 1e-3 of the radius; a move that
//! changes nothing is skipped, one that advances E without moving is an error); `G4` is a
//! [`Segment::Dwell`]. A move that ends at a new Z starts a new layer (so a Z hop starts new
//! layers); the moves between layers are real moves, so the nozzle rises at the feed rate
//! instead of jumping. E must not go back (no
//! retractions: the inlet rate is ≥ 0). In a 2D scene ([`Plane::Section`]) the file is a
//! longitudinal section: `x = X`, `y = Z` (up), and Y must stay at its first value.
//!
//! **Travel as pauses** ([`Travel::Pause`], for a mesh swept along the path, which sweeps every
//! move of a layer): the layers are the extruding moves, a new one at each new Z; the moves
//! without E between two layers (and any dwell among them) become one pause of their total
//! duration, after which the nozzle jumps to the next layer's start, as between the layers of
//! `layers(...)`; travel before the first extruding move becomes a leading pause. A move without
//! E within a layer (a jump between islands) is then an error.

mod arc;
mod lexer;
mod toolpath;

pub use toolpath::Plane;

use super::path::{LayeredSegment, NozzlePath};
use super::piecewise_rate::PiecewiseConstantRate;
use super::segment::Segment;
use std::path::Path;
use toolpath::Move;

/// How to read a G-code file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GcodeOptions {
    /// Metres per length unit until the file says `G20`/`G21` (G-code's default is millimetres,
    /// 0.001).
    pub unit: f64,
    /// How the axes map to the path's positions.
    pub plane: Plane,
    /// What the moves without extrusion become.
    pub travel: Travel,
}

/// What the moves without extrusion (travel) become.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Travel {
    /// Moves at their feed rate (the nozzle follows the file).
    Move,
    /// Pauses between the layers of extruding moves (see the module).
    Pause,
}

impl GcodeOptions {
    /// Millimetres, travel as moves.
    pub fn new(plane: Plane) -> Self {
        Self { unit: toolpath::MM, plane, travel: Travel::Move }
    }

    /// The length unit named `word` (`mm`, `cm`, `m`, `in`) in metres.
    pub fn unit_from_word(word: &str) -> Option<f64> {
        Some(match word {
            "mm" => toolpath::MM,
            "cm" => 0.01,
            "m" => 1.0,
            "in" => toolpath::INCH,
            _ => return None,
        })
    }

    /// The words [`unit_from_word`](Self::unit_from_word) accepts.
    pub const UNIT_WORDS: [&'static str; 4] = ["mm", "cm", "m", "in"];
}

/// A toolpath read from G-code: the nozzle path and what E advances on each of its segments.
#[derive(Debug, Clone, PartialEq)]
pub struct GcodeToolpath {
    path: NozzlePath,
    extrusion: Vec<f64>,
}

impl GcodeToolpath {
    /// The nozzle path (lines and dwells in layers, starting at time 0).
    pub fn path(&self) -> &NozzlePath {
        &self.path
    }

    /// E advanced on each segment of the path (units of E; 0 on travels and dwells).
    pub fn extrusion(&self) -> &[f64] {
        &self.extrusion
    }

    /// Total E advanced.
    pub fn total_extrusion(&self) -> f64 {
        self.extrusion.iter().sum()
    }

    /// The inlet rate `Q = volume_per_e · ΔE / duration` on each segment, 0 on travels, dwells,
    /// before the start and after the end. `volume_per_e` (finite, > 0): the volume per unit of
    /// E, m³ in 3D, m² per unit depth in 2D plane strain; `Q` is then in m³/s or m²/s.
    pub fn rate(&self, volume_per_e: f64) -> Result<PiecewiseConstantRate, String> {
        if !(volume_per_e.is_finite() && volume_per_e > 0.0) {
            return Err(format!("volume per unit of E = {volume_per_e}, expected a finite number > 0"));
        }
        let mut times = vec![self.path.start_time()];
        let mut rates = Vec::with_capacity(self.extrusion.len());
        for (s, e) in self.path.segments().iter().zip(&self.extrusion) {
            let duration = s.segment.duration();
            times.push(times[times.len() - 1] + duration);
            rates.push(volume_per_e * e / duration);
        }
        PiecewiseConstantRate::new(times, rates)
    }
}

/// Reads the G-code file `file` (see the module documentation).
pub fn read_gcode(file: &Path, options: GcodeOptions) -> Result<GcodeToolpath, String> {
    let name = file.display().to_string();
    let source = std::fs::read_to_string(file).map_err(|e| format!("{name}: cannot read: {e}"))?;
    parse_gcode(&source, &name, options)
}

/// Reads G-code `source` (`file` names it in messages).
pub fn parse_gcode(source: &str, file: &str, options: GcodeOptions) -> Result<GcodeToolpath, String> {
    let mut moves = toolpath::interpret(source, file, options.unit, options.plane)?;
    if options.travel == Travel::Pause {
        moves = travel_as_pauses(&moves, file)?;
    }
    let extrusion = moves.iter().map(|m| m.extrusion).collect();
    let first_line = moves[0].line;
    let path = NozzlePath::from_layers(moves.iter().map(|m| m.segment).collect())
        .map_err(|e| format!("{file}:{first_line}: the toolpath is not a valid path: {e}"))?;
    Ok(GcodeToolpath { path, extrusion })
}

/// The moves with the travel between layers as pauses ([`Travel::Pause`]).
fn travel_as_pauses(moves: &[Move], file: &str) -> Result<Vec<Move>, String> {
    let extrudes = |m: &Move| m.extrusion > 0.0;
    if !moves.iter().any(extrudes) {
        return Err(format!("{file}: no move extrudes (E never advances): a swept mesh needs the extruding moves"));
    }
    let z = |m: &Move| m.segment.segment.end().map(|p| p.z);
    let dwell = |duration: f64, layer: usize, line: usize| Move {
        segment: LayeredSegment { segment: Segment::Dwell { duration }, layer },
        extrusion: 0.0,
        line,
    };
    let mut out: Vec<Move> = Vec::new();
    let mut layer = 0;
    let mut last_z = None;
    // the moves since the last extruding one: total duration, first line, first travel's line
    let (mut pause, mut pause_line, mut travel_line) = (0.0, 0, None);
    for m in moves {
        if !extrudes(m) {
            if pause == 0.0 {
                pause_line = m.line;
            }
            if m.segment.segment.is_motion() {
                travel_line.get_or_insert(m.line);
            }
            pause += m.segment.segment.duration();
            continue;
        }
        let new_layer = last_z.is_some_and(|l| z(m) != Some(l));
        if let (Some(line), false, true) = (travel_line, new_layer, last_z.is_some()) {
            return Err(format!(
                "{file}:{line}: a move without E within layer {layer}: a swept mesh sweeps every move of a layer, \
                 so travel is allowed only between layers (to a new Z)"
            ));
        }
        if pause > 0.0 {
            out.push(dwell(pause, layer, pause_line));
        }
        (pause, travel_line) = (0.0, None);
        layer += usize::from(new_layer);
        last_z = z(m);
        out.push(Move { segment: LayeredSegment { segment: m.segment.segment, layer }, ..*m });
    }
    if pause > 0.0 {
        out.push(dwell(pause, layer, pause_line));
    }
    Ok(out)
}
