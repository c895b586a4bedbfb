//! What a process script gives the scene builder, and the hook through which the core loads one
//! without depending on a scripting language.

use super::motion::NozzleMotion;
use super::path::NozzlePath;
use super::rate::InletRate;
use std::sync::Arc;

/// A nozzle path: made of segments (it can be sampled into stations and has layers), or a plain
/// function of time.
#[derive(Clone)]
pub enum ProcessPath {
    /// Lines, arcs and dwells, in layers.
    Segments(Arc<NozzlePath>),
    /// A function of time (e.g. a scripted `fn path(t)`); sample it with
    /// [`stations_by_time`](super::stations_by_time).
    Function(Arc<dyn NozzleMotion>),
}

impl ProcessPath {
    /// The path as a motion (position and velocity of time), whichever its kind.
    pub fn motion(&self) -> &dyn NozzleMotion {
        match self {
            Self::Segments(p) => p.as_ref(),
            Self::Function(f) => f.as_ref(),
        }
    }

    /// The segment path, if it is one.
    pub fn segments(&self) -> Option<&NozzlePath> {
        match self {
            Self::Segments(p) => Some(p),
            Self::Function(_) => None,
        }
    }
}

impl std::fmt::Debug for ProcessPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Segments(p) => write!(
                f,
                "Segments({} segments, {} layers, {} m, {} s)",
                p.segment_count(),
                p.layers().len(),
                p.length(),
                p.duration()
            ),
            Self::Function(_) => f.write_str("Function"),
        }
    }
}

/// The process described by a script: a nozzle path, an inlet rate, or both.
#[derive(Clone, Default)]
pub struct ProcessProgram {
    /// The nozzle path, if the script defines one.
    pub path: Option<ProcessPath>,
    /// The inlet flow rate, if the script defines one.
    pub rate: Option<Arc<dyn InletRate>>,
}

impl std::fmt::Debug for ProcessProgram {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ProcessProgram")
            .field("path", &self.path)
            .field("rate", &self.rate.as_ref().map(|_| "InletRate"))
            .finish()
    }
}

/// Loads process scripts (installed in the registry by a scripting crate, e.g. strata-script's
/// `RhaiProcessScripts`, so that the core scene builder can use scripted paths and rates).
pub trait ProcessScripts: Send + Sync {
    /// Reads, compiles and evaluates `script`; errors carry `file:line:column`.
    fn load(&self, script: &std::path::Path) -> Result<ProcessProgram, String>;
}
