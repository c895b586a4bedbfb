//! Extension points: the traits plugins implement, and the registry that maps the names used in
//! scenes to factories with a parameter schema.

pub mod aging;
mod docs;
pub mod integrator;
pub mod linear_solver;
pub mod material;
pub mod registry;
pub mod remesher;
pub mod tying;

pub use aging::{AgingLaw, NoAging};
pub use docs::markdown_table;
pub use integrator::TimeIntegrator;
pub use linear_solver::Inertia;
pub use linear_solver::{LinearSolver, LinearSolverStats};
pub use material::{
    LawBlock, MaterialBlock, MaterialFailure, MaterialLaw, MaterialModel, Moduli, NamedLaw, PointResponse, StateField,
    StressPointInput, StressUpdate,
};
pub use registry::{
    Factory, LibraryLoader, MaterialContext, ParamSpec, Params, Plugin, PluginInfo, PluginKind, Registry,
};
pub use remesher::{RemeshReport, Remeshed, Remesher};
pub use tying::{InterfaceNode, LinearConstraints, TiedDof, Tying};
