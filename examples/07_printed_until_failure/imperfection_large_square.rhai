// Layers at failure of the 500 mm square of Suiker et al. 2020 (suiker2020_large_square.toml)
// against an out-of-plumb imperfection: every node moved by δ (z/H)² in +x before the run
// (`mesh.sweep.imperfection`, H the height of the whole print), so the square leans, its walls
// across x out of their plane (issue [structure], item 3). Results and cost: README.md. Run with
//   strata study examples/07_printed_until_failure/imperfection_large_square.rhai --jobs 1
// Relative paths are relative to this file.
let base = "suiker2020_large_square.toml";

let runs = [0.0, 0.002, 0.005, 0.01].map(|d| #{
    label: `imperfection_${d * 1000.0}mm`,
    set: #{ "mesh.sweep.imperfection": d, "output.every": 0 },
});

// Result columns: layers printed when the structure failed, how, and for a loss of stability the
// mechanism of its mode; the wall time per layer. A run that ends in a numerical failure has no
// summary of a failure: its status says so.
fn metrics(s) {
    let f = s.structure_failure;
    let layers = if f == () { s.structure.layers } else { f.layers };
    let mode = if f == () { () } else { f.mode };
    #{
        imperfection_mm: s.scene.mesh.sweep.imperfection * 1000.0,
        layers_at_failure: if f == () { -1 } else { f.layers },
        failure: if f == () { "none" } else { f.kind },
        mechanism: if mode == () { "" } else { mode.mechanism },
        seconds_per_layer: s.wall_seconds / layers,
    }
}
