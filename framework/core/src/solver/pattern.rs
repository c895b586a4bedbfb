//! Compressed-sparse-column patterns built from cell connectivity.

/// The sparsity pattern of a square matrix in compressed sparse columns, rows sorted per column.
///
/// Built from the equation numbers of every cell's dofs; rebuilt by the engine only when the
/// connectivity (remeshing, activation) or the set of equations (constraints) changes.
#[derive(Debug, Clone, PartialEq)]
pub struct SparsePattern {
    /// Number of rows and columns.
    pub n: usize,
    /// Column pointers, `n + 1` entries.
    pub col_ptr: Vec<usize>,
    /// Row indices, sorted within each column.
    pub row_idx: Vec<usize>,
}

impl SparsePattern {
    /// Pattern of `Σ_cells` dense blocks over the cells' equations (`None` = no equation, e.g. a
    /// Dirichlet dof). Every diagonal entry is present.
    ///
    /// [`SparsePattern::from_node_patches`] with one equation per node (the engine numbers nodes
    /// with several equations and calls that directly).
    pub fn from_cell_equations<'a>(n: usize, cells: impl Iterator<Item = &'a [Option<usize>]>) -> Self {
        let patches: Vec<Vec<usize>> = cells.map(|eqs| eqs.iter().flatten().copied().collect()).collect();
        let one_per_node: Vec<usize> = (0..=n).collect();
        Self::from_node_patches(&one_per_node, patches.iter().map(Vec::as_slice), std::iter::empty())
    }

    /// The pattern of dense blocks over node patches and equation patches, built at the level of
    /// nodes: the equations are numbered node by node, node `n` owning the consecutive equations
    /// `node_equations[n]..node_equations[n + 1]` (`n_nodes + 1` prefix counts).
    ///
    /// A patch of `node_patches` couples every equation of its nodes: its block is
    /// `E(N_k) × E(N_k)` with `E(N)` the equations of the nodes `N`, so the pattern of these
    /// patches is the node graph `∪_k N_k × N_k` with every node expanded to its equations. A patch
    /// of `equation_patches` (a stress point with tied dofs, its equations those of their masters)
    /// couples the listed equations only and is added equation by equation. Every diagonal entry
    /// is present.
    ///
    /// Sorting node neighbours instead of equation rows does about `(d + 1)²` times less sorting
    /// than an equation-level build of the same patches (the 3D u–p system: 16×).
    pub fn from_node_patches<'a>(
        node_equations: &[usize],
        node_patches: impl Iterator<Item = &'a [usize]> + Clone,
        equation_patches: impl Iterator<Item = &'a [usize]> + Clone,
    ) -> Self {
        let n_nodes = node_equations.len() - 1;
        let n = node_equations[n_nodes];
        let neighbours = Adjacency::of_patches(n_nodes, node_patches);
        let extra = Adjacency::of_patches(n, equation_patches);
        let mut col_ptr = Vec::with_capacity(n + 1);
        col_ptr.push(0);
        let mut row_idx = Vec::new();
        for node in 0..n_nodes {
            let adjacent = neighbours.of(node);
            // The node's own equations are among its rows when it is in a patch of nodes.
            let has_own_block = adjacent.binary_search(&node).is_ok();
            for col in node_equations[node]..node_equations[node + 1] {
                let start = row_idx.len();
                row_idx.extend(adjacent.iter().flat_map(|&m| node_equations[m]..node_equations[m + 1]));
                let added = extra.of(col);
                if !added.is_empty() || !has_own_block {
                    row_idx.extend_from_slice(added);
                    row_idx.push(col);
                    let column = &mut row_idx[start..];
                    column.sort_unstable();
                    let kept = dedup_sorted(column);
                    row_idx.truncate(start + kept);
                }
                col_ptr.push(row_idx.len());
            }
        }
        Self { n, col_ptr, row_idx }
    }

    /// The pattern as faer's symbolic CSC structure.
    pub fn to_faer(&self) -> faer::sparse::SymbolicSparseColMat<usize> {
        faer::sparse::SymbolicSparseColMat::new_checked(
            self.n,
            self.n,
            self.col_ptr.clone(),
            None,
            self.row_idx.clone(),
        )
    }

    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Position of entry `(row, col)` in the value array, if it is in the pattern.
    pub fn position(&self, row: usize, col: usize) -> Option<usize> {
        let start = self.col_ptr[col];
        let rows = &self.row_idx[start..self.col_ptr[col + 1]];
        rows.binary_search(&row).ok().map(|k| start + k)
    }

    /// Relative residual `|A x - b| / |b|` of a solution `x` (0 for `b = 0` and `A x = 0`), or
    /// infinity if `x` is not finite: the accuracy check of the direct solvers.
    pub fn relative_residual(&self, values: &[f64], x: &[f64], b: &[f64]) -> f64 {
        if x.iter().any(|v| !v.is_finite()) {
            return f64::INFINITY;
        }
        let mut ax = vec![0.0; self.n];
        self.multiply(values, x, &mut ax);
        let r = ax.iter().zip(b).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
        let b_norm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
        if r == 0.0 { 0.0 } else { r / b_norm }
    }

    /// `y = A x` for values on this pattern.
    pub fn multiply(&self, values: &[f64], x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for col in 0..self.n {
            for k in self.col_ptr[col]..self.col_ptr[col + 1] {
                y[self.row_idx[k]] += values[k] * x[col];
            }
        }
    }
}

/// The sorted, deduplicated members of every index's patches: `of(i) = ∪_{k : i ∈ P_k} P_k`.
struct Adjacency {
    offsets: Vec<usize>,
    members: Vec<usize>,
}

impl Adjacency {
    /// Two passes over the patches: the first bounds each index's list, the second writes the
    /// members into one array, whose segments are then sorted, deduplicated and compacted.
    fn of_patches<'a>(count: usize, patches: impl Iterator<Item = &'a [usize]> + Clone) -> Self {
        let mut bound = vec![0; count + 1];
        for patch in patches.clone() {
            for &i in patch {
                bound[i + 1] += patch.len();
            }
        }
        for i in 0..count {
            bound[i + 1] += bound[i];
        }
        let mut members = vec![0; bound[count]];
        let mut next = bound[..count].to_vec();
        for patch in patches {
            for &i in patch {
                members[next[i]..next[i] + patch.len()].copy_from_slice(patch);
                next[i] += patch.len();
            }
        }
        let mut offsets = Vec::with_capacity(count + 1);
        offsets.push(0);
        let mut len = 0;
        for i in 0..count {
            let list = &mut members[bound[i]..bound[i + 1]];
            list.sort_unstable();
            let kept = dedup_sorted(list);
            members.copy_within(bound[i]..bound[i] + kept, len);
            len += kept;
            offsets.push(len);
        }
        members.truncate(len);
        Self { offsets, members }
    }

    fn of(&self, i: usize) -> &[usize] {
        &self.members[self.offsets[i]..self.offsets[i + 1]]
    }
}

/// Moves the distinct values of a sorted slice to its front; their count.
fn dedup_sorted(values: &mut [usize]) -> usize {
    let mut kept = 0;
    for k in 0..values.len() {
        if kept == 0 || values[k] != values[kept - 1] {
            values[kept] = values[k];
            kept += 1;
        }
    }
    kept
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pattern_of_two_overlapping_cells() {
        let a = [Some(0), Some(1), None];
        let b = [Some(1), Some(2)];
        let p = SparsePattern::from_cell_equations(3, [&a[..], &b[..]].into_iter());
        assert_eq!(p.col_ptr, vec![0, 2, 5, 7]);
        assert_eq!(p.row_idx, vec![0, 1, 0, 1, 2, 1, 2]);
        assert_eq!(p.position(2, 1), Some(4));
        assert_eq!(p.position(2, 0), None);
    }

    /// The pattern by its definition: every pair of equations of a patch, and every diagonal.
    fn brute_force(n: usize, patches: &[Vec<Option<usize>>]) -> SparsePattern {
        let mut entries = std::collections::BTreeSet::new();
        entries.extend((0..n).map(|e| (e, e)));
        for p in patches {
            for &c in p.iter().flatten() {
                entries.extend(p.iter().flatten().map(|&r| (c, r)));
            }
        }
        let mut col_ptr = vec![0; n + 1];
        for &(c, _) in &entries {
            col_ptr[c + 1] += 1;
        }
        for c in 0..n {
            col_ptr[c + 1] += col_ptr[c];
        }
        SparsePattern { n, col_ptr, row_idx: entries.iter().map(|&(_, r)| r).collect() }
    }

    /// The node-level build equals the pattern's definition on the same patches: random patches
    /// of 3–5 of 40 nodes with 4 dofs each, a random third of the dofs without an equation
    /// (prescribed or tied), nodes in no patch, and patches of loose equations (tied dofs' masters).
    #[test]
    fn node_patches_give_the_equation_pattern() {
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = |m: usize| {
            seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (seed >> 33) as usize % m
        };
        for _ in 0..20 {
            let (n_nodes, per) = (40, 4);
            let free: Vec<bool> = (0..n_nodes * per).map(|_| next(3) != 0).collect();
            let mut equation = vec![None; n_nodes * per];
            let mut node_equations = vec![0];
            let mut count = 0;
            for (d, e) in equation.iter_mut().enumerate() {
                if free[d] {
                    *e = Some(count);
                    count += 1;
                }
                if d % per == per - 1 {
                    node_equations.push(count);
                }
            }
            // Nodes 30.. in no patch of nodes.
            let node_patches: Vec<Vec<usize>> =
                (0..25).map(|_| (0..3 + next(3)).map(|_| next(30)).collect::<Vec<_>>()).collect();
            let node_patches: Vec<Vec<usize>> = node_patches
                .into_iter()
                .map(|mut p| {
                    p.sort_unstable();
                    p.dedup();
                    p
                })
                .collect();
            let loose: Vec<Vec<usize>> =
                (0..4).map(|_| (0..2 + next(6)).map(|_| next(count)).collect::<Vec<_>>()).collect();
            let as_equations: Vec<Vec<Option<usize>>> = node_patches
                .iter()
                .map(|p| p.iter().flat_map(|&n| (0..per).map(move |c| n * per + c)).map(|d| equation[d]).collect())
                .chain(loose.iter().map(|p| p.iter().map(|&e| Some(e)).collect()))
                .collect();
            let expected = brute_force(count, &as_equations);
            let built = SparsePattern::from_node_patches(
                &node_equations,
                node_patches.iter().map(|p| &p[..]),
                loose.iter().map(|p| &p[..]),
            );
            assert_eq!(built, expected);
        }
    }
}
