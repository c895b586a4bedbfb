//! # strata
//!
//! The core of the strata framework for simulating 3D concrete printing with the particle finite
//! element method: extension-point traits ([`plugin`]), simplex meshes ([`mesh`]), the mixed
//! displacement–pressure finite elements ([`fem`]), problem definitions ([`model`]), sparse
//! solvers ([`solver`]), the step engine ([`engine`]), scenes ([`scene`]), output ([`output`]) and the
//! material-point driver ([`point`]).
//!
//! The core does not know any concrete material, integrator or mesher: those are plugins
//! registered in a [`plugin::Registry`] (the paper's are in the `strata-builtin` crate).

pub mod conformance;
pub mod engine;
pub mod fem;
pub mod mesh;
pub mod model;
pub mod output;
pub mod plugin;
pub mod point;
pub mod process;
pub mod scene;
pub mod solver;
pub mod tensor;
