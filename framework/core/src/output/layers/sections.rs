//! The cross-sections of the layers of a 3D print (the seed paper's Fig. 8(a) and Eq. (37),
//! Reinold, Daadouch & Meschke 2024 §4.2): every layer's body cut by planes `x = const`
//! perpendicular to the path ([`slice`](crate::mesh::slice), normal `+x`, in-plane axes
//! `u = y − y_s` across and `v = z` up).
//!
//! The planes: [`PLANES`] = 5 per layer, at the midpoints of five equal parts of the layer's
//! steady-state window, `x_i = x_from + (i + ½)(x_to − x_from)/5`, `i = 0 … 4` (the window is the
//! middle half of the layer's path, away from its start and from the nozzle; five planes sample
//! it at spacings of a tenth of the path, so a section that a remesh perturbs at one plane moves
//! the mean by a fifth of it; midpoints keep the planes off the window's ends).
//!
//! At plane `i` the layer's section `S_i` (the union of the cuts of its cells) has
//!
//! - the width `w_i = u_max − u_min` (extent in `y`), in the half model (material at `y ≥ y_s`,
//!   cut by the symmetry plane `y = y_s`) the full print's `w_i = 2 u_max`;
//! - the height `h_i = v_max − v_min` (extent in `z`: of layer `l`, its bottom on the layer below
//!   to its top);
//! - the area `A_i = |S_i|` (`2 |S_i|` in the half model: the full print's),
//!
//! and the layer's section values are the means over the planes whose cut is not empty,
//! `w̄ = (1/m) Σ_i w_i` etc. The lowest layer's relative width change after `n` layers is
//! `(w̄_1(n) − w̄_1(1)) / w̄_1(1)` (Eq. (37)). The outline of `S_i` (the cut of the layer's
//! boundary faces: segments `(y, z)`, m, in the half model of the modelled half) is kept for
//! `section_<n>.csv` and the figure.

use crate::mesh::{Mesh, SlicePlane, slice};
use nalgebra::Vector3;

/// Planes per layer in its steady-state window (module doc).
pub const PLANES: usize = 5;

/// The planes' positions in the window `(x_from, x_to)`: the midpoints of [`PLANES`] equal parts
/// (none for an empty window).
pub fn plane_positions((from, to): (f64, f64)) -> Vec<f64> {
    if to <= from {
        return Vec::new();
    }
    (0..PLANES).map(|i| from + (i as f64 + 0.5) * (to - from) / PLANES as f64).collect()
}

/// One layer's section at one plane: full-print values (module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneSection {
    /// The plane's index `i` in the window (0 … [`PLANES`] − 1).
    pub index: usize,
    /// The plane `x`, m.
    pub x: f64,
    /// Width `w_i`, m.
    pub width: f64,
    /// Height `h_i`, m.
    pub height: f64,
    /// Area `A_i`, m².
    pub area: f64,
    /// Outline segments `[(y, z), (y, z)]` of the modelled material, m.
    pub outline: Vec<[[f64; 2]; 2]>,
}

/// One layer's sections at the planes of its window.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LayerSections {
    /// The planes whose cut is not empty, in increasing x.
    pub planes: Vec<PlaneSection>,
}

impl LayerSections {
    fn mean(&self, f: impl Fn(&PlaneSection) -> f64) -> Option<f64> {
        let m = self.planes.len();
        (m > 0).then(|| self.planes.iter().map(f).sum::<f64>() / m as f64)
    }

    /// Mean width `w̄` (full print), m.
    pub fn width(&self) -> Option<f64> {
        self.mean(|p| p.width)
    }

    /// Mean height `h̄`, m.
    pub fn height(&self) -> Option<f64> {
        self.mean(|p| p.height)
    }

    /// Mean area `Ā` (full print), m².
    pub fn area(&self) -> Option<f64> {
        self.mean(|p| p.area)
    }

    /// The plane nearest the window's middle (the one the figure draws).
    pub fn middle(&self) -> Option<&PlaneSection> {
        self.planes.get(self.planes.len() / 2)
    }
}

/// The sections of the cells `in_layer` of the 3D `mesh` (current positions) at the planes of the
/// window `window`; `symmetry`: `Some(y_s)` in the half model.
pub fn layer_sections(
    mesh: &Mesh,
    in_layer: impl Fn(usize) -> bool,
    window: (f64, f64),
    symmetry: Option<f64>,
) -> Result<LayerSections, String> {
    let y_s = symmetry.unwrap_or(0.0);
    let mut planes = Vec::new();
    for (index, x) in plane_positions(window).into_iter().enumerate() {
        let plane = SlicePlane::new(Vector3::new(x, y_s, 0.0), Vector3::x(), Vector3::z())?;
        let cut = slice(mesh, &plane, &in_layer)?;
        let Some((u, v)) = cut.extent() else { continue };
        let (width, area) = match symmetry {
            Some(_) => (2.0 * u[1], 2.0 * cut.area()),
            None => (u[1] - u[0], cut.area()),
        };
        // `u = e_u·(x − o)` with `e_u = e_z × e_x = e_y`: `y = y_s + u`; `v = z`.
        let outline = cut.outline.iter().map(|[a, b]| [[y_s + a.x, a.y], [y_s + b.x, b.y]]).collect();
        planes.push(PlaneSection { index, x, width, height: v[1] - v[0], area, outline });
    }
    Ok(LayerSections { planes })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::box_mesh;

    /// Round-off of sums of a hundred products of O(0.01) numbers relative to the result (f64:
    /// 1.1e-16 per operation), far below a misplaced crossing.
    const ROUND_OFF: f64 = 1e-12;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= ROUND_OFF * b.abs().max(1e-3)
    }

    #[test]
    fn planes_are_the_midpoints_of_five_parts() {
        let x = plane_positions((0.1, 0.2));
        assert_eq!(x.len(), PLANES);
        for (i, x) in x.iter().enumerate() {
            assert!((x - (0.11 + 0.02 * i as f64)).abs() < 1e-15, "{i}: {x}");
        }
        assert!(plane_positions((0.2, 0.2)).is_empty());
    }

    /// Two layers of a box `[0, 0.2] × [0, w] × [0, 2h]` (cells below `z = h` layer 1, above layer
    /// 2, by centroid): in the half model (`y_s = 0`) every plane gives the full width `2w`, the
    /// height `h` and the full area `2wh`, and the outline is the rectangle of the modelled half
    /// (length `2(w + h)`, y within `[0, w]`); as a whole model with the box at `y ∈ [−w/2, w/2]`,
    /// the width `w` and the area `wh`; a plane off the layer gives no section.
    #[test]
    fn box_layers_give_their_width_height_and_area() {
        let (w, h) = (0.015, 0.01);
        let mesh = box_mesh([0.0, 0.0, 0.0], [0.2, w, 2.0 * h], [20, 3, 4]);
        let centroid_z = |c: usize| mesh.cell(c).iter().map(|&n| mesh.nodes[n].z).sum::<f64>() / 4.0;
        for (layer, below) in [(1, true), (2, false)] {
            let s = layer_sections(&mesh, |c| (centroid_z(c) < h) == below, (0.05, 0.15), Some(0.0)).unwrap();
            assert_eq!(s.planes.len(), PLANES, "layer {layer}");
            for p in &s.planes {
                assert!(
                    close(p.width, 2.0 * w) && close(p.height, h) && close(p.area, 2.0 * w * h),
                    "layer {layer}: {p:?}"
                );
                let length: f64 = p.outline.iter().map(|[a, b]| (b[0] - a[0]).hypot(b[1] - a[1])).sum();
                assert!(close(length, 2.0 * (w + h)), "outline {length}");
                let z0 = if below { 0.0 } else { h };
                assert!(p.outline.iter().flatten().all(|q| q[0] >= -1e-15 && q[0] <= w + 1e-15 && q[1] >= z0 - 1e-15));
            }
            assert!(close(s.width().unwrap(), 2.0 * w) && close(s.height().unwrap(), h));
            assert!(close(s.area().unwrap(), 2.0 * w * h));
        }
        let mut whole = mesh.clone();
        whole.nodes.iter_mut().for_each(|x| x.y -= w / 2.0);
        let s = layer_sections(&whole, |_| true, (0.0, 0.2), None).unwrap();
        assert!(
            close(s.width().unwrap(), w)
                && close(s.height().unwrap(), 2.0 * h)
                && close(s.area().unwrap(), 2.0 * w * h)
        );
        let off = layer_sections(&mesh, |_| true, (0.3, 0.5), Some(0.0)).unwrap();
        assert!(off.planes.is_empty() && off.width().is_none() && off.middle().is_none());
    }

    /// A layer that bulges (the box sheared to `y' = y (1 + k z)`, whose faces stay planar: the
    /// section is the trapezoid of widths `w` at the bottom and `w (1 + k h)` at the top): the
    /// width is the largest, `2w(1 + kh)` in the half model, the area the trapezoid's
    /// `2 h w (1 + kh/2)`, whatever the plane.
    #[test]
    fn a_trapezoidal_section_gives_its_widest_width_and_its_area() {
        let (w, h, k) = (0.02, 0.01, 30.0);
        let mut mesh = box_mesh([0.0, 0.0, 0.0], [0.1, w, h], [10, 4, 3]);
        mesh.nodes.iter_mut().for_each(|x| x.y *= 1.0 + k * x.z);
        let s = layer_sections(&mesh, |_| true, (0.013, 0.087), Some(0.0)).unwrap();
        for p in &s.planes {
            assert!(close(p.width, 2.0 * w * (1.0 + k * h)), "{p:?}");
            assert!(close(p.area, 2.0 * h * w * (1.0 + k * h / 2.0)), "{p:?}");
        }
    }
}
