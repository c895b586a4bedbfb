// Layers printed before the box of scene.toml fails, against the printing speed, for the
// idealized rectangular layer, an oval layer shape (oval_layer.csv: a coarse copy of
// examples/sections/oval.csv) and the simulated layer (simulated_layer.csv: the middle layer of
// a five-layer 3D print of example 06 through the same 4 cm nozzle at 2 cm standoff, its
// layers/sweep_section.csv). See README.md. Run with
//   strata study examples/03_box_collapse/study.rhai --plot layers_at_failure:speed
// Relative paths are relative to this file.
let base = "scene.toml";

// Printing speeds (m/s). The end time and the step follow the speed: the path of one layer is
// 1.271 m long, the run covers 24 layers with 4 steps per layer.
let speeds = [0.005, 0.01, 0.02];
let length = 2.0 * (0.4 + 0.3) - (8.0 - 2.0 * PI()) * 0.075;
let ends = speeds.map(|v| 24.0 * length / v);
let steps = speeds.map(|v| length / v / 4.0);
let speed = zip(#{ "mesh.sweep.speed": speeds, "time.end": ends, "time.dt": steps });

// Layer shapes: the idealized rectangle of the scene, the oval, and the simulated layer with its
// height (the layer pitch of the print) and width, as its file's header gives them.
let shapes = [
    #{ "mesh.sweep.section": "rectangle" },
    #{ "mesh.sweep.section": "oval_layer.csv" },
    #{
        "mesh.sweep.section": "simulated_layer.csv",
        "mesh.sweep.height": 1.7724752034578545e-2,
        "mesh.sweep.width": 4.7266242777306539e-2,
    },
];
fn shape_name(section) {
    if section == "rectangle" { "rect" } else if section == "oval_layer.csv" { "oval" } else { "simulated" }
}

let runs = [];
for s in 0..speeds.len() {
    for shape in shapes {
        let set = #{
            "mesh.sweep.speed": speeds[s],
            "time.end": ends[s],
            "time.dt": steps[s],
            "output.every": 0,
        };
        for key in shape.keys() { set[key] = shape[key]; }
        let name = shape_name(shape["mesh.sweep.section"]);
        runs.push(#{ label: `${name}_v${speeds[s] * 100.0}cm_s`, set: set });
    }
}

// Result columns: layers printed when the structure failed and how; the wall time per layer.
fn metrics(s) {
    let f = s.structure_failure;
    let layers = if f == () { s.structure.layers } else { f.layers };
    #{
        speed: s.scene.mesh.sweep.speed,
        shape: shape_name(s.scene.mesh.sweep.section),
        layers_at_failure: if f == () { -1 } else { f.layers },
        failure: if f == () { "none" } else { f.kind },
        seconds_per_layer: s.wall_seconds / layers,
    }
}
