//! The matrix assembly as a gather: for every value of the sparse matrix, the entries of the
//! stress points' local matrices that add into it, in ascending point order.
//!
//! Filling each value from its own list adds the same terms in the same order as scattering the
//! local matrices one point after the other, so the values are bit for bit those of the
//! sequential scatter whatever the number of threads, and the values can be filled in parallel
//! without two threads writing to one value.

use rayon::prelude::*;

/// Values filled per parallel task.
const VALUES_PER_TASK: usize = 2048;

/// One local-matrix entry that adds into a value: `weight · local_k[local]` of point `point`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Contribution {
    /// The value position in the pattern.
    pub position: u32,
    /// The stress point.
    pub point: u32,
    /// Row-major index into the point's local matrix.
    pub local: u16,
    /// Factor of the entry (1 but for entries of tied dofs, `w_r w_c` of the condensation).
    pub weight: f64,
}

/// Contributions sorted by value position, in point order within each value.
#[derive(Debug, Clone, Default)]
pub(crate) struct MatrixGather {
    /// Contributions of value `p`: `offsets[p]..offsets[p + 1]`.
    offsets: Vec<usize>,
    points: Vec<u32>,
    locals: Vec<u16>,
    /// The weight of every contribution; empty when all are 1 (no tied dofs).
    weights: Vec<f64>,
}

impl MatrixGather {
    /// Sorts `contributions` (given in the order of the sequential scatter: ascending point, and
    /// within a point in the order its entries are added) by value position, stably, for `nnz`
    /// values: a counting sort, two passes over the contributions.
    pub fn new(nnz: usize, contributions: impl Iterator<Item = Contribution> + Clone) -> Self {
        let mut offsets = vec![0; nnz + 1];
        let (mut n, mut weighted) = (0, false);
        for c in contributions.clone() {
            offsets[c.position as usize + 1] += 1;
            n += 1;
            weighted |= c.weight != 1.0;
        }
        for p in 0..nnz {
            offsets[p + 1] += offsets[p];
        }
        let mut next = offsets[..nnz].to_vec();
        let (mut points, mut locals) = (vec![0; n], vec![0; n]);
        let mut weights = if weighted { vec![0.0; n] } else { Vec::new() };
        for c in contributions {
            let slot = &mut next[c.position as usize];
            points[*slot] = c.point;
            locals[*slot] = c.local;
            if weighted {
                weights[*slot] = c.weight;
            }
            *slot += 1;
        }
        Self { offsets, points, locals, weights }
    }

    /// Cursors at the first contribution of every value, for [`MatrixGather::add_batch`].
    pub fn start(&self, cursor: &mut Vec<usize>) {
        cursor.clear();
        cursor.extend_from_slice(&self.offsets[..self.offsets.len() - 1]);
    }

    /// Adds the contributions of points `first..end` into `values`: point `k`'s local matrix is
    /// `local[(k - first) * stride..]`. Batches must come in ascending point order, from
    /// [`MatrixGather::start`]; `cursor` keeps each value's next contribution.
    pub fn add_batch(
        &self,
        values: &mut [f64],
        cursor: &mut [usize],
        (first, end): (usize, usize),
        local: &[f64],
        stride: usize,
    ) {
        let (first, end) = (first as u32, end as u32);
        let fill = |(task, (values, cursor)): (usize, (&mut [f64], &mut [usize]))| {
            let base = task * VALUES_PER_TASK;
            for (i, (value, c)) in values.iter_mut().zip(cursor.iter_mut()).enumerate() {
                let stop = self.offsets[base + i + 1];
                let entry = |c: usize| local[(self.points[c] - first) as usize * stride + self.locals[c] as usize];
                if self.weights.is_empty() {
                    while *c < stop && self.points[*c] < end {
                        *value += entry(*c);
                        *c += 1;
                    }
                } else {
                    while *c < stop && self.points[*c] < end {
                        *value += self.weights[*c] * entry(*c);
                        *c += 1;
                    }
                }
            }
        };
        values.par_chunks_mut(VALUES_PER_TASK).zip(cursor.par_chunks_mut(VALUES_PER_TASK)).enumerate().for_each(fill);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two points of 2×2 local matrices on three values, one value shared, one entry weighted;
    /// the values equal the sequential scatter's, also when the points come in two batches.
    #[test]
    fn the_gather_adds_what_the_scatter_adds() {
        let c = |position, point, local, weight| Contribution { position, point, local, weight };
        let contributions = [c(0, 0, 0, 1.0), c(1, 0, 3, 1.0), c(1, 1, 0, 0.5), c(2, 1, 3, 1.0), c(1, 1, 1, 1.0)];
        let local = [1.0, 2.0, 3.0, 4.0, 10.0, 20.0, 30.0, 40.0];
        let mut expected = [0.0; 3];
        for e in &contributions {
            expected[e.position as usize] += e.weight * local[e.point as usize * 4 + e.local as usize];
        }
        let gather = MatrixGather::new(3, contributions.iter().copied());
        let mut cursor = Vec::new();
        let mut values = [0.0; 3];
        gather.start(&mut cursor);
        gather.add_batch(&mut values, &mut cursor, (0, 2), &local, 4);
        assert_eq!(values, expected);
        let mut values = [0.0; 3];
        gather.start(&mut cursor);
        gather.add_batch(&mut values, &mut cursor, (0, 1), &local[..4], 4);
        gather.add_batch(&mut values, &mut cursor, (1, 2), &local[4..], 4);
        assert_eq!(values, expected);
    }
}
