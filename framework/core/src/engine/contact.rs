//! Non-penetration of rigid obstacles (print bed, nozzle walls, inclined planes, cylinders): the
//! contact set is detected once per step and held by constraints of the step; a converged step in
//! which a free node went through an obstacle is solved again with that node added.
//!
//! A node `x_n` is in contact with obstacle `B(t)` (its [`Shape`](crate::model::Shape) translated
//! by its motion) when its predicted position `x_n + Δt v_n`, or `x_n` itself, lies in
//! `B(t_{n+1})` grown by the touch tolerance, or when it was in contact at the last step and the
//! obstacle still pushes it (the normal reaction `λ = R·n ≥ 0`, `n` the outward normal of the
//! face). The face is the one of least penetration depth at the predicted position (kept from the
//! last step for a node already in contact; for a node predicted to leave the obstacle away from
//! that face, another face it touches now that it leaves less, [`contact_face`]: a node at the lip
//! of a nozzle's bore keeps to the mantle it slides on instead of the end face it leaves through);
//! the contact holds the node on the face's tangent plane at its predicted
//! position, `n·(x_{n+1} − p − o(t)) = 0` (`p` the projection in the obstacle's frame, `o(t)` its
//! translation): exact on plane faces; on a curved face of radius `R` a node sliding by `s` in a
//! step ends `s²/(2R)` off the surface, and the plane is taken again at the next step.
//!
//! How the contacts hold a node (engine/contact_holds.rs), with `g = n·(p + o(t) − x_n)` the
//! normal gap of each:
//! - a sticking contact holds every component, `Δx = Δo + n (g − n·Δo)` (the node moves with the
//!   obstacle and onto the plane), as Dirichlet conditions;
//! - the frictionless contacts of a node are the planes `n_i·Δx = g_i`, solved for as many of
//!   its components as there are planes: a face normal to an axis (`n = ±e_k`: boxes,
//!   axis-aligned planes) prescribes that component, `Δx_k = g/n_k`, exactly; an inclined or
//!   curved face makes an affine row on the free components (`Δx_k = g/n_k − Σ_{j≠k} (n_j/n_k)
//!   Δx_j` for a single plane), condensed like a tie (engine/condensation.rs; its constant enters
//!   as a prescribed increment of the first Newton correction); the reactions are `λ_i n_i`
//!   from the node's contact force `F = Σ λ_i n_i`, whose tied components are their residuals
//!   before condensation.

use super::contact_holds::{NodeHold, hold_on_planes, normal_combination, normal_reactions};
use super::simulation::Simulation;
use crate::model::{ContactKind, RigidObstacle, Shape};
use crate::plugin::tying::TiedDof;
use nalgebra::Vector3;
use std::collections::BTreeMap;

/// Contact with the rigid obstacles: the contact set of the current step and what the last
/// accepted step measured.
#[derive(Debug, Clone, Default)]
pub(crate) struct ContactState {
    /// Nodes in contact in the current step.
    pub nodes: Vec<Contact>,
    /// Nodes released from contact at the last accepted step.
    pub released: Vec<usize>,
    /// Force of every obstacle on the material at the last accepted step.
    pub forces: Vec<Vector3<f64>>,
    /// Contact nodes of every obstacle at the last accepted step.
    pub counts: Vec<usize>,
}

impl ContactState {
    /// No contact, with `obstacles` obstacles.
    pub fn new(obstacles: usize) -> Self {
        Self {
            nodes: Vec::new(),
            released: Vec::new(),
            forces: vec![Vector3::zeros(); obstacles],
            counts: vec![0; obstacles],
        }
    }
}

/// A node in contact with a face of an obstacle, held on the face's tangent plane of the step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Node.
    pub node: usize,
    /// Obstacle (index into the model's obstacles).
    pub obstacle: usize,
    /// Face of the obstacle's shape (numbered as in [`Shape`]).
    pub face: usize,
    /// Outward unit normal `n` of the face's plane of the step.
    pub normal: Vector3<f64>,
    /// A point `p` of that plane in the obstacle's frame at `t = 0`, m.
    pub point: Vector3<f64>,
}

/// What the contact set prescribes over one attempt.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct ContactIncrements {
    /// `(dof, increment)` of every Dirichlet contact dof.
    pub dofs: Vec<(usize, f64)>,
    /// `(dof, g/n_k)`: the constant of every tied contact row.
    pub offsets: Vec<(usize, f64)>,
}

/// Relative touch tolerance: a node within `TOUCH · length` of a face counts as touching it
/// (round-off of positions that were placed exactly on the face).
const TOUCH: f64 = 1e-9;

/// Penetration tolerance relative to the mean cell size: deeper free nodes after a converged step
/// trigger another pass (`1e-3 h`: far below the discretisation error, far above round-off).
const PENETRATION: f64 = 1e-3;

/// Most passes of one step (detection + re-solves with added contacts).
pub(crate) const MAX_CONTACT_PASSES: usize = 5;

/// Translation of obstacle `o` at time `t` (the start of a step).
fn offset_at(o: &RigidObstacle, t: f64) -> Result<Vector3<f64>, String> {
    o.offset(t).map_err(|e| format!("motion of obstacle `{}`: {e}", o.name))
}

/// Translation of obstacle `o` at the end `t` of an attempt: the limit from before `t`, so that a
/// nozzle's jump to a new layer at `t` falls between two steps (the run lands a step on it).
fn offset_before(o: &RigidObstacle, t: f64) -> Result<Vector3<f64>, String> {
    o.offset_before(t).map_err(|e| format!("motion of obstacle `{}`: {e}", o.name))
}

/// The face a node that is in `shape` now (`now`, or predicted at `ahead`) is held on: the face of
/// least depth at `ahead`, unless the node is predicted to leave the shape moving away from that
/// face (`n·(ahead − now) > 0`) while it touches another face now (depth ≤ `touch`) that it moves
/// away from less: then that one. A node at the lip of a nozzle's bore, moving down and out
/// through the open end, touches the mantle and the end face; the end face is the one of least
/// depth below the outlet, but it only slides along the mantle (holding it on the end face's plane
/// would hold it back for a step).
fn contact_face(shape: &Shape, now: &Vector3<f64>, ahead: &Vector3<f64>, dim: usize, touch: f64) -> usize {
    let nearest = shape.nearest_face(ahead, dim).face;
    if shape.contains(ahead, dim, touch) {
        return nearest;
    }
    let separation = |face: usize| shape.plane(face, now).normal.dot(&(ahead - now));
    let leaving_nearest = separation(nearest);
    shape
        .faces(dim)
        .into_iter()
        .filter(|&f| f != nearest && shape.depth(f, now) <= touch)
        .map(|f| (f, separation(f)))
        .filter(|&(_, rate)| rate < leaving_nearest)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map_or(nearest, |(f, _)| f)
}

/// A contact of `node` with face `face` of obstacle `obstacle`, on the face's plane at `x`
/// (obstacle frame).
pub(crate) fn contact_on(shape: &Shape, node: usize, obstacle: usize, face: usize, x: &Vector3<f64>) -> Contact {
    let plane = shape.plane(face, x);
    Contact { node, obstacle, face, normal: plane.normal, point: plane.point }
}

impl Simulation {
    /// The obstacles' translations at the start `t` of a step.
    pub(super) fn offsets_at(&self, t: f64) -> Result<Vec<Vector3<f64>>, String> {
        self.model.process.obstacles.iter().map(|o| offset_at(o, t)).collect()
    }

    /// The obstacles' translations at the end `t` of an attempt.
    fn offsets_before(&self, t: f64) -> Result<Vec<Vector3<f64>>, String> {
        self.model.process.obstacles.iter().map(|o| offset_before(o, t)).collect()
    }

    /// Detects the contact set for a step of nominal size `dt` (see the module). Nodes of no cell
    /// and the inlet row are skipped; a component that also has a model Dirichlet condition keeps
    /// the model's value (it is written last in the predictor).
    pub(crate) fn detect_contacts(&mut self, dt: f64) -> Result<(), String> {
        let obstacles = &self.model.process.obstacles;
        if obstacles.is_empty() {
            return Ok(());
        }
        let dim = self.dim();
        let touch = TOUCH * self.scales.length;
        let offsets = self.offsets_before(self.time + dt)?;
        let used = self.used_nodes();
        let predicted = |node: usize| {
            let mut x = self.model.mesh.nodes[node];
            for k in 0..dim {
                x[k] += dt * self.velocity[node * dim + k];
            }
            x
        };
        // A kept contact ends where the node has slid off its face (past the face's edges); it
        // takes the face's plane at its predicted position.
        let mut contacts: Vec<Contact> = std::mem::take(&mut self.contact.nodes)
            .into_iter()
            .filter(|c| c.node < used.len() && used[c.node])
            .filter_map(|c| {
                let shape = &obstacles[c.obstacle].shape;
                let x = predicted(c.node) - offsets[c.obstacle];
                shape.on_face(c.face, &x, dim, touch).then(|| contact_on(shape, c.node, c.obstacle, c.face, &x))
            })
            .collect();
        // One contact per node and obstacle (a node in a corner may touch several obstacles; a
        // face implied by the others adds no condition, engine/contact_holds.rs).
        let n_nodes = self.model.mesh.n_nodes();
        let mut touching = vec![Vec::new(); n_nodes];
        contacts.iter().for_each(|c| touching[c.node].push(c.obstacle));
        let inlet = self.inlet_nodes();
        let mut released = vec![false; n_nodes];
        self.contact.released.iter().filter(|&&n| n < n_nodes).for_each(|&n| released[n] = true);
        for (node, x) in self.model.mesh.nodes.iter().enumerate() {
            if !used[node] || inlet.contains(&node) {
                continue;
            }
            // A node just released touches the face it left: it comes back only by going through.
            let reach = if released[node] { -touch } else { touch };
            for (o, obstacle) in obstacles.iter().enumerate() {
                if touching[node].contains(&o) {
                    continue;
                }
                let shape = &obstacle.shape;
                let (ahead, now) = (predicted(node) - offsets[o], x - offsets[o]);
                if shape.contains(&ahead, dim, reach) || shape.contains(&now, dim, reach) {
                    let face = contact_face(shape, &now, &ahead, dim, reach);
                    contacts.push(contact_on(shape, node, o, face, &ahead));
                }
            }
        }
        self.contact.nodes = contacts;
        Ok(())
    }

    /// After a converged attempt ending at `t`: adds every free node that went deeper than the
    /// penetration tolerance into an obstacle to the contact set; returns how many were added.
    pub(crate) fn add_penetrating_contacts(&mut self, t: f64) -> Result<usize, String> {
        let obstacles = &self.model.process.obstacles;
        if obstacles.is_empty() {
            return Ok(0);
        }
        let dim = self.dim();
        let per = dim + 1;
        let offsets = self.offsets_before(t)?;
        let tolerance = self.penetration_tolerance();
        let n_nodes = self.model.mesh.n_nodes();
        let mut touching = vec![Vec::new(); n_nodes];
        for c in &self.contact.nodes {
            touching[c.node].push(c.obstacle);
        }
        let used = self.used_nodes();
        let mut added = Vec::new();
        for node in (0..n_nodes).filter(|&n| used[n]) {
            let start = self.model.mesh.nodes[node];
            let mut x = start;
            for k in 0..dim {
                x[k] += self.attempt.unknowns[node * per + k];
            }
            for (o, obstacle) in obstacles.iter().enumerate() {
                if touching[node].contains(&o) {
                    continue;
                }
                let shape = &obstacle.shape;
                let (end, begin) = (x - offsets[o], start - offsets[o]);
                let hit = shape.nearest_face(&end, dim);
                if hit.depth <= tolerance {
                    continue;
                }
                // The face it went through: the shallowest one at its start if it started inside.
                let face =
                    if shape.contains(&begin, dim, 0.0) { shape.nearest_face(&begin, dim).face } else { hit.face };
                added.push(contact_on(shape, node, o, face, &end));
            }
        }
        let count = added.len();
        self.contact.nodes.extend(added);
        Ok(count)
    }

    /// The contacts of every node in contact (`node → indices into the contact set`).
    fn contacts_by_node(&self) -> BTreeMap<usize, Vec<usize>> {
        let mut by_node: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
        self.contact.nodes.iter().enumerate().for_each(|(i, c)| by_node.entry(c.node).or_default().push(i));
        by_node
    }

    /// The sticking contact of a node's contacts, if any (it holds the node alone).
    fn sticking_of(&self, contacts: &[usize]) -> Option<usize> {
        let obstacles = &self.model.process.obstacles;
        contacts.iter().copied().find(|&i| obstacles[self.contact.nodes[i].obstacle].contact == ContactKind::Sticking)
    }

    /// How the contacts hold every node in contact over the attempt ending at `t` (module docs):
    /// `(node, its contacts, hold)`. With `t = None` the structure only (gaps and motion zero:
    /// which components are prescribed or tied, and the rows' weights).
    fn node_holds(&self, t: Option<f64>) -> Result<Vec<(usize, Vec<usize>, NodeHold)>, String> {
        let dim = self.dim();
        let per = dim + 1;
        let obstacles = &self.model.process.obstacles;
        let (now, start): (Vec<Vector3<f64>>, Vec<Vector3<f64>>) = match t {
            Some(t) => {
                (self.offsets_before(t)?, obstacles.iter().map(|o| offset_at(o, self.time)).collect::<Result<_, _>>()?)
            }
            None => (vec![Vector3::zeros(); obstacles.len()], vec![Vector3::zeros(); obstacles.len()]),
        };
        let gap = |c: &Contact| match t {
            Some(_) => c.normal.dot(&(c.point + now[c.obstacle] - self.model.mesh.nodes[c.node])),
            None => 0.0,
        };
        let mut fixed = vec![false; self.model.mesh.n_nodes() * per];
        for d in &self.model.dirichlet {
            d.nodes.iter().for_each(|&n| fixed[n * per + d.component] = true);
        }
        let mut out = Vec::new();
        for (node, contacts) in self.contacts_by_node() {
            let hold = match self.sticking_of(&contacts) {
                Some(i) => {
                    let c = &self.contact.nodes[i];
                    let moved = now[c.obstacle] - start[c.obstacle];
                    let increment = moved + c.normal * (gap(c) - c.normal.dot(&moved));
                    let mut used = vec![false; contacts.len()];
                    used[contacts.iter().position(|&j| j == i).expect("among them")] = true;
                    NodeHold { prescribed: (0..dim).map(|k| (k, increment[k])).collect(), tied: Vec::new(), used }
                }
                None => {
                    let normals: Vec<_> = contacts.iter().map(|&i| self.contact.nodes[i].normal).collect();
                    let gaps: Vec<_> = contacts.iter().map(|&i| gap(&self.contact.nodes[i])).collect();
                    hold_on_planes(&normals, &gaps, dim, &fixed[node * per..node * per + dim])
                }
            };
            out.push((node, contacts, hold));
        }
        Ok(out)
    }

    /// The dofs the contact set prescribes (Dirichlet conditions of the step).
    pub(crate) fn contact_dofs(&self) -> Vec<usize> {
        let per = self.dim() + 1;
        let holds = self.node_holds(None).expect("the structure of the holds needs no motion");
        holds.iter().flat_map(|(node, _, h)| h.prescribed.iter().map(move |(k, _)| node * per + k)).collect()
    }

    /// The affine rows of the contacts, `Δx_k = Σ w Δx_m` (their constants are
    /// [`ContactIncrements::offsets`]), sorted by dof.
    pub(crate) fn contact_ties(&self) -> Vec<TiedDof> {
        let per = self.dim() + 1;
        let holds = self.node_holds(None).expect("the structure of the holds needs no motion");
        let mut rows: Vec<TiedDof> = holds
            .iter()
            .flat_map(|(node, _, h)| {
                h.tied.iter().map(move |t| TiedDof {
                    dof: node * per + t.component,
                    masters: t.masters.iter().map(|(m, w)| (node * per + m, *w)).collect(),
                })
            })
            .collect();
        rows.sort_unstable_by_key(|t| t.dof);
        rows
    }

    /// What the contact set prescribes over the attempt from `t_n` to `t` (module docs): the
    /// increment of every Dirichlet contact dof and the constant of every tied row. Each
    /// obstacle's motion is evaluated once at `t_n` and once at `t` (a scripted path costs two
    /// calls per attempt, not two per dof).
    pub(crate) fn contact_increments(&self, t: f64) -> Result<ContactIncrements, String> {
        let mut out = ContactIncrements::default();
        if self.contact.nodes.is_empty() {
            return Ok(out);
        }
        let per = self.dim() + 1;
        for (node, _, hold) in self.node_holds(Some(t))? {
            out.dofs.extend(hold.prescribed.iter().map(|(k, v)| (node * per + k, *v)));
            out.offsets.extend(hold.tied.iter().map(|t| (node * per + t.component, t.constant)));
        }
        Ok(out)
    }

    /// The force the contacts exert on `node` at the last converged iterate, `F`: the support
    /// reaction at a prescribed component, the residual before condensation at a tied one, and
    /// at a master `m` of the node's rows `−Σ_t w_tm R_t` (its condensed residual is zero).
    fn contact_force(&self, node: usize, hold: &NodeHold) -> Vector3<f64> {
        let per = self.dim() + 1;
        let mut force = Vector3::zeros();
        for (k, _) in &hold.prescribed {
            force[*k] = self.reactions.supports.get(node * per + k).copied().unwrap_or(0.0);
        }
        for t in &hold.tied {
            let r = self.reactions.tied_residual(node * per + t.component);
            force[t.component] = r;
            for (m, w) in &t.masters {
                force[*m] -= w * r;
            }
        }
        force
    }

    /// After an accepted step of size `h`: gives every node in contact the obstacles' velocity
    /// over the step and zero acceleration (every component of a sticking contact; along the
    /// normals of frictionless ones, `v ← v + Nᵀ (N Nᵀ)⁻¹ (N v_o − N v)`, `a ← a − Nᵀ (N Nᵀ)⁻¹ N a`),
    /// records the force every obstacle exerts on the material and its number of contact nodes,
    /// then releases the contacts the obstacle no longer pushes (`λ < 0`: the material pulls away;
    /// never on a `symmetry` face, which is bilateral).
    ///
    /// The kinematics: the integrator's correction of a prescribed dof is the Newmark update of
    /// its increment, which for a node held still (`Δu = 0`) is `v_{n+1} = (1 − γ/β) v_n + …`,
    /// about `−v_n` for α-Bossak: a particle stuck to the bed would ring with its impact
    /// velocity, and leave with it when released. A node on a rigid face moves with the face.
    /// `start` is the step's start time `t_n` as it was (not `t_{n+1} − h`, which round-off may put
    /// before a jump of the nozzle to a new layer at `t_n`: the walls would then seem to have
    /// moved the whole jump in one step).
    pub(crate) fn settle_contacts(&mut self, start: f64, h: f64) -> Result<(), String> {
        let n = self.model.process.obstacles.len();
        if n == 0 {
            return Ok(());
        }
        let dim = self.dim();
        let velocity: Vec<Vector3<f64>> = self
            .model
            .process
            .obstacles
            .iter()
            .map(|o| Ok((offset_before(o, self.time)? - offset_at(o, start)?) / h))
            .collect::<Result<_, String>>()?;
        let mut forces = vec![Vector3::zeros(); n];
        let mut counts = vec![0; n];
        let mut pulled = vec![false; self.contact.nodes.len()];
        for (node, contacts, hold) in self.node_holds(None)? {
            let force = self.contact_force(node, &hold);
            let at = node * dim;
            if let Some(i) = self.sticking_of(&contacts) {
                let c = self.contact.nodes[i];
                for k in 0..dim {
                    self.velocity[at + k] = velocity[c.obstacle][k];
                    self.acceleration[at + k] = 0.0;
                }
                forces[c.obstacle] += force;
                pulled[i] = force.dot(&c.normal) < 0.0;
            } else {
                let used: Vec<usize> = contacts.iter().zip(&hold.used).filter(|(_, u)| **u).map(|(i, _)| *i).collect();
                let normals: Vec<Vector3<f64>> = used.iter().map(|&i| self.contact.nodes[i].normal).collect();
                let v: Vector3<f64> = Vector3::from_fn(|k, _| if k < dim { self.velocity[at + k] } else { 0.0 });
                let a: Vector3<f64> = Vector3::from_fn(|k, _| if k < dim { self.acceleration[at + k] } else { 0.0 });
                let dv: Vec<f64> = used
                    .iter()
                    .map(|&i| {
                        let c = &self.contact.nodes[i];
                        c.normal.dot(&velocity[c.obstacle]) - c.normal.dot(&v)
                    })
                    .collect();
                let da: Vec<f64> = normals.iter().map(|n| -n.dot(&a)).collect();
                let (v_new, a_new) =
                    (v + normal_combination(&normals, &dv, dim), a + normal_combination(&normals, &da, dim));
                for k in 0..dim {
                    self.velocity[at + k] = v_new[k];
                    self.acceleration[at + k] = a_new[k];
                }
                let lambda = normal_reactions(&normals, &force, dim);
                for (&i, l) in used.iter().zip(&lambda) {
                    let c = &self.contact.nodes[i];
                    forces[c.obstacle] += c.normal * *l;
                    let bilateral = self.model.process.obstacles[c.obstacle].contact == ContactKind::Symmetry;
                    pulled[i] = *l < 0.0 && !bilateral;
                }
            }
            contacts.iter().for_each(|&i| counts[self.contact.nodes[i].obstacle] += 1);
        }
        let (mut kept, mut released) = (Vec::new(), Vec::new());
        for (c, pulled) in std::mem::take(&mut self.contact.nodes).into_iter().zip(pulled) {
            if pulled { released.push(c.node) } else { kept.push(c) }
        }
        self.contact.nodes = kept;
        self.contact.released = released;
        self.contact.forces = forces;
        self.contact.counts = counts;
        Ok(())
    }

    /// Carries the contact set over to a new numbering of the nodes (`new_index[old]`); contacts
    /// of nodes that no longer exist are dropped.
    pub(crate) fn renumber_contacts(&mut self, new_index: &[Option<usize>]) {
        let renumber = |n: usize| new_index.get(n).copied().flatten();
        self.contact.nodes =
            self.contact.nodes.iter().filter_map(|c| renumber(c.node).map(|node| Contact { node, ..*c })).collect();
        self.contact.released = self.contact.released.iter().filter_map(|&n| renumber(n)).collect();
    }

    /// Total force every obstacle exerted on the material at the last accepted step (model order).
    pub fn obstacle_forces(&self) -> &[Vector3<f64>] {
        &self.contact.forces
    }

    /// Number of nodes in contact with every obstacle at the last accepted step (model order).
    pub fn obstacle_contact_counts(&self) -> &[usize] {
        &self.contact.counts
    }

    /// Nodes used by at least one cell.
    pub(crate) fn used_nodes(&self) -> Vec<bool> {
        let mut used = vec![false; self.model.mesh.n_nodes()];
        self.model.mesh.cells.iter().for_each(|&n| used[n] = true);
        used
    }

    /// The depth in an obstacle a node may have after a converged step, `PENETRATION · h`.
    pub(super) fn penetration_tolerance(&self) -> f64 {
        PENETRATION * self.mean_cell_size()
    }

    /// `sqrt(mean cell measure)` (2D) or its cube root (3D): the mean cell size.
    fn mean_cell_size(&self) -> f64 {
        let mesh = &self.model.mesh;
        let n = mesh.n_cells().max(1) as f64;
        (mesh.total_measure(&mesh.nodes).abs() / n).powf(1.0 / mesh.dim as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A nozzle wall: the tube `1 ≤ r ≤ 1.5` on `0 ≤ z ≤ 2` (the bore of radius 1, the outlet face
    /// `z = 0`, faces 0 outer mantle, 1 bore, 2 outlet face, 3 top).
    fn tube() -> Shape {
        Shape::Cylinder {
            base: Vector3::zeros(),
            axis: Vector3::z(),
            length: 2.0,
            inner_radius: 1.0,
            outer_radius: 1.5,
        }
    }

    /// A node on the lip (`r = 1`, `z = 0`: on the bore and the outlet face, as the rim nodes of a
    /// `cylinder` mesh of the material in the nozzle) moving down and out of the nozzle leaves
    /// the tube through the outlet face, the face of least depth at its predicted position; it
    /// slides along the bore, so it is held on the bore (face 1). A node moving down inside the
    /// wall away from the bore leaves through the outlet face and is held on it (face 2); a node
    /// predicted inside the wall is held on the face of least depth there.
    #[test]
    fn a_node_on_the_lip_leaving_the_nozzle_is_held_on_the_bore() {
        let shape = tube();
        let down = Vector3::new(0.0, 0.0, -0.01);
        let lip = Vector3::new(1.0, 0.0, 0.0);
        assert_eq!(shape.nearest_face(&(lip + down), 3).face, 2, "the outlet face is the shallowest below the lip");
        assert_eq!(contact_face(&shape, &lip, &(lip + down), 3, 1e-12), 1);
        let in_wall = Vector3::new(1.25, 0.0, 0.005);
        assert_eq!(contact_face(&shape, &in_wall, &(in_wall + down), 3, 1e-12), 2);
        let entering = Vector3::new(0.995, 0.0, 1.0);
        let ahead = Vector3::new(1.01, 0.0, 1.0);
        assert_eq!(contact_face(&shape, &entering, &ahead, 3, 1e-12), 1);
    }
}
