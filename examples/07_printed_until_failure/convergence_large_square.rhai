// Layers at failure of the 500 mm square of Suiker et al. 2020 (suiker2020_large_square.toml)
// against the mesh, as convergence_small_square.rhai for the 250 mm square, without its finest
// meshes (6 × 1 and 4 × 2 cells are 125k and 170k tetrahedra at 45 layers). Results and cost:
// README.md. Run with
//   strata study examples/07_printed_until_failure/convergence_large_square.rhai --jobs 1
// Relative paths are relative to this file.
let base = "suiker2020_large_square.toml";

let meshes = [[2, 1], [3, 1], [4, 1]];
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
