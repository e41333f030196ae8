//! Emission of plain Rust for a derived [`System`]: the `Params` struct, the model's unit struct
//! with statically sized evaluation functions over nalgebra, and its `ctc_runtime::Model` impl.
//!
//! The macro and the file generator both call [`emit`]; the generator only formats the tokens.
//! Emitted paths are fully qualified (`::ctc_runtime::...`, `::core::...`), so user code that
//! shadows `Result`, `Option` or `Vec` does not break it, and nothing allocates on the heap.
//! Locals are hygienic by construction ([`crate::names`]): a user's name `k` is bound as `_k`,
//! the emitter's own locals begin with `__` or are fixed names no user name becomes.

mod info;
mod jacobian;
mod mass;
mod matrices;
mod output_jacobian;
mod outputs;
mod params;
mod prepared;
mod rhs;
mod sensitivity;
pub(crate) mod walk;

use crate::cse::MAX_CHAIN;
use crate::derive::System;
use crate::expr::{ExprId, Func, Graph, SymId};
use crate::lower::Lowered;
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};
use std::collections::{BTreeSet, HashMap};
use walk::{AtZero, Code, Prec, Syntax};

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

fn wrap(c: Code<TokenStream>, min: Prec) -> TokenStream {
    let ts = c.text;
    if c.prec < min { quote!((#ts)) } else { ts }
}

fn lit(v: f64) -> TokenStream {
    let l = Literal::f64_unsuffixed(v.abs());
    if v < 0.0 { quote!(-#l) } else { quote!(#l) }
}

/// The receiver of a method call (`base.powf(e)`, `arg.sin()`), wrapped to an atom. A bare
/// number literal is written with its type (`2f64`, `(-2f64)`): `2.0.powf(m)` does not compile
/// ("can't call method `powf` on ambiguous numeric type `{float}`"), and a constant base with
/// a symbolic exponent (`2 ^ m`) cannot be folded.
fn receiver(c: Code<TokenStream>) -> TokenStream {
    let text = c.text.to_string();
    let bare = text.trim_matches(|ch: char| ch == '(' || ch == ')' || ch.is_whitespace());
    match bare.replace(' ', "").parse::<f64>() {
        Ok(v) if v.is_finite() => {
            let l = Literal::f64_suffixed(v.abs());
            if v < 0.0 { quote!((-#l)) } else { quote!(#l) }
        }
        _ => wrap(c, Prec::Atom),
    }
}

/// Rust's spelling of the shared walk ([`walk`]): locals by [`crate::names`], temporaries
/// `__t0`, `__t1`, … and partial results of long chains `__s0`, … (see [`RustSyntax::chain`]).
struct RustSyntax<'a> {
    names: &'a HashMap<SymId, Ident>,
    /// `let`s of partial results of long chains, written before the binding or root that
    /// needs them.
    pending: Vec<TokenStream>,
    /// Partial results named so far.
    partials: usize,
    /// Temporaries bound so far.
    temps: usize,
}

impl RustSyntax<'_> {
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
}

impl Syntax for RustSyntax<'_> {
    type Text = TokenStream;
    type Stmt = TokenStream;

    fn num(&mut self, v: f64) -> TokenStream {
        lit(v)
    }

    fn sym(&mut self, s: SymId) -> TokenStream {
        let n = &self.names[&s];
        quote!(#n)
    }

    fn wrap(&self, c: Code<TokenStream>, min: Prec) -> TokenStream {
        wrap(c, min)
    }

    fn sum(&mut self, first: TokenStream, rest: Vec<(bool, TokenStream)>) -> TokenStream {
        let rest = rest
            .into_iter()
            .map(|(negated, t)| if negated { quote!(- #t) } else { quote!(+ #t) })
            .collect();
        self.chain(first, rest)
    }

    fn product(&mut self, num: Vec<TokenStream>, mut den: Vec<TokenStream>) -> TokenStream {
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
        ts
    }

    fn negate_product(&mut self, t: TokenStream) -> TokenStream {
        quote!(-#t)
    }

    fn powi(&mut self, base: Code<TokenStream>, k: f64) -> TokenStream {
        let base = receiver(base);
        let k = Literal::i32_unsuffixed(k as i32);
        quote!(#base.powi(#k))
    }

    fn sqrt(&mut self, base: Code<TokenStream>) -> TokenStream {
        let base = receiver(base);
        quote!(#base.sqrt())
    }

    fn powf(&mut self, base: Code<TokenStream>, exponent: TokenStream) -> TokenStream {
        let base = receiver(base);
        quote!(#base.powf(#exponent))
    }

    fn call(&mut self, f: Func, arg: Code<TokenStream>) -> TokenStream {
        if matches!(f, Func::Sign) {
            let arg = arg.text;
            quote!(::ctc_runtime::sign(#arg))
        } else {
            let arg = receiver(arg);
            let m = format_ident!("{}", f.name());
            quote!(#arg.#m())
        }
    }

    fn switch(
        &mut self,
        c: Code<TokenStream>,
        pos: Code<TokenStream>,
        neg: Code<TokenStream>,
        zero: AtZero<Code<TokenStream>>,
    ) -> TokenStream {
        let cc = wrap(c, Prec::Sum);
        let (p, n) = (pos.text, neg.text);
        match zero {
            AtZero::Pos => quote!(if #cc >= 0.0 { #p } else { #n }),
            AtZero::Neg => quote!(if #cc > 0.0 { #p } else { #n }),
            AtZero::Own(z) => {
                let z = z.text;
                quote!(if #cc > 0.0 { #p } else if #cc < 0.0 { #n } else { #z })
            }
        }
    }

    fn bind(&mut self, value: TokenStream) -> (TokenStream, Vec<TokenStream>) {
        let name = format_ident!("__t{}", self.temps);
        self.temps += 1;
        let mut out = std::mem::take(&mut self.pending);
        out.push(quote!(let #name = #value;));
        (quote!(#name), out)
    }

    fn finish(&mut self) -> Vec<TokenStream> {
        std::mem::take(&mut self.pending)
    }

    fn scoped(&self) -> bool {
        SCOPED_BRANCHES
    }

    fn block(&mut self, stmts: Vec<TokenStream>, value: TokenStream) -> TokenStream {
        quote!(#(#stmts)* #value)
    }

    fn resume(&mut self, mut pending: Vec<TokenStream>) {
        pending.append(&mut self.pending);
        self.pending = pending;
    }
}

/// Whether the Rust emitter writes the bindings used in one branch of a piecewise term inside
/// that branch ([`walk::Syntax::scoped`]), so that they are evaluated only when it is taken.
const SCOPED_BRANCHES: bool = true;

/// One function body: bindings, then the given assembly of the root expressions.
struct Body {
    lets: Vec<TokenStream>,
    roots: Vec<TokenStream>,
    used: BTreeSet<SymId>,
}

fn body(g: &Graph, names: &HashMap<SymId, Ident>, roots: &[ExprId]) -> Body {
    body_staged(g, names, roots, None)
}

fn body_staged(
    g: &Graph,
    names: &HashMap<SymId, Ident>,
    roots: &[ExprId],
    stage: Option<walk::Stage<'_, TokenStream>>,
) -> Body {
    let syntax = RustSyntax {
        names,
        pending: Vec::new(),
        partials: 0,
        temps: 0,
    };
    let b = walk::body_staged(g, roots, syntax, stage);
    Body {
        lets: b.lets,
        roots: b.roots.into_iter().map(|c| c.text).collect(),
        used: b.used,
    }
}

/// The parameter-only values of the bodies of a prepared model ([`prepared`]), collected while
/// its functions are emitted: they live in the prepared model's array `__h`.
#[derive(Default)]
struct Staging {
    /// Values so far (the next one's index in `__h`).
    count: usize,
    /// Blocks of `prepare` computing them from the parameters `p`.
    prep: Vec<TokenStream>,
}

impl Staging {
    /// The body of `roots` for a prepared model: its parameter-only subexpressions
    /// ([`walk::parameter_only`]) become entries of `__h`, computed in `prepare` by a body keyed
    /// to the plan of the unprepared one (so bitwise the values it computes), and the rest is
    /// the unprepared body's operations on them.
    fn body(&mut self, cx: &Ctx<'_>, roots: &[ExprId]) -> Body {
        let g = cx.g;
        let key = crate::cse::plan(g, roots);
        let params: BTreeSet<SymId> = cx.l.params.iter().copied().collect();
        let hoisted = walk::parameter_only(g, roots, &key, &|s| params.contains(&s));
        let slot = |i: usize| {
            let k = Literal::usize_unsuffixed(self.count + i);
            quote!(__h[#k])
        };
        if !hoisted.is_empty() {
            let vals = body_staged(
                g,
                &cx.names,
                &hoisted,
                Some(walk::Stage {
                    key: &key,
                    given: Vec::new(),
                }),
            );
            let bind = cx.bind(&vals.used, false, false, false);
            let lets = &vals.lets;
            let sets = vals.roots.iter().enumerate().map(|(i, v)| {
                let s = slot(i);
                quote!(#s = #v;)
            });
            self.prep.push(quote!({ #bind #(#lets)* #(#sets)* }));
        }
        let given = hoisted
            .iter()
            .enumerate()
            .map(|(i, &id)| (id, slot(i)))
            .collect();
        self.count += hoisted.len();
        body_staged(g, &cx.names, roots, Some(walk::Stage { key: &key, given }))
    }
}

/// What every part of the emitted model needs: the system, its names and sizes.
struct Ctx<'a> {
    sys: &'a System,
    l: &'a Lowered,
    g: &'a Graph,
    /// The model's unit struct.
    name: &'a Ident,
    /// `<Name>Params`.
    params_ty: Ident,
    /// Numbers of states, inputs, outputs and parameters, as literals.
    n: Literal,
    nu: Literal,
    ny: Literal,
    np: Literal,
    /// The local name of every symbol.
    names: HashMap<SymId, Ident>,
    /// The parameters' names (fields of `Params`), in declaration order.
    param_idents: Vec<&'a Ident>,
    param_strs: Vec<String>,
    state_strs: Vec<String>,
}

impl<'a> Ctx<'a> {
    fn new(sys: &'a System) -> Self {
        let l = &sys.lowered;
        let def = &l.def;
        // Local names (hygiene by construction, crate::names): a user name `k`, which begins
        // with a letter, is bound as `_k`; the emitter's own locals begin with `__`
        // (temporaries `__t0`, `__m`, `__r`, `__dr`, `__xd`, derivatives `__d_<state>`) or are
        // fixed names that are never user names (`x`, `u`, `p`, `a`, `s`, `name`, ...). User
        // names themselves appear only as fields of `Params` and in strings.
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
        for o in &l.outputs {
            names.insert(o.sym, format_ident!("_{}", o.name));
        }
        let param_idents: Vec<&Ident> = def.params.iter().map(|d| &d.name).collect();
        Self {
            sys,
            l,
            g: &l.graph,
            name: &def.name,
            params_ty: format_ident!("{}Params", def.name),
            n: Literal::usize_unsuffixed(l.states.len()),
            nu: Literal::usize_unsuffixed(l.inputs.len()),
            ny: Literal::usize_unsuffixed(l.unknowns.len() + l.outputs.len()),
            np: Literal::usize_unsuffixed(l.params.len()),
            names,
            param_strs: param_idents.iter().map(|i| i.to_string()).collect(),
            param_idents,
            state_strs: def.states.iter().map(|d| d.name.to_string()).collect(),
        }
    }

    fn def(&self) -> &'a crate::ast::ModelDef {
        &self.l.def
    }

    /// The destructuring of a function's inputs: only the names its body uses (`used`), from
    /// `p`, and from `x`, `u` and `__xd` (ẋ) when asked.
    fn bind(
        &self,
        used: &BTreeSet<SymId>,
        with_x: bool,
        with_u: bool,
        with_d: bool,
    ) -> TokenStream {
        let (l, names, params_ty) = (self.l, &self.names, &self.params_ty);
        let mut pats = Vec::new();
        let mut vals = Vec::new();
        let (pfields, plocals): (Vec<&Ident>, Vec<&Ident>) = l
            .params
            .iter()
            .zip(&self.param_idents)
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
        if with_x && let Some((pt, v)) = arr(&l.states, quote!(*x), &self.n) {
            pats.push(pt);
            vals.push(v);
        }
        if with_u && let Some((pt, v)) = arr(&l.inputs, quote!(*u), &self.nu) {
            pats.push(pt);
            vals.push(v);
        }
        if with_d && let Some((pt, v)) = arr(&l.ders, quote!(__xd), &self.n) {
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
    }

    /// The input bindings and the body of a function returning the `rows × cols` matrix
    /// `entries` (zeros not written); `xu`: whether it reads the state and input.
    fn matrix_fn(
        &self,
        entries: &[Vec<ExprId>],
        rows: &Literal,
        cols: &Literal,
        xu: bool,
    ) -> (TokenStream, TokenStream) {
        self.matrix_fn_staged(entries, rows, cols, xu, None)
    }

    /// [`Ctx::matrix_fn`], for a prepared model when `staging` is given (a method of the
    /// prepared type, with `p` and `__h` bound).
    fn matrix_fn_staged(
        &self,
        entries: &[Vec<ExprId>],
        rows: &Literal,
        cols: &Literal,
        xu: bool,
        staging: Option<&mut Staging>,
    ) -> (TokenStream, TokenStream) {
        let (g, l) = (self.g, self.l);
        let (roots, pos) = crate::emit::walk::nonzero_entries(g, entries);
        let staged = staging.is_some();
        let b = match staging {
            Some(st) => st.body(self, &roots),
            None => body(g, &self.names, &roots),
        };
        // Entries with derivative symbols (∂F/∂x of a state-dependent A) need ẋ = f(x, u).
        let needs_d = l.ders.iter().any(|s| b.used.contains(s));
        let mut binds = match (needs_d, staged) {
            (false, _) => quote!(),
            (true, false) => quote!(let __xd = Self::rhs(x, u, p);),
            (true, true) => quote!(let __xd = self.rhs(x, u);),
        };
        binds.extend(self.bind(&b.used, xu, xu, needs_d));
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
    }

    /// The input bindings and the body of a function returning the vector `entries`.
    fn vector_fn(&self, entries: &[ExprId]) -> (TokenStream, TokenStream) {
        self.vector_fn_staged(entries, None)
    }

    /// [`Ctx::vector_fn`], for a prepared model when `staging` is given.
    fn vector_fn_staged(
        &self,
        entries: &[ExprId],
        staging: Option<&mut Staging>,
    ) -> (TokenStream, TokenStream) {
        let b = match staging {
            Some(st) => st.body(self, entries),
            None => body(self.g, &self.names, entries),
        };
        let binds = self.bind(&b.used, true, true, false);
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
    }

    /// The arguments `x, u, p` of a function of the state, input and parameters.
    fn xup(&self) -> TokenStream {
        let (n, nu, params_ty) = (&self.n, &self.nu, &self.params_ty);
        quote! {
            x: &::ctc_runtime::nalgebra::SVector<f64, #n>,
            u: &::ctc_runtime::nalgebra::SVector<f64, #nu>,
            p: &#params_ty,
        }
    }

    /// `X = −A⁻¹ R` for the `R` bound to `r`, with `m` columns (rhs and the Jacobians), by the
    /// mass matrix's block structure.
    fn solve(&self, r: &str, m: &dyn quote::ToTokens) -> TokenStream {
        self.solve_with(r, m, &quote!(Self::mass_matrix_at(x, u, p)), &quote!(Self))
    }

    /// `X = −A⁻¹ R` for the `R` bound to `r`, with `m` columns, the mass matrix `a` factorised
    /// here ([`ctc_runtime::MassFactor`], its constants read from `model`); the negation is the
    /// solve's, applied as `R` is read (bitwise the solve of `−R`).
    fn solve_with(
        &self,
        r: &str,
        m: &dyn quote::ToTokens,
        a: &TokenStream,
        model: &TokenStream,
    ) -> TokenStream {
        let r = Ident::new(r, Span::call_site());
        let n = &self.n;
        let nd = Literal::usize_unsuffixed(self.sys.mass.other_rows.len());
        quote! {
            ::ctc_runtime::MassFactor::<#n, #nd>::new(&#a, &#model::OTHER_ROWS, &#model::OTHER_COLS)
                .solve_negated::<#m>(&#r, &#model::UNIT_ROWS, &#model::OTHER_ROWS, &#model::OTHER_COLS)
        }
    }
}

/// Emits all items of a model: its unit struct, `Params` ([`params`]), the constants
/// ([`info`]), the mass matrix ([`mass`]), `B`, `V` and `R` ([`matrices`]), the right-hand
/// side ([`rhs`]), the Jacobians ([`jacobian`]), the outputs ([`outputs`]) and their
/// Jacobians ([`output_jacobian`]), the parameter
/// derivatives at the equilibrium ([`sensitivity`]) and the
/// `ctc_runtime::Model` impl ([`info`]).
pub fn emit(sys: &System, opts: &EmitOptions) -> TokenStream {
    let cx = Ctx::new(sys);
    let def = cx.def();
    let name = cx.name;
    let vis = if def.public { quote!(pub) } else { quote!() };
    let model_doc_lines: Vec<String> = def.doc.iter().map(|l| format!(" {l}")).collect();
    let params = params::items(&cx, opts.serde_feature);
    let consts = info::consts(&cx);
    let mass = mass::items(&cx);
    let matrices = matrices::items(&cx);
    let rhs = rhs::items(&cx);
    let jacobian = jacobian::items(&cx);
    let outputs = outputs::items(&cx);
    let output_jacobian = output_jacobian::items(&cx);
    let sensitivity = sensitivity::items(&cx);
    let prepared = prepared::items(&cx);
    let model_impl = info::model_impl(&cx);
    quote! {
        #(#[doc = #model_doc_lines])*
        #[derive(::core::clone::Clone, ::core::marker::Copy, ::core::fmt::Debug, ::core::default::Default, ::core::cmp::PartialEq, ::core::cmp::Eq, ::core::hash::Hash)]
        #vis struct #name;

        #params

        #[allow(non_snake_case, unused_variables, unused_parens, clippy::all)]
        impl #name {
            #consts
            #mass
            #matrices
            #rhs
            #jacobian
            #outputs
            #output_jacobian
            #sensitivity
        }

        #prepared

        #model_impl
    }
}
