//! The printing process seen by a model: rigid obstacles (print bed, nozzle walls, formwork)
//! with non-penetration contact, and the extrusion inlet of a moving nozzle (numerics §12).
//! Both are optional: a model without them pays nothing.

use super::obstacle::RigidObstacle;
use crate::process::{InletRate, NozzleMotion};
use std::sync::Arc;

/// The extrusion inlet of a nozzle (numerics §12): a 2D plane-strain slot of width `d`, or in 3D a
/// round nozzle of diameter `d` (the whole disk or, in the half model cut by a symmetry plane
/// through the axis, half of it). The nodes of the inlet (a horizontal row across the slot, a
/// horizontal disk across the bore; `inlet_height` above the outlet centre `x(t)`) move with the
/// nozzle and downwards (−y in 2D, −z in 3D) with the inlet velocity `v_in = Q(t)/A`, `A` the
/// inlet's area (`d` per unit depth in 2D); when the inlet has moved `spacing` below the inlet
/// level, a copy of its nodes is created at the level and the strip or layer between them
/// becomes new cells of age zero.
#[derive(Clone)]
pub struct Inlet {
    /// Motion of the outlet centre.
    pub motion: Arc<dyn NozzleMotion>,
    /// Flow rate `Q(t)`: per unit depth in 2D, m²/s; of the (half) model in 3D, m³/s.
    pub rate: Arc<dyn InletRate>,
    /// Slot width (2D) or nozzle diameter (3D) `d`, m.
    pub width: f64,
    /// Area `A` of the inlet through which `Q` flows: `d` (m, per unit depth) in 2D; in 3D the
    /// area of the inlet disk's triangles (m²: the inscribed polygon of the disk of diameter `d`,
    /// `→ πd²/4` as the mesh is refined; half of it in the half model), so that the disk moving
    /// at `Q/A` sweeps exactly `Q`.
    pub area: f64,
    /// Height of the inlet level above the outlet centre, m.
    pub inlet_height: f64,
    /// Height of a new row of cells (the target spacing), m.
    pub spacing: f64,
    /// Name of the node set holding the inlet row (kept up to date as rows are created).
    pub set: String,
    /// Block of the new cells.
    pub block: usize,
    /// Every layer of the path its own body (`nozzle.layer_bodies`); `None`: one body.
    pub layers: Option<crate::engine::LayerPlan>,
}

impl Inlet {
    /// Checks the lengths and the area.
    pub fn validate(&self) -> Result<(), String> {
        let lengths = [
            ("width", self.width),
            ("area", self.area),
            ("inlet_height", self.inlet_height),
            ("spacing", self.spacing),
        ];
        for (name, v) in lengths {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("inlet `{name}` = {v} must be positive and finite (m, m² for a 3D area)"));
            }
        }
        Ok(())
    }
}

impl std::fmt::Debug for Inlet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Inlet")
            .field("width", &self.width)
            .field("area", &self.area)
            .field("inlet_height", &self.inlet_height)
            .field("spacing", &self.spacing)
            .field("set", &self.set)
            .field("block", &self.block)
            .field("layers", &self.layers)
            .finish()
    }
}

/// Rigid obstacles and inlet of a model (both empty: no process effect).
#[derive(Debug, Clone, Default)]
pub struct Process {
    /// Rigid obstacles (effect `contact`).
    pub obstacles: Vec<RigidObstacle>,
    /// The extrusion inlet (effect `inlet`).
    pub inlet: Option<Inlet>,
}
