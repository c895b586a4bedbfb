//! # rust-abi-elastic
//!
//! An example run-time plugin written in Rust: `librust_abi_elastic.so` exports, through the C ABI
//! of `strata_plugin.h` (Rust types in `strata_dylib::abi`),
//!
//! - `rust_log_strain_elastic`: the built-in [`LogStrainElastic`] law (Hencky elasticity, state
//!   `b_e`), so that the cost of the ABI can be measured against the same law called directly;
//! - `rust_panic_demo`: the same law, but it panics when the volume ratio `det F` exceeds the
//!   property `max_volume_ratio`, to show (and test) that the exported functions catch panics:
//!   the host sees a failure status and cuts the step instead of aborting.
//!
//! Build: `cargo build --release -p rust-abi-elastic` → `target/release/librust_abi_elastic.so`.

// A plugin exports an unmangled symbol and reads the host's raw pointers: both are `unsafe` by
// nature, which the workspace otherwise denies. The unsafe blocks only turn the pointers the host
// passes (valid for the duration of the call, per strata_plugin.h) into references and slices.
#![allow(unsafe_code)]

use nalgebra::Matrix3;
use std::ffi::c_char;
use std::panic::{AssertUnwindSafe, catch_unwind};
use strata::plugin::{MaterialLaw, StressPointInput};
use strata::tensor::to_mandel;
use strata_builtin::log_strain_elastic::LogStrainElastic;
use strata_dylib::abi::{self, Field, Material, MaterialInput, MaterialOutput, Plugin, Property};

/// A required property `> 0` without upper bound.
const fn positive(
    name: &'static std::ffi::CStr,
    unit: &'static std::ffi::CStr,
    description: &'static std::ffi::CStr,
) -> Property {
    Property {
        name: name.as_ptr(),
        unit: unit.as_ptr(),
        description: description.as_ptr(),
        min: 0.0,
        max: f64::INFINITY,
        min_exclusive: 1,
        has_default: 0,
        default_value: 0.0,
    }
}

static ELASTIC_PROPERTIES: [Property; 3] = [
    positive(c"bulk_modulus", c"Pa", c"bulk modulus K"),
    positive(c"shear_modulus", c"Pa", c"shear modulus G"),
    positive(c"density", c"kg/m^3", c"mass density in the stress-free state"),
];

static PANIC_PROPERTIES: [Property; 4] = [
    positive(c"bulk_modulus", c"Pa", c"bulk modulus K"),
    positive(c"shear_modulus", c"Pa", c"shear modulus G"),
    positive(c"density", c"kg/m^3", c"mass density in the stress-free state"),
    Property {
        name: c"max_volume_ratio".as_ptr(),
        unit: c"1".as_ptr(),
        description: c"the update panics above this det F".as_ptr(),
        min: 1.0,
        max: f64::INFINITY,
        min_exclusive: 0,
        has_default: 1,
        default_value: 1.05,
    },
];

static FIELDS: [Field; 1] = [Field { name: c"elastic_left_cauchy_green".as_ptr(), components: 9 }];

static MATERIALS: [Material; 2] = [
    Material {
        name: c"rust_log_strain_elastic".as_ptr(),
        description:
            c"Log-strain (Hencky) hyperelasticity (the built-in log_strain_elastic) through the C ABI, in Rust".as_ptr(),
        properties: ELASTIC_PROPERTIES.as_ptr(),
        fields: FIELDS.as_ptr(),
        n_properties: 3,
        n_state: 9,
        n_fields: 1,
        flags: 0,
        check: None,
        init_state: Some(init_state),
        update: Some(update),
        moduli: Some(moduli),
        density: Some(density),
    },
    Material {
        name: c"rust_panic_demo".as_ptr(),
        description: c"rust_log_strain_elastic that panics above max_volume_ratio (shows that panics are caught)"
            .as_ptr(),
        properties: PANIC_PROPERTIES.as_ptr(),
        fields: FIELDS.as_ptr(),
        n_properties: 4,
        n_state: 9,
        n_fields: 1,
        flags: 0,
        check: None,
        init_state: Some(init_state),
        update: Some(update_or_panic),
        moduli: Some(moduli),
        density: Some(density),
    },
];

static PLUGIN: Plugin = Plugin::new(c"rust-abi-elastic".as_ptr(), &MATERIALS, &[]);

/// The one exported symbol.
#[unsafe(no_mangle)]
pub extern "C" fn strata_plugin() -> *const Plugin {
    &PLUGIN
}

/// Runs `body`, turning a panic into [`abi::PANIC`] (a panic must never unwind into the host: at
/// an `extern "C"` boundary it aborts the whole process).
fn guarded(body: impl FnOnce() -> i32) -> i32 {
    catch_unwind(AssertUnwindSafe(body)).unwrap_or(abi::PANIC)
}

fn law(p: &[f64]) -> LogStrainElastic {
    LogStrainElastic { bulk_modulus: p[0], shear_modulus: p[1], density: p[2] }
}

/// `b_e = I`, row-major.
unsafe extern "C" fn init_state(_properties: *const f64, state: *mut f64) -> i32 {
    guarded(|| {
        // SAFETY: the host passes n_state = 9 writable values.
        let state = unsafe { std::slice::from_raw_parts_mut(state, 9) };
        state.copy_from_slice(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
        abi::OK
    })
}

unsafe extern "C" fn moduli(
    properties: *const f64,
    _state: *const f64,
    _age: f64,
    _modulus_factor: f64,
    bulk: *mut f64,
    shear: *mut f64,
) -> i32 {
    guarded(|| {
        // SAFETY: n_properties >= 2 values in, two doubles out (strata_plugin.h).
        unsafe {
            *bulk = *properties;
            *shear = *properties.add(1);
        }
        abi::OK
    })
}

unsafe extern "C" fn density(properties: *const f64, density: *mut f64) -> i32 {
    // SAFETY: n_properties >= 3 values in, one double out.
    guarded(|| unsafe {
        *density = *properties.add(2);
        abi::OK
    })
}

/// The stress update of `rust_log_strain_elastic`.
unsafe extern "C" fn update(input: *const MaterialInput, output: *mut MaterialOutput) -> i32 {
    guarded(|| {
        // SAFETY: the host passes valid, exclusive pointers for the duration of the call.
        let (input, output) = unsafe { (&*input, &mut *output) };
        update_point(input, output)
    })
}

/// The stress update of `rust_panic_demo`: panics above `max_volume_ratio`.
unsafe extern "C" fn update_or_panic(input: *const MaterialInput, output: *mut MaterialOutput) -> i32 {
    let status = guarded(|| {
        // SAFETY: as in `update`.
        let (input, output) = unsafe { (&*input, &mut *output) };
        // SAFETY: n_properties = 4 values.
        let limit = unsafe { *input.properties.add(3) };
        let volume_ratio = Matrix3::from_row_slice(&input.deformation_gradient).determinant();
        if volume_ratio > limit {
            panic!("volume ratio {volume_ratio} above {limit}");
        }
        update_point(input, output)
    });
    if status == abi::PANIC {
        // SAFETY: the message buffer has MESSAGE_LEN bytes.
        unsafe { abi::write_message((*output).message.as_mut_ptr(), "rust_panic_demo panicked (caught)") };
    }
    status
}

/// The update with references: the built-in law on the plugin's state `b_e` (row-major).
fn update_point(input: &MaterialInput, output: &mut MaterialOutput) -> i32 {
    // SAFETY: the header guarantees n_properties values at `properties`, n_state at `state` and
    // at `output.state`.
    let (properties, committed, new_state) = unsafe {
        (
            std::slice::from_raw_parts(input.properties, input.n_properties as usize),
            std::slice::from_raw_parts(input.state, input.n_state as usize),
            std::slice::from_raw_parts_mut(output.state, input.n_state as usize),
        )
    };
    let point = StressPointInput {
        incremental_deformation_gradient: Matrix3::from_row_slice(&input.incremental_deformation_gradient),
        dt: input.dt,
        age_n: input.age_n,
        age: input.age,
    };
    match law(properties).update(&point, &Matrix3::from_row_slice(committed), input.want_tangent != 0) {
        Ok(u) => {
            output.kirchhoff_stress.copy_from_slice(to_mandel(&u.kirchhoff_stress).as_slice());
            if let Some(c) = u.tangent {
                for i in 0..6 {
                    for j in 0..6 {
                        output.tangent[6 * i + j] = c[(i, j)];
                    }
                }
            }
            for i in 0..3 {
                for j in 0..3 {
                    new_state[3 * i + j] = u.state[(i, j)];
                }
            }
            abi::OK
        }
        Err(e) => {
            write(&mut output.message, &e.reason);
            abi::FAILURE
        }
    }
}

fn write(buffer: &mut [c_char; abi::MESSAGE_LEN], text: &str) {
    // SAFETY: the buffer has MESSAGE_LEN bytes.
    unsafe { abi::write_message(buffer.as_mut_ptr(), text) }
}
