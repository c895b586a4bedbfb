//! Merging of particles that (nearly) coincide, before the tetrahedralisation: particles stuck
//! on a no-slip obstacle and particles arriving next to them, or the two sides of a fold, can lie
//! far closer than the spacing `h`, and every tetrahedron joining them is a sliver.

use super::grid::{PointGrid, bounding_box};
use nalgebra::Vector3;

/// Greedy merging at distance `d`: the particles of named sets (`protected`) are kept first,
/// then the others in index order; a particle closer than `d` to a kept one is removed (`alive`
/// set to false). Two protected particles are both kept, whatever their distance.
/// Deterministic; returns the number removed. Every kept particle is at least `d` from every
/// other kept one (except pairs of protected ones), every removed one within `d` of a kept one.
pub fn merge_close_particles(x: &[Vector3<f64>], alive: &mut [bool], protected: &[bool], d: f64) -> usize {
    if d <= 0.0 {
        return 0;
    }
    let (lo, hi) = bounding_box((0..x.len()).filter(|&i| alive[i]).map(|i| x[i]));
    let mut grid = PointGrid::new(lo, hi, d, x.len());
    let order: Vec<usize> = (0..x.len())
        .filter(|&i| alive[i] && protected[i])
        .chain((0..x.len()).filter(|&i| alive[i] && !protected[i]))
        .collect();
    let mut removed = 0;
    for i in order {
        let mut near = false;
        if !protected[i] {
            grid.visit(x[i], d, |k| near |= (x[k] - x[i]).norm() < d);
        }
        if near {
            alive[i] = false;
            removed += 1;
        } else {
            grid.insert(x[i], i);
        }
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Of three particles within `d` of the first, the protected one and the first kept one stay;
    /// a far particle stays.
    #[test]
    fn close_particles_merge() {
        let x = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(0.01, 0.0, 0.0),
            Vector3::new(0.0, 0.01, 0.0),
            Vector3::new(1.0, 1.0, 1.0),
        ];
        let mut alive = [true; 4];
        let protected = [false, false, true, false];
        assert_eq!(merge_close_particles(&x, &mut alive, &protected, 0.1), 2);
        assert_eq!(alive, [false, false, true, true]);
    }
}
