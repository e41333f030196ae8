//! The structural sparsity of `∂ẋ/∂(x, u)`, for the `dependencies` of the FMU's
//! `ModelStructure`: which states and inputs each derivative can depend on, read off the
//! derived system (`A ẋ + R(x, u) = 0`) without evaluating it.

use codegen::derive::System;
use codegen::expr::DepCache;

/// For each state derivative `ẋ_c` (in state order), the states (indices `0..n`) and inputs
/// (indices `n..n + nu`) it may depend on, ascending.
///
/// A unit row `ẋ_c = −R_i` depends on what `R_i` depends on. The other rows are solved
/// together, so each of their derivatives may depend on everything any of those rows depends
/// on: their `R`, and the unit-row derivatives their `A` entries couple in. A mass matrix that
/// depends on the state or the inputs makes every derivative depend on every state and input.
/// The result is a superset of the true pattern (FMI allows listing a dependency that is
/// numerically zero), and exact for the unit rows.
pub fn derivative_dependencies(sys: &System) -> Vec<Vec<usize>> {
    let l = &sys.lowered;
    let g = &l.graph;
    let n = l.states.len();
    let nu = l.inputs.len();
    let all: Vec<usize> = (0..n + nu).collect();
    if sys.state_dependent_mass {
        return vec![all; n];
    }
    let syms: Vec<_> = l.states.iter().chain(&l.inputs).copied().collect();
    let mut caches: Vec<DepCache> = syms
        .iter()
        .map(|&s| DepCache::new(g, move |t| t == s))
        .collect();
    let mut rows: Vec<Vec<bool>> = sys
        .rem
        .iter()
        .map(|&r| caches.iter_mut().map(|c| c.depends(g, r)).collect())
        .collect();
    // R may mention ẋ only when A depends on the state (handled above); be safe anyway.
    let mut der_cache = DepCache::new(g, |t| l.ders.contains(&t));
    if sys.rem.iter().any(|&r| der_cache.depends(g, r)) {
        return vec![all; n];
    }
    let mut deps: Vec<Vec<bool>> = vec![vec![false; n + nu]; n];
    for &(i, c) in &sys.mass.unit {
        deps[c] = rows[i].clone();
    }
    let mut block = vec![false; n + nu];
    for &o in &sys.mass.other_rows {
        for (b, r) in block.iter_mut().zip(&rows[o]) {
            *b |= *r;
        }
        for &(_, c) in &sys.mass.unit {
            if !g.is_num(sys.a[o][c], 0.0) {
                let d = deps[c].clone();
                for (b, r) in block.iter_mut().zip(&d) {
                    *b |= *r;
                }
            }
        }
    }
    for &c in &sys.mass.other_cols {
        deps[c] = block.clone();
    }
    rows.clear();
    deps.into_iter()
        .map(|d| (0..n + nu).filter(|&k| d[k]).collect())
        .collect()
}
