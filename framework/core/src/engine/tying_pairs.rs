//! Several tying pairs as one constraint: the layers of a print, each tied to the one below.
//!
//! Pair `k` ties its target dofs to source dofs, `u_t = Σ_m w_m u_m`. When a master `m` is itself
//! tied by another pair (a node on the top of layer 2 is a master of layer 3 and, at the end of
//! the layer, may be tied to layer 1), it is replaced by its own row, `u_m = Σ_j v_j u_j`, so that
//! `u_t = Σ_m w_m Σ_j v_j u_j`: the composition `T̂ = T̂_k T̂_l` of the two transmission matrices.
//! The substitution is repeated until no master is tied; a chain longer than the number of pairs
//! is a cycle (a pair tied, through others, to itself), which has no such composition.

use crate::plugin::LinearConstraints;
use crate::plugin::tying::TiedDof;

/// The union of the pairs' constraints (pair `k` in order): the interface nodes numbered by pair
/// (`InterfaceNode::pair = k`), tied masters substituted by their rows, the rows sorted by dof
/// and the interface by node. A dof tied by two pairs is an error naming both.
pub(crate) fn combine(parts: Vec<LinearConstraints>) -> Result<LinearConstraints, String> {
    let n_pairs = parts.len();
    let mut combined = LinearConstraints::default();
    let mut owner: std::collections::HashMap<usize, usize> = std::collections::HashMap::new();
    for (k, part) in parts.into_iter().enumerate() {
        for t in &part.tied {
            if let Some(other) = owner.insert(t.dof, k) {
                return Err(format!("dof {} is tied by tying pair {other} and by pair {k}", t.dof));
            }
        }
        combined.tied.extend(part.tied);
        combined.interface.extend(part.interface.into_iter().map(|mut i| {
            i.pair = k;
            i
        }));
    }
    combined.tied.sort_unstable_by_key(|t| t.dof);
    combined.interface.sort_by_key(|i| i.node);
    for _ in 0..n_pairs {
        if !substitute_tied_masters(&mut combined.tied) {
            return Ok(combined);
        }
    }
    let cyclic = combined.tied.iter().find(|t| t.masters.iter().any(|m| is_tied(&combined.tied, m.0)));
    Err(format!(
        "the tying pairs form a cycle: dof {} depends, through {n_pairs} pairs, on dofs that are tied again",
        cyclic.map_or(0, |t| t.dof)
    ))
}

fn is_tied(tied: &[TiedDof], dof: usize) -> bool {
    tied.binary_search_by_key(&dof, |t| t.dof).is_ok()
}

/// Replaces every tied master by its row (one level); returns whether any was replaced.
/// `tied` is sorted by dof.
fn substitute_tied_masters(tied: &mut [TiedDof]) -> bool {
    let rows: Vec<Option<Vec<(usize, f64)>>> = tied
        .iter()
        .map(|t| {
            t.masters.iter().any(|m| is_tied(tied, m.0)).then(|| {
                let mut row = Vec::new();
                for &(m, w) in &t.masters {
                    match tied.binary_search_by_key(&m, |s| s.dof) {
                        Ok(i) => row.extend(tied[i].masters.iter().map(|&(j, v)| (j, w * v))),
                        Err(_) => row.push((m, w)),
                    }
                }
                row.sort_unstable_by_key(|e| e.0);
                row.dedup_by(|b, a| {
                    let same = a.0 == b.0;
                    if same {
                        a.1 += b.1;
                    }
                    same
                });
                row
            })
        })
        .collect();
    let mut changed = false;
    for (t, row) in tied.iter_mut().zip(rows) {
        if let Some(row) = row {
            t.masters = row;
            changed = true;
        }
    }
    changed
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plugin::tying::InterfaceNode;
    use nalgebra::Vector3;

    fn pair(rows: &[(usize, &[(usize, f64)])], nodes: &[usize]) -> LinearConstraints {
        LinearConstraints {
            tied: rows.iter().map(|(d, m)| TiedDof { dof: *d, masters: m.to_vec() }).collect(),
            interface: nodes
                .iter()
                .map(|&node| InterfaceNode { node, weight: 1.0, normal: Vector3::y(), pair: 0 })
                .collect(),
        }
    }

    /// Three layers: dof 20 (layer 3) is tied to 10 and 11 (layer 2), and 11 is tied to 0 and 1
    /// (layer 1). The combined row of 20 is `T_20 = ½ e_10 + ½ (¼ e_0 + ¾ e_1)`: the product of
    /// the two transmission matrices, whose rows still sum to 1 (a rigid translation is carried).
    #[test]
    fn chained_masters_compose_the_transmission_matrices() {
        let lower = pair(&[(11, &[(0, 0.25), (1, 0.75)])], &[11]);
        let upper = pair(&[(20, &[(10, 0.5), (11, 0.5)])], &[20]);
        let c = combine(vec![lower, upper]).expect("no cycle");
        assert_eq!(c.tied[0], TiedDof { dof: 11, masters: vec![(0, 0.25), (1, 0.75)] });
        assert_eq!(c.tied[1], TiedDof { dof: 20, masters: vec![(0, 0.125), (1, 0.375), (10, 0.5)] });
        assert_eq!(c.interface.iter().map(|i| (i.node, i.pair)).collect::<Vec<_>>(), vec![(11, 0), (20, 1)]);
    }

    #[test]
    fn a_dof_tied_twice_and_a_cycle_are_errors() {
        let a = pair(&[(5, &[(1, 1.0)])], &[]);
        let b = pair(&[(5, &[(2, 1.0)])], &[]);
        assert!(combine(vec![a, b]).unwrap_err().contains("tied by tying pair 0 and by pair 1"));
        let a = pair(&[(5, &[(6, 1.0)])], &[]);
        let b = pair(&[(6, &[(5, 1.0)])], &[]);
        assert!(combine(vec![a, b]).unwrap_err().contains("cycle"));
    }
}
