//! The printing process seen by a model: rigid obstacles (print bed, nozzle walls, formwork)
//! with non-penetration contact, and the extrusion inlet of a moving nozzle (numerics §12).
//! Both are optional: a model without them pays nothing.

use crate::process::{InletRate, NozzleMotion};
use nalgebra::Vector3;
use std::sync::Arc;

/// What a rigid boundary does to the material that touches it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactKind {
    /// The material slides freely: only the normal displacement is constrained (`u·n = g`).
    Frictionless,
    /// No slip: a touching node moves with the obstacle in every direction.
    Sticking,
}

impl ContactKind {
    /// Scene words, in the order of the variants.
    pub const WORDS: &'static [&'static str] = &["frictionless", "sticking"];

    /// The kind named by a scene word.
    pub fn from_word(word: &str) -> Option<Self> {
        match word {
            "frictionless" => Some(Self::Frictionless),
            "sticking" => Some(Self::Sticking),
            _ => None,
        }
    }
}

/// A rigid, axis-aligned box `[lower, upper]` (in 2D the z extent is ignored), fixed or carried
/// by a nozzle motion: at time `t` it occupies `[lower, upper] + (x(t) − x(0))`, `x(t)` the
/// motion's position. Axis-aligned faces make non-penetration an exact condition on one
/// displacement component per face, enforced as a Dirichlet condition of the step.
#[derive(Clone)]
pub struct RigidObstacle {
    /// Name (reports, errors).
    pub name: String,
    /// Lower corner at `t = 0`, m.
    pub lower: Vector3<f64>,
    /// Upper corner at `t = 0`, m.
    pub upper: Vector3<f64>,
    /// Contact condition on its faces.
    pub contact: ContactKind,
    /// The motion that carries it (`None`: fixed).
    pub motion: Option<Arc<dyn NozzleMotion>>,
}

impl RigidObstacle {
    /// A fixed obstacle.
    pub fn fixed(name: &str, lower: Vector3<f64>, upper: Vector3<f64>, contact: ContactKind) -> Self {
        Self { name: name.into(), lower, upper, contact, motion: None }
    }

    /// Rigid translation of the obstacle from `t = 0` to `t`.
    pub fn offset(&self, t: f64) -> Result<Vector3<f64>, String> {
        match &self.motion {
            None => Ok(Vector3::zeros()),
            Some(m) => Ok(m.position(t)? - m.position(0.0)?),
        }
    }

    /// Rigid translation from `t = 0` to the limit from before `t` (at a nozzle's change of
    /// layer: the position it leaves).
    pub fn offset_before(&self, t: f64) -> Result<Vector3<f64>, String> {
        match &self.motion {
            None => Ok(Vector3::zeros()),
            Some(m) => Ok(m.position_before(t)? - m.position(0.0)?),
        }
    }

    /// Checks the corners (finite, `lower < upper` in the first `dim` components).
    pub fn validate(&self, dim: usize) -> Result<(), String> {
        for i in 0..dim {
            if !(self.lower[i].is_finite() && self.upper[i].is_finite() && self.lower[i] < self.upper[i]) {
                return Err(format!(
                    "obstacle `{}`: lower corner {:?} must lie below upper corner {:?} in every component",
                    self.name,
                    &self.lower.as_slice()[..dim],
                    &self.upper.as_slice()[..dim]
                ));
            }
        }
        Ok(())
    }
}

impl std::fmt::Debug for RigidObstacle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RigidObstacle")
            .field("name", &self.name)
            .field("lower", &self.lower)
            .field("upper", &self.upper)
            .field("contact", &self.contact)
            .field("moving", &self.motion.is_some())
            .finish()
    }
}

/// The extrusion inlet of a 2D plane-strain slot nozzle (numerics §12). The nodes of the inlet
/// row (a horizontal row across the slot, `inlet_height` above the outlet centre `x(t)`) move
/// with the nozzle and downwards with the inlet velocity `v_in = Q(t)/d`; when the row has moved
/// `spacing` below the inlet level, a new row of nodes is created at the level and the strip
/// between the rows becomes new cells of age zero.
#[derive(Clone)]
pub struct Inlet {
    /// Motion of the outlet centre.
    pub motion: Arc<dyn NozzleMotion>,
    /// Flow rate `Q(t)` per unit depth, m²/s.
    pub rate: Arc<dyn InletRate>,
    /// Slot width `d`, m.
    pub width: f64,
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
    /// Checks the lengths.
    pub fn validate(&self) -> Result<(), String> {
        for (name, v) in [("width", self.width), ("inlet_height", self.inlet_height), ("spacing", self.spacing)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("inlet `{name}` = {v} m must be a positive length"));
            }
        }
        Ok(())
    }
}

impl std::fmt::Debug for Inlet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Inlet")
            .field("width", &self.width)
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
