//! The continuous projection of the pressure gradient that makes the pressure stabilisation
//! consistent (numerics §7; fem/mixed_up.rs, "consistent stabilisation").
//!
//! The linear pressure `p_h` has a constant gradient `∇p_e` in every cell. Its lumped `L2`
//! projection onto continuous linear fields has the nodal values
//! `ξ_a = Σ_{e ∋ a} V_e ∇p_e / Σ_{e ∋ a} V_e` (the lumped mass of cell `e` at each of its nodes is
//! `V_e/(d+1)`; the factor cancels), and its mean over a cell is the *reference gradient*
//! `ξ̄_e = (1/(d+1)) Σ_{a ∈ e} ξ_a`. For a pressure that is linear over the whole mesh, e.g. the
//! hydrostatic `p = ρ g (H − y)`, every `∇p_e` is the same vector, so `ξ_a` and `ξ̄_e` are that
//! vector exactly, at interior and boundary nodes alike; for a mode that oscillates from cell to
//! cell (a checkerboard) the cell gradients cancel in the sums and `ξ̄_e` is much smaller than
//! `∇p_e`.

use super::simplex::shape_gradients;
use crate::mesh::Mesh;
use nalgebra::Vector3;

/// The reference gradient `ξ̄_e` of every cell of `mesh` at positions `x` for the nodal pressure
/// `pressure`; cells of zero or negative measure (none in a valid mesh) are an error naming the
/// cell.
pub fn reference_gradients(mesh: &Mesh, x: &[Vector3<f64>], pressure: &[f64]) -> Result<Vec<Vector3<f64>>, String> {
    let npc = mesh.dim + 1;
    let mut weighted = vec![Vector3::zeros(); mesh.n_nodes()];
    let mut measure = vec![0.0; mesh.n_nodes()];
    for c in 0..mesh.n_cells() {
        let cell = mesh.cell(c);
        let mut xc = [Vector3::zeros(); 4];
        for (m, &n) in cell.iter().enumerate() {
            xc[m] = x[n];
        }
        let (grads, v_e) = shape_gradients(mesh.dim, &xc[..npc])
            .filter(|(_, v)| *v > 0.0)
            .ok_or_else(|| format!("cell {c} is inverted or degenerate"))?;
        let gradient: Vector3<f64> = cell.iter().enumerate().map(|(m, &n)| grads[m] * pressure[n]).sum();
        for &n in cell {
            weighted[n] += gradient * v_e;
            measure[n] += v_e;
        }
    }
    // A node of no cell (a particle that left the domain) has no value, and no cell reads one.
    let nodal: Vec<Vector3<f64>> =
        weighted.iter().zip(&measure).map(|(g, &v)| if v > 0.0 { g / v } else { Vector3::zeros() }).collect();
    Ok((0..mesh.n_cells()).map(|c| mesh.cell(c).iter().map(|&n| nodal[n]).sum::<Vector3<f64>>() / npc as f64).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::rectangle_mesh;

    /// A linear pressure is its own projection, to round-off, in every cell (boundary cells too):
    /// the property that makes the stabilisation vanish on hydrostatic fields.
    #[test]
    fn a_linear_pressure_is_reproduced_in_every_cell() {
        let mesh = rectangle_mesh([0.0, 0.0], [0.2, 0.14], [7, 5]);
        let g = Vector3::new(-3.0e3, -1.52e4, 0.0);
        let p: Vec<f64> = mesh.nodes.iter().map(|x| 2.1e3 + g.dot(x)).collect();
        for (c, xi) in reference_gradients(&mesh, &mesh.nodes, &p).unwrap().iter().enumerate() {
            assert!((xi - g).norm() < 1e-9 * g.norm(), "cell {c}: {xi:?}");
        }
    }

    /// A checkerboard `p = ±1` on the nodes of a structured mesh: its cell gradients are of size
    /// `2/h` and more, its reference gradients in the interior zero (on this mesh the gradients of
    /// each node's cells cancel exactly, by symmetry), so the stabilisation sees all of the mode.
    /// Tolerance: round-off of sums of `O(1/h)` terms.
    #[test]
    fn a_checkerboard_is_mostly_left_to_the_stabilisation() {
        let n = 8;
        let h = 1.0 / n as f64;
        let mesh = rectangle_mesh([0.0, 0.0], [1.0, 1.0], [n, n]);
        let p: Vec<f64> = mesh
            .nodes
            .iter()
            .map(|x| if ((x.x / h).round() + (x.y / h).round()) as i64 % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let xi = reference_gradients(&mesh, &mesh.nodes, &p).unwrap();
        let interior = |c: usize| {
            mesh.cell(c)
                .iter()
                .all(|&a| (h..1.0 - h).contains(&mesh.nodes[a].x) && (h..1.0 - h).contains(&mesh.nodes[a].y))
        };
        let worst = (0..mesh.n_cells()).filter(|&c| interior(c)).map(|c| xi[c].norm()).fold(0.0, f64::max);
        assert!(worst < 1e-12 * (2.0 / h), "largest interior reference gradient {worst}, cell gradients {}", 2.0 / h);
    }
}
