//! Emission of self-contained C99 (a header and a source file) for a derived [`System`], for
//! tools outside Rust: MATLAB/Simulink S-functions, Modelica external functions, Python
//! (ctypes/cffi), embedded controllers. The contract is in `docs/c-code.md`.
//!
//! The C is written from the same derived system, with the same shared subexpressions
//! ([`crate::cse`]) and the same order of floating-point operations as the Rust of
//! [`crate::emit`], and the mass-matrix block solve is nalgebra's LU with partial pivoting
//! written out (same pivots, same operations), so compiled without contraction of `a * b + c`
//! into fused multiply-adds (`-std=c99`, or `-ffp-contract=off`) it agrees with the generated
//! Rust to the last bit on the same libm.
//!
//! Names are kept apart by construction, as in the Rust emitter:
//! - parameters are read as `p->field`; a field is the DSL name, unless that is a C or C++
//!   keyword, an object-like macro of `<math.h>` or a compiler's predefined macro
//!   (`linux`, `unix`), or one of the header's own macros (`ESTM_N`, …): then it is the name
//!   with `_` appended (`int_`), or `_2`, `_3`, … until it is free ([`c_field_names`]);
//! - states, inputs, derivatives and unknowns are the locals `x_k`, `u_k`, `xd_k`, `y_k`;
//! - the emitter's temporaries are `t0`, `t1`, … and its other locals are fixed names without
//!   an underscore in second position (`a`, `r`, `dr`, `xd`, `k`), so no user local can equal
//!   them, a keyword or a `<math.h>` name;
//! - file-scope names all begin with the model's prefix (`estm_`); helpers are `static`.

use crate::cse::{self, Plan};
use crate::derive::System;
use crate::emit::{MassBlocks, coef_factors, mass_blocks, snake_case};
use crate::expr::{ExprId, Func, Graph, Node, SymId};
use std::collections::{BTreeSet, HashMap};
use std::fmt::Write as _;

/// The generated C: `{prefix}.h` and `{prefix}.c`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CSource {
    /// The header (`{prefix}.h`).
    pub header: String,
    /// The source (`{prefix}.c`), which includes the header as `"{prefix}.h"`.
    pub source: String,
    /// The model's snake-case name, the prefix of every emitted C name (`estm`).
    pub prefix: String,
}

/// A defaults map that does not fit the model's parameters.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DefaultsError {
    /// A name that is not a parameter of the model.
    Unknown(String),
    /// A parameter given twice.
    Duplicate(String),
    /// A parameter without a value.
    Missing(String),
}

impl std::fmt::Display for DefaultsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DefaultsError::Unknown(n) => write!(f, "`{n}` is not a parameter of the model"),
            DefaultsError::Duplicate(n) => write!(f, "parameter `{n}` is given twice"),
            DefaultsError::Missing(n) => write!(f, "parameter `{n}` has no default value"),
        }
    }
}

impl std::error::Error for DefaultsError {}

/// Writes the C for `sys` without default parameters. `source_name` (the model file, as the
/// user named it) and `command` (what wrote the files) go into the header comment.
pub fn generate_c(sys: &System, source_name: &str, command: &str) -> CSource {
    Gen::new(sys).source(source_name, command, None)
}

/// Writes the C for `sys` with `{prefix}_default_params()` returning `defaults` (every
/// parameter exactly once, by DSL name; the DSL does not carry values, so the caller passes
/// e.g. the model's parameter file `models/NAME.toml`).
pub fn generate_c_with_defaults<S: AsRef<str>>(
    sys: &System,
    source_name: &str,
    command: &str,
    defaults: &[(S, f64)],
) -> Result<CSource, DefaultsError> {
    let def = &sys.lowered.def;
    let mut vals: Vec<Option<f64>> = vec![None; def.params.len()];
    for (name, v) in defaults {
        let name = name.as_ref();
        let i = def
            .params
            .iter()
            .position(|d| d.name == name)
            .ok_or_else(|| DefaultsError::Unknown(name.to_string()))?;
        if vals[i].replace(*v).is_some() {
            return Err(DefaultsError::Duplicate(name.to_string()));
        }
    }
    let vals = vals
        .iter()
        .zip(&def.params)
        .map(|(v, d)| v.ok_or_else(|| DefaultsError::Missing(d.name.to_string())))
        .collect::<Result<Vec<f64>, _>>()?;
    Ok(Gen::new(sys).source(source_name, command, Some(&vals)))
}

/// C89–C23 keywords (those without a leading underscore) and C++ keywords, including the
/// alternative operator spellings, none of which can name a struct field.
const C_KEYWORDS: &[&str] = &[
    "auto",
    "break",
    "case",
    "char",
    "const",
    "continue",
    "default",
    "do",
    "double",
    "else",
    "enum",
    "extern",
    "float",
    "for",
    "goto",
    "if",
    "inline",
    "int",
    "long",
    "register",
    "restrict",
    "return",
    "short",
    "signed",
    "sizeof",
    "static",
    "struct",
    "switch",
    "typedef",
    "union",
    "unsigned",
    "void",
    "volatile",
    "while",
    "alignas",
    "alignof",
    "bool",
    "constexpr",
    "false",
    "nullptr",
    "static_assert",
    "thread_local",
    "true",
    "typeof",
    "typeof_unqual",
    "and",
    "and_eq",
    "asm",
    "bitand",
    "bitor",
    "catch",
    "char8_t",
    "char16_t",
    "char32_t",
    "class",
    "compl",
    "concept",
    "consteval",
    "constinit",
    "const_cast",
    "co_await",
    "co_return",
    "co_yield",
    "decltype",
    "delete",
    "dynamic_cast",
    "explicit",
    "export",
    "friend",
    "mutable",
    "namespace",
    "new",
    "noexcept",
    "not",
    "not_eq",
    "operator",
    "or",
    "or_eq",
    "private",
    "protected",
    "public",
    "reinterpret_cast",
    "requires",
    "static_cast",
    "template",
    "this",
    "throw",
    "try",
    "typeid",
    "typename",
    "using",
    "virtual",
    "wchar_t",
    "xor",
    "xor_eq",
];

/// Object-like macros of `<math.h>` (C99, C23 and the POSIX/GNU extensions) and the
/// predefined macros of GNU C modes, which would be expanded in a field declaration.
const C_MACROS: &[&str] = &[
    "NAN",
    "INFINITY",
    "HUGE_VAL",
    "HUGE_VALF",
    "HUGE_VALL",
    "SNAN",
    "SNANF",
    "SNANL",
    "MAXFLOAT",
    "MATH_ERRNO",
    "MATH_ERREXCEPT",
    "math_errhandling",
    "FP_INFINITE",
    "FP_NAN",
    "FP_NORMAL",
    "FP_SUBNORMAL",
    "FP_ZERO",
    "FP_FAST_FMA",
    "FP_FAST_FMAF",
    "FP_FAST_FMAL",
    "FP_ILOGB0",
    "FP_ILOGBNAN",
    "FP_LLOGB0",
    "FP_LLOGBNAN",
    "FP_INT_UPWARD",
    "FP_INT_DOWNWARD",
    "FP_INT_TOWARDZERO",
    "FP_INT_TONEARESTFROMZERO",
    "FP_INT_TONEAREST",
    "linux",
    "unix",
    "i386",
];

/// The `M_` constants of POSIX `<math.h>`; glibc adds each with the suffixes of
/// [`FLOAT_SUFFIXES`] (`M_PIl`, `M_PIf128`), as it does for `HUGE_VAL_` and `SNAN`.
const M_CONSTANTS: &[&str] = &[
    "M_E",
    "M_LOG2E",
    "M_LOG10E",
    "M_LN2",
    "M_LN10",
    "M_PI",
    "M_PI_2",
    "M_PI_4",
    "M_1_PI",
    "M_2_PI",
    "M_2_SQRTPI",
    "M_SQRT2",
    "M_SQRT1_2",
];

/// Type suffixes of glibc's constants.
const FLOAT_SUFFIXES: &[&str] = &["", "f", "l", "f32", "f64", "f128", "f32x", "f64x"];

/// Whether `name` is one of the `<math.h>` constants with a type suffix.
fn is_math_constant(name: &str) -> bool {
    let upper: Vec<String> = FLOAT_SUFFIXES.iter().map(|s| s.to_uppercase()).collect();
    M_CONSTANTS.iter().any(|c| {
        name.strip_prefix(c)
            .is_some_and(|rest| FLOAT_SUFFIXES.contains(&rest))
    }) || name
        .strip_prefix("HUGE_VAL_")
        .is_some_and(|rest| upper.iter().any(|u| u == rest))
        || name
            .strip_prefix("SNAN")
            .is_some_and(|rest| upper.iter().any(|u| u == rest))
}

/// The macros the header defines after the model's upper-case prefix (`ESTM_N`, …).
const OWN_MACROS: &[&str] = &["H", "N", "NU", "NY", "NP", "NREQ", "HAS_DEFAULTS"];

/// Whether `name` cannot be a field of the parameter struct of a model whose macros begin with
/// `macro_prefix` (`ESTM_`).
fn is_reserved_field(name: &str, macro_prefix: &str) -> bool {
    C_KEYWORDS.contains(&name)
        || C_MACROS.contains(&name)
        || is_math_constant(name)
        || name
            .strip_prefix(macro_prefix)
            .is_some_and(|rest| OWN_MACROS.contains(&rest))
}

/// The C field of each parameter, in declaration order: the DSL name, or for a name C cannot
/// take as a field (see the module docs) the name with `_` (then `_2`, `_3`, …) appended, the
/// first that is neither reserved nor another parameter's name or field. (The reserved names
/// are a finite list, so the search ends.)
pub fn c_field_names(sys: &System) -> Vec<String> {
    let def = &sys.lowered.def;
    let macro_prefix = format!("{}_", snake_case(&def.name.to_string()).to_uppercase());
    let dsl: Vec<String> = def.params.iter().map(|d| d.name.to_string()).collect();
    let mut out: Vec<String> = Vec::with_capacity(dsl.len());
    for name in &dsl {
        if !is_reserved_field(name, &macro_prefix) {
            out.push(name.clone());
            continue;
        }
        let free = |c: &String| {
            !is_reserved_field(c, &macro_prefix) && !dsl.contains(c) && !out.contains(c)
        };
        let mut cand = format!("{name}_");
        let mut k = 2;
        while !free(&cand) {
            cand = format!("{name}_{k}");
            k += 1;
        }
        out.push(cand);
    }
    out
}

/// A number as a C `double` literal (shortest round trip; `NAN`/`HUGE_VAL` from `<math.h>`).
fn num(v: f64) -> String {
    if v.is_nan() {
        "NAN".into()
    } else if v.is_infinite() {
        if v > 0.0 { "HUGE_VAL" } else { "-HUGE_VAL" }.into()
    } else {
        format!("{v:?}")
    }
}

/// Text safe inside a `/* */` comment (no comment delimiters, no trigraphs).
fn comment(s: &str) -> String {
    s.replace("*/", "* /")
        .replace("/*", "/ *")
        .replace("??", "? ?")
}

/// A C string literal: quotes, backslashes and `?` (trigraphs) escaped, non-ASCII bytes as
/// octal escapes, so the bytes are UTF-8 on any compiler.
fn string(s: &str) -> String {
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

/// Precedence of an emitted C expression, for minimal parentheses.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    /// `c ? a : b`: parenthesised whenever it is an operand.
    Cond,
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
    s: String,
    prec: Prec,
}

fn wrap(c: Code, min: Prec) -> String {
    if c.prec < min {
        format!("({})", c.s)
    } else {
        c.s
    }
}

/// `-(e)`, without parentheses around a name or a call, and `-(-e)` as `e` (negation is exact).
fn negate(c: Code) -> String {
    if c.prec == Prec::Unary
        && let Some(rest) = c.s.strip_prefix('-')
    {
        rest.to_string()
    } else if c.prec == Prec::Atom {
        format!("-{}", c.s)
    } else {
        format!("-({})", c.s)
    }
}

/// Prints expressions as C, mirroring [`crate::emit`]'s printer operation by operation.
struct Printer<'a> {
    g: &'a Graph,
    names: &'a HashMap<SymId, String>,
    pfx: &'a str,
    plan: Plan,
    temps: HashMap<ExprId, String>,
    used: BTreeSet<SymId>,
    powi: bool,
    sign: bool,
}

impl<'a> Printer<'a> {
    fn new(
        g: &'a Graph,
        names: &'a HashMap<SymId, String>,
        pfx: &'a str,
        roots: &[ExprId],
    ) -> Self {
        Self {
            g,
            names,
            pfx,
            plan: cse::plan(g, roots),
            temps: HashMap::new(),
            used: BTreeSet::new(),
            powi: false,
            sign: false,
        }
    }

    /// `const double tK = …;` for the shared subexpressions, numbered from `*next`.
    fn bindings(&mut self, next: &mut usize) -> Vec<String> {
        let bound = self.plan.bound.clone();
        let mut out = Vec::with_capacity(bound.len());
        for id in bound {
            let code = self.node(id).s;
            let name = format!("t{next}");
            *next += 1;
            out.push(format!("const double {name} = {code};"));
            self.temps.insert(id, name);
        }
        out
    }

    fn expr(&mut self, id: ExprId) -> Code {
        if let Some(t) = self.temps.get(&id) {
            return Code {
                s: t.clone(),
                prec: Prec::Atom,
            };
        }
        self.node(id)
    }

    fn powi(&mut self, base: String, k: f64) -> String {
        self.powi = true;
        format!("{}_powi({base}, {}L)", self.pfx, k as i64)
    }

    fn node(&mut self, id: ExprId) -> Code {
        let g = self.g;
        match g.node(id) {
            Node::Num(b) => {
                let v = f64::from_bits(*b);
                Code {
                    s: num(v),
                    prec: if v < 0.0 { Prec::Unary } else { Prec::Atom },
                }
            }
            Node::Sym(s) => {
                self.used.insert(*s);
                Code {
                    s: self.names[s].clone(),
                    prec: Prec::Atom,
                }
            }
            Node::Add(ts) => {
                let mut out = String::new();
                for (i, &t) in ts.iter().enumerate() {
                    // A bound term is used by name (with its sign inside the binding).
                    if let Some(name) = self.temps.get(&t) {
                        if i > 0 {
                            out.push_str(" + ");
                        }
                        out.push_str(name);
                        continue;
                    }
                    let (c, fs) = coef_factors(g, t);
                    if i == 0 {
                        let term = self.term(c, &fs);
                        out.push_str(&wrap(term, Prec::Sum));
                    } else if c < 0.0 {
                        let term = self.term(-c, &fs);
                        out.push_str(" - ");
                        out.push_str(&wrap(term, Prec::Product));
                    } else {
                        let term = self.term(c, &fs);
                        out.push_str(" + ");
                        out.push_str(&wrap(term, Prec::Product));
                    }
                }
                Code {
                    s: out,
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
                let base = self.expr(*b).s;
                let s = match g.as_num(*e) {
                    // Rust's `powi` takes an `i32`; a larger integer power is a `pow`.
                    Some(k) if k.fract() == 0.0 && k.abs() <= i32::MAX as f64 => self.powi(base, k),
                    Some(0.5) => format!("sqrt({base})"),
                    _ => {
                        let ex = self.expr(*e).s;
                        format!("pow({base}, {ex})")
                    }
                };
                Code {
                    s,
                    prec: Prec::Atom,
                }
            }
            Node::Call(f, a) => {
                let arg = self.expr(*a).s;
                let s = match f {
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
                };
                Code {
                    s,
                    prec: Prec::Atom,
                }
            }
            Node::Switch { c, pos, zero, neg } => {
                let cc = wrap(self.expr(*c), Prec::Sum);
                let p = wrap(self.expr(*pos), Prec::Sum);
                let n = wrap(self.expr(*neg), Prec::Sum);
                let s = if zero == pos {
                    format!("{cc} >= 0.0 ? {p} : {n}")
                } else if zero == neg {
                    format!("{cc} > 0.0 ? {p} : {n}")
                } else {
                    let z = wrap(self.expr(*zero), Prec::Sum);
                    format!("{cc} > 0.0 ? {p} : {cc} < 0.0 ? {n} : {z}")
                };
                Code {
                    s,
                    prec: Prec::Cond,
                }
            }
        }
    }

    /// `c * f1 * f2 / (d1 * d2)`, in the factor order of the Rust emitter.
    fn term(&mut self, c: f64, fs: &[ExprId]) -> Code {
        let g = self.g;
        let mut nums: Vec<String> = Vec::new();
        let mut den: Vec<String> = Vec::new();
        if c.abs() != 1.0 || fs.is_empty() {
            nums.push(num(c.abs()));
        }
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
                    let d = self.powi(base.s, -k);
                    den.push(d);
                } else if k == -0.5 {
                    den.push(format!("sqrt({})", base.s));
                } else {
                    den.push(format!("pow({}, {})", base.s, num(-k)));
                }
                continue;
            }
            let code = self.expr(f);
            nums.push(wrap(code, Prec::Unary));
        }
        if nums.is_empty() {
            nums.push(num(1.0));
        }
        let single = nums.len() == 1 && den.is_empty();
        let mut s = nums.join(" * ");
        if !den.is_empty() {
            let d = if den.len() == 1 {
                den.pop().expect("one")
            } else {
                format!("({})", den.join(" * "))
            };
            s = format!("{s} / {d}");
        }
        if c < 0.0 {
            let s = if s.starts_with('-') {
                format!("-({s})")
            } else {
                format!("-{s}")
            };
            let prec = if single { Prec::Unary } else { Prec::Product };
            return Code { s, prec };
        }
        Code {
            s,
            prec: if single { Prec::Unary } else { Prec::Product },
        }
    }
}

/// Straight-line code for a set of roots: the bindings and each root's expression.
struct Body {
    lets: Vec<String>,
    roots: Vec<Code>,
    used: BTreeSet<SymId>,
}

/// The pieces one model's C is assembled from.
struct Gen<'a> {
    sys: &'a System,
    g: &'a Graph,
    pfx: String,
    upfx: String,
    names: HashMap<SymId, String>,
    fields: Vec<String>,
    blocks: MassBlocks,
    powi: bool,
    sign: bool,
}

/// The lines of a C function, indented by four spaces.
fn indent(lines: &[String]) -> String {
    let mut out = String::new();
    for l in lines {
        if l.is_empty() {
            out.push('\n');
        } else {
            let _ = writeln!(out, "    {l}");
        }
    }
    out
}

impl<'a> Gen<'a> {
    fn new(sys: &'a System) -> Self {
        let l = &sys.lowered;
        let def = &l.def;
        let pfx = snake_case(&def.name.to_string());
        let upfx = pfx.to_uppercase();
        let fields = c_field_names(sys);
        let mut names: HashMap<SymId, String> = HashMap::new();
        for (f, &s) in fields.iter().zip(&l.params) {
            names.insert(s, format!("p->{f}"));
        }
        for (d, &s) in def.states.iter().zip(&l.states) {
            names.insert(s, format!("x_{}", d.name));
        }
        for (d, &s) in def.states.iter().zip(&l.ders) {
            names.insert(s, format!("xd_{}", d.name));
        }
        for (d, &s) in def.inputs.iter().zip(&l.inputs) {
            names.insert(s, format!("u_{}", d.name));
        }
        for (d, &s) in def.unknowns.iter().zip(&l.unknowns) {
            names.insert(s, format!("y_{}", d.name));
        }
        Self {
            sys,
            g: &l.graph,
            pfx,
            upfx,
            names,
            fields,
            blocks: mass_blocks(&l.graph, &sys.a),
            powi: false,
            sign: false,
        }
    }

    fn body(&mut self, roots: &[ExprId], next: &mut usize) -> Body {
        let mut pr = Printer::new(self.g, &self.names, &self.pfx, roots);
        let lets = pr.bindings(next);
        let codes = roots.iter().map(|&r| pr.expr(r)).collect();
        self.powi |= pr.powi;
        self.sign |= pr.sign;
        Body {
            lets,
            roots: codes,
            used: pr.used,
        }
    }

    fn n(&self) -> usize {
        self.sys.lowered.states.len()
    }

    fn nu(&self) -> usize {
        self.sys.lowered.inputs.len()
    }

    /// Locals for the used states, inputs and derivatives (`const double x_v = x[3];`).
    fn locals(&self, used: &BTreeSet<SymId>) -> Vec<String> {
        let l = &self.sys.lowered;
        let mut out = Vec::new();
        for (src, syms) in [("x", &l.states), ("u", &l.inputs), ("xd", &l.ders)] {
            for (i, s) in syms.iter().enumerate() {
                if used.contains(s) {
                    out.push(format!("const double {} = {src}[{i}];", self.names[s]));
                }
            }
        }
        out
    }

    fn uses_any(used: &BTreeSet<SymId>, syms: &[SymId]) -> bool {
        syms.iter().any(|s| used.contains(s))
    }

    /// `(void)x;` for each argument a body does not read.
    fn voids(args: &[(&str, bool)]) -> Vec<String> {
        args.iter()
            .filter(|(_, used)| !used)
            .map(|(a, _)| format!("(void){a};"))
            .collect()
    }

    /// The statements that set `out` (rows × cols, row-major) to `sign` `entries`; zero
    /// entries are set by a loop first. Returns (statements, used symbols).
    fn matrix(
        &mut self,
        entries: &[Vec<ExprId>],
        out: &str,
        negate_entries: bool,
        next: &mut usize,
    ) -> (Vec<String>, BTreeSet<SymId>) {
        let g = self.g;
        let rows = entries.len();
        let cols = entries.first().map_or(0, Vec::len);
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
        let b = self.body(&roots, next);
        let mut lines = b.lets;
        let states: Vec<String> = self
            .sys
            .lowered
            .def
            .states
            .iter()
            .map(|d| d.name.to_string())
            .collect();
        let inputs: Vec<String> = self
            .sys
            .lowered
            .def
            .inputs
            .iter()
            .map(|d| d.name.to_string())
            .collect();
        let col_name = |j: usize| {
            if cols == self.n() {
                states.get(j).cloned().unwrap_or_default()
            } else {
                inputs.get(j).cloned().unwrap_or_default()
            }
        };
        if roots.len() < rows * cols {
            lines.push(format!(
                "for (int k = 0; k < {}; ++k) {{ {out}[k] = 0.0; }}",
                rows * cols
            ));
        }
        for ((i, j), code) in pos.iter().zip(b.roots) {
            let code = if negate_entries { negate(code) } else { code.s };
            lines.push(format!(
                "{out}[{}] = {code}; /* ({i}, {j}) {} */",
                i * cols + j,
                col_name(*j)
            ));
        }
        (lines, b.used)
    }

    fn source(mut self, source_name: &str, command: &str, defaults: Option<&[f64]>) -> CSource {
        let l = &self.sys.lowered;
        let def = &l.def;
        let (n, nu, ny) = (l.states.len(), l.inputs.len(), l.unknowns.len());
        let nreq = l.requires.len();
        let (pfx, upfx) = (self.pfx.clone(), self.upfx.clone());
        let name = def.name.to_string();
        let pty = format!("{pfx}_params");
        let sig_xup = format!("const double *x, const double *u, const {pty} *p");
        let mut fns: Vec<String> = Vec::new();

        // Mass matrix.
        let mut next = 0;
        let (lines, used) = self.matrix(&self.sys.a.clone(), "A", false, &mut next);
        let mut body = self.locals(&used);
        let uses_x = Self::uses_any(&used, &l.states);
        let uses_u = Self::uses_any(&used, &l.inputs);
        let uses_p = Self::uses_any(&used, &l.params);
        let mut pre = Self::voids(&[("x", uses_x), ("u", uses_u), ("p", uses_p)]);
        pre.append(&mut body);
        pre.extend(lines);
        let mass_doc = if self.sys.state_dependent_mass {
            "The mass matrix A(x, u; p) of A xdot + B x = V(x, u) (row-major N x N): row i holds \
             the coefficients of the derivatives in reduced equation i; it depends on the state."
        } else {
            "The mass matrix A(p) of A xdot + B x = V(x, u) (row-major N x N): row i holds the \
             coefficients of the derivatives in reduced equation i (x and u are not read)."
        };
        fns.push(format!(
            "/* {mass_doc} */\nvoid {pfx}_mass_matrix({sig_xup}, double *A)\n{{\n{}}}\n",
            indent(&pre)
        ));

        // Linear matrix.
        let mut next = 0;
        let (lines, used) = self.matrix(&self.sys.b.clone(), "B", false, &mut next);
        let mut pre = Self::voids(&[("p", Self::uses_any(&used, &l.params))]);
        pre.extend(lines);
        fns.push(format!(
            "/* The linear matrix B(p) (row-major N x N): the coefficients of the states in the \
             part of the equations that is linear in them. */\nvoid {pfx}_linear_matrix(const \
             {pty} *p, double *B)\n{{\n{}}}\n",
            indent(&pre)
        ));

        // Right-hand side.
        let mut next = 0;
        let rem = self.sys.rem.clone();
        let b = self.body(&rem, &mut next);
        let mut pre = vec![
            format!("double a[{upfx}_N * {upfx}_N];"),
            format!("double r[{upfx}_N];"),
        ];
        pre.extend(self.locals(&b.used));
        pre.extend(b.lets);
        for (i, code) in b.roots.into_iter().enumerate() {
            let c = negate(code);
            pre.push(format!("r[{i}] = {c}; /* -R[{i}] */"));
        }
        pre.push(format!("{pfx}_mass_matrix(x, u, p, a);"));
        pre.push(format!("{pfx}_solve_mass(a, r, 1, xdot);"));
        fns.push(format!(
            "/* The right-hand side xdot = f(x, u; p) = -A^-1 R(x, u; p), with the residual \
             R = B x - V; all NaN if A is singular. */\nvoid {pfx}_rhs({sig_xup}, double \
             *xdot)\n{{\n{}}}\n",
            indent(&pre)
        ));

        // Jacobians: -A^-1 dF/dx and -A^-1 dF/du.
        let jac = |me: &mut Self, entries: &[Vec<ExprId>], m: usize, mdef: &str, out: &str| {
            let mut next = 0;
            let (lines, used) = me.matrix(entries, "dr", true, &mut next);
            let needs_d = Self::uses_any(&used, &l.ders);
            let mut pre = vec![
                format!("double a[{upfx}_N * {upfx}_N];"),
                format!("double dr[{upfx}_N * {mdef}];"),
            ];
            if needs_d {
                pre.push(format!("double xd[{upfx}_N];"));
            }
            if needs_d {
                pre.push(format!("{pfx}_rhs(x, u, p, xd);"));
            }
            pre.extend(me.locals(&used));
            pre.extend(lines);
            pre.push(format!("{pfx}_mass_matrix(x, u, p, a);"));
            pre.push(format!("{pfx}_solve_mass(a, dr, {m}, {out});"));
            pre
        };
        let drem_dx = self.sys.drem_dx.clone();
        let pre = jac(&mut self, &drem_dx, n, &format!("{upfx}_N"), "J");
        fns.push(format!(
            "/* The Jacobian df/dx = -A^-1 dF/dx (row-major N x N; F = A xdot + R with xdot \
             held); all NaN if A is singular. At a switching point of a piecewise term it uses \
             the mean of the one-sided derivatives. */\nvoid {pfx}_jacobian({sig_xup}, double \
             *J)\n{{\n{}}}\n",
            indent(&pre)
        ));
        let pre = if nu == 0 {
            Self::voids(&[("x", false), ("u", false), ("p", false), ("J", false)])
        } else {
            let drem_du = self.sys.drem_du.clone();
            jac(&mut self, &drem_du, nu, &format!("{upfx}_NU"), "J")
        };
        fns.push(format!(
            "/* The input Jacobian df/du = -A^-1 dF/du (row-major N x NU); all NaN if A is \
             singular. */\nvoid {pfx}_input_jacobian({sig_xup}, double *J)\n{{\n{}}}\n",
            indent(&pre)
        ));

        // Outputs: the eliminated unknowns, back-substituted in reverse elimination order.
        let pre = if ny == 0 {
            Self::voids(&[("x", false), ("u", false), ("p", false), ("y", false)])
        } else {
            let mut next = 0;
            let mut stmts = Vec::new();
            let mut used = BTreeSet::new();
            for e in self.sys.outputs.clone().iter().rev() {
                let b = self.body(&[e.value], &mut next);
                used.extend(b.used.iter().copied());
                stmts.extend(b.lets);
                let yname = &self.names[&l.unknowns[e.unknown]];
                stmts.push(format!("const double {yname} = {};", b.roots[0].s));
            }
            for s in &l.unknowns {
                used.remove(s);
            }
            let needs_d = Self::uses_any(&used, &l.ders);
            let mut pre = Vec::new();
            if needs_d {
                pre.push(format!("double xd[{upfx}_N];"));
                pre.push(format!("{pfx}_rhs(x, u, p, xd);"));
            } else {
                pre.extend(Self::voids(&[
                    ("x", Self::uses_any(&used, &l.states)),
                    ("u", Self::uses_any(&used, &l.inputs)),
                    ("p", Self::uses_any(&used, &l.params)),
                ]));
            }
            pre.extend(self.locals(&used));
            pre.extend(stmts);
            for (k, s) in l.unknowns.iter().enumerate() {
                pre.push(format!("y[{k}] = {};", self.names[s]));
            }
            pre
        };
        fns.push(format!(
            "/* The eliminated unknowns (outputs), in declaration order, at the state x and \
             input u. */\nvoid {pfx}_outputs({sig_xup}, double *y)\n{{\n{}}}\n",
            indent(&pre)
        ));

        // Validation.
        let mut pre = Vec::new();
        let mut next = 0;
        if nreq == 0 {
            pre.push("(void)p;".to_string());
        }
        for (k, r) in l.requires.clone().iter().enumerate() {
            let b = self.body(&[r.lhs, r.rhs], &mut next);
            pre.push(format!(
                "/* {}: {} */",
                k + 1,
                comment(&format!("{}: {}", r.text, r.reason))
            ));
            pre.extend(b.lets);
            // Comparisons bind looser than arithmetic; only a conditional needs parentheses.
            let mut sides = b.roots.into_iter().map(|c| wrap(c, Prec::Sum));
            let (lhs, rhs) = (
                sides.next().unwrap_or_default(),
                sides.next().unwrap_or_default(),
            );
            pre.push(format!(
                "if (!({lhs} {} {rhs})) {{ return {}; }}",
                r.op.as_str(),
                k + 1
            ));
        }
        pre.push("return 0;".into());
        fns.push(format!(
            "/* Checks the model's `require`s in order: 0 if all hold, else the 1-based index of \
             the first that fails. Non-finite values fail every condition they enter. */\nint \
             {pfx}_validate(const {pty} *p)\n{{\n{}}}\n",
            indent(&pre)
        ));

        let msgs: Vec<String> = l
            .requires
            .iter()
            .map(|r| {
                let pname = &def.params[r.param].name;
                let mut m = format!("parameter `{pname}` violates `{}`", r.text);
                if !r.reason.is_empty() {
                    let _ = write!(m, " ({})", r.reason);
                }
                m
            })
            .collect();
        let msg_fn = if msgs.is_empty() {
            format!(
                "const char *{pfx}_require_message(int k)\n{{\n    (void)k;\n    return 0;\n}}\n"
            )
        } else {
            let mut s = format!(
                "const char *{pfx}_require_message(int k)\n{{\n    static const char *const \
                 messages[{upfx}_NREQ] = {{\n"
            );
            for m in &msgs {
                let _ = writeln!(s, "        {},", string(m));
            }
            let _ = write!(
                s,
                "    }};\n    return k >= 1 && k <= {upfx}_NREQ ? messages[k - 1] : 0;\n}}\n"
            );
            s
        };
        fns.push(format!(
            "/* The text of `require` k (1-based, as returned by {pfx}_validate), or NULL. */\n{msg_fn}"
        ));

        // Parameter arrays and defaults.
        let mut from = Vec::new();
        let mut to = Vec::new();
        for (i, f) in self.fields.iter().enumerate() {
            from.push(format!("p->{f} = values[{i}];"));
            to.push(format!("values[{i}] = p->{f};"));
        }
        fns.push(format!(
            "/* Sets every parameter from values[0 .. NP-1], in declaration order. */\nvoid \
             {pfx}_params_from_array(const double *values, {pty} *p)\n{{\n{}}}\n",
            indent(&from)
        ));
        fns.push(format!(
            "/* Writes every parameter to values[0 .. NP-1], in declaration order. */\nvoid \
             {pfx}_params_to_array(const {pty} *p, double *values)\n{{\n{}}}\n",
            indent(&to)
        ));
        if let Some(vals) = defaults {
            let mut lines = vec![format!("{pty} p;")];
            for (f, v) in self.fields.iter().zip(vals) {
                lines.push(format!("p.{f} = {};", num(*v)));
            }
            lines.push("return p;".into());
            fns.push(format!(
                "/* The default parameter set (from the model's parameter file). */\n{pty} \
                 {pfx}_default_params(void)\n{{\n{}}}\n",
                indent(&lines)
            ));
        }

        let tables = self.tables();
        let helpers = self.helpers();
        let solve = self.solve();
        let banner = self.banner(source_name, command, "source");

        let mut src = String::new();
        let _ = writeln!(src, "{banner}");
        let _ = writeln!(src, "#include <math.h>\n\n#include \"{pfx}.h\"\n");
        src.push_str(&tables);
        src.push('\n');
        if !helpers.is_empty() {
            src.push_str(&helpers);
            src.push('\n');
        }
        src.push_str(&solve);
        for f in &fns {
            src.push('\n');
            src.push_str(f);
        }

        let header = self.header(source_name, command, defaults.is_some(), &name);
        CSource {
            header,
            source: src,
            prefix: pfx,
        }
    }

    fn banner(&self, source_name: &str, command: &str, what: &str) -> String {
        let name = self.sys.lowered.def.name.to_string();
        let mut s = format!(
            "/* {}.{} -- C99 {what} of the model `{name}`.\n *\n * Generated from {} by `{}`;\n * \
             do not edit by hand. The contract is described in docs/c-code.md of ctc-dynamics.\n",
            self.pfx,
            if what == "header" { "h" } else { "c" },
            comment(source_name),
            comment(command)
        );
        if what == "header" && !self.sys.lowered.def.doc.is_empty() {
            s.push_str(" *\n");
            for line in &self.sys.lowered.def.doc {
                let line = comment(line.trim_end());
                if line.trim().is_empty() {
                    s.push_str(" *\n");
                } else {
                    let _ = writeln!(s, " * {}", line.trim_start());
                }
            }
        }
        s.push_str(" */");
        s
    }

    fn tables(&self) -> String {
        let l = &self.sys.lowered;
        let def = &l.def;
        let upfx = &self.upfx;
        let mut s = String::new();
        let table = |s: &mut String, what: &str, len: &str, names: Vec<String>| {
            let _ = write!(
                s,
                "const char *const {}_{what}_names[{upfx}_{len} + 1] = {{",
                self.pfx
            );
            for n in names {
                let _ = write!(s, "{}, ", string(&n));
            }
            s.push_str("0};\n");
        };
        table(
            &mut s,
            "state",
            "N",
            def.states.iter().map(|d| d.name.to_string()).collect(),
        );
        table(
            &mut s,
            "input",
            "NU",
            def.inputs.iter().map(|d| d.name.to_string()).collect(),
        );
        table(
            &mut s,
            "output",
            "NY",
            def.unknowns.iter().map(|d| d.name.to_string()).collect(),
        );
        table(
            &mut s,
            "param",
            "NP",
            def.params.iter().map(|d| d.name.to_string()).collect(),
        );
        let speed = match l.speed {
            Some(i) => string(&def.params[i].name.to_string()),
            None => "0".into(),
        };
        let _ = writeln!(s, "const char *const {}_speed_param = {speed};", self.pfx);
        s
    }

    fn helpers(&self) -> String {
        let mut s = String::new();
        if self.powi {
            s.push_str(POWI);
        }
        if self.sign {
            if !s.is_empty() {
                s.push('\n');
            }
            s.push_str(SIGN);
        }
        s.replace("@P@", &self.pfx)
    }

    /// The block solve of `ctc_runtime::solve_mass`: unit rows read off, the rest by LU with
    /// partial pivoting, the operations of nalgebra's `LU::new` and `LU::solve` in their order.
    fn solve(&self) -> String {
        let mb = &self.blocks;
        let (nt, nd) = (mb.unit.len(), mb.other_rows.len());
        let maxm = self.n().max(self.nu()).max(1);
        let list = |v: &mut dyn Iterator<Item = usize>| {
            v.map(|i| i.to_string()).collect::<Vec<_>>().join(", ")
        };
        let mut body = String::new();
        if nt > 0 {
            body.push_str(SOLVE_UNIT_DECL);
        }
        if nd > 0 {
            body.push_str(SOLVE_BLOCK);
            let acc = if nt > 0 { SOLVE_ACC } else { "" };
            body = body.replace("@ACC@", acc);
        } else {
            body.push_str("    (void)a;\n");
        }
        if nt > 0 {
            body.push_str(SOLVE_UNIT_COPY);
        }
        if nd > 0 {
            body.push_str(SOLVE_BLOCK_COPY);
        }
        SOLVE
            .replace("@BODY@", &body)
            .replace("@UR@", &list(&mut mb.unit.iter().map(|u| u.0)))
            .replace("@UC@", &list(&mut mb.unit.iter().map(|u| u.1)))
            .replace("@OR@", &list(&mut mb.other_rows.iter().copied()))
            .replace("@OC@", &list(&mut mb.other_cols.iter().copied()))
            .replace("@NT@", &nt.to_string())
            .replace("@ND@", &nd.to_string())
            .replace("@M@", &maxm.to_string())
            .replace("@UP@", &self.upfx)
            .replace("@P@", &self.pfx)
    }

    fn header(&self, source_name: &str, command: &str, defaults: bool, name: &str) -> String {
        let l = &self.sys.lowered;
        let def = &l.def;
        let (pfx, upfx) = (&self.pfx, &self.upfx);
        let pty = format!("{pfx}_params");
        let mut h = String::new();
        let _ = writeln!(h, "{}", self.banner(source_name, command, "header"));
        let _ = writeln!(h, "#ifndef {upfx}_H\n#define {upfx}_H\n");
        let _ = writeln!(h, "#ifdef __cplusplus\nextern \"C\" {{\n#endif\n");
        let _ = writeln!(
            h,
            "/* Number of states. */\n#define {upfx}_N {}",
            l.states.len()
        );
        let _ = writeln!(
            h,
            "/* Number of inputs. */\n#define {upfx}_NU {}",
            l.inputs.len()
        );
        let _ = writeln!(
            h,
            "/* Number of outputs (eliminated unknowns). */\n#define {upfx}_NY {}",
            l.unknowns.len()
        );
        let _ = writeln!(
            h,
            "/* Number of parameters. */\n#define {upfx}_NP {}",
            l.params.len()
        );
        let _ = writeln!(
            h,
            "/* Number of `require` conditions ({pfx}_validate). */\n#define {upfx}_NREQ {}",
            l.requires.len()
        );
        if defaults {
            let _ = writeln!(
                h,
                "/* {pfx}_default_params() exists. */\n#define {upfx}_HAS_DEFAULTS 1"
            );
        }
        let _ = writeln!(
            h,
            "\n/* The parameters of `{name}`, in declaration order (a name C cannot take as a \
             field has `_` appended). */\ntypedef struct {{"
        );
        for (f, d) in self.fields.iter().zip(&def.params) {
            let doc = d
                .doc
                .split('\n')
                .map(str::trim)
                .collect::<Vec<_>>()
                .join(" ");
            let renamed = if d.name != f.as_str() {
                format!(" (DSL name `{}`)", d.name)
            } else {
                String::new()
            };
            let text = comment(format!("{doc}{renamed}").trim());
            if text.is_empty() {
                let _ = writeln!(h, "    double {f};");
            } else {
                let _ = writeln!(h, "    double {f}; /* {text} */");
            }
        }
        let _ = writeln!(h, "}} {pty};\n");
        let _ = writeln!(
            h,
            "/* Names, NULL-terminated: states (x order), inputs (u order), outputs (y order),\n   \
             parameters (DSL names, declaration order); the speed parameter, or NULL. */"
        );
        for (what, len) in [
            ("state", "N"),
            ("input", "NU"),
            ("output", "NY"),
            ("param", "NP"),
        ] {
            let _ = writeln!(
                h,
                "extern const char *const {pfx}_{what}_names[{upfx}_{len} + 1];"
            );
        }
        let _ = writeln!(h, "extern const char *const {pfx}_speed_param;\n");
        let sig = format!("const double *x, const double *u, const {pty} *p");
        let decls = [
            (
                "xdot = f(x, u; p) (N); all NaN if the mass matrix is singular.",
                format!("void {pfx}_rhs({sig}, double *xdot);"),
            ),
            (
                "df/dx, row-major N x N; mean of the one-sided derivatives at switching points.",
                format!("void {pfx}_jacobian({sig}, double *J);"),
            ),
            (
                "df/du, row-major N x NU.",
                format!("void {pfx}_input_jacobian({sig}, double *J);"),
            ),
            (
                "The eliminated unknowns (NY), in declaration order.",
                format!("void {pfx}_outputs({sig}, double *y);"),
            ),
            (
                "The mass matrix A of A xdot + B x = V(x, u), row-major N x N.",
                format!("void {pfx}_mass_matrix({sig}, double *A);"),
            ),
            (
                "The linear matrix B(p), row-major N x N.",
                format!("void {pfx}_linear_matrix(const {pty} *p, double *B);"),
            ),
            (
                "0 if every `require` holds, else the 1-based index of the first that fails.",
                format!("int {pfx}_validate(const {pty} *p);"),
            ),
            (
                "The text of `require` k (1-based), or NULL.",
                format!("const char *{pfx}_require_message(int k);"),
            ),
            (
                "Parameters from / to an array in declaration order (NP values).",
                format!(
                    "void {pfx}_params_from_array(const double *values, {pty} *p);\nvoid \
                     {pfx}_params_to_array(const {pty} *p, double *values);"
                ),
            ),
        ];
        for (doc, d) in decls {
            let _ = writeln!(h, "/* {doc} */\n{d}");
        }
        if defaults {
            let _ = writeln!(
                h,
                "/* The default parameter set (the model's parameter file). */\n{pty} \
                 {pfx}_default_params(void);"
            );
        }
        let _ = writeln!(
            h,
            "\n#ifdef __cplusplus\n}}\n#endif\n\n#endif /* {upfx}_H */"
        );
        h
    }
}

/// `@P@_powi`: the multiplication sequence of Rust's `f64::powi` (LLVM's expansion and
/// compiler-builtins' `__powidf2` agree), so powers agree bitwise.
const POWI: &str =
    "/* b^k for an integer k >= 0 by repeated squaring: the multiplications of Rust's
   f64::powi, in its order. */
static double @P@_powi(double b, long k)
{
    double r = 1.0;
    for (;;) {
        if (k % 2 != 0) {
            r *= b;
        }
        k /= 2;
        if (k == 0) {
            break;
        }
        b *= b;
    }
    return r;
}
";

/// `@P@_sign`, as `ctc_runtime::sign`.
const SIGN: &str = "/* sign(v): -1, 0 or 1 (a zero keeps the sign of v; NaN stays NaN). */
static double @P@_sign(double v)
{
    return v > 0.0 ? 1.0 : v < 0.0 ? -1.0 : v * 0.0;
}
";

/// The solve, around the pieces below.
const SOLVE: &str =
    "/* Solves A X = R for X (R and X are N x m, row-major) by the rule of ctc_runtime::solve_mass:
 * the unit rows of A (kinematic equations) are read off; the other rows and columns, the block
 * A_DE, are solved by Gaussian elimination with partial pivoting. All NaN if A is singular. */
static void @P@_solve_mass(const double *a, const double *r, int m, double *x)
{
@BODY@}
";

const SOLVE_UNIT_DECL: &str =
    "    /* Unit rows: row unit_row[t] of A is the unit vector of column unit_col[t]. */
    static const int unit_row[@NT@] = {@UR@};
    static const int unit_col[@NT@] = {@UC@};
";

const SOLVE_BLOCK: &str = "    static const int other_row[@ND@] = {@OR@};
    static const int other_col[@ND@] = {@OC@};
    double lu[@ND@ * @ND@];
    double rd[@ND@ * @M@];
    /* A_DE, and R_D minus A_Dc R_t for each unit row (t, c). */
    for (int i = 0; i < @ND@; ++i) {
        for (int j = 0; j < @ND@; ++j) {
            lu[i * @ND@ + j] = a[other_row[i] * @UP@_N + other_col[j]];
        }
        for (int k = 0; k < m; ++k) {
            double acc = r[other_row[i] * m + k];
@ACC@            rd[i * m + k] = acc;
        }
    }
    /* LU factorisation with partial pivoting (the first largest |entry|), rows of rd along. */
    for (int j = 0; j < @ND@; ++j) {
        int piv = j;
        double best = fabs(lu[j * @ND@ + j]);
        for (int i = j + 1; i < @ND@; ++i) {
            if (fabs(lu[i * @ND@ + j]) > best) {
                best = fabs(lu[i * @ND@ + j]);
                piv = i;
            }
        }
        if (lu[piv * @ND@ + j] == 0.0) {
            for (int k = 0; k < @UP@_N * m; ++k) {
                x[k] = NAN;
            }
            return;
        }
        if (piv != j) {
            for (int k = 0; k < @ND@; ++k) {
                const double s = lu[j * @ND@ + k];
                lu[j * @ND@ + k] = lu[piv * @ND@ + k];
                lu[piv * @ND@ + k] = s;
            }
            for (int k = 0; k < m; ++k) {
                const double s = rd[j * m + k];
                rd[j * m + k] = rd[piv * m + k];
                rd[piv * m + k] = s;
            }
        }
        {
            const double inv = 1.0 / lu[j * @ND@ + j];
            for (int i = j + 1; i < @ND@; ++i) {
                const double f = lu[i * @ND@ + j] * inv;
                lu[i * @ND@ + j] = f;
                for (int k = j + 1; k < @ND@; ++k) {
                    lu[i * @ND@ + k] = lu[i * @ND@ + k] - lu[j * @ND@ + k] * f;
                }
            }
        }
    }
    /* Forward substitution (unit lower triangle), then back substitution, column by column. */
    for (int k = 0; k < m; ++k) {
        for (int j = 0; j < @ND@ - 1; ++j) {
            const double c = rd[j * m + k];
            for (int i = j + 1; i < @ND@; ++i) {
                rd[i * m + k] = rd[i * m + k] - c * lu[i * @ND@ + j];
            }
        }
        for (int j = @ND@ - 1; j >= 0; --j) {
            const double c = rd[j * m + k] / lu[j * @ND@ + j];
            rd[j * m + k] = c;
            for (int i = 0; i < j; ++i) {
                rd[i * m + k] = rd[i * m + k] - c * lu[i * @ND@ + j];
            }
        }
    }
";

const SOLVE_ACC: &str = "            for (int t = 0; t < @NT@; ++t) {
                acc = acc - a[other_row[i] * @UP@_N + unit_col[t]] * r[unit_row[t] * m + k];
            }
";

const SOLVE_UNIT_COPY: &str = "    for (int t = 0; t < @NT@; ++t) {
        for (int k = 0; k < m; ++k) {
            x[unit_col[t] * m + k] = r[unit_row[t] * m + k];
        }
    }
";

const SOLVE_BLOCK_COPY: &str = "    for (int j = 0; j < @ND@; ++j) {
        for (int k = 0; k < m; ++k) {
            x[other_col[j] * m + k] = rd[j * m + k];
        }
    }
";
