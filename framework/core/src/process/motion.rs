//! The nozzle as seen by the engine: position and velocity as functions of time.

use super::path::NozzlePath;
use nalgebra::Vector3;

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
}

impl NozzleMotion for NozzlePath {
    fn position(&self, t: f64) -> Result<Vector3<f64>, String> {
        Ok(NozzlePath::position(self, t))
    }

    fn velocity(&self, t: f64) -> Result<Vector3<f64>, String> {
        Ok(NozzlePath::velocity(self, t))
    }
}
