//! Common-subexpression elimination for emission: which nodes of a set of roots get their own
//! `let` binding.
//!
//! Hash-consing already makes equal subexpressions one node; this pass counts how often each
//! node is used by the roots and by other used nodes. A node used more than once (and every
//! switching condition, which the emitted `if` chain tests twice) is bound once and referred
//! to by name; a node used once is inlined. Bindings come in id order, which is topological.
//! A node whose inlined expression would nest deeper than [`MAX_INLINE_DEPTH`] is bound as
//! well, so that no emitted expression is deeply nested (`sin(sin(sin(…)))` 3,000 deep, or a
//! chain of 7,000 `let`s): the emitter, `syn`, `prettyplease` and rustc then never recurse
//! deeply, however the model nests. A sum or product is written out as a chain `a + b + c …`,
//! which Rust parses as a left-deep tree as deep as the chain is long; the emitter cuts chains
//! longer than [`MAX_CHAIN`] into partial results, and the depth counted here is that of the
//! chain as written.

use crate::expr::{ExprId, Graph, Node};

/// The deepest nesting of nodes written out inline in one emitted expression.
pub const MAX_INLINE_DEPTH: u32 = 48;

/// The most operands of one `+`/`-` or `*` chain in one emitted expression (the emitter binds
/// the partial result of a longer chain to a name, see `emit`).
pub const MAX_CHAIN: usize = 32;

/// The nodes to bind, in emission order, and a lookup of which are bound.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Bound nodes, in increasing id (children before parents).
    pub bound: Vec<ExprId>,
    is_bound: Vec<bool>,
}

impl Plan {
    /// Whether `id` is bound to a name.
    pub fn is_bound(&self, id: ExprId) -> bool {
        self.is_bound.get(id.index()).copied().unwrap_or(false)
    }
}

/// Plans the bindings for evaluating all of `roots`.
pub fn plan(g: &Graph, roots: &[ExprId]) -> Plan {
    plan_with(g, roots, &|_| false, None)
}

/// [`plan`] for a staged body (see `emit::walk::body_staged`): the nodes for which `stop` holds
/// are values computed elsewhere (leaves here: neither bound nor descended into), and every
/// reached node that `also` binds is bound too, so that a walk keyed to `also` finds each of
/// them bound where `also`'s walk did.
pub fn plan_with(
    g: &Graph,
    roots: &[ExprId],
    stop: &dyn Fn(ExprId) -> bool,
    also: Option<&Plan>,
) -> Plan {
    let Some(max) = roots.iter().max() else {
        return Plan {
            bound: vec![],
            is_bound: vec![],
        };
    };
    let len = max.index() + 1;
    let mut uses = vec![0u32; len];
    let mut reached = vec![false; len];
    for &r in roots {
        uses[r.index()] += 1;
        reached[r.index()] = true;
    }
    let mut force = vec![false; len];
    for i in (0..len).rev() {
        if !reached[i] {
            continue;
        }
        let id = ExprId::from_index(i);
        if stop(id) {
            continue;
        }
        if let Node::Switch { c, .. } = g.node(id) {
            force[c.index()] = true;
        }
        for c in g.children(id) {
            uses[c.index()] += 1;
            reached[c.index()] = true;
        }
    }
    let mut bound = Vec::new();
    let mut is_bound = vec![false; len];
    // The nesting depth of each node as written out: 1 for a leaf or a bound node's name.
    let mut depth = vec![1u32; len];
    for i in 0..len {
        if !reached[i] {
            continue;
        }
        let id = ExprId::from_index(i);
        if stop(id) {
            continue;
        }
        // A sum or product of k operands is a chain of (at most `MAX_CHAIN`) binary operators.
        let chain = match g.node(id) {
            Node::Add(ts) | Node::Mul(ts) => ts.len().clamp(1, MAX_CHAIN) as u32,
            _ => 1,
        };
        depth[i] = chain
            + g.children(id)
                .iter()
                .map(|c| {
                    if is_bound[c.index()] {
                        1
                    } else {
                        depth[c.index()]
                    }
                })
                .max()
                .unwrap_or(0);
        // Leaves, and a negated symbol (as cheap to write out as to name), are never bound.
        let leaf = match g.node(id) {
            Node::Num(_) | Node::Sym(_) => true,
            Node::Mul(fs) => {
                fs.len() == 2 && g.is_num(fs[0], -1.0) && matches!(g.node(fs[1]), Node::Sym(_))
            }
            _ => false,
        };
        let also_bound = also.is_some_and(|p| p.is_bound(id));
        if !leaf && (uses[i] >= 2 || force[i] || also_bound || depth[i] > MAX_INLINE_DEPTH) {
            bound.push(id);
            is_bound[i] = true;
        }
    }
    Plan { bound, is_bound }
}
