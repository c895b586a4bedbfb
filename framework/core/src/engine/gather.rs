//! The matrix assembly as a gather by columns: for every column of the sparse matrix, the
//! columns of the stress points' local matrices that add into it, in ascending point order.
//!
//! Filling each system column from its own list adds the same terms to every value in the same
//! order as scattering the local matrices one point after the other (a point's mapped entry, then
//! its tied entries in the order they were listed), so the values are bit for bit those of the
//! sequential scatter whatever the number of threads, and the columns can be filled in parallel
//! without two threads writing to one value.
//!
//! The lists are built by counting sorts over the points' local columns (`n_local` per point),
//! not over their entries (`n_local²`): after every remesh that is the part of the set-up that
//! scales with the matrix's size.

use rayon::prelude::*;

/// Matrix values filled per parallel task (whole columns).
const VALUES_PER_TASK: usize = 2048;

/// Marks a local matrix entry that has no place in the system (a constrained row or column).
pub(crate) const NO_ENTRY: u32 = u32::MAX;

/// Local column `local_column` of point `point`'s `rows × rows` local matrix (row-major), which
/// adds into one system column: row `r` into value `positions[map + r]` (`NO_ENTRY`: none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LocalColumn {
    pub point: u32,
    pub local_column: u16,
    pub rows: u16,
    pub map: u32,
}

/// An entry of the condensed matrix `T̂ᵀ K T̂` that involves a tied dof:
/// `values[position] += weight · local[local]` of point `point`, `position` in system column
/// `column`; `weight = w_r w_c` the product of the rows of `T̂` of the local row and column.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TiedEntry {
    pub point: u32,
    pub column: u32,
    pub position: u32,
    pub local: u32,
    pub weight: f64,
}

/// The local columns and tied entries of every system column, each list in ascending point
/// order.
#[derive(Debug, Clone)]
pub(crate) struct MatrixGather {
    /// The system's column pointers (value positions).
    col_ptr: Vec<usize>,
    /// Value positions of the local columns, `rows` per local column.
    positions: Vec<u32>,
    /// Local columns of system column `c`: `columns[column_offsets[c]..column_offsets[c + 1]]`.
    column_offsets: Vec<usize>,
    columns: Vec<LocalColumn>,
    /// Tied entries of system column `c`: `tied[tied_offsets[c]..tied_offsets[c + 1]]`.
    tied_offsets: Vec<usize>,
    tied: Vec<TiedEntry>,
    /// First system column of every parallel task, and `n` at the end.
    tasks: Vec<usize>,
}

impl MatrixGather {
    /// The gather of a system with column pointers `col_ptr`, local columns `columns` given with
    /// their system column in ascending point order, reading the value positions `positions`; no
    /// tied entries.
    pub fn new(
        col_ptr: &[usize],
        positions: Vec<u32>,
        columns: impl Iterator<Item = (usize, LocalColumn)> + Clone,
    ) -> Self {
        let n = col_ptr.len() - 1;
        let (column_offsets, columns) = sort_by_column(n, columns);
        let mut tasks = vec![0];
        for c in 0..n {
            if col_ptr[c + 1] - col_ptr[*tasks.last().expect("starts with 0")] >= VALUES_PER_TASK {
                tasks.push(c + 1);
            }
        }
        if *tasks.last().expect("starts with 0") != n {
            tasks.push(n);
        }
        Self {
            col_ptr: col_ptr.to_vec(),
            positions,
            column_offsets,
            columns,
            tied_offsets: vec![0; n + 1],
            tied: Vec::new(),
            tasks,
        }
    }

    /// Replaces the tied entries (given in the order of the sequential scatter: ascending point,
    /// within a point in the order they are added).
    pub fn set_tied(&mut self, tied: &[TiedEntry]) {
        let n = self.col_ptr.len() - 1;
        (self.tied_offsets, self.tied) = sort_by_column(n, tied.iter().map(|e| (e.column as usize, *e)));
    }

    /// Cursors at the first local column and tied entry of every system column, for
    /// [`MatrixGather::add_batch`].
    pub fn start(&self, cursor: &mut Vec<[usize; 2]>) {
        cursor.clear();
        let n = self.col_ptr.len() - 1;
        cursor.extend((0..n).map(|c| [self.column_offsets[c], self.tied_offsets[c]]));
    }

    /// Adds the contributions of points `first..end` into `values`: point `k`'s local matrix is
    /// `local[(k - first) * stride..]`. Batches must come in ascending point order, from
    /// [`MatrixGather::start`]; `cursor` keeps each column's next local column and tied entry.
    pub fn add_batch(
        &self,
        values: &mut [f64],
        cursor: &mut [[usize; 2]],
        (first, end): (usize, usize),
        local: &[f64],
        stride: usize,
    ) {
        let (first, end) = (first as u32, end as u32);
        let mut tasks = Vec::with_capacity(self.tasks.len());
        let (mut values, mut cursor) = (values, cursor);
        for w in self.tasks.windows(2) {
            let (own_values, rest) = values.split_at_mut(self.col_ptr[w[1]] - self.col_ptr[w[0]]);
            let (own_cursor, rest_cursor) = cursor.split_at_mut(w[1] - w[0]);
            tasks.push((w[0], own_values, own_cursor));
            (values, cursor) = (rest, rest_cursor);
        }
        let fill = |(first_column, values, cursor): (usize, &mut [f64], &mut [[usize; 2]])| {
            let base = self.col_ptr[first_column];
            for (i, at) in cursor.iter_mut().enumerate() {
                let c = first_column + i;
                let (column_end, tied_end) = (self.column_offsets[c + 1], self.tied_offsets[c + 1]);
                loop {
                    let next_column = self.columns.get(at[0]).filter(|_| at[0] < column_end).map(|l| l.point);
                    let next_tied = self.tied.get(at[1]).filter(|_| at[1] < tied_end).map(|e| e.point);
                    let point = match (next_column, next_tied) {
                        (Some(a), Some(b)) => a.min(b),
                        (Some(a), None) => a,
                        (None, Some(b)) => b,
                        (None, None) => break,
                    };
                    if point >= end {
                        break;
                    }
                    let matrix = &local[(point - first) as usize * stride..];
                    if next_column == Some(point) {
                        let l = self.columns[at[0]];
                        let rows = l.rows as usize;
                        let positions = &self.positions[l.map as usize..][..rows];
                        for (r, &p) in positions.iter().enumerate().filter(|(_, p)| **p != NO_ENTRY) {
                            values[p as usize - base] += matrix[r * rows + l.local_column as usize];
                        }
                        at[0] += 1;
                    }
                    while at[1] < tied_end && self.tied[at[1]].point == point {
                        let e = self.tied[at[1]];
                        values[e.position as usize - base] += e.weight * matrix[e.local as usize];
                        at[1] += 1;
                    }
                }
            }
        };
        tasks.into_par_iter().for_each(fill);
    }
}

/// A stable counting sort of `items` by their column among `n`: the offsets (`n + 1`) and the
/// items.
fn sort_by_column<T: Copy + Default>(
    n: usize,
    items: impl Iterator<Item = (usize, T)> + Clone,
) -> (Vec<usize>, Vec<T>) {
    let mut offsets = vec![0; n + 1];
    for (c, _) in items.clone() {
        offsets[c + 1] += 1;
    }
    for c in 0..n {
        offsets[c + 1] += offsets[c];
    }
    let mut next = offsets[..n].to_vec();
    let mut sorted = vec![T::default(); offsets[n]];
    for (c, item) in items {
        sorted[next[c]] = item;
        next[c] += 1;
    }
    (offsets, sorted)
}

impl Default for LocalColumn {
    fn default() -> Self {
        Self { point: 0, local_column: 0, rows: 0, map: NO_ENTRY }
    }
}

impl Default for TiedEntry {
    fn default() -> Self {
        Self { point: 0, column: 0, position: 0, local: 0, weight: 0.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two points of 2×2 local matrices on a 2×2 system (values in column-major order
    /// `[(0,0), (1,0), (0,1), (1,1)]`): point 0 on equations (0, 1), point 1 on (1, ·) with a
    /// constrained second dof, and two tied entries of point 1, one into a value point 0 also
    /// fills and one into a column point 1 has no local column of. The values equal the
    /// sequential scatter's, also when the points come in two batches.
    #[test]
    fn the_gather_adds_what_the_scatter_adds() {
        let col_ptr = [0, 2, 4];
        // Column-major local maps: point 0 columns l = 0, 1; point 1 column l = 0 (row 1 none).
        let positions = vec![0, 1, 2, 3, 3, NO_ENTRY];
        let lc = |point, local_column, map| LocalColumn { point, local_column, rows: 2, map };
        let columns = [(0, lc(0, 0, 0)), (1, lc(0, 1, 2)), (1, lc(1, 0, 4))];
        let mut gather = MatrixGather::new(&col_ptr, positions, columns.into_iter());
        let te = |column, position, local, weight| TiedEntry { point: 1, column, position, local, weight };
        gather.set_tied(&[te(1, 3, 1, 0.5), te(0, 0, 3, 2.0)]);
        let local = [1.0, 2.0, 3.0, 4.0, 10.0, 20.0, 30.0, 40.0];
        // The sequential scatter: point 0 whole; point 1: (0,0) of it into value 3, then tied.
        let mut expected = [0.0; 4];
        for (v, l) in [(0, 0), (1, 2), (2, 1), (3, 3)] {
            expected[v] += local[l];
        }
        expected[3] += local[4];
        expected[3] += 0.5 * local[5];
        expected[0] += 2.0 * local[7];
        let mut cursor = Vec::new();
        let mut values = [0.0; 4];
        gather.start(&mut cursor);
        gather.add_batch(&mut values, &mut cursor, (0, 2), &local, 4);
        assert_eq!(values, expected);
        let mut values = [0.0; 4];
        gather.start(&mut cursor);
        gather.add_batch(&mut values, &mut cursor, (0, 1), &local[..4], 4);
        gather.add_batch(&mut values, &mut cursor, (1, 2), &local[4..], 4);
        assert_eq!(values, expected);
    }
}
