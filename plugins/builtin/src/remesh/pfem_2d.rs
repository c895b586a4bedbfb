//! The `pfem_2d` remesher: one remesh is
//! 1. the boundary to keep: the alpha shape of the particles ([`AlphaShapeUse`]: the first
//!    remesh, and with `auto` whenever the current boundary is unsound, `soundness.rs`), after
//!    merging particles closer than `merge_factor·h` (`merge.rs`); or the boundary edges of the
//!    current mesh. Particles outside it are dropped;
//! 2. free-surface refinement: removal of boundary nodes between too short, collinear edges and
//!    of boundary nodes with an edge shorter than the merge distance, then splitting of too long
//!    edges (`boundary.rs`);
//! 3. interior thinning: removal of interior nodes too close to a node or to the boundary;
//! 4. constrained Delaunay triangulation with the boundary edges as constraints, keeping the
//!    faces inside the boundary (`triangulate.rs`), and interior insertion into too large cells
//!    (`spacing.rs`);
//! 5. the quality floor (`quality.rs`): boundary slivers are removed; a cell below the floor
//!    inside loses a free node and step 4 is repeated (at most [`REPAIR_ROUNDS`] times, then the
//!    remaining cells below the floor are removed);
//! 6. the new mesh with provenance, sets and the quality/area report (`assemble.rs`).
//!
//! The area changes of steps 1, 2 and 5 are counted separately in [`RemeshCounts`]; the report's
//! `measure_after − measure_before` is their sum.

use super::alpha_shape::alpha_shape;
use super::assemble::assemble;
use super::boundary::{SurfaceRules, mark_boundary, mesh_boundary, remove_short_edges, split_long_edges};
use super::geometry::signed_area;
use super::locate::CellLocator;
use super::merge::merge_close_particles;
use super::provenance::{Origin, Work};
use super::quality::{below_floor, boundary_edges, enclosed_area, peel_boundary_slivers};
use super::settings::{AlphaShapeUse, Pfem2dSettings};
use super::soundness::{AlphaReason, unsound_boundary};
use super::spacing::{InteriorRules, refine_interior, thin_interior};
use super::triangulate::Cdt;
use nalgebra::Vector2;
use strata::mesh::Mesh;
use strata::plugin::{Remeshed, Remesher};

/// A remesh may create at most this many nodes per old node (plus [`NODE_GROWTH_SLACK`]): a
/// spacing far below the mesh's (e.g. a unit slip) would otherwise exhaust memory.
const MAX_NODE_GROWTH: f64 = 20.0;
const NODE_GROWTH_SLACK: f64 = 1000.0;
/// Rounds of the interior repair of the quality floor (remove a free node of each cell below the
/// floor, triangulate again); a cell still below the floor after them is removed.
pub const REPAIR_ROUNDS: usize = 3;

/// What one remesh did, node by node, and how it changed the domain's area (m²).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RemeshCounts {
    /// Why the boundary came from the alpha shape (`None`: the current boundary was kept).
    pub alpha_shape: Option<AlphaReason>,
    /// Particles merged into a particle closer than `merge_factor·h` before the alpha shape.
    pub merged: usize,
    /// Old nodes in no new cell (outside the kept domain, coincident with an earlier node, or
    /// only in removed slivers).
    pub dropped: usize,
    /// Boundary nodes removed between short collinear edges or for an edge below the merge
    /// distance.
    pub boundary_removed: usize,
    /// Nodes inserted on long boundary edges.
    pub boundary_inserted: usize,
    /// Interior nodes removed for being too close to a node or the boundary.
    pub interior_removed: usize,
    /// Nodes inserted into large cells.
    pub interior_inserted: usize,
    /// Old interior nodes removed to lift cells above the quality floor.
    pub repair_removed: usize,
    /// Cells removed for being below the quality floor (boundary slivers, and cells the repair
    /// could not lift).
    pub slivers_removed: usize,
    /// Area change from taking the alpha shape instead of the current domain (0 when kept).
    pub area_shape: f64,
    /// Area change from the boundary node removals of the free-surface refinement.
    pub area_surface: f64,
    /// Area change from removing the cells below the quality floor (≤ 0).
    pub area_slivers: f64,
}

/// The 2D PFEM remesher (state: the number of remeshes done, which decides the alpha shape).
#[derive(Debug, Clone)]
pub struct Pfem2d {
    settings: Pfem2dSettings,
    remeshes: usize,
    last: Option<RemeshCounts>,
}

impl Pfem2d {
    /// A remesher with validated settings.
    pub fn new(settings: Pfem2dSettings) -> Result<Self, String> {
        settings.validate()?;
        Ok(Self { settings, remeshes: 0, last: None })
    }

    /// The settings.
    pub fn settings(&self) -> &Pfem2dSettings {
        &self.settings
    }

    /// The counts of the last successful remesh.
    pub fn last_counts(&self) -> Option<RemeshCounts> {
        self.last
    }

    /// Why the next remesh of `mesh` takes the alpha shape, `None` if it keeps `boundary`.
    fn alpha_reason(&self, mesh: &Mesh, boundary: &[[usize; 2]]) -> Option<AlphaReason> {
        let s = &self.settings;
        match s.alpha_shape {
            AlphaShapeUse::Every => Some(AlphaReason::Every),
            AlphaShapeUse::First | AlphaShapeUse::Auto if self.remeshes == 0 => Some(AlphaReason::First),
            AlphaShapeUse::Auto => unsound_boundary(mesh, boundary, s.contact_factor * s.spacing, s.alpha * s.spacing),
            AlphaShapeUse::First | AlphaShapeUse::Never => None,
        }
    }

    /// Names, in the error, the node growth a spacing would cause.
    fn check_growth(&self, mesh: &Mesh) -> Result<(), String> {
        let h = self.settings.spacing;
        let expected = mesh.total_measure(&mesh.nodes).abs() * 2.0 / (3f64.sqrt() * h * h);
        let allowed = MAX_NODE_GROWTH * mesh.n_nodes() as f64 + NODE_GROWTH_SLACK;
        if expected > allowed {
            return Err(format!(
                "`spacing` = {h:e} m would fill the domain (area {:e} m²) with about {expected:.0} nodes, from {} now \
                 (more than {MAX_NODE_GROWTH}× as many): check the unit of the spacing",
                mesh.total_measure(&mesh.nodes),
                mesh.n_nodes()
            ));
        }
        Ok(())
    }
}

impl Pfem2d {
    /// One remesh with the given boundary to keep (`None`: the alpha shape of the particles).
    fn remesh_from(&self, mesh: &Mesh, kept: Option<Vec<[usize; 2]>>) -> Result<(Remeshed, RemeshCounts), String> {
        let s = self.settings;
        let h = s.spacing;
        let points: Vec<Vector2<f64>> = mesh.nodes.iter().map(|x| Vector2::new(x.x, x.y)).collect();
        let protected = protected_nodes(mesh);
        let mut counts = RemeshCounts::default();
        let area_old = mesh.total_measure(&mesh.nodes);
        let (mut boundary, in_domain) = match kept {
            Some(edges) => (edges, vertices_flags(points.len(), mesh.cells.iter().copied())),
            None => {
                let mut alive = vec![true; points.len()];
                counts.merged = merge_close_particles(&points, &mut alive, &protected, s.merge_factor * h);
                let index: Vec<usize> = (0..points.len()).filter(|&i| alive[i]).collect();
                let cloud: Vec<Vector2<f64>> = index.iter().map(|&i| points[i]).collect();
                let shape = alpha_shape(&cloud, s.alpha * h)?;
                let flags = vertices_flags(points.len(), shape.triangles.iter().flatten().map(|&k| index[k]));
                (shape.boundary.iter().map(|e| e.map(|k| index[k])).collect(), flags)
            }
        };
        let area_shape = enclosed_area(&points, &boundary);
        counts.area_shape = area_shape - area_old;
        let mut work = Work::from_old(points, in_domain, protected);
        let surface = SurfaceRules {
            spacing: h,
            min_edge: s.min_edge_factor * h,
            max_edge: s.max_edge_factor * h,
            max_turn: s.collinear_angle.to_radians(),
            merge_edge: s.merge_factor * h,
        };
        counts.boundary_removed = remove_short_edges(&mut work, &mut boundary, &surface);
        counts.boundary_inserted = split_long_edges(&mut work, &mut boundary, &surface);
        let area_surface = enclosed_area(&work.x, &boundary);
        counts.area_surface = area_surface - area_shape;
        mark_boundary(&mut work, &boundary);
        let interior = InteriorRules {
            spacing: h,
            min_distance: s.interior_min_factor * h,
            max_area: s.interior_max_factor.powi(2) * 3f64.sqrt() / 4.0 * h * h,
        };
        counts.interior_removed = thin_interior(&mut work, &boundary, &interior);
        let locator = CellLocator::new(mesh);
        let triangles = self.triangulate_above_floor(&mut work, &boundary, &interior, &locator, &mut counts)?;
        let boundary = boundary_edges(&triangles);
        mark_boundary(&mut work, &boundary);
        let remeshed = assemble(mesh, &work, &triangles, &boundary, &locator)?;
        let kept_nodes = remeshed.node_source.iter().filter(|s| s.is_some()).count();
        let removed = counts.merged + counts.boundary_removed + counts.interior_removed + counts.repair_removed;
        counts.dropped = mesh.n_nodes().saturating_sub(kept_nodes + removed);
        Ok((remeshed, counts))
    }

    /// Steps 4 and 5 of a remesh: the constrained Delaunay triangulation with interior insertion,
    /// then the quality floor. Returns the inside triangles, every one with `q ≥ quality_floor`.
    fn triangulate_above_floor(
        &self,
        work: &mut Work,
        boundary: &[[usize; 2]],
        interior: &InteriorRules,
        locator: &CellLocator,
        counts: &mut RemeshCounts,
    ) -> Result<Vec<[usize; 3]>, String> {
        let floor = self.settings.quality_floor;
        for round in 0..=REPAIR_ROUNDS {
            let (mut cdt, boundary) = Cdt::build(work, boundary)?;
            counts.interior_inserted += refine_interior(work, &mut cdt, &boundary, interior, locator)?;
            let mut triangles = cdt.inside_triangles();
            let (peeled, peeled_area) = peel_boundary_slivers(&work.x, &mut triangles, floor);
            let bad: Vec<[usize; 3]> = triangles.iter().copied().filter(|&t| below_floor(&work.x, t, floor)).collect();
            let (freed, freed_old) = if round < REPAIR_ROUNDS { remove_free_nodes(work, &bad) } else { (0, 0) };
            if freed == 0 {
                let area = |t: &[usize; 3]| signed_area(work.x[t[0]], work.x[t[1]], work.x[t[2]]);
                counts.slivers_removed = peeled + bad.len();
                counts.area_slivers = -(peeled_area + bad.iter().map(area).sum::<f64>());
                triangles.retain(|&t| !below_floor(&work.x, t, floor));
                if triangles.is_empty() {
                    return Err(format!(
                        "no cell of the remeshed domain reaches the quality floor {floor}: the particles are \
                         degenerate (collinear or coincident)"
                    ));
                }
                return Ok(triangles);
            }
            counts.repair_removed += freed_old;
        }
        unreachable!("the last repair round removes no node")
    }
}

/// Removes, for every cell, its free vertex (alive, off the boundary, in no named set) opposite
/// the longest edge if it is free, else its first free vertex: in a sliver inside the domain that
/// is the node too close to the opposite edge. Returns the numbers of nodes and of old nodes
/// removed.
fn remove_free_nodes(work: &mut Work, cells: &[[usize; 3]]) -> (usize, usize) {
    let (mut removed, mut old) = (0, 0);
    for t in cells {
        let free = |w: &Work, n: usize| w.alive[n] && !w.on_boundary[n] && !w.protected[n];
        let longest = (0..3)
            .max_by(|&i, &j| {
                let l = |k: usize| (work.x[t[(k + 1) % 3]] - work.x[t[(k + 2) % 3]]).norm_squared();
                l(i).total_cmp(&l(j))
            })
            .expect("three vertices");
        let choice = std::iter::once(t[longest]).chain(t.iter().copied()).find(|&n| free(work, n));
        if let Some(n) = choice {
            work.alive[n] = false;
            removed += 1;
            old += usize::from(matches!(work.origin[n], Origin::Old(_)));
        }
    }
    (removed, old)
}

fn vertices_flags(n: usize, cells: impl IntoIterator<Item = usize>) -> Vec<bool> {
    let mut f = vec![false; n];
    cells.into_iter().for_each(|i| f[i] = true);
    f
}

/// Old nodes of named node and facet sets (never removed).
fn protected_nodes(mesh: &Mesh) -> Vec<bool> {
    let mut f = vec![false; mesh.n_nodes()];
    mesh.node_sets.values().flatten().chain(mesh.facet_sets.values().flat_map(|s| s.facets.iter())).for_each(|&n| {
        if n < f.len() {
            f[n] = true
        }
    });
    f
}

impl Remesher for Pfem2d {
    fn name(&self) -> &str {
        "pfem_2d"
    }

    /// Due at every `every`-th step (`step > 0`), or when the smallest quality is below
    /// `min_quality`.
    fn is_due(&self, step: usize, min_quality: f64) -> bool {
        let s = &self.settings;
        (s.every > 0 && step > 0 && step.is_multiple_of(s.every))
            || (s.min_quality > 0.0 && min_quality < s.min_quality)
    }

    fn dimensions(&self) -> &'static [usize] {
        &[2]
    }

    fn remesh(&mut self, mesh: &Mesh) -> Result<Remeshed, String> {
        if mesh.dim != 2 {
            return Err(format!("pfem_2d remeshes 2D meshes; this mesh is {}D", mesh.dim));
        }
        mesh.validate()?;
        self.check_growth(mesh)?;
        let kept = mesh_boundary(mesh);
        let reason = self.alpha_reason(mesh, &kept);
        let keep = if reason.is_none() { Some(kept) } else { None };
        let result = match self.remesh_from(mesh, keep) {
            Err(_) if reason.is_none() && self.settings.alpha_shape == AlphaShapeUse::Auto => {
                let failed = Some(AlphaReason::KeptBoundaryFailed);
                self.remesh_from(mesh, None).map(|(r, c)| (r, RemeshCounts { alpha_shape: failed, ..c }))
            }
            other => other.map(|(r, c)| (r, RemeshCounts { alpha_shape: reason, ..c })),
        };
        let (remeshed, counts) = result?;
        self.remeshes += 1;
        self.last = Some(counts);
        Ok(remeshed)
    }

    /// Remembers the remeshes before the checkpoint (the alpha shape of `first` is not redone).
    fn resume(&mut self, remeshes: usize) {
        self.remeshes = remeshes;
    }
}
