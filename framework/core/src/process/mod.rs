//! Process description of a print: the nozzle path and the inlet flow rate.
//!
//! A [`NozzlePath`] is a sequence of [`Segment`]s (lines, horizontal arcs, dwells) traversed at
//! constant speed from a start time and grouped in layers; the shape helpers build common ones
//! ([`line`](fn@line), [`polyline`], [`arc`], [`circle`], [`rounded_rectangle`], [`layers`]). The engine
//! asks a [`NozzleMotion`] for position and velocity a few times per step (a segment path or a
//! scripted function of time), and for the length it travels over a step; a swept-mesh generator
//! samples a segment path into per-layer [`Station`]s ([`NozzlePath::stations`]). An
//! [`InletRate`] gives the flow rate `Q(t)` and what flows in over a step, `∫ Q dt`; the built-in
//! [`RateSchedule`] starts, ramps, pauses and stops, [`SpeedFollowingRate`] is `Q = k_Q v h` with
//! the nozzle's actual speed `v = |ẋ(t)|` (per unit width; [`LayerWidthRate`] makes it the round
//! nozzle's `Q = k_Q v h d`), and [`flow_rate`], [`slot_inlet_velocity`],
//! [`round_inlet_velocity`] are the relations of numerics §12.
//! A G-code file is read into the same path and a [`PiecewiseConstantRate`] from its E axis
//! ([`read_gcode`]).
//! [`ProcessScripts`] is the hook through which a scripting crate supplies scripted paths and
//! rates ([`ProcessProgram`]).

/// The vector type of positions and velocities (nalgebra's, re-exported so that a scripting crate
/// can build them without depending on nalgebra itself).
pub use nalgebra::Vector3;

mod gcode;
mod motion;
mod path;
mod piecewise_rate;
mod program;
mod rate;
mod segment;
mod shapes;
mod speed_rate;
mod stations;
mod width_rate;

pub use gcode::{GcodeOptions, GcodeToolpath, Plane, Travel, parse_gcode, read_gcode};
pub use motion::{NozzleMotion, TRAVEL_CHORDS};
pub use path::{CONTINUITY_TOLERANCE, LayerSpan, LayeredSegment, NozzlePath};
pub use piecewise_rate::PiecewiseConstantRate;
pub use program::{ProcessPath, ProcessProgram, ProcessScripts};
pub use rate::{InletRate, RateSchedule, flow_rate, round_inlet_velocity, slot_flow_rate, slot_inlet_velocity};
pub use segment::Segment;
pub use shapes::{arc, circle, layers, line, polyline, rounded_rectangle};
pub use speed_rate::{RAMP_PIECES, SpeedFollowingRate};
pub use stations::{LayerStations, MAX_ARC_STEP_ANGLE, MAX_STATIONS, Station, chord_error_bound, stations_by_time};
pub use width_rate::LayerWidthRate;
