//! The nodes of the mesh under construction and where they come from: an old node (a particle,
//! kept where it is) or an inserted node interpolated from old nodes with weights that reproduce
//! linear fields (the ends of a boundary edge, or the vertices of the old cell containing it).

use nalgebra::Vector2;

/// Where a node of the new mesh comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum Origin {
    /// The old node (particle) of this index.
    Old(usize),
    /// An inserted node: old nodes and interpolation weights (summing to 1).
    Inserted(Vec<(usize, f64)>),
}

/// The working node list of one remesh: old nodes first (in their order), inserted nodes after.
#[derive(Debug, Clone)]
pub struct Work {
    /// Positions.
    pub x: Vec<Vector2<f64>>,
    /// Provenance.
    pub origin: Vec<Origin>,
    /// Whether the node is still part of the new mesh (removed and dropped nodes are not).
    pub alive: Vec<bool>,
    /// Whether the node is in a named node or facet set (never removed).
    pub protected: Vec<bool>,
    /// Whether the node is a vertex of a boundary edge of the new mesh.
    pub on_boundary: Vec<bool>,
}

impl Work {
    /// The old nodes: `alive` where `in_domain`, protected where `protected`.
    pub fn from_old(x: Vec<Vector2<f64>>, in_domain: Vec<bool>, protected: Vec<bool>) -> Self {
        let n = x.len();
        Self { x, origin: (0..n).map(Origin::Old).collect(), alive: in_domain, protected, on_boundary: vec![false; n] }
    }

    /// Number of nodes (alive or not).
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Appends an inserted node at `x` interpolated from `parents`; returns its index.
    pub fn insert(&mut self, x: Vector2<f64>, parents: Vec<(usize, f64)>) -> usize {
        self.x.push(x);
        self.origin.push(Origin::Inserted(parents));
        self.alive.push(true);
        self.protected.push(false);
        self.on_boundary.push(false);
        self.x.len() - 1
    }

    /// Interpolation weights of node `i` over the old nodes (`[(i, 1)]` for an old node).
    pub fn weights(&self, i: usize) -> Vec<(usize, f64)> {
        match &self.origin[i] {
            Origin::Old(o) => vec![(*o, 1.0)],
            Origin::Inserted(p) => p.clone(),
        }
    }

    /// Weights of the point `(1 − t) x_p + t x_q` on the segment between nodes `p` and `q`:
    /// `(1 − t) w_p + t w_q`, merged per old node (exact for fields linear along the segment).
    pub fn blend(&self, p: usize, q: usize, t: f64) -> Vec<(usize, f64)> {
        let mut w: Vec<(usize, f64)> = self.weights(p).into_iter().map(|(o, v)| (o, (1.0 - t) * v)).collect();
        for (o, v) in self.weights(q) {
            match w.iter_mut().find(|e| e.0 == o) {
                Some(e) => e.1 += t * v,
                None => w.push((o, t * v)),
            }
        }
        w
    }

    /// Indices of the alive nodes.
    pub fn alive_nodes(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.len()).filter(|&i| self.alive[i])
    }
}
