//! The volume flow rate of a round nozzle from the rate per unit width (numerics §12).

use super::rate::InletRate;
use std::sync::Arc;

/// The flow rate `Q(t) = w q(t)` (m³/s) of a layer of width `w` (m) from the rate per unit width
/// `q(t)` (m²/s): with the slot rate `q = k_Q v h` that follows the nozzle
/// ([`SpeedFollowingRate`](super::SpeedFollowingRate)) and `w = d`, the round nozzle's
/// `Q = k_Q v h d`; `w = d/2` gives the rate of the half model cut by a symmetry plane through the
/// nozzle axis. `∫ Q dt = w ∫ q dt`, as exact as the rate per unit width's.
#[derive(Clone)]
pub struct LayerWidthRate {
    per_width: Arc<dyn InletRate>,
    width: f64,
}

impl LayerWidthRate {
    /// The rate `width · per_width(t)`; `width` (m) finite and > 0.
    pub fn new(per_width: Arc<dyn InletRate>, width: f64) -> Result<Self, String> {
        if !(width.is_finite() && width > 0.0) {
            return Err(format!("layer width w = {width} m, expected a finite length > 0"));
        }
        Ok(Self { per_width, width })
    }
}

impl InletRate for LayerWidthRate {
    fn rate(&self, t: f64) -> Result<f64, String> {
        Ok(self.width * self.per_width.rate(t)?)
    }

    fn extruded(&self, t0: f64, t1: f64) -> Result<f64, String> {
        Ok(self.width * self.per_width.extruded(t0, t1)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::process::RateSchedule;

    /// `Q = w q` and `∫ Q dt = w ∫ q dt` for a constant rate per width (exact in floating point
    /// up to one rounding each: 1e-15).
    #[test]
    fn the_rate_and_its_integral_scale_with_the_width() {
        let q = RateSchedule::constant(2e-3).unwrap();
        let r = LayerWidthRate::new(Arc::new(q), 0.03).unwrap();
        assert!((r.rate(1.0).unwrap() - 6e-5).abs() < 1e-15 * 6e-5);
        assert!((r.extruded(0.0, 2.0).unwrap() - 1.2e-4).abs() < 1e-15 * 1.2e-4);
        assert!(LayerWidthRate::new(Arc::new(RateSchedule::constant(1.0).unwrap()), 0.0).is_err());
    }
}
