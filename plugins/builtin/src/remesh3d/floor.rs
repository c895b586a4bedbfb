//! The acceptance criterion of a tetrahedron after a remesh: positive volume, shape quality
//! `q ≥ q_min` (`geometry::quality`, the engine's measure) and smallest dihedral angle
//! `θ_min ≥ θ_bound` (`geometry::min_dihedral`). The flips maximise the smallest [`Floor::score`]
//! of the tetrahedra they touch; a tetrahedron is accepted when its score is at least 1.

use super::geometry::{min_dihedral, quality, signed_volume};
use nalgebra::Vector3;

/// The quality floor and the dihedral bound (radians); either may be 0 (not required).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Floor {
    /// Smallest accepted shape quality.
    pub quality: f64,
    /// Smallest accepted dihedral angle, radians.
    pub dihedral: f64,
}

impl Floor {
    /// `s = min(q/q_min, θ_min/θ_bound)` over the required terms (`q` alone when neither is), so
    /// that `s ≥ 1` exactly when both bounds hold; `s ≤ 0` for a flat or inverted tetrahedron.
    pub fn score(&self, t: [Vector3<f64>; 4]) -> f64 {
        self.score_with_quality(t, quality(t))
    }

    /// [`Floor::score`] of `t` whose quality `q = quality(t)` the caller has computed already.
    pub fn score_with_quality(&self, t: [Vector3<f64>; 4], q: f64) -> f64 {
        if q <= 0.0 || q.is_nan() {
            return q.min(0.0);
        }
        let mut s = f64::INFINITY;
        if self.quality > 0.0 {
            s = s.min(q / self.quality);
        }
        if self.dihedral > 0.0 {
            s = s.min(min_dihedral(t) / self.dihedral);
        }
        if s.is_infinite() { q } else { s }
    }

    /// Whether the tetrahedron is accepted: positive volume, `q ≥ q_min` and `θ_min ≥ θ_bound`.
    pub fn accepts(&self, t: [Vector3<f64>; 4]) -> bool {
        signed_volume(t) > 0.0 && quality(t) >= self.quality && min_dihedral(t) >= self.dihedral
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The corner tetrahedron of the unit cube: q = 0.7698 (V = 1/6, ℓ² = 3/2) and smallest
    /// dihedral 54.74° (between a coordinate face and the slanted face, arccos(1/√3)); it passes
    /// a floor below both and fails one above either.
    #[test]
    fn corner_tetrahedron() {
        let t = [Vector3::zeros(), Vector3::x(), Vector3::y(), Vector3::z()];
        let q = quality(t);
        let theta = (1.0 / 3f64.sqrt()).acos();
        // Round-off of the closed forms.
        assert!((q - 1.0 / (1.5f64.powf(1.5) / (6.0 * 2f64.sqrt()) * 6.0)).abs() < 1e-14, "{q}");
        assert!((min_dihedral(t) - theta).abs() < 1e-14);
        assert!(Floor { quality: 0.7, dihedral: 0.9 }.accepts(t));
        assert!(!Floor { quality: 0.8, dihedral: 0.0 }.accepts(t));
        assert!(!Floor { quality: 0.0, dihedral: 1.0 }.accepts(t));
        let s = Floor { quality: 0.5, dihedral: theta / 2.0 }.score(t);
        assert!((s - q / 0.5).abs() < 1e-14, "the quality term is the smaller: {s}");
        assert_eq!(Floor { quality: 0.0, dihedral: 0.0 }.score(t), q);
        assert!(Floor { quality: 0.1, dihedral: 0.1 }.score([t[1], t[0], t[2], t[3]]) < 0.0);
    }
}
