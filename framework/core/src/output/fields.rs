//! The fields written for one state of a simulation.

use crate::engine::Simulation;
use crate::tensor::von_mises;

/// Named point and cell arrays of a state.
pub struct StepFields {
    /// `(name, components, values)` per node.
    pub point: Vec<(String, usize, Vec<f64>)>,
    /// `(name, components, values)` per cell.
    pub cell: Vec<(String, usize, Vec<f64>)>,
    /// Block index per cell.
    pub block_id: Vec<i32>,
}

/// Displacement, velocity, pressure (nodal; with a tying plugin also the contact traction, its
/// normal component and the tied pair; after a loss of stability the `buckling_mode`, largest
/// nodal length 1); Cauchy stress, von Mises stress, volume ratio `J` and
/// the material laws' state fields (per cell: the average over the cell's stress points; NaN in
/// cells whose law has no such field); with element activation the `layer` and `activation_time`
/// of every cell; with named PFEM bodies the `body` of every cell and node.
pub fn step_fields(sim: &Simulation) -> StepFields {
    let mesh = &sim.model.mesh;
    let dim = mesh.dim;
    let n = mesh.n_nodes();
    let displacement: Vec<f64> = sim.displacement.iter().flat_map(|u| [u.x, u.y, u.z]).collect();
    let mut velocity = vec![0.0; 3 * n];
    for node in 0..n {
        for i in 0..dim {
            velocity[3 * node + i] = sim.velocity[node * dim + i];
        }
    }
    let points = sim.stress_points();
    let sigma = sim.cauchy_stress();
    let stress: Vec<f64> = sigma.iter().flat_map(|s| s.transpose().iter().copied().collect::<Vec<_>>()).collect();
    let vm: Vec<f64> = sigma.iter().map(von_mises).collect();
    let mut cell = vec![
        ("cauchy_stress".to_string(), 9, stress),
        ("von_mises".to_string(), 1, vm),
        ("volume_ratio".to_string(), 1, points.cell_average(&sim.jacobian, 1)),
    ];
    let blocks = sim.material_blocks();
    let mut names: Vec<(&'static str, usize)> = Vec::new();
    for b in blocks {
        for f in b.state_fields() {
            if !names.iter().any(|(n, _)| *n == f.name) {
                names.push((f.name, f.components));
            }
        }
    }
    for (name, comps) in names {
        let mut values = vec![f64::NAN; comps * points.len()];
        for k in 0..points.len() {
            let block = &blocks[points.block[k]];
            let fields = block.state_fields();
            let Some(f) = fields.iter().position(|f| f.name == name) else { continue };
            let total: usize = fields.iter().map(|f| f.components).sum();
            let offset: usize = fields[..f].iter().map(|f| f.components).sum();
            let mut buf = vec![0.0; total];
            block.write_state(sim.point_slot(k), &mut buf);
            values[k * comps..(k + 1) * comps].copy_from_slice(&buf[offset..offset + comps]);
        }
        cell.push((name.to_string(), comps, points.cell_average(&values, comps)));
    }
    if let Some((layers, times)) = sim.cell_layers() {
        cell.push(("layer".into(), 1, layers.iter().map(|&l| l as f64).collect()));
        cell.push(("activation_time".into(), 1, times));
    }
    let mut point = vec![
        ("displacement".into(), 3, displacement),
        ("velocity".into(), 3, velocity),
        ("pressure".into(), 1, sim.pressure.clone()),
    ];
    if let Some((cells, nodes)) = sim.bodies_of_cells_and_nodes() {
        cell.push(("body".into(), 1, cells.iter().map(|&b| b as f64).collect()));
        point.push(("body".into(), 1, nodes.iter().map(|&b| b as f64).collect()));
    }
    if let Some(mode) = sim.failure.as_ref().and_then(|f| f.mode.as_ref()).filter(|m| m.shape.len() == n) {
        point.push(("buckling_mode".into(), 3, mode.shape.iter().flat_map(|v| [v.x, v.y, v.z]).collect()));
    }
    if !sim.plugins.tying.is_empty() {
        // Zero away from the tied interfaces; `contact_pair` is the pair index + 1 (0: none).
        let (mut traction, mut normal, mut pair) = (vec![0.0; 3 * n], vec![0.0; n], vec![0.0; n]);
        for t in sim.interface_tractions() {
            traction[3 * t.node..3 * t.node + 3].copy_from_slice(t.traction.as_slice());
            normal[t.node] = t.normal_traction;
            pair[t.node] = (t.pair + 1) as f64;
        }
        point.push(("contact_traction".into(), 3, traction));
        point.push(("contact_normal_traction".into(), 1, normal));
        point.push(("contact_pair".into(), 1, pair));
    }
    StepFields { point, cell, block_id: mesh.cell_block.iter().map(|&b| b as i32).collect() }
}
