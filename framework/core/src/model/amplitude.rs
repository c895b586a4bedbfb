//! Time amplitudes of loads and prescribed values.

/// A piecewise-linear amplitude `s(t)` through the points `(t_i, s_i)`, constant beyond the
/// first and last point; the constant 1 when empty.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Amplitude {
    points: Vec<(f64, f64)>,
}

impl Amplitude {
    /// The constant amplitude 1.
    pub fn constant() -> Self {
        Self::default()
    }

    /// An amplitude through `points`, which must have strictly increasing times.
    pub fn table(points: Vec<(f64, f64)>) -> Result<Self, String> {
        if points.windows(2).any(|w| w[1].0 <= w[0].0) {
            return Err("amplitude times must be strictly increasing".into());
        }
        if points.iter().any(|(t, s)| !t.is_finite() || !s.is_finite()) {
            return Err("amplitude points must be finite".into());
        }
        Ok(Self { points })
    }

    /// `s(t)`, linear between the points.
    pub fn at(&self, t: f64) -> f64 {
        let p = &self.points;
        match p.len() {
            0 => 1.0,
            _ if t <= p[0].0 => p[0].1,
            _ if t >= p[p.len() - 1].0 => p[p.len() - 1].1,
            _ => {
                let k = p.partition_point(|(ti, _)| *ti <= t);
                let ((t0, s0), (t1, s1)) = (p[k - 1], p[k]);
                s0 + (s1 - s0) * (t - t0) / (t1 - t0)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_clamps() {
        let a = Amplitude::table(vec![(0.0, 0.0), (2.0, 1.0), (3.0, 1.0)]).unwrap();
        assert_eq!(a.at(-1.0), 0.0);
        assert_eq!(a.at(1.0), 0.5);
        assert_eq!(a.at(2.5), 1.0);
        assert_eq!(a.at(10.0), 1.0);
        assert_eq!(Amplitude::constant().at(5.0), 1.0);
        assert!(Amplitude::table(vec![(1.0, 0.0), (1.0, 1.0)]).is_err());
    }
}
