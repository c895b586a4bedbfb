//! The global linear system: equation numbering, sparse pattern and stress-point scatter maps.
//!
//! Rebuilt only when its key, the mesh's topology version, or the structure of the tying
//! constraint changes (remeshing, activation, a new tied interface; the Dirichlet dofs are fixed
//! for a run). Between rebuilds, every Newton iteration refills the values in place and the
//! linear solver reuses its symbolic analysis.

use super::condensation::Condensation;
use super::gather::{LocalColumn, MatrixGather, NO_ENTRY, TiedEntry};
use crate::fem::DofMap;
use crate::fem::stress_points::StressPoints;
use crate::mesh::Mesh;
use crate::solver::SparsePattern;

/// Equation numbering, pattern and scatter maps for one connectivity (and one structure of the
/// tying constraint).
pub struct LinearSystem {
    /// The mesh topology version this system was built for.
    pub key: u64,
    /// Structure of the tying constraint this system was built for (empty: none).
    pub signature: Vec<(usize, Vec<usize>)>,
    /// Dof numbering (prescribed and tied dofs have no equation).
    pub dofs: DofMap,
    /// Dirichlet flags per global dof.
    pub prescribed: Vec<bool>,
    /// Sparsity pattern of the free equations.
    pub pattern: SparsePattern,
    /// Entries of the condensed matrix `T̂ᵀ K T̂` that involve tied dofs, in the order of a
    /// sequential scatter; refreshed every step (the weights change).
    tied_entries: Vec<TiedEntry>,
    /// The points' local columns and the tied entries by system column (engine/gather.rs), with
    /// every point's `n_local²` value positions (column-major over its patch dofs, `NO_ENTRY`
    /// if none).
    pub(crate) gather: MatrixGather,
    /// Largest `n_local²` of the points: the stride of the local matrices handed to the gather.
    pub(crate) local_stride: usize,
    /// Matrix values on `pattern`.
    pub values: Vec<f64>,
    /// Position of the diagonal entry of every global dof (`None` when constrained).
    pub diagonal: Vec<Option<usize>>,
}

impl LinearSystem {
    /// Numbers the equations (prescribed and tied dofs excluded) and builds the pattern of the
    /// stress points' patches (a cell, or the cells sharing a smoothed edge/face; tied dofs
    /// expanded to their masters) and the scatter maps.
    pub fn build(
        mesh: &Mesh,
        points: &StressPoints,
        prescribed: &[bool],
        condensation: Option<&Condensation>,
        key: u64,
    ) -> Self {
        let constrained: Vec<bool> = (0..prescribed.len())
            .map(|d| prescribed[d] || condensation.is_some_and(|c| c.masters(d).is_some()))
            .collect();
        let dofs = DofMap::new(mesh.dim, mesh.n_nodes(), &constrained);
        let per = dofs.per_node();
        let node_equations = dofs.node_equations();
        let local_dofs = |k: usize| points.nodes(k).iter().flat_map(move |&n| (0..per).map(move |c| n * per + c));
        // A point with a tied dof couples its masters' equations (`T̂ᵀ K T̂`), listed flat
        // (`tied_offsets[j]..tied_offsets[j+1]`); every other point couples its nodes' equations.
        let has_tied = |k: usize| condensation.is_some_and(|c| local_dofs(k).any(|d| c.masters(d).is_some()));
        let (mut tied_equations, mut tied_offsets) = (Vec::new(), vec![0]);
        let mut plain = Vec::with_capacity(points.len());
        for k in 0..points.len() {
            match condensation.filter(|_| has_tied(k)) {
                Some(cond) => {
                    tied_equations.extend(local_dofs(k).flat_map(|d| cond.expand(d, &dofs)).map(|(e, _)| e));
                    tied_offsets.push(tied_equations.len());
                }
                None => plain.push(k),
            }
        }
        let pattern = SparsePattern::from_node_patches(
            &node_equations,
            plain.iter().map(|&k| points.nodes(k)),
            tied_offsets.windows(2).map(|w| &tied_equations[w[0]..w[1]]),
        );
        assert!(pattern.nnz() < NO_ENTRY as usize, "sparse pattern too large for 32-bit positions");
        assert!(points.len() < u32::MAX as usize, "too many stress points for 32-bit indices");
        let mut map_offsets = Vec::with_capacity(points.len() + 1);
        map_offsets.push(0);
        for k in 0..points.len() {
            let n_local = points.nodes(k).len() * per;
            map_offsets.push(map_offsets[k] + n_local * n_local);
        }
        assert!(map_offsets[points.len()] < u32::MAX as usize, "too many local-matrix entries for 32-bit maps");
        let mut point_map = vec![NO_ENTRY; map_offsets[points.len()]];
        for k in 0..points.len() {
            let nodes = points.nodes(k);
            let n_local = nodes.len() * per;
            let map = &mut point_map[map_offsets[k]..map_offsets[k + 1]];
            // A node's free equations are consecutive in every column that holds one of them
            // (the point couples them all): one search per column and row node.
            for (l, col) in local_dofs(k).enumerate() {
                let Some(c) = dofs.equation[col] else { continue };
                let (start, end) = (pattern.col_ptr[c], pattern.col_ptr[c + 1]);
                let column = &pattern.row_idx[start..end];
                for (a, &node) in nodes.iter().enumerate() {
                    let first = node_equations[node];
                    if first == node_equations[node + 1] {
                        continue;
                    }
                    let at = start + column.binary_search(&first).expect("the point's block is in the pattern");
                    for comp in 0..per {
                        if let Some(row) = dofs.equation[node * per + comp] {
                            map[l * n_local + a * per + comp] = (at + row - first) as u32;
                        }
                    }
                }
            }
        }
        let local_columns = (0..points.len()).flat_map(|k| {
            let n_local = points.nodes(k).len() * per;
            let (dofs, map_offsets) = (&dofs, &map_offsets);
            local_dofs(k).enumerate().filter_map(move |(l, d)| {
                let column = LocalColumn {
                    point: k as u32,
                    local_column: l as u16,
                    rows: n_local as u16,
                    map: (map_offsets[k] + l * n_local) as u32,
                };
                dofs.equation[d].map(|c| (c, column))
            })
        });
        let gather = MatrixGather::new(&pattern.col_ptr, point_map, local_columns);
        let diagonal = dofs.equation.iter().map(|e| e.and_then(|i| pattern.position(i, i))).collect();
        let values = vec![0.0; pattern.nnz()];
        let local_stride = map_offsets.windows(2).map(|w| w[1] - w[0]).max().unwrap_or(0);
        let mut system = Self {
            key,
            signature: condensation.map(Condensation::signature).unwrap_or_default(),
            dofs,
            prescribed: prescribed.to_vec(),
            pattern,
            tied_entries: Vec::new(),
            gather,
            local_stride,
            values,
            diagonal,
        };
        system.set_tied_entries(points, condensation);
        system
    }

    /// Recomputes the weighted entries of the tied dofs for this step's weights (the structure
    /// must be the one the system was built for), and with them the gather's.
    pub fn set_tied_entries(&mut self, points: &StressPoints, condensation: Option<&Condensation>) {
        let had_tied = !self.tied_entries.is_empty();
        self.compute_tied_entries(points, condensation);
        if had_tied || !self.tied_entries.is_empty() {
            self.gather.set_tied(&self.tied_entries);
        }
    }

    fn compute_tied_entries(&mut self, points: &StressPoints, condensation: Option<&Condensation>) {
        self.tied_entries.clear();
        let per = self.dofs.per_node();
        // Per local dof of a point with a tied dof: whether it is tied, and its condensed
        // equations with their weights.
        let mut expansions: Vec<(bool, Vec<(usize, f64)>)> = Vec::new();
        for k in 0..points.len() {
            let dofs = || points.nodes(k).iter().flat_map(|&n| (0..per).map(move |c| n * per + c));
            if let Some(cond) = condensation.filter(|c| dofs().any(|d| c.masters(d).is_some())) {
                expansions.clear();
                expansions.extend(dofs().map(|d| (cond.masters(d).is_some(), cond.expand(d, &self.dofs))));
                let n_local = expansions.len();
                for (r, (row_tied, rows)) in expansions.iter().enumerate() {
                    for (c, (col_tied, cols)) in expansions.iter().enumerate() {
                        if !row_tied && !col_tied {
                            continue; // in the plain map
                        }
                        for &(er, wr) in rows {
                            for &(ec, wc) in cols {
                                let position = self.pattern.position(er, ec).expect("expanded pattern") as u32;
                                self.tied_entries.push(TiedEntry {
                                    point: k as u32,
                                    column: ec as u32,
                                    local: (r * n_local + c) as u32,
                                    position,
                                    weight: wr * wc,
                                });
                            }
                        }
                    }
                }
            }
        }
    }

    /// Adds `value · w_a w_b` at every pair of condensed equations of dof `dof` (a diagonal term
    /// of a free dof, or its image `T̂ᵀ (value e_t e_tᵀ) T̂` for a tied dof).
    pub fn add_diagonal(&mut self, dof: usize, value: f64, condensation: Option<&Condensation>) {
        match condensation.and_then(|c| c.masters(dof).map(|_| c)) {
            None => {
                if let Some(pos) = self.diagonal[dof] {
                    self.values[pos] += value;
                }
            }
            Some(cond) => {
                let expansion = cond.expand(dof, &self.dofs);
                for &(a, wa) in &expansion {
                    for &(b, wb) in &expansion {
                        let pos = self.pattern.position(a, b).expect("expanded pattern");
                        self.values[pos] += value * wa * wb;
                    }
                }
            }
        }
    }
}
