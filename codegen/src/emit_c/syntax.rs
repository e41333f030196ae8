//! C's spelling: number, comment and string literals, parentheses, and [`CSyntax`], the C
//! side of the walk shared with the Rust emitter ([`crate::emit::walk`]).

use crate::emit::walk::{AtZero, Code, Prec, Syntax};
use crate::expr::{Func, SymId};
use std::collections::{BTreeSet, HashMap};
use std::fmt::Write as _;

/// A number as a C `double` literal (shortest round trip; `NAN`/`HUGE_VAL` from `<math.h>`).
pub(super) fn num(v: f64) -> String {
    if v.is_nan() {
        "NAN".into()
    } else if v.is_infinite() {
        if v > 0.0 { "HUGE_VAL" } else { "-HUGE_VAL" }.into()
    } else {
        format!("{v:?}")
    }
}

/// Text safe inside a `/* */` comment (no comment delimiters, no trigraphs).
pub(super) fn comment(s: &str) -> String {
    s.replace("*/", "* /")
        .replace("/*", "/ *")
        .replace("??", "? ?")
}

/// A C string literal: quotes, backslashes and `?` (trigraphs) escaped, non-ASCII bytes as
/// octal escapes, so the bytes are UTF-8 on any compiler.
pub(super) fn string(s: &str) -> String {
    let mut out = String::from("\"");
    for b in s.bytes() {
        match b {
            b'"' => out.push_str("\\\""),
            b'\\' => out.push_str("\\\\"),
            b'?' => out.push_str("\\?"),
            b'\n' => out.push_str("\\n"),
            0x20..=0x7e => out.push(b as char),
            _ => {
                let _ = write!(out, "\\{b:03o}");
            }
        }
    }
    out.push('"');
    out
}

pub(super) fn wrap(c: Code<String>, min: Prec) -> String {
    if c.prec < min {
        format!("({})", c.text)
    } else {
        c.text
    }
}

/// `-(e)`, without parentheses around a name or a call, and `-(-e)` as `e` (negation is exact).
pub(super) fn negate(c: Code<String>) -> String {
    if c.prec == Prec::Unary
        && let Some(rest) = c.text.strip_prefix('-')
    {
        rest.to_string()
    } else if c.prec == Prec::Atom {
        format!("-{}", c.text)
    } else {
        format!("-({})", c.text)
    }
}

/// C's spelling of the shared walk ([`crate::emit::walk`]); temporaries `tK` are numbered
/// from `next` on, so they are distinct across the bodies of one function.
pub(super) struct CSyntax<'a> {
    pub names: &'a HashMap<SymId, String>,
    pub pfx: &'a str,
    pub next: usize,
    /// Whether the code calls the `powi` helper.
    pub powi: bool,
    /// Whether the code calls the `sign` helper.
    pub sign: bool,
}

impl Syntax for CSyntax<'_> {
    type Text = String;
    type Stmt = String;

    fn num(&mut self, v: f64) -> String {
        num(v)
    }

    fn sym(&mut self, s: SymId) -> String {
        self.names[&s].clone()
    }

    fn wrap(&self, c: Code<String>, min: Prec) -> String {
        wrap(c, min)
    }

    fn sum(&mut self, first: String, rest: Vec<(bool, String)>) -> String {
        let mut out = first;
        for (negated, t) in rest {
            out.push_str(if negated { " - " } else { " + " });
            out.push_str(&t);
        }
        out
    }

    fn product(&mut self, num: Vec<String>, mut den: Vec<String>) -> String {
        let s = num.join(" * ");
        if den.is_empty() {
            return s;
        }
        let d = if den.len() == 1 {
            den.pop().expect("one")
        } else {
            format!("({})", den.join(" * "))
        };
        format!("{s} / {d}")
    }

    fn negate_product(&mut self, s: String) -> String {
        if s.starts_with('-') {
            format!("-({s})")
        } else {
            format!("-{s}")
        }
    }

    fn powi(&mut self, base: Code<String>, k: f64) -> String {
        self.powi = true;
        format!("{}_powi({}, {}L)", self.pfx, base.text, k as i64)
    }

    fn sqrt(&mut self, base: Code<String>) -> String {
        format!("sqrt({})", base.text)
    }

    fn powf(&mut self, base: Code<String>, exponent: String) -> String {
        format!("pow({}, {exponent})", base.text)
    }

    fn call(&mut self, f: Func, arg: Code<String>) -> String {
        let arg = arg.text;
        match f {
            Func::Sign => {
                self.sign = true;
                format!("{}_sign({arg})", self.pfx)
            }
            Func::Sin => format!("sin({arg})"),
            Func::Cos => format!("cos({arg})"),
            Func::Tan => format!("tan({arg})"),
            Func::Atan => format!("atan({arg})"),
            Func::Exp => format!("exp({arg})"),
            Func::Ln => format!("log({arg})"),
            Func::Abs => format!("fabs({arg})"),
        }
    }

    fn switch(
        &mut self,
        c: Code<String>,
        pos: Code<String>,
        neg: Code<String>,
        zero: AtZero<Code<String>>,
    ) -> String {
        let cc = wrap(c, Prec::Sum);
        let p = wrap(pos, Prec::Sum);
        let n = wrap(neg, Prec::Sum);
        match zero {
            AtZero::Pos => format!("{cc} >= 0.0 ? {p} : {n}"),
            AtZero::Neg => format!("{cc} > 0.0 ? {p} : {n}"),
            AtZero::Own(z) => {
                let z = wrap(z, Prec::Sum);
                format!("{cc} > 0.0 ? {p} : {cc} < 0.0 ? {n} : {z}")
            }
        }
    }

    fn bind(&mut self, value: String) -> (String, Vec<String>) {
        let name = format!("t{}", self.next);
        self.next += 1;
        let stmt = format!("const double {name} = {value};");
        (name, vec![stmt])
    }

    fn finish(&mut self) -> Vec<String> {
        Vec::new()
    }
}

/// Straight-line code for a set of roots: the bindings and each root's expression.
pub(super) struct Body {
    pub lets: Vec<String>,
    pub roots: Vec<Code<String>>,
    pub used: BTreeSet<SymId>,
}
