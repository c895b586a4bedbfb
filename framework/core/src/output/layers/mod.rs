//! The seed paper's post-processing of a layered print (`[nozzle.layer_bodies]`; Reinold,
//! Daadouch & Meschke 2024, §4.2; numerics §13), accumulated over the accepted steps and written
//! into `layers/` of the run's directory (docs/output.md):
//!
//! The vertical axis is the mesh's last (`dim − 1`): `y` in 2D (plane strain, measures per unit
//! depth), `z` in 3D (the nozzle moving along `x`, across the path `y`; in the half model the
//! material at `y ≥ y_s` of the symmetry plane, [`sample::symmetry_plane`]).
//!
//! - **contact tractions** (`traction_<pair>.csv`): pair 0 is layer 1 on the bed, pair `k ≥ 1`
//!   layer `k + 1` on layer `k`. At every step while the upper layer of a pair is printed, the
//!   vertical traction `t_z` on the upper body (compression < 0; [`sample`]) of every node in
//!   contact is binned by its distance to the nozzle `ξ = x − x_n(t)` (bins of the nozzle's row
//!   spacing, edges at `ξ = i·s`) and averaged over the width and over time in the nozzle's
//!   frame, weighted by the node's lumped contact measure `D_a` (a length in 2D, an area in 3D)
//!   and the step size: `t̄(ξ_b) = Σ_steps Σ_{a∈b} Δt D_a t_z,a / Σ_steps Σ_{a∈b} Δt D_a`, a
//!   force per area (Pa) in both. The mean contact measure of the bin over the pair's time,
//!   `ℓ̄_b = Σ Δt D_a / T` (m in 2D, m² in 3D: in 3D the contact area of the bin, across the
//!   width), makes `Σ_b t̄_b ℓ̄_b` the time-mean vertical force through the interface,
//!   `−(1/T) ∫ F_z dt` (N/m in 2D, N in 3D — of the modelled half in the half model;
//!   quasi-static balance: the upper layer's weight less what the inlet carries).
//! - **profiles** (`profile_<n>.csv`) at the instants `n = 1, 2, …` layers are printed (the
//!   layer changes and the end of the run): the top of every layer per x bin (largest `y` in 2D,
//!   largest `z` in 3D of its nodes) and its thickness `h_l(x) = top_l(x) − top_{l−1}(x)`
//!   (`top_0` = the bed's top).
//! - **steady heights** (2D) and **steady cross-sections** (3D): over the middle half of the
//!   layer's path, the window
//!   `[x_from, x_to] = [x_s + L/4, x_s + 3L/4]` (`x_s`, `x_s + L` the nozzle's x where it started
//!   and, at that instant, where it is or left the layer), the steady-state height of layer `l`
//!   is its area per length `h̄_l = A_l(x_from, x_to) / (x_to − x_from)`, `A_l` the area of the
//!   layer's cells (current configuration) clipped exactly to the strip `x_from ≤ x ≤ x_to`
//!   ([`strip_area`]): the mean thickness over the window where the layer covers it, whatever
//!   the positions of its nodes. Next to it, for comparison, the mean of `h_l` over the bins whose
//!   centre lies in the window (the top of a bin is one node's height: a remesh that moves one
//!   surface node moves it by a fraction of a cell). In 3D the same window gives the layer's
//!   steady cross-sectional area `A_l = V_l(x_from, x_to) / (x_to − x_from)`, `V_l` the volume of
//!   its tetrahedra clipped exactly to the slab `x_from ≤ x ≤ x_to` ([`slab_volume`]); in the
//!   half model that is the modelled half's, and `2 A_l` the full print's.
//! - **sections** (3D, [`sections`]): every layer cut by planes `x = const` in its window (five,
//!   at the midpoints of five equal parts): its width (extent in `y`, doubled about the symmetry
//!   plane in the half model), height (extent in `z`) and area, means over the planes; in 3D
//!   these heights are the steady heights `h̄_l`. The outlines (`section_<n>.csv`) and the figure
//!   of the lowest layers' outlines after 1, 2, … layers (`sections.svg`, [`svg`]).
//! - **sweep section** (3D, three layers or more, [`sweep_section`]): the middle layer of the
//!   last instant as a section file of the swept structural mesh (`sweep_section.csv`).
//! - **summary** (`summary.json`): per instant the steady heights, the lowest layer's relative
//!   height change `(h_1(n) − h_1(1)) / h_1(1)` (in 3D also the relative width change
//!   `(w_1(n) − w_1(1)) / w_1(1)`, Eq. (37), and the sections' widths and areas) and the yielded
//!   fraction of every layer; per
//!   pair the peak averaged traction `t̄_max = min_b t̄_b` over the bins whose mean contact
//!   length is at least half the largest bin's (`ℓ̄_b ≥ max ℓ̄ / 2`), the substrate's yield stress `τ0` at
//!   its current age under the nozzle (mean of the law's `yield_stress` state field over the
//!   substrate's stress points within `|x − x_n| ≤ d/2`, averaged over the pair's time), and
//!   the simplified yield check of Eq. (38): plastic deformation of the substrate is expected
//!   when `|t̄_max| ≥ √3 τ0`; next to it the yielded fraction of the substrate the law computed
//!   (the `yielded` state field, as the structure monitor counts it), its mean and largest value
//!   over the pair's time.

mod bins;
mod report;
mod sample;
pub mod sections;
pub mod slab_volume;
pub mod strip_area;
pub mod svg;
pub mod sweep_section;

pub use bins::{Bin, Bins};
pub use report::{InstantSummary, LayersSummary, NamedInstantSummary, PairSummary, TractionRow};
pub use sample::{LayerState, TractionSample};

use crate::engine::{LayerPlan, Simulation};
use std::collections::BTreeMap;
use std::path::Path;

/// The tractions of one pair, accumulated while its upper layer is printed.
#[derive(Debug, Clone)]
struct PairAccumulator {
    /// `t_z` binned by `ξ = x − x_n`, weights `Δt D_a`.
    bins: Bins,
    /// Steps and time `T` accumulated, s; the first and last step's end time, s.
    steps: usize,
    time: f64,
    span: (f64, f64),
    /// `∫ Σ_a D_a t_z,a dt` (N/m · s in 2D).
    force_time: f64,
    /// `∫ τ0 dt` and the time it covers (steps with a substrate point under the nozzle).
    yield_stress_time: f64,
    yield_stress_covered: f64,
    /// `∫ f_yielded dt` of the substrate and its largest value.
    yielded_time: f64,
    yielded_max: f64,
}

/// One instant `n` layers are printed.
#[derive(Debug, Clone)]
struct Instant {
    layers: usize,
    time: f64,
    /// The top of every layer printed, per x bin.
    tops: Vec<BTreeMap<i64, f64>>,
    /// The x window of every layer's steady-state height, m.
    windows: Vec<(f64, f64)>,
    /// The measure of every layer inside its window: in 2D the area `A_l(x_from, x_to)`, m² (per
    /// unit depth); in 3D the volume `V_l(x_from, x_to)`, m³ (of the modelled half).
    window_measures: Vec<f64>,
    /// Every layer's sections at the planes of its window (3D; empty in 2D).
    sections: Vec<sections::LayerSections>,
    states: Vec<LayerState>,
}

/// The layer post-processing of a run (see the module).
#[derive(Debug, Clone)]
pub struct LayerPost {
    /// Dimension of the mesh, 2 or 3.
    dim: usize,
    /// The half model's symmetry plane `y = y_s` (3D), `None` for a whole model.
    symmetry: Option<f64>,
    plan: LayerPlan,
    bodies: Vec<usize>,
    /// Slot width `d` and bin width `s` (the nozzle's row spacing), m.
    width: f64,
    bin: f64,
    /// The bed's top, m (0 without a bed).
    bed_top: f64,
    pairs: Vec<PairAccumulator>,
    instants: Vec<Instant>,
    /// The instants the user named (`output.at`): `(k, instant)` for `output.at[k − 1]`.
    named: Vec<(usize, Instant)>,
    /// The nozzle's x where it starts every layer and where it leaves every layer but the last, m.
    starts: Vec<f64>,
    ends: Vec<f64>,
    /// The first step recorded (1 unless resumed).
    first_step: Option<usize>,
}

impl LayerPost {
    /// The post-processing of `sim`'s print, `None` without `[nozzle.layer_bodies]`.
    pub fn new(sim: &Simulation) -> Result<Option<Self>, String> {
        let Some(inlet) = sim.model.process.inlet.as_ref() else { return Ok(None) };
        let Some(plan) = inlet.layers.clone() else { return Ok(None) };
        let bodies = sample::layer_bodies(sim, &plan);
        let start = inlet.motion.position(0.0)?.x;
        let (mut starts, mut ends) = (vec![start], Vec::new());
        for &c in &plan.changes {
            starts.push(inlet.motion.position(c)?.x);
            ends.push(inlet.motion.position_before(c)?.x);
        }
        let pair = PairAccumulator {
            bins: Bins::new(inlet.spacing),
            steps: 0,
            time: 0.0,
            span: (f64::NAN, f64::NAN),
            force_time: 0.0,
            yield_stress_time: 0.0,
            yield_stress_covered: 0.0,
            yielded_time: 0.0,
            yielded_max: 0.0,
        };
        Ok(Some(Self {
            dim: sim.dim(),
            symmetry: sample::symmetry_plane(sim),
            pairs: vec![pair; bodies.len()],
            bed_top: sample::bed(sim).map_or(0.0, |b| b.1),
            plan,
            bodies,
            width: inlet.width,
            bin: inlet.spacing,
            instants: Vec::new(),
            named: Vec::new(),
            starts,
            ends,
            first_step: None,
        }))
    }

    /// The nozzle's outlet x at the end of the last accepted step, m (the position before a jump,
    /// which the step ending on it has not yet taken).
    fn nozzle_x(sim: &Simulation) -> Result<f64, String> {
        let inlet = sim.model.process.inlet.as_ref().ok_or("layer post-processing without an inlet")?;
        Ok(inlet.motion.position_before(sim.time)?.x)
    }

    /// Records the accepted step of size `dt` that ended at `sim.time`.
    pub fn record(&mut self, sim: &Simulation, dt: f64) -> Result<(), String> {
        self.first_step.get_or_insert(sim.step);
        let layer = sample::printing_layer(&self.plan, sim.time).min(self.bodies.len() - 1);
        let x_n = Self::nozzle_x(sim)?;
        let samples = if layer == 0 {
            sample::bed_tractions(sim, self.bodies[0])
        } else {
            sample::tied_tractions(sim, layer - 1)
        };
        let states = sample::layer_states(sim, &self.bodies, x_n, self.width);
        let acc = &mut self.pairs[layer];
        for s in &samples {
            acc.bins.add(s.x - x_n, s.traction, s.length * dt);
            acc.force_time += s.length * s.traction * dt;
        }
        if acc.steps == 0 {
            acc.span.0 = sim.time;
        }
        acc.span.1 = sim.time;
        acc.steps += 1;
        acc.time += dt;
        if layer > 0 {
            let substrate = &states[layer - 1];
            if let Some(tau0) = substrate.yield_stress_under_nozzle() {
                acc.yield_stress_time += tau0 * dt;
                acc.yield_stress_covered += dt;
            }
            let f = substrate.yielded_fraction();
            acc.yielded_time += f * dt;
            acc.yielded_max = acc.yielded_max.max(f);
        }
        if self.plan.changes.iter().any(|&c| sample::at_instant(sim.time, c)) {
            self.snapshot(sim, layer + 1, x_n, states)?;
        }
        Ok(())
    }

    /// Records the instant `layers` layers are printed.
    fn snapshot(&mut self, sim: &Simulation, layers: usize, x_n: f64, states: Vec<LayerState>) -> Result<(), String> {
        let instant = self.instant(sim, layers, x_n, states)?;
        self.instants.retain(|i| i.layers != layers);
        self.instants.push(instant);
        Ok(())
    }

    /// Records the state at the user-named instant `output.at[k − 1]`, on which the step that
    /// just ended landed: the profiles and heights of the layers printed so far (`layers` counts
    /// the one being printed), written as `profile_at_<k>.csv`.
    pub fn record_named(&mut self, sim: &Simulation, k: usize) -> Result<(), String> {
        let layer = sample::printing_layer(&self.plan, sim.time).min(self.bodies.len() - 1);
        let x_n = Self::nozzle_x(sim)?;
        let states = sample::layer_states(sim, &self.bodies, x_n, self.width);
        let instant = self.instant(sim, layer + 1, x_n, states)?;
        self.named.push((k, instant));
        Ok(())
    }

    /// The profiles, windows and states of the first `layers` layers at the end of the last step.
    fn instant(&self, sim: &Simulation, layers: usize, x_n: f64, states: Vec<LayerState>) -> Result<Instant, String> {
        let bodies = &self.bodies[..layers];
        let tops = sample::layer_tops(sim, bodies, self.bin);
        let windows: Vec<(f64, f64)> = (0..layers)
            .map(|l| {
                let from = self.starts[l];
                let to = if l + 1 < layers { self.ends.get(l).copied().unwrap_or(x_n) } else { x_n };
                let length = to - from;
                (from + length / 4.0, from + 3.0 * length / 4.0)
            })
            .collect();
        let window_measures = sample::window_measures(sim, bodies, &windows)?;
        let sections =
            if self.dim == 3 { sample::layer_sections(sim, bodies, &windows, self.symmetry)? } else { Vec::new() };
        Ok(Instant {
            layers,
            time: sim.time,
            tops,
            windows,
            window_measures,
            sections,
            states: states[..layers].to_vec(),
        })
    }

    /// Records the end of the run (or of its interruption) as the instant of the layers printed
    /// by then, unless a layer change just recorded it.
    pub fn finish(&mut self, sim: &Simulation) -> Result<(), String> {
        if self.first_step.is_none() || self.instants.iter().any(|i| sample::at_instant(sim.time, i.time)) {
            return Ok(());
        }
        let layer = sample::printing_layer(&self.plan, sim.time).min(self.bodies.len() - 1);
        let x_n = Self::nozzle_x(sim)?;
        let states = sample::layer_states(sim, &self.bodies, x_n, self.width);
        self.snapshot(sim, layer + 1, x_n, states)
    }

    /// The averaged tractions of pair `pair` (0: layer 1 on the bed, `k`: layer `k + 1` on layer
    /// `k`), one row per distance bin.
    pub fn tractions(&self, pair: usize) -> Vec<TractionRow> {
        self.pairs.get(pair).map_or_else(Vec::new, |p| report::traction_rows(&p.bins, p.time))
    }

    /// The summary (what `layers/summary.json` holds).
    pub fn summary(&self) -> LayersSummary {
        report::summary(self)
    }

    /// The middle layer `k = ⌈n/2⌉` of the last instant (`n ≥ 3` layers, 3D) as a section of the
    /// swept structural mesh ([`sweep_section`]).
    pub fn sweep_section(&self) -> Option<sweep_section::SweepSection> {
        if self.dim != 3 {
            return None;
        }
        let last = self.instants.iter().filter(|i| i.layers >= 3).max_by_key(|i| i.layers)?;
        sweep_section::sweep_section(&last.sections, last.layers.div_ceil(2), self.symmetry)
    }

    /// The figure `layers/sections.svg` (3D): per instant, the outlines of its layers at the
    /// middle plane of each one's window.
    pub fn sections_svg(&self) -> String {
        let mut instants: Vec<&Instant> = self.instants.iter().collect();
        instants.sort_by_key(|i| i.layers);
        let figure: Vec<svg::FigureInstant> = instants
            .iter()
            .map(|i| svg::FigureInstant {
                layers: i.layers,
                segments: i
                    .sections
                    .iter()
                    .filter_map(|s| s.middle())
                    .flat_map(|p| p.outline.iter().copied())
                    .collect(),
            })
            .collect();
        svg::sections_svg(&figure, self.symmetry)
    }

    /// Writes `layers/traction_<pair>.csv`, `layers/profile_<n>.csv` and `layers/summary.json`
    /// into `dir`, each atomically; in 3D also `layers/section_<n>.csv`, `layers/sections.svg`
    /// and, after three layers or more, `layers/sweep_section.csv`.
    pub fn write(&self, dir: &Path) -> Result<(), String> {
        let dir = dir.join("layers");
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let put = |name: String, text: String| {
            let path = dir.join(name);
            super::write_atomic(&path, text.as_bytes()).map_err(|e| format!("{}: {e}", path.display()))
        };
        for (k, p) in self.pairs.iter().enumerate().filter(|(_, p)| p.steps > 0) {
            put(format!("traction_{k}.csv"), report::traction_csv(&p.bins, p.time, self.dim))?;
        }
        for i in &self.instants {
            put(format!("profile_{}.csv", i.layers), report::profile_csv(i, self.bin, self.bed_top))?;
            if self.dim == 3 {
                put(format!("section_{}.csv", i.layers), report::section_csv(i))?;
            }
        }
        if self.dim == 3 {
            put("sections.svg".into(), self.sections_svg())?;
        }

        for (k, i) in &self.named {
            put(format!("profile_at_{k}.csv"), report::profile_csv(i, self.bin, self.bed_top))?;
        }
        let summary = self.summary();
        if let Some(section) = &summary.sweep_section {
            put("sweep_section.csv".into(), section.csv())?;
        }
        let json = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
        put("summary.json".into(), json)
    }
}
