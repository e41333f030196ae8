//! The DSL parser: a `proc_macro2::TokenStream` into the typed syntax tree of [`crate::ast`].
//!
//! Expressions use their own precedence-climbing parser, because the DSL's `^` is a power:
//! it binds tighter than `*`, `/` and unary minus and is right-associative (`-x^2` is −(x²),
//! `a^b^c` is a^(b^c)), which syn's Rust expression parser gets wrong.
//!
//! Errors are collected, not thrown: after a bad statement the parser skips to the next `;`
//! and goes on, so a user sees every syntax error of a model in one build.

mod cursor;
mod expr;

pub use expr::is_placeholder;
pub(crate) use expr::parse_standalone_expr;

use crate::ast::*;
use crate::diag::Diagnostics;
use cursor::Cursor;
use expr::{parse_block, parse_cond, parse_expr, placeholder_expr, string_literal};
use proc_macro2::{Delimiter, Ident, Span, TokenStream, TokenTree};

/// The deepest nesting of one expression the parser accepts: parentheses, call arguments, `if`
/// conditions and branches, `else if`s, unary minus operands and power exponents each add a
/// level (a long sum, product or chain of `let`s adds none). Realistic models nest below 20;
/// beyond this the later passes (differentiation of a 4,000-deep `sin(sin(…))` is quadratic)
/// and rustc on the emitted code would be slow or overflow, so the model gets one diagnostic
/// on the token where the limit is crossed, asking to split the expression with `let`.
pub const MAX_NESTING: u32 = 256;

/// Reads an included file: given the path as written, returns its tokens or an error text.
pub type Resolver<'a> = dyn FnMut(&str) -> Result<TokenStream, String> + 'a;

/// Parses a model source: `include "file";` lines, top-level `fn`s, then one
/// `[pub] model Name { ... }`.
pub fn parse_source(
    tokens: TokenStream,
    resolve: &mut Resolver<'_>,
    diags: &mut Diagnostics,
) -> Option<ModelSource> {
    let mut fns = Vec::new();
    let mut includes = Vec::new();
    let mut model = None;
    let mut stack = IncludeStack::default();
    parse_items(
        tokens,
        resolve,
        diags,
        &mut fns,
        &mut includes,
        &mut model,
        &mut stack,
    );
    match model {
        Some(model) => Some(ModelSource {
            fns,
            model,
            includes,
        }),
        None => {
            if !diags.has_errors() {
                diags.error(
                    Span::call_site(),
                    "no model found: write `pub model Name { ... }` (see the DSL docs)",
                );
            }
            None
        }
    }
}

/// How deep includes may nest.
const MAX_INCLUDE_DEPTH: usize = 8;

/// The files being included, outermost first, and whether an include cycle (or too deep a
/// nesting) was already reported: then no further include is read, so a file that includes
/// itself costs one error and one read, not one per path through the cycle.
#[derive(Default)]
struct IncludeStack {
    paths: Vec<String>,
    stopped: bool,
}

fn parse_items(
    tokens: TokenStream,
    resolve: &mut Resolver<'_>,
    diags: &mut Diagnostics,
    fns: &mut Vec<FnDef>,
    includes: &mut Vec<String>,
    model: &mut Option<ModelDef>,
    stack: &mut IncludeStack,
) {
    let mut c = Cursor::new(tokens);
    loop {
        let doc = c.docs();
        if c.at_end() {
            break;
        }
        if c.eat_ident("include") {
            let span = c.span();
            match c.next() {
                Some(TokenTree::Literal(l)) => {
                    let path = match string_literal(&l) {
                        Some(p) => p,
                        None => {
                            diags.error(l.span(), "`include` takes a string: `include \"file\";`");
                            c.skip_statement();
                            continue;
                        }
                    };
                    c.expect_semi(diags, "after `include \"...\"`");
                    if stack.stopped {
                        continue;
                    }
                    if stack.paths.contains(&path) {
                        let mut chain = stack.paths.clone();
                        chain.push(path.clone());
                        diags.error(
                            l.span(),
                            format!(
                                "include cycle: `{}`; a file may not include itself, directly \
                                 or through other files: remove this `include`",
                                chain.join("` → `")
                            ),
                        );
                        stack.stopped = true;
                        continue;
                    }
                    if stack.paths.len() >= MAX_INCLUDE_DEPTH {
                        diags.error(
                            l.span(),
                            format!(
                                "includes nested more than {MAX_INCLUDE_DEPTH} deep (`{}` → \
                                 `{path}`): is this an include cycle? Include the files from \
                                 fewer levels",
                                stack.paths.join("` → `")
                            ),
                        );
                        stack.stopped = true;
                        continue;
                    }
                    match resolve(&path) {
                        Ok(ts) => {
                            includes.push(path.clone());
                            stack.paths.push(path);
                            parse_items(ts, resolve, diags, fns, includes, model, stack);
                            stack.paths.pop();
                        }
                        Err(e) => diags.error(l.span(), format!("cannot include `{path}`: {e}")),
                    }
                }
                _ => {
                    diags.error(span, "`include` takes a string: `include \"file\";`");
                    c.skip_statement();
                }
            }
            continue;
        }
        if c.peek_ident("fn") {
            c.next();
            if let Some(f) = parse_fn(&mut c, diags) {
                fns.push(f);
            }
            continue;
        }
        let public = c.eat_ident("pub");
        if c.eat_ident("model") {
            let Some(name) = c.ident(diags, "a model name after `model`") else {
                return;
            };
            match c.next() {
                Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Brace => {
                    let m = parse_model_body(g.stream(), g.span(), doc, public, name, diags);
                    if model.is_some() {
                        diags.error(m.name.span(), "only one model per `model!` or file");
                    } else {
                        *model = Some(m);
                    }
                }
                _ => diags.error(name.span(), "expected `{ ... }` after the model name"),
            }
            continue;
        }
        let span = c.span();
        diags.error(
            span,
            "expected `model Name { ... }`, `fn`, or `include \"file\";` at the top level",
        );
        return;
    }
}

fn parse_model_body(
    body: TokenStream,
    body_span: Span,
    doc: Vec<String>,
    public: bool,
    name: Ident,
    diags: &mut Diagnostics,
) -> ModelDef {
    let mut m = ModelDef {
        doc,
        public,
        name,
        params: vec![],
        speed: None,
        consts: vec![],
        states: vec![],
        inputs: vec![],
        unknowns: vec![],
        groups: vec![],
        fns: vec![],
        lets: vec![],
        requires: vec![],
        equations: vec![],
        body_span,
    };
    let mut c = Cursor::new(body);
    loop {
        let _doc = c.docs();
        if c.at_end() {
            break;
        }
        let list_kw = ["params", "states", "inputs", "unknowns"];
        if let Some(kw) = list_kw
            .iter()
            .find(|k| c.peek_ident(k) && c.peek2_is_brace())
        {
            c.next();
            let decls = match c.next() {
                Some(TokenTree::Group(g)) => parse_decl_list(g.stream(), diags),
                _ => unreachable!("checked by peek2_is_brace"),
            };
            match *kw {
                "params" => m.params.extend(decls),
                "states" => m.states.extend(decls),
                "inputs" => m.inputs.extend(decls),
                _ => m.unknowns.extend(decls),
            }
            continue;
        }
        if c.peek_ident("speed") && c.peek2_is_ident() {
            c.next();
            if let Some(id) = c.ident(diags, "the speed parameter's name") {
                if m.speed.is_some() {
                    diags.error(id.span(), "`speed` is given twice");
                }
                m.speed = Some(id);
            }
            c.expect_semi(diags, "after `speed NAME`");
            continue;
        }
        if c.peek_ident("group") && c.peek2_is_ident() {
            c.next();
            let Some(id) = c.ident(diags, "a group name") else {
                c.skip_statement();
                continue;
            };
            match c.next() {
                Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Brace => {
                    let names = parse_decl_list(g.stream(), diags)
                        .into_iter()
                        .map(|d| d.name)
                        .collect();
                    m.groups.push((id, names));
                }
                _ => diags.error(id.span(), "expected `{ state, ... }` after the group name"),
            }
            continue;
        }
        if c.peek_ident("const") {
            c.next();
            if let Some((id, e)) = parse_binding(&mut c, diags, "const") {
                m.consts.push((id, e));
            }
            continue;
        }
        if c.peek_ident("let") {
            c.next();
            if let Some((name, value)) = parse_binding(&mut c, diags, "let") {
                m.lets.push(Let { name, value });
            }
            continue;
        }
        if c.peek_ident("fn") {
            c.next();
            if let Some(f) = parse_fn(&mut c, diags) {
                m.fns.push(f);
            }
            continue;
        }
        if c.peek_require() {
            let span = c.span();
            c.next();
            if let Some(r) = parse_require(&mut c, diags, span) {
                m.requires.push(r);
            }
            continue;
        }
        // An equation.
        if let Some(eq) = parse_equation(&mut c, diags) {
            m.equations.push(eq);
        }
    }
    m
}

/// An equation `lhs == rhs;` at the cursor. A statement with `=` in it was meant as an
/// equation: if it does not parse, a placeholder keeps the equation count right (so no "needs
/// N equations" follows); `None` when nothing is to be counted.
fn parse_equation(c: &mut Cursor, diags: &mut Diagnostics) -> Option<Equation> {
    let span = c.span();
    let before = diags.count();
    let meant_equation = c.statement_has_eq();
    let placeholder = || Equation {
        lhs: placeholder_expr(span),
        rhs: placeholder_expr(span),
        span,
    };
    let Some(lhs) = parse_expr(c, diags, 0) else {
        c.skip_statement();
        return meant_equation.then(placeholder);
    };
    if c.peek_eqeq() {
        c.next();
        c.next();
    } else if c.peek_punct('=') {
        let s = c.span();
        diags.error(
            s,
            "an equation is written `lhs == rhs`: use `==` here (`=` is for `let` and `const`)",
        );
        c.next();
    } else {
        if diags.count() == before {
            let s = c.span();
            diags.error(
                s,
                "expected `==` in this equation (every statement that is not a declaration or \
                 `let` is an equation `lhs == rhs;`)",
            );
        }
        c.skip_statement();
        return meant_equation.then(placeholder);
    }
    let Some(rhs) = parse_expr(c, diags, 0) else {
        c.skip_statement();
        return Some(placeholder());
    };
    c.end_statement(diags, "this equation");
    Some(Equation { lhs, rhs, span })
}

fn parse_decl_list(ts: TokenStream, diags: &mut Diagnostics) -> Vec<Decl> {
    let mut c = Cursor::new(ts);
    let mut out = Vec::new();
    loop {
        let doc = c.docs();
        if c.at_end() {
            break;
        }
        match c.next() {
            Some(TokenTree::Ident(id)) => out.push(Decl {
                doc: doc.join("\n"),
                name: id,
            }),
            Some(t) => {
                diags.error(t.span(), "expected a name in this list (`{ a, b, c }`)");
                continue;
            }
            None => break,
        }
        if c.at_end() {
            break;
        }
        if !c.eat_punct(',') {
            let s = c.span();
            diags.error(s, "expected `,` between names");
            c.next();
        }
    }
    out
}

/// Parses `name = expr;` after `let` or `const`. Once the name is read, a binding whose value
/// does not parse is still returned, with a placeholder value, so its uses give no follow-on
/// "not defined" errors.
fn parse_binding(c: &mut Cursor, diags: &mut Diagnostics, kw: &str) -> Option<(Ident, Expr)> {
    let id = c.ident(diags, &format!("a name after `{kw}`"))?;
    if c.peek_eqeq() || !c.eat_punct('=') {
        let s = c.span();
        diags.error(
            s,
            format!("expected `=` after `{kw} {id}`: `{kw} {id} = ...;`"),
        );
        c.skip_statement();
        let p = placeholder_expr(id.span());
        return Some((id, p));
    }
    let e = parse_expr(c, diags, 0);
    let Some(e) = e else {
        c.skip_statement();
        let p = placeholder_expr(id.span());
        return Some((id, p));
    };
    c.end_statement(diags, &format!("this `{kw}`"));
    Some((id, e))
}

fn parse_require(c: &mut Cursor, diags: &mut Diagnostics, span: Span) -> Option<Require> {
    let cond = parse_cond(c, diags)?;
    let mut reason = String::new();
    if c.eat_punct(',') {
        match c.next() {
            Some(TokenTree::Literal(l)) => match string_literal(&l) {
                Some(s) => reason = s,
                None => diags.error(l.span(), "expected a string: `require cond, \"reason\";`"),
            },
            t => diags.error(
                t.map_or(span, |t| t.span()),
                "expected a string: `require cond, \"reason\";`",
            ),
        }
    }
    c.end_statement(diags, "this `require`");
    Some(Require { cond, reason, span })
}

/// Parses `name(args) { body }` after `fn`. Once the name is read, a function that does not
/// parse is still returned, with a placeholder body, so its calls give no follow-on
/// "unknown function" errors.
fn parse_fn(c: &mut Cursor, diags: &mut Diagnostics) -> Option<FnDef> {
    let name = c.ident(diags, "a function name after `fn`")?;
    let broken = |name: Ident, args: Vec<Ident>| FnDef {
        body: Block {
            lets: vec![],
            requires: vec![],
            value: Box::new(placeholder_expr(name.span())),
        },
        name,
        args,
    };
    let args = match c.next() {
        Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Parenthesis => {
            parse_decl_list(g.stream(), diags)
                .into_iter()
                .map(|d| d.name)
                .collect()
        }
        _ => {
            diags.error(
                name.span(),
                format!("expected `(args)` after the function name: `fn {name}(x) {{ ... }}`"),
            );
            return Some(broken(name, vec![]));
        }
    };
    match c.next() {
        Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Brace => {
            match parse_block(g.stream(), g.span(), diags, 0) {
                Some(body) => Some(FnDef { name, args, body }),
                None => Some(broken(name, args)),
            }
        }
        _ => {
            diags.error(
                name.span(),
                "expected `{ body }` after the function's arguments",
            );
            Some(broken(name, args))
        }
    }
}
