//! `strata_dylib::abi` has the layout of `include/strata_plugin.h`: the size of every struct and
//! the offset of every field, as the system C compiler computes them, equal Rust's.

use std::process::Command;
use strata_dylib::abi;
use strata_dylib::testing::build_dir;

/// `(C type, Rust size, [(field, Rust offset)])` for every struct of the header.
macro_rules! layouts {
    ($($c:literal => $rust:ty { $($field:ident),* $(,)? }),* $(,)?) => {
        vec![$(($c, size_of::<$rust>(), vec![$((stringify!($field), std::mem::offset_of!($rust, $field))),*])),*]
    };
}

/// `(C type, its size, [(field, offset)])`.
type Layout = (&'static str, usize, Vec<(&'static str, usize)>);

#[test]
fn rust_types_have_the_layout_of_the_header() {
    let layouts: Vec<Layout> = layouts![
        "StrataProperty" => abi::Property { name, unit, description, min, max, min_exclusive, has_default, default_value },
        "StrataField" => abi::Field { name, components },
        "StrataAgingValues" => abi::AgingValues { modulus_factor, yield_stress, viscosity, has_yield_stress, has_viscosity },
        "StrataMaterialInput" => abi::MaterialInput {
            incremental_deformation_gradient, deformation_gradient, time, dt, age_n, age, aging_n, aging,
            properties, state, n_properties, n_state, want_tangent, viscoplasticity,
        },
        "StrataMaterialOutput" => abi::MaterialOutput { kirchhoff_stress, tangent, state, step_factor, message },
        "StrataMaterial" => abi::Material {
            name, description, properties, fields, n_properties, n_state, n_fields, flags, check, init_state, update,
            moduli, density,
        },
        "StrataAging" => abi::Aging { name, description, properties, n_properties, check, evaluate },
        "StrataPlugin" => abi::Plugin {
            abi_version, plugin_size, material_size, aging_size, property_size, field_size, input_size, output_size,
            aging_values_size, n_materials, n_agings, name, materials, agings,
        },
    ];
    let mut program =
        String::from("#include <stdio.h>\n#include <stddef.h>\n#include \"strata_plugin.h\"\nint main(void) {\n");
    let mut expected = String::new();
    for (c, size, fields) in &layouts {
        program += &format!("    printf(\"{c} %zu\\n\", sizeof({c}));\n");
        expected += &format!("{c} {size}\n");
        for (field, offset) in fields {
            program += &format!("    printf(\"{c}.{field} %zu\\n\", offsetof({c}, {field}));\n");
            expected += &format!("{c}.{field} {offset}\n");
        }
    }
    program += "    printf(\"version %u message %d\\n\", STRATA_PLUGIN_ABI_VERSION, STRATA_MESSAGE_LEN);\n";
    program += "    printf(\"status %d %d %d %d flags %u %u %u\\n\", STRATA_OK, STRATA_FAILURE, STRATA_INVALID, \
                STRATA_PANIC, STRATA_MATERIAL_AGES, STRATA_MATERIAL_FLOWS, STRATA_MATERIAL_TAKES_AGING);\n    \
                return 0;\n}\n";
    expected += &format!("version {} message {}\n", abi::ABI_VERSION, abi::MESSAGE_LEN);
    expected += &format!(
        "status {} {} {} {} flags {} {} {}\n",
        abi::OK,
        abi::FAILURE,
        abi::INVALID,
        abi::PANIC,
        abi::MATERIAL_AGES,
        abi::MATERIAL_FLOWS,
        abi::MATERIAL_TAKES_AGING
    );

    let dir = build_dir("abi_layout");
    let source = dir.join("layout.c");
    let exe = dir.join(format!("layout-{}", std::process::id()));
    std::fs::write(&source, program).unwrap();
    let compiler = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let status = Command::new(&compiler)
        .args(["-std=c11", "-Wall", "-Werror"])
        .arg(format!("-I{}", strata_dylib::INCLUDE_DIR))
        .arg(&source)
        .arg("-o")
        .arg(&exe)
        .status()
        .expect("run the C compiler");
    assert!(status.success(), "compiling {} failed", source.display());
    let out = Command::new(&exe).output().expect("run the layout program");
    let _ = std::fs::remove_file(&exe);
    assert_eq!(String::from_utf8_lossy(&out.stdout), expected);
}
