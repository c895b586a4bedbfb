//! A flow rate that is constant between given times (the rate of a G-code toolpath: one value
//! per move).

use super::rate::InletRate;

/// `Q(t) = rates[i]` for `times[i] ≤ t < times[i + 1]`, and 0 before `times[0]` and from the
/// last time on. Units as [`InletRate`]: m³/s in 3D, m²/s per unit depth in 2D.
#[derive(Debug, Clone, PartialEq)]
pub struct PiecewiseConstantRate {
    times: Vec<f64>,
    rates: Vec<f64>,
}

impl PiecewiseConstantRate {
    /// The rate `rates[i]` on `[times[i], times[i + 1])`: `times` finite and non-decreasing (an
    /// empty interval is allowed and never active), one more time than rates, rates finite
    /// and ≥ 0.
    pub fn new(times: Vec<f64>, rates: Vec<f64>) -> Result<Self, String> {
        if times.len() != rates.len() + 1 {
            return Err(format!("{} times for {} rates, expected one time more than rates", times.len(), rates.len()));
        }
        if let Some(w) = times.windows(2).find(|w| !(w[0].is_finite() && w[1].is_finite() && w[0] <= w[1])) {
            return Err(format!("times {} s then {} s, expected finite, non-decreasing times", w[0], w[1]));
        }
        if let Some(q) = rates.iter().find(|q| !(q.is_finite() && **q >= 0.0)) {
            return Err(format!("rate = {q}, expected a finite flow rate ≥ 0"));
        }
        Ok(Self { times, rates })
    }

    /// The interval times, s.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The rate of each interval.
    pub fn rates(&self) -> &[f64] {
        &self.rates
    }

    /// `Q(t)` (see the type).
    pub fn at(&self, t: f64) -> f64 {
        let i = self.times.partition_point(|&s| s <= t);
        if i == 0 || i > self.rates.len() { 0.0 } else { self.rates[i - 1] }
    }

    /// `∫_{t0}^{t1} Q dt`, exact: the sum over the intervals of `rate × overlap with [t0, t1]`.
    pub fn integral(&self, t0: f64, t1: f64) -> f64 {
        let first = self.times.partition_point(|&s| s <= t0).saturating_sub(1);
        let mut sum = 0.0;
        for i in first..self.rates.len() {
            let (a, b) = (self.times[i].max(t0), self.times[i + 1].min(t1));
            if self.times[i] >= t1 {
                break;
            }
            if b > a {
                sum += self.rates[i] * (b - a);
            }
        }
        sum
    }
}

impl InletRate for PiecewiseConstantRate {
    fn rate(&self, t: f64) -> Result<f64, String> {
        Ok(self.at(t))
    }

    /// Exact ([`PiecewiseConstantRate::integral`]).
    fn extruded(&self, t0: f64, t1: f64) -> Result<f64, String> {
        Ok(self.integral(t0, t1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_and_exact_integral() {
        let r = PiecewiseConstantRate::new(vec![1.0, 2.0, 2.0, 4.0], vec![3.0, 7.0, 0.5]).unwrap();
        assert_eq!([r.at(0.5), r.at(1.0), r.at(1.99), r.at(2.0), r.at(3.9), r.at(4.0)], [0.0, 3.0, 3.0, 0.5, 0.5, 0.0]);
        assert_eq!(r.integral(0.0, 10.0), 3.0 + 1.0);
        assert_eq!(r.integral(1.5, 3.0), 1.5 + 0.5);
        assert_eq!(r.integral(2.5, 2.5), 0.0);
        assert!(PiecewiseConstantRate::new(vec![0.0, 1.0], vec![-1.0]).unwrap_err().contains("≥ 0"));
        assert!(PiecewiseConstantRate::new(vec![1.0, 0.0], vec![1.0]).unwrap_err().contains("non-decreasing"));
    }
}
