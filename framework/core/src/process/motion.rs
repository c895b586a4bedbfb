//! The nozzle as seen by the engine: position, velocity and length travelled as functions of
//! time.

use super::path::NozzlePath;
use nalgebra::Vector3;

/// Number of chords of the polyline by which [`NozzleMotion::travelled`] measures the length
/// travelled along a function of time by default.
pub const TRAVEL_CHORDS: usize = 8;

/// A nozzle motion: where the nozzle is at time `t`. Implemented by [`NozzlePath`] (never fails)
/// and by scripted functions of time (which may fail: the error names the script position).
pub trait NozzleMotion: Send + Sync {
    /// Nozzle position at time `t`, m.
    fn position(&self, t: f64) -> Result<Vector3<f64>, String>;

    /// Nozzle velocity at time `t`, m/s. The default is the central difference
    /// `(x(t + h) − x(t − h)) / 2h` with `h = ε^(1/3) max(|t|, 1 s)` (`ε` the machine epsilon;
    /// the step that balances truncation `O(h²)` against rounding `O(ε/h)`).
    fn velocity(&self, t: f64) -> Result<Vector3<f64>, String> {
        let h = f64::EPSILON.cbrt() * t.abs().max(1.0);
        Ok((self.position(t + h)? - self.position(t - h)?) / (2.0 * h))
    }

    /// The limit of the position from before `t`, m: differs from [`position`](Self::position)
    /// only at a jump (a path's change of layer). The default: the position (a continuous motion).
    fn position_before(&self, t: f64) -> Result<Vector3<f64>, String> {
        self.position(t)
    }

    /// The instants the nozzle jumps to a new layer, s (increasing). The default: none (a function
    /// of time has no layers).
    fn layer_changes(&self) -> Vec<f64> {
        Vec::new()
    }

    /// Length travelled from `t0` to `t1 ≥ t0`, `L = ∫ |ẋ| dt`, m. The default is the length of
    /// the polyline through the positions at [`TRAVEL_CHORDS`] + 1 equally spaced times: exact
    /// for a straight move at any (even varying) speed and for a rest; on a curve of curvature
    /// `κ` each chord `δ` is short by `κ²δ³/24`, and a kink inside a chord is cut (by at most
    /// `(1 − cos(φ/2))` of that chord for a turn `φ`). The function must be continuous: a jump is
    /// counted as travelled.
    fn travelled(&self, t0: f64, t1: f64) -> Result<f64, String> {
        let mut length = 0.0;
        let mut previous = self.position(t0)?;
        for k in 1..=TRAVEL_CHORDS {
            let t = if k == TRAVEL_CHORDS { t1 } else { t0 + (t1 - t0) * k as f64 / TRAVEL_CHORDS as f64 };
            let x = self.position(t)?;
            length += (x - previous).norm();
            previous = x;
        }
        Ok(length)
    }
}

impl NozzleMotion for NozzlePath {
    fn position(&self, t: f64) -> Result<Vector3<f64>, String> {
        Ok(NozzlePath::position(self, t))
    }

    fn velocity(&self, t: f64) -> Result<Vector3<f64>, String> {
        Ok(NozzlePath::velocity(self, t))
    }

    fn position_before(&self, t: f64) -> Result<Vector3<f64>, String> {
        Ok(NozzlePath::position_before(self, t))
    }

    fn layer_changes(&self) -> Vec<f64> {
        self.layer_change_times()
    }

    /// Exactly `s(t1) − s(t0)` ([`NozzlePath::arc_length`]): dwells add nothing, and neither do
    /// the instantaneous jumps between layers.
    fn travelled(&self, t0: f64, t1: f64) -> Result<f64, String> {
        Ok(self.arc_length(t1) - self.arc_length(t0))
    }
}
