//! Checking and lowering: names resolved, `let`s substituted, user `fn`s inlined, `der()` taken
//! by the chain rule, each equation turned into a residual `lhs − rhs` in the expression graph.
//!
//! Every check reports on the user's token and the lowering goes on, so all errors of a model
//! come out in one build: undefined or duplicate names, `der()` of an input, nonlinear use of a
//! derivative or an unknown, wrong arity, unknown or recursive functions, a bad `speed`,
//! equation count, unused unknowns, `require`s that involve states, division by zero,
//! constants that are not finite numbers (`ln(0)`) and folds that overflow, duplicate function
//! arguments. Long sums are collected at once, and a function called again with the same
//! arguments is not inlined again, so the work stays near linear in the model's size.

mod calls;
pub mod lagrange;
mod suggest;
mod walk;

pub use suggest::{did_you_mean, names_compared};

use crate::ast::*;
use crate::diag::Diagnostics;
use crate::expr::{DepCache, ExprId, Func, Graph, SymId};
use proc_macro2::{Ident, Span};
use std::collections::HashMap;
use walk::Lower;

/// What a name declared at model level is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// `params`
    Param,
    /// `states`
    State,
    /// `inputs`
    Input,
    /// `unknowns`
    Unknown,
    /// `const`
    Const,
    /// `let`
    Let,
    /// `fn`
    Fn,
}

impl Role {
    fn noun(self) -> &'static str {
        match self {
            Role::Param => "a parameter",
            Role::State => "a state",
            Role::Input => "an input",
            Role::Unknown => "an unknown",
            Role::Const => "a const",
            Role::Let => "a `let`",
            Role::Fn => "a function",
        }
    }
}

/// A `require` condition on parameters, lowered.
#[derive(Clone, Debug)]
pub struct Requirement {
    /// Left side.
    pub lhs: ExprId,
    /// Operator.
    pub op: CmpOp,
    /// Right side.
    pub rhs: ExprId,
    /// The condition in terms of the model's parameters, e.g. `d1r_C <= 1`.
    pub text: String,
    /// Why, as written.
    pub reason: String,
    /// Index of the parameter it names (the first one in the condition).
    pub param: usize,
}

/// A checked model, lowered into the expression graph.
#[derive(Clone, Debug)]
pub struct Lowered {
    /// The syntax tree (names, docs, spans).
    pub def: ModelDef,
    /// Index of the speed parameter.
    pub speed: Option<usize>,
    /// The expression graph.
    pub graph: Graph,
    /// Symbols of the states, in order.
    pub states: Vec<SymId>,
    /// Symbols of `der(state)`, in state order.
    pub ders: Vec<SymId>,
    /// Symbols of the inputs.
    pub inputs: Vec<SymId>,
    /// Symbols of the parameters.
    pub params: Vec<SymId>,
    /// Symbols of the unknowns.
    pub unknowns: Vec<SymId>,
    /// Residual `lhs − rhs` of each equation, in source order.
    pub residuals: Vec<ExprId>,
    /// The `require` conditions (model level and instantiated from `fn`s), deduplicated.
    pub requires: Vec<Requirement>,
    /// State groups, by state index.
    pub groups: Vec<(String, Vec<usize>)>,
    /// The named outputs (`output NAME = expr;`), in source order.
    pub outputs: Vec<LoweredOutput>,
}

/// A named output, lowered: `value` is an expression in the parameters, states, inputs,
/// derivatives `der(state)` and unknowns.
#[derive(Clone, Debug)]
pub struct LoweredOutput {
    /// The output's name.
    pub name: String,
    /// Its doc comment (often `description [unit]`).
    pub doc: String,
    /// A symbol of its own (named like the output), by which the emitters bind its value.
    pub sym: SymId,
    /// Its value.
    pub value: ExprId,
}

/// Checks `src` and lowers it; `None` if any error was recorded in `diags`.
///
/// The model-level rules are one `check_*` function each (below), run in a fixed order so the
/// diagnostics come out in the order they always have; the rules on expressions (names,
/// arity, linearity, recursion, finiteness) are checked while lowering, in [`walk`] and
/// [`calls`].
pub fn lower(src: &ModelSource, diags: &mut Diagnostics) -> Option<Lowered> {
    let start = diags.count();
    let lagrangian = lagrange::is_lagrangian(&src.model);
    lagrange::check_energies_have_coordinates(&src.model, diags);
    let with_states;
    let src = if lagrangian {
        with_states = lagrange::with_velocity_states(src, diags);
        &with_states
    } else {
        src
    };
    let m = &src.model;
    // Identifier rules (reserved `_` prefix, ASCII, keywords, model name): crate::names.
    crate::names::check(src, diags);
    let decl = check_declarations(src, diags);
    let mut g = Graph::new();
    let syms = Symbols::new(m, &mut g);
    let speed = check_speed(m, &decl.names, diags);
    let mut lw = Lower::new(g, diags, m, &decl, syms.clone());
    let (mut residuals, incomplete) = lw.lower_all();
    let mut lag_rows = None;
    if lagrangian {
        lag_rows = lw.lagrange();
        if let Some(rows) = &lag_rows {
            residuals = rows.residuals.clone();
        }
    } else if !src.incomplete {
        check_equation_count(m, lw.diags);
    }
    check_has_states(m, lw.diags);
    // Every unknown must appear (known only when every equation lowered).
    if !incomplete {
        check_unknowns_appear(m, &lw.g, &syms.unknowns, &residuals, lw.diags);
    }
    let requires = lw.requires;
    let output_values = std::mem::take(&mut lw.output_values);
    let mut g = lw.g;
    let mut groups = check_groups(m, &decl.names, diags);
    check_outputs(m, &decl.names, diags);
    if diags.count() > start {
        return None;
    }
    let (mut def, mut states, mut ders) = (m.clone(), syms.states, syms.ders);
    if let Some(rows) = &lag_rows {
        let keep = lagrange::finish(&mut def, &mut states, &mut ders, rows);
        groups = lagrange::renumber_groups(m, groups, &keep, diags);
        if diags.count() > start {
            return None;
        }
    }
    let outputs = m
        .outputs
        .iter()
        .zip(output_values)
        .filter_map(|(o, v)| {
            Some(LoweredOutput {
                name: o.name.to_string(),
                doc: o.doc.clone(),
                sym: g.sym_id(&o.name.to_string()),
                value: v?,
            })
        })
        .collect();
    Some(Lowered {
        outputs,
        def,
        speed,
        graph: g,
        states,
        ders,
        inputs: syms.inputs,
        params: syms.params,
        unknowns: syms.unknowns,
        residuals,
        requires,
        groups,
    })
}

/// The names declared at model level and the user functions, as [`check_declarations`]
/// found them.
pub(crate) struct Declared<'a> {
    /// Each declared name's role and where it is declared (the first declaration).
    pub names: HashMap<String, (Role, Span)>,
    /// Declared names in declaration order, so "did you mean" picks deterministically.
    pub order: Vec<String>,
    /// The user functions by name (the first definition).
    pub fns: HashMap<String, &'a FnDef>,
    /// The user functions' names, in declaration order.
    pub fn_names: Vec<String>,
}

/// The symbols of a model, in a fixed order of creation: parameters, states, derivatives,
/// inputs, unknowns (emitted code lists factors in this order).
#[derive(Clone)]
pub(crate) struct Symbols {
    pub params: Vec<SymId>,
    pub states: Vec<SymId>,
    /// `der(state)`, in state order.
    pub ders: Vec<SymId>,
    /// What `der()` makes of each state, in state order: its derivative symbol, or for a
    /// coordinate `q` of a model written from energies, its velocity state `q_dot`.
    pub rates: Vec<SymId>,
    pub inputs: Vec<SymId>,
    pub unknowns: Vec<SymId>,
    /// The derivatives, then the unknowns: what every equation must be linear in.
    pub z_syms: Vec<SymId>,
}

impl Symbols {
    fn new(m: &ModelDef, g: &mut Graph) -> Self {
        let mut syms = |ds: &[Decl]| -> Vec<SymId> {
            ds.iter().map(|d| g.sym_id(&d.name.to_string())).collect()
        };
        let params = syms(&m.params);
        let states = syms(&m.states);
        let ders: Vec<SymId> = states.iter().map(|&s| g.der_sym_id(s)).collect();
        let inputs: Vec<SymId> = m
            .inputs
            .iter()
            .map(|d| g.sym_id(&d.name.to_string()))
            .collect();
        let unknowns: Vec<SymId> = m
            .unknowns
            .iter()
            .map(|d| g.sym_id(&d.name.to_string()))
            .collect();
        let z_syms = ders.iter().chain(&unknowns).copied().collect();
        // Coordinates come as pairs (q, q_dot) (lagrange::with_velocity_states): der(q) is q_dot.
        let rates = if m.coordinates.is_empty() {
            ders.clone()
        } else {
            (0..states.len())
                .map(|i| if i % 2 == 0 { states[i + 1] } else { ders[i] })
                .collect()
        };
        Self {
            params,
            states,
            ders,
            rates,
            inputs,
            unknowns,
            z_syms,
        }
    }
}

/// Rule: every model-level name (parameter, state, input, unknown, const, `let`, `fn`) is
/// declared once; a built-in function is not redefined ([`check_not_builtin`]); the
/// arguments of a function have distinct names ([`check_fn_args`]). Returns what was
/// declared (the first declaration of a name wins).
fn check_declarations<'a>(src: &'a ModelSource, diags: &mut Diagnostics) -> Declared<'a> {
    let m = &src.model;
    let mut names: HashMap<String, (Role, Span)> = HashMap::new();
    let mut order: Vec<String> = Vec::new();
    let mut declare = |id: &Ident, role: Role, diags: &mut Diagnostics| {
        let s = id.to_string();
        if let Some((prev, _)) = names.get(&s) {
            let msg = if *prev == role {
                format!(
                    "`{s}` is declared twice as {}: remove one of them",
                    role.noun()
                )
            } else {
                format!(
                    "`{s}` is declared twice: it is already {}, and here {}; give each a \
                     distinct name",
                    prev.noun(),
                    role.noun()
                )
            };
            diags.error(id.span(), msg);
        } else {
            order.push(s.clone());
            names.insert(s, (role, id.span()));
        }
    };
    let decls = [
        (&m.params, Role::Param),
        (&m.states, Role::State),
        (&m.inputs, Role::Input),
        (&m.unknowns, Role::Unknown),
    ];
    for (ds, role) in decls {
        for d in ds {
            declare(&d.name, role, diags);
        }
    }
    for (id, _) in &m.consts {
        declare(id, Role::Const, diags);
    }
    for l in &m.lets {
        declare(&l.name, Role::Let, diags);
    }
    let mut fns: HashMap<String, &FnDef> = HashMap::new();
    let mut fn_names: Vec<String> = Vec::new();
    for f in src.fns.iter().chain(&m.fns) {
        if !check_not_builtin(f, diags) {
            continue;
        }
        declare(&f.name, Role::Fn, diags);
        check_fn_args(f, diags);
        if let std::collections::hash_map::Entry::Vacant(e) = fns.entry(f.name.to_string()) {
            fn_names.push(f.name.to_string());
            e.insert(f);
        }
    }
    Declared {
        names,
        order,
        fns,
        fn_names,
    }
}

/// Rule: a user function does not take the name of a built-in (`sin`, `der`, `sqrt`, ...).
/// Returns whether `f` passes.
fn check_not_builtin(f: &FnDef, diags: &mut Diagnostics) -> bool {
    let name = f.name.to_string();
    if Func::from_name(&name).is_none() && !BUILTINS.contains(&name.as_str()) {
        return true;
    }
    diags.error(
        f.name.span(),
        format!(
            "`{}` is a built-in function and cannot be redefined: give your function another \
             name",
            f.name
        ),
    );
    false
}

/// Rule: the arguments of a function have distinct names.
fn check_fn_args(f: &FnDef, diags: &mut Diagnostics) {
    for (i, a) in f.args.iter().enumerate() {
        if f.args[..i].iter().any(|b| b == a) {
            diags.error(
                a.span(),
                format!(
                    "`{a}` is the name of two arguments of `{}`: give each argument a distinct \
                     name",
                    f.name
                ),
            );
        }
    }
}

/// Rule: `speed NAME;` names one of the `params` (the analysis sweeps it). Returns the
/// parameter's index.
fn check_speed(
    m: &ModelDef,
    names: &HashMap<String, (Role, Span)>,
    diags: &mut Diagnostics,
) -> Option<usize> {
    let id = m.speed.as_ref()?;
    let s = id.to_string();
    if let Some(i) = m.params.iter().position(|d| d.name == s) {
        return Some(i);
    }
    let msg = match names.get(&s) {
        Some((role, _)) => format!(
            "`speed {s};` names {} `{s}`, but the speed must be one of the `params` (the \
             analysis sweeps it): move `{s}` to `params {{ ... }}` or name the speed parameter \
             here",
            role.noun()
        ),
        None => {
            let params: Vec<String> = m.params.iter().map(|d| d.name.to_string()).collect();
            let hint = match did_you_mean(&s, params.iter().map(String::as_str)) {
                Some(best) => format!("did you mean `{best}`? Otherwise "),
                None => String::new(),
            };
            format!(
                "`speed {s};` names `{s}`, which is not declared: {hint}add `{s}` to \
                 `params {{ ... }}` (the speed must be a parameter)"
            )
        }
    };
    diags.error(id.span(), msg);
    None
}

/// Rule: a model has one equation per state plus one per unknown (distinct names, so a name
/// declared twice, already an error, does not also skew the count).
fn check_equation_count(m: &ModelDef, diags: &mut Diagnostics) {
    let n_eq = m.equations.len();
    let distinct = |ds: &[Decl]| {
        let mut v: Vec<String> = ds.iter().map(|d| d.name.to_string()).collect();
        v.sort();
        v.dedup();
        v.len()
    };
    let (n_states, n_unknowns) = (distinct(&m.states), distinct(&m.unknowns));
    let n_need = n_states + n_unknowns;
    if n_eq == n_need {
        return;
    }
    let fix = if n_eq < n_need {
        match n_need - n_eq {
            1 => "add the missing equation".to_string(),
            k => format!("add the {k} missing equations"),
        }
    } else {
        match n_eq - n_need {
            1 => "remove the extra equation, or declare the state or unknown it determines"
                .to_string(),
            k => format!(
                "remove the {k} extra equations, or declare the states or unknowns they \
                 determine"
            ),
        }
    };
    diags.error(
        m.name.span(),
        format!(
            "model `{}` has {} equation{} but needs {}: one per state ({} state{}) plus one per \
             unknown ({} unknown{}); {}",
            m.name,
            n_eq,
            plural(n_eq),
            n_need,
            n_states,
            plural(n_states),
            n_unknowns,
            plural(n_unknowns),
            fix
        ),
    );
}

/// Rule: a model declares at least one state.
fn check_has_states(m: &ModelDef, diags: &mut Diagnostics) {
    if m.states.is_empty() {
        diags.error(
            m.name.span(),
            "the model declares no states: add `states { ... }`",
        );
    }
}

/// Rule: every unknown appears in some equation (else nothing determines it). Only run when
/// every equation lowered.
fn check_unknowns_appear(
    m: &ModelDef,
    g: &Graph,
    unknowns: &[SymId],
    residuals: &[ExprId],
    diags: &mut Diagnostics,
) {
    for (d, &s) in m.unknowns.iter().zip(unknowns) {
        let mut dep = DepCache::new(g, |t| t == s);
        if !residuals.iter().any(|&r| dep.depends(g, r)) {
            diags.error(
                d.name.span(),
                format!(
                    "unknown `{}` appears in no equation, so nothing determines it: use it \
                     (linearly) in the equations it enters, or remove it from `unknowns`",
                    d.name
                ),
            );
        }
    }
}

/// Rule: a `group` lists states only. Returns each group with its states' indices (a group
/// with an error is left out).
fn check_groups(
    m: &ModelDef,
    names: &HashMap<String, (Role, Span)>,
    diags: &mut Diagnostics,
) -> Vec<(String, Vec<usize>)> {
    let group = |(name, sts): &(Ident, Vec<Decl>), diags: &mut Diagnostics| {
        let mut idx = Vec::new();
        for s in sts.iter().map(|d| &d.name) {
            let Some(i) = m.states.iter().position(|d| d.name == *s) else {
                let what = match names.get(&s.to_string()) {
                    Some((role, _)) => format!("{}, not a state", role.noun()),
                    None => "not declared".to_string(),
                };
                diags.error(
                    s.span(),
                    format!(
                        "group `{name}` lists `{s}`, which is {what}: a group lists states only"
                    ),
                );
                return None;
            };
            idx.push(i);
        }
        Some((name.to_string(), idx))
    };
    m.groups.iter().filter_map(|g| group(g, diags)).collect()
}

/// Rule: an output's name is its own: not declared twice as an output, and not the name of a
/// state (nor of a parameter, input, unknown, const or `fn`), so that `y` in a table of
/// outputs and states means one thing. An output may take the name of a `let` (publishing a
/// definition: `output ay1 = ay1;`).
fn check_outputs(m: &ModelDef, names: &HashMap<String, (Role, Span)>, diags: &mut Diagnostics) {
    for (i, o) in m.outputs.iter().enumerate() {
        let s = o.name.to_string();
        if m.outputs[..i].iter().any(|p| p.name == s) {
            diags.error(
                o.name.span(),
                format!("output `{s}` is declared twice: remove one of them or rename it"),
            );
        } else if let Some((role, _)) = names.get(&s).filter(|(r, _)| *r != Role::Let) {
            let fix = if *role == Role::State {
                format!(
                    "a state is already an output of the simulation; name the output \
                     differently (e.g. `{s}_out`)"
                )
            } else {
                format!("give the output another name (e.g. `{s}_out`)")
            };
            diags.error(
                o.name.span(),
                format!("output `{s}` has the name of {} `{s}`: {fix}", role.noun()),
            );
        }
    }
}

pub(crate) fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

/// Sums of at most this many terms are added up pairwise, as written; longer ones at once.
pub(crate) const PAIRWISE_SUM_TERMS: usize = 32;

/// Names the DSL reserves for built-ins.
const BUILTINS: &[&str] = &["der", "sqrt"];

pub use crate::names::is_rust_keyword;
