//! The outputs of the C source: `_outputs` (the `NY` eliminated unknowns, back-substituted in
//! reverse elimination order), `_named_outputs` (the `NO` named `output`s, after the unknowns
//! they may read), and the output Jacobians over all `NY + NO` outputs, unknowns first:
//! `dy/dx = dg/dx + dg/dxdot · df/dx` and `dy/du = dg/du + dg/dxdot · df/du` (row-major; the
//! product added with `k` ascending, as the Rust emitter's loop).
//!
//! `NY` stays the number of unknowns (the FMU glue counts its value references with it); the
//! named outputs have their own count `NO`.

use super::{Gen, indent};
use std::collections::BTreeSet;

impl Gen<'_> {
    /// The start of a function body reading the symbols `used`: `xd = f(x, u)` when it reads a
    /// derivative (which reads `x`, `u`, `p`), else `(void)` for each unread argument; then
    /// the locals.
    fn prelude(&self, used: &BTreeSet<crate::expr::SymId>) -> Vec<String> {
        let l = &self.sys.lowered;
        let (pfx, upfx) = (&self.pfx, &self.upfx);
        let mut pre = Vec::new();
        if Self::uses_any(used, &l.ders) {
            pre.push(format!("double xd[{upfx}_N];"));
            pre.push(format!("{pfx}_rhs(x, u, p, xd);"));
        } else {
            pre.extend(Self::voids(&[
                ("x", Self::uses_any(used, &l.states)),
                ("u", Self::uses_any(used, &l.inputs)),
                ("p", Self::uses_any(used, &l.params)),
            ]));
        }
        pre.extend(self.locals(used));
        pre
    }

    /// The header's declarations of the named outputs and the output Jacobians (`sig`: the
    /// `x, u, p` parameters), each with its comment.
    pub(super) fn output_decls(&self, sig: &str) -> [(&'static str, String); 3] {
        let pfx = &self.pfx;
        [
            (
                "The named outputs (NO), in source order.",
                format!("void {pfx}_named_outputs({sig}, double *y);"),
            ),
            (
                "dy/dx of all outputs (NY unknowns, then NO named), row-major (NY + NO) x N.",
                format!("void {pfx}_output_jacobian({sig}, double *C);"),
            ),
            (
                "dy/du of all outputs, row-major (NY + NO) x NU.",
                format!("void {pfx}_output_input_jacobian({sig}, double *C);"),
            ),
        ]
    }

    /// `_outputs` (`named` false: the unknowns) or `_named_outputs` (`named` true).
    pub(super) fn outputs_fn(&mut self, fns: &mut Vec<String>, named: bool) {
        let l = &self.sys.lowered;
        let (pfx, _, _, sig_xup) = self.signature_parts();
        let count = if named {
            l.outputs.len()
        } else {
            l.unknowns.len()
        };
        let pre = if count == 0 {
            Self::voids(&[("x", false), ("u", false), ("p", false), ("y", false)])
        } else {
            let mut next = 0;
            let mut stmts = Vec::new();
            let mut used = BTreeSet::new();
            let unknowns = self
                .sys
                .outputs
                .iter()
                .rev()
                .map(|e| (e.value, l.unknowns[e.unknown]));
            let outs = l.outputs.iter().map(|o| (o.value, o.sym));
            let steps: Vec<_> = if named {
                unknowns.chain(outs).collect()
            } else {
                unknowns.collect()
            };
            for (value, sym) in steps {
                let b = self.body(&[value], &mut next);
                used.extend(b.used.iter().copied());
                stmts.extend(b.lets);
                stmts.push(format!(
                    "const double {} = {};",
                    self.names[&sym], b.roots[0].text
                ));
            }
            for s in l.unknowns.iter().chain(l.outputs.iter().map(|o| &o.sym)) {
                used.remove(s);
            }
            let mut pre = self.prelude(&used);
            pre.extend(stmts);
            let written: Vec<_> = if named {
                l.outputs.iter().map(|o| o.sym).collect()
            } else {
                l.unknowns.clone()
            };
            if named {
                // The unknowns are computed for the outputs that read them; not every one does.
                for s in &l.unknowns {
                    pre.push(format!("(void){};", self.names[s]));
                }
            }
            for (k, s) in written.iter().enumerate() {
                pre.push(format!("y[{k}] = {};", self.names[s]));
            }
            pre
        };
        let (doc, name) = if named {
            (
                "The named outputs (NO), in source order, at the state x and input u.",
                "named_outputs",
            )
        } else {
            (
                "The eliminated unknowns (outputs), in declaration order, at the state x and \
                 input u.",
                "outputs",
            )
        };
        fns.push(format!(
            "/* {doc} */\nvoid {pfx}_{name}({sig_xup}, double *y)\n{{\n{}}}\n",
            indent(&pre)
        ));
    }

    /// `_output_jacobian` and `_output_input_jacobian`.
    pub(super) fn output_jacobian_fns(&mut self, fns: &mut Vec<String>) {
        let l = &self.sys.lowered;
        let (pfx, upfx, _, sig_xup) = self.signature_parts();
        let oj = self.sys.output_jacobians.clone();
        let uses_ders = oj.uses_ders(self.g);
        let rows = l.unknowns.len() + l.outputs.len();
        let (n, nu) = (self.n(), self.nu());
        let one = |me: &mut Self, partial: &[Vec<crate::ExprId>], cols: usize, f: &str| {
            if rows == 0 || cols == 0 {
                return Self::voids(&[("x", false), ("u", false), ("p", false), ("C", false)]);
            }
            let mut next = 0;
            let (lines, used) = me.matrix(partial, "C", false, &mut next);
            let mut pre = Vec::new();
            let ny_all = format!("({upfx}_NY + {upfx}_NO)");
            if uses_ders {
                pre.push(format!("double gd[{ny_all} * {upfx}_N];"));
                pre.push(format!("double f[{upfx}_N * {cols}];"));
            }
            let needs_d = Self::uses_any(&used, &l.ders);
            if needs_d {
                pre.push(format!("double xd[{upfx}_N];"));
                pre.push(format!("{pfx}_rhs(x, u, p, xd);"));
            }
            pre.extend(me.locals(&used));
            if !uses_ders {
                pre.extend(Self::voids(&[
                    ("x", Self::uses_any(&used, &l.states) || needs_d),
                    ("u", Self::uses_any(&used, &l.inputs) || needs_d),
                    ("p", Self::uses_any(&used, &l.params) || needs_d),
                ]));
            }
            pre.extend(lines);
            if uses_ders {
                pre.push(format!("{pfx}_output_derivative_partials(x, u, p, gd);"));
                pre.push(format!("{pfx}_{f}(x, u, p, f);"));
                pre.push(format!(
                    "for (int i = 0; i < {rows}; ++i) {{\n    for (int j = 0; j < {cols}; ++j) \
                     {{\n        double s = C[i * {cols} + j];\n        for (int k = 0; k < \
                     {n}; ++k) {{\n            s += gd[i * {n} + k] * f[k * {cols} + j];\n        \
                     }}\n        C[i * {cols} + j] = s;\n    }}\n}}"
                ));
            }
            pre
        };
        if uses_ders {
            let mut next = 0;
            let (lines, used) = self.matrix(&oj.dxd, "gd", false, &mut next);
            let mut pre = self.prelude(&used);
            pre.extend(lines);
            fns.push(format!(
                "/* dg/dxdot of the outputs y = g(x, xdot, u) (row-major (NY + NO) x N). */\n\
                 static void {pfx}_output_derivative_partials({sig_xup}, double *gd)\n{{\n{}}}\n",
                indent(&pre)
            ));
        }
        let pre = one(self, &oj.dx, n, "jacobian");
        fns.push(format!(
            "/* The output Jacobian dy/dx = dg/dx + dg/dxdot df/dx of all outputs (unknowns, \
             then named outputs; row-major (NY + NO) x N); all NaN if A is singular. */\nvoid \
             {pfx}_output_jacobian({sig_xup}, double *C)\n{{\n{}}}\n",
            indent(&pre)
        ));
        let pre = one(self, &oj.du, nu, "input_jacobian");
        fns.push(format!(
            "/* The output input Jacobian dy/du = dg/du + dg/dxdot df/du (row-major \
             (NY + NO) x NU); all NaN if A is singular. */\nvoid \
             {pfx}_output_input_jacobian({sig_xup}, double *C)\n{{\n{}}}\n",
            indent(&pre)
        ));
    }
}
