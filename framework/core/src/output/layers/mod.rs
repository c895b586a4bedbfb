//! The seed paper's post-processing of a layered print (`[nozzle.layer_bodies]`; Reinold,
//! Daadouch & Meschke 2024, §4.2; numerics §13), accumulated over the accepted steps and written
//! into `layers/` of the run's directory (docs/output.md):
//!
//! - **contact tractions** (`traction_<pair>.csv`): pair 0 is layer 1 on the bed, pair `k ≥ 1`
//!   layer `k + 1` on layer `k`. At every step while the upper layer of a pair is printed, the
//!   vertical traction `t_z` on the upper body (compression < 0; [`sample`]) of every node in
//!   contact is binned by its distance to the nozzle `ξ = x − x_n(t)` (bins of the nozzle's row
//!   spacing, edges at `ξ = i·s`) and averaged over the width and over time in the nozzle's
//!   frame, weighted by the node's lumped contact length `D_a` and the step size:
//!   `t̄(ξ_b) = Σ_steps Σ_{a∈b} Δt D_a t_z,a / Σ_steps Σ_{a∈b} Δt D_a`. The mean contact length of
//!   the bin over the pair's time, `ℓ̄_b = Σ Δt D_a / T`, makes `Σ_b t̄_b ℓ̄_b` the time-mean
//!   vertical force through the interface, `−(1/T) ∫ F_z dt` (quasi-static balance: the upper
//!   layer's weight less what the inlet carries).
//! - **profiles** (`profile_<n>.csv`) at the instants `n = 1, 2, …` layers are printed (the
//!   layer changes and the end of the run): the top of every layer per x bin (largest y of its
//!   nodes) and its thickness `h_l(x) = top_l(x) − top_{l−1}(x)` (`top_0` = the bed's top).
//! - **steady heights**: over the middle half of the layer's path, the window
//!   `[x_from, x_to] = [x_s + L/4, x_s + 3L/4]` (`x_s`, `x_s + L` the nozzle's x where it started
//!   and, at that instant, where it is or left the layer), the steady-state height of layer `l`
//!   is its area per length `h̄_l = A_l(x_from, x_to) / (x_to − x_from)`, `A_l` the area of the
//!   layer's cells (current configuration) clipped exactly to the strip `x_from ≤ x ≤ x_to`
//!   ([`strip_area`]): the mean thickness over the window where the layer covers it, whatever
//!   the positions of its nodes. Next to it, for comparison, the mean of `h_l` over the bins whose
//!   centre lies in the window (the top of a bin is one node's height: a remesh that moves one
//!   surface node moves it by a fraction of a cell). 2D only: the post-processing refuses a 3D
//!   mesh.
//! - **summary** (`summary.json`): per instant the steady heights, the lowest layer's relative
//!   height change `(h_1(n) − h_1(1)) / h_1(1)` and the yielded fraction of every layer; per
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
pub mod strip_area;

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
    /// The area of every layer inside its window, `A_l(x_from, x_to)`, m² (per unit depth).
    window_areas: Vec<f64>,
    states: Vec<LayerState>,
}

/// The layer post-processing of a run (see the module).
#[derive(Debug, Clone)]
pub struct LayerPost {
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
        if sim.dim() != 2 {
            return Err(format!(
                "the layer post-processing (layers/) is 2D only: its heights are areas per length in the \
                 x–y plane, and this mesh is {}D",
                sim.dim()
            ));
        }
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
        let window_areas = sample::window_areas(sim, bodies, &windows)?;
        Ok(Instant { layers, time: sim.time, tops, windows, window_areas, states: states[..layers].to_vec() })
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

    /// Writes `layers/traction_<pair>.csv`, `layers/profile_<n>.csv` and `layers/summary.json`
    /// into `dir`, each atomically.
    pub fn write(&self, dir: &Path) -> Result<(), String> {
        let dir = dir.join("layers");
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let put = |name: String, text: String| {
            let path = dir.join(name);
            super::write_atomic(&path, text.as_bytes()).map_err(|e| format!("{}: {e}", path.display()))
        };
        for (k, p) in self.pairs.iter().enumerate().filter(|(_, p)| p.steps > 0) {
            put(format!("traction_{k}.csv"), report::traction_csv(&p.bins, p.time))?;
        }
        for i in &self.instants {
            put(format!("profile_{}.csv", i.layers), report::profile_csv(i, self.bin, self.bed_top))?;
        }
        for (k, i) in &self.named {
            put(format!("profile_at_{k}.csv"), report::profile_csv(i, self.bin, self.bed_top))?;
        }
        let json = serde_json::to_string_pretty(&self.summary()).map_err(|e| e.to_string())?;
        put("summary.json".into(), json)
    }
}
