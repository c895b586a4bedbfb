//! The domain measure (area in 2D, volume in 3D) balance of a run: what the inlet added, what
//! the remeshes changed, and what is left as the material's own volume change
//! (`current − initial − created`), reported in the run summary; and the material's
//! stress-free measure `Σ_k V_k / J_k` (its mass over the reference density), which elastic
//! compression does not change and which a conservative run keeps equal to `initial + created`.

use super::simulation::Simulation;
use serde::Serialize;

/// Bookkeeping of the domain measure.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct MeasureBalance {
    /// Domain measure at the start of the run.
    pub initial: f64,
    /// Measure extruded through the inlet, `∫ Q dt` (the inlet row's motion relative to the
    /// nozzle times the slot width).
    pub extruded: f64,
    /// Measure of the cells created at the inlet (and by element activation).
    pub created: f64,
    /// Their stress-free measure `Σ V/J` (the mass created over the reference density): new
    /// inlet material enters at the pressure of the inlet row (engine/inlet.rs), activated
    /// cells stress-free (`J = 1`, equal to `created`).
    pub created_mass: f64,
    /// Accumulated change of the domain measure by the remeshes, `Σ (after − before)`.
    pub remeshing: f64,
    /// Accumulated change of the stress-free measure `Σ_k V_k/J_k` (the mass over the reference
    /// density) by the remeshes: material a new boundary leaves out or takes in, and the error
    /// of the volume-ratio projection. Reported, never rescaled away.
    pub remeshing_mass: f64,
    /// Measure of the cells cut from a layer when the nozzle leaves it (engine/layers.rs).
    pub cut: f64,
    /// Their stress-free measure `Σ V/J`.
    pub cut_mass: f64,
}

impl MeasureBalance {
    /// Net change of the material's measure at `current`: `current − initial − created + cut`.
    pub fn net_change(&self, current: f64) -> f64 {
        current - self.initial - self.created + self.cut
    }

    /// Change of the mass over the reference density at stress-free measure `stress_free`:
    /// `stress_free − initial − created_mass + cut_mass` (the initial material is stress-free,
    /// `J = 1`).
    pub fn mass_change(&self, stress_free: f64) -> f64 {
        stress_free - self.initial - self.created_mass + self.cut_mass
    }
}

impl Simulation {
    /// Stress-free measure of the material, `Σ_k V_k / J_k` over the stress points (`V_k` the
    /// current measure of point `k`, `J_k` its volume ratio): the mass divided by the reference
    /// density.
    pub fn stress_free_measure(&self) -> f64 {
        (0..self.material.points.len())
            .map(|k| super::projection::point_measure(&self.model.mesh, &self.material.points, k) / self.jacobian[k])
            .sum()
    }

    /// The stress-free measure of every PFEM body (`plugins.bodies` order), `Σ_k V_k / J_k` over
    /// its stress points; one entry for a mesh remeshed as one body, none without remeshing.
    pub fn body_stress_free_measures(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.plugins.bodies.len()];
        for k in 0..self.material.points.len() {
            let body = self.block_body[self.material.points.block[k]];
            out[body] +=
                super::projection::point_measure(&self.model.mesh, &self.material.points, k) / self.jacobian[k];
        }
        out
    }
}
