//! `transmission_matrix`: the seed paper's tying of non-matching meshes (§3.3, numerics §11).
//!
//! Weak continuity on the target surface, `∫_ΓT ψ_a (u_T - u_S) = 0` for every target node `a`,
//! with the source field evaluated at the orthogonal projection `π(x)` of `x ∈ Γ_T` onto `Γ_S`,
//! gives `D u_T = M u_S` and the transmission matrix `T = D^{-1} M`:
//!
//! - `D_aa = Σ_g w_g |f| ψ_a(ξ_g)`, `M_ab = Σ_g w_g |f| ψ_a(ξ_g) N_S,b(π(x_g))`, summed over the
//!   Gauss points `g` of the active target facets `f` whose projection exists (`x_g` lies over
//!   `Γ_S`); the same points enter `D` and `M`, so every row of `T` sums to 1.
//! - `multiplier = "standard"` (the paper): `ψ_a = N_T,a`, so `D` is the lumped (row-summed)
//!   `∫ N_T^T N_T` and `T u_S` at node `a` is the `N_a`-weighted mean of `u_S` over the covered
//!   patch of `a`: a linear field is reproduced where that patch's centroid `∫ N_a x / ∫ N_a` is
//!   `x_a` (interior nodes of uniform meshes), not at the rim of `Γ_T` nor on graded meshes; on
//!   matching meshes `T` is not the identity (`(1/6, 2/3, 1/6)` in 1D).
//! - `multiplier = "dual"`: `ψ_a = (n+1) N_T,a - 1` (`n` nodes per facet) on target facets whose
//!   Gauss points all project, biorthogonal to `N_T` (`∫_f ψ_a N_b = δ_ab ∫_f N_a`), so `D` is
//!   diagonal without lumping and `T` reproduces linear fields exactly (and is the identity on
//!   matching meshes) when the rule integrates quadratics; facets partly over `Γ_S` keep
//!   `ψ_a = N_T,a`, which keeps `D_aa > 0`.
//!
//! A target facet is active when one of its nodes is in contact (see the `tying` module doc); its
//! Gauss points integrate where it faces the source facet they project onto (normals at least 120°
//! apart), so `Γ_T` may be a body's whole boundary (a PFEM layer's `<name>.surface`). A target node
//! is tied when it is itself in contact and `D_aa > 0`; `D_aa` is its lumped area over the tied part of `Γ_T` in both
//! variants (`Σ_a ψ_a = 1`, `∫_f ψ_a = ∫_f N_a`). The integrand `ψ_a N_S,b∘π` is polynomial on a
//! target facet only between the points where source nodes project into it: in 2D each target
//! segment is therefore split there and the rule applied on every piece (segment-based
//! integration, exact for any non-matching pair); in 3D the rule is applied on the whole triangle
//! (exact for nested meshes, approximate otherwise, which is why the target mesh should be as fine
//! as the source mesh or finer; triangle clipping is not built).

use super::quadrature::{QuadraturePoint, facet_rule};
use super::source::{Projection, SourceSurface};
use super::surface::{Surface, check_disjoint};
use super::{TiedNode, constraints, in_contact, merge_weights};
use nalgebra::Vector3;
use strata::mesh::Mesh;
use strata::plugin::tying::LinearConstraints;
use strata::plugin::{Params, Tying};

/// Entries of `T` below this magnitude are round-off (e.g. the cancellations of the dual `ψ` on
/// matching meshes, ~1e-17) and dropped, so that they add no coupling to `T̂ᵀ K T̂`; a row then
/// still sums to 1 within a few times this.
const NEGLIGIBLE: f64 = 1e-14;

/// A target facet and a source facet face each other (and the target's Gauss points project
/// onto the source) when their outward normals make an angle of at least 120°: `n_T·n_S ≤ −0.5`.
/// Interface facets of layers are within a few degrees of opposite; a layer's side standing on the
/// layer below is at 90° and is not interface. The margin leaves curved and wavy interfaces
/// (a bulging substrate, a remeshed surface with kinks of a few tens of degrees) tied.
const FACING_COSINE: f64 = 0.5;

/// The test functions of the weak continuity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Multiplier {
    /// `ψ_a = N_T,a`, `D` lumped (the seed paper).
    Standard,
    /// `ψ_a = (n+1) N_T,a - 1` on fully covered facets (biorthogonal).
    Dual,
}

/// The `transmission_matrix` tying of one (target, source) pair of facet sets.
#[derive(Debug, Clone, PartialEq)]
pub struct TransmissionMatrix {
    /// Facet set of the target surface (its nodes are tied).
    pub target: String,
    /// Facet set of the source surface (the masters).
    pub source: String,
    /// Gauss points per target facet; 0: 2 on segments, 3 on triangles.
    pub gauss_points: usize,
    /// Contact tolerance relative to the target facet size.
    pub penetration_tolerance: f64,
    /// Whether the pressure dof is tied as well.
    pub tie_pressure: bool,
    /// Test functions.
    pub multiplier: Multiplier,
}

impl TransmissionMatrix {
    /// From validated parameters (`gauss_points` must be an integer).
    pub fn from_params(p: &Params) -> Result<Self, String> {
        let (target, source) = super::pair(p)?;
        let gauss_points = p.number("gauss_points");
        if gauss_points.fract() != 0.0 {
            return Err(format!("`gauss_points` = {gauss_points} must be an integer"));
        }
        Ok(Self {
            target,
            source,
            gauss_points: gauss_points as usize,
            penetration_tolerance: p.number("penetration_tolerance"),
            tie_pressure: p.word("tie_pressure") == "yes",
            multiplier: if p.word("multiplier") == "dual" { Multiplier::Dual } else { Multiplier::Standard },
        })
    }

    /// The tied target nodes with their rows of `T` (see the module doc).
    fn tied_nodes(&self, mesh: &Mesh) -> Result<Vec<TiedNode>, String> {
        let target = Surface::from_set(mesh, "target", &self.target)?;
        let source = Surface::from_set(mesh, "source", &self.source)?;
        check_disjoint(mesh, (&self.target, &target), (&self.source, &source))?;
        let n = target.nodes_per_facet;
        let points = if self.gauss_points == 0 { n } else { self.gauss_points };
        let rule = facet_rule(n, points)?;
        let data = target.node_data();
        let x = &mesh.nodes;
        let source_nodes = source.nodes();
        let mut source = SourceSurface::new(source, x);
        let contact: Vec<Option<Projection>> =
            data.nodes.iter().zip(&data.size).map(|(&a, &h)| source.project(&x[a], h)).collect();
        let mut d = vec![0.0; data.nodes.len()];
        let mut m: Vec<Vec<(usize, f64)>> = vec![Vec::new(); data.nodes.len()];
        for f in 0..target.facets.len() {
            let (facet, h) = (target.facet(f), target.size[f]);
            let position: Vec<usize> = facet.iter().map(|&a| data.position(a).expect("a target node")).collect();
            let active =
                position.iter().any(|&i| contact[i].is_some_and(|p| in_contact(&p, self.penetration_tolerance, h)));
            if !active {
                continue;
            }
            // 2D: the facet split at the source nodes seen from it, so the rule integrates the
            // piecewise-polynomial integrand exactly; 3D: the facet's rule.
            let points = if n == 2 { segment_rule(&rule, x, facet, &source_nodes, h) } else { rule.clone() };
            // π(x_g) for every Gauss point, within twice the facet size (the facet's active node is
            // within h of Γ_S, its Gauss points within 2h), where the target facet faces the
            // source facet: the side of a layer standing on the one below (the whole boundary
            // being the target) meets the surface at a right angle and is not interface.
            let normal = target.normal[f];
            let projected: Vec<Option<Projection>> = points
                .iter()
                .map(|(l, _)| {
                    let xg: Vector3<f64> = (0..n).map(|i| x[facet[i]] * l[i]).sum();
                    source
                        .project(&xg, 2.0 * h)
                        .filter(|p| p.orthogonal && normal.dot(&source.surface().normal[p.facet]) <= -FACING_COSINE)
                })
                .collect();
            let dual = self.multiplier == Multiplier::Dual && projected.iter().all(Option::is_some);
            for ((l, w), p) in points.iter().zip(&projected) {
                let Some(p) = p else { continue };
                for (i, &pos) in position.iter().enumerate() {
                    let psi = if dual { (n + 1) as f64 * l[i] - 1.0 } else { l[i] };
                    let wa = w * target.measure[f] * psi;
                    d[pos] += wa;
                    m[pos].extend((0..n).map(|j| (p.nodes[j], wa * p.shape[j])));
                }
            }
        }
        Ok((0..data.nodes.len())
            // A node is tied only where it is itself in contact: a node of an active facet that
            // stands off the surface (the top of a layer's side) would otherwise be held by the
            // sliver of its facet's rule that lies on Γ_S (a weight D_aa of 1e-5 h, and a traction
            // of MPa from R_a / D_aa).
            .filter(|&i| {
                d[i] > 0.0 && contact[i].is_some_and(|p| in_contact(&p, self.penetration_tolerance, data.size[i]))
            })
            .map(|i| TiedNode {
                node: data.nodes[i],
                weight: d[i],
                normal: data.normal[i],
                masters: merge_weights(std::mem::take(&mut m[i]))
                    .into_iter()
                    .map(|(b, w)| (b, w / d[i]))
                    .filter(|w| w.1.abs() > NEGLIGIBLE)
                    .collect(),
            })
            .collect())
    }
}

impl Tying for TransmissionMatrix {
    fn name(&self) -> &str {
        "transmission_matrix"
    }

    /// `T̂` rows `u_{a,c} = Σ_b T_ab u_{b,c}` for the displacement components `c < dim` (and the
    /// pressure `c = dim` with `tie_pressure`) of every tied target node.
    fn build(&mut self, mesh: &Mesh, dofs_per_node: usize) -> Result<LinearConstraints, String> {
        let components = mesh.dim + usize::from(self.tie_pressure);
        constraints(self.tied_nodes(mesh)?, dofs_per_node, components)
    }
}

/// The Gauss rule `rule` (on `[0, 1]`, `λ = (1 - t, t)`, weights summing to 1) repeated on the
/// pieces of the target segment `facet` between the orthogonal projections onto it of the source
/// nodes lying within `2h` of it: `N_S∘π` has its kinks there, so each piece integrates a
/// polynomial and the rule is exact (segment-based mortar integration; for parallel interfaces the
/// projection onto the target is the inverse of `π`).
fn segment_rule(
    rule: &[QuadraturePoint],
    x: &[Vector3<f64>],
    facet: &[usize],
    source_nodes: &[usize],
    h: f64,
) -> Vec<QuadraturePoint> {
    let (x0, x1) = (x[facet[0]], x[facet[1]]);
    let e = x1 - x0;
    let length2 = e.norm_squared();
    // Breakpoints closer than this to an end or to each other add nothing but round-off.
    let eps = 1e-12;
    let mut cuts: Vec<f64> = source_nodes
        .iter()
        .filter_map(|&b| {
            let t = (x[b] - x0).dot(&e) / length2;
            let distance = (x[b] - (x0 + e * t)).norm();
            (t > eps && t < 1.0 - eps && distance <= 2.0 * h).then_some(t)
        })
        .collect();
    cuts.push(0.0);
    cuts.push(1.0);
    cuts.sort_by(f64::total_cmp);
    cuts.dedup_by(|a, b| (*a - *b).abs() <= eps);
    cuts.windows(2)
        .flat_map(|piece| {
            let (a, b) = (piece[0], piece[1]);
            rule.iter().map(move |(l, w)| {
                let t = a + (b - a) * l[1];
                ([1.0 - t, t, 0.0], w * (b - a))
            })
        })
        .collect()
}
