//! The outputs in closed form and their partial derivatives: every output (the eliminated
//! unknowns, then the named `output`s) as `y = g(x, ẋ, u; p)`, with the unknowns it names
//! replaced by their eliminated values, and `∂g/∂x`, `∂g/∂ẋ`, `∂g/∂u`.
//!
//! With `ẋ = f(x, u)`, the total derivatives that the emitters assemble are
//!
//! `dy/dx = ∂g/∂x + ∂g/∂ẋ · ∂f/∂x`,   `dy/du = ∂g/∂u + ∂g/∂ẋ · ∂f/∂u`,
//!
//! the `C` and `D` of the linearisation `δy = C δx + D δu` (at `x = 0, u = 0` for the
//! frequency response).

use crate::diff::Differentiator;
use crate::eliminate::Eliminated;
use crate::expr::{ExprId, Graph, SymId};
use crate::lower::Lowered;

/// The partial derivatives of the outputs in closed form (rows: the unknowns in declaration
/// order, then the named outputs in source order).
#[derive(Clone, Debug, Default)]
pub struct OutputJacobians {
    /// `∂g_i/∂x_j` with `ẋ` held, `ny × n`.
    pub dx: Vec<Vec<ExprId>>,
    /// `∂g_i/∂ẋ_j`, `ny × n`.
    pub dxd: Vec<Vec<ExprId>>,
    /// `∂g_i/∂u_k` with `ẋ` held, `ny × nu`.
    pub du: Vec<Vec<ExprId>>,
}

impl OutputJacobians {
    /// Whether some output depends on a derivative (then `dy/dx` needs `∂f/∂x`).
    pub fn uses_ders(&self, g: &Graph) -> bool {
        self.dxd.iter().flatten().any(|&e| !g.is_num(e, 0.0))
    }
}

/// Every output in closed form: the unknowns (declaration order) by back-substitution in
/// reverse elimination order, then the named outputs with those values put in; expressions in
/// `x`, `ẋ`, `u` and `p` only.
pub fn closed_outputs(g: &mut Graph, l: &Lowered, eliminated: &[Eliminated]) -> Vec<ExprId> {
    let nk = l.unknowns.len();
    let mut closed: Vec<Option<ExprId>> = vec![None; nk];
    for e in eliminated.iter().rev() {
        let known: Vec<(SymId, ExprId)> = (0..nk)
            .filter_map(|k| closed[k].map(|c| (l.unknowns[k], c)))
            .collect();
        let v = g.substitute(&[e.value], &|s| {
            known.iter().find(|(t, _)| *t == s).map(|&(_, c)| c)
        })[0];
        closed[e.unknown] = Some(v);
    }
    let closed: Vec<ExprId> = closed
        .into_iter()
        .map(|c| c.expect("every unknown is eliminated"))
        .collect();
    let unknowns = l.unknowns.clone();
    let named: Vec<ExprId> = l.outputs.iter().map(|o| o.value).collect();
    let named = g.substitute(&named, &|s| {
        unknowns.iter().position(|&t| t == s).map(|k| closed[k])
    });
    closed.into_iter().chain(named).collect()
}

/// [`OutputJacobians`] of the closed-form outputs `ys`.
pub fn output_jacobians(g: &mut Graph, l: &Lowered, ys: &[ExprId]) -> OutputJacobians {
    let mut by = |vars: &[SymId]| -> Vec<Vec<ExprId>> {
        let mut rows = vec![Vec::with_capacity(vars.len()); ys.len()];
        for &v in vars {
            let mut d = Differentiator::new(v);
            for (i, &y) in ys.iter().enumerate() {
                rows[i].push(d.diff(g, y));
            }
        }
        rows
    };
    OutputJacobians {
        dx: by(&l.states),
        dxd: by(&l.ders),
        du: by(&l.inputs),
    }
}
