//! The output Jacobians of a run-time model, as the emitted `output_jacobian` and
//! `output_input_jacobian` compute them: the partial `∂g/∂x` (or `∂g/∂u`), then, when some
//! output reads a derivative, `+ ∂g/∂ẋ · ∂f/∂x` (or `∂f/∂u`) added entry by entry with `k`
//! ascending, the emitted loop's order.

use super::RuntimeModel;
use super::compile::Layout;

/// Which total derivative of the outputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Wrt {
    /// `dy/dx`, `ny × n`.
    States,
    /// `dy/du`, `ny × nu`.
    Inputs,
}

impl RuntimeModel {
    /// `dy/dx` or `dy/du` into `out` (column-major).
    pub(super) fn output_total(&self, wrt: Wrt, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        self.check_lengths(x, u, p);
        let Layout { n, nu, ny, .. } = self.layout;
        let (partial, jac, m) = match wrt {
            Wrt::States => (&self.out_partials[0], &self.jac_x, n),
            Wrt::Inputs => (&self.out_partials[2], &self.jac_u, nu),
        };
        assert_eq!(
            out.len(),
            ny * m,
            "{}: {} entries expected",
            self.info.name,
            ny * m
        );
        let mcap = n.max(nu).max(1);
        super::with_scratch(self.scratch_len(), |s| {
            let (r, work) = self.load(s, x, u, p);
            let (work, tail) = work.split_at_mut(work.len() - ny * n - n * mcap);
            let (gd, f) = tail.split_at_mut(ny * n);
            let uses_ders = partial.uses_ders || self.out_partials[1].uses_ders;
            if uses_ders {
                self.load_ders(r, work);
            }
            out.fill(0.0);
            partial.eval_into(r, out);
            if !self.out_uses_ders {
                return;
            }
            gd.fill(0.0);
            self.out_partials[1].eval_into(r, gd);
            let f = &mut f[..n * m];
            self.eval_jacobian(jac, m, r, work, f);
            for i in 0..ny {
                for j in 0..m {
                    let mut acc = out[i + j * ny];
                    for k in 0..n {
                        acc += gd[i + k * ny] * f[k + j * n];
                    }
                    out[i + j * ny] = acc;
                }
            }
        });
    }
}
