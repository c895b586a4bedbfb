//! Degrees of freedom: `dim` displacement components and one pressure per node, interleaved.

/// Numbering of the nodal unknowns and of the equations (free dofs) of the linear system.
///
/// Global dof `node · (dim + 1) + c`: `c < dim` a displacement component, `c = dim` the pressure.
/// Dofs with a Dirichlet condition (or tied by a constraint) have no equation.
#[derive(Debug, Clone, PartialEq)]
pub struct DofMap {
    /// Spatial dimension.
    pub dim: usize,
    /// Number of nodes.
    pub n_nodes: usize,
    /// Equation number of every global dof, `None` if prescribed or tied.
    pub equation: Vec<Option<usize>>,
    /// Number of equations.
    pub n_equations: usize,
}

impl DofMap {
    /// Numbers the dofs that are not `constrained` (a flag per global dof), in node order.
    pub fn new(dim: usize, n_nodes: usize, constrained: &[bool]) -> Self {
        let mut next = 0;
        let equation = constrained
            .iter()
            .map(|&c| {
                (!c).then(|| {
                    next += 1;
                    next - 1
                })
            })
            .collect();
        Self { dim, n_nodes, equation, n_equations: next }
    }

    /// Dofs per node (`dim + 1`).
    pub fn per_node(&self) -> usize {
        self.dim + 1
    }

    /// Global dof of component `c` of `node`.
    pub fn dof(&self, node: usize, c: usize) -> usize {
        node * (self.dim + 1) + c
    }

    /// Total number of global dofs.
    pub fn n_dofs(&self) -> usize {
        self.n_nodes * (self.dim + 1)
    }

    /// The equations of node `n` are `first[n]..first[n + 1]` (`n_nodes + 1` entries): the
    /// numbering goes dof by dof, so a node's equations are consecutive.
    pub fn node_equations(&self) -> Vec<usize> {
        let per = self.per_node();
        let mut first = Vec::with_capacity(self.n_nodes + 1);
        first.push(0);
        for node in 0..self.n_nodes {
            let own = self.equation[node * per..(node + 1) * per].iter().flatten().count();
            first.push(first[node] + own);
        }
        first
    }

    /// Whether global dof `d` is a pressure.
    pub fn is_pressure(&self, d: usize) -> bool {
        d % (self.dim + 1) == self.dim
    }
}
