//! The domain measure (area in 2D, volume in 3D) balance of a run: what the inlet added, what
//! the remeshes changed, and what is left as the material's own volume change
//! (`current − initial − created`), reported in the run summary.

use serde::Serialize;

/// Bookkeeping of the domain measure.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct MeasureBalance {
    /// Domain measure at the start of the run.
    pub initial: f64,
    /// Measure extruded through the inlet, `∫ Q dt` (the inlet row's motion relative to the
    /// nozzle times the slot width).
    pub extruded: f64,
    /// Measure of the cells created at the inlet.
    pub created: f64,
    /// Accumulated change of the domain measure by the remeshes, `Σ (after − before)`.
    pub remeshing: f64,
}

impl MeasureBalance {
    /// Net change of the material's measure at `current`: `current − initial − created`.
    pub fn net_change(&self, current: f64) -> f64 {
        current - self.initial - self.created
    }
}
