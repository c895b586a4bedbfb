//! The material-point driver: one stress point driven along a prescribed deformation-gradient
//! history, without any mesh (in the spirit of MFront's MTest).
//!
//! It calibrates and compares material laws before any finite-element run: the law is built from
//! a `MATERIAL.toml` ([`load_material`]) through the same registry, schema validation and
//! [`crate::plugin::MaterialContext`] as a scene's material; the history `F(t)` is one of the
//! analytic [`PointPath`]s or a table read from CSV; [`drive`] runs the law's
//! [`crate::plugin::MaterialBlock`] step by step with incremental gradients
//! `f = F_{n+1} F_n^{-1}` and [`write_csv`] writes the records.

mod driver;
mod material_file;
mod path;

pub use driver::{PointRecord, csv_header, drive, write_csv};
pub use material_file::{
    MaterialFile, build_material, load_material, load_material_libraries, load_material_with_libraries,
    parse_material_file,
};
pub use path::{PointPath, TABLE_HEADER};
