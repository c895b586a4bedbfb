//! The engine: simulation state, the step sequence, Newton iterations with step cuts, and the
//! time loop.

mod activation;
mod assemble;
mod attempt;
mod balance;
mod bodies;
mod buckling_mode;
mod checkpoint;
mod condensation;
mod contact;
mod contact_holds;
mod energy;
mod failure;
mod gather;
mod inlet;
mod layers;
mod newton;
mod prepare;
mod process;
mod projection;
mod remesh;
mod remesh_obstacles;
mod run;
mod settings;
mod simulation;
mod stats;
mod step;
mod step_failure;
mod system;
mod transfer;
mod tying_pairs;
mod volume;

pub use assemble::EvaluationFailure;
pub use balance::MeasureBalance;
pub use bodies::{PfemBody, surface_set_name};
pub use buckling_mode::{BucklingMode, Mechanism};
pub use checkpoint::{BlockState, LoadState, SimulationState};
pub use energy::EnergyBalance;
pub use failure::{
    EvidenceKind, FailureEvent, FailureKind, LimitPointEvidence, LocalInstability, RATE_GROWTH, RATE_HISTORY,
    StructureState,
};
pub(crate) use inlet::disk_triangles;
pub use layers::{LayerPlan, LayerStart};
pub use newton::{IterationNorms, NewtonFailure, NewtonReport};
pub use run::{CheckpointPolicy, Observer, RunControl, RunError, RunOptions, run, run_with};
pub use settings::{AdaptiveStepping, LineSearch, NewtonSettings};
pub use simulation::{InterfaceTraction, Plugins, Simulation};
pub use stats::{Phase, PhaseTimes, RunCounters};
pub use step::{CutRecord, StepReport};
pub use step_failure::{StepFailure, StepFailureKind};
