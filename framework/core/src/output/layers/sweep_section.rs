//! A printed layer's cross-section as a section of the swept structural mesh (`mesh.sweep.section`,
//! docs/scenes.md; the seed paper's §5 with the layer shape of its §4): the hand-off from a 3D
//! deposition run to element activation of the whole structure.
//!
//! The swept mesh stacks one section per layer with shared nodes, so the section needs flat
//! bottom and top edges of the same width and the layer pitch as its height. A printed layer has
//! neither: its interfaces with the layers below and above are curved and its sides bulge. The
//! rule, at each section plane of a layer `k` with a layer below and a layer above (the outlines
//! of `section_<n>.csv`, full print, `u = |y − y_c|` across from the centre line `y_c`: the
//! symmetry plane of the half model, else the middle of layer `k`'s extent):
//!
//! 1. the stack's outer profile `u(z) = max u` over the outline segments of layers `k − 1`, `k`
//!    and `k + 1` that cross the level `z`;
//! 2. the layer's band `[z_b, z_t]`: `z_b` the notch between layers `k − 1` and `k`, the level of
//!    least `u(z)` between the mid-heights of the two layers (mid-height: the middle of a layer's
//!    extent in z), `z_t` the notch between `k` and `k + 1` likewise, each found on
//!    [`NOTCH_SAMPLES`] levels;
//! 3. the side profile `u_i = u(z_b + i H / LEVELS)`, `i = 0 … LEVELS`, `H = z_t − z_b`.
//!
//! The section is the mean over the planes of `H` and of every `u_i`: bottom and top flat with the
//! contact width `c = u_0 + u_LEVELS` (so both get the same nodes `w = −c/2, 0, c/2`), the sides
//! `w = ±u_i` at `z = i H / LEVELS` for `i = 1 … LEVELS − 1`. In a steady stack the band between
//! two notches holds one layer's material (what leaves one notch at the top enters the next at the
//! bottom), so the polygon's area is compared with the layer's simulated section area: the
//! difference measures how far the stack is from steady and how much the straight edges of the
//! polygon cut off the curved interfaces.

use super::sections::{LayerSections, PlaneSection};
use serde::Serialize;

/// Intervals of the side profile between the bottom and the top notch.
pub const LEVELS: usize = 4;
/// Levels sampled between two layers' mid-heights to find the notch between them: at 1 cm
/// layers a notch is located to 0.1 mm, well below the outlines' cell size.
pub const NOTCH_SAMPLES: usize = 100;

/// The section of layer `layer` after `after_layers` layers, and how it was measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepSection {
    /// The layer `k` (1-based), with a layer below and above it.
    pub layer: usize,
    /// Layers printed at the instant.
    pub after_layers: usize,
    /// Planes that gave a profile (of the layer's [`super::sections::PLANES`]).
    pub planes: usize,
    /// Height `H` (the layer pitch between the notches), m.
    pub height_m: f64,
    /// Contact width `c` of the flat bottom and top, m.
    pub contact_width_m: f64,
    /// Largest width `2 max u_i`, m.
    pub width_m: f64,
    /// Area of the polygon, m².
    pub area_m2: f64,
    /// The layer's mean simulated section area (full print), m².
    pub simulated_area_m2: f64,
    /// The polygon `(w, z)` in boundary order, m.
    #[serde(skip)]
    pub polygon: Vec<[f64; 2]>,
}

impl SweepSection {
    /// The section file `mesh.sweep.section` reads: `w,z` per line, with `#` comments saying where
    /// it comes from.
    pub fn csv(&self) -> String {
        let mut out = format!(
            "# Layer {} of a simulated print after {} layers (strata layers/sweep_section.csv; the rule is in\n\
             # framework/core/src/output/layers/sweep_section.rs), mean over {} planes: height {:.6e} m,\n\
             # contact width {:.6e} m, width {:.6e} m, area {:.6e} m^2 (simulated section {:.6e} m^2).\n\
             # For mesh.sweep: section = this file, height = {:.16e}, width = {:.16e} (or no width).\nw,z\n",
            self.layer,
            self.after_layers,
            self.planes,
            self.height_m,
            self.contact_width_m,
            self.width_m,
            self.area_m2,
            self.simulated_area_m2,
            self.height_m,
            self.width_m
        );
        for p in &self.polygon {
            out.push_str(&format!("{:e},{:e}\n", p[0], p[1]));
        }
        out
    }
}

/// The section of layer `k` (1-based, `1 < k < layers.len()`) from the layers' sections at one
/// instant (`layers[j]` of layer `j + 1`), `None` when no plane gives a profile.
pub fn sweep_section(layers: &[LayerSections], k: usize, symmetry: Option<f64>) -> Option<SweepSection> {
    if k < 2 || k >= layers.len() {
        return None;
    }
    let (below, own, above) = (&layers[k - 2], &layers[k - 1], &layers[k]);
    let profiles: Vec<(f64, Vec<f64>)> = own
        .planes
        .iter()
        .filter_map(|p| plane_profile([plane_at(below, p.x)?, p, plane_at(above, p.x)?], symmetry))
        .collect();
    if profiles.is_empty() {
        return None;
    }
    let m = profiles.len() as f64;
    let height = profiles.iter().map(|(h, _)| h).sum::<f64>() / m;
    let u: Vec<f64> = (0..=LEVELS).map(|i| profiles.iter().map(|(_, u)| u[i]).sum::<f64>() / m).collect();
    let half_contact = 0.5 * (u[0] + u[LEVELS]);
    let level = |i: usize| i as f64 * height / LEVELS as f64;
    let mut polygon = vec![[-half_contact, 0.0], [0.0, 0.0], [half_contact, 0.0]];
    polygon.extend((1..LEVELS).map(|i| [u[i], level(i)]));
    polygon.extend([[half_contact, height], [0.0, height], [-half_contact, height]]);
    polygon.extend((1..LEVELS).rev().map(|i| [-u[i], level(i)]));
    let widest = u.iter().fold(half_contact, |a, &b| a.max(b));
    Some(SweepSection {
        layer: k,
        after_layers: layers.len(),
        planes: profiles.len(),
        height_m: height,
        contact_width_m: 2.0 * half_contact,
        width_m: 2.0 * widest,
        area_m2: super::strip_area::shoelace(&polygon).abs(),
        simulated_area_m2: own.area()?,
        polygon,
    })
}

/// The plane of `sections` at `x` (to round-off), if it cut the layer.
fn plane_at(sections: &LayerSections, x: f64) -> Option<&PlaneSection> {
    sections.planes.iter().find(|p| (p.x - x).abs() <= 1e-9 * x.abs().max(1.0))
}

/// `(H, [u_0 … u_LEVELS])` of one plane from the sections of the layers below, at and above
/// (module doc), `None` if a level has no outline.
fn plane_profile([below, own, above]: [&PlaneSection; 3], symmetry: Option<f64>) -> Option<(f64, Vec<f64>)> {
    let extent = |p: &PlaneSection, axis: usize| {
        let values = p.outline.iter().flat_map(|s| [s[0][axis], s[1][axis]]);
        values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)))
    };
    let centre = symmetry.unwrap_or_else(|| {
        let (lo, hi) = extent(own, 0);
        0.5 * (lo + hi)
    });
    let segments: Vec<[[f64; 2]; 2]> = [below, own, above].iter().flat_map(|p| p.outline.iter().copied()).collect();
    let reach = |z: f64| outer_reach(&segments, centre, z);
    let middle = |p: &PlaneSection| {
        let (lo, hi) = extent(p, 1);
        0.5 * (lo + hi)
    };
    let notch = |from: f64, to: f64| -> Option<f64> {
        let mut best: Option<(f64, f64)> = None;
        for s in 0..=NOTCH_SAMPLES {
            let z = from + (to - from) * s as f64 / NOTCH_SAMPLES as f64;
            let u = reach(z)?;
            if best.is_none_or(|(_, b)| u < b) {
                best = Some((z, u));
            }
        }
        best.map(|(z, _)| z)
    };
    let (z_b, z_t) = (notch(middle(below), middle(own))?, notch(middle(own), middle(above))?);
    let height = z_t - z_b;
    if height <= 0.0 {
        return None;
    }
    let u = (0..=LEVELS).map(|i| reach(z_b + height * i as f64 / LEVELS as f64)).collect::<Option<Vec<f64>>>()?;
    Some((height, u))
}

/// The largest `|y − centre|` where the segments `[(y, z), (y, z)]` cross the level `z` (`None`
/// if none does).
fn outer_reach(segments: &[[[f64; 2]; 2]], centre: f64, z: f64) -> Option<f64> {
    let mut reach: Option<f64> = None;
    for [a, b] in segments {
        let (lo, hi) = (a[1].min(b[1]), a[1].max(b[1]));
        if z < lo || z > hi {
            continue;
        }
        // A horizontal segment on the level crosses it along its whole length.
        let crossing = if hi > lo {
            let y = a[0] + (z - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            (y - centre).abs()
        } else {
            (a[0] - centre).abs().max((b[0] - centre).abs())
        };
        reach = Some(reach.map_or(crossing, |r: f64| r.max(crossing)));
    }
    reach
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Section;

    /// A layer `j` (0-based) of a stack of pitch `pitch`, contact width `c` and sides bulging by
    /// `a sin(π s)` over its height (`s = (z − j pitch)/pitch`), as the outline segments of a
    /// closed polygon with `n` points per side; whole model centred on `y = y_c`.
    fn bulged_layer(j: usize, pitch: f64, c: f64, a: f64, y_c: f64, n: usize) -> PlaneSection {
        let z0 = j as f64 * pitch;
        let side = |sign: f64| {
            (0..=n).map(move |i| {
                let s = i as f64 / n as f64;
                [y_c + sign * (0.5 * c + a * (std::f64::consts::PI * s).sin()), z0 + s * pitch]
            })
        };
        let mut points: Vec<[f64; 2]> = side(1.0).collect();
        points.extend(side(-1.0).collect::<Vec<_>>().into_iter().rev());
        let outline = (0..points.len()).map(|i| [points[i], points[(i + 1) % points.len()]]).collect();
        PlaneSection { index: 2, x: 0.1, width: c + 2.0 * a, height: pitch, area: 0.0, outline }
    }

    /// A steady stack of bulged layers gives its own layer back: the pitch, the contact width and
    /// the side profile at the levels (to round-off where the levels fall on the outline's
    /// points: the outline has as many chords a side as the profile has levels), and a polygon
    /// that `mesh.sweep` accepts, of the area of its chords.
    #[test]
    fn a_steady_stack_gives_its_layer_back() {
        let (pitch, c, a, y_c) = (0.02, 0.03, 0.006, 0.25);
        let layers: Vec<LayerSections> =
            (0..4).map(|j| LayerSections { planes: vec![bulged_layer(j, pitch, c, a, y_c, LEVELS)] }).collect();
        let s = sweep_section(&layers[..3], 2, None).expect("a profile");
        assert_eq!((s.layer, s.after_layers, s.planes), (2, 3, 1));
        assert!((s.height_m - pitch).abs() < 1e-12, "height {}", s.height_m);
        assert!((s.contact_width_m - c).abs() < 1e-12, "contact width {}", s.contact_width_m);
        assert!((s.width_m - (c + 2.0 * a)).abs() < 1e-12, "width {}", s.width_m);
        for i in 1..LEVELS {
            let expected = 0.5 * c + a * (std::f64::consts::PI * i as f64 / LEVELS as f64).sin();
            assert!((s.polygon[2 + i][0] - expected).abs() < 1e-12, "level {i}");
        }
        // The polygon's area by the trapezoid rule on the sides: c H + 2 a H (1 + √2)/4 for four
        // chords a side (the smooth layer's c H + 4 a H / π is 1.1 % more).
        let chords = c * pitch + a * pitch * (1.0 + 2f64.sqrt()) / 2.0;
        assert!((s.area_m2 / chords - 1.0).abs() < 1e-12, "area {} against {chords}", s.area_m2);
        let section = Section::from_polygon(&s.polygon).expect("a valid sweep section");
        assert!((section.height() - pitch).abs() < 1e-12);
        assert_eq!(section.bottom().len(), 3);
        // The half model: only y ≥ y_s modelled, mirrored about the symmetry plane.
        let half: Vec<LayerSections> = layers[..3]
            .iter()
            .map(|l| {
                let mut p = l.planes[0].clone();
                p.outline.retain(|seg| seg[0][0] >= y_c - 1e-12 && seg[1][0] >= y_c - 1e-12);
                LayerSections { planes: vec![p] }
            })
            .collect();
        let h = sweep_section(&half, 2, Some(y_c)).expect("a profile");
        assert!((h.height_m - pitch).abs() < 1e-12 && (h.contact_width_m - c).abs() < 1e-12);
    }

    /// The top and bottom layers have no notch on one side: no section; nor without planes in
    /// common.
    #[test]
    fn only_a_layer_between_two_others_gives_a_section() {
        let layers: Vec<LayerSections> =
            (0..3).map(|j| LayerSections { planes: vec![bulged_layer(j, 0.02, 0.03, 0.006, 0.0, 8)] }).collect();
        assert!(sweep_section(&layers, 1, None).is_none());
        assert!(sweep_section(&layers, 3, None).is_none());
        let mut moved = layers.clone();
        moved[2].planes[0].x = 0.2;
        assert!(sweep_section(&moved, 2, None).is_none());
    }
}
