//! The `pfem_2d` remesher: one remesh is
//! 1. the boundary to keep: the alpha shape of the particles (first remesh of a run, or every
//!    one, [`AlphaShapeUse`]) or the boundary edges of the current mesh; particles outside it
//!    are dropped;
//! 2. free-surface refinement: removal of boundary nodes between too short, collinear edges,
//!    then splitting of too long edges (`boundary.rs`);
//! 3. interior thinning: removal of interior nodes too close to a node or to the boundary;
//! 4. constrained Delaunay triangulation with the boundary edges as constraints, keeping the
//!    faces inside the boundary (`triangulate.rs`);
//! 5. interior insertion into too large cells (`spacing.rs`);
//! 6. the new mesh with provenance, sets and the quality/area report (`assemble.rs`).

use super::alpha_shape::alpha_shape;
use super::assemble::assemble;
use super::boundary::{SurfaceRules, mark_boundary, mesh_boundary, remove_short_edges, split_long_edges};
use super::locate::CellLocator;
use super::provenance::Work;
use super::settings::{AlphaShapeUse, Pfem2dSettings};
use super::spacing::{InteriorRules, refine_interior, thin_interior};
use super::triangulate::Cdt;
use nalgebra::Vector2;
use strata::mesh::Mesh;
use strata::plugin::{Remeshed, Remesher};

/// A remesh may create at most this many nodes per old node (plus [`NODE_GROWTH_SLACK`]): a
/// spacing far below the mesh's (e.g. a unit slip) would otherwise exhaust memory.
const MAX_NODE_GROWTH: f64 = 20.0;
const NODE_GROWTH_SLACK: f64 = 1000.0;

/// What one remesh did, node by node.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RemeshCounts {
    /// Whether the boundary came from the alpha shape.
    pub alpha_shape: bool,
    /// Old nodes in no new cell (outside the kept domain, or coincident with an earlier node).
    pub dropped: usize,
    /// Boundary nodes removed between short collinear edges.
    pub boundary_removed: usize,
    /// Nodes inserted on long boundary edges.
    pub boundary_inserted: usize,
    /// Interior nodes removed for being too close to a node or the boundary.
    pub interior_removed: usize,
    /// Nodes inserted into large cells.
    pub interior_inserted: usize,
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

    fn uses_alpha_shape(&self) -> bool {
        match self.settings.alpha_shape {
            AlphaShapeUse::First => self.remeshes == 0,
            AlphaShapeUse::Every => true,
            AlphaShapeUse::Never => false,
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

    fn remesh(&mut self, mesh: &Mesh) -> Result<Remeshed, String> {
        if mesh.dim != 2 {
            return Err(format!("pfem_2d remeshes 2D meshes; this mesh is {}D", mesh.dim));
        }
        mesh.validate()?;
        self.check_growth(mesh)?;
        let s = self.settings;
        let h = s.spacing;
        let points: Vec<Vector2<f64>> = mesh.nodes.iter().map(|x| Vector2::new(x.x, x.y)).collect();
        let alpha = self.uses_alpha_shape();
        let (mut boundary, in_domain) = if alpha {
            let shape = alpha_shape(&points, s.alpha * h)?;
            let flags = vertices_flags(points.len(), shape.triangles.iter().flatten().copied());
            (shape.boundary, flags)
        } else {
            (mesh_boundary(mesh), vertices_flags(points.len(), mesh.cells.iter().copied()))
        };
        let mut counts = RemeshCounts { alpha_shape: alpha, ..Default::default() };
        let mut work = Work::from_old(points, in_domain, protected_nodes(mesh));
        let surface = SurfaceRules {
            spacing: h,
            min_edge: s.min_edge_factor * h,
            max_edge: s.max_edge_factor * h,
            max_turn: s.collinear_angle.to_radians(),
        };
        counts.boundary_removed = remove_short_edges(&mut work, &mut boundary, &surface);
        counts.boundary_inserted = split_long_edges(&mut work, &mut boundary, &surface);
        mark_boundary(&mut work, &boundary);
        let interior = InteriorRules {
            spacing: h,
            min_distance: s.interior_min_factor * h,
            max_area: s.interior_max_factor.powi(2) * 3f64.sqrt() / 4.0 * h * h,
        };
        counts.interior_removed = thin_interior(&mut work, &boundary, &interior);
        let (mut cdt, boundary) = Cdt::build(&mut work, &boundary)?;
        let locator = CellLocator::new(mesh);
        counts.interior_inserted = refine_interior(&mut work, &mut cdt, &boundary, &interior, &locator)?;
        let remeshed = assemble(mesh, &work, &cdt.inside_triangles(), &boundary, &locator)?;
        let kept = remeshed.node_source.iter().filter(|s| s.is_some()).count();
        counts.dropped = mesh.n_nodes() - kept - counts.boundary_removed - counts.interior_removed;
        self.remeshes += 1;
        self.last = Some(counts);
        Ok(remeshed)
    }

    /// Remembers the remeshes before the checkpoint (the alpha shape of `first` is not redone).
    fn resume(&mut self, remeshes: usize) {
        self.remeshes = remeshes;
    }
}
