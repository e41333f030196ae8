//! The functions of the C source, one emitter each: mass and linear matrices, right-hand
//! side, Jacobians, outputs, validation, `require` messages and parameter arrays.

use super::syntax::{comment, negate, num, string, wrap};
use super::{Gen, indent};
use crate::emit::walk::Prec;
use crate::expr::ExprId;
use std::fmt::Write as _;

impl Gen<'_> {
    /// The model's prefix, the prefix in capitals, the parameter struct's type and the
    /// signature `x, u, p` of the evaluation functions.
    pub(super) fn signature_parts(&self) -> (String, String, String, String) {
        let (pfx, upfx) = (self.pfx.clone(), self.upfx.clone());
        let pty = format!("{pfx}_params");
        let sig_xup = format!("const double *x, const double *u, const {pty} *p");
        (pfx, upfx, pty, sig_xup)
    }

    /// Every function of the source, in order.
    pub(super) fn functions(&mut self, defaults: Option<&[f64]>) -> Vec<String> {
        let mut fns = Vec::new();
        self.mass_fn(&mut fns);
        self.linear_fn(&mut fns);
        self.rhs_fn(&mut fns);
        self.jacobian_fns(&mut fns);
        self.outputs_fn(&mut fns, false);
        self.outputs_fn(&mut fns, true);
        self.output_jacobian_fns(&mut fns);
        self.validate_fn(&mut fns);
        self.message_fn(&mut fns);
        self.param_fns(&mut fns, defaults);
        fns
    }

    /// The mass matrix `A`.
    fn mass_fn(&mut self, fns: &mut Vec<String>) {
        let l = &self.sys.lowered;
        let (pfx, _, _, sig_xup) = self.signature_parts();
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
    }

    /// The linear matrix `B`.
    fn linear_fn(&mut self, fns: &mut Vec<String>) {
        let l = &self.sys.lowered;
        let (pfx, _, pty, _) = self.signature_parts();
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
    }

    /// The right-hand side `f = -A⁻¹ R`.
    fn rhs_fn(&mut self, fns: &mut Vec<String>) {
        let (pfx, upfx, _, sig_xup) = self.signature_parts();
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
    }

    /// The Jacobians `df/dx` and `df/du`.
    fn jacobian_fns(&mut self, fns: &mut Vec<String>) {
        let l = &self.sys.lowered;
        let (pfx, upfx, _, sig_xup) = self.signature_parts();
        let n = self.n();
        let nu = self.nu();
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
        let pre = jac(self, &drem_dx, n, &format!("{upfx}_N"), "J");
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
            jac(self, &drem_du, nu, &format!("{upfx}_NU"), "J")
        };
        fns.push(format!(
            "/* The input Jacobian df/du = -A^-1 dF/du (row-major N x NU); all NaN if A is \
             singular. */\nvoid {pfx}_input_jacobian({sig_xup}, double *J)\n{{\n{}}}\n",
            indent(&pre)
        ));
    }

    /// The check of the `require`s.
    fn validate_fn(&mut self, fns: &mut Vec<String>) {
        let l = &self.sys.lowered;
        let (pfx, _, pty, _) = self.signature_parts();
        let nreq = self.sys.lowered.requires.len();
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
    }

    /// The texts of the `require`s.
    fn message_fn(&mut self, fns: &mut Vec<String>) {
        let l = &self.sys.lowered;
        let def = &self.sys.lowered.def;
        let (pfx, upfx, _, _) = self.signature_parts();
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
    }

    /// The conversions of the parameter struct from and to arrays, and the defaults.
    fn param_fns(&mut self, fns: &mut Vec<String>, defaults: Option<&[f64]>) {
        let (pfx, _, pty, _) = self.signature_parts();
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
    }
}
