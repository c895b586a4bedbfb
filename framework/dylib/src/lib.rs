//! # strata-dylib
//!
//! Run-time loadable material and aging plugins through a versioned C ABI
//! (`include/strata_plugin.h`, mirrored by [`abi`]):
//!
//! - [`open`] loads a shared library with libloading, reads its one exported symbol
//!   `strata_plugin`, and checks the ABI version, every struct size, the names and the counts of
//!   properties, state values and fields before calling anything else ([`LoadError`]);
//! - [`PluginMaterial`] and [`PluginAging`] wrap a loaded law as a
//!   [`strata::plugin::MaterialLaw`] (state: the plugin's doubles and the total deformation
//!   gradient) and a [`strata::plugin::AgingLaw`]; a failure status becomes a
//!   [`strata::plugin::MaterialFailure`], so the engine cuts the step;
//! - [`register_library`] puts a library's laws into a [`strata::plugin::Registry`] with a
//!   parameter schema built from the declared properties, and [`install`] makes a registry load
//!   the `libraries = [...]` of scenes and material files.
//!
//! Libraries are never unloaded: each is loaded once per process and kept, and every law holds
//! it in an `Arc`. See `docs/plugins.md`.

// This crate alone in the framework needs `unsafe` (the workspace denies it): loading a shared
// library runs foreign code, and the ABI is raw pointers and `extern "C"` function pointers read
// from it, which the compiler cannot check. Every unsafe block states what it relies on (the
// header's contract and the checks made at load); the rest of the framework only sees the safe
// types of this crate.
#![allow(unsafe_code)]

pub mod abi;
mod aging;
mod library;
mod material;
mod register;
pub mod testing;

pub use aging::{PluginAging, check_aging_law};
pub use library::{AgingEntry, LoadError, MaterialEntry, PluginLibrary, open};
pub use material::{PluginMaterial, PluginState};
pub use register::{install, register_library};

/// Path of `strata_plugin.h`, for plugin builds (`-I`).
pub const INCLUDE_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/include");
