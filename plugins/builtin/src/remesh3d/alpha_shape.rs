//! The domain of the new mesh: the alpha shape of the particles (numerics §10), the Delaunay
//! tetrahedra whose circumradius is below `α·h`, and with [`DomainRule::Current`] the Delaunay
//! tetrahedra whose centroid lies in the current domain. Tetrahedra spanning a gap wider than
//! about `2αh` (a detached particle, a separating piece, a concave free surface) have a larger
//! circumsphere and are left out of the alpha shape; the boundary of the kept ones is the new
//! free surface.
//!
//! **Why the current domain too.** The alpha shape alone drops every surface tetrahedron a step
//! has stretched or flattened past `R = α·h`, although its material is there: the 3D dam break
//! (tests/tests/dam_break_3d.rs) lost 1.5 % of its volume to it by `T = 3.2`, most of it where the
//! front thins to a cell or two. A Delaunay tetrahedron whose centroid lies in the current mesh
//! covers material, so it is kept whatever its circumradius; if it is flat it is a sliver, which
//! the flips lift or the peeling removes (counted separately). The alpha shape still adds the
//! tetrahedra outside the current domain that are small enough, which is how two surfaces that
//! meet are joined.

use super::geometry::{centroid, circumradius};
use super::settings::DomainRule;
use nalgebra::Vector3;

/// The tetrahedra of `tets` (over the points `x`) that make the domain under `rule`: `R < radius`
/// (`α·h`), or, with [`DomainRule::Current`], a centroid for which `in_current` holds.
pub fn domain_filter(
    x: &[Vector3<f64>],
    tets: &[[usize; 4]],
    radius: f64,
    rule: DomainRule,
    in_current: impl Fn(Vector3<f64>) -> bool,
) -> Vec<[usize; 4]> {
    let keep = |t: &[usize; 4]| {
        let c = t.map(|k| x[k]);
        circumradius(c) < radius || (rule == DomainRule::Current && in_current(centroid(c)))
    };
    tets.iter().copied().filter(keep).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The alpha shape alone.
    fn alpha_filter(x: &[Vector3<f64>], tets: &[[usize; 4]], radius: f64) -> Vec<[usize; 4]> {
        domain_filter(x, tets, radius, DomainRule::Alpha, |_| true)
    }

    /// The corner tetrahedron of the unit cube has `R = √3/2`: kept below a bound above it,
    /// dropped below; its flattened copy (`R = ∞`) is never kept.
    #[test]
    fn circumradius_bound() {
        let x = [Vector3::zeros(), Vector3::x(), Vector3::y(), Vector3::z(), Vector3::new(1.0, 1.0, 0.0)];
        let t = [[0, 1, 2, 3]];
        assert_eq!(alpha_filter(&x, &t, 0.87).len(), 1);
        assert!(alpha_filter(&x, &t, 0.86).is_empty());
        assert!(alpha_filter(&x, &[[0, 1, 4, 2]], 1e9).is_empty());
    }

    /// Under `current` a tetrahedron whose centroid is in the current domain is kept whatever its
    /// circumradius, one outside only by the alpha criterion; under `alpha` only by the latter.
    #[test]
    fn current_domain_keeps_its_material() {
        let x = [Vector3::zeros(), Vector3::x(), Vector3::y(), Vector3::z()];
        let t = [[0, 1, 2, 3]];
        let inside = |_| true;
        let outside = |_| false;
        assert_eq!(domain_filter(&x, &t, 0.5, DomainRule::Current, inside).len(), 1);
        assert!(domain_filter(&x, &t, 0.5, DomainRule::Current, outside).is_empty());
        assert!(domain_filter(&x, &t, 0.5, DomainRule::Alpha, inside).is_empty());
        assert_eq!(domain_filter(&x, &t, 0.87, DomainRule::Current, outside).len(), 1);
        assert_eq!(domain_filter(&x, &t, 0.87, DomainRule::Alpha, outside), alpha_filter(&x, &t, 0.87));
    }
}
