//! The DSL parser: a `proc_macro2::TokenStream` into the typed syntax tree of [`crate::ast`].
//!
//! Expressions use their own precedence-climbing parser, because the DSL's `^` is a power:
//! it binds tighter than `*`, `/` and unary minus and is right-associative (`-x^2` is −(x²),
//! `a^b^c` is a^(b^c)), which syn's Rust expression parser gets wrong.
//!
//! Errors are collected, not thrown: after a bad statement the parser skips to the next `;`
//! and goes on, so a user sees every syntax error of a model in one build.

use crate::ast::*;
use crate::diag::Diagnostics;
use proc_macro2::{Delimiter, Ident, Spacing, Span, TokenStream, TokenTree};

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
        let span = c.span();
        let before = diags.count();
        // A statement with `=` in it was meant as an equation: if it does not parse, a
        // placeholder keeps the equation count right (so no "needs N equations" follows).
        let meant_equation = c.statement_has_eq();
        let placeholder = || Equation {
            lhs: placeholder_expr(span),
            rhs: placeholder_expr(span),
            span,
        };
        let Some(lhs) = parse_expr(&mut c, diags, 0) else {
            c.skip_statement();
            if meant_equation {
                m.equations.push(placeholder());
            }
            continue;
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
                    "expected `==` in this equation (every statement that is not a declaration \
                     or `let` is an equation `lhs == rhs;`)",
                );
            }
            c.skip_statement();
            if meant_equation {
                m.equations.push(placeholder());
            }
            continue;
        }
        let Some(rhs) = parse_expr(&mut c, diags, 0) else {
            c.skip_statement();
            m.equations.push(placeholder());
            continue;
        };
        c.end_statement(diags, "this equation");
        m.equations.push(Equation { lhs, rhs, span });
    }
    m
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

fn parse_block(ts: TokenStream, span: Span, diags: &mut Diagnostics, depth: u32) -> Option<Block> {
    let mut c = Cursor::nested(ts, depth);
    let mut lets = Vec::new();
    let mut requires = Vec::new();
    loop {
        if c.peek_ident("let") {
            c.next();
            if let Some((name, value)) = parse_binding(&mut c, diags, "let") {
                lets.push(Let { name, value });
            }
            continue;
        }
        if c.peek_require() {
            let s = c.span();
            c.next();
            if let Some(r) = parse_require(&mut c, diags, s) {
                requires.push(r);
            }
            continue;
        }
        break;
    }
    if c.at_end() {
        diags.error(span, "this block has no value: end it with an expression");
        return None;
    }
    let value = parse_expr(&mut c, diags, 0)?;
    if !c.at_end() {
        let s = c.span();
        diags.error(
            s,
            "unexpected token after the block's value (a missing operator?)",
        );
        return None;
    }
    Some(Block {
        lets,
        requires,
        value: Box::new(value),
    })
}

fn parse_cond(c: &mut Cursor, diags: &mut Diagnostics) -> Option<Cond> {
    let start = c.pos;
    let lhs = parse_expr(c, diags, 0)?;
    let s = c.span();
    let op = if c.peek_eqeq() {
        diags.error(
            s,
            "`==` cannot be a condition (exact equality of reals); use `>=`, `>`, `<=` or `<`",
        );
        c.next();
        c.next();
        CmpOp::Ge
    } else if c.peek_punct2('>', '=') {
        c.next();
        c.next();
        CmpOp::Ge
    } else if c.peek_punct2('<', '=') {
        c.next();
        c.next();
        CmpOp::Le
    } else if c.eat_punct('>') {
        CmpOp::Gt
    } else if c.eat_punct('<') {
        CmpOp::Lt
    } else {
        diags.error(s, "expected a comparison (`>=`, `>`, `<=`, `<`)");
        return None;
    };
    let rhs = parse_expr(c, diags, 0)?;
    let text = c.text_since(start);
    Some(Cond { lhs, op, rhs, text })
}

fn binop(c: &Cursor) -> Option<(BinOp, u8)> {
    match c.peek() {
        Some(TokenTree::Punct(p)) => match p.as_char() {
            '+' => Some((BinOp::Add, 1)),
            '-' => Some((BinOp::Sub, 1)),
            '*' => Some((BinOp::Mul, 2)),
            '/' => Some((BinOp::Div, 2)),
            _ => None,
        },
        _ => None,
    }
}

/// Precedence climbing: `+ -` (1) below `* /` (2) below unary minus below `^`.
fn parse_expr(c: &mut Cursor, diags: &mut Diagnostics, min: u8) -> Option<Expr> {
    let mut lhs = parse_unary(c, diags)?;
    while let Some((op, prec)) = binop(c) {
        if prec < min {
            break;
        }
        c.next();
        let rhs = parse_expr(c, diags, prec + 1)?;
        let (span, end) = (lhs.span, rhs.end);
        lhs = Expr {
            kind: ExprKind::Bin(op, Box::new(lhs), Box::new(rhs)),
            span,
            end,
        };
    }
    Some(lhs)
}

/// Every operand: one level deeper than the expression it is part of.
fn parse_unary(c: &mut Cursor, diags: &mut Diagnostics) -> Option<Expr> {
    nested(c, diags, parse_unary_inner)
}

/// Runs `f` one nesting level deeper, or reports the [`MAX_NESTING`] limit on the next token.
fn nested(
    c: &mut Cursor,
    diags: &mut Diagnostics,
    f: fn(&mut Cursor, &mut Diagnostics) -> Option<Expr>,
) -> Option<Expr> {
    if c.depth > MAX_NESTING {
        let s = c.span();
        diags.error(
            s,
            format!(
                "expression nested deeper than {MAX_NESTING} levels (of parentheses, calls, \
                 `if`s, unary minus or powers); split it with `let`"
            ),
        );
        return None;
    }
    c.depth += 1;
    let r = crate::grow(|| f(c, diags));
    c.depth -= 1;
    r
}

fn parse_unary_inner(c: &mut Cursor, diags: &mut Diagnostics) -> Option<Expr> {
    if c.peek_punct('-') {
        let span = c.span();
        c.next();
        let e = parse_unary(c, diags)?;
        let end = e.end;
        return Some(Expr {
            kind: ExprKind::Neg(Box::new(e)),
            span,
            end,
        });
    }
    parse_pow(c, diags)
}

fn parse_pow(c: &mut Cursor, diags: &mut Diagnostics) -> Option<Expr> {
    let base = parse_primary(c, diags)?;
    if c.eat_punct('^') {
        // Right-associative; the exponent may carry a unary minus (`x^-1`).
        let exp = parse_unary(c, diags)?;
        let (span, end) = (base.span, exp.end);
        return Some(Expr {
            kind: ExprKind::Bin(BinOp::Pow, Box::new(base), Box::new(exp)),
            span,
            end,
        });
    }
    Some(base)
}

fn parse_primary(c: &mut Cursor, diags: &mut Diagnostics) -> Option<Expr> {
    crate::grow(|| parse_primary_inner(c, diags))
}

fn parse_primary_inner(c: &mut Cursor, diags: &mut Diagnostics) -> Option<Expr> {
    let span = c.span();
    if c.peek_punct(';') {
        // Not consumed: error recovery skips to this `;`, not past the next statement.
        diags.error(
            span,
            "expected an expression before `;`: an operand is missing",
        );
        return None;
    }
    match c.next() {
        Some(TokenTree::Literal(l)) => match number_literal(&l) {
            Some(v) => Some(Expr {
                kind: ExprKind::Num(v),
                span,
                end: span,
            }),
            None => {
                diags.error(span, format!("`{l}` is not a number"));
                None
            }
        },
        Some(TokenTree::Ident(id)) if id == "if" => {
            let cond = parse_cond(c, diags)?;
            let then = match c.next() {
                Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Brace => {
                    parse_block(g.stream(), g.span(), diags, c.depth)?
                }
                _ => {
                    diags.error(span, "expected `{ value }` after the `if` condition");
                    return None;
                }
            };
            if !c.eat_ident("else") {
                diags.error(
                    span,
                    "an `if` needs an `else`: both branches must give a value",
                );
                return None;
            }
            let els = if c.peek_ident("if") {
                let s = c.span();
                let mut e = nested(c, diags, parse_primary)?;
                Block {
                    lets: vec![],
                    requires: vec![],
                    value: Box::new(Expr {
                        kind: e.take_kind(),
                        span: s,
                        end: e.end,
                    }),
                }
            } else {
                match c.next() {
                    Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Brace => {
                        parse_block(g.stream(), g.span(), diags, c.depth)?
                    }
                    _ => {
                        diags.error(span, "expected `{ value }` after `else`");
                        return None;
                    }
                }
            };
            Some(Expr {
                kind: ExprKind::If(Box::new(cond), then, els),
                span,
                end: c.span_prev(),
            })
        }
        Some(TokenTree::Ident(id)) => {
            if let Some(TokenTree::Group(g)) = c.peek()
                && g.delimiter() == Delimiter::Parenthesis
            {
                let g = g.clone();
                c.next();
                let args = parse_args(g.stream(), g.span(), diags, c.depth)?;
                return Some(Expr {
                    kind: ExprKind::Call(id, args),
                    span,
                    end: g.span_close(),
                });
            }
            Some(Expr {
                kind: ExprKind::Ident(id),
                span,
                end: span,
            })
        }
        Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Parenthesis => {
            let mut inner = Cursor::nested(g.stream(), c.depth);
            if inner.at_end() {
                diags.error(g.span(), "empty parentheses");
                return None;
            }
            let mut e = parse_expr(&mut inner, diags, 0)?;
            if !inner.at_end() {
                let s = inner.span();
                diags.error(s, "unexpected token in parentheses (a missing operator?)");
                return None;
            }
            Some(Expr {
                kind: e.take_kind(),
                span: g.span_open(),
                end: g.span_close(),
            })
        }
        Some(t) => {
            diags.error(t.span(), format!("expected an expression, found `{t}`"));
            None
        }
        None => {
            diags.error(
                c.span_prev(),
                "expected an expression here, but the statement ended",
            );
            None
        }
    }
}

fn parse_args(
    ts: TokenStream,
    span: Span,
    diags: &mut Diagnostics,
    depth: u32,
) -> Option<Vec<Expr>> {
    let mut c = Cursor::nested(ts, depth);
    let mut out = Vec::new();
    while !c.at_end() {
        out.push(parse_expr(&mut c, diags, 0)?);
        if c.at_end() {
            break;
        }
        if !c.eat_punct(',') {
            let s = c.span();
            diags.error(s, "expected `,` between arguments");
            return None;
        }
    }
    let _ = span;
    Some(out)
}

/// The value of a string literal token, if it is one (plain `"..."` only).
fn string_literal(l: &proc_macro2::Literal) -> Option<String> {
    let s = l.to_string();
    let inner = s.strip_prefix('"')?.strip_suffix('"')?;
    // Undo the escapes `Literal`'s Display may write (it differs between the compiler's and
    // proc-macro2's own lexer, e.g. `\'`), so doc texts are the same on both paths.
    let mut out = String::with_capacity(inner.len());
    let mut chars = inner.chars();
    while let Some(c) = chars.next() {
        if c != '\\' {
            out.push(c);
            continue;
        }
        match chars.next()? {
            'n' => out.push('\n'),
            't' => out.push('\t'),
            'r' => out.push('\r'),
            '0' => out.push('\0'),
            'u' => {
                let hex: String = chars.by_ref().skip(1).take_while(|&h| h != '}').collect();
                out.push(char::from_u32(u32::from_str_radix(&hex, 16).ok()?)?);
            }
            '\n' => {
                // A line continuation: skip the newline and leading white space.
                let rest: String = chars.clone().collect();
                let trimmed = rest.trim_start();
                let skip = rest.chars().count() - trimmed.chars().count();
                for _ in 0..skip {
                    chars.next();
                }
            }
            other => out.push(other),
        }
    }
    Some(out)
}

/// The value of a number literal token (`2`, `0.5`, `1e-3`, `9.81_f64`).
fn number_literal(l: &proc_macro2::Literal) -> Option<f64> {
    let s = l.to_string().replace('_', "");
    let s = s
        .strip_suffix("f64")
        .or_else(|| s.strip_suffix("f32"))
        .unwrap_or(&s);
    if s.starts_with('"') || s.starts_with('\'') || s.starts_with('b') {
        return None;
    }
    s.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// Keywords that begin a statement in a model body.
const STATEMENT_KEYWORDS: &[&str] = &[
    "params", "states", "inputs", "unknowns", "speed", "group", "const", "let", "fn", "require",
];

/// An expression that stands for one that did not parse (its error is already recorded): a
/// NaN, which no literal can write. Placeholders keep the names and the number of equations of
/// a broken model right, so the checks that follow report no follow-on errors;
/// [`is_placeholder`] tells them apart.
fn placeholder_expr(span: Span) -> Expr {
    Expr {
        kind: ExprKind::Num(f64::NAN),
        span,
        end: span,
    }
}

/// Whether `e` is the placeholder of an expression that did not parse.
pub fn is_placeholder(e: &Expr) -> bool {
    matches!(e.kind, ExprKind::Num(v) if v.is_nan())
}

/// A cursor over one level of a token stream.
struct Cursor {
    toks: Vec<TokenTree>,
    pos: usize,
    /// The nesting level of the expression being parsed (see [`MAX_NESTING`]).
    depth: u32,
}

impl Cursor {
    fn new(ts: TokenStream) -> Self {
        Self::nested(ts, 0)
    }

    /// A cursor over a group inside an expression at nesting level `depth`.
    fn nested(ts: TokenStream, depth: u32) -> Self {
        Self {
            toks: ts.into_iter().collect(),
            pos: 0,
            depth,
        }
    }

    fn at_end(&self) -> bool {
        self.pos >= self.toks.len()
    }

    fn peek(&self) -> Option<&TokenTree> {
        self.toks.get(self.pos)
    }

    fn next(&mut self) -> Option<TokenTree> {
        let t = self.toks.get(self.pos).cloned();
        if t.is_some() {
            self.pos += 1;
        }
        t
    }

    /// The span of the next token, or of the last one at the end.
    fn span(&self) -> Span {
        self.toks
            .get(self.pos)
            .or_else(|| self.toks.last())
            .map_or_else(Span::call_site, |t| t.span())
    }

    /// The span of the previous token.
    fn span_prev(&self) -> Span {
        self.toks
            .get(self.pos.saturating_sub(1))
            .map_or_else(Span::call_site, |t| t.span())
    }

    fn peek_ident(&self, name: &str) -> bool {
        matches!(self.peek(), Some(TokenTree::Ident(i)) if i == name)
    }

    fn peek2_is_brace(&self) -> bool {
        matches!(self.toks.get(self.pos + 1), Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Brace)
    }

    /// Whether a `require` statement starts here: the word `require` not followed by an
    /// operator, `=`, `,`, `;` or the end (then it is a name, e.g. a parameter `require`, in
    /// an equation or a block's value).
    fn peek_require(&self) -> bool {
        self.peek_ident("require")
            && match self.toks.get(self.pos + 1) {
                None => false,
                Some(TokenTree::Punct(p)) => p.as_char() == '-',
                Some(_) => true,
            }
    }

    fn peek2_is_ident(&self) -> bool {
        matches!(self.toks.get(self.pos + 1), Some(TokenTree::Ident(_)))
    }

    fn eat_ident(&mut self, name: &str) -> bool {
        if self.peek_ident(name) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    fn peek_punct(&self, ch: char) -> bool {
        matches!(self.peek(), Some(TokenTree::Punct(p)) if p.as_char() == ch)
    }

    fn peek_punct2(&self, a: char, b: char) -> bool {
        matches!(self.peek(), Some(TokenTree::Punct(p)) if p.as_char() == a && p.spacing() == Spacing::Joint)
            && matches!(self.toks.get(self.pos + 1), Some(TokenTree::Punct(p)) if p.as_char() == b)
    }

    fn peek_eqeq(&self) -> bool {
        self.peek_punct2('=', '=')
    }

    fn eat_punct(&mut self, ch: char) -> bool {
        if self.peek_punct(ch) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    fn ident(&mut self, diags: &mut Diagnostics, what: &str) -> Option<Ident> {
        match self.peek() {
            Some(TokenTree::Ident(i)) => {
                let i = i.clone();
                self.pos += 1;
                Some(i)
            }
            _ => {
                let s = self.span();
                diags.error(s, format!("expected {what}"));
                None
            }
        }
    }

    fn expect_semi(&mut self, diags: &mut Diagnostics, what: &str) {
        if !self.eat_punct(';') {
            let s = self.span_prev();
            diags.error(s, format!("expected `;` {what}"));
            self.skip_statement();
        }
    }

    /// Whether the statement at the cursor (up to the next `;` at this level) contains `=`.
    fn statement_has_eq(&self) -> bool {
        self.toks[self.pos.min(self.toks.len())..]
            .iter()
            .take_while(|t| !matches!(t, TokenTree::Punct(p) if p.as_char() == ';'))
            .any(|t| matches!(t, TokenTree::Punct(p) if p.as_char() == '='))
    }

    /// Ends a statement whose value has been parsed: eats its `;`. If the `;` is missing, says
    /// so at the last token of `what`, and skips the rest only if it does not look like the
    /// next statement (a keyword, or a statement with `=`), so one missing `;` costs no more
    /// than one error and loses no following equation.
    fn end_statement(&mut self, diags: &mut Diagnostics, what: &str) {
        if self.eat_punct(';') {
            return;
        }
        let s = self.span_prev();
        diags.error(
            s,
            format!("expected `;` after {what}: end every statement with `;`"),
        );
        let next_starts_statement =
            STATEMENT_KEYWORDS.iter().any(|k| self.peek_ident(k)) || self.statement_has_eq();
        if !next_starts_statement {
            self.skip_statement();
        }
    }

    /// Skips to just after the next `;` at this level (error recovery).
    fn skip_statement(&mut self) {
        while let Some(t) = self.next() {
            if matches!(&t, TokenTree::Punct(p) if p.as_char() == ';') {
                break;
            }
        }
    }

    /// Doc comments (`#[doc = "..."]`) at the cursor, consumed.
    fn docs(&mut self) -> Vec<String> {
        let mut out = Vec::new();
        while self.peek_punct('#') {
            let Some(TokenTree::Group(g)) = self.toks.get(self.pos + 1) else {
                break;
            };
            if g.delimiter() != Delimiter::Bracket {
                break;
            }
            let inner: Vec<TokenTree> = g.stream().into_iter().collect();
            if let [
                TokenTree::Ident(i),
                TokenTree::Punct(_),
                TokenTree::Literal(l),
            ] = &inner[..]
                && i == "doc"
                && let Some(s) = string_literal(l)
            {
                out.push(s.trim().to_string());
            }
            self.pos += 2;
        }
        out
    }

    /// The tokens from `start` to the cursor, as text.
    fn text_since(&self, start: usize) -> String {
        let ts: TokenStream = self.toks[start..self.pos].iter().cloned().collect();
        ts.to_string()
    }
}

/// Parses a whole token stream as one expression (for [`crate::text`]).
pub(crate) fn parse_standalone_expr(ts: TokenStream, diags: &mut Diagnostics) -> Option<Expr> {
    let mut c = Cursor::new(ts);
    let e = parse_expr(&mut c, diags, 0)?;
    if !c.at_end() {
        let s = c.span();
        diags.error(s, "unexpected token after the expression");
        return None;
    }
    Some(e)
}
