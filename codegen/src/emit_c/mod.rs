//! Emission of self-contained C99 (a header and a source file) for a derived [`System`], for
//! tools outside Rust: MATLAB/Simulink S-functions, Modelica external functions, Python
//! (ctypes/cffi), embedded controllers. The contract is in `docs/c-code.md`.
//!
//! The C is written from the same derived system by the same walk over its expressions as the
//! Rust of [`crate::emit`] ([`crate::emit::walk`], C's spelling in [`CSyntax`]): the same
//! shared subexpressions and the same order of floating-point operations; and the mass-matrix block solve is nalgebra's LU with partial pivoting
//! written out (same pivots, same operations), so compiled without contraction of `a * b + c`
//! into fused multiply-adds (`-std=c99`, or `-ffp-contract=off`) it agrees with the generated
//! Rust to the last bit on the same libm.
//!
//! Names are kept apart by construction, as in the Rust emitter:
//! - parameters are read as `p->field`; a field is the DSL name, unless that is a C or C++
//!   keyword, an object-like macro of `<math.h>` or a compiler's predefined macro
//!   (`linux`, `unix`), or one of the header's own macros (`ESTM_N`, …): then it is the name
//!   with `_` appended (`int_`), or `_2`, `_3`, … until it is free ([`c_field_names`]);
//! - states, inputs, derivatives, unknowns and named outputs are the locals `x_k`, `u_k`,
//!   `xd_k`, `y_k`, `o_k`;
//! - the emitter's temporaries are `t0`, `t1`, … and its other locals are fixed names without
//!   an underscore in second position (`a`, `r`, `dr`, `xd`, `k`), so no user local can equal
//!   them, a keyword or a `<math.h>` name;
//! - file-scope names all begin with the model's prefix (`estm_`); helpers are `static`.

mod frame;
mod functions;
mod names;
mod outputs;
mod syntax;

pub use names::c_field_names;

use crate::derive::{MassBlocks, System};
use crate::emit::snake_case;
use crate::emit::walk;
use crate::expr::{ExprId, Graph, SymId};
use std::collections::{BTreeSet, HashMap};
use std::fmt::Write as _;
use syntax::{Body, CSyntax, negate};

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
        for o in &l.outputs {
            names.insert(o.sym, format!("o_{}", o.name));
        }
        Self {
            sys,
            g: &l.graph,
            pfx,
            upfx,
            names,
            fields,
            blocks: sys.mass.clone(),
            powi: false,
            sign: false,
        }
    }

    fn body(&mut self, roots: &[ExprId], next: &mut usize) -> Body {
        let syntax = CSyntax {
            names: &self.names,
            pfx: &self.pfx,
            next: *next,
            powi: false,
            sign: false,
        };
        let b = walk::body(self.g, roots, syntax);
        *next = b.syntax.next;
        self.powi |= b.syntax.powi;
        self.sign |= b.syntax.sign;
        Body {
            lets: b.lets,
            roots: b.roots,
            used: b.used,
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
        let (roots, pos) = crate::emit::walk::nonzero_entries(g, entries);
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
            let code = if negate_entries {
                negate(code)
            } else {
                code.text
            };
            lines.push(format!(
                "{out}[{}] = {code}; /* ({i}, {j}) {} */",
                i * cols + j,
                col_name(*j)
            ));
        }
        (lines, b.used)
    }

    fn source(mut self, source_name: &str, command: &str, defaults: Option<&[f64]>) -> CSource {
        let name = self.sys.lowered.def.name.to_string();
        let pfx = self.pfx.clone();
        // The functions first: they record which helpers the code calls.
        let fns = self.functions(defaults);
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
}
