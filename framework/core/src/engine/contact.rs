//! Non-penetration of rigid obstacles (print bed, nozzle walls): the contact set is detected
//! once per step and enforced as Dirichlet conditions of the step; a converged step in which a
//! free node went through an obstacle is solved again with that node added.
//!
//! A node `x_n` is in contact with obstacle `B(t)` (an axis-aligned box) when its predicted
//! position `x_n + Δt v_n`, or `x_n` itself, lies in `B(t_{n+1})` grown by the touch tolerance,
//! or when it was in contact at the last step and the obstacle still pushes it (the normal
//! reaction `R·n_B ≥ 0`, `n_B` the outward normal of the face). The face is the one of least
//! penetration depth (kept from the last step for a node already in contact). Frictionless
//! contact prescribes the normal position `x_k(t) = f_k(t)` of the face; sticking contact also
//! carries the node with the obstacle, `Δx_j = Δo_j(t)` for the tangential components.

use super::simulation::Simulation;
use crate::model::{ContactKind, RigidObstacle};
use nalgebra::Vector3;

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

/// A node in contact with a face of an obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Contact {
    /// Node.
    pub node: usize,
    /// Obstacle (index into the model's obstacles).
    pub obstacle: usize,
    /// Axis of the face normal.
    pub axis: usize,
    /// `true` for the upper face (`x_axis = upper`, outward normal `+e_axis`).
    pub upper: bool,
}

impl Contact {
    /// Outward normal sign of the face along its axis.
    fn sign(&self) -> f64 {
        if self.upper { 1.0 } else { -1.0 }
    }
}

/// Relative touch tolerance: a node within `TOUCH · length` of a face counts as touching it
/// (round-off of positions that were placed exactly on the face).
const TOUCH: f64 = 1e-9;

/// Penetration tolerance relative to the mean cell size: deeper free nodes after a converged step
/// trigger another pass (`1e-3 h`: far below the discretisation error, far above round-off).
const PENETRATION: f64 = 1e-3;

/// Most passes of one step (detection + re-solves with added contacts).
pub(crate) const MAX_CONTACT_PASSES: usize = 5;

/// Box of obstacle `o` at time `t` (the start of a step).
fn box_at(o: &RigidObstacle, t: f64) -> Result<(Vector3<f64>, Vector3<f64>), String> {
    let d = o.offset(t).map_err(|e| format!("motion of obstacle `{}`: {e}", o.name))?;
    Ok((o.lower + d, o.upper + d))
}

/// Box of obstacle `o` at the end `t` of an attempt: the limit from before `t`, so that a nozzle's
/// jump to a new layer at `t` falls between two steps (the run lands a step on it).
fn box_before(o: &RigidObstacle, t: f64) -> Result<(Vector3<f64>, Vector3<f64>), String> {
    let d = o.offset_before(t).map_err(|e| format!("motion of obstacle `{}`: {e}", o.name))?;
    Ok((o.lower + d, o.upper + d))
}

/// Depth of `x` below the faces of `[lo, hi]` (first `dim` axes): `(depth, axis, upper)` of the
/// shallowest face, negative when `x` is outside along that axis.
fn shallowest_face(x: &Vector3<f64>, lo: &Vector3<f64>, hi: &Vector3<f64>, dim: usize) -> (f64, usize, bool) {
    let mut best = (f64::INFINITY, 0, false);
    for k in 0..dim {
        for (depth, upper) in [(hi[k] - x[k], true), (x[k] - lo[k], false)] {
            if depth < best.0 {
                best = (depth, k, upper);
            }
        }
    }
    best
}

/// Whether `x` lies in `[lo, hi]` grown by `tol` (first `dim` axes).
fn inside(x: &Vector3<f64>, lo: &Vector3<f64>, hi: &Vector3<f64>, dim: usize, tol: f64) -> bool {
    (0..dim).all(|k| x[k] >= lo[k] - tol && x[k] <= hi[k] + tol)
}

impl Simulation {
    /// Detects the contact set for a step of nominal size `dt` (see the module). Nodes of no cell
    /// and the inlet row are skipped; a component that also has a model Dirichlet condition keeps
    /// the model's value (it is written last in the predictor).
    pub(crate) fn detect_contacts(&mut self, dt: f64) -> Result<(), String> {
        let obstacles = &self.model.process.obstacles;
        if obstacles.is_empty() {
            return Ok(());
        }
        let dim = self.dim();
        let t = self.time + dt;
        let touch = TOUCH * self.scales.length;
        let boxes: Vec<_> = obstacles.iter().map(|o| box_before(o, t)).collect::<Result<_, _>>()?;
        let used = self.used_nodes();
        let mut contacts: Vec<Contact> = std::mem::take(&mut self.contact.nodes);
        // A kept contact ends where the node has slid off its face (past the face's edges).
        let on_face = |c: &Contact| {
            let (lo, hi) = &boxes[c.obstacle];
            let x = self.model.mesh.nodes[c.node];
            (0..dim).filter(|&k| k != c.axis).all(|k| {
                let predicted = x[k] + dt * self.velocity[c.node * dim + k];
                predicted >= lo[k] - touch && predicted <= hi[k] + touch
            })
        };
        contacts.retain(|c| c.node < used.len() && used[c.node] && on_face(c));
        // One contact per node and face axis (a node in a corner may touch two obstacles).
        let n_nodes = self.model.mesh.n_nodes();
        let mut taken = vec![[false; 3]; n_nodes];
        contacts.retain(|c| !std::mem::replace(&mut taken[c.node][c.axis], true));
        let mut touching = vec![Vec::new(); n_nodes];
        contacts.iter().for_each(|c| touching[c.node].push(c.obstacle));
        let inlet = self.inlet_row();
        let mut released = vec![false; n_nodes];
        self.contact.released.iter().filter(|&&n| n < n_nodes).for_each(|&n| released[n] = true);
        for (node, x) in self.model.mesh.nodes.iter().enumerate() {
            if !used[node] || inlet.contains(&node) {
                continue;
            }
            let mut predicted = *x;
            for k in 0..dim {
                predicted[k] += dt * self.velocity[node * dim + k];
            }
            // A node just released touches the face it left: it comes back only by going through.
            let reach = if released[node] { -touch } else { touch };
            for (o, (lo, hi)) in boxes.iter().enumerate() {
                if touching[node].contains(&o) {
                    continue;
                }
                if inside(&predicted, lo, hi, dim, reach) || inside(x, lo, hi, dim, reach) {
                    let (_, axis, upper) = shallowest_face(&predicted, lo, hi, dim);
                    if !std::mem::replace(&mut taken[node][axis], true) {
                        contacts.push(Contact { node, obstacle: o, axis, upper });
                    }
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
        let boxes: Vec<_> = obstacles.iter().map(|o| box_before(o, t)).collect::<Result<_, _>>()?;
        let tolerance = PENETRATION * self.mean_cell_size();
        let n_nodes = self.model.mesh.n_nodes();
        let mut taken = vec![[false; 3]; n_nodes];
        let mut touching = vec![Vec::new(); n_nodes];
        for c in &self.contact.nodes {
            taken[c.node][c.axis] = true;
            touching[c.node].push(c.obstacle);
        }
        let used = self.used_nodes();
        let mut added = 0;
        for node in (0..n_nodes).filter(|&n| used[n]) {
            let start = self.model.mesh.nodes[node];
            let mut x = start;
            for k in 0..dim {
                x[k] += self.attempt.unknowns[node * per + k];
            }
            for (o, (lo, hi)) in boxes.iter().enumerate() {
                if touching[node].contains(&o) {
                    continue;
                }
                let (depth, axis, upper) = shallowest_face(&x, lo, hi, dim);
                if depth <= tolerance {
                    continue;
                }
                // The face it went through: the shallowest one at its start if it started inside.
                let (axis, upper) = if inside(&start, lo, hi, dim, 0.0) {
                    let (_, a, u) = shallowest_face(&start, lo, hi, dim);
                    (a, u)
                } else {
                    (axis, upper)
                };
                if !std::mem::replace(&mut taken[node][axis], true) {
                    self.contact.nodes.push(Contact { node, obstacle: o, axis, upper });
                    added += 1;
                }
            }
        }
        Ok(added)
    }

    /// The dofs the contact set prescribes: `(dof, contact)` for the normal component of every
    /// contact and, for sticking contact, the tangential ones.
    pub(crate) fn contact_dofs(&self) -> Vec<(usize, Contact)> {
        let dim = self.dim();
        let per = dim + 1;
        let mut out = Vec::new();
        for c in &self.contact.nodes {
            out.push((c.node * per + c.axis, *c));
            if self.model.process.obstacles[c.obstacle].contact == ContactKind::Sticking {
                out.extend((0..dim).filter(|&k| k != c.axis).map(|k| (c.node * per + k, *c)));
            }
        }
        out
    }

    /// `(dof, increment)` of every contact dof over the attempt from `t_n` to `t`: the normal
    /// component moves the node onto the face, `f_k(t) − x_{n,k}`; a tangential (sticking)
    /// component moves with the obstacle, `o(t) − o(t_n)`. Each obstacle's motion is evaluated
    /// once at `t_n` and once at `t` (a scripted path costs two calls per attempt, not two per dof).
    pub(crate) fn contact_increments(&self, t: f64) -> Result<Vec<(usize, f64)>, String> {
        let obstacles = &self.model.process.obstacles;
        if self.contact.nodes.is_empty() {
            return Ok(Vec::new());
        }
        let now: Vec<_> = obstacles.iter().map(|o| box_before(o, t)).collect::<Result<_, _>>()?;
        let start: Vec<_> = obstacles.iter().map(|o| box_at(o, self.time)).collect::<Result<_, _>>()?;
        let per = self.dim() + 1;
        Ok(self
            .contact_dofs()
            .into_iter()
            .map(|(dof, c)| {
                let k = dof % per;
                let (lo, hi) = &now[c.obstacle];
                let increment = if k == c.axis {
                    (if c.upper { hi[k] } else { lo[k] }) - self.model.mesh.nodes[c.node][k]
                } else {
                    lo[k] - start[c.obstacle].0[k]
                };
                (dof, increment)
            })
            .collect())
    }

    /// After an accepted step of size `h`: gives every contact dof the obstacle's velocity over
    /// the step and zero acceleration, records the force every obstacle exerts on the material
    /// (the reactions of its contact dofs) and its number of contact nodes, then releases the
    /// contacts the obstacle no longer pushes (`R·n_B < 0`: the material pulls away).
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
        let (dim, per) = (self.dim(), self.dim() + 1);
        let velocity: Vec<Vector3<f64>> = self
            .model
            .process
            .obstacles
            .iter()
            .map(|o| Ok((box_before(o, self.time)?.0 - box_at(o, start)?.0) / h))
            .collect::<Result<_, String>>()?;
        for (dof, c) in self.contact_dofs() {
            let k = dof % per;
            self.velocity[c.node * dim + k] = velocity[c.obstacle][k];
            self.acceleration[c.node * dim + k] = 0.0;
        }
        let mut forces = vec![Vector3::zeros(); n];
        let mut counts = vec![0; n];
        for (dof, c) in self.contact_dofs() {
            if let Some(r) = self.reactions.supports.get(dof) {
                forces[c.obstacle][dof % per] += r;
            }
        }
        self.contact.nodes.iter().for_each(|c| counts[c.obstacle] += 1);
        let support = &self.reactions.supports;
        let (kept, released): (Vec<Contact>, Vec<Contact>) = self
            .contact
            .nodes
            .iter()
            .partition(|c| support.get(c.node * per + c.axis).is_none_or(|r| r * c.sign() >= 0.0));
        self.contact.nodes = kept;
        self.contact.released = released.iter().map(|c| c.node).collect();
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

    /// `sqrt(mean cell measure)` (2D) or its cube root (3D): the mean cell size.
    fn mean_cell_size(&self) -> f64 {
        let mesh = &self.model.mesh;
        let n = mesh.n_cells().max(1) as f64;
        (mesh.total_measure(&mesh.nodes).abs() / n).powf(1.0 / mesh.dim as f64)
    }
}
