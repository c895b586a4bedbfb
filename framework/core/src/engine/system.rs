//! The global linear system: equation numbering, sparse pattern and cell scatter maps.
//!
//! Rebuilt only when its key, the mesh's topology version, changes (remeshing, activation; the
//! Dirichlet dofs are fixed for a run). Between rebuilds, every Newton iteration refills the values in place
//! and the linear solver reuses its symbolic analysis.

use crate::fem::DofMap;
use crate::mesh::Mesh;
use crate::solver::SparsePattern;

/// Marks a local matrix entry that has no place in the system (a constrained row or column).
const NO_ENTRY: u32 = u32::MAX;

/// Equation numbering, pattern and scatter maps for one connectivity.
pub struct LinearSystem {
    /// The mesh topology version this system was built for.
    pub key: u64,
    /// Dof numbering.
    pub dofs: DofMap,
    /// Sparsity pattern of the free equations.
    pub pattern: SparsePattern,
    /// For every cell, `n_local²` value positions (row-major local matrix), `NO_ENTRY` if none.
    cell_map: Vec<u32>,
    /// Local matrix size.
    n_local: usize,
    /// Matrix values on `pattern`.
    pub values: Vec<f64>,
    /// Position of the diagonal entry of every global dof (`None` when constrained).
    pub diagonal: Vec<Option<usize>>,
}

impl LinearSystem {
    /// Numbers the equations (constrained dofs excluded) and builds pattern and maps.
    pub fn build(mesh: &Mesh, constrained: &[bool], key: u64) -> Self {
        let dofs = DofMap::new(mesh.dim, mesh.n_nodes(), constrained);
        let per = dofs.per_node();
        let npc = mesh.nodes_per_cell();
        let n_local = per * npc;
        let cell_equations: Vec<Vec<Option<usize>>> = (0..mesh.n_cells())
            .map(|c| {
                mesh.cell(c)
                    .iter()
                    .flat_map(|&n| (0..per).map(move |k| n * per + k))
                    .map(|d| dofs.equation[d])
                    .collect()
            })
            .collect();
        let pattern = SparsePattern::from_cell_equations(dofs.n_equations, cell_equations.iter().map(Vec::as_slice));
        assert!(pattern.nnz() < NO_ENTRY as usize, "sparse pattern too large for 32-bit positions");
        let mut cell_map = Vec::with_capacity(cell_equations.len() * n_local * n_local);
        for eqs in &cell_equations {
            for row in eqs {
                for col in eqs {
                    let pos = match (row, col) {
                        (Some(r), Some(c)) => pattern.position(*r, *c).map_or(NO_ENTRY, |p| p as u32),
                        _ => NO_ENTRY,
                    };
                    cell_map.push(pos);
                }
            }
        }
        let diagonal = dofs.equation.iter().map(|e| e.and_then(|i| pattern.position(i, i))).collect();
        let values = vec![0.0; pattern.nnz()];
        Self { key, dofs, pattern, cell_map, n_local, values, diagonal }
    }

    /// Adds the local matrix of cell `c` (row-major `n_local²`) into the values.
    pub fn scatter(&mut self, c: usize, local: &[f64]) {
        let n2 = self.n_local * self.n_local;
        let map = &self.cell_map[c * n2..(c + 1) * n2];
        for (k, &pos) in map.iter().enumerate() {
            if pos != NO_ENTRY {
                self.values[pos as usize] += local[k];
            }
        }
    }
}
