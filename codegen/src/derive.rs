//! From a lowered model to the system `A(p) ẋ + B(p) x = V(x, u; p)`: coefficient extraction,
//! structural check, elimination of the unknowns, the `B`/`V` split and the Jacobians of the
//! remainder.
//!
//! Writing each reduced equation as `A ẋ + R(x, u) = 0` (`R = B x − V`), the right-hand side is
//! `f = −A⁻¹ R`, and with `F(ẋ, x, u) = A ẋ + R` the implicit-function theorem gives
//! `∂f/∂x = −A⁻¹ ∂F/∂x` and `∂f/∂u = −A⁻¹ ∂F/∂u` at `ẋ = f` — which is `−A⁻¹ ∂R/∂x` when `A`
//! depends on the parameters only, and stays right when it depends on the state too.

use crate::ast::ModelDef;
use crate::diag::Diagnostics;
use crate::diff::Differentiator;
use crate::eliminate::{Eliminated, Rows, eliminate_unknowns, unmatched_columns};
use crate::expr::{DepCache, ExprId, Graph, SymId};
use crate::linear::Splitter;
use crate::lower::Lowered;
use crate::output_jacobian::{OutputJacobians, closed_outputs, output_jacobians};

/// The derived system of one model, all entries expressions in `lowered.graph`.
#[derive(Clone, Debug)]
pub struct System {
    /// The lowered model (graph, symbols, names).
    pub lowered: Lowered,
    /// `A[i][j]`, the coefficient of `der(x_j)` in reduced equation `i`.
    pub a: Vec<Vec<ExprId>>,
    /// `B[i][j]`, the coefficient of `x_j` in the part of `R_i` linear in the states, when it
    /// depends on the parameters only (an input-dependent one, as in `u * x`, stays in `V`).
    pub b: Vec<Vec<ExprId>>,
    /// `V_i = B_i x − R_i`: inputs and nonlinear terms, moved to the right.
    pub v: Vec<ExprId>,
    /// `R_i(x, u)`, with `A ẋ + R = 0`.
    pub rem: Vec<ExprId>,
    /// `∂F_i/∂x_j` with `F = A ẋ + R` and `ẋ` held fixed (`= ∂R_i/∂x_j` when `A` is
    /// constant); may contain the derivative symbols when `A` depends on the state.
    pub drem_dx: Vec<Vec<ExprId>>,
    /// `∂F_i/∂u_k`, likewise.
    pub drem_du: Vec<Vec<ExprId>>,
    /// Whether `A` depends on the states or inputs (then `A = A(x, u; p)`).
    pub state_dependent_mass: bool,
    /// The eliminated unknowns, in elimination order.
    pub outputs: Vec<Eliminated>,
    /// The partial derivatives of every output (unknowns, then named outputs) in closed form
    /// (see [`OutputJacobians`]).
    pub output_jacobians: OutputJacobians,
    /// The unit rows of `A` and the remaining block (see [`MassBlocks`]).
    pub mass: MassBlocks,
    /// The parameter derivatives of the linearisation at the equilibrium (see
    /// [`ParamDerivatives`]).
    pub param_derivatives: ParamDerivatives,
}

/// The derivatives, with respect to every parameter `p_k`, of the two matrices of the
/// linearisation at the equilibrium `x = 0, u = 0` (with `ẋ = 0` there): `∂A/∂p_k` and
/// `∂B_eff/∂p_k`, where `B_eff = ∂F/∂x` (`F = A ẋ + R`) is the linearised stiffness and damping
/// (`B` and the linear part of `−V`), so that the Jacobian there is `J = −A⁻¹ B_eff` and the
/// eigenvalues solve `(λ A + B_eff) v = 0`. Each entry is an expression in the parameters only.
#[derive(Clone, Debug, Default)]
pub struct ParamDerivatives {
    /// `da[k][i][j] = ∂A_ij/∂p_k` at the equilibrium.
    pub da: Vec<Vec<Vec<ExprId>>>,
    /// `db[k][i][j] = ∂(B_eff)_ij/∂p_k` at the equilibrium.
    pub db: Vec<Vec<Vec<ExprId>>>,
}

impl ParamDerivatives {
    /// The entries that are not the number 0, as `(k, i, j, expression)` with `which` 0 for
    /// `∂A/∂p_k` and 1 for `∂B_eff/∂p_k`, in `(which, k, i, j)` order: what an emitter writes.
    pub fn nonzero(&self, g: &Graph) -> Vec<(usize, usize, usize, usize, ExprId)> {
        let mut out = Vec::new();
        for (which, m) in [&self.da, &self.db].into_iter().enumerate() {
            for (k, mk) in m.iter().enumerate() {
                for (i, row) in mk.iter().enumerate() {
                    for (j, &e) in row.iter().enumerate() {
                        if !g.is_num(e, 0.0) {
                            out.push((which, k, i, j, e));
                        }
                    }
                }
            }
        }
        out
    }
}

/// The block structure of a mass matrix for `ctc_runtime::solve_mass`-style solves: the unit
/// rows `(i, c)` (every entry a constant, one 1 and zeros, each 1 in a column of its own:
/// kinematic equations `ẋ_c = …`), and the other rows and the columns no unit row pins.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MassBlocks {
    /// `(row, column)` of each unit row, in row order.
    pub unit: Vec<(usize, usize)>,
    /// The rows that are not unit rows.
    pub other_rows: Vec<usize>,
    /// The columns that no unit row pins.
    pub other_cols: Vec<usize>,
}

/// Finds the unit rows of `a` (see [`MassBlocks`]); [`derive`] stores them in
/// [`System::mass`], which the Rust and the C emitter and the tape read.
pub fn mass_blocks(g: &Graph, a: &[Vec<ExprId>]) -> MassBlocks {
    let mut unit: Vec<(usize, usize)> = Vec::new();
    for (i, row) in a.iter().enumerate() {
        let ones: Vec<usize> = (0..row.len()).filter(|&j| g.is_num(row[j], 1.0)).collect();
        if let [c] = ones[..]
            && row
                .iter()
                .enumerate()
                .all(|(j, &e)| j == c || g.is_num(e, 0.0))
            && unit.iter().all(|&(_, d)| d != c)
        {
            unit.push((i, c));
        }
    }
    let other_rows = (0..a.len())
        .filter(|i| unit.iter().all(|u| u.0 != *i))
        .collect();
    let other_cols = (0..a.len())
        .filter(|j| unit.iter().all(|u| u.1 != *j))
        .collect();
    MassBlocks {
        unit,
        other_rows,
        other_cols,
    }
}

/// Points at which the coefficient matrix is tested for singularity.
const SAMPLE_POINTS: u64 = 3;

/// After equilibration (every row and column scaled to a largest entry of 1), a row whose
/// remainder after elimination against the rows before it is below this is dependent on them.
const DEPENDENT_TOLERANCE: f64 = 1e-10;

/// The first equation whose row of the coefficient matrix `C` (of the derivatives and
/// unknowns) is a linear combination of the rows before it, at every one of a few
/// pseudo-random points for every symbol (parameters, states, inputs) — `C` is then singular
/// for every parameter set, not just at a special point. `None` when `C` is regular at some
/// point, or no point gives finite entries.
pub fn dependent_equation(g: &crate::expr::Graph, rows: &Rows) -> Option<usize> {
    let nrows = rows.coef.len();
    let roots: Vec<ExprId> = rows.coef.iter().flatten().copied().collect();
    let mut found = None;
    for sample in 0..SAMPLE_POINTS {
        // Values in [0.35, 1.35), different for every symbol and point: a cheap hash (splitmix).
        let value = |s: SymId| {
            let mut z = (u64::from(s.0) << 8 | sample).wrapping_add(0x9e37_79b9_7f4a_7c15);
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^= z >> 31;
            0.35 + (z >> 11) as f64 / (1u64 << 53) as f64
        };
        let vals = g.eval_many(&roots, &value);
        if vals.iter().any(|v| !v.is_finite()) {
            continue;
        }
        let ncols = vals.len().checked_div(nrows).unwrap_or(0);
        let mut m: Vec<Vec<f64>> = vals.chunks(ncols.max(1)).map(<[f64]>::to_vec).collect();
        for row in &mut m {
            let s = row.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            if s > 0.0 {
                row.iter_mut().for_each(|v| *v /= s);
            }
        }
        for j in 0..ncols {
            let s = m.iter().fold(0.0f64, |a, r| a.max(r[j].abs()));
            if s > 0.0 {
                m.iter_mut().for_each(|r| r[j] /= s);
            }
        }
        let mut basis: Vec<(Vec<f64>, usize)> = Vec::new();
        let mut dependent = None;
        for (i, row) in m.into_iter().enumerate() {
            let mut r = row;
            for (b, p) in &basis {
                let f = r[*p] / b[*p];
                r.iter_mut().zip(b).for_each(|(x, y)| *x -= f * y);
            }
            let (p, big) = r.iter().enumerate().fold((0, 0.0f64), |(bp, bv), (k, v)| {
                if v.abs() > bv { (k, v.abs()) } else { (bp, bv) }
            });
            if big <= DEPENDENT_TOLERANCE {
                dependent = Some(i);
                break;
            }
            basis.push((r, p));
        }
        match dependent {
            None => return None,
            Some(i) => found = Some(found.unwrap_or(i)),
        }
    }
    found
}

/// Derives the system; `None` (with diagnostics) when the equations are structurally singular
/// or not linear in the derivatives and unknowns. A mass matrix may depend on the states
/// (large-angle models); then the emitted code evaluates `A(x, u; p)` where it solves.
pub fn derive(mut l: Lowered, diags: &mut Diagnostics) -> Option<System> {
    let n = l.states.len();
    let zsyms: Vec<SymId> = l.ders.iter().chain(&l.unknowns).copied().collect();
    let g = &mut l.graph;
    let mut sz = Splitter::new(g, &zsyms);
    let mut rows = Rows {
        coef: Vec::new(),
        rest: Vec::new(),
    };
    let start = diags.count();
    for (i, &r) in l.residuals.iter().enumerate() {
        let s = sz.split(g, r);
        if !g.is_num(s.nonlinear, 0.0) {
            let eq = &l.def.equations[i];
            diags.error_range(
                eq.lhs.span,
                eq.rhs.end,
                format!(
                    "this equation is not linear in the derivatives and unknowns (nonlinear part: \
                     {}); write it as (coefficient) * der(x) + (rest)",
                    g.show(s.nonlinear)
                ),
            );
        }
        rows.coef.push(s.linear);
        rows.rest.push(s.constant);
    }
    if diags.count() > start {
        return None;
    }
    if !check_regular(&l.def, g, &rows, &zsyms, diags) {
        return None;
    }
    let state_like: Vec<SymId> = l.states.iter().chain(&l.inputs).copied().collect();
    let (reduced, outputs) = match eliminate_unknowns(g, rows, n, &zsyms, &state_like) {
        Ok(r) => r,
        Err(k) => {
            diags.error(
                l.def.unknowns[k].name.span(),
                format!(
                    "unknown `{}` cannot be eliminated: after the other unknowns, no equation \
                     contains it",
                    l.def.unknowns[k].name
                ),
            );
            return None;
        }
    };
    let mut xu = DepCache::new(g, |s| state_like.contains(&s));
    let state_dependent_mass = reduced.coef.iter().flatten().any(|&c| xu.depends(g, c));
    let rem = reduced.rest.clone();
    let (b, v) = split_linear(g, &l.states, &l.inputs, &rem);
    let xs = (&l.states[..], &l.inputs[..], &l.ders[..]);
    let (drem_dx, drem_du) = jacobians(g, xs, &reduced.coef, &rem);
    let mass = mass_blocks(g, &reduced.coef);
    let syms = [&l.states[..], &l.inputs[..], &l.ders[..]];
    let param_derivatives = param_derivatives(g, syms, &l.params, &reduced.coef, &drem_dx);
    let mut g = std::mem::take(&mut l.graph);
    let ys = closed_outputs(&mut g, &l, &outputs);
    let output_jacobians = output_jacobians(&mut g, &l, &ys);
    l.graph = g;
    Some(System {
        output_jacobians,
        mass,
        param_derivatives,
        a: reduced.coef,
        b,
        v,
        rem,
        drem_dx,
        drem_du,
        state_dependent_mass,
        outputs,
        lowered: l,
    })
}

/// Rule: the coefficient matrix of the derivatives and unknowns is regular: every column is
/// matched by some equation (structural regularity), and no equation's row is a combination
/// of the rows before it at every point tried. Reports on the undetermined names or the
/// dependent equation; returns whether the rule holds.
fn check_regular(
    def: &ModelDef,
    g: &Graph,
    rows: &Rows,
    zsyms: &[SymId],
    diags: &mut Diagnostics,
) -> bool {
    let (n, nk) = (def.states.len(), def.unknowns.len());
    let missing = unmatched_columns(g, rows, n + nk);
    if !missing.is_empty() {
        // Column j is the symbol zsyms[j]: `der(state)` for j < n, else an unknown.
        let names: Vec<String> = missing
            .iter()
            .map(|&j| g.sym_name(zsyms[j]).to_string())
            .collect();
        for (&j, what) in missing.iter().zip(&names) {
            let span = if j < n {
                def.states[j].name.span()
            } else {
                def.unknowns[j - n].name.span()
            };
            diags.error(
                span,
                format!(
                    "the coefficient matrix of the derivatives and unknowns is structurally \
                     singular: no equation is left to determine `{what}` (undetermined: {}); each \
                     state needs an equation containing its der(), each unknown one it enters",
                    names.join(", ")
                ),
            );
        }
        return false;
    }
    if let Some(i) = dependent_equation(g, rows) {
        let eq = &def.equations[i];
        let names: Vec<String> = (0..n + nk)
            .filter(|&j| !g.is_num(rows.coef[i][j], 0.0))
            .map(|j| format!("`{}`", g.sym_name(zsyms[j])))
            .collect();
        diags.error_range(
            eq.lhs.span,
            eq.rhs.end,
            format!(
                "the equations do not determine the derivatives and unknowns: the coefficient \
                 matrix is singular, because the coefficients of {} in this equation are a \
                 combination of those in the equations before it (for every parameter value \
                 tried); replace this equation by one that is independent of the others",
                if names.is_empty() {
                    "the derivatives and unknowns".to_string()
                } else {
                    names.join(", ")
                }
            ),
        );
        return false;
    }
    true
}

/// The `B`/`V` split of the residuals `rem`: `B(p)` the coefficients of the states in the
/// part linear in them, `V = B x − R` the rest.
fn split_linear(
    g: &mut Graph,
    states: &[SymId],
    inputs: &[SymId],
    rem: &[ExprId],
) -> (Vec<Vec<ExprId>>, Vec<ExprId>) {
    let n = states.len();
    let mut sx = Splitter::new(g, states);
    let mut b = Vec::with_capacity(n);
    let mut v = Vec::with_capacity(n);
    // `B = B(p)`: of a state's coefficient that depends on an input (`(k + F) * x`) only the
    // input-free part (`k`) is an entry of `B` (`linear_matrix` takes the parameters only);
    // the rest (`F * x`) stays in `V(x, u)`.
    let mut su = Splitter::new(g, inputs);
    for &r in rem {
        let mut s = sx.split(g, r);
        let mut rest = vec![s.constant, s.nonlinear];
        for (j, c) in s.linear.iter_mut().enumerate() {
            if su.depends(g, *c) {
                let free = su.split(g, *c).constant;
                let on_u = g.neg(free);
                let on_u = g.add(&[*c, on_u]);
                let xj = g.sym(states[j]);
                rest.push(g.mul(&[on_u, xj]));
                *c = free;
            }
        }
        b.push(s.linear);
        let kn = g.add(&rest);
        v.push(g.neg(kn));
    }
    (b, v)
}

/// [`ParamDerivatives`] of `A` (`coef`) and `B_eff = ∂F/∂x` (`drem_dx`): the states, inputs
/// and derivatives set to 0 (the equilibrium, where `ẋ = f(0, 0) = 0`), then each entry
/// differentiated by every parameter (a piecewise term switching at the equilibrium is taken
/// at its switching value, as the Jacobian there takes it).
fn param_derivatives(
    g: &mut Graph,
    at_rest: [&[SymId]; 3],
    params: &[SymId],
    coef: &[Vec<ExprId>],
    drem_dx: &[Vec<ExprId>],
) -> ParamDerivatives {
    let zero = g.zero();
    let at_rest: Vec<SymId> = at_rest.concat();
    let n = coef.len();
    let flat: Vec<ExprId> = coef.iter().chain(drem_dx).flatten().copied().collect();
    let at_eq = g.substitute(&flat, &|s| at_rest.contains(&s).then_some(zero));
    let (a0, b0) = at_eq.split_at(n * n);
    let mut da = Vec::with_capacity(params.len());
    let mut db = Vec::with_capacity(params.len());
    for &p in params {
        let mut d = Differentiator::new(p);
        let mut each = |m: &[ExprId]| -> Vec<Vec<ExprId>> {
            m.chunks(n.max(1))
                .map(|row| row.iter().map(|&e| d.diff(g, e)).collect())
                .collect()
        };
        da.push(each(a0));
        db.push(each(b0));
    }
    ParamDerivatives { da, db }
}

/// `∂F/∂x` and `∂F/∂u` for `F = A ẋ + R`, with `ẋ` held fixed.
fn jacobians(
    g: &mut Graph,
    (states, inputs, ders): (&[SymId], &[SymId], &[SymId]),
    coef: &[Vec<ExprId>],
    rem: &[ExprId],
) -> (Vec<Vec<ExprId>>, Vec<Vec<ExprId>>) {
    let n = states.len();
    // F = A(x, u) ẋ + R(x, u), differentiated with ẋ held fixed: ∂f/∂x = −A⁻¹ ∂F/∂x. With a
    // constant A the ẋ terms vanish and ∂F/∂x = ∂R/∂x.
    let full: Vec<ExprId> = (0..n)
        .map(|i| {
            let mut terms = vec![rem[i]];
            for j in 0..n {
                let dj = g.sym(ders[j]);
                terms.push(g.mul(&[coef[i][j], dj]));
            }
            g.add(&terms)
        })
        .collect();
    let mut drem_dx = vec![Vec::with_capacity(n); n];
    for &x in states {
        let mut d = Differentiator::new(x);
        for (i, &r) in full.iter().enumerate() {
            drem_dx[i].push(d.diff(g, r));
        }
    }
    let mut drem_du = vec![Vec::with_capacity(inputs.len()); n];
    for &u in inputs {
        let mut d = Differentiator::new(u);
        for (i, &r) in full.iter().enumerate() {
            drem_du[i].push(d.diff(g, r));
        }
    }
    (drem_dx, drem_du)
}
