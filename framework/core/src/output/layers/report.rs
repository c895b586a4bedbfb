//! The files of `layers/`: the rows of the traction, profile and (3D) section CSVs and the
//! summary with the simplified yield check (the formulas are in the parent module's
//! documentation). Keys and columns are named for their dimension: a 2D run writes what it always
//! wrote, a 3D run the 3D keys (volumes, areas and forces of the model, full-print widths and
//! section areas), the keys of the other dimension left out.

use super::bins::Bins;
use super::{Instant, LayerPost};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write;

/// Header of `traction_<pair>.csv` in 2D (contact lengths per unit depth).
pub const TRACTION_HEADER: &str = "distance_m,mean_traction_pa,contact_length_m,samples";

/// Header of `traction_<pair>.csv` in 3D (contact areas of the model).
pub const TRACTION_HEADER_3D: &str = "distance_m,mean_traction_pa,contact_area_m2,samples";

/// Header of `section_<n>.csv` (3D).
pub const SECTION_HEADER: &str = "layer,plane,x_m,segment,y_m,z_m";

/// Least mean contact length of a bin that can hold the peak traction, as a fraction of the
/// largest bin's: `ℓ̄_b ≥ max_b ℓ̄_b / 2`. The bins at the front edge of the contact are touched
/// by a few nodes at a few steps (example 04: 5 to 12 node samples over 200 steps, `ℓ̄` 2–4 % of
/// the largest), whose mean is no time average.
pub const PEAK_COVERAGE: f64 = 0.5;

/// Description of the steady-state window, in `summary.json`.
pub const WINDOW: &str = "the middle half of the layer's path, [x_s + L/4, x_s + 3L/4]: the layer's area clipped to it \
                          over its length (steady_heights_m); the bins whose centre lies in it (bin_mean_heights_m)";

/// Description of the steady-state window in 3D, in `summary.json`.
pub const WINDOW_3D: &str = "the middle half of the layer's path, [x_s + L/4, x_s + 3L/4]: the layer's volume clipped to \
                             it over its length (steady_section_areas_*); the sections at the midpoints of five equal \
                             parts of it (steady_heights_m, section_*); the bins whose centre lies in it (bin_mean_heights_m)";

/// Whether `v` is NaN (a 2D-only number left out of a 3D summary).
fn is_nan(v: &f64) -> bool {
    v.is_nan()
}

/// One distance bin of a pair's averaged traction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TractionRow {
    /// Centre of the bin, `ξ = x − x_n(t)` (negative: behind the nozzle), m.
    pub distance_m: f64,
    /// Time- and width-averaged vertical traction `t̄(ξ)` (compression < 0), Pa.
    pub mean_traction_pa: f64,
    /// Mean lumped contact measure in the bin over the pair's time, `Σ Δt D_a / T`: a length
    /// (m, per unit depth) in 2D, an area (m², of the model) in 3D.
    pub contact_length_m: f64,
    /// Node samples (nodes × steps) in the bin.
    pub samples: usize,
}

/// The non-empty bins of `bins` accumulated over the time `time`.
pub fn traction_rows(bins: &Bins, time: f64) -> Vec<TractionRow> {
    bins.bins()
        .into_iter()
        .filter(|b| b.samples > 0 && b.weight > 0.0)
        .map(|b| TractionRow {
            distance_m: b.centre,
            mean_traction_pa: b.mean,
            contact_length_m: if time > 0.0 { b.weight / time } else { 0.0 },
            samples: b.samples,
        })
        .collect()
}

/// `traction_<pair>.csv` of a `dim`-dimensional run.
pub fn traction_csv(bins: &Bins, time: f64, dim: usize) -> String {
    let header = if dim == 3 { TRACTION_HEADER_3D } else { TRACTION_HEADER };
    let mut out = format!("{header}\n");
    for r in traction_rows(bins, time) {
        let _ = writeln!(out, "{:e},{:e},{:e},{}", r.distance_m, r.mean_traction_pa, r.contact_length_m, r.samples);
    }
    out
}

/// Thickness of every layer per x bin, `h_l = top_l − top_{l−1}` (`top_0` = the bed's top), where
/// both tops exist.
fn thicknesses(instant: &Instant, bed_top: f64) -> Vec<BTreeMap<i64, f64>> {
    let mut out: Vec<BTreeMap<i64, f64>> = Vec::with_capacity(instant.tops.len());
    for (l, tops) in instant.tops.iter().enumerate() {
        let h = tops
            .iter()
            .filter_map(|(&b, &top)| {
                let below = if l == 0 { Some(bed_top) } else { instant.tops[l - 1].get(&b).copied() };
                below.map(|y| (b, top - y))
            })
            .collect();
        out.push(h);
    }
    out
}

/// Centre of bin `b` of width `w`.
fn centre(b: i64, w: f64) -> f64 {
    (b as f64 + 0.5) * w
}

/// `profile_<n>.csv`: per x bin the top and the thickness of every layer printed (empty where
/// the layer, or for the thickness the one below, has no node in the bin).
pub fn profile_csv(instant: &Instant, bin: f64, bed_top: f64) -> String {
    let n = instant.tops.len();
    let h = thicknesses(instant, bed_top);
    let mut out = String::from("x_m");
    (1..=n).for_each(|l| {
        let _ = write!(out, ",top_layer_{l}_m");
    });
    (1..=n).for_each(|l| {
        let _ = write!(out, ",height_layer_{l}_m");
    });
    out.push('\n');
    let all: std::collections::BTreeSet<i64> = instant.tops.iter().flat_map(|t| t.keys().copied()).collect();
    let cell = |v: Option<&f64>| v.map_or_else(String::new, |v| format!("{v:e}"));
    for b in all {
        let _ = write!(out, "{:e}", centre(b, bin));
        for t in &instant.tops {
            let _ = write!(out, ",{}", cell(t.get(&b)));
        }
        for t in &h {
            let _ = write!(out, ",{}", cell(t.get(&b)));
        }
        out.push('\n');
    }
    out
}

/// `section_<n>.csv` (3D): the outline segments of every layer's section at every plane of its
/// window, two rows (start, end) per segment, `(y, z)` of the modelled material (in the half model
/// the half `y ≥ y_s`). Layers from 1, planes and segments from 0.
pub fn section_csv(instant: &Instant) -> String {
    let mut out = format!("{SECTION_HEADER}\n");
    for (l, layer) in instant.sections.iter().enumerate() {
        for plane in &layer.planes {
            for (k, segment) in plane.outline.iter().enumerate() {
                for p in segment {
                    let _ = writeln!(out, "{},{},{:e},{k},{:e},{:e}", l + 1, plane.index, plane.x, p[0], p[1]);
                }
            }
        }
    }
    out
}

/// One instant `n` layers are printed, in `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct InstantSummary {
    /// Layers printed `n`.
    pub layers: usize,
    /// Time of the instant, s.
    pub time_s: f64,
    /// Steady-state height of every layer (`None`: an empty window or no cell in it), m: in 2D
    /// its area per length over its window `h̄_l = A_l(x_from, x_to) / (x_to − x_from)`; in 3D
    /// the mean height (extent in z) of its sections in the window.
    pub steady_heights_m: Vec<Option<f64>>,
    /// The mean of the bins' thickness `h_l(x_b)` over the bins whose centre lies in the window
    /// (`None`: no such bin), m; the top of a bin is one node's height, so this one follows the
    /// surface nodes.
    pub bin_mean_heights_m: Vec<Option<f64>>,
    /// The window of every layer's steady-state height, `[x_from, x_to]`, m.
    pub windows_m: Vec<[f64; 2]>,
    /// The lowest layer's relative height change since one layer was printed,
    /// `(h̄_1(n) − h̄_1(1)) / h̄_1(1)` (its steady heights).
    pub lowest_layer_relative_height_change: Option<f64>,
    /// 3D: the lowest layer's relative width change since one layer was printed,
    /// `(w̄_1(n) − w̄_1(1)) / w̄_1(1)` (Eq. (37), its `section_widths_full_m`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lowest_layer_relative_width_change: Option<f64>,
    /// Area under every layer's thickness profile (in the x–vertical plane), `Σ_b h_l(x_b) s`, m².
    pub profile_areas_m2: Vec<f64>,
    /// 2D: measure of every layer `Σ V`, m² (per unit depth); empty, and not written, in 3D.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub areas_m2: Vec<f64>,
    /// 3D: volume of every layer `Σ V`, m³ (of the modelled half in the half model).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub volumes_m3: Option<Vec<f64>>,
    /// 3D: steady cross-sectional area of every layer from its volume in the window,
    /// `A_l = V_l(x_from, x_to) / (x_to − x_from)`, of the full print (twice the modelled half's
    /// in the half model), m².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steady_section_areas_full_m2: Option<Vec<Option<f64>>>,
    /// 3D half model: the same of the modelled half, `V_l / (x_to − x_from)`, m².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steady_section_areas_half_model_m2: Option<Vec<Option<f64>>>,
    /// 3D: mean width (extent in y) of every layer's sections in its window, of the full print
    /// (about the symmetry plane in the half model), m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub section_widths_full_m: Option<Vec<Option<f64>>>,
    /// 3D: mean area of every layer's sections in its window, of the full print, m².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub section_areas_full_m2: Option<Vec<Option<f64>>>,
    /// Yielded volume fraction of every layer (the law's `yielded` state field).
    pub yielded_fraction: Vec<f64>,
}

/// One pair (a layer and its substrate), in `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct PairSummary {
    /// Pair index: 0 layer 1 on the bed, `k` layer `k + 1` on layer `k`.
    pub pair: usize,
    /// The upper layer (1-based).
    pub upper_layer: usize,
    /// The substrate: `bed` or `layer_<k>`.
    pub substrate: String,
    /// End time of the first step averaged, s.
    pub from_s: f64,
    /// End time of the last step averaged, s.
    pub to_s: f64,
    /// Steps averaged.
    pub steps: usize,
    /// Time averaged `T`, s.
    pub duration_s: f64,
    /// Peak (most compressive) averaged traction `t̄_max = min_b t̄_b` over the bins with
    /// `ℓ̄_b ≥ max ℓ̄ / 2` ([`PEAK_COVERAGE`]), Pa.
    pub peak_traction_pa: Option<f64>,
    /// Distance to the nozzle of the peak's bin, m.
    pub peak_distance_m: Option<f64>,
    /// 2D: time-mean vertical force through the interface `Σ_b t̄_b ℓ̄_b` (compression < 0), N/m;
    /// NaN, and not written, in 3D.
    #[serde(skip_serializing_if = "is_nan")]
    pub mean_force_n_per_m: f64,
    /// 3D: the same force, N, of the modelled half in the half model.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mean_force_n: Option<f64>,
    /// Substrate yield stress `τ0` at its current age under the nozzle, averaged over `T`, Pa
    /// (`None` for the bed, or a law without a `yield_stress` state field).
    pub substrate_yield_stress_pa: Option<f64>,
    /// `√3 τ0`, Pa.
    pub yield_limit_pa: Option<f64>,
    /// Eq. (38): plastic deformation of the substrate under the nozzle is expected,
    /// `|t̄_max| ≥ √3 τ0`.
    pub plastic_expected: Option<bool>,
    /// Yielded fraction of the substrate computed by the law, mean over `T`.
    pub substrate_yielded_fraction_mean: Option<f64>,
    /// Largest yielded fraction of the substrate at a step of the pair's time.
    pub substrate_yielded_fraction_max: Option<f64>,
}

/// `layers/summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct LayersSummary {
    /// Width of the distance and x bins (the nozzle's row spacing), m.
    pub bin_width_m: f64,
    /// Slot width `d` (the `under the nozzle` region is `|x − x_n| ≤ d/2`), m.
    pub slot_width_m: f64,
    /// Top of the bed, m.
    pub bed_top_m: f64,
    /// The first step recorded (later than 1 for a run resumed from a checkpoint: the averages
    /// then cover only the steps after the resume).
    pub first_step: Option<usize>,
    /// The steady-state window.
    pub steady_window: String,
    /// 3D: whether the model is the half `y ≥ y_s` cut by the symmetry plane.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub half_model: Option<bool>,
    /// 3D: the symmetry plane's `y_s`, m (half model only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub symmetry_plane_y_m: Option<f64>,
    /// 3D: planes per layer window of the sections.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub section_planes: Option<usize>,
    /// Per instant `n` layers are printed.
    pub instants: Vec<InstantSummary>,
    /// Per user-named instant (`output.at`, `profile_at_<k>.csv`), in time order; its `layers`
    /// counts the layer being printed, and its relative change is against the same first-layer
    /// height as `instants`.
    pub named_instants: Vec<NamedInstantSummary>,
    /// Per pair.
    pub pairs: Vec<PairSummary>,
    /// 3D: the middle layer of the last instant as a section of the swept structural mesh
    /// (`sweep_section.csv`), with three layers or more.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sweep_section: Option<super::sweep_section::SweepSection>,
}

/// The summary of `post`.
pub fn summary(post: &LayerPost) -> LayersSummary {
    let instant = |i: &Instant| instant(i, post.bin, post.bed_top, post.dim, post.symmetry);
    let mut instants: Vec<InstantSummary> = post.instants.iter().map(instant).collect();
    instants.sort_by_key(|i| i.layers);
    let one = instants.iter().find(|i| i.layers == 1);
    let first = one.and_then(|i| i.steady_heights_m[0]);
    let first_width = one.and_then(lowest_width);
    let relative = |i: &mut InstantSummary| {
        i.lowest_layer_relative_height_change = first.zip(i.steady_heights_m[0]).map(|(h1, h)| (h - h1) / h1);
        i.lowest_layer_relative_width_change = first_width.zip(lowest_width(i)).map(|(w1, w)| (w - w1) / w1);
    };
    instants.iter_mut().for_each(relative);
    let named_instants = post
        .named
        .iter()
        .map(|(k, i)| {
            let mut instant = instant(i);
            relative(&mut instant);
            NamedInstantSummary { output_at: *k, instant }
        })
        .collect();
    let three = post.dim == 3;
    let pairs = post
        .pairs
        .iter()
        .enumerate()
        .filter(|(_, p)| p.steps > 0)
        .map(|(k, p)| {
            let rows = traction_rows(&p.bins, p.time);
            let covered = rows.iter().map(|r| r.contact_length_m).fold(0.0, f64::max);
            let peak = rows
                .iter()
                .filter(|r| r.contact_length_m >= PEAK_COVERAGE * covered)
                .min_by(|a, b| a.mean_traction_pa.total_cmp(&b.mean_traction_pa));
            let tau0 = (k > 0 && p.yield_stress_covered > 0.0).then(|| p.yield_stress_time / p.yield_stress_covered);
            let limit = tau0.map(|t| 3f64.sqrt() * t);
            let mean_force = if p.time > 0.0 { p.force_time / p.time } else { 0.0 };
            PairSummary {
                pair: k,
                upper_layer: k + 1,
                substrate: if k == 0 { "bed".into() } else { format!("layer_{k}") },
                from_s: p.span.0,
                to_s: p.span.1,
                steps: p.steps,
                duration_s: p.time,
                peak_traction_pa: peak.map(|r| r.mean_traction_pa),
                peak_distance_m: peak.map(|r| r.distance_m),
                mean_force_n_per_m: if three { f64::NAN } else { mean_force },
                mean_force_n: three.then_some(mean_force),
                substrate_yield_stress_pa: tau0,
                yield_limit_pa: limit,
                plastic_expected: limit.zip(peak).map(|(l, r)| r.mean_traction_pa.abs() >= l),
                substrate_yielded_fraction_mean: (k > 0 && p.time > 0.0).then(|| p.yielded_time / p.time),
                substrate_yielded_fraction_max: (k > 0).then_some(p.yielded_max),
            }
        })
        .collect();
    LayersSummary {
        bin_width_m: post.bin,
        slot_width_m: post.width,
        bed_top_m: post.bed_top,
        first_step: post.first_step,
        steady_window: if three { WINDOW_3D } else { WINDOW }.into(),
        half_model: three.then_some(post.symmetry.is_some()),
        symmetry_plane_y_m: post.symmetry.filter(|_| three),
        section_planes: three.then_some(super::sections::PLANES),
        instants,
        named_instants,
        pairs,
        sweep_section: post.sweep_section(),
    }
}

/// A user-named instant in `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct NamedInstantSummary {
    /// Its position `k` in `output.at` (1-based: `profile_at_<k>.csv`).
    pub output_at: usize,
    /// The profiles' summary at that instant.
    #[serde(flatten)]
    pub instant: InstantSummary,
}

/// The steady height `A / (x_to − x_from)` of a layer with area `area` in the window
/// `(x_from, x_to)`; `None` for an empty window or a layer without area in it.
fn area_height((from, to): (f64, f64), area: f64) -> Option<f64> {
    (to > from && area > 0.0).then(|| area / (to - from))
}

/// The lowest layer's section width of an instant (3D).
fn lowest_width(i: &InstantSummary) -> Option<f64> {
    i.section_widths_full_m.as_ref().and_then(|w| w.first().copied().flatten())
}

/// The summary of one instant (without the relative changes, which need the first instant);
/// `dim` the mesh's dimension, `symmetry` the half model's plane (3D).
fn instant(i: &Instant, bin: f64, bed_top: f64, dim: usize, symmetry: Option<f64>) -> InstantSummary {
    let three = dim == 3;
    let per_layer = |f: &dyn Fn(&super::sections::LayerSections) -> Option<f64>| -> Option<Vec<Option<f64>>> {
        three.then(|| i.sections.iter().map(f).collect())
    };
    let slab: Vec<Option<f64>> = i.windows.iter().zip(&i.window_measures).map(|(&w, &a)| area_height(w, a)).collect();
    let factor = if symmetry.is_some() { 2.0 } else { 1.0 };
    let h = thicknesses(i, bed_top);
    let bin_means = h
        .iter()
        .zip(&i.windows)
        .map(|(h, &(lo, hi))| {
            let inside: Vec<f64> =
                h.iter().filter(|(b, _)| (lo..=hi).contains(&centre(**b, bin))).map(|(_, v)| *v).collect();
            (!inside.is_empty()).then(|| inside.iter().sum::<f64>() / inside.len() as f64)
        })
        .collect();
    InstantSummary {
        layers: i.layers,
        time_s: i.time,
        steady_heights_m: if three { i.sections.iter().map(|s| s.height()).collect() } else { slab.clone() },
        bin_mean_heights_m: bin_means,
        windows_m: i.windows.iter().map(|&(a, b)| [a, b]).collect(),
        lowest_layer_relative_height_change: None,
        lowest_layer_relative_width_change: None,
        profile_areas_m2: h.iter().map(|h| h.values().sum::<f64>() * bin).collect(),
        areas_m2: if three { Vec::new() } else { i.states.iter().map(|s| s.measure).collect() },
        volumes_m3: three.then(|| i.states.iter().map(|s| s.measure).collect()),
        steady_section_areas_full_m2: three.then(|| slab.iter().map(|a| a.map(|a| factor * a)).collect()),
        steady_section_areas_half_model_m2: (three && symmetry.is_some()).then(|| slab.clone()),
        section_widths_full_m: per_layer(&|s| s.width()),
        section_areas_full_m2: per_layer(&|s| s.area()),
        yielded_fraction: i.states.iter().map(|s| s.yielded_fraction()).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The names in the first column of the docs/output.md table whose header ends in `meaning
    /// (<which>) |`.
    fn documented(which: &str) -> Vec<String> {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/output.md");
        let docs = std::fs::read_to_string(path).expect("docs/output.md");
        let header = format!("| meaning ({which}) |");
        docs.lines()
            .skip_while(|l| !l.ends_with(&header))
            .skip(2)
            .take_while(|l| l.starts_with("| `"))
            .filter_map(|l| l.split('`').nth(1).map(str::to_string))
            .collect()
    }

    fn keys(value: &impl Serialize) -> Vec<String> {
        let json = serde_json::to_value(value).expect("serializes");
        json.as_object().expect("an object").keys().cloned().collect()
    }

    #[test]
    fn area_heights_need_a_window_and_an_area() {
        assert_eq!(area_height((0.05, 0.15), 2e-3), Some(2e-3 / (0.15 - 0.05)));
        assert_eq!(area_height((0.05, 0.05), 2e-3), None, "an empty window");
        assert_eq!(area_height((0.05, 0.15), 0.0), None, "no cell in the window");
    }

    /// A post-processing of `dim` with the instants `instants` and one pair (pair 0 on the bed,
    /// one sample of traction −100 Pa over the measure 0.01 during 1 s).
    fn post(dim: usize, symmetry: Option<f64>, instants: Vec<Instant>) -> LayerPost {
        let mut bins = Bins::new(0.005);
        bins.add(-0.002, -100.0, 0.01);
        let pair = super::super::PairAccumulator {
            bins,
            steps: 1,
            time: 1.0,
            span: (0.0, 1.0),
            force_time: -100.0 * 0.01,
            yield_stress_time: 0.0,
            yield_stress_covered: 0.0,
            yielded_time: 0.0,
            yielded_max: 0.0,
        };
        LayerPost {
            dim,
            symmetry,
            plan: crate::engine::LayerPlan { blocks: vec![0, 1], changes: vec![1.0] },
            bodies: vec![0, 1],
            width: 0.02,
            bin: 0.005,
            bed_top: 0.0,
            pairs: vec![pair],
            instants,
            named: Vec::new(),
            starts: vec![0.0, 0.2],
            ends: vec![0.2],
            first_step: Some(1),
        }
    }

    /// An instant of `layers` layers, each with the measure `measure` in the window `[0.05, 0.15]`
    /// and the sections `sections` (empty in 2D).
    fn synthetic(layers: usize, measure: f64, sections: Vec<super::super::sections::LayerSections>) -> Instant {
        let top: BTreeMap<i64, f64> = (10..30).map(|b| (b, 0.01 * layers as f64)).collect();
        Instant {
            layers,
            time: layers as f64,
            tops: vec![top; layers],
            windows: vec![(0.05, 0.15); layers],
            window_measures: vec![measure; layers],
            sections,
            states: vec![super::super::LayerState { measure: 2.0 * measure, ..Default::default() }; layers],
        }
    }

    /// The sections of a box layer `[0, 0.2] × [0, w] × [0, h]` in the half model (`y_s = 0`).
    fn box_sections(w: f64, h: f64) -> super::super::sections::LayerSections {
        let mesh = crate::mesh::box_mesh([0.0; 3], [0.2, w, h], [8, 2, 2]);
        super::super::sections::layer_sections(&mesh, |_| true, (0.05, 0.15), Some(0.0)).expect("3D")
    }

    /// A 2D summary has exactly the keys it had before 3D existed; a 3D one the 3D keys instead of
    /// the 2D-only ones, with the values of its sections: after two layers the lowest layer is
    /// 10 % wider and 10 % lower (Eq. (37) and the height change to round-off, 1e-12: a few
    /// operations on exact box sections), the slab's areas are `V/(x_to − x_from)` and twice it.
    #[test]
    fn summaries_name_their_dimension() {
        let two = summary(&post(2, None, vec![synthetic(1, 1e-3, Vec::new())]));
        let old_instant = [
            "areas_m2",
            "bin_mean_heights_m",
            "layers",
            "lowest_layer_relative_height_change",
            "profile_areas_m2",
            "steady_heights_m",
            "time_s",
            "windows_m",
            "yielded_fraction",
        ];
        assert_eq!(sorted(keys(&two.instants[0])), old_instant.map(String::from).to_vec());
        assert_eq!(two.instants[0].steady_heights_m, vec![Some(1e-3 / 0.1)]);
        let pair = keys(&two.pairs[0]);
        assert!(pair.contains(&"mean_force_n_per_m".to_string()) && !pair.contains(&"mean_force_n".to_string()));
        let top = keys(&two);
        assert!(!top.iter().any(|k| ["half_model", "symmetry_plane_y_m", "section_planes"].contains(&k.as_str())));
        assert_eq!(two.pairs[0].mean_force_n_per_m, -1.0);

        let (w, h, v) = (0.015, 0.01, 2e-5);
        let first = synthetic(1, v, vec![box_sections(w, h)]);
        let second = synthetic(2, v, vec![box_sections(1.1 * w, 0.9 * h), box_sections(w, h)]);
        let three = summary(&post(3, Some(0.0), vec![second, first]));
        assert_eq!(
            (three.half_model, three.section_planes, three.symmetry_plane_y_m),
            (Some(true), Some(5), Some(0.0))
        );
        let i = &three.instants[1];
        assert_eq!(i.layers, 2);
        let k = keys(i);
        assert!(!k.contains(&"areas_m2".to_string()) && k.contains(&"volumes_m3".to_string()));
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
        assert!(
            close(i.lowest_layer_relative_width_change.unwrap(), 0.1),
            "{:?}",
            i.lowest_layer_relative_width_change
        );
        assert!(close(i.lowest_layer_relative_height_change.unwrap(), -0.1));
        assert!(close(i.section_widths_full_m.as_ref().unwrap()[0].unwrap(), 2.0 * 1.1 * w));
        assert!(close(i.section_areas_full_m2.as_ref().unwrap()[1].unwrap(), 2.0 * w * h));
        assert!(close(i.steady_heights_m[0].unwrap(), 0.9 * h));
        assert!(close(i.steady_section_areas_full_m2.as_ref().unwrap()[0].unwrap(), 2.0 * v / 0.1));
        assert!(close(i.steady_section_areas_half_model_m2.as_ref().unwrap()[0].unwrap(), v / 0.1));
        assert_eq!(three.instants[0].lowest_layer_relative_width_change, Some(0.0));
        let pair = keys(&three.pairs[0]);
        assert!(pair.contains(&"mean_force_n".to_string()) && !pair.contains(&"mean_force_n_per_m".to_string()));
        assert_eq!(three.pairs[0].mean_force_n, Some(-1.0));
        let whole = summary(&post(3, None, vec![synthetic(1, v, vec![box_sections(w, h)])]));
        assert!(whole.instants[0].steady_section_areas_half_model_m2.is_none());
        assert_eq!(whole.half_model, Some(false));
    }

    /// `section_<n>.csv`: two rows per outline segment, every row on the section's plane
    /// index and x, and the traction header of each dimension.
    #[test]
    fn section_and_traction_files() {
        let i = synthetic(1, 1e-5, vec![box_sections(0.015, 0.01)]);
        let csv = section_csv(&i);
        let mut lines = csv.lines();
        assert_eq!(lines.next(), Some(SECTION_HEADER));
        let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
        let segments: usize = i.sections[0].planes.iter().map(|p| p.outline.len()).sum();
        assert_eq!(rows.len(), 2 * segments);
        assert!(rows.iter().all(|r| r.len() == 6 && r[0] == "1"));
        let mut bins = Bins::new(0.005);
        bins.add(0.001, -10.0, 1.0);
        assert!(traction_csv(&bins, 1.0, 3).starts_with(&format!("{TRACTION_HEADER_3D}\n")));
        assert!(traction_csv(&bins, 1.0, 2).starts_with(&format!("{TRACTION_HEADER}\n")));
    }

    fn sorted(mut v: Vec<String>) -> Vec<String> {
        v.sort_unstable();
        v
    }

    /// docs/output.md lists the traction (2D and 3D) and section columns in file order and
    /// exactly the keys of `layers/summary.json`, its instants and its pairs (with every key of
    /// either dimension present).
    #[test]
    fn docs_list_the_columns_and_keys() {
        assert_eq!(documented("traction").join(","), TRACTION_HEADER);
        assert_eq!(documented("traction, 3D").join(","), TRACTION_HEADER_3D);
        assert_eq!(documented("section").join(","), SECTION_HEADER);
        let pair = PairSummary {
            pair: 0,
            upper_layer: 1,
            substrate: String::new(),
            from_s: 0.0,
            to_s: 0.0,
            steps: 0,
            duration_s: 0.0,
            peak_traction_pa: None,
            peak_distance_m: None,
            mean_force_n_per_m: 0.0,
            mean_force_n: Some(0.0),
            substrate_yield_stress_pa: None,
            yield_limit_pa: None,
            plastic_expected: None,
            substrate_yielded_fraction_mean: None,
            substrate_yielded_fraction_max: None,
        };
        let instant = InstantSummary {
            layers: 1,
            time_s: 0.0,
            steady_heights_m: Vec::new(),
            bin_mean_heights_m: Vec::new(),
            windows_m: Vec::new(),
            lowest_layer_relative_height_change: None,
            lowest_layer_relative_width_change: Some(0.0),
            profile_areas_m2: Vec::new(),
            areas_m2: vec![0.0],
            volumes_m3: Some(Vec::new()),
            steady_section_areas_full_m2: Some(Vec::new()),
            steady_section_areas_half_model_m2: Some(Vec::new()),
            section_widths_full_m: Some(Vec::new()),
            section_areas_full_m2: Some(Vec::new()),
            yielded_fraction: Vec::new(),
        };
        let summary = LayersSummary {
            bin_width_m: 0.0,
            slot_width_m: 0.0,
            bed_top_m: 0.0,
            first_step: None,
            steady_window: WINDOW.into(),
            half_model: Some(true),
            symmetry_plane_y_m: Some(0.0),
            section_planes: Some(5),
            instants: Vec::new(),
            named_instants: Vec::new(),
            pairs: Vec::new(),
            sweep_section: Some(super::super::sweep_section::SweepSection {
                layer: 2,
                after_layers: 3,
                planes: 5,
                height_m: 0.0,
                contact_width_m: 0.0,
                width_m: 0.0,
                area_m2: 0.0,
                simulated_area_m2: 0.0,
                polygon: Vec::new(),
            }),
        };
        assert_eq!(sorted(documented("sweep section")), sorted(keys(summary.sweep_section.as_ref().unwrap())));
        assert_eq!(sorted(documented("pair")), sorted(keys(&pair)));
        assert_eq!(sorted(documented("instant")), sorted(keys(&instant)));
        assert_eq!(sorted(documented("layers summary")), sorted(keys(&summary)));
        let named = NamedInstantSummary { output_at: 1, instant: instant.clone() };
        let mut named_keys = keys(&instant);
        named_keys.extend(documented("named instant"));
        assert_eq!(sorted(keys(&named)), sorted(named_keys), "a named instant: an instant's keys and `output_at`");
    }
}
