//! Seeded property tests of the symbolic engine over random expression trees in `x, y, z`.
//!
//! A tree is generated as this file's own small syntax tree [`E`], rendered to DSL text and
//! parsed into a [`Graph`]. The tree is also evaluated directly by [`ev`] (plain `f64`
//! arithmetic on the unsimplified tree, independent of the engine), which returns, with the
//! value, a first-order running bound on its rounding error. The properties:
//!
//! - (a) simplification preserves the value: `Graph::eval` of the canonical graph equals the
//!   direct evaluation;
//! - (b) `Graph::substitute` preserves the value: `f[v := s]` at a point equals `f` at the point
//!   with `v` set to the value of `s`;
//! - (c) CSE preserves the value: interpreting a `cse::plan` (bound nodes in order into a table,
//!   then the roots from the table) gives bit for bit the value of a plain tree walk, and the
//!   plan binds exactly the shared nodes and switching conditions;
//! - (d) `diff` matches Richardson-extrapolated central finite differences of the direct
//!   evaluation, away from switching points and kinks;
//! - (e) `linear::Splitter`: `K + Σ_j L_j v_j + N == f`, and `K`, `L_j` do not contain the `v_j`.
//!
//! Domains: `ln`, `sqrt`, fractional and negative powers and symbolic exponents only take
//! positive subexpressions (see [`positive`]), divisions only divide by them, and symbolic
//! exponents are bounded (`sin(e)`, `atan(e)`), so no value is NaN by construction. Points are
//! drawn from `[-2, 2]³`.
//!
//! Tolerances. Two floating-point evaluations of one real function differ by at most the sum of
//! their rounding errors. [`ev`] bounds the direct tree's error to first order, giving every
//! operand a relative perturbation of `u = 2⁻⁵³` (so the bound scales with the magnitudes that
//! are summed, not only with the result, and so also covers the canonical form's differently
//! ordered rounding); values are compared within [`ROUNDING_FACTOR`] times that bound. For (e),
//! whose split expands sums, products and integer powers, `u` times the magnitude of the
//! expanded form (`Val::mag`) is added to the bound. A point is skipped when a switching
//! function, `sign` or `abs` argument is within [`SWITCH_MARGIN`] times its own error bound of
//! zero (the two evaluations could take different branches there), or when the direct value is
//! not usable as a reference (not finite, above [`HUGE`], or with fewer than six correct digits
//! by its bound). Every property asserts that at least [`MIN_CHECKED`] of its points were
//! checked, so skipping cannot hollow a test out; the finite-difference check (d) states its own
//! tolerance.
//!
//! Every runner is seeded (`TestRng::from_seed(ChaCha, [seed; 32])`, seed per property) and has
//! no failure persistence, so a failure reproduces on every machine by rerunning the test.

mod properties_support;

use codegen::cse;
use codegen::diff::diff;
use codegen::expr::{Node, SymId, pow_eval};
use codegen::linear::Splitter;
use codegen::text::parse_expr;
use codegen::{ExprId, Graph};
use properties_support::*;
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use std::collections::HashMap;

/// (a) The canonical graph evaluates to the value of the unsimplified tree.
#[test]
fn simplification_preserves_the_value() {
    run("simplification", 1, (expr(), points()), |(e, pts), t| {
        let p = parse(&e)?;
        for x in &pts {
            let mut k = Trace::new(0);
            let d = ev(&e, x, &mut k);
            if !usable(d) || !k.separated() {
                t.skip();
                continue;
            }
            t.check();
            let got = p.g.eval(p.id, &env(&p.syms, x));
            prop_assert!(
                (got - d.v).abs() <= ROUNDING_FACTOR * d.err,
                "`{}` at {x:?}: direct {} (error bound {:e}), canonical `{}` gives {got}",
                render(&e),
                d.v,
                d.err,
                p.g.show(p.id)
            );
        }
        Ok(())
    });
}

/// (b) Substituting `s` for a symbol, then evaluating, equals evaluating with the symbol set to
/// the value of `s`.
#[test]
fn substitution_preserves_the_value() {
    let strategy = (expr(), expr(), 0..3usize, points());
    run("substitution", 2, strategy, |(e, s, var, pts), t| {
        let mut p = parse(&e)?;
        let s_text = render(&s);
        let sid = parse_expr(&mut p.g, &s_text)
            .map_err(|m| TestCaseError::fail(format!("`{s_text}` does not parse: {m}")))?;
        let vs = p.syms[var];
        let sub = p.g.substitute(&[p.id], &|q| (q == vs).then_some(sid))[0];
        let reference = replace(&e, var, &s);
        for x in &pts {
            let mut k = Trace::new(0);
            let d = ev(&reference, x, &mut k);
            if !usable(d) || !k.separated() {
                t.skip();
                continue;
            }
            t.check();
            let got = p.g.eval(sub, &env(&p.syms, x));
            let mut y = *x;
            y[var] = p.g.eval(sid, &env(&p.syms, x));
            let want = p.g.eval(p.id, &env(&p.syms, &y));
            prop_assert!(
                (got - want).abs() <= ROUNDING_FACTOR * d.err,
                "`{}` with {} := `{s_text}` at {x:?}: substituted `{}` gives {got}, \
                 evaluating with {} = {} gives {want} (error bound {:e})",
                render(&e),
                NAMES[var],
                p.g.show(sub),
                NAMES[var],
                y[var],
                d.err
            );
        }
        Ok(())
    });
}

/// The value of one node from the values of its children, exactly as `Graph::eval` computes it
/// (so the CSE comparison can be bit for bit).
fn apply(
    g: &Graph,
    id: ExprId,
    env: &dyn Fn(SymId) -> f64,
    child: &mut dyn FnMut(ExprId) -> f64,
) -> f64 {
    match g.node(id) {
        Node::Num(b) => f64::from_bits(*b),
        Node::Sym(s) => env(*s),
        Node::Add(ts) => ts.iter().map(|&t| child(t)).sum(),
        Node::Mul(ts) => ts.iter().map(|&t| child(t)).product(),
        Node::Pow(a, b) => {
            let (a, b) = (child(*a), child(*b));
            pow_eval(a, b)
        }
        Node::Call(f, a) => f.eval(child(*a)),
        Node::Switch { c, pos, zero, neg } => {
            let cv = child(*c);
            if cv > 0.0 {
                child(*pos)
            } else if cv < 0.0 {
                child(*neg)
            } else {
                child(*zero)
            }
        }
    }
}

/// A plain recursive tree walk (no sharing).
fn walk(g: &Graph, id: ExprId, env: &dyn Fn(SymId) -> f64) -> f64 {
    apply(g, id, env, &mut |c| walk(g, c, env))
}

/// A value from the plan's table if the node is bound, else computed in place.
fn from_table(
    g: &Graph,
    id: ExprId,
    env: &dyn Fn(SymId) -> f64,
    table: &HashMap<ExprId, f64>,
) -> Result<f64, String> {
    if let Some(&v) = table.get(&id) {
        return Ok(v);
    }
    let mut missing = Ok(());
    let v = apply(g, id, env, &mut |c| match from_table(g, c, env, table) {
        Ok(v) => v,
        Err(m) => {
            missing = Err(m);
            f64::NAN
        }
    });
    missing.map(|()| v)
}

/// The roots evaluated as the emitted code does: the plan's bindings in order, each computed
/// from the table of the earlier ones, then the roots.
fn interpret_plan(
    g: &Graph,
    plan: &cse::Plan,
    roots: &[ExprId],
    env: &dyn Fn(SymId) -> f64,
) -> Result<Vec<f64>, String> {
    let mut table = HashMap::new();
    for &b in &plan.bound {
        // Compute the bound node itself from its children (it is not in the table yet).
        let mut missing = Ok(());
        let v = apply(g, b, env, &mut |c| match from_table(g, c, env, &table) {
            Ok(v) => v,
            Err(m) => {
                missing = Err(m);
                f64::NAN
            }
        });
        missing?;
        table.insert(b, v);
    }
    roots
        .iter()
        .map(|&r| from_table(g, r, env, &table))
        .collect()
}

/// Use counts of the nodes reachable from `roots` (each root counts once per listing, each
/// edge of a reached node once), and the switching conditions among them.
fn uses(g: &Graph, roots: &[ExprId]) -> (HashMap<ExprId, u32>, Vec<ExprId>) {
    let mut count: HashMap<ExprId, u32> = HashMap::new();
    let mut conds = Vec::new();
    let mut stack: Vec<ExprId> = Vec::new();
    for &r in roots {
        let c = count.entry(r).or_insert(0);
        *c += 1;
        if *c == 1 {
            stack.push(r);
        }
    }
    while let Some(id) = stack.pop() {
        if let Node::Switch { c, .. } = g.node(id) {
            conds.push(*c);
        }
        for ch in g.children(id) {
            let c = count.entry(ch).or_insert(0);
            *c += 1;
            if *c == 1 {
                stack.push(ch);
            }
        }
    }
    (count, conds)
}

/// (c) A CSE plan of `f` and its gradient evaluates bit for bit like a plain tree walk, and
/// binds exactly the non-leaf nodes (other than negated symbols) that are used twice or are
/// switching conditions.
#[test]
fn cse_plan_preserves_the_value() {
    run("cse", 3, (expr(), points()), |(e, pts), t| {
        let mut p = parse(&e)?;
        let mut roots = vec![p.id];
        for &s in &p.syms[..2] {
            roots.push(diff(&mut p.g, p.id, s));
        }
        let g = &p.g;
        let plan = cse::plan(g, &roots);
        prop_assert!(
            plan.bound.windows(2).all(|w| w[0] < w[1]),
            "bindings not in increasing id order: {:?}",
            plan.bound
        );
        let (count, conds) = uses(g, &roots);
        for (&id, &n) in &count {
            // Leaves and negated symbols (`-x`) are never bound: writing them out is as cheap.
            let leaf = match g.node(id) {
                Node::Num(_) | Node::Sym(_) => true,
                Node::Mul(fs) => {
                    fs.len() == 2 && g.is_num(fs[0], -1.0) && matches!(g.node(fs[1]), Node::Sym(_))
                }
                _ => false,
            };
            let should = !leaf && (n >= 2 || conds.contains(&id));
            prop_assert_eq!(
                plan.is_bound(id),
                should,
                "`{}` used {} times (switching condition: {}) in `{}`",
                g.show(id),
                n,
                conds.contains(&id),
                render(&e)
            );
        }
        for &b in &plan.bound {
            prop_assert!(
                count.contains_key(&b),
                "bound node `{}` is not reachable",
                g.show(b)
            );
        }
        for x in &pts {
            t.check();
            let en = env(&p.syms, x);
            let want: Vec<f64> = roots.iter().map(|&r| walk(g, r, &en)).collect();
            let got = interpret_plan(g, &plan, &roots, &en).map_err(TestCaseError::fail)?;
            let engine = g.eval_many(&roots, &en);
            for i in 0..roots.len() {
                let same =
                    |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
                prop_assert!(
                    same(got[i], want[i]) && same(engine[i], want[i]),
                    "root {i} `{}` of `{}` at {x:?}: plan {}, tree walk {}, eval_many {}",
                    g.show(roots[i]),
                    render(&e),
                    got[i],
                    want[i],
                    engine[i]
                );
            }
        }
        Ok(())
    });
}

/// The largest change of any subexpression over a finite-difference step: the step is
/// `H_MAX / max(1, s)`, where `s` is the largest `|∂u/∂v|` of a subexpression `u` at the point
/// (from the forward-mode slopes of [`ev`]), so no function's argument moves by more than
/// `H_MAX` and the differences resolve the function.
const H_MAX: f64 = 1e-3;
/// Relative tolerance of the derivative check, on top of the rounding term.
const FD_REL: f64 = 1e-6;

/// The central difference `(f(x+h) − f(x−h)) / 2h` in direction `var`, with the larger error
/// bound of the two evaluations, or `None` if a switching argument is not on the side it has at
/// `x` (signature `sig`) or a value is not usable.
fn central(e: &E, x: &[f64; 3], var: usize, h: f64, sig: &[bool]) -> Option<(f64, f64)> {
    let mut vals = [0.0; 2];
    let mut err: f64 = 0.0;
    for (i, s) in [1.0, -1.0].into_iter().enumerate() {
        let mut y = *x;
        y[var] += s * h;
        let mut t = Trace::new(var);
        let d = ev(e, &y, &mut t);
        if !usable(d) || !t.separated() || t.signature() != sig {
            return None;
        }
        vals[i] = d.v;
        err = err.max(d.err);
    }
    Some(((vals[0] - vals[1]) / (2.0 * h), err))
}

/// (d) `diff` agrees with finite differences of the direct evaluation.
///
/// The reference is Richardson's extrapolation `R(h) = (4 D(h/2) − D(h)) / 3` of central
/// differences `D`, with truncation error `O(h⁴)`, at the step `h` of [`H_MAX`] and at `h/2`.
/// The tolerance is `FD_REL · max(1, |R(h/2)|) + 8 e / (h/4)`, where `e` is the largest error
/// bound of the evaluations of `f` (the rounding error of a difference is `e / step`, and the
/// extrapolation combines at most 3 of them with weights summing to less than 8). A point is
/// skipped when `R(h)` and `R(h/2)` differ by more than the tolerance (the function is not
/// resolved at that scale) or when any switching argument changes side within `h` of it.
#[test]
fn derivatives_match_finite_differences() {
    run(
        "derivatives",
        4,
        (expr(), 0..3usize, points()),
        |(e, var, pts), t| {
            let mut p = parse(&e)?;
            let d = diff(&mut p.g, p.id, p.syms[var]);
            for x in &pts {
                let mut tr = Trace::new(var);
                let f = ev(&e, x, &mut tr);
                if !usable(f) || !tr.separated() {
                    t.skip();
                    continue;
                }
                let sig = tr.signature();
                let h = H_MAX / tr.max_slope.max(1.0);
                if !(h > 0.0 && h.is_finite()) {
                    t.skip();
                    continue;
                }
                let steps = [h, h / 2.0, h / 4.0].map(|s| central(&e, x, var, s, &sig));
                let [Some(d1), Some(d2), Some(d4)] = steps else {
                    t.skip();
                    continue;
                };
                let r1 = (4.0 * d2.0 - d1.0) / 3.0;
                let r2 = (4.0 * d4.0 - d2.0) / 3.0;
                let err = d1.1.max(d2.1).max(d4.1).max(f.err);
                let tol = FD_REL * r2.abs().max(1.0) + 8.0 * err / (h / 4.0);
                // Written so that a NaN difference counts as not resolved.
                let resolved = (r1 - r2).abs() <= tol;
                if !resolved {
                    t.skip();
                    continue;
                }
                t.check();
                let got = p.g.eval(d, &env(&p.syms, x));
                prop_assert!(
                    (got - r2).abs() <= tol,
                    "d/d{} `{}` at {x:?}: symbolic `{}` = {got}, finite differences {r2} \
                     (step {h:e}, tol {tol:e})",
                    NAMES[var],
                    render(&e),
                    p.g.show(d)
                );
            }
            Ok(())
        },
    );
}

/// Whether `id` contains one of `vars`.
fn mentions(g: &Graph, id: ExprId, vars: &[SymId]) -> bool {
    let mut seen = vec![false; g.len()];
    let mut stack = vec![id];
    while let Some(n) = stack.pop() {
        if std::mem::replace(&mut seen[n.index()], true) {
            continue;
        }
        if let Node::Sym(s) = g.node(n)
            && vars.contains(s)
        {
            return true;
        }
        stack.extend(g.children(n));
    }
    false
}

/// (e) `Splitter` over `x` (or `x, y`): `K + Σ L_j v_j + N == f`, `K` and `L_j` free of the
/// variables.
#[test]
fn linear_split_reassembles_the_expression() {
    run(
        "splitter",
        5,
        (expr(), 1..3usize, points()),
        |(e, nv, pts), t| {
            let mut p = parse(&e)?;
            let vars: Vec<SymId> = p.syms[..nv].to_vec();
            let mut sp = Splitter::new(&p.g, &vars);
            let s = sp.split(&mut p.g, p.id);
            prop_assert_eq!(s.linear.len(), nv);
            let g = &p.g;
            prop_assert!(
                !mentions(g, s.constant, &vars),
                "K = `{}` of `{}` depends on the variables",
                g.show(s.constant),
                render(&e)
            );
            for (j, &l) in s.linear.iter().enumerate() {
                prop_assert!(
                    !mentions(g, l, &vars),
                    "L_{j} = `{}` of `{}` depends on the variables",
                    g.show(l),
                    render(&e)
                );
            }
            for x in &pts {
                let d = ev(&e, x, &mut Trace::new(0));
                if !usable(d) || !d.mag.is_finite() {
                    t.skip();
                    continue;
                }
                t.check();
                let en = env(&p.syms, x);
                let f = g.eval(p.id, &en);
                let mut sum = g.eval(s.constant, &en) + g.eval(s.nonlinear, &en);
                for (j, &l) in s.linear.iter().enumerate() {
                    sum += g.eval(l, &en) * x[j];
                }
                prop_assert!(
                    (sum - f).abs() <= ROUNDING_FACTOR * (d.err + U * d.mag),
                    "`{}` at {x:?}: f = {f}, K + L v + N = {sum} (K = `{}`, L = [{}], N = `{}`)",
                    render(&e),
                    g.show(s.constant),
                    s.linear
                        .iter()
                        .map(|&l| g.show(l).to_string())
                        .collect::<Vec<_>>()
                        .join(", "),
                    g.show(s.nonlinear)
                );
            }
            Ok(())
        },
    );
}

/// (f) `g.show(f)` parses back to `f` in the same graph: the canonical form does not depend
/// on the order in which an expression was built.
#[test]
fn display_round_trips() {
    run("display", 6, expr(), |e, t| {
        let mut p = parse(&e)?;
        let shown = p.g.show(p.id).to_string();
        let back = parse_expr(&mut p.g, &shown)
            .map_err(|m| TestCaseError::fail(format!("`{shown}` does not parse: {m}")))?;
        t.check();
        prop_assert_eq!(
            back,
            p.id,
            "`{}` shows as `{}`, which parses to `{}`",
            render(&e),
            shown,
            p.g.show(back)
        );
        Ok(())
    });
}
