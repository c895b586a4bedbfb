//! The `#[repr(C)]` mirror of `include/strata_plugin.h` (ABI version 1). The header is the
//! reference: every type and constant here has the same name without the `Strata` prefix, the
//! same fields in the same order, and the same layout (checked against the C compiler's
//! `sizeof`/`offsetof` by `tests/abi_layout.rs`).
//!
//! A Rust plugin uses these types to build its static [`Plugin`] table and exports
//! `extern "C" fn strata_plugin() -> *const Plugin` (see `plugins/examples/rust_abi_elastic`).

use std::ffi::c_char;

/// `STRATA_PLUGIN_ABI_VERSION`.
pub const ABI_VERSION: u32 = 1;
/// `STRATA_OK`.
pub const OK: i32 = 0;
/// `STRATA_FAILURE`: a local failure of the stress update; the host cuts the time step.
pub const FAILURE: i32 = 1;
/// `STRATA_INVALID`: `check` rejects the property values.
pub const INVALID: i32 = 2;
/// `STRATA_PANIC`: a Rust plugin caught a panic.
pub const PANIC: i32 = 3;
/// `STRATA_MESSAGE_LEN`: length of the message buffers, including the terminating NUL.
pub const MESSAGE_LEN: usize = 256;
/// `STRATA_MATERIAL_AGES`.
pub const MATERIAL_AGES: u32 = 1;
/// `STRATA_MATERIAL_FLOWS`.
pub const MATERIAL_FLOWS: u32 = 2;
/// `STRATA_MATERIAL_TAKES_AGING`.
pub const MATERIAL_TAKES_AGING: u32 = 4;
/// Name of the one exported symbol.
pub const ENTRY_SYMBOL: &str = "strata_plugin";

/// `StrataProperty`: one scene parameter of a law.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct Property {
    /// Key in the scene's `parameters` table.
    pub name: *const c_char,
    /// SI unit.
    pub unit: *const c_char,
    /// One-line description.
    pub description: *const c_char,
    /// Lower bound (`-inf`: none).
    pub min: f64,
    /// Upper bound, inclusive (`inf`: none).
    pub max: f64,
    /// Nonzero: the value must be `> min`.
    pub min_exclusive: u32,
    /// Nonzero: `default_value` applies when the scene omits the key.
    pub has_default: u32,
    /// The default.
    pub default_value: f64,
}

/// `StrataField`: one per-point output field.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct Field {
    /// Field name in the output files.
    pub name: *const c_char,
    /// Number of consecutive state values it takes.
    pub components: u32,
}

/// `StrataAgingValues`: an aging law's values at one age.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgingValues {
    /// `φ(t)`.
    pub modulus_factor: f64,
    /// `τ0(t)`, Pa, if `has_yield_stress`.
    pub yield_stress: f64,
    /// `η(t)`, Pa·s, if `has_viscosity`.
    pub viscosity: f64,
    /// Nonzero: `yield_stress` is defined.
    pub has_yield_stress: u32,
    /// Nonzero: `viscosity` is defined.
    pub has_viscosity: u32,
}

impl AgingValues {
    /// The values without an aging law: `φ = 1`, nothing else defined.
    pub const NONE: Self =
        Self { modulus_factor: 1.0, yield_stress: 0.0, viscosity: 0.0, has_yield_stress: 0, has_viscosity: 0 };
}

/// `StrataMaterialInput`: the inputs of one stress update.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct MaterialInput {
    /// `f = F_{n+1} F_n^{-1}`, row-major.
    pub incremental_deformation_gradient: [f64; 9],
    /// `F_{n+1}` since deposition, row-major.
    pub deformation_gradient: [f64; 9],
    /// `t_{n+1}`, s (strata 0.1 passes the age).
    pub time: f64,
    /// `Δt`, s.
    pub dt: f64,
    /// Age at `t_n`, s.
    pub age_n: f64,
    /// Age at `t_{n+1}`, s.
    pub age: f64,
    /// The scene's aging law at `age_n`.
    pub aging_n: AgingValues,
    /// The scene's aging law at `age`.
    pub aging: AgingValues,
    /// `n_properties` values.
    pub properties: *const f64,
    /// The committed state, `n_state` values.
    pub state: *const f64,
    /// Number of properties.
    pub n_properties: u32,
    /// Number of state values.
    pub n_state: u32,
    /// Nonzero: write the tangent.
    pub want_tangent: u32,
    /// Nonzero: viscoplastic flow is allowed.
    pub viscoplasticity: u32,
}

/// `StrataMaterialOutput`: the outputs of one stress update.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct MaterialOutput {
    /// `τ_{n+1}`, Mandel.
    pub kirchhoff_stress: [f64; 6],
    /// Spatial tangent, Mandel 6x6, row-major.
    pub tangent: [f64; 36],
    /// Host-owned new state, `n_state` values (a copy of the committed one on entry).
    pub state: *mut f64,
    /// 1 on entry; on failure, a suggested step factor in (0, 1).
    pub step_factor: f64,
    /// On failure: a NUL-terminated reason.
    pub message: [c_char; MESSAGE_LEN],
}

/// `int32_t (*check)(const double *properties, char *message)`.
pub type CheckFn = unsafe extern "C" fn(properties: *const f64, message: *mut c_char) -> i32;
/// `int32_t (*init_state)(const double *properties, double *state)`.
pub type InitStateFn = unsafe extern "C" fn(properties: *const f64, state: *mut f64) -> i32;
/// `int32_t (*update)(const StrataMaterialInput *, StrataMaterialOutput *)`.
pub type UpdateFn = unsafe extern "C" fn(input: *const MaterialInput, output: *mut MaterialOutput) -> i32;
/// `int32_t (*moduli)(properties, state, age, modulus_factor, bulk, shear)`.
pub type ModuliFn = unsafe extern "C" fn(
    properties: *const f64,
    state: *const f64,
    age: f64,
    modulus_factor: f64,
    bulk: *mut f64,
    shear: *mut f64,
) -> i32;
/// `int32_t (*density)(const double *properties, double *density)`.
pub type DensityFn = unsafe extern "C" fn(properties: *const f64, density: *mut f64) -> i32;
/// `int32_t (*evaluate)(const double *properties, double age, StrataAgingValues *values)`.
pub type EvaluateFn = unsafe extern "C" fn(properties: *const f64, age: f64, values: *mut AgingValues) -> i32;
/// `const StrataPlugin *strata_plugin(void)`.
pub type EntryFn = unsafe extern "C" fn() -> *const Plugin;

/// `StrataMaterial`: one material law.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct Material {
    /// Registry name.
    pub name: *const c_char,
    /// Description.
    pub description: *const c_char,
    /// `n_properties` properties.
    pub properties: *const Property,
    /// `n_fields` output fields.
    pub fields: *const Field,
    /// Number of properties.
    pub n_properties: u32,
    /// Doubles of state per point.
    pub n_state: u32,
    /// Number of output fields.
    pub n_fields: u32,
    /// `MATERIAL_*` flags.
    pub flags: u32,
    /// Optional property check.
    pub check: Option<CheckFn>,
    /// Initial state.
    pub init_state: Option<InitStateFn>,
    /// Stress update.
    pub update: Option<UpdateFn>,
    /// Moduli.
    pub moduli: Option<ModuliFn>,
    /// Density.
    pub density: Option<DensityFn>,
}

/// `StrataAging`: one aging law.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct Aging {
    /// Registry name.
    pub name: *const c_char,
    /// Description.
    pub description: *const c_char,
    /// `n_properties` properties.
    pub properties: *const Property,
    /// Number of properties.
    pub n_properties: u32,
    /// Optional property check.
    pub check: Option<CheckFn>,
    /// The values at an age.
    pub evaluate: Option<EvaluateFn>,
}

/// `StrataPlugin`: what `strata_plugin()` returns.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct Plugin {
    /// [`ABI_VERSION`].
    pub abi_version: u32,
    /// `size_of::<Plugin>()`.
    pub plugin_size: u32,
    /// `size_of::<Material>()`.
    pub material_size: u32,
    /// `size_of::<Aging>()`.
    pub aging_size: u32,
    /// `size_of::<Property>()`.
    pub property_size: u32,
    /// `size_of::<Field>()`.
    pub field_size: u32,
    /// `size_of::<MaterialInput>()`.
    pub input_size: u32,
    /// `size_of::<MaterialOutput>()`.
    pub output_size: u32,
    /// `size_of::<AgingValues>()`.
    pub aging_values_size: u32,
    /// Number of material laws.
    pub n_materials: u32,
    /// Number of aging laws.
    pub n_agings: u32,
    /// Group name.
    pub name: *const c_char,
    /// `n_materials` material laws.
    pub materials: *const Material,
    /// `n_agings` aging laws.
    pub agings: *const Aging,
}

impl Plugin {
    /// A table with this crate's version and sizes and the given laws (for Rust plugins).
    pub const fn new(name: *const c_char, materials: &'static [Material], agings: &'static [Aging]) -> Self {
        Self {
            abi_version: ABI_VERSION,
            plugin_size: size_of::<Plugin>() as u32,
            material_size: size_of::<Material>() as u32,
            aging_size: size_of::<Aging>() as u32,
            property_size: size_of::<Property>() as u32,
            field_size: size_of::<Field>() as u32,
            input_size: size_of::<MaterialInput>() as u32,
            output_size: size_of::<MaterialOutput>() as u32,
            aging_values_size: size_of::<AgingValues>() as u32,
            n_materials: materials.len() as u32,
            n_agings: agings.len() as u32,
            name,
            materials: materials.as_ptr(),
            agings: agings.as_ptr(),
        }
    }
}

// The tables are immutable static data: sharing them between threads is what the ABI is for.
// SAFETY: every pointer in these types points to static, never-mutated data of the plugin.
unsafe impl Sync for Plugin {}
// SAFETY: as above.
unsafe impl Sync for Material {}
// SAFETY: as above.
unsafe impl Sync for Aging {}
// SAFETY: as above.
unsafe impl Sync for Property {}
// SAFETY: as above.
unsafe impl Sync for Field {}

/// Writes `text` into a host message buffer of [`MESSAGE_LEN`] bytes, truncated at a character
/// boundary and NUL-terminated (for Rust plugins).
///
/// # Safety
/// `buffer` must point to at least [`MESSAGE_LEN`] writable bytes.
pub unsafe fn write_message(buffer: *mut c_char, text: &str) {
    let mut end = text.len().min(MESSAGE_LEN - 1);
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    // SAFETY: `end < MESSAGE_LEN` bytes are written, then the NUL; the caller guarantees the room.
    unsafe {
        std::ptr::copy_nonoverlapping(text.as_ptr().cast::<c_char>(), buffer, end);
        *buffer.add(end) = 0;
    }
}
