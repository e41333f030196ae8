//! The first critical speed at a fraction of the cost of [`super::critical_speeds`]: the speed
//! grid is scanned with the Routh–Hurwitz verdict on the characteristic polynomial of `J(V)`
//! instead of eigenvalue decompositions, the sign change is refined by Brent's method on the
//! boundary function that changed (`a_m`: divergence, `H_{m−1}`: Hopf), and the eigenvalue path
//! checks the result and labels it. Whatever the checks do not confirm is solved again by the
//! eigenvalue path, so the answer is that of [`super::critical_speeds`]`(…).first()`.
//!
//! Per sample (a parameter set): `J(V) = J₀ + J₁/V + J₂V` is fitted once
//! ([`crate::core::speed_form`]; otherwise the model is evaluated at every speed), the
//! structurally neutral states are deflated ([`super::charpoly`]), and each grid speed costs
//! one Hessenberg reduction, La Budde's recursion and two small LU factorisations — no QR
//! iteration. The eigenvalue path then runs at five speeds instead of about 130.
//!
//! When the eigenvalue path takes over (the fallback):
//! * the polynomial is not trusted at a speed on the way to the crossing: its last
//!   coefficient `a_m` and `det(−J')` by an LU factorisation of the matrix, two independent
//!   computations of the same number, differ by more than [`UNCERTAIN`] relative (a
//!   near-neutral eigenvalue, rounding-level coefficients);
//! * at the first loss of stability not exactly one of `a_m`, `H_{m−1}` changed sign;
//! * the eigenvalues disagree: at the two grid speeds around the crossing the margins of
//!   [`super::critical_speeds`] must change sign the same way (the overall one and the part of
//!   the crossing's kind, the other part not), across `V*(1 ± CHECK_REL)` the crossing's margin
//!   (oscillatory) or `det J` (divergent) must change sign, and the crossing eigenvalue at `V*`
//!   must have `|Re λ| ≤ 10⁻⁶‖J‖∞`;
//! * no loss of stability was found (a "no crossing" is always confirmed by the eigenvalue
//!   path), or anything failed (an invalid parameter set, a non-finite value).

use ctc_runtime::Model;

use super::charpoly::{CharPoly, Verdict, at_most, neutral_states, positive};
use super::critical::{CriticalSettings, CriticalSolver, Crossing, CrossingKind, Direction};
use super::root::brent;
use super::{LinearError, kmh};
use crate::core::linearize::inf_norm;
use crate::core::speed_form::SpeedForm;

/// The largest relative disagreement of `a_m` and `det(−J')` (see
/// [`super::charpoly::Verdict::an_error`]) at which the verdict at a speed is trusted.
pub(crate) const UNCERTAIN: f64 = 1e-6;

/// The half-width, relative to the speed, of the interval across which the eigenvalue path
/// must see the sign change: it bounds the disagreement with [`super::critical_speeds`].
pub(crate) const CHECK_REL: f64 = 2.5e-10;

/// The largest `|Re λ| / ‖J‖∞` of a confirmed crossing eigenvalue (the eigenvalue path's own
/// acceptance of a crossing).
const EIGEN_TOL: f64 = 1e-6;

/// How the samples of a [`FastCritical`] were solved.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct FastStats {
    /// By the Hurwitz scan, confirmed by the eigenvalues.
    pub(crate) fast: usize,
    /// By the eigenvalue path.
    pub(crate) fallback: usize,
}

/// The reusable state of the fast first-critical-speed search.
pub(crate) struct FastCritical<'m> {
    exact: CriticalSolver<'m>,
    j: Vec<f64>,
    pattern: Vec<f64>,
    pub(crate) stats: FastStats,
}

/// The Jacobian at a speed: from the fitted form, or from the model.
fn load(
    exact: &mut CriticalSolver<'_>,
    form: Option<&SpeedForm>,
    v: f64,
    out: &mut [f64],
) -> Result<(), LinearError> {
    match form {
        Some(f) => f.eval(v, out),
        None => out.copy_from_slice(exact.lin.eval(v)?),
    }
    Ok(())
}

impl<'m> FastCritical<'m> {
    /// Checks everything [`super::critical_speeds`] checks and allocates the buffers.
    pub(crate) fn new(
        model: &'m dyn Model,
        params: &[f64],
        settings: &CriticalSettings,
    ) -> Result<Self, LinearError> {
        let exact = CriticalSolver::new(model, params, settings)?;
        let n = exact.lin.n();
        Ok(Self {
            exact,
            j: vec![0.0; n * n],
            pattern: vec![0.0; n * n],
            stats: FastStats::default(),
        })
    }

    /// Sets parameter `index` (not the speed).
    pub(crate) fn set_param(&mut self, index: usize, value: f64) -> Result<(), LinearError> {
        self.exact.set_param(index, value)
    }

    /// `critical_speeds(model, params, settings)?.first().cloned()` for the current parameters.
    pub(crate) fn first(&mut self) -> Result<Option<Crossing>, LinearError> {
        let grid = std::mem::take(&mut self.exact.grid);
        let fast = self.try_fast(&grid);
        self.exact.grid = grid;
        if let Ok(Some(c)) = fast {
            self.stats.fast += 1;
            return Ok(Some(c));
        }
        self.stats.fallback += 1;
        Ok(self.exact.solve()?.first().cloned())
    }

    /// The Hurwitz scan; `Ok(None)` where the eigenvalue path must decide.
    fn try_fast(&mut self, grid: &[f64]) -> Result<Option<Crossing>, LinearError> {
        let n = self.exact.lin.n();
        let last = grid.len() - 1;
        let fit = [grid[0], grid[last / 2], grid[last]];
        self.pattern.fill(0.0);
        for &v in &fit {
            let j = self.exact.lin.eval(v)?;
            for (p, x) in self.pattern.iter_mut().zip(j) {
                *p += x.abs();
            }
        }
        let neutral = neutral_states(&self.pattern, n);
        let form = SpeedForm::fit(
            &mut self.exact.lin,
            fit,
            &[grid[last / 4], grid[3 * last / 4]],
        )?;
        let mut cp = CharPoly::new(n, &neutral);
        let mut prev: Option<(usize, Verdict, f64)> = None;
        let mut found = None;
        for (i, &v) in grid.iter().enumerate() {
            if form.is_some() {
                // The eigenvalue path rejects a parameter set that fails a `require` anywhere
                // on the grid; so does this one (the model mode checks in `eval`).
                self.exact.lin.validate_at(v)?;
            }
            if found.is_some() {
                if form.is_none() {
                    self.exact.lin.eval(v)?;
                }
                continue;
            }
            load(&mut self.exact, form.as_ref(), v, &mut self.j)?;
            if self
                .pattern
                .iter()
                .zip(&self.j)
                .any(|(p, x)| *p == 0.0 && *x != 0.0)
            {
                return Ok(None);
            }
            cp.compute(&self.j);
            let sigma = cp.sigma();
            let verdict = cp.verdict(sigma);
            if !at_most(verdict.an_error, UNCERTAIN)
                && (verdict.stable || prev.is_none_or(|p| !p.1.stable))
            {
                return Ok(None);
            }
            if let Some((k, before, s)) = prev
                && before.stable
                && !verdict.stable
            {
                found = Some((k, before, verdict, s));
            }
            prev = Some((i, verdict, sigma));
        }
        let Some((k, before, after, sigma)) = found else {
            return Ok(None);
        };
        let div = before.an > 0.0 && !positive(after.an);
        let osc = before.hopf > 0.0 && !positive(after.hopf);
        let kind = match (div, osc) {
            (true, false) => CrossingKind::Divergent,
            (false, true) => CrossingKind::Oscillatory,
            _ => return Ok(None),
        };
        let (a, b) = (grid[k], grid[k + 1]);
        let speed = self.refine(form.as_ref(), &mut cp, a, b, sigma, kind)?;
        self.confirm(a, b, speed, kind)
    }

    /// Brent's method on `a_m` or `H_{m−1}` (rescaled by the fixed `sigma`) on `[a, b]`.
    fn refine(
        &mut self,
        form: Option<&SpeedForm>,
        cp: &mut CharPoly,
        a: f64,
        b: f64,
        sigma: f64,
        kind: CrossingKind,
    ) -> Result<f64, LinearError> {
        let xtol = self.exact.settings.rel_tol * a.abs().max(b.abs());
        let max_iter = self.exact.settings.max_iter;
        let (exact, j) = (&mut self.exact, &mut self.j);
        let mut f = |v: f64| -> Result<f64, LinearError> {
            load(exact, form, v, j)?;
            cp.compute(j);
            let verdict = cp.verdict(sigma);
            Ok(match kind {
                CrossingKind::Divergent => verdict.an,
                CrossingKind::Oscillatory => verdict.hopf,
            })
        };
        let (fa, fb) = (f(a)?, f(b)?);
        if !positive(fa) || fb > 0.0 || !fb.is_finite() {
            return Err(LinearError::InvalidPolynomial {
                reason: "the boundary function lost its sign change",
            });
        }
        Ok(brent(&mut f, a, b, fa, fb, xtol, max_iter)?.root)
    }

    /// The eigenvalue path's checks of a crossing at `speed` in `[a, b]` (see the module
    /// documentation), and the crossing as [`super::critical_speeds`] reports it.
    fn confirm(
        &mut self,
        a: f64,
        b: f64,
        speed: f64,
        kind: CrossingKind,
    ) -> Result<Option<Crossing>, LinearError> {
        let exact = &mut self.exact;
        let (w, other) = match kind {
            CrossingKind::Oscillatory => (1, 2),
            CrossingKind::Divergent => (2, 1),
        };
        let (ma, mb) = (exact.margins(a)?, exact.margins(b)?);
        let flips = |x: usize| (ma[x] < 0.0) != (mb[x] < 0.0);
        if !(ma[0] < 0.0 && mb[0] >= 0.0 && ma[w] < 0.0 && mb[w] >= 0.0) || flips(other) {
            return Ok(None);
        }
        let (lo, hi) = (speed * (1.0 - CHECK_REL), speed * (1.0 + CHECK_REL));
        let crosses = match kind {
            CrossingKind::Oscillatory => {
                exact.margins(lo)?[w] < 0.0 && exact.margins(hi)?[w] >= 0.0
            }
            CrossingKind::Divergent => {
                let (dl, dh) = (exact.det(lo)?, exact.det(hi)?);
                dl != 0.0 && dh != 0.0 && (dl > 0.0) != (dh > 0.0)
            }
        };
        if !crosses {
            return Ok(None);
        }
        let n = exact.lin.n();
        let norm = inf_norm(exact.lin.eval(speed)?, n);
        let (_, (eigenvalue, label)) = exact.classify_kind(speed, Some(kind))?;
        if !at_most(eigenvalue.re.abs(), EIGEN_TOL * norm) {
            return Ok(None);
        }
        Ok(Some(Crossing {
            speed,
            speed_kmh: kmh(speed),
            kind,
            frequency_hz: eigenvalue.im.abs() / std::f64::consts::TAU,
            direction: Direction::Destabilising,
            eigenvalue: [eigenvalue.re, eigenvalue.im.abs()],
            label,
        }))
    }
}

#[cfg(test)]
#[path = "fast_tests.rs"]
mod tests;
