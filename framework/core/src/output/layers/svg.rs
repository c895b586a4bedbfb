//! `layers/sections.svg`: the cross-sections of the lowest layers after 1, 2, 3, … layers (the seed
//! paper's Fig. 8(a)), drawn as plain SVG text (the core has no plotting dependency; the
//! script crate's plots use `plotters`, which the core does not link).
//!
//! Every instant `n` is one colour: the outline segments `(y, z)` of layers `1 … n` at the middle
//! plane of each layer's window ([`LayerSections::middle`](super::sections::LayerSections::middle)),
//! in the half model with their mirror image `y → 2 y_s − y` dashed (the full print's section)
//! and without the segments of the cut face on the symmetry plane (inside the full print's
//! section): those within [`ON_SYMMETRY`] of the plane at both ends and steeper than 45°. The
//! plane's `symmetry` contact is bilateral and keeps the face's nodes on it (with the earlier
//! unilateral contact a two-layer run stood off it by 0.15 mm to 2.5 mm); a face farther off
//! than [`ON_SYMMETRY`] is drawn, the figure then shows the gap at the centre.
//! `section_<n>.csv` keeps every segment.
//! The axes are in mm with equal scales: a point maps to the pixel
//! `(X, Y) = (m + s (y − y_min), H − m − s (z − z_min))`, `s = min((W − 2m)/(y_max − y_min),
//! (H − 2m)/(z_max − z_min))`, over the bounding box of every segment drawn.

use std::fmt::Write;

/// Picture size `W × H` and margin `m`, px.
const WIDTH: f64 = 720.0;
const HEIGHT: f64 = 480.0;
const MARGIN: f64 = 60.0;

/// Distance from the symmetry plane, as a fraction of the picture's `y` range, within which a
/// steep outline segment is taken for the cut face and left out: 1 % of the range is 6 px (600 px
/// across), so what is left out would be drawn within 12 px of its own mirror image, and a
/// material standing off the plane by more (a gap in the full print's section) stays visible.
const ON_SYMMETRY: f64 = 1e-2;

/// Colours of the instants, in order (repeated past the sixth).
const COLOURS: [&str; 6] = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf"];

/// An outline segment `[(y, z), (y, z)]`, m.
pub type Segment = [[f64; 2]; 2];

/// One instant of the figure: `n` layers printed and the outline segments drawn for it.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureInstant {
    /// Layers printed `n`.
    pub layers: usize,
    /// Segments of the lowest layers' outlines, m.
    pub segments: Vec<Segment>,
}

/// A tick step for the range `r` (> 0): `1, 2 or 5 × 10^k` giving 3 to 10 ticks.
fn tick_step(r: f64) -> f64 {
    let e = 10f64.powf((r / 5.0).log10().floor());
    [1.0, 2.0, 5.0, 10.0].into_iter().map(|f| f * e).find(|&s| r / s <= 10.0 && r / s >= 2.5).unwrap_or(e)
}

/// The map from `(y, z)` (m) to pixels over the bounding box `[y0, y1] × [z0, z1]`.
#[derive(Debug, Clone, Copy)]
struct Frame {
    y0: f64,
    z0: f64,
    scale: f64,
}

impl Frame {
    fn new(y: [f64; 2], z: [f64; 2]) -> Self {
        let dy = (y[1] - y[0]).max(f64::MIN_POSITIVE);
        let dz = (z[1] - z[0]).max(f64::MIN_POSITIVE);
        Self { y0: y[0], z0: z[0], scale: ((WIDTH - 2.0 * MARGIN) / dy).min((HEIGHT - 2.0 * MARGIN) / dz) }
    }

    fn px(&self, p: [f64; 2]) -> (f64, f64) {
        (MARGIN + self.scale * (p[0] - self.y0), HEIGHT - MARGIN - self.scale * (p[1] - self.z0))
    }
}

/// One `<path>` of the segments, `M X Y L X Y` per segment.
fn path(frame: &Frame, segments: &[Segment], colour: &str, dashed: bool) -> String {
    let mut d = String::new();
    for &[a, b] in segments {
        let ((xa, ya), (xb, yb)) = (frame.px(a), frame.px(b));
        let _ = write!(d, "M{xa:.2} {ya:.2}L{xb:.2} {yb:.2}");
    }
    let dash = if dashed { " stroke-dasharray=\"4 3\" stroke-opacity=\"0.6\"" } else { "" };
    format!("<path d=\"{d}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"1.5\"{dash}/>\n")
}

/// The figure of `instants`; `symmetry`: `Some(y_s)` in the half model (mirror drawn dashed).
pub fn sections_svg(instants: &[FigureInstant], symmetry: Option<f64>) -> String {
    let mirror = |s: &Segment| s.map(|p| [2.0 * symmetry.unwrap_or(0.0) - p[0], p[1]]);
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{WIDTH}\" height=\"{HEIGHT}\" viewBox=\"0 0 {WIDTH} {HEIGHT}\" \
         font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    );
    let mut points = instants.iter().flat_map(|i| i.segments.iter()).flat_map(|s| {
        let m = symmetry.map(|_| mirror(s));
        s.iter().copied().chain(m.into_iter().flatten()).collect::<Vec<_>>()
    });
    let Some(first) = points.next() else {
        out.push_str("<text x=\"20\" y=\"40\">no layer section</text>\n</svg>\n");
        return out;
    };
    let (y, z) = points.fold(([first[0]; 2], [first[1]; 2]), |(y, z), p| {
        ([y[0].min(p[0]), y[1].max(p[0])], [z[0].min(p[1]), z[1].max(p[1])])
    });
    let frame = Frame::new(y, z);
    let on_plane = |s: &Segment| {
        let steep = (s[1][1] - s[0][1]).abs() > (s[1][0] - s[0][0]).abs();
        steep && symmetry.is_some_and(|y_s| s.iter().all(|p| (p[0] - y_s).abs() <= ON_SYMMETRY * (y[1] - y[0])))
    };
    // Axes with ticks in mm.
    let (left, bottom) = frame.px([y[0], z[0]]);
    let (right, top) = frame.px([y[1], z[1]]);
    let _ = writeln!(
        out,
        "<path d=\"M{left:.2} {top:.2}L{left:.2} {bottom:.2}L{right:.2} {bottom:.2}\" fill=\"none\" stroke=\"black\"/>"
    );
    for (axis, range) in [(0, y), (1, z)] {
        let step = tick_step((range[1] - range[0]) * 1e3).max(f64::MIN_POSITIVE);
        let mut k = (range[0] * 1e3 / step).ceil();
        while k * step <= range[1] * 1e3 * (1.0 + 1e-12) + 1e-12 {
            let value = k * step;
            let (x, yy) = if axis == 0 { frame.px([value * 1e-3, z[0]]) } else { frame.px([y[0], value * 1e-3]) };
            let decimals = (-step.log10().floor()).max(0.0) as usize;
            let label = format!("{value:.decimals$}");
            if axis == 0 {
                let _ = writeln!(
                    out,
                    "<path d=\"M{x:.2} {yy:.2}v5\" stroke=\"black\"/><text x=\"{x:.2}\" y=\"{:.2}\" text-anchor=\"middle\">{label}</text>",
                    yy + 18.0
                );
            } else {
                let _ = writeln!(
                    out,
                    "<path d=\"M{x:.2} {yy:.2}h-5\" stroke=\"black\"/><text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"end\">{label}</text>",
                    x - 8.0,
                    yy + 4.0
                );
            }
            k += 1.0;
        }
    }
    let _ = writeln!(
        out,
        "<text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"middle\">y (mm)</text>",
        (left + right) / 2.0,
        bottom + 40.0
    );
    let _ = writeln!(
        out,
        "<text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"middle\" transform=\"rotate(-90 {:.2} {:.2})\">z (mm)</text>",
        left - 40.0,
        (top + bottom) / 2.0,
        left - 40.0,
        (top + bottom) / 2.0
    );
    for (k, i) in instants.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let drawn: Vec<Segment> = i.segments.iter().filter(|s| !on_plane(s)).copied().collect();
        out.push_str(&path(&frame, &drawn, colour, false));
        if symmetry.is_some() {
            let mirrored: Vec<Segment> = drawn.iter().map(mirror).collect();
            out.push_str(&path(&frame, &mirrored, colour, true));
        }
        let ly = 20.0 + 16.0 * k as f64;
        let s = if i.layers == 1 { "" } else { "s" };
        let _ = writeln!(
            out,
            "<path d=\"M{:.2} {ly:.2}h24\" stroke=\"{colour}\" stroke-width=\"2\"/><text x=\"{:.2}\" y=\"{:.2}\">after {} layer{s}</text>",
            WIDTH - 170.0,
            WIDTH - 140.0,
            ly + 4.0,
            i.layers
        );
    }
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The coordinates of every `M`/`L` command of the `<path>`s drawn in `colour`.
    fn points(svg: &str, colour: &str) -> Vec<(f64, f64)> {
        svg.lines()
            .filter(|l| {
                l.starts_with("<path d=\"M") && l.contains(&format!("stroke=\"{colour}\" stroke-width=\"1.5\""))
            })
            .flat_map(|l| {
                let d = l.split('"').nth(1).unwrap_or("").to_string();
                d.split(['M', 'L'])
                    .filter(|s| !s.is_empty())
                    .map(|s| {
                        let mut v = s.split(' ').map(|t| t.parse::<f64>().expect("a number"));
                        (v.next().unwrap(), v.next().unwrap())
                    })
                    .collect::<Vec<_>>()
            })
            .collect()
    }

    /// A square outline `[0, 0.01] × [0, 0.01]` (m) after one layer and a taller rectangle after
    /// two, half model at `y_s = 0`: the bounding box is `[−0.01, 0.01] × [0, 0.02]`, the scale
    /// `min(600/0.02, 360/0.02) = 18000 px/m`, so `(0.01, 0.02)` maps to
    /// `(60 + 18000·0.02, 480 − 60 − 18000·0.02) = (420, 60)`, to the printed 0.01 px; one solid
    /// and one dashed path per instant, in its colour, and a legend entry each.
    #[test]
    fn outlines_map_to_pixels_with_equal_scales() {
        // The last segment is the cut face on the symmetry plane y = 0 (standing off it by up to
        // 1e-5 m, 0.05 % of the 0.02 m range, within ON_SYMMETRY): left out of the figure.
        let square = |h: f64| {
            vec![[[0.0, 0.0], [0.01, 0.0]], [[0.01, 0.0], [0.01, h]], [[0.01, h], [0.0, h]], [[1e-5, h], [0.0, 0.0]]]
        };
        let instants =
            [FigureInstant { layers: 1, segments: square(0.01) }, FigureInstant { layers: 2, segments: square(0.02) }];
        let svg = sections_svg(&instants, Some(0.0));
        assert!(svg.starts_with("<svg ") && svg.ends_with("</svg>\n"));
        assert_eq!(svg.matches("stroke-dasharray").count(), 2, "one mirrored path per instant");
        assert!(svg.contains("after 1 layer<") && svg.contains("after 2 layers<"));
        let second = points(&svg, COLOURS[1]);
        assert!(second.iter().any(|&(x, y)| (x - 420.0).abs() < 0.01 && (y - 60.0).abs() < 0.01), "{second:?}");
        // The mirror of (0.01, 0.02) is (−0.01, 0.02): the left edge, x = 60.
        assert!(second.iter().any(|&(x, y)| (x - 60.0).abs() < 0.01 && (y - 60.0).abs() < 0.01), "{second:?}");
        assert!(second.iter().all(|&(x, y)| (0.0..=WIDTH).contains(&x) && (0.0..=HEIGHT).contains(&y)));
        // Three segments per path drawn (solid and mirrored): six points each, none on y = 0 only.
        assert_eq!(second.len(), 2 * 2 * 3, "{second:?}");
        let axis_x = 60.0 + 18000.0 * 0.01;
        assert!(!second.windows(2).step_by(2).any(|w| w[0].0 == axis_x && w[1].0 == axis_x), "a segment on the plane");
        let whole = sections_svg(&instants[..1], None);
        assert_eq!(whole.matches("stroke-dasharray").count(), 0, "no mirror in the whole model");
    }

    #[test]
    fn no_section_is_still_a_picture() {
        let svg = sections_svg(&[], Some(0.0));
        assert!(svg.starts_with("<svg ") && svg.ends_with("</svg>\n") && svg.contains("no layer section"));
    }

    #[test]
    fn tick_steps_are_one_two_five() {
        // `1, 2, 5 × 10^k` up to the round-off of `10^k` (1e-12 relative).
        for (range, step) in [(20.0, 2.0), (10.0, 1.0), (3.0, 0.5), (0.4, 0.05), (45.0, 5.0)] {
            assert!((tick_step(range) / step - 1.0).abs() < 1e-12, "{range}: {}", tick_step(range));
        }
    }
}
