// Settlement of the elastic wall of example 01 against its height H and its stiffness.
// See README.md in this directory. Run with
//   strata study examples/04_wall_study/study.rhai --plot settlement_mm:height
// Relative paths are relative to this file.
let base = "../01_elastic_wall/scene.toml";

// Geometry: the height varies; the vertical divisions follow it (cells 1.25 cm high) and the
// `top_settlement` probe (probes[0]) moves to the top centre.
let heights = [0.05, 0.075, 0.1, 0.125, 0.15];
let sizes = [];
let divisions = [];
let tops = [];
for h in heights {
    sizes.push([0.4, 0.05, h]);
    divisions.push([24, 3, (h / 0.0125).round().to_int()]);
    tops.push([0.2, 0.025, h]);
}
let geometry = zip(#{ "mesh.size": sizes, "mesh.divisions": divisions, "probes.0.point": tops });

// Stiffness: example 01's moduli (E0 = 78.1 kPa, ν = 0.3) scaled by 1, 2 and 4, K and G
// together so that ν stays 0.3.
let scale = [1.0, 2.0, 4.0];
let moduli = zip(#{
    "materials.concrete.parameters.shear_modulus": scale.map(|s| s * 30.04e3),
    "materials.concrete.parameters.bulk_modulus": scale.map(|s| s * 65.08e3),
});

let runs = [];
for set in cross(geometry, moduli) {
    set["output.every"] = 0; // VTU of the initial and final states only
    let h = set["mesh.size"][2];
    let g = set["materials.concrete.parameters.shear_modulus"];
    runs.push(#{ label: `H${h}_G${g / 1000.0}k`, set: set });
}

// Result columns of a run, from its summary (summary.json, the probes' last values, and the
// scene with the run's overrides applied).
fn metrics(s) {
    let p = s.scene.materials.concrete.parameters;
    let h = s.scene.mesh.size[2];
    let g = -s.scene.gravity.acceleration[2];
    let m = p.bulk_modulus + 4.0 * p.shear_modulus / 3.0;   // constrained (oedometric) modulus
    let confined = p.density * g * h * h / (2.0 * m);        // laterally confined column, m
    let settlement = -s.probes.top_settlement;
    #{
        height: h,
        shear_modulus: p.shear_modulus,
        settlement_mm: settlement * 1e3,
        confined_mm: confined * 1e3,
        ratio: settlement / confined,
        newton_per_step: s.newton_iterations_per_step,
    }
}
