// Layers at failure of the 250 mm square of Suiker et al. 2020 (suiker2020_small_square.toml)
// against the mesh: cells across the wall and per layer (2 × 2 is refused: its section triangles
// have a 9.8° angle), and cell against smoothed gradients
// (issue [structure], item 1). convergence_large_square.rhai is the same study of the 500 mm
// square. Results and cost: README.md. Run with
//   strata study examples/07_printed_until_failure/convergence_small_square.rhai --jobs 1
// Relative paths are relative to this file.
let base = "suiker2020_small_square.toml";

let meshes = [[2, 1], [3, 1], [4, 1], [6, 1], [4, 2]];
let runs = [];
for d in meshes {
    runs.push(#{
        label: `across${d[0]}_up${d[1]}_cell`,
        set: #{ "mesh.sweep.divisions": d, "output.every": 0 },
    });
}
runs.push(#{
    label: "across2_up1_smoothed",
    set: #{ "mesh.sweep.divisions": [2, 1], "formulation.gradient": "smoothed", "output.every": 0 },
});

// Result columns: layers printed when the structure failed, how, and for a loss of stability the
// mechanism of its mode; the cells and the wall time per layer.
fn metrics(s) {
    let f = s.structure_failure;
    let layers = if f == () { s.structure.layers } else { f.layers };
    let mode = if f == () { () } else { f.mode };
    #{
        across: s.scene.mesh.sweep.divisions[0],
        up: s.scene.mesh.sweep.divisions[1],
        gradient: if s.set.contains("formulation.gradient") { s.set["formulation.gradient"] } else { "cell" },
        cells: s.sizes.cells,
        layers_at_failure: if f == () { -1 } else { f.layers },
        failure: if f == () { "none" } else { f.kind },
        mechanism: if mode == () { "" } else { mode.mechanism },
        yielded_share: if mode == () { () } else { mode.yielded_share },
        seconds_per_layer: s.wall_seconds / layers,
    }
}
