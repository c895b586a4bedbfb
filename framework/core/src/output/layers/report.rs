//! The files of `layers/`: the rows of the traction and profile CSVs and the summary with the
//! simplified yield check (the formulas are in the parent module's documentation).

use super::bins::Bins;
use super::{Instant, LayerPost};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write;

/// Header of `traction_<pair>.csv`.
pub const TRACTION_HEADER: &str = "distance_m,mean_traction_pa,contact_length_m,samples";

/// Least mean contact length of a bin that can hold the peak traction, as a fraction of the
/// largest bin's: `ℓ̄_b ≥ max_b ℓ̄_b / 2`. The bins at the front edge of the contact are touched
/// by a few nodes at a few steps (example 04: 5 to 12 node samples over 200 steps, `ℓ̄` 2–4 % of
/// the largest), whose mean is no time average.
pub const PEAK_COVERAGE: f64 = 0.5;

/// Description of the steady-state window, in `summary.json`.
pub const WINDOW: &str = "the middle half of the layer's path, [x_s + L/4, x_s + 3L/4]: the layer's area clipped to it \
                          over its length (steady_heights_m); the bins whose centre lies in it (bin_mean_heights_m)";

/// One distance bin of a pair's averaged traction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TractionRow {
    /// Centre of the bin, `ξ = x − x_n(t)` (negative: behind the nozzle), m.
    pub distance_m: f64,
    /// Time- and width-averaged vertical traction `t̄(ξ)` (compression < 0), Pa.
    pub mean_traction_pa: f64,
    /// Mean lumped contact length in the bin over the pair's time, `Σ Δt D_a / T`, m.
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

/// `traction_<pair>.csv`.
pub fn traction_csv(bins: &Bins, time: f64) -> String {
    let mut out = format!("{TRACTION_HEADER}\n");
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

/// One instant `n` layers are printed, in `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct InstantSummary {
    /// Layers printed `n`.
    pub layers: usize,
    /// Time of the instant, s.
    pub time_s: f64,
    /// Steady-state height of every layer, its area per length over its window
    /// `h̄_l = A_l(x_from, x_to) / (x_to − x_from)` (`None`: an empty window or no cell in it), m.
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
    /// Area under every layer's thickness profile, `Σ_b h_l(x_b) s`, m² (per unit depth).
    pub profile_areas_m2: Vec<f64>,
    /// Measure of every layer `Σ V`, m² (per unit depth).
    pub areas_m2: Vec<f64>,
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
    /// Time-mean vertical force through the interface `Σ_b t̄_b ℓ̄_b` (compression < 0), N/m.
    pub mean_force_n_per_m: f64,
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
    /// Per instant `n` layers are printed.
    pub instants: Vec<InstantSummary>,
    /// Per user-named instant (`output.at`, `profile_at_<k>.csv`), in time order; its `layers`
    /// counts the layer being printed, and its relative change is against the same first-layer
    /// height as `instants`.
    pub named_instants: Vec<NamedInstantSummary>,
    /// Per pair.
    pub pairs: Vec<PairSummary>,
}

/// The summary of `post`.
pub fn summary(post: &LayerPost) -> LayersSummary {
    let mut instants: Vec<InstantSummary> = post.instants.iter().map(|i| instant(i, post.bin, post.bed_top)).collect();
    instants.sort_by_key(|i| i.layers);
    let first = instants.iter().find(|i| i.layers == 1).and_then(|i| i.steady_heights_m[0]);
    for i in &mut instants {
        i.lowest_layer_relative_height_change = first.zip(i.steady_heights_m[0]).map(|(h1, h)| (h - h1) / h1);
    }
    let named_instants = post
        .named
        .iter()
        .map(|(k, i)| {
            let mut instant = instant(i, post.bin, post.bed_top);
            instant.lowest_layer_relative_height_change =
                first.zip(instant.steady_heights_m[0]).map(|(h1, h)| (h - h1) / h1);
            NamedInstantSummary { output_at: *k, instant }
        })
        .collect();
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
                mean_force_n_per_m: if p.time > 0.0 { p.force_time / p.time } else { 0.0 },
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
        steady_window: WINDOW.into(),
        instants,
        named_instants,
        pairs,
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

/// The summary of one instant (without the relative change, which needs the first instant).
fn instant(i: &Instant, bin: f64, bed_top: f64) -> InstantSummary {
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
        steady_heights_m: i.windows.iter().zip(&i.window_areas).map(|(&w, &a)| area_height(w, a)).collect(),
        bin_mean_heights_m: bin_means,
        windows_m: i.windows.iter().map(|&(a, b)| [a, b]).collect(),
        lowest_layer_relative_height_change: None,
        profile_areas_m2: h.iter().map(|h| h.values().sum::<f64>() * bin).collect(),
        areas_m2: i.states.iter().map(|s| s.measure).collect(),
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

    fn sorted(mut v: Vec<String>) -> Vec<String> {
        v.sort_unstable();
        v
    }

    /// docs/output.md lists the traction columns in file order and exactly the keys of
    /// `layers/summary.json`, its instants and its pairs.
    #[test]
    fn docs_list_the_columns_and_keys() {
        assert_eq!(documented("traction").join(","), TRACTION_HEADER);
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
            profile_areas_m2: Vec::new(),
            areas_m2: Vec::new(),
            yielded_fraction: Vec::new(),
        };
        let summary = LayersSummary {
            bin_width_m: 0.0,
            slot_width_m: 0.0,
            bed_top_m: 0.0,
            first_step: None,
            steady_window: WINDOW.into(),
            instants: Vec::new(),
            named_instants: Vec::new(),
            pairs: Vec::new(),
        };
        assert_eq!(sorted(documented("pair")), sorted(keys(&pair)));
        assert_eq!(sorted(documented("instant")), sorted(keys(&instant)));
        assert_eq!(sorted(documented("layers summary")), sorted(keys(&summary)));
        let named = NamedInstantSummary { output_at: 1, instant: instant.clone() };
        let mut named_keys = keys(&instant);
        named_keys.extend(documented("named instant"));
        assert_eq!(sorted(keys(&named)), sorted(named_keys), "a named instant: an instant's keys and `output_at`");
    }
}
