//! PFEM bodies: particle clouds that are remeshed each on their own.
//!
//! A body is a set of mesh blocks whose cells share no node with another body's (a layer and the
//! layer below it, a block on a substrate): the remesher triangulates the particles of one body
//! at a time, so that an alpha shape never joins two bodies into one domain, and bodies touch
//! only through a tying constraint (`[[tying]]`, numerics §11). Every body has its own remesher
//! instance (its own state: e.g. whether its first alpha shape was taken).
//!
//! One remesh of the whole mesh is the composition of the bodies' remeshes:
//! 1. [`body_mesh`]: the body's own mesh (its cells, the nodes they use and the particles of no
//!    cell given to it, in global order, the named sets restricted to those nodes, without the
//!    engine's surface sets);
//! 2. the body's remesher on it, if due (else the body is kept as it is);
//! 3. [`merge`]: the bodies' results appended one after the other, their provenance mapped back
//!    to the global old nodes and cells, the named sets united;
//! 4. [`refresh_surfaces`]: every named body's facet set `<name>.surface`, all its boundary
//!    facets (outward), which tying plugins use as target and source surfaces. It is rebuilt
//!    after every connectivity change and never given to a remesher (which keeps every particle
//!    of a named set, so a set of the whole boundary would freeze the free surface).

use crate::mesh::{FacetSet, Mesh, boundary_facets};
use crate::plugin::{RemeshReport, Remeshed, Remesher};
use std::collections::BTreeMap;

/// One PFEM body: its blocks and its remesher.
pub struct PfemBody {
    /// Name (its surface set is `<name>.surface`); `None`: the one body of a scene without
    /// `remeshing.bodies`, made of every block, without a surface set.
    pub name: Option<String>,
    /// Names of its blocks (ignored for the unnamed body).
    pub blocks: Vec<String>,
    /// Its remesher.
    pub remesher: Box<dyn Remesher>,
}

impl PfemBody {
    /// The one body of a mesh remeshed as a whole.
    pub fn whole(remesher: Box<dyn Remesher>) -> Self {
        Self { name: None, blocks: Vec::new(), remesher }
    }

    /// A named body made of `blocks`.
    pub fn named(name: &str, blocks: &[&str], remesher: Box<dyn Remesher>) -> Self {
        Self { name: Some(name.to_string()), blocks: blocks.iter().map(|b| b.to_string()).collect(), remesher }
    }

    /// Name of its surface facet set.
    pub fn surface_set(&self) -> Option<String> {
        self.name.as_ref().map(|n| surface_set_name(n))
    }
}

/// The facet set that holds the boundary of body `name`.
pub fn surface_set_name(name: &str) -> String {
    format!("{name}.surface")
}

/// The body of every block (index into `bodies`), validated: body names unique and non-empty,
/// every block named exists and belongs to one body, and with named bodies every block belongs to
/// one. An unnamed body (there is then only one) holds every block.
pub(crate) fn block_bodies(bodies: &[PfemBody], mesh: &Mesh) -> Result<Vec<usize>, String> {
    if let [body] = bodies
        && body.name.is_none()
    {
        return Ok(vec![0; mesh.block_names.len()]);
    }
    let mut of_block = vec![None; mesh.block_names.len()];
    for (k, body) in bodies.iter().enumerate() {
        let Some(name) = body.name.as_deref() else {
            return Err("an unnamed PFEM body must be the only one".into());
        };
        if name.is_empty() || name.contains(char::is_whitespace) {
            return Err(format!("`remeshing.bodies[{k}].name` = {name:?}: expected a non-empty name without spaces"));
        }
        if bodies[..k].iter().any(|b| b.name.as_deref() == Some(name)) {
            return Err(format!("`remeshing.bodies[{k}].name` = \"{name}\" names two bodies"));
        }
        if body.blocks.is_empty() {
            return Err(format!("`remeshing.bodies[{k}].blocks` is empty: a body needs at least one block"));
        }
        for block in &body.blocks {
            let b = mesh.block_names.iter().position(|n| n == block).ok_or_else(|| {
                format!(
                    "`remeshing.bodies[{k}].blocks`: no block `{block}` in the mesh (blocks: {})",
                    mesh.block_names.join(", ")
                )
            })?;
            if let Some(other) = of_block[b].replace(k) {
                return Err(format!("block `{block}` is in `remeshing.bodies[{other}]` and `remeshing.bodies[{k}]`"));
            }
        }
    }
    let missing: Vec<&str> =
        (0..of_block.len()).filter(|&b| of_block[b].is_none()).map(|b| mesh.block_names[b].as_str()).collect();
    if !missing.is_empty() {
        return Err(format!(
            "`remeshing.bodies`: blocks {} belong to no body (every block is remeshed as part of one body)",
            missing.join(", ")
        ));
    }
    Ok(of_block.into_iter().map(|b| b.expect("checked above")).collect())
}

/// The mesh of one body (the cells whose block is flagged in `in_body`) and its global numbering.
pub(crate) struct BodyMesh {
    /// The body's mesh: its cells, the nodes they use (in global order) and the named sets
    /// restricted to those nodes (facet sets: the facets with every node in the body).
    pub mesh: Mesh,
    /// Global index of every local node.
    pub nodes: Vec<usize>,
    /// Global index of every local cell.
    pub cells: Vec<usize>,
}

/// The body of the cells whose block is flagged in `in_body`, with the particles `particles`
/// (nodes of no cell that belong to it: the remesher triangulates them again); the facet sets
/// named in `skip` (the surface sets) are left out.
pub(crate) fn body_mesh(mesh: &Mesh, in_body: &[bool], particles: &[usize], skip: &[String]) -> BodyMesh {
    let npc = mesh.nodes_per_cell();
    let cells: Vec<usize> = (0..mesh.n_cells()).filter(|&c| in_body[mesh.cell_block[c]]).collect();
    let mut local = vec![usize::MAX; mesh.n_nodes()];
    for &c in &cells {
        mesh.cell(c).iter().for_each(|&n| local[n] = 0);
    }
    particles.iter().for_each(|&n| local[n] = 0);
    let mut nodes = Vec::new();
    for (n, l) in local.iter_mut().enumerate() {
        if *l == 0 {
            *l = nodes.len();
            nodes.push(n);
        }
    }
    let node_sets = mesh
        .node_sets
        .iter()
        .map(|(name, set)| (name.clone(), set.iter().filter(|&&n| local[n] != usize::MAX).map(|&n| local[n]).collect()))
        .collect();
    let facet_sets = mesh
        .facet_sets
        .iter()
        .filter(|(name, _)| !skip.contains(name))
        .map(|(name, set)| {
            let mut sub = FacetSet::new(mesh.dim);
            for f in set.facets.chunks_exact(mesh.dim) {
                if f.iter().all(|&n| local[n] != usize::MAX) {
                    sub.facets.extend(f.iter().map(|&n| local[n]));
                }
            }
            (name.clone(), sub)
        })
        .collect();
    let sub = Mesh {
        dim: mesh.dim,
        nodes: nodes.iter().map(|&n| mesh.nodes[n]).collect(),
        cells: cells.iter().flat_map(|&c| mesh.cell(c).iter().map(|&n| local[n])).collect(),
        cell_block: cells.iter().map(|&c| mesh.cell_block[c]).collect(),
        block_names: mesh.block_names.clone(),
        node_sets,
        facet_sets,
        topology_version: mesh.topology_version,
    };
    debug_assert_eq!(sub.cells.len(), cells.len() * npc);
    BodyMesh { mesh: sub, nodes, cells }
}

/// A body kept as it is: every node and cell its own source.
pub(crate) fn unchanged(body: BodyMesh) -> (Remeshed, BodyMesh) {
    let m = &body.mesh;
    let measure = m.total_measure(&m.nodes);
    let report =
        RemeshReport { min_quality: f64::NAN, mean_quality: f64::NAN, measure_before: measure, measure_after: measure };
    let remeshed = Remeshed {
        mesh: m.clone(),
        node_source: (0..m.n_nodes()).map(Some).collect(),
        node_parents: vec![Vec::new(); m.n_nodes()],
        cell_source: (0..m.n_cells()).map(Some).collect(),
        report,
    };
    (remeshed, body)
}

/// The remesh of the whole mesh from the remeshes of its bodies (`parts`: each body's result with
/// the global numbering of its old mesh): the bodies' nodes and cells one after the other, the
/// provenance in global old indices, node sets united (sorted), facet sets concatenated. The
/// report sums the measures; its qualities are those of the cells of the remeshed bodies (a kept
/// body reports NaN, which `min`/the weighted mean skip).
pub(crate) fn merge(old: &Mesh, parts: Vec<(Remeshed, BodyMesh)>) -> Remeshed {
    let dim = old.dim;
    let mut mesh = Mesh {
        dim,
        nodes: Vec::new(),
        cells: Vec::new(),
        cell_block: Vec::new(),
        block_names: old.block_names.clone(),
        node_sets: BTreeMap::new(),
        facet_sets: BTreeMap::new(),
        topology_version: old.topology_version,
    };
    let (mut node_source, mut node_parents, mut cell_source) = (Vec::new(), Vec::new(), Vec::new());
    let (mut before, mut after, mut min_q, mut q_sum, mut q_cells) = (0.0, 0.0, f64::INFINITY, 0.0, 0usize);
    for (r, body) in parts {
        let offset = mesh.nodes.len();
        mesh.nodes.extend_from_slice(&r.mesh.nodes);
        mesh.cells.extend(r.mesh.cells.iter().map(|&n| n + offset));
        mesh.cell_block.extend_from_slice(&r.mesh.cell_block);
        node_source.extend(r.node_source.iter().map(|s| s.map(|l| body.nodes[l])));
        node_parents.extend(r.node_parents.iter().map(|p| p.iter().map(|&(l, w)| (body.nodes[l], w)).collect()));
        cell_source.extend(r.cell_source.iter().map(|s| s.map(|l| body.cells[l])));
        for (name, set) in &r.mesh.node_sets {
            mesh.node_sets.entry(name.clone()).or_default().extend(set.iter().map(|&n| n + offset));
        }
        for (name, set) in &r.mesh.facet_sets {
            let merged = mesh.facet_sets.entry(name.clone()).or_insert_with(|| FacetSet::new(dim));
            merged.facets.extend(set.facets.iter().map(|&n| n + offset));
        }
        before += r.report.measure_before;
        after += r.report.measure_after;
        if !r.report.min_quality.is_nan() {
            min_q = min_q.min(r.report.min_quality);
            q_sum += r.report.mean_quality * r.mesh.n_cells() as f64;
            q_cells += r.mesh.n_cells();
        }
    }
    mesh.node_sets.values_mut().for_each(|s| s.sort_unstable());
    let mean_quality = if q_cells > 0 { q_sum / q_cells as f64 } else { f64::NAN };
    let report = RemeshReport { min_quality: min_q, mean_quality, measure_before: before, measure_after: after };
    Remeshed { mesh, node_source, node_parents, cell_source, report }
}

/// Sets the facet set `<name>.surface` of every named body to all its boundary facets, oriented
/// outward (`block_body`: the body of every block).
pub(crate) fn refresh_surfaces(mesh: &mut Mesh, bodies: &[PfemBody], block_body: &[usize]) {
    let npc = mesh.nodes_per_cell();
    for (k, body) in bodies.iter().enumerate() {
        let Some(set) = body.surface_set() else { continue };
        let cells: Vec<usize> = (0..mesh.n_cells())
            .filter(|&c| block_body[mesh.cell_block[c]] == k)
            .flat_map(|c| mesh.cells[c * npc..(c + 1) * npc].iter().copied())
            .collect();
        mesh.facet_sets.insert(set, boundary_facets(mesh.dim, &cells, &mesh.nodes));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::rectangle_mesh as rectangle;
    use nalgebra::Vector3;

    /// Two rectangles as one mesh of two blocks (`lower` under `upper`, no shared node).
    fn two_blocks() -> Mesh {
        let mut lower = rectangle([0.0, 0.0], [1.0, 0.5], [2, 1]);
        lower.block_names = vec!["lower".into()];
        let mut upper = rectangle([0.0, 0.5], [1.0, 0.5], [3, 1]);
        upper.block_names = vec!["upper".into()];
        lower.append(&upper, "").expect("same dimension");
        lower
    }

    /// Splitting into the bodies and merging them unchanged gives the mesh back up to the order
    /// of the nodes: every node and cell is its own source, and the cells, blocks and sets are the
    /// same ones in the new numbering.
    #[test]
    fn split_and_unchanged_merge_is_the_identity_up_to_numbering() {
        let mesh = two_blocks();
        let bodies = [vec![false, true], vec![true, false]];
        let parts = bodies.iter().map(|b| unchanged(body_mesh(&mesh, b, &[], &[]))).collect();
        let merged = merge(&mesh, parts);
        assert_eq!(merged.mesh.n_nodes(), mesh.n_nodes());
        assert_eq!(merged.mesh.n_cells(), mesh.n_cells());
        for (new, old) in merged.node_source.iter().enumerate() {
            let old = old.expect("every node kept");
            assert_eq!(merged.mesh.nodes[new], mesh.nodes[old]);
        }
        for (new, old) in merged.cell_source.iter().enumerate() {
            let old = old.expect("every cell kept");
            let map = |c: &[usize], nodes: &[Vector3<f64>]| c.iter().map(|&n| nodes[n]).collect::<Vec<_>>();
            assert_eq!(map(merged.mesh.cell(new), &merged.mesh.nodes), map(mesh.cell(old), &mesh.nodes));
            assert_eq!(merged.mesh.cell_block[new], mesh.cell_block[old]);
        }
        for (name, set) in &mesh.node_sets {
            let mut positions: Vec<_> = merged.mesh.node_sets[name].iter().map(|&n| merged.mesh.nodes[n]).collect();
            let mut expected: Vec<_> = set.iter().map(|&n| mesh.nodes[n]).collect();
            let key = |a: &Vector3<f64>, b: &Vector3<f64>| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y));
            positions.sort_by(key);
            expected.sort_by(key);
            assert_eq!(positions, expected, "node set {name}");
        }
        let area = |m: &Mesh| m.total_measure(&m.nodes);
        assert!((area(&merged.mesh) - area(&mesh)).abs() < 1e-15, "the same cells");
        assert_eq!(merged.report.measure_before, merged.report.measure_after);
    }

    /// A body's surface is its closed boundary: the outward normals (length = edge length in 2D)
    /// sum to zero and `∮ x n_x ds` is the body's area (divergence theorem); the two bodies'
    /// surfaces share no node.
    #[test]
    fn surfaces_are_the_closed_boundaries_of_the_bodies() {
        let mut mesh = two_blocks();
        let remesher = || -> Box<dyn Remesher> { Box::new(NeverDue) };
        let bodies = vec![PfemBody::named("a", &["lower"], remesher()), PfemBody::named("b", &["upper"], remesher())];
        let block_body = block_bodies(&bodies, &mesh).expect("valid bodies");
        refresh_surfaces(&mut mesh, &bodies, &block_body);
        for (name, area) in [("a.surface", 0.5), ("b.surface", 0.5)] {
            let set = &mesh.facet_sets[name];
            let (mut sum, mut flux) = (Vector3::zeros(), 0.0);
            for f in set.facets.chunks_exact(2) {
                let n = crate::mesh::facet_normal(2, f, &mesh.nodes);
                sum += n;
                flux += 0.5 * (mesh.nodes[f[0]].x + mesh.nodes[f[1]].x) * n.x;
            }
            // Round-off of sums of a few unit-size terms.
            assert!(sum.norm() < 1e-14, "{name}: Σ n ds = {sum:?}");
            assert!((flux - area).abs() < 1e-14, "{name}: ∮ x n_x = {flux}");
        }
        let a: Vec<usize> = mesh.facet_sets["a.surface"].facets.clone();
        assert!(mesh.facet_sets["b.surface"].facets.iter().all(|n| !a.contains(n)));
    }

    #[test]
    fn bodies_must_cover_every_block_once() {
        let mesh = two_blocks();
        let r = || -> Box<dyn Remesher> { Box::new(NeverDue) };
        let only_lower = [PfemBody::named("a", &["lower"], r())];
        assert!(block_bodies(&only_lower, &mesh).unwrap_err().contains("upper belong to no body"));
        let twice = [PfemBody::named("a", &["lower"], r()), PfemBody::named("b", &["lower", "upper"], r())];
        assert!(block_bodies(&twice, &mesh).unwrap_err().contains("block `lower` is in"));
        let unknown = [PfemBody::named("a", &["lower", "top"], r())];
        assert!(block_bodies(&unknown, &mesh).unwrap_err().contains("no block `top`"));
        let same = [PfemBody::named("a", &["lower"], r()), PfemBody::named("a", &["upper"], r())];
        assert!(block_bodies(&same, &mesh).unwrap_err().contains("names two bodies"));
    }

    /// A remesher that is never due (the tests above only split and merge).
    struct NeverDue;
    impl Remesher for NeverDue {
        fn name(&self) -> &str {
            "never"
        }
        fn is_due(&self, _: usize, _: f64) -> bool {
            false
        }
        fn remesh(&mut self, _: &Mesh) -> Result<Remeshed, String> {
            Err("never due".into())
        }
    }
}
