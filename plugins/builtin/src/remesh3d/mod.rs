//! PFEM remeshing in 3D (numerics §10): the particles are re-tetrahedralised by an exact Delaunay
//! tetrahedralisation (`axiolid-tetrahedralize`, MPL-2.0), the domain is its alpha shape, and
//! every tetrahedron is lifted above a quality floor by flips or removed.
//!
//! | name | kind | what |
//! |---|---|---|
//! | `pfem_3d` | remesher | [`pfem_3d::Pfem3d`], parameters [`settings::params`] |
//!
//! Files: `insertion` (spacing control: particles on long edges), `merge` (near-duplicate
//! particles), `delaunay` (the tetrahedralisation), `alpha_shape` (the domain: circumradius
//! filter and current domain), `repair` (interior slivers: a free particle removed), `floor`
//! (the acceptance criterion), `tet_mesh` (tetrahedra with their face and vertex incidences), `flips` (edge and face removal), `reuse` (the old cells
//! where the Delaunay split is a tie), `slivers` (boundary peeling,
//! removal of what is left below the floor), `locate` (the old cell of a new one), `sets` (node
//! and facet sets on the new mesh), `assemble` (the result and report), `geometry` (volumes,
//! circumspheres, dihedral angles, quality), `grid` (bucket grid of points), [`settings`]
//! (schema), [`pfem_3d`] (the plugin).
//!
//! **The domain** (`alpha_shape`): the Delaunay tetrahedra of the particles with circumradius
//! `R < α·h` (the PFEM criterion: a concave surface or a gap is bridged only by small
//! tetrahedra, so surfaces that meet are joined) and, with the default `domain = "current"`,
//! those whose centroid lies in the current mesh (its material stays; `domain = "alpha"`: the
//! alpha shape alone, as the PFEM papers). There is no constrained Delaunay tetrahedralisation,
//! so the current boundary is not kept face by face, as `pfem_2d` keeps it; a flat face of the
//! body (a lattice plane, a `bed`) comes back as the same plane. A particle in no kept
//! tetrahedron is dropped. The alpha shape alone drops every surface tetrahedron a step has
//! stretched or flattened past `R = α·h`: the 3D dam break (tests/tests/dam_break_3d.rs) lost
//! 1.5 % of its volume to it by `T = 3.2`; with the current domain the changes of all causes sum
//! to 0.07 %. With `current` a piece separates only where its cells degenerate and are peeled.
//!
//! **The quality bound after a remesh**: every tetrahedron has positive volume, shape quality
//! `q = V/(ℓ³/(6√2)) ≥ quality_floor` (`strata::fem::simplex::quality`, `ℓ` the rms edge) and
//! every dihedral angle `≥ min_dihedral` (defaults 0.1 and 5°; the quality floor alone would
//! bound the angles only through `sin θ_min ≥ q/(12√3)`). The Delaunay tetrahedralisation of
//! evenly spaced particles has slivers (four nearly cospherical, nearly coplanar particles:
//! `q` and `θ_min` near 0 with no short edge): a lattice jittered by 0.1–0.2 h about 8 % of its
//! tetrahedra below `q = 0.1`, a lattice perturbed by 1e-9 h a flat one on nearly every square
//! it splits differently on its two sides. They are first flipped (edge removal and 2-3 flips, made only when they raise
//! the smallest score of the tetrahedra they replace: no particle moves, the volume and the
//! boundary are kept), which lifts 90 % (near-degenerate lattices) to all (jittered ones) of
//! them (`tests/remesh_3d.rs` prints the counts); the boundary slivers left are peeled (the
//! alpha shape's hull slivers). An interior sliver that no flip lifts loses a free particle (on
//! no boundary face, in no named set) and the particles are tetrahedralised again (`repair`,
//! as `pfem_2d` repairs its interior cells; at most [`pfem_3d::REPAIR_ROUNDS`] rounds, each
//! kept only when it keeps more volume); what is still below the floor is removed, leaving a
//! void of its volume (at most `q_min ℓ³/(6√2)` each). In the 3D dam break the repair removes
//! about 20 particles over 58 remeshes and leaves no void, where 110 voids took 0.4 % of the
//! volume without it. Every removal is counted ([`pfem_3d::RemeshCounts`]) and changes the
//! report's `measure_after − measure_before`.
//!
//! **Particles at rest keep their cells** (`reuse`): where the new tetrahedra and the old cells
//! over the same particles differ by a re-split whose old cells are at rest since the last
//! remesh (their particles moved relative to each other by at most `1e-3 R`), still Delaunay up
//! to a tie (a particle at most `1e-3 R²` inside a circumsphere) and above the floor, and both
//! tile the same region (the same oriented boundary), the old cells are put back. The Delaunay split of
//! nearly cospherical particles (a lattice) is otherwise decided by round-off at every remesh,
//! and the interior slivers it leaves are removed as voids, which a loaded body closes by
//! creeping: the 3D column at rest (tests/tests/pfem_3d.rs) settled to four times its
//! closed-form settlement over 40 remeshes; with the old cells it keeps every cell from the
//! ninth remesh on and stays at rest.
//!
//! **Spacing control** (`insertion`): before the tetrahedralisation every edge of the current
//! mesh longer than `insert_factor·h` (default 2) is split into equal parts of at most that
//! length. The current mesh's edges lie in the current domain, so the new particles fill the
//! gaps a spreading flow opens without moving the boundary; the alpha shape of the old particles
//! alone drops every tetrahedron the step stretched past `R = α h` (an edge of `2α h` suffices).
//! They are merged like the others (`merge_factor·h`), after every old particle, so an inserted
//! particle never removes an old one.
//!
//! **Sets and provenance.** An old particle of a named node or facet set is never merged away; a
//! particle inserted on an edge of a set's surface (a facet of a facet set; a boundary triangle of
//! the node set's nodes) joins the set, and an edge joining two members of a set off its surface
//! is not split; a new boundary triangle belongs to a facet set when its three nodes are nodes of
//! the set (`sets`). Every kept particle is `node_source = Some(old)`; an inserted one is `None`
//! with `node_parents = [(a, 1 − s), (b, s)]`, linear interpolation along its edge `a + s (b − a)`.
//! A new tetrahedron takes its state and block from the old cell containing its centroid, else
//! from the old cell with the nearest centroid.
//!
//! **Not done**: removal of particles where the flow compresses them (only the merging below
//! `merge_factor·h`), free-surface refinement and coarsening beyond the insertion and the
//! merging, adaptive spacing, and a local retriangulation of interior slivers that keeps every
//! particle (the repair removes one). The insertion cut the 3D dam break's volume loss from 16 %
//! to 1.9 % by `T = 3.2` under the alpha shape alone (tests/tests/dam_break_3d.rs).

mod alpha_shape;
mod assemble;
mod delaunay;
mod flips;
mod floor;
mod geometry;
mod grid;
mod insertion;
mod locate;
mod merge;
pub mod pfem_3d;
mod repair;
mod reuse;
mod sets;
pub mod settings;
mod slivers;
mod tet_mesh;

use strata::plugin::{Factory, Registry};

/// Registers the remesher `pfem_3d`.
pub fn register(registry: &mut Registry) {
    registry.register(
        "pfem_3d",
        "PFEM remeshing in 3D (numerics §10): exact Delaunay tetrahedralisation of the particles \
         (axiolid-tetrahedralize), the alpha shape (tetrahedra with circumradius < alpha·h) and the current \
         domain as the new domain; particles inserted on the current mesh's edges longer than insert_factor·h; \
         particles closer than merge_factor·h merged; every tetrahedron above quality_floor and min_dihedral \
         (slivers flipped by edge and face removal, boundary slivers peeled, interior ones repaired by removing \
         a free particle, the rest removed; the volume change is reported). Due every `every` steps or when the smallest cell quality drops below `min_quality`.",
        settings::params(),
        Factory::Remesher(Box::new(|p| Ok(Box::new(pfem_3d::Pfem3d::new(settings::Pfem3dSettings::from_params(p)?)?)))),
    );
}
