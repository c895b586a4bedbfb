// Layers printed before the box of scene.toml fails, against the printing speed, for the
// idealized rectangular layer and for an oval layer shape (oval_layer.csv: a coarse copy of
// examples/sections/oval.csv, standing in for a deposited layer until the PFEM deposition cases
// exist). See README.md. Run with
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

// Layer shapes: the idealized rectangle of the scene, and the oval.
let shapes = [
    #{ "mesh.sweep.section": "rectangle" },
    #{ "mesh.sweep.section": "oval_layer.csv" },
];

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
        let name = if shape["mesh.sweep.section"] == "rectangle" { "rect" } else { "oval" };
        runs.push(#{ label: `${name}_v${speeds[s] * 100.0}cm_s`, set: set });
    }
}

// Result columns: layers printed when the structure failed and how; the wall time per layer.
fn metrics(s) {
    let f = s.structure_failure;
    let layers = if f == () { s.structure.layers } else { f.layers };
    #{
        speed: s.scene.mesh.sweep.speed,
        shape: if s.scene.mesh.sweep.section == "rectangle" { "rectangle" } else { "oval" },
        layers_at_failure: if f == () { -1 } else { f.layers },
        failure: if f == () { "none" } else { f.kind },
        seconds_per_layer: s.wall_seconds / layers,
    }
}
