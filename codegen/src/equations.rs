//! The derived equations of motion of a model, printed for an engineer to read: one line per
//! reduced equation `Σ_j A_ij der(x_j) == −R_i`, in DSL syntax or as LaTeX (`cargo run -p
//! codegen -- equations FILE.ctc [--latex]`, `ctc equations MODEL|FILE [--latex]`).
//!
//! The expressions are the engine's canonical forms (like terms collected, numbers folded),
//! written with quotients: a factor with a negative power goes into a denominator.

use crate::derive::System;
use crate::expr::{ExprId, Graph, Node};
use std::fmt::Write;

/// How the equations are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Syntax {
    /// DSL syntax: `(m + mc) * der(Y_dot) == ...;`.
    Dsl,
    /// LaTeX (an `align*` body, one equation per line).
    Latex,
}

/// The equations of motion of `sys`, one per line (LaTeX: an `align*` environment). Each
/// reduced equation `A_i ẋ + R_i = 0` is written `Σ_j A_ij der(x_j) == −R_i`.
pub fn equations(sys: &System, syntax: Syntax) -> String {
    let mut g = sys.lowered.graph.clone();
    let l = &sys.lowered;
    let mut out = String::new();
    if syntax == Syntax::Latex {
        out.push_str("\\begin{align*}\n");
    }
    let n = sys.a.len();
    for i in 0..n {
        let terms: Vec<ExprId> = (0..n)
            .map(|j| {
                let d = g.sym(l.ders[j]);
                g.mul(&[sys.a[i][j], d])
            })
            .collect();
        let lhs = g.add(&terms);
        let rhs = g.neg(sys.rem[i]);
        let p = Printer { g: &g, syntax };
        let (ls, rs) = (p.show(lhs), p.show(rhs));
        match syntax {
            Syntax::Dsl => {
                let _ = writeln!(out, "{ls} == {rs};");
            }
            Syntax::Latex => {
                let end = if i + 1 < n { " \\\\" } else { "" };
                let _ = writeln!(out, "  {ls} &= {rs}{end}");
            }
        }
    }
    if syntax == Syntax::Latex {
        out.push_str("\\end{align*}\n");
    }
    out
}

struct Printer<'a> {
    g: &'a Graph,
    syntax: Syntax,
}

fn fmt_num(v: f64) -> String {
    if v.fract() == 0.0 && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        format!("{v}")
    }
}

const GREEK: &[&str] = &[
    "alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa",
    "lambda", "mu", "nu", "xi", "pi", "rho", "sigma", "tau", "upsilon", "phi", "chi", "psi",
    "omega", "Gamma", "Delta", "Theta", "Lambda", "Xi", "Pi", "Sigma", "Upsilon", "Phi", "Psi",
    "Omega",
];

/// A name in LaTeX: Greek letters spelled out, `q_dot` and `der(q)` as `\dot{q}`, `der(q_dot)`
/// as `\ddot{q}`, the rest of a name after its first letter (or after `_`) as a subscript.
pub fn latex_name(name: &str) -> String {
    if let Some(inner) = name.strip_prefix("der(").and_then(|s| s.strip_suffix(')')) {
        return match inner.strip_suffix("_dot") {
            Some(q) => format!("\\ddot{{{}}}", latex_name(q)),
            None => format!("\\dot{{{}}}", latex_name(inner)),
        };
    }
    if let Some(q) = name.strip_suffix("_dot") {
        return format!("\\dot{{{}}}", latex_name(q));
    }
    let word = |w: &str| {
        if GREEK.contains(&w) {
            format!("\\{w}")
        } else {
            w.to_string()
        }
    };
    if let Some((base, sub)) = name.split_once('_') {
        let sub: Vec<String> = sub.split('_').map(word).collect();
        return format!("{}_{{{}}}", latex_name(base), sub.join(","));
    }
    if GREEK.contains(&name) || name.chars().count() == 1 {
        return word(name);
    }
    // A Greek letter numbered by digits (`phi1`): the letter with the number as its subscript.
    if let Some((g, n)) = GREEK.iter().find_map(|g| {
        let n = name.strip_prefix(g)?;
        n.bytes().all(|b| b.is_ascii_digit()).then_some((g, n))
    }) {
        return format!("\\{g}_{{{n}}}");
    }
    let mut chars = name.chars();
    let first = chars.next().unwrap_or('x');
    let rest: String = chars.collect();
    if rest.len() <= 4 || GREEK.contains(&rest.as_str()) {
        format!("{first}_{{{}}}", word(&rest))
    } else {
        format!("\\mathrm{{{name}}}")
    }
}

impl Printer<'_> {
    fn show(&self, id: ExprId) -> String {
        let mut s = String::new();
        self.expr(id, 0, &mut s);
        s
    }

    fn latex(&self) -> bool {
        self.syntax == Syntax::Latex
    }

    fn open(&self, s: &mut String) {
        s.push_str(if self.latex() { "\\left(" } else { "(" });
    }

    fn close(&self, s: &mut String) {
        s.push_str(if self.latex() { "\\right)" } else { ")" });
    }

    /// Writes `id` at precedence `prec` (0 top, 1 sum operand, 2 product operand, 3 power
    /// base or exponent).
    fn expr(&self, id: ExprId, prec: u8, s: &mut String) {
        crate::grow(|| self.node(id, prec, s));
    }

    fn node(&self, id: ExprId, prec: u8, s: &mut String) {
        let g = self.g;
        match g.node(id) {
            Node::Num(b) => {
                let v = f64::from_bits(*b);
                if v < 0.0 && prec > 0 {
                    self.open(s);
                    s.push_str(&fmt_num(v));
                    self.close(s);
                } else {
                    s.push_str(&fmt_num(v));
                }
            }
            Node::Sym(x) => {
                let name = g.sym_name(*x);
                if self.latex() {
                    s.push_str(&latex_name(name));
                } else {
                    s.push_str(name);
                }
            }
            Node::Add(ts) => {
                if prec > 1 {
                    self.open(s);
                }
                for (i, &t) in ts.iter().enumerate() {
                    let (c, fs) = self.coef(t);
                    if i == 0 {
                        if c < 0.0 {
                            s.push('-');
                        }
                    } else {
                        s.push_str(if c < 0.0 { " - " } else { " + " });
                    }
                    self.term(c.abs(), &fs, s);
                }
                if prec > 1 {
                    self.close(s);
                }
            }
            Node::Mul(_) => {
                let (c, fs) = self.coef(id);
                let paren = prec > 2 || (prec > 0 && c < 0.0);
                if paren {
                    self.open(s);
                }
                if c < 0.0 {
                    s.push('-');
                }
                self.term(c.abs(), &fs, s);
                if paren {
                    self.close(s);
                }
            }
            Node::Pow(a, b) => {
                let k = g.as_num(*b);
                if k.is_some_and(|k| k < 0.0) {
                    // A lone quotient: 1 / a^k.
                    if prec > 1 {
                        self.open(s);
                    }
                    self.term(1.0, &[id], s);
                    if prec > 1 {
                        self.close(s);
                    }
                    return;
                }
                if k == Some(0.5) {
                    if self.latex() {
                        s.push_str("\\sqrt{");
                        self.expr(*a, 0, s);
                        s.push('}');
                    } else {
                        s.push_str("sqrt(");
                        self.expr(*a, 0, s);
                        s.push(')');
                    }
                    return;
                }
                self.expr(*a, 3, s);
                if self.latex() {
                    s.push_str("^{");
                    self.expr(*b, 0, s);
                    s.push('}');
                } else {
                    s.push('^');
                    self.expr(*b, 3, s);
                }
            }
            Node::Call(func, a) => {
                let name = func.name();
                if self.latex() {
                    match name {
                        "abs" => {
                            s.push_str("\\left|");
                            self.expr(*a, 0, s);
                            s.push_str("\\right|");
                            return;
                        }
                        "sign" | "atan" => {
                            let _ = write!(s, "\\operatorname{{{name}}}");
                        }
                        _ => {
                            let _ = write!(s, "\\{name}");
                        }
                    }
                    self.open(s);
                    self.expr(*a, 0, s);
                    self.close(s);
                } else {
                    let _ = write!(s, "{name}(");
                    self.expr(*a, 0, s);
                    s.push(')');
                }
            }
            Node::Switch { c, pos, zero, neg } => {
                let op = if zero == pos { ">=" } else { ">" };
                if self.latex() {
                    let op = if zero == pos { "\\ge" } else { ">" };
                    s.push_str("\\begin{cases} ");
                    self.expr(*pos, 0, s);
                    s.push_str(" & ");
                    self.expr(*c, 0, s);
                    let _ = write!(s, " {op} 0 \\\\ ");
                    self.expr(*neg, 0, s);
                    s.push_str(" & \\text{otherwise} \\end{cases}");
                } else {
                    s.push_str("(if ");
                    self.expr(*c, 0, s);
                    let _ = write!(s, " {op} 0 {{ ");
                    self.expr(*pos, 0, s);
                    s.push_str(" } else { ");
                    self.expr(*neg, 0, s);
                    s.push_str(" })");
                }
            }
        }
    }

    /// A term's numeric coefficient and its other factors.
    fn coef(&self, t: ExprId) -> (f64, Vec<ExprId>) {
        let g = self.g;
        match g.node(t) {
            Node::Num(b) => (f64::from_bits(*b), vec![]),
            Node::Mul(fs) => match g.as_num(fs[0]) {
                Some(c) => (c, fs[1..].to_vec()),
                None => (1.0, fs.to_vec()),
            },
            _ => (1.0, vec![t]),
        }
    }

    /// `c · Π fs` with `c ≥ 0`, the factors with negative powers as a denominator.
    fn term(&self, c: f64, fs: &[ExprId], s: &mut String) {
        let g = self.g;
        let mut num: Vec<(ExprId, Option<f64>)> = Vec::new();
        let mut den: Vec<(ExprId, f64)> = Vec::new();
        for &f in fs {
            match g.node(f) {
                Node::Pow(b, e) if g.as_num(*e).is_some_and(|k| k < 0.0) => {
                    den.push((*b, -g.as_num(*e).unwrap_or(1.0)));
                }
                _ => num.push((f, None)),
            }
        }
        let mut top = String::new();
        let sep = if self.latex() { " " } else { " * " };
        let show_c = c != 1.0 || num.is_empty();
        if show_c {
            top.push_str(&fmt_num(c));
        }
        let many = num.len() + usize::from(show_c) > 1;
        for (i, (f, _)) in num.iter().enumerate() {
            if i > 0 || show_c {
                top.push_str(sep);
            }
            // A lone sum at the top of a quotient needs no parentheses in LaTeX's \frac.
            let prec = if many || (!self.latex() && !den.is_empty()) {
                2
            } else {
                1
            };
            self.expr(*f, prec, &mut top);
        }
        if den.is_empty() {
            s.push_str(&top);
            return;
        }
        let mut bottom = String::new();
        let many_den = den.len() > 1;
        for (i, (b, k)) in den.iter().enumerate() {
            if i > 0 {
                bottom.push_str(sep);
            }
            if *k == 1.0 {
                let prec = if self.latex() && !many_den { 1 } else { 2 };
                self.expr(*b, prec, &mut bottom);
            } else {
                self.expr(*b, 3, &mut bottom);
                if self.latex() {
                    let _ = write!(bottom, "^{{{}}}", fmt_num(*k));
                } else {
                    let _ = write!(bottom, "^{}", fmt_num(*k));
                }
            }
        }
        if self.latex() {
            let _ = write!(s, "\\frac{{{top}}}{{{bottom}}}");
        } else if many_den {
            let _ = write!(s, "{top} / ({bottom})");
        } else {
            let _ = write!(s, "{top} / {bottom}");
        }
    }
}
