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
use expr::{
    parse_block, parse_bracketed, parse_cond, parse_expr, parse_range, placeholder_expr,
    string_literal,
};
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
/// `[pub] model Name { ... }`; families, `for`s and `sum`s come out expanded
/// ([`crate::families`]).
pub fn parse_source(
    tokens: TokenStream,
    resolve: &mut Resolver<'_>,
    diags: &mut Diagnostics,
) -> Option<ModelSource> {
    parse_source_with(tokens, resolve, &[], diags)
}

/// [`parse_source`] with new values for some of the model's `const`s (a tool's
/// `--const N=4`), applied after those of `include ... with`.
pub fn parse_source_with(
    tokens: TokenStream,
    resolve: &mut Resolver<'_>,
    consts: &[(String, f64)],
    diags: &mut Diagnostics,
) -> Option<ModelSource> {
    let mut src = parse_unexpanded(tokens, resolve, diags)?;
    for (name, v) in consts {
        let span = Span::call_site();
        let is_ident = name.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
            && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !is_ident {
            diags.error(
                span,
                format!("`{name}` cannot name a `const` (a name is a letter, then letters, digits or `_`): give the name of one of the model's consts"),
            );
            continue;
        }
        let value = Expr {
            kind: ExprKind::Num(*v),
            span,
            end: span,
        };
        src.overrides.push((Ident::new(name, span), value));
    }
    Some(crate::families::expand(src, diags))
}

/// The syntax tree as written (families and `for`s not yet expanded).
pub fn parse_unexpanded(
    tokens: TokenStream,
    resolve: &mut Resolver<'_>,
    diags: &mut Diagnostics,
) -> Option<ModelSource> {
    let mut fns = Vec::new();
    let mut includes = Vec::new();
    let mut model = None;
    let mut stack = IncludeStack::default();
    let mut overrides = Vec::new();
    parse_items(
        tokens,
        resolve,
        diags,
        &mut Items {
            fns: &mut fns,
            includes: &mut includes,
            model: &mut model,
            overrides: &mut overrides,
        },
        &mut stack,
    );
    match model {
        Some(model) => Some(ModelSource {
            fns,
            model,
            includes,
            overrides,
            incomplete: false,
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

/// What the top level of a source collects.
struct Items<'a> {
    fns: &'a mut Vec<FnDef>,
    includes: &'a mut Vec<String>,
    model: &'a mut Option<ModelDef>,
    overrides: &'a mut Vec<(Ident, Expr)>,
}

/// `with N = 4, M = 2 as Name` after `include "file"`: new values for the included model's
/// consts, and a new name for it.
#[derive(Default)]
struct Instance {
    consts: Vec<(Ident, Expr)>,
    rename: Option<Ident>,
    span: Option<Span>,
}

fn parse_instance(c: &mut Cursor, diags: &mut Diagnostics) -> Instance {
    let mut inst = Instance::default();
    if c.peek_ident("with") {
        inst.span = Some(c.span());
        c.next();
        while let Some(id) = c.ident(diags, "a const's name after `with`: `with N = 4`") {
            if !c.eat_punct('=') {
                let s = c.span();
                diags.error(s, format!("expected `=` after `{id}`: `with {id} = 4`"));
                break;
            }
            let Some(e) = parse_expr(c, diags, 0) else {
                break;
            };
            inst.consts.push((id, e));
            if !c.eat_punct(',') {
                break;
            }
        }
    }
    if c.peek_ident("as") {
        inst.span.get_or_insert(c.span());
        c.next();
        inst.rename = c.ident(
            diags,
            "the instance's model name after `as`: `as RoadTrain4`",
        );
    }
    inst
}

fn parse_items(
    tokens: TokenStream,
    resolve: &mut Resolver<'_>,
    diags: &mut Diagnostics,
    items: &mut Items<'_>,
    stack: &mut IncludeStack,
) {
    let Items {
        fns,
        includes,
        model,
        overrides,
    } = items;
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
                    let inst = parse_instance(&mut c, diags);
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
                            stack.paths.push(path.clone());
                            let had_model = model.is_some();
                            let mut inner = Items {
                                fns,
                                includes,
                                model,
                                overrides,
                            };
                            parse_items(ts, resolve, diags, &mut inner, stack);
                            stack.paths.pop();
                            apply_instance(inst, &path, had_model, model, overrides, diags);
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
                        **model = Some(m);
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

/// Gives the model an included file just defined the consts and the name of `inst`.
fn apply_instance(
    inst: Instance,
    path: &str,
    had_model: bool,
    model: &mut Option<ModelDef>,
    overrides: &mut Vec<(Ident, Expr)>,
    diags: &mut Diagnostics,
) {
    let Some(span) = inst.span else {
        return;
    };
    match model {
        Some(m) if !had_model => {
            overrides.extend(inst.consts);
            if let Some(name) = inst.rename {
                m.name = name;
            }
        }
        _ => diags.error(
            span,
            format!(
                "`{path}` defines no model, so `with`/`as` have nothing to apply to: include a                  model file, or drop `with ...`/`as ...`"
            ),
        ),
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
        coordinates: vec![],
        energies: vec![],
        fors: vec![],
        outputs: vec![],
        body_span,
    };
    let mut c = Cursor::new(body);
    loop {
        let doc = c.docs();
        if c.at_end() {
            break;
        }
        if c.peek_ident("output") && c.peek2_is_ident() {
            c.next();
            if let Some((name, value)) = parse_binding(&mut c, diags, "output") {
                m.outputs.push(crate::ast::OutputDef {
                    doc: doc.join("\n"),
                    name,
                    value,
                });
            }
            continue;
        }
        let list_kw = ["params", "states", "inputs", "unknowns", "coordinates"];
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
                "coordinates" => m.coordinates.extend(decls),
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
                    let names = parse_decl_list(g.stream(), diags);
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
        if c.peek_ident("fn") {
            c.next();
            if let Some(f) = parse_fn(&mut c, diags) {
                m.fns.push(f);
            }
            continue;
        }
        match parse_statement(&mut c, diags) {
            Some(Stmt::Let(l)) => m.lets.push(l),
            Some(Stmt::Require(r)) => m.requires.push(r),
            Some(Stmt::Equation(e)) => m.equations.push(e),
            Some(Stmt::Energy(e)) => m.energies.push(e),
            Some(Stmt::For(f)) => {
                let at = StmtPos {
                    lets: m.lets.len(),
                    requires: m.requires.len(),
                    equations: m.equations.len(),
                    energies: m.energies.len(),
                };
                m.fors.push((at, f));
            }
            None => {}
        }
    }
    m
}

/// One statement that a `for` may repeat, at the cursor: `let`, `require`, `for` or an
/// equation (also at model level, after the declarations are tried).
fn parse_statement(c: &mut Cursor, diags: &mut Diagnostics) -> Option<Stmt> {
    if c.peek_ident("let") {
        c.next();
        return parse_let(c, diags).map(Stmt::Let);
    }
    if c.peek_require() {
        let span = c.span();
        c.next();
        return parse_require(c, diags, span).map(Stmt::Require);
    }
    if c.peek_ident("for") {
        c.next();
        return parse_for(c, diags).map(Stmt::For);
    }
    // `kinetic EXPR;` etc.: a keyword, then an expression with no `=` in the statement
    // (a name `kinetic` in an equation stays a name).
    if let Some(TokenTree::Ident(kw)) = c.peek()
        && let Some(kind) = EnergyKind::from_keyword(&kw.to_string())
        && !c.statement_has_eq()
    {
        let span = kw.span();
        c.next();
        return match parse_expr(c, diags, 0) {
            Some(value) => {
                c.end_statement(diags, &format!("this `{}`", kind.keyword()));
                Some(Stmt::Energy(Energy { kind, value, span }))
            }
            None => {
                c.skip_statement();
                None
            }
        };
    }
    parse_equation(c, diags).map(Stmt::Equation)
}

/// `let name = e;` or `let name[i] = e;` after `let`.
fn parse_let(c: &mut Cursor, diags: &mut Diagnostics) -> Option<Let> {
    let index = match c.toks.get(c.pos + 1) {
        Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Bracket => {
            let g = g.clone();
            let name = c.ident(diags, "a name after `let`")?;
            c.next();
            let index = match parse_bracketed(&g, diags, 0) {
                Some(e) => e,
                None => placeholder_expr(g.span()),
            };
            // Reassemble `name = value` for the shared binding parser.
            let rest: TokenStream = std::iter::once(TokenTree::Ident(name))
                .chain(c.toks[c.pos..].iter().cloned())
                .collect();
            let mut inner = Cursor::new(rest);
            let binding = parse_binding(&mut inner, diags, "let");
            c.pos += inner.pos - 1;
            let (name, value) = binding?;
            return Some(Let {
                name,
                index: Some(Box::new(index)),
                value,
            });
        }
        _ => None,
    };
    let (name, value) = parse_binding(c, diags, "let")?;
    Some(Let { name, index, value })
}

/// `i in a..=b { statements }` after `for`.
fn parse_for(c: &mut Cursor, diags: &mut Diagnostics) -> Option<For> {
    let Some(var) = c.ident(
        diags,
        "a loop variable after `for`: `for i in 1..=N { ... }`",
    ) else {
        c.skip_statement();
        return None;
    };
    if !c.eat_ident("in") {
        let s = c.span();
        diags.error(
            s,
            format!("expected `in` after `for {var}`: `for {var} in 1..=N {{ ... }}`"),
        );
        c.skip_statement();
        return None;
    }
    let Some(range) = parse_range(c, diags) else {
        skip_to_brace(c);
        return None;
    };
    match c.next() {
        Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Brace => {
            let mut inner = Cursor::new(g.stream());
            let mut body = Vec::new();
            loop {
                let _doc = inner.docs();
                if inner.at_end() {
                    break;
                }
                if let Some(kw) = [
                    "params", "states", "inputs", "unknowns", "speed", "group", "const", "fn",
                ]
                .iter()
                .find(|k| inner.peek_ident(k))
                {
                    let s = inner.span();
                    diags.error(
                        s,
                        format!(
                            "`{kw}` cannot be inside a `for`: a `for` repeats `let`s,                              equations, `require`s and `for`s; declare a family with                              `name[a..=b]` in the list instead"
                        ),
                    );
                    inner.skip_statement();
                    continue;
                }
                if let Some(st) = parse_statement(&mut inner, diags) {
                    body.push(st);
                }
            }
            Some(For { var, range, body })
        }
        t => {
            diags.error(
                t.map_or_else(|| c.span_prev(), |t| t.span()),
                format!("expected `{{ ... }}` after the range: `for {var} in 1..=N {{ ... }}`"),
            );
            None
        }
    }
}

/// Skips to just after the next `{ ... }` group at this level (recovery in a `for` header).
fn skip_to_brace(c: &mut Cursor) {
    while let Some(t) = c.next() {
        if matches!(&t, TokenTree::Group(g) if g.delimiter() == Delimiter::Brace) {
            break;
        }
    }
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
            Some(TokenTree::Ident(id)) => {
                // `name[a..=b]`: a family.
                let range = match c.peek() {
                    Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Bracket => {
                        let g = g.clone();
                        c.next();
                        let mut inner = Cursor::new(g.stream());
                        let r = parse_range(&mut inner, diags);
                        if r.is_some() && !inner.at_end() {
                            let s = inner.span();
                            diags.error(
                                s,
                                "unexpected token after the range: a family is declared                                  `name[a..=b]`",
                            );
                        }
                        // A family whose range did not parse is still declared (as its
                        // plain name), so its uses give no follow-on errors.
                        r.map(Box::new)
                    }
                    _ => None,
                };
                out.push(Decl {
                    doc: doc.join("\n"),
                    name: id,
                    range,
                });
            }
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
