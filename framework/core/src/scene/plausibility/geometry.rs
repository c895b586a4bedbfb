//! The size of the body and the places of the probes.
//!
//! - **extent** larger than [`MAX_EXTENT`]: strata works in metres, and a printed structure or
//!   a test specimen of more than 100 m is almost certainly a size typed in millimetres;
//! - **probe far from the mesh**: a probe reads the node nearest to its point; when that node is
//!   farther than the longest cell edge `h` of the mesh (any point of the body is within `h` of
//!   a node), the point is outside the body and the probe reads some boundary node instead.

use super::Warning;
use crate::scene::BuiltScene;

/// Largest plausible extent of a body, m.
pub const MAX_EXTENT: f64 = 100.0;

/// The extent and probe warnings of `built`.
pub fn check(built: &BuiltScene) -> Vec<Warning> {
    let mesh = &built.model.mesh;
    let mut warnings = Vec::new();
    let (mut min, mut max) = (mesh.nodes[0], mesh.nodes[0]);
    for x in &mesh.nodes {
        min = min.inf(x);
        max = max.sup(x);
    }
    let extent = max - min;
    if extent.max() > MAX_EXTENT {
        let sizes: Vec<String> = (0..mesh.dim).map(|i| format!("{:.4e}", extent[i])).collect();
        warnings.push(Warning {
            key: "mesh".into(),
            message: format!(
                "the body is [{}] m (> {MAX_EXTENT} m): strata works in metres; were these millimetres?",
                sizes.join(", ")
            ),
        });
    }
    let longest_edge = (0..mesh.n_cells())
        .flat_map(|c| {
            let cell = mesh.cell(c);
            (0..cell.len())
                .flat_map(move |a| (a + 1..cell.len()).map(move |b| (cell[a], cell[b])))
                .map(|(a, b)| (mesh.nodes[a] - mesh.nodes[b]).norm())
        })
        .fold(0.0, f64::max);
    for (i, probe) in built.probes.iter().enumerate() {
        let node = probe.nearest_node(&mesh.nodes);
        let distance = (mesh.nodes[node] - probe.point).norm();
        if distance > longest_edge {
            let at = mesh.nodes[node];
            warnings.push(Warning {
                key: format!("probes[{i}].point"),
                message: format!(
                    "probe `{}` is {distance:.3e} m from the nearest node ({:?} m), farther than the longest cell \
                     edge ({longest_edge:.3e} m): the point is outside the body, and the probe reads that node",
                    probe.name,
                    &at.as_slice()[..mesh.dim]
                ),
            });
        }
    }
    warnings
}
