//! Lagrange's equations: a model written from energies (`coordinates`, `kinetic`, `potential`,
//! `dissipation`, `virtual_work`) lowered to the residuals of an ordinary model.
//!
//! Each coordinate `q` becomes the states `q` and `q_dot` (in that order, coordinate by
//! coordinate), with the kinematic residual `der(q) − q_dot` and Lagrange's equation (Pacejka,
//! Tyre and Vehicle Dynamics, (1.25))
//!
//! ```text
//! d/dt(∂T/∂q̇) − ∂T/∂q + ∂U/∂q + ∂D/∂q̇ − Q = 0,
//! ```
//!
//! `d/dt` by the chain rule (`q → q_dot`, `q_dot → der(q_dot)`), `Q` the coefficient of `δq`
//! in the virtual work, where `delta(e) = Σ ∂e/∂q δq`. A coordinate whose value appears in no
//! Lagrange equation is cyclic: its position state and kinematic residual are dropped.

use super::walk::Lower;
use crate::ast::{Decl, Energy, EnergyKind, Equation, Expr, ExprKind, ModelDef, ModelSource};
use crate::diag::Diagnostics;
use crate::diff::Differentiator;
use crate::eliminate::{Rows, unmatched_columns};
use crate::expr::{DepCache, ExprId, SymId};
use crate::linear::Splitter;
use proc_macro2::{Ident, Span};

/// Whether `m` is written from energies (it has `coordinates`).
pub(crate) fn is_lagrangian(m: &ModelDef) -> bool {
    !m.coordinates.is_empty()
}

/// Rule: an energy statement needs `coordinates` (reported once, on the first statement; the
/// rest of the model is then checked as an ordinary one).
pub(super) fn check_energies_have_coordinates(m: &ModelDef, diags: &mut Diagnostics) {
    if m.coordinates.is_empty()
        && let Some(e) = m.energies.first()
    {
        diags.error(
            e.span,
            format!(
                "`{}` needs generalised coordinates: declare them with `coordinates {{ ... }}` \
                 (each coordinate `q` brings its velocity `q_dot`)",
                e.kind.keyword()
            ),
        );
    }
}

/// The name of the velocity state of coordinate `q`.
pub fn velocity_name(q: &Ident) -> String {
    format!("{q}_dot")
}

/// `src` with the states of its coordinates declared (`q, q_dot` for each, in order); the
/// parts a Lagrangian model may not have are reported.
pub(super) fn with_velocity_states(src: &ModelSource, diags: &mut Diagnostics) -> ModelSource {
    let mut out = src.clone();
    let m = &mut out.model;
    if let Some(d) = m.states.first() {
        diags.error(
            d.name.span(),
            "a model written from energies has no `states { ... }`: its states are its \
             `coordinates` and their velocities (`q` and `q_dot`); declare `coordinates { ... }` \
             only",
        );
    }
    if let Some(d) = m.unknowns.first() {
        diags.error(
            d.name.span(),
            "`unknowns` (constraint forces) are not supported in a model written from energies \
             yet: choose coordinates that satisfy the constraints, or write the model's \
             equations directly",
        );
    }
    if let Some(e) = m.equations.first() {
        diags.error_range(
            e.lhs.span,
            e.rhs.end,
            "a model written from energies derives its equations from them: remove this \
             equation and write its forces into `virtual_work` (or its terms into `kinetic`, \
             `potential`, `dissipation`)",
        );
    }
    let mut states = Vec::with_capacity(2 * m.coordinates.len());
    for q in &m.coordinates {
        states.push(q.clone());
        states.push(Decl {
            doc: format!(
                "velocity of the coordinate `{}` (`der({})`)",
                q.name, q.name
            ),
            name: Ident::new(&velocity_name(&q.name), q.name.span()),
            range: None,
        });
    }
    m.states = states;
    out
}

/// What [`Lower::lagrange`] derived: the residuals, one pair per coordinate (kinematic, then
/// Lagrange; the kinematic one left out for a cyclic coordinate), and which are cyclic.
pub(super) struct LagrangeRows {
    pub residuals: Vec<ExprId>,
    pub cyclic: Vec<bool>,
}

/// The Lagrangian parts of a lowering: the variation symbols `delta(q)` by coordinate, and
/// whether a `virtual_work` statement is being lowered.
#[derive(Default)]
pub(super) struct LagrangeScope {
    pub deltas: Vec<SymId>,
    pub in_virtual_work: bool,
}

/// Applies what [`Lower::lagrange`] found to the lowered model: cyclic position states
/// dropped, one placeholder equation per residual on its coordinate's token (for the
/// diagnostics of `derive`), the cyclic coordinates named in the model's docs. Returns the
/// kept states' indices in the state list before the drop.
pub(super) fn finish(
    def: &mut ModelDef,
    states: &mut Vec<SymId>,
    ders: &mut Vec<SymId>,
    rows: &LagrangeRows,
) -> Vec<usize> {
    let keep: Vec<usize> = (0..def.states.len())
        .filter(|&i| i % 2 == 1 || !rows.cyclic[i / 2])
        .collect();
    def.states = keep.iter().map(|&i| def.states[i].clone()).collect();
    *states = keep.iter().map(|&i| states[i]).collect();
    *ders = keep.iter().map(|&i| ders[i]).collect();
    def.equations = keep
        .iter()
        .map(|&i| {
            let span = def.coordinates[i / 2].name.span();
            let placeholder = || Expr {
                kind: ExprKind::Error,
                span,
                end: span,
            };
            Equation {
                lhs: placeholder(),
                rhs: placeholder(),
                span,
            }
        })
        .collect();
    let cyclic: Vec<String> = def
        .coordinates
        .iter()
        .zip(&rows.cyclic)
        .filter(|(_, c)| **c)
        .map(|(q, _)| format!("`{}`", q.name))
        .collect();
    if !cyclic.is_empty() {
        if !def.doc.is_empty() {
            def.doc.push(String::new());
        }
        def.doc.push(format!(
            "Derived from its energies by Lagrange's equations. Cyclic coordinate{} {} (its value \
             appears in no equation, only its velocity): the position state is dropped.",
            if cyclic.len() == 1 { "" } else { "s" },
            cyclic.join(", ")
        ));
    }
    keep
}

/// Rule: a `group` may not list the position of a cyclic coordinate (its state is dropped).
/// Renumbers the groups' state indices from the full state list to the `keep`t one (the
/// indices [`finish`] returned), so that a group names the same states after the drop.
pub(super) fn renumber_groups(
    m: &ModelDef,
    groups: Vec<(String, Vec<usize>)>,
    keep: &[usize],
    diags: &mut Diagnostics,
) -> Vec<(String, Vec<usize>)> {
    let mut out = Vec::with_capacity(groups.len());
    for (name, idx) in groups {
        let mut new = Vec::with_capacity(idx.len());
        for i in idx {
            match keep.iter().position(|&k| k == i) {
                Some(j) => new.push(j),
                None => {
                    let s = &m.states[i].name;
                    diags.error(
                        group_entry_span(m, &name, s),
                        format!(
                            "group `{name}` lists `{s}`, the position of a cyclic coordinate \
                             (it appears in no equation, so its state is dropped): list its \
                             velocity `{s}_dot` or leave it out"
                        ),
                    );
                }
            }
        }
        out.push((name, new));
    }
    out
}

/// Where group `name` lists state `s` (the group's name if not found).
fn group_entry_span(m: &ModelDef, name: &str, s: &Ident) -> Span {
    m.groups
        .iter()
        .find(|(g, _)| g == name)
        .and_then(|(g, sts)| {
            sts.iter()
                .find(|d| d.name == *s)
                .map(|d| d.name.span())
                .or(Some(g.span()))
        })
        .unwrap_or_else(|| s.span())
}

impl Lower<'_, '_> {
    /// The time derivative of `e` by the chain rule: `Σ ∂e/∂x_i · rate(x_i)` over the states,
    /// where the rate of a state is its derivative symbol, or for a coordinate its velocity.
    pub(super) fn time_derivative(&mut self, e: ExprId) -> ExprId {
        let mut terms = Vec::new();
        for i in 0..self.syms.states.len() {
            let mut d = Differentiator::new(self.syms.states[i]);
            let de = d.diff(&mut self.g, e);
            if !self.g.is_num(de, 0.0) {
                let ds = self.g.sym(self.syms.rates[i]);
                terms.push(self.g.mul(&[de, ds]));
            }
        }
        self.g.add(&terms)
    }

    /// `delta(e)` in a virtual work: `Σ_j ∂e/∂q_j · δq_j`, after checking that `e` contains
    /// a coordinate and no velocity.
    pub(super) fn variation(&mut self, arg: &Expr) -> Option<ExprId> {
        let e = self.expr(arg)?;
        let nq = self.lag.deltas.len();
        let vel: Vec<SymId> = (0..nq).map(|j| self.syms.states[2 * j + 1]).collect();
        if let Some(v) = self.first_sym_in(e, &vel) {
            let name = self.g.sym_name(v).to_string();
            self.err_range(
                arg.span,
                arg.end,
                format!(
                    "`delta()` of an expression that contains the velocity `{name}`: the virtual \
                     work varies displacements only; write the force's point of application in \
                     terms of the coordinates (e.g. `delta(y + a * psi)`)"
                ),
            );
            return None;
        }
        let mut terms = Vec::new();
        for j in 0..nq {
            let mut d = Differentiator::new(self.syms.states[2 * j]);
            let de = d.diff(&mut self.g, e);
            if !self.g.is_num(de, 0.0) {
                let dq = self.g.sym(self.lag.deltas[j]);
                terms.push(self.g.mul(&[de, dq]));
            }
        }
        if terms.is_empty() {
            let names: Vec<String> = self
                .m
                .coordinates
                .iter()
                .map(|q| q.name.to_string())
                .collect();
            self.err_range(
                arg.span,
                arg.end,
                format!(
                    "`delta()` of an expression that contains no coordinate is zero: vary the \
                     displacement of the force's point of application, written in the \
                     coordinates ({})",
                    names.join(", ")
                ),
            );
            return None;
        }
        Some(self.g.add(&terms))
    }

    /// Forms Lagrange's equations from the energy statements; `None` after an error.
    pub(super) fn lagrange(&mut self) -> Option<LagrangeRows> {
        let m = self.m;
        let nq = m.coordinates.len();
        let pos: Vec<SymId> = (0..nq).map(|j| self.syms.states[2 * j]).collect();
        let vel: Vec<SymId> = (0..nq).map(|j| self.syms.states[2 * j + 1]).collect();
        let acc: Vec<SymId> = (0..nq).map(|j| self.syms.ders[2 * j + 1]).collect();
        let start = self.diags.count();
        let zero = self.g.zero();
        let (mut t, mut u, mut d) = (vec![], vec![], vec![]);
        let mut q = vec![zero; nq];
        let deltas = self.lag.deltas.clone();
        for en in &m.energies {
            self.lag.in_virtual_work = en.kind == EnergyKind::VirtualWork;
            let v = self.expr(&en.value);
            self.lag.in_virtual_work = false;
            let Some(v) = v else { continue };
            match en.kind {
                EnergyKind::VirtualWork => self.virtual_work(en, v, &deltas, &mut q),
                kind => {
                    if !self.energy_ok(en, v) {
                        continue;
                    }
                    match kind {
                        EnergyKind::Kinetic => t.push(v),
                        EnergyKind::Potential => u.push(v),
                        _ => d.push(v),
                    }
                }
            }
        }
        if self.diags.count() > start {
            return None;
        }
        let t = self.g.add(&t);
        let u = self.g.add(&u);
        let d = self.g.add(&d);
        for j in 0..nq {
            let (p, v) = (pos[j], vel[j]);
            let mut dep = DepCache::new(&self.g, |s| s == p || s == v);
            let used = [t, u, d].iter().chain(&q).any(|&e| dep.depends(&self.g, e))
                || !self.g.is_num(q[j], 0.0);
            if !used {
                let name = &m.coordinates[j].name;
                self.err(
                    name.span(),
                    format!(
                        "coordinate `{name}` appears in no energy and no virtual work, so \
                         nothing determines its motion: add its kinetic energy (e.g. `kinetic \
                         1/2 * m * der({name})^2;`) and the forces on it, or remove it from \
                         `coordinates`"
                    ),
                );
            }
        }
        if self.diags.count() > start {
            return None;
        }
        let mut lag = Vec::with_capacity(nq);
        for j in 0..nq {
            let p = Differentiator::new(vel[j]).diff(&mut self.g, t);
            let dp = self.time_derivative(p);
            let dt_dq = Differentiator::new(pos[j]).diff(&mut self.g, t);
            let du_dq = Differentiator::new(pos[j]).diff(&mut self.g, u);
            let dd_dv = Differentiator::new(vel[j]).diff(&mut self.g, d);
            let minus = self.g.add(&[dt_dq, q[j]]);
            let plus = self.g.add(&[dp, du_dq, dd_dv]);
            lag.push(self.g.sub(plus, minus));
        }
        self.check_mass_matrix(&lag, &acc)?;
        let mut residuals = Vec::with_capacity(2 * nq);
        let mut cyclic = Vec::with_capacity(nq);
        for j in 0..nq {
            let p = pos[j];
            let mut dep = DepCache::new(&self.g, |s| s == p);
            let is_cyclic = !lag.iter().any(|&r| dep.depends(&self.g, r));
            if !is_cyclic {
                let dq = self.g.sym(self.syms.ders[2 * j]);
                let v = self.g.sym(vel[j]);
                residuals.push(self.g.sub(dq, v));
            }
            residuals.push(lag[j]);
            cyclic.push(is_cyclic);
        }
        Some(LagrangeRows { residuals, cyclic })
    }

    /// Adds the generalised forces of one `virtual_work` term `v` to `q`, after checking that
    /// it is linear in the variations.
    fn virtual_work(&mut self, en: &Energy, v: ExprId, deltas: &[SymId], q: &mut [ExprId]) {
        let mut sp = Splitter::new(&self.g, deltas);
        let s = sp.split(&mut self.g, v);
        let (e, nonlinear, constant) = (&en.value, s.nonlinear, s.constant);
        if !self.g.is_num(nonlinear, 0.0) {
            let part = self.g.show(nonlinear).to_string();
            self.err_range(
                e.span,
                e.end,
                format!(
                    "this virtual work is not linear in the variations (nonlinear part: \
                     {part}): write it as a sum of force * delta(displacement), each force free \
                     of `delta`"
                ),
            );
            return;
        }
        if !self.g.is_num(constant, 0.0) {
            let part = self.g.show(constant).to_string();
            self.err_range(
                e.span,
                e.end,
                format!(
                    "this virtual work has a term without a variation ({part}): every term of a \
                     virtual work is a force times the variation of its displacement, `F * \
                     delta(y)`"
                ),
            );
            return;
        }
        for (qj, &l) in q.iter_mut().zip(&s.linear) {
            *qj = self.g.add(&[*qj, l]);
        }
    }

    /// Rule: an energy contains no acceleration (`der(q_dot)`), and the kinetic energy no
    /// input (its time derivative would be unknown).
    fn energy_ok(&mut self, en: &Energy, v: ExprId) -> bool {
        let kw = en.kind.keyword();
        let e = &en.value;
        if self.z(v) {
            let name = self.z_name(v);
            let at = find_der_of_der(e).unwrap_or((e.span, e.end));
            self.err_range(
                at.0,
                at.1,
                format!(
                    "this `{kw}` contains the acceleration `{name}`, but an energy depends on \
                     the coordinates and their velocities only: write velocities as `der(q)` or \
                     `q_dot`; Lagrange's equations bring in the accelerations"
                ),
            );
            return false;
        }
        if en.kind == EnergyKind::Kinetic && self.u(v) {
            let name = self
                .first_sym_in(v, &self.syms.inputs)
                .map(|s| self.g.sym_name(s).to_string())
                .unwrap_or_default();
            self.err_range(
                e.span,
                e.end,
                format!(
                    "this `kinetic` energy depends on the input `{name}`, whose time derivative \
                     is not known: write the kinetic energy in the coordinates, velocities and \
                     parameters, and bring the input in through `virtual_work` or `potential`"
                ),
            );
            return false;
        }
        true
    }

    /// Rule: the kinetic energy's mass matrix (the coefficients of the accelerations in
    /// Lagrange's equations) is structurally regular; reports on each coordinate left without
    /// an acceleration.
    fn check_mass_matrix(&mut self, lag: &[ExprId], acc: &[SymId]) -> Option<()> {
        let mut sp = Splitter::new(&self.g, acc);
        let rows = Rows {
            coef: lag
                .iter()
                .map(|&r| sp.split(&mut self.g, r).linear)
                .collect(),
            rest: vec![],
        };
        let missing = unmatched_columns(&self.g, &rows, acc.len());
        if missing.is_empty() {
            return Some(());
        }
        for &j in &missing {
            let name = &self.m.coordinates[j].name;
            self.err(
                name.span(),
                format!(
                    "the kinetic energy's mass matrix is singular: no acceleration term is left \
                     for the coordinate `{name}` (its velocity enters the kinetic energy only \
                     through the other coordinates', or not at all); add the kinetic energy of \
                     its motion (e.g. `kinetic 1/2 * m * der({name})^2;`) or remove it from \
                     `coordinates`"
                ),
            );
        }
        None
    }
}

/// The first `der(...)` call whose argument holds another `der(...)` or a `_dot` name (an
/// acceleration as written), with its span range.
fn find_der_of_der(e: &Expr) -> Option<(Span, Span)> {
    let mut stack = vec![e];
    while let Some(x) = stack.pop() {
        match &x.kind {
            ExprKind::Call(name, args) => {
                if name == "der" && args.iter().any(has_velocity) {
                    return Some((x.span, x.end));
                }
                stack.extend(args.iter().rev());
            }
            ExprKind::Neg(a) => stack.push(a),
            ExprKind::Bin(_, a, b) => stack.extend([&**b, &**a]),
            _ => {}
        }
    }
    None
}

fn has_velocity(e: &Expr) -> bool {
    let mut stack = vec![e];
    while let Some(x) = stack.pop() {
        match &x.kind {
            ExprKind::Ident(id) if id.to_string().ends_with("_dot") => return true,
            ExprKind::Call(name, _) if name == "der" => return true,
            ExprKind::Call(_, args) => stack.extend(args),
            ExprKind::Neg(a) => stack.push(a),
            ExprKind::Bin(_, a, b) => stack.extend([&**a, &**b]),
            _ => {}
        }
    }
    false
}
