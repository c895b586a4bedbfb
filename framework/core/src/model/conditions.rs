//! Boundary conditions and loads of a model.

use super::Amplitude;
use crate::mesh::FacetSet;
use nalgebra::Vector3;
use std::sync::Arc;

/// A total displacement component as a function of time and initial position, `u(t, X)`.
pub type DisplacementField = Arc<dyn Fn(f64, &Vector3<f64>) -> f64 + Send + Sync>;

/// How a Dirichlet value evolves.
#[derive(Clone)]
pub enum Prescribed {
    /// Total displacement `u(t) = value · s(t)` (zero: fixed; symmetry/roller: the normal component).
    Displacement {
        /// Value in m.
        value: f64,
        /// Time amplitude `s(t)`.
        amplitude: Amplitude,
    },
    /// Velocity `v(t) = value · s(t)`: the increment over a step is `v(t_{n+1}) Δt`.
    Velocity {
        /// Value in m/s.
        value: f64,
        /// Time amplitude `s(t)`.
        amplitude: Amplitude,
    },
    /// Total displacement given by a function of time and initial position (programmatic use:
    /// rigid rotations, manufactured solutions).
    Field(DisplacementField),
}

impl std::fmt::Debug for Prescribed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Displacement { value, .. } => write!(f, "Displacement({value})"),
            Self::Velocity { value, .. } => write!(f, "Velocity({value})"),
            Self::Field(_) => write!(f, "Field"),
        }
    }
}

/// A Dirichlet condition on one displacement component of a set of nodes.
#[derive(Debug, Clone)]
pub struct Dirichlet {
    /// Name of the node/facet set (for reports).
    pub set: String,
    /// Nodes.
    pub nodes: Vec<usize>,
    /// Displacement component (0 = x, 1 = y, 2 = z).
    pub component: usize,
    /// Prescribed evolution.
    pub value: Prescribed,
}

/// A surface load on a set of boundary facets.
#[derive(Debug, Clone)]
pub enum Neumann {
    /// Dead traction: force per unit *initial* area, fixed direction, `t(t) = value · s(t)` (Pa).
    Traction {
        /// Facet set name.
        set: String,
        /// Facets.
        facets: FacetSet,
        /// Initial area (2D: length per unit depth) of every facet.
        initial_measure: Vec<f64>,
        /// Traction vector in Pa.
        value: Vector3<f64>,
        /// Time amplitude.
        amplitude: Amplitude,
    },
    /// Follower pressure on the *current* surface, positive into the body: `t = -p n`.
    Pressure {
        /// Facet set name.
        set: String,
        /// Facets.
        facets: FacetSet,
        /// Pressure in Pa.
        value: f64,
        /// Time amplitude.
        amplitude: Amplitude,
    },
}
