//! Emission of plain Rust for a derived [`System`]: the `Params` struct, the model's unit struct
//! with statically sized evaluation functions over nalgebra, and its `ctc_runtime::Model` impl.
//!
//! The macro and the file generator both call [`emit`]; the generator only formats the tokens.
//! Emitted paths are fully qualified (`::ctc_runtime::...`, `::core::...`), so user code that
//! shadows `Result`, `Option` or `Vec` does not break it, and nothing allocates on the heap.
//! Locals are hygienic by construction ([`crate::names`]): a user's name `k` is bound as `_k`,
//! the emitter's own locals begin with `__` or are fixed names no user name becomes.

use crate::cse::{self, MAX_CHAIN, Plan};
use crate::derive::System;
use crate::expr::{ExprId, Graph, Node, SymId};
use crate::lower::Requirement;
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};
use std::collections::{BTreeSet, HashMap};

/// Emission choices that differ between the macro and the generated crate.
#[derive(Clone, Debug, Default)]
pub struct EmitOptions {
    /// Derive serde traits on `Params` behind the emitting crate's `serde` feature.
    pub serde_feature: bool,
}

/// `PacejkaStm` → `pacejka_stm`.
pub fn snake_case(name: &str) -> String {
    let mut out = String::new();
    let chars: Vec<char> = name.chars().collect();
    for (i, &c) in chars.iter().enumerate() {
        if c.is_uppercase() {
            let prev_lower =
                i > 0 && (chars[i - 1].is_lowercase() || chars[i - 1].is_ascii_digit());
            let next_lower = chars.get(i + 1).is_some_and(|n| n.is_lowercase());
            if i > 0 && (prev_lower || next_lower) && !out.ends_with('_') {
                out.push('_');
            }
            out.extend(c.to_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}

/// Precedence of an emitted expression, for minimal parentheses.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    /// An `if` expression: parenthesised whenever it is an operand.
    If,
    /// `a + b`
    Sum,
    /// `a * b`
    Product,
    /// `-a`
    Unary,
    /// names, literals, calls
    Atom,
}

struct Code {
    ts: TokenStream,
    prec: Prec,
}

fn wrap(c: Code, min: Prec) -> TokenStream {
    let ts = c.ts;
    if c.prec < min { quote!((#ts)) } else { ts }
}

fn lit(v: f64) -> TokenStream {
    let l = Literal::f64_unsuffixed(v.abs());
    if v < 0.0 { quote!(-#l) } else { quote!(#l) }
}

/// Emits straight-line code for a set of roots.
struct Emitter<'a> {
    g: &'a Graph,
    names: &'a HashMap<SymId, Ident>,
    plan: Plan,
    temps: HashMap<ExprId, Ident>,
    used: BTreeSet<SymId>,
    /// `let`s of partial results of long chains (see [`Emitter::chain`]), written before the
    /// binding or root that needs them.
    pending: Vec<TokenStream>,
    /// Partial results named so far (`__s0`, `__s1`, …).
    partials: usize,
}

impl<'a> Emitter<'a> {
    fn new(g: &'a Graph, names: &'a HashMap<SymId, Ident>, roots: &[ExprId]) -> Self {
        let plan = cse::plan(g, roots);
        Self {
            g,
            names,
            plan,
            temps: HashMap::new(),
            used: BTreeSet::new(),
            pending: Vec::new(),
            partials: 0,
        }
    }

    /// `first op₁ x₁ op₂ x₂ …` for operators of one precedence (left-associative), each of
    /// `rest` an operator and its operand: at most [`MAX_CHAIN`] operands per expression. A
    /// longer chain is cut into `let __sK = …;` partial results, each the first operand of the
    /// next piece, so it is evaluated in the same order as written out at once, while rustc
    /// (whose passes recurse along the left-deep chain) never sees it nested deeper.
    fn chain(&mut self, first: TokenStream, rest: Vec<TokenStream>) -> TokenStream {
        let mut acc = first;
        let mut n = 1;
        for r in rest {
            if n == MAX_CHAIN {
                let name = format_ident!("__s{}", self.partials);
                self.partials += 1;
                self.pending.push(quote!(let #name = #acc;));
                acc = quote!(#name);
                n = 1;
            }
            acc.extend(r);
            n += 1;
        }
        acc
    }

    /// The `let` bindings of shared subexpressions, in order.
    fn bindings(&mut self) -> Vec<TokenStream> {
        let bound = self.plan.bound.clone();
        let mut out = Vec::with_capacity(bound.len());
        for (k, id) in bound.into_iter().enumerate() {
            let code = self.node(id).ts;
            let name = format_ident!("__t{}", k);
            out.append(&mut self.pending);
            out.push(quote!(let #name = #code;));
            self.temps.insert(id, name);
        }
        out
    }

    fn expr(&mut self, id: ExprId) -> Code {
        if let Some(t) = self.temps.get(&id) {
            return Code {
                ts: quote!(#t),
                prec: Prec::Atom,
            };
        }
        self.node(id)
    }

    fn node(&mut self, id: ExprId) -> Code {
        let g = self.g;
        match g.node(id) {
            Node::Num(b) => {
                let v = f64::from_bits(*b);
                Code {
                    ts: lit(v),
                    prec: if v < 0.0 { Prec::Unary } else { Prec::Atom },
                }
            }
            Node::Sym(s) => {
                self.used.insert(*s);
                let n = &self.names[s];
                Code {
                    ts: quote!(#n),
                    prec: Prec::Atom,
                }
            }
            Node::Add(ts) => {
                let mut first = TokenStream::new();
                let mut rest = Vec::with_capacity(ts.len().saturating_sub(1));
                for (i, &t) in ts.iter().enumerate() {
                    // A bound term is used by name (with its sign inside the binding).
                    if let Some(name) = self.temps.get(&t) {
                        let name = name.clone();
                        if i == 0 {
                            first = quote!(#name);
                        } else {
                            rest.push(quote!(+ #name));
                        }
                        continue;
                    }
                    let (c, fs) = coef_factors(g, t);
                    if i == 0 {
                        let term = self.term(c, &fs);
                        first = wrap(term, Prec::Sum);
                    } else if c < 0.0 {
                        let term = self.term(-c, &fs);
                        let term = wrap(term, Prec::Product);
                        rest.push(quote!(- #term));
                    } else {
                        let term = self.term(c, &fs);
                        let term = wrap(term, Prec::Product);
                        rest.push(quote!(+ #term));
                    }
                }
                Code {
                    ts: self.chain(first, rest),
                    prec: Prec::Sum,
                }
            }
            Node::Mul(_) => {
                let (c, fs) = coef_factors(g, id);
                self.term(c, &fs)
            }
            Node::Pow(b, e) => {
                if let Some(k) = g.as_num(*e)
                    && k < 0.0
                {
                    return self.term(1.0, &[id]);
                }
                let base = self.expr(*b);
                let base = wrap(base, Prec::Atom);
                let ts = match g.as_num(*e) {
                    // `powi` takes an `i32`: a larger integer power is a `powf`, not truncated.
                    Some(k) if k.fract() == 0.0 && k.abs() <= i32::MAX as f64 => {
                        let k = Literal::i32_unsuffixed(k as i32);
                        quote!(#base.powi(#k))
                    }
                    Some(0.5) => quote!(#base.sqrt()),
                    _ => {
                        let ex = self.expr(*e).ts;
                        quote!(#base.powf(#ex))
                    }
                };
                Code {
                    ts,
                    prec: Prec::Atom,
                }
            }
            Node::Call(f, a) => {
                let arg = self.expr(*a);
                let ts = if matches!(f, crate::expr::Func::Sign) {
                    let arg = arg.ts;
                    quote!(::ctc_runtime::sign(#arg))
                } else {
                    let arg = wrap(arg, Prec::Atom);
                    let m = format_ident!("{}", f.name());
                    quote!(#arg.#m())
                };
                Code {
                    ts,
                    prec: Prec::Atom,
                }
            }
            Node::Switch { c, pos, zero, neg } => {
                let cc = wrap(self.expr(*c), Prec::Sum);
                let p = self.expr(*pos).ts;
                let n = self.expr(*neg).ts;
                let ts = if zero == pos {
                    quote!(if #cc >= 0.0 { #p } else { #n })
                } else if zero == neg {
                    quote!(if #cc > 0.0 { #p } else { #n })
                } else {
                    let z = self.expr(*zero).ts;
                    quote!(if #cc > 0.0 { #p } else if #cc < 0.0 { #n } else { #z })
                };
                Code { ts, prec: Prec::If }
            }
        }
    }

    /// `c * f1 * f2 / (d1 * d2)`: numerator factors, then denominators from negative powers.
    fn term(&mut self, c: f64, fs: &[ExprId]) -> Code {
        let g = self.g;
        let mut num: Vec<TokenStream> = Vec::new();
        let mut den: Vec<TokenStream> = Vec::new();
        if c.abs() != 1.0 || fs.is_empty() {
            num.push(lit(c.abs()));
        }
        // Display order: symbols in declaration order (parameters, states, derivatives,
        // inputs, unknowns — the order they were interned), then temporaries, then the rest.
        let mut fs = fs.to_vec();
        fs.sort_by_key(|&f| {
            let base = match g.node(f) {
                Node::Pow(b, e) if g.as_num(*e).is_some_and(|k| k < 0.0) => *b,
                _ => f,
            };
            match (g.node(base), self.temps.get(&base)) {
                (Node::Sym(s), _) => (0, s.0 as usize),
                (_, Some(_)) => (1, base.index()),
                _ => (2, base.index()),
            }
        });
        for &f in &fs {
            if !self.temps.contains_key(&f)
                && let Node::Pow(b, e) = g.node(f)
                && let Some(k) = g.as_num(*e)
                && k < 0.0
            {
                let base = self.expr(*b);
                if k == -1.0 {
                    den.push(wrap(base, Prec::Unary));
                } else if k.fract() == 0.0 && -k <= i32::MAX as f64 {
                    // Integer powers beyond `i32` go to `powf` below, never truncated.
                    let base = wrap(base, Prec::Atom);
                    let kk = Literal::i32_unsuffixed(-k as i32);
                    den.push(quote!(#base.powi(#kk)));
                } else if k == -0.5 {
                    let base = wrap(base, Prec::Atom);
                    den.push(quote!(#base.sqrt()));
                } else {
                    let base = wrap(base, Prec::Atom);
                    let kk = lit(-k);
                    den.push(quote!(#base.powf(#kk)));
                }
                continue;
            }
            let code = self.expr(f);
            num.push(wrap(code, Prec::Unary));
        }
        if num.is_empty() {
            num.push(lit(1.0));
        }
        let single = num.len() == 1 && den.is_empty();
        let mut num = num.into_iter();
        let first = num.next().expect("one factor");
        let mut ts = self.chain(first, num.map(|n| quote!(* #n)).collect());
        if !den.is_empty() {
            let d = if den.len() == 1 {
                den.pop().expect("one")
            } else {
                let mut den = den.into_iter();
                let first = den.next().expect("two factors");
                let d = self.chain(first, den.map(|x| quote!(* #x)).collect());
                quote!((#d))
            };
            ts.extend(quote!(/ #d));
        }
        if c < 0.0 {
            let prec = if single { Prec::Unary } else { Prec::Product };
            let ts = quote!(-#ts);
            return Code { ts, prec };
        }
        Code {
            ts,
            prec: if single {
                Prec::Atom.min(Prec::Unary)
            } else {
                Prec::Product
            },
        }
    }
}

/// The block structure of a mass matrix for `ctc_runtime::solve_mass`-style solves: the unit
/// rows `(i, c)` (every entry a constant, one 1 and zeros, each 1 in a column of its own:
/// kinematic equations `ẋ_c = …`), and the other rows and the columns no unit row pins.
pub(crate) struct MassBlocks {
    /// `(row, column)` of each unit row, in row order.
    pub unit: Vec<(usize, usize)>,
    /// The rows that are not unit rows.
    pub other_rows: Vec<usize>,
    /// The columns that no unit row pins.
    pub other_cols: Vec<usize>,
}

/// Finds the unit rows of `a` (see [`MassBlocks`]); the Rust and the C emitter share it.
pub(crate) fn mass_blocks(g: &Graph, a: &[Vec<ExprId>]) -> MassBlocks {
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

/// A term as (numeric coefficient, other factors).
pub(crate) fn coef_factors(g: &Graph, t: ExprId) -> (f64, Vec<ExprId>) {
    match g.node(t) {
        Node::Num(b) => (f64::from_bits(*b), vec![]),
        Node::Mul(fs) => match g.as_num(fs[0]) {
            Some(c) => (c, fs[1..].to_vec()),
            None => (1.0, fs.to_vec()),
        },
        _ => (1.0, vec![t]),
    }
}

/// One function body: bindings, then the given assembly of the root expressions.
struct Body {
    lets: Vec<TokenStream>,
    roots: Vec<TokenStream>,
    used: BTreeSet<SymId>,
}

fn body(g: &Graph, names: &HashMap<SymId, Ident>, roots: &[ExprId]) -> Body {
    let mut e = Emitter::new(g, names, roots);
    let mut lets = e.bindings();
    let roots = roots.iter().map(|&r| e.expr(r).ts).collect();
    lets.append(&mut e.pending);
    Body {
        lets,
        roots,
        used: e.used,
    }
}

/// Emits all items of a model.
pub fn emit(sys: &System, opts: &EmitOptions) -> TokenStream {
    let l = &sys.lowered;
    let g = &l.graph;
    let def = &l.def;
    let name = &def.name;
    let params_ty = format_ident!("{}Params", name);
    let n = Literal::usize_unsuffixed(l.states.len());
    let nu = Literal::usize_unsuffixed(l.inputs.len());
    let ny = Literal::usize_unsuffixed(l.unknowns.len());
    let np = Literal::usize_unsuffixed(l.params.len());
    let (n_, nu_) = (l.states.len(), l.inputs.len());
    let vis = if def.public { quote!(pub) } else { quote!() };

    // Local names (hygiene by construction, crate::names): a user name `k`, which begins with
    // a letter, is bound as `_k`; the emitter's own locals begin with `__` (temporaries `__t0`,
    // `__m`, `__r`, `__dr`, `__xd`, derivatives `__d_<state>`) or are fixed names that are
    // never user names (`x`, `u`, `p`, `a`, `s`, `name`, ...). User names themselves appear
    // only as fields of `Params` and in strings.
    let local = |id: &Ident| format_ident!("_{}", id);
    let mut names: HashMap<SymId, Ident> = HashMap::new();
    for (d, &s) in def.params.iter().zip(&l.params) {
        names.insert(s, local(&d.name));
    }
    for (d, &s) in def.states.iter().zip(&l.states) {
        names.insert(s, local(&d.name));
    }
    for (d, &s) in def.states.iter().zip(&l.ders) {
        names.insert(s, format_ident!("__d_{}", d.name));
    }
    for (d, &s) in def.inputs.iter().zip(&l.inputs) {
        names.insert(s, local(&d.name));
    }
    for (d, &s) in def.unknowns.iter().zip(&l.unknowns) {
        names.insert(s, local(&d.name));
    }

    let param_idents: Vec<&Ident> = def.params.iter().map(|d| &d.name).collect();
    let param_strs: Vec<String> = param_idents.iter().map(|i| i.to_string()).collect();
    let state_strs: Vec<String> = def.states.iter().map(|d| d.name.to_string()).collect();
    let input_strs: Vec<String> = def.inputs.iter().map(|d| d.name.to_string()).collect();
    let output_strs: Vec<String> = def.unknowns.iter().map(|d| d.name.to_string()).collect();
    let param_docs: Vec<String> = def.params.iter().map(|d| d.doc.clone()).collect();
    let field_docs: Vec<String> = def
        .params
        .iter()
        .map(|d| {
            if d.doc.is_empty() {
                format!(" Parameter `{}`.", d.name)
            } else {
                format!(" {}", d.doc.replace('\n', "\n "))
            }
        })
        .collect();
    let model_doc_lines: Vec<String> = def.doc.iter().map(|l| format!(" {l}")).collect();
    let model_doc: String = def
        .doc
        .iter()
        .map(|l| format!(" {l}"))
        .collect::<Vec<_>>()
        .join("\n");
    let speed = match l.speed {
        Some(i) => {
            let s = &param_strs[i];
            quote!(::core::option::Option::Some(#s))
        }
        None => quote!(::core::option::Option::None),
    };
    let groups: Vec<TokenStream> = l
        .groups
        .iter()
        .map(|(gname, idx)| {
            let sts: Vec<&String> = idx.iter().map(|&i| &state_strs[i]).collect();
            quote!(::ctc_runtime::StateGroup { name: #gname, states: &[#(#sts),*] })
        })
        .collect();

    // Destructuring of the inputs of a function: only the names its body uses.
    let bind = |used: &BTreeSet<SymId>, with_x: bool, with_u: bool, with_d: bool| -> TokenStream {
        let mut pats = Vec::new();
        let mut vals = Vec::new();
        let (pfields, plocals): (Vec<&Ident>, Vec<&Ident>) = l
            .params
            .iter()
            .zip(&param_idents)
            .filter(|(s, _)| used.contains(s))
            .map(|(s, i)| (*i, &names[s]))
            .unzip();
        if !pfields.is_empty() {
            pats.push(quote!(#params_ty { #(#pfields: #plocals,)* .. }));
            vals.push(quote!(*p));
        }
        let arr = |syms: &[SymId],
                   src: TokenStream,
                   len: &Literal|
         -> Option<(TokenStream, TokenStream)> {
            if !syms.iter().any(|s| used.contains(s)) {
                return None;
            }
            let pats: Vec<TokenStream> = syms
                .iter()
                .map(|s| {
                    if used.contains(s) {
                        let n = &names[s];
                        quote!(#n)
                    } else {
                        quote!(_)
                    }
                })
                .collect();
            Some((quote!([#(#pats),*]), quote!(<[f64; #len]>::from(#src))))
        };
        if with_x && let Some((pt, v)) = arr(&l.states, quote!(*x), &n) {
            pats.push(pt);
            vals.push(v);
        }
        if with_u && let Some((pt, v)) = arr(&l.inputs, quote!(*u), &nu) {
            pats.push(pt);
            vals.push(v);
        }
        if with_d && let Some((pt, v)) = arr(&l.ders, quote!(__xd), &n) {
            pats.push(pt);
            vals.push(v);
        }
        match pats.len() {
            0 => quote!(),
            1 => {
                let (p0, v0) = (&pats[0], &vals[0]);
                quote!(let #p0 = #v0;)
            }
            _ => quote!(let (#(#pats),*) = (#(#vals),*);),
        }
    };

    let matrix_fn = |entries: &[Vec<ExprId>],
                     rows: &Literal,
                     cols: &Literal,
                     xu: bool|
     -> (TokenStream, TokenStream) {
        let mut roots = Vec::new();
        let mut pos = Vec::new();
        for (i, row) in entries.iter().enumerate() {
            for (j, &e) in row.iter().enumerate() {
                if !g.is_num(e, 0.0) {
                    roots.push(e);
                    pos.push((i, j));
                }
            }
        }
        let b = body(g, &names, &roots);
        // Entries with derivative symbols (∂F/∂x of a state-dependent A) need ẋ = f(x, u).
        let needs_d = l.ders.iter().any(|s| b.used.contains(s));
        let mut binds = if needs_d {
            quote!(let __xd = Self::rhs(x, u, p);)
        } else {
            quote!()
        };
        binds.extend(bind(&b.used, xu, xu, needs_d));
        let lets = &b.lets;
        let sets: Vec<TokenStream> = pos
            .iter()
            .zip(&b.roots)
            .map(|((i, j), code)| {
                let (i, j) = (Literal::usize_unsuffixed(*i), Literal::usize_unsuffixed(*j));
                quote!(__m[(#i, #j)] = #code;)
            })
            .collect();
        let mutable = if sets.is_empty() {
            quote!()
        } else {
            quote!(mut)
        };
        (
            binds,
            quote! {
                #(#lets)*
                let #mutable __m = ::ctc_runtime::nalgebra::SMatrix::<f64, #rows, #cols>::zeros();
                #(#sets)*
                __m
            },
        )
    };
    let vector_fn = |entries: &[ExprId]| -> (TokenStream, TokenStream) {
        let b = body(g, &names, entries);
        let binds = bind(&b.used, true, true, false);
        let lets = &b.lets;
        let vals = &b.roots;
        let len = Literal::usize_unsuffixed(entries.len());
        (
            binds,
            quote! {
                #(#lets)*
                ::ctc_runtime::nalgebra::SVector::<f64, #len>::from([#(#vals),*])
            },
        )
    };

    let (a_bind, a_body) = matrix_fn(&sys.a, &n, &n, sys.state_dependent_mass);
    let MassBlocks {
        unit,
        other_rows: other,
        other_cols: other_c,
    } = mass_blocks(g, &sys.a);
    let (nt, nd) = (
        Literal::usize_unsuffixed(unit.len()),
        Literal::usize_unsuffixed(other.len()),
    );
    let unit_rows = unit.iter().map(|&(i, c)| {
        let (i, c) = (Literal::usize_unsuffixed(i), Literal::usize_unsuffixed(c));
        quote!((#i, #c))
    });
    let other_rows = other.iter().map(|&i| Literal::usize_unsuffixed(i));
    let other_cols = other_c.iter().map(|&i| Literal::usize_unsuffixed(i));
    // `A X = R` for the `R` bound to `r`, with `m` columns (rhs and the Jacobians).
    let solve = |r: &str, m: &dyn quote::ToTokens| {
        let r = Ident::new(r, Span::call_site());
        quote! {
            ::ctc_runtime::solve_mass::<#n, #nd, #m>(
                &Self::mass_matrix_at(x, u, p), &#r, &Self::UNIT_ROWS, &Self::OTHER_ROWS, &Self::OTHER_COLS,
            )
        }
    };
    let (solve_rhs, solve_jac, solve_ju) = (
        solve("__r", &Literal::usize_unsuffixed(1)),
        solve("__dr", &n),
        solve("__dr", &nu),
    );
    let (b_bind, b_body) = matrix_fn(&sys.b, &n, &n, false);
    let (v_bind, v_body) = vector_fn(&sys.v);
    let (r_bind, r_body) = vector_fn(&sys.rem);
    let (jx_bind, jx_body) = matrix_fn(&sys.drem_dx, &n, &n, true);
    let (ju_bind, ju_body) = matrix_fn(&sys.drem_du, &n, &nu, true);

    // Outputs: the eliminated unknowns, back-substituted in reverse elimination order.
    let mut out_stmts = Vec::new();
    let mut out_used = BTreeSet::new();
    for e in sys.outputs.iter().rev() {
        let b = body(g, &names, &[e.value]);
        out_used.extend(b.used.iter().copied());
        let id = &names[&l.unknowns[e.unknown]];
        let lets = &b.lets;
        let v = &b.roots[0];
        if lets.is_empty() {
            out_stmts.push(quote!(let #id = #v;));
        } else {
            out_stmts.push(quote!(let #id = { #(#lets)* #v };));
        }
    }
    for &s in &l.unknowns {
        out_used.remove(&s);
    }
    let y_bind = bind(&out_used, true, true, true);
    let y_idents: Vec<&Ident> = l.unknowns.iter().map(|s| &names[s]).collect();
    let needs_xd = l.ders.iter().any(|s| out_used.contains(s));
    let xd_stmt = if needs_xd {
        quote!(let __xd = Self::rhs(x, u, p);)
    } else {
        quote!()
    };

    let validate_body = validate(l, &sys.lowered.requires, &names, &params_ty);

    let serde = if opts.serde_feature {
        quote!(#[cfg_attr(feature = "serde", derive(::serde::Serialize, ::serde::Deserialize))])
    } else {
        quote!()
    };
    let idx: Vec<Literal> = (0..l.params.len()).map(Literal::usize_unsuffixed).collect();
    let doc_n = format!(" Number of states ({n_}).");
    let _ = nu_;
    let doc_a = if sys.state_dependent_mass {
        " The mass matrix `A(x, u; p)` of `A ẋ + B x = V(x, u)`: row `i` holds the coefficients \
         of the derivatives in reduced equation `i`; it depends on the state."
    } else {
        " The mass matrix `A(p)` of `A ẋ + B x = V(x, u)`: row `i` holds the coefficients of \
         the derivatives in reduced equation `i`."
    };
    let doc_b = " The linear matrix `B(p)`: the coefficients of the states in the part of the \
                 equations that is linear in them.";
    let doc_v = " The remainder `V(x, u; p)`: inputs and nonlinear terms, moved to the right.";
    let doc_r = " The residual `R(x, u; p) = B x − V`, so that `A ẋ + R = 0`.";
    let doc_rhs =
        " The right-hand side `ẋ = f(x, u; p) = −A⁻¹ R(x, u; p)`; NaN if `A` is singular.";
    let doc_j = " The Jacobian `∂f/∂x = −A⁻¹ ∂F/∂x` (`F = A ẋ + R`, `ẋ` held; `∂R/∂x` when `A` is \
                 constant); NaN if `A` is singular. At a switching point of a piecewise term it \
                 uses the mean of the one-sided derivatives.";
    let doc_ju = " The input Jacobian `∂f/∂u = −A⁻¹ ∂F/∂u`; NaN if `A` is singular.";
    let doc_y =
        " The eliminated unknowns (outputs), in declaration order, at the state `x` and input `u`.";
    let params_doc = format!(" Parameters of [`{name}`], in declaration order.");

    let mass_fns = if sys.state_dependent_mass {
        quote! {
            /// The mass matrix at the equilibrium `x = 0, u = 0` (this model's `A` depends on
            /// the state: see [`Self::mass_matrix_at`]).
            pub fn mass_matrix(p: &#params_ty) -> ::ctc_runtime::nalgebra::SMatrix<f64, #n, #n> {
                Self::mass_matrix_at(
                    &::ctc_runtime::nalgebra::SVector::<f64, #n>::zeros(),
                    &::ctc_runtime::nalgebra::SVector::<f64, #nu>::zeros(),
                    p,
                )
            }

            #[doc = #doc_a]
            pub fn mass_matrix_at(
                x: &::ctc_runtime::nalgebra::SVector<f64, #n>,
                u: &::ctc_runtime::nalgebra::SVector<f64, #nu>,
                p: &#params_ty,
            ) -> ::ctc_runtime::nalgebra::SMatrix<f64, #n, #n> {
                #a_bind
                #a_body
            }
        }
    } else {
        quote! {
            #[doc = #doc_a]
            pub fn mass_matrix(p: &#params_ty) -> ::ctc_runtime::nalgebra::SMatrix<f64, #n, #n> {
                #a_bind
                #a_body
            }

            /// The mass matrix at a state: the same as [`Self::mass_matrix`] for this model,
            /// whose `A` depends on the parameters only.
            pub fn mass_matrix_at(
                x: &::ctc_runtime::nalgebra::SVector<f64, #n>,
                u: &::ctc_runtime::nalgebra::SVector<f64, #nu>,
                p: &#params_ty,
            ) -> ::ctc_runtime::nalgebra::SMatrix<f64, #n, #n> {
                Self::mass_matrix(p)
            }
        }
    };

    quote! {
        #(#[doc = #model_doc_lines])*
        #[derive(::core::clone::Clone, ::core::marker::Copy, ::core::fmt::Debug, ::core::default::Default, ::core::cmp::PartialEq, ::core::cmp::Eq, ::core::hash::Hash)]
        #vis struct #name;

        #[doc = #params_doc]
        #[derive(::core::clone::Clone, ::core::marker::Copy, ::core::fmt::Debug, ::core::cmp::PartialEq)]
        #serde
        #[allow(non_snake_case)]
        #vis struct #params_ty {
            #(#[doc = #field_docs] pub #param_idents: f64,)*
        }

        #[allow(non_snake_case, unused_parens, clippy::all)]
        impl #params_ty {
            /// Parameter names, in declaration order.
            pub const NAMES: [&'static str; #np] = [#(#param_strs),*];

            /// From values in declaration order.
            pub fn from_array(a: [f64; #np]) -> Self {
                Self { #(#param_idents: a[#idx]),* }
            }

            /// The values in declaration order.
            pub fn to_array(&self) -> [f64; #np] {
                [#(self.#param_idents),*]
            }

            /// From a slice in declaration order.
            ///
            /// # Panics
            /// If `s` does not have exactly one value per parameter.
            pub fn from_slice(s: &[f64]) -> Self {
                match <[f64; #np] as ::core::convert::TryFrom<&[f64]>>::try_from(s) {
                    ::core::result::Result::Ok(a) => Self::from_array(a),
                    ::core::result::Result::Err(_) => ::core::panic!(
                        "{} takes {} parameter values, got {}", ::core::stringify!(#params_ty), #np, s.len()
                    ),
                }
            }

            /// The index of the parameter called `name`.
            pub fn index_of(name: &str) -> ::core::option::Option<usize> {
                match name {
                    #(#param_strs => ::core::option::Option::Some(#idx),)*
                    _ => ::core::option::Option::None,
                }
            }

            /// The value of the parameter called `name`.
            pub fn get(&self, name: &str) -> ::core::option::Option<f64> {
                match name {
                    #(#param_strs => ::core::option::Option::Some(self.#param_idents),)*
                    _ => ::core::option::Option::None,
                }
            }

            /// Sets the parameter called `name`.
            pub fn set(&mut self, name: &str, value: f64) -> ::core::result::Result<(), ::ctc_runtime::ParamNameError> {
                match name {
                    #(#param_strs => self.#param_idents = value,)*
                    _ => return ::core::result::Result::Err(::ctc_runtime::ParamNameError::Unknown(name.into())),
                }
                ::core::result::Result::Ok(())
            }

            /// From `(name, value)` pairs: every parameter exactly once.
            pub fn from_pairs(pairs: &[(&str, f64)]) -> ::core::result::Result<Self, ::ctc_runtime::ParamNameError> {
                let mut vals: [::core::option::Option<f64>; #np] = [::core::option::Option::None; #np];
                for &(name, value) in pairs {
                    let i = match Self::index_of(name) {
                        ::core::option::Option::Some(i) => i,
                        ::core::option::Option::None => return ::core::result::Result::Err(::ctc_runtime::ParamNameError::Unknown(name.into())),
                    };
                    if vals[i].is_some() {
                        return ::core::result::Result::Err(::ctc_runtime::ParamNameError::Duplicate(name.into()));
                    }
                    vals[i] = ::core::option::Option::Some(value);
                }
                let mut a = [0.0; #np];
                for i in 0..#np {
                    match vals[i] {
                        ::core::option::Option::Some(v) => a[i] = v,
                        ::core::option::Option::None => return ::core::result::Result::Err(::ctc_runtime::ParamNameError::Missing(Self::NAMES[i])),
                    }
                }
                ::core::result::Result::Ok(Self::from_array(a))
            }

            /// Checks the model's `require` conditions; the first violated one is the error.
            /// Non-finite values fail every condition they enter.
            pub fn validate(&self) -> ::core::result::Result<(), ::ctc_runtime::ParamError> {
                #validate_body
                ::core::result::Result::Ok(())
            }
        }

        #[allow(non_snake_case, unused_variables, unused_parens, clippy::all)]
        impl #name {
            #[doc = #doc_n]
            pub const N: usize = #n;
            /// Number of inputs.
            pub const NU: usize = #nu;
            /// Number of outputs (eliminated unknowns).
            pub const NY: usize = #ny;
            /// Number of parameters.
            pub const NP: usize = #np;
            /// State names, in state-vector order.
            pub const STATES: [&'static str; #n] = [#(#state_strs),*];
            /// Input names.
            pub const INPUTS: [&'static str; #nu] = [#(#input_strs),*];
            /// Output names.
            pub const OUTPUTS: [&'static str; #ny] = [#(#output_strs),*];
            /// The speed parameter, if any.
            pub const SPEED: ::core::option::Option<&'static str> = #speed;
            /// Names and metadata.
            pub const INFO: ::ctc_runtime::ModelInfo = ::ctc_runtime::ModelInfo {
                name: ::core::stringify!(#name),
                doc: #model_doc,
                states: &[#(#state_strs),*],
                inputs: &[#(#input_strs),*],
                params: &[#(::ctc_runtime::ParamInfo { name: #param_strs, doc: #param_docs }),*],
                outputs: &[#(#output_strs),*],
                speed: #speed,
                groups: &[#(#groups),*],
            };

            /// The rows `(i, c)` of `A` that are unit rows `e_cᵀ` (kinematic equations
            /// `ẋ_c = …`), solved without factorisation in `rhs` and the Jacobians.
            const UNIT_ROWS: [(usize, usize); #nt] = [#(#unit_rows),*];
            /// The other rows of `A`, whose block (with [`Self::OTHER_COLS`]) is factorised.
            const OTHER_ROWS: [usize; #nd] = [#(#other_rows),*];
            /// The columns of `A` that no unit row pins.
            const OTHER_COLS: [usize; #nd] = [#(#other_cols),*];

            #mass_fns

            #[doc = #doc_b]
            pub fn linear_matrix(p: &#params_ty) -> ::ctc_runtime::nalgebra::SMatrix<f64, #n, #n> {
                #b_bind
                #b_body
            }

            #[doc = #doc_v]
            pub fn nonlinear(
                x: &::ctc_runtime::nalgebra::SVector<f64, #n>,
                u: &::ctc_runtime::nalgebra::SVector<f64, #nu>,
                p: &#params_ty,
            ) -> ::ctc_runtime::nalgebra::SVector<f64, #n> {
                #v_bind
                #v_body
            }

            #[doc = #doc_r]
            pub fn residual(
                x: &::ctc_runtime::nalgebra::SVector<f64, #n>,
                u: &::ctc_runtime::nalgebra::SVector<f64, #nu>,
                p: &#params_ty,
            ) -> ::ctc_runtime::nalgebra::SVector<f64, #n> {
                #r_bind
                #r_body
            }

            #[doc = #doc_rhs]
            pub fn rhs(
                x: &::ctc_runtime::nalgebra::SVector<f64, #n>,
                u: &::ctc_runtime::nalgebra::SVector<f64, #nu>,
                p: &#params_ty,
            ) -> ::ctc_runtime::nalgebra::SVector<f64, #n> {
                let __r = -Self::residual(x, u, p);
                #solve_rhs
            }

            /// `∂F/∂x` for `F = A ẋ + R` with `ẋ` held at `f(x, u)`; `∂R/∂x` when `A` is constant.
            pub fn residual_jacobian(
                x: &::ctc_runtime::nalgebra::SVector<f64, #n>,
                u: &::ctc_runtime::nalgebra::SVector<f64, #nu>,
                p: &#params_ty,
            ) -> ::ctc_runtime::nalgebra::SMatrix<f64, #n, #n> {
                #jx_bind
                #jx_body
            }

            /// `∂F/∂u`, likewise.
            pub fn residual_input_jacobian(
                x: &::ctc_runtime::nalgebra::SVector<f64, #n>,
                u: &::ctc_runtime::nalgebra::SVector<f64, #nu>,
                p: &#params_ty,
            ) -> ::ctc_runtime::nalgebra::SMatrix<f64, #n, #nu> {
                #ju_bind
                #ju_body
            }

            #[doc = #doc_j]
            pub fn jacobian(
                x: &::ctc_runtime::nalgebra::SVector<f64, #n>,
                u: &::ctc_runtime::nalgebra::SVector<f64, #nu>,
                p: &#params_ty,
            ) -> ::ctc_runtime::nalgebra::SMatrix<f64, #n, #n> {
                let __dr = -Self::residual_jacobian(x, u, p);
                #solve_jac
            }

            #[doc = #doc_ju]
            pub fn input_jacobian(
                x: &::ctc_runtime::nalgebra::SVector<f64, #n>,
                u: &::ctc_runtime::nalgebra::SVector<f64, #nu>,
                p: &#params_ty,
            ) -> ::ctc_runtime::nalgebra::SMatrix<f64, #n, #nu> {
                let __dr = -Self::residual_input_jacobian(x, u, p);
                #solve_ju
            }

            #[doc = #doc_y]
            pub fn outputs(
                x: &::ctc_runtime::nalgebra::SVector<f64, #n>,
                u: &::ctc_runtime::nalgebra::SVector<f64, #nu>,
                p: &#params_ty,
            ) -> ::ctc_runtime::nalgebra::SVector<f64, #ny> {
                #xd_stmt
                #y_bind
                #(#out_stmts)*
                ::ctc_runtime::nalgebra::SVector::<f64, #ny>::from([#(#y_idents),*])
            }
        }

        impl ::ctc_runtime::Model for #name {
            fn info(&self) -> &'static ::ctc_runtime::ModelInfo {
                &Self::INFO
            }
            fn validate(&self, p: &[f64]) -> ::core::result::Result<(), ::ctc_runtime::ParamError> {
                #params_ty::from_slice(p).validate()
            }
            fn mass_matrix(&self, p: &[f64], out: &mut [f64]) {
                out.copy_from_slice(#name::mass_matrix(&#params_ty::from_slice(p)).as_slice());
            }
            fn linear_matrix(&self, p: &[f64], out: &mut [f64]) {
                out.copy_from_slice(#name::linear_matrix(&#params_ty::from_slice(p)).as_slice());
            }
            fn nonlinear(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
                let (x, u) = (::ctc_runtime::nalgebra::SVector::<f64, #n>::from_column_slice(x), ::ctc_runtime::nalgebra::SVector::<f64, #nu>::from_column_slice(u));
                out.copy_from_slice(#name::nonlinear(&x, &u, &#params_ty::from_slice(p)).as_slice());
            }
            fn rhs(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
                let (x, u) = (::ctc_runtime::nalgebra::SVector::<f64, #n>::from_column_slice(x), ::ctc_runtime::nalgebra::SVector::<f64, #nu>::from_column_slice(u));
                out.copy_from_slice(#name::rhs(&x, &u, &#params_ty::from_slice(p)).as_slice());
            }
            fn jacobian(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
                let (x, u) = (::ctc_runtime::nalgebra::SVector::<f64, #n>::from_column_slice(x), ::ctc_runtime::nalgebra::SVector::<f64, #nu>::from_column_slice(u));
                out.copy_from_slice(#name::jacobian(&x, &u, &#params_ty::from_slice(p)).as_slice());
            }
            fn input_jacobian(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
                let (x, u) = (::ctc_runtime::nalgebra::SVector::<f64, #n>::from_column_slice(x), ::ctc_runtime::nalgebra::SVector::<f64, #nu>::from_column_slice(u));
                out.copy_from_slice(#name::input_jacobian(&x, &u, &#params_ty::from_slice(p)).as_slice());
            }
            fn outputs(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
                let (x, u) = (::ctc_runtime::nalgebra::SVector::<f64, #n>::from_column_slice(x), ::ctc_runtime::nalgebra::SVector::<f64, #nu>::from_column_slice(u));
                out.copy_from_slice(#name::outputs(&x, &u, &#params_ty::from_slice(p)).as_slice());
            }
        }
    }
}

fn validate(
    l: &crate::lower::Lowered,
    reqs: &[Requirement],
    names: &HashMap<SymId, Ident>,
    params_ty: &Ident,
) -> TokenStream {
    let g = &l.graph;
    let mut out = TokenStream::new();
    for r in reqs {
        let b = body(g, names, &[r.lhs, r.rhs]);
        let (pf, pl): (Vec<&Ident>, Vec<&Ident>) = l
            .params
            .iter()
            .zip(&l.def.params)
            .filter(|(s, _)| b.used.contains(s))
            .map(|(s, d)| (&d.name, &names[s]))
            .unzip();
        let bind = if pf.is_empty() {
            quote!()
        } else {
            quote!(let #params_ty { #(#pf: #pl,)* .. } = *self;)
        };
        let lets = &b.lets;
        // Comparisons bind looser than arithmetic; only an `if` operand needs parentheses.
        let paren = |id: ExprId, ts: &TokenStream| {
            if matches!(g.node(id), Node::Switch { .. }) {
                quote!((#ts))
            } else {
                ts.clone()
            }
        };
        let (lhs, rhs) = (paren(r.lhs, &b.roots[0]), paren(r.rhs, &b.roots[1]));
        let op = match r.op {
            crate::ast::CmpOp::Ge => quote!(>=),
            crate::ast::CmpOp::Gt => quote!(>),
            crate::ast::CmpOp::Le => quote!(<=),
            crate::ast::CmpOp::Lt => quote!(<),
        };
        let pname = l.def.params[r.param].name.to_string();
        let pid = &l.def.params[r.param].name;
        let text = &r.text;
        let reason = &r.reason;
        out.extend(quote! {
            {
                #bind
                #(#lets)*
                if !(#lhs #op #rhs) {
                    return ::core::result::Result::Err(::ctc_runtime::ParamError {
                        param: #pname,
                        value: self.#pid,
                        condition: #text,
                        reason: #reason,
                    });
                }
            }
        });
    }
    let _ = Span::call_site();
    out
}
