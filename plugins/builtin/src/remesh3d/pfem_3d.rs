//! The `pfem_3d` remesher: one remesh is
//! 0. insertion of particles on the edges of the current mesh longer than `insert_factor·h`
//!    (`insertion.rs`, spacing control);
//! 1. merging of particles closer than `merge_factor·h` (`merge.rs`; never an old particle of a
//!    named set, and an inserted particle only ever into an old or earlier one);
//! 2. the Delaunay tetrahedralisation of the particles (`delaunay.rs`, exact predicates);
//! 3. the domain: the tetrahedra with circumradius `R < α·h`, and with `domain = current` those
//!    whose centroid lies in the current mesh (`alpha_shape.rs`); particles in none of them are
//!    dropped;
//! 4. the floor ([`Floor`]: `q ≥ quality_floor`, `θ_min ≥ min_dihedral`): flips of the
//!    tetrahedra below it (`flips.rs`), the old cells put back where the split is a tie
//!    (`reuse.rs`), peeling of the boundary slivers left, flips and the old cells again; an
//!    interior tetrahedron still below loses a free particle and steps 2–4 are repeated
//!    (`repair.rs`, at most [`REPAIR_ROUNDS`] rounds, a round kept when it keeps more volume),
//!    and what is still below is removed (`slivers.rs`);
//! 5. the new mesh with provenance, sets and the quality/volume report (`assemble.rs`).
//!
//! The volume changes of steps 3 and 4 are counted separately in [`RemeshCounts`]; the report's
//! `measure_after − measure_before` is their sum.

use super::alpha_shape::domain_filter;
use super::assemble::assemble;
use super::delaunay::delaunay;
use super::flips::improve;
use super::floor::Floor;
use super::geometry::signed_volume;
use super::insertion::{Insertion, insert_on_long_edges};
use super::locate::SourceLocator;
use super::merge::merge_close_particles;
use super::repair::vertices_to_remove;
use super::reuse::{resting_cells, reuse_old_cells};
use super::settings::Pfem3dSettings;
use super::slivers::{below_floor_volume, peel_boundary_slivers, remove_below_floor};
use super::tet_mesh::TetMesh;
use nalgebra::Vector3;
use strata::mesh::Mesh;
use strata::plugin::{Remeshed, Remesher};

/// What one remesh did and how it changed the domain's volume (m³).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RemeshCounts {
    /// Particles inserted on long edges and kept by the merging (before the alpha shape).
    pub inserted: usize,
    /// Old particles merged into a particle closer than `merge_factor·h`.
    pub merged: usize,
    /// Old nodes in no new cell (outside the alpha shape, or only in removed slivers; not those
    /// merged or repaired).
    pub dropped: usize,
    /// Flips (edge and face removals) made to lift tetrahedra to the floor.
    pub flips: usize,
    /// Old cells put back in place of the Delaunay ones where the split is a tie (`reuse.rs`).
    pub reused: usize,
    /// Boundary slivers peeled.
    pub boundary_slivers: usize,
    /// Old particles removed to repair interior slivers (`repair.rs`; inserted ones removed are
    /// not counted in `inserted`).
    pub repaired: usize,
    /// Tetrahedra still below the floor after the flips, the peeling and the repair, removed
    /// (voids).
    pub slivers_left: usize,
    /// Volume change from taking the alpha shape instead of the current domain.
    pub volume_shape: f64,
    /// Volume change from peeling the boundary slivers (≤ 0).
    pub volume_boundary_slivers: f64,
    /// Volume change from removing the tetrahedra left below the floor (≤ 0).
    pub volume_slivers_left: f64,
}

/// Rounds of the interior repair in one remesh (`repair.rs`), as `pfem_2d`'s `REPAIR_ROUNDS`.
pub const REPAIR_ROUNDS: usize = 3;

/// The 3D PFEM remesher (state: the counts of the last remesh, for diagnostics, and the mesh
/// version and particle positions it returned, to tell the cells at rest at the next one).
#[derive(Debug, Clone)]
pub struct Pfem3d {
    settings: Pfem3dSettings,
    last: Option<RemeshCounts>,
    /// `(topology_version, nodes)` of the last mesh returned. The engine numbers the mesh it
    /// takes one version up; a mesh of that version with as many nodes is that mesh with its
    /// particles moved (any other change of the connectivity, an inlet's or a layer's, moves the
    /// version further, and nothing is known at rest then).
    returned: Option<(u64, Vec<Vector3<f64>>)>,
}

impl Pfem3d {
    /// A remesher with validated settings.
    pub fn new(settings: Pfem3dSettings) -> Result<Self, String> {
        settings.validate()?;
        Ok(Self { settings, last: None, returned: None })
    }

    /// The settings.
    pub fn settings(&self) -> &Pfem3dSettings {
        &self.settings
    }

    /// The counts of the last successful remesh.
    pub fn last_counts(&self) -> Option<RemeshCounts> {
        self.last
    }

    /// The particles of one remesh (old and inserted), its tetrahedra over them and its counts.
    fn tetrahedra(
        &self,
        mesh: &Mesh,
        locator: &SourceLocator,
    ) -> Result<(Insertion, Vec<[usize; 4]>, RemeshCounts), String> {
        let s = self.settings;
        let h = s.spacing;
        let points = insert_on_long_edges(mesh, s.insert_factor * h);
        let x = &points.points;
        let mut counts = RemeshCounts::default();
        let mut alive = vec![true; x.len()];
        let mut protected = protected_nodes(mesh);
        protected.resize(x.len(), false);
        merge_close_particles(x, &mut alive, &protected, s.merge_factor * h);
        counts.merged = alive[..points.n_old].iter().filter(|&&a| !a).count();
        let before = self.returned.as_ref().filter(|(v, _)| v + 1 == mesh.topology_version).map(|(_, x)| x.as_slice());
        let old = resting_cells(mesh, before);
        let floor: Floor = s.floor();
        let measure_before = mesh.total_measure(&mesh.nodes);
        let mut round = self.domain(x, &alive, &old, locator, measure_before)?;
        for _ in 0..REPAIR_ROUNDS {
            let remove = vertices_to_remove(&round.mesh, &floor, &protected);
            if remove.is_empty() {
                break;
            }
            let mut trial_alive = alive.clone();
            remove.iter().for_each(|&v| trial_alive[v] = false);
            let trial = self.domain(x, &trial_alive, &old, locator, measure_before)?;
            if trial.volume_kept(&floor) <= round.volume_kept(&floor) {
                break;
            }
            counts.repaired += remove.iter().filter(|&&v| v < points.n_old).count();
            (alive, round) = (trial_alive, trial);
        }
        counts.inserted = alive[points.n_old..].iter().filter(|&&a| a).count();
        let Round { mut mesh, flips, reused, boundary_slivers, volume_shape, volume_boundary_slivers } = round;
        let (left, left_volume) = remove_below_floor(&mut mesh, &floor);
        (counts.flips, counts.reused, counts.volume_shape) = (flips, reused, volume_shape);
        (counts.boundary_slivers, counts.volume_boundary_slivers) = (boundary_slivers, volume_boundary_slivers);
        (counts.slivers_left, counts.volume_slivers_left) = (left, -left_volume);
        let tets = mesh.alive_tets();
        Ok((points, tets, counts))
    }

    /// The domain of the particles `alive` of `x` (steps 2–4 of the module doc, up to the removal
    /// of what is still below the floor): the Delaunay tetrahedralisation, the tetrahedra of the
    /// domain (`alpha_shape.rs`; `locator` tells the current domain), the flips, the old cells
    /// `old` put back, the boundary slivers peeled. `measure_before` is the current domain's
    /// volume, m³.
    fn domain<'a>(
        &self,
        x: &'a [Vector3<f64>],
        alive: &[bool],
        old: &[[usize; 4]],
        locator: &SourceLocator,
        measure_before: f64,
    ) -> Result<Round<'a>, String> {
        let s = self.settings;
        let index: Vec<usize> = (0..x.len()).filter(|&i| alive[i]).collect();
        let tets: Vec<[usize; 4]> = delaunay(x, &index)?.into_iter().map(|t| t.map(|k| index[k])).collect();
        let kept = domain_filter(x, &tets, s.alpha * s.spacing, s.domain, |c| locator.contains(c));
        if kept.is_empty() {
            return Err(format!(
                "the domain of the {} particles is empty: no Delaunay tetrahedron has a circumradius below \
                 alpha·spacing = {:e} m or lies in the current mesh (spacing too small for the particle distance)",
                index.len(),
                s.alpha * s.spacing
            ));
        }
        let volume_shape = kept.iter().map(|t| signed_volume(t.map(|k| x[k]))).sum::<f64>() - measure_before;
        let floor: Floor = s.floor();
        let mut mesh = TetMesh::new(x, &kept);
        let mut flips = improve(&mut mesh, &floor);
        let mut reused = reuse_old_cells(&mut mesh, old, alive, &floor, s.alpha * s.spacing);
        let (boundary_slivers, peeled_volume) = peel_boundary_slivers(&mut mesh, &floor);
        flips += improve(&mut mesh, &floor);
        reused += reuse_old_cells(&mut mesh, old, alive, &floor, s.alpha * s.spacing);
        Ok(Round { mesh, flips, reused, boundary_slivers, volume_shape, volume_boundary_slivers: -peeled_volume })
    }
}

/// One tetrahedralisation of a remesh's particles, before the removal of the tetrahedra still
/// below the floor (volumes in m³).
struct Round<'a> {
    mesh: TetMesh<'a>,
    flips: usize,
    reused: usize,
    boundary_slivers: usize,
    /// The alpha shape's volume minus the current domain's.
    volume_shape: f64,
    /// Minus the volume of the boundary slivers peeled.
    volume_boundary_slivers: f64,
}

impl Round<'_> {
    /// The volume change the round leaves once the tetrahedra still below the floor are removed
    /// (relative to the current domain, m³).
    fn volume_kept(&self, floor: &Floor) -> f64 {
        self.volume_shape + self.volume_boundary_slivers - below_floor_volume(&self.mesh, floor)
    }
}

/// Old nodes of named node and facet sets (never merged away); the indices are in range, as
/// `remesh` validated the mesh first.
fn protected_nodes(mesh: &Mesh) -> Vec<bool> {
    let mut f = vec![false; mesh.n_nodes()];
    mesh.node_sets.values().flatten().chain(mesh.facet_sets.values().flat_map(|s| s.facets.iter())).for_each(|&n| {
        f[n] = true;
    });
    f
}

impl Remesher for Pfem3d {
    fn name(&self) -> &str {
        "pfem_3d"
    }

    /// Due at every `every`-th step (`step > 0`), or when the smallest quality is below
    /// `min_quality`.
    fn is_due(&self, step: usize, min_quality: f64) -> bool {
        let s = &self.settings;
        (s.every > 0 && step > 0 && step.is_multiple_of(s.every))
            || (s.min_quality > 0.0 && min_quality < s.min_quality)
    }

    fn dimensions(&self) -> &'static [usize] {
        &[3]
    }

    fn remesh(&mut self, mesh: &Mesh) -> Result<Remeshed, String> {
        if mesh.dim != 3 {
            return Err(format!("pfem_3d remeshes 3D meshes; this mesh is {}D", mesh.dim));
        }
        mesh.validate()?;
        let locator = SourceLocator::new(mesh)?;
        let (points, tets, mut counts) = self.tetrahedra(mesh, &locator)?;
        if tets.is_empty() {
            return Err(format!(
                "no tetrahedron of the remeshed domain reaches the floor (quality {}, dihedral {}°): the particles \
                 are degenerate (nearly coplanar or coincident)",
                self.settings.quality_floor, self.settings.min_dihedral
            ));
        }
        let remeshed = assemble(mesh, &points, &tets, &locator)?;
        let kept_old = remeshed.node_source.iter().filter(|s| s.is_some()).count();
        counts.dropped = mesh.n_nodes().saturating_sub(kept_old + counts.merged + counts.repaired);
        self.last = Some(counts);
        self.returned = Some((remeshed.mesh.topology_version, remeshed.mesh.nodes.clone()));
        Ok(remeshed)
    }
}
