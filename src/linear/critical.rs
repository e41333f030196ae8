//! Critical speeds: every speed in a range where the stability margin `max Re λ` crosses zero,
//! classified as oscillatory (a complex pair: Hopf point) or divergent (a real eigenvalue
//! through zero), destabilising or restabilising, and refined with Brent's method.

use crate::core::CoreError;
use ctc_runtime::Model;
use ctc_runtime::nalgebra::{Complex, DMatrix};
use serde::{Deserialize, Serialize};

use super::modes::{DEFAULT_NEUTRAL_TOL, Groups, check_nonneg, contribution, participation};
use crate::core::eigen::{EigenSolver, modulus};
use crate::core::linearize::{DEFAULT_EQUILIBRIUM_TOL, Linearizer, inf_norm};

/// A refined sign change of a margin counts as a crossing only if the margin is within
/// `JUMP_TOL · ‖J‖∞` of zero at both ends of the final bracket (at a true crossing it is of the
/// order of `rel_tol`; across a jump it is not small).
const JUMP_TOL: f64 = 1e-6;
use super::root::brent;
use super::{LinearError, kmh, linspace};

/// How the system loses (or regains) stability at a crossing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CrossingKind {
    /// A complex pair crosses the imaginary axis (Hopf point; snaking, wobbling).
    Oscillatory,
    /// A real eigenvalue passes through zero (`det J` changes sign; the last coefficient of the
    /// characteristic polynomial changes sign).
    Divergent,
}

/// Which way stability changes as the speed increases through a crossing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// Stable below, unstable above.
    Destabilising,
    /// Unstable below, stable above.
    Restabilising,
}

/// One zero crossing of the stability margin `max Re λ(speed)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Crossing {
    /// The speed of the crossing [model units, m/s for the shipped models].
    pub speed: f64,
    /// `3.6 · speed` [km/h].
    pub speed_kmh: f64,
    /// Oscillatory or divergent.
    pub kind: CrossingKind,
    /// `|Im λ| / 2π` of the crossing eigenvalue (Hz): the frequency of the oscillation that
    /// sets in (0 for a divergent crossing).
    pub frequency_hz: f64,
    /// Destabilising or restabilising (with increasing speed).
    pub direction: Direction,
    /// The crossing eigenvalue `[re, im]` at `speed` (`re ≈ 0`, `im ≥ 0`).
    pub eigenvalue: [f64; 2],
    /// The label of the crossing mode (see [`super::ModeSummary::label`]).
    pub label: String,
}

/// Settings of the critical-speed search.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CriticalSettings {
    /// Lower end of the speed range (default 1 m/s; zero speed is singular for tyre models).
    pub speed_min: f64,
    /// Upper end of the speed range (default 100 m/s = 360 km/h).
    pub speed_max: f64,
    /// Number of equally spaced speeds at which the margin is sampled to bracket crossings
    /// (default 100). Two crossings closer together than one step can be missed.
    pub samples: usize,
    /// Relative tolerance of the refined speed: the final bracket is at most
    /// `rel_tol · |speed|` wide (default 1e-12).
    pub rel_tol: f64,
    /// Iteration limit of each refinement (default 200; Brent needs ~10–15 on smooth margins).
    pub max_iter: usize,
    /// See [`super::EigenSettings::neutral_tol`] (default 1e-8).
    pub neutral_tol: f64,
    /// See [`super::EigenSettings::equilibrium_tol`] (default 1e-9).
    pub equilibrium_tol: f64,
}

impl Default for CriticalSettings {
    fn default() -> Self {
        Self {
            speed_min: 1.0,
            speed_max: 100.0,
            samples: 100,
            rel_tol: 1e-12,
            max_iter: 200,
            neutral_tol: DEFAULT_NEUTRAL_TOL,
            equilibrium_tol: DEFAULT_EQUILIBRIUM_TOL,
        }
    }
}

impl CriticalSettings {
    /// Checks every field; the errors name the field.
    pub fn check(&self) -> Result<(), LinearError> {
        linspace(self.speed_min, self.speed_max, self.samples, "speed range")?;
        if !(self.rel_tol > 0.0 && self.rel_tol < 1.0) {
            return Err(LinearError::Core(CoreError::InvalidSetting {
                name: "rel_tol",
                value: self.rel_tol,
                reason: "must be in (0, 1)",
            }));
        }
        if self.max_iter == 0 {
            return Err(LinearError::Core(CoreError::InvalidSetting {
                name: "max_iter",
                value: 0.0,
                reason: "must be >= 1",
            }));
        }
        check_nonneg("neutral_tol", self.neutral_tol)?;
        check_nonneg("equilibrium_tol", self.equilibrium_tol)
    }
}

/// All crossings found in a speed range.
///
/// `crossings` are the zero crossings of the overall stability margin `α = max Re λ`: where
/// the system as a whole loses or regains stability. `oscillatory` and `divergent` are the
/// boundaries of each kind of instability on its own, the zero crossings of the margins
/// `α_osc = max Re λ` over complex eigenvalues and `α_div = max λ` over real ones (Pacejka's
/// `H_{n−1} = 0` and `a_n = 0` curves): a Hopf point inside an already divergent speed range is
/// an oscillatory boundary but not a crossing of `α`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CriticalSpeeds {
    /// Crossings of the overall margin, by increasing speed.
    pub crossings: Vec<Crossing>,
    /// Crossings of the oscillatory margin (complex pairs through the imaginary axis).
    pub oscillatory: Vec<Crossing>,
    /// Crossings of the divergent margin (real eigenvalues through zero).
    pub divergent: Vec<Crossing>,
    /// The searched range.
    pub speed_min: f64,
    /// The searched range.
    pub speed_max: f64,
    /// Whether the system is stable at `speed_min`.
    pub stable_at_min: bool,
    /// Whether the system is stable at `speed_max`.
    pub stable_at_max: bool,
}

impl CriticalSpeeds {
    /// The critical speed: the first destabilising crossing of the overall margin.
    pub fn first(&self) -> Option<&Crossing> {
        self.crossings
            .iter()
            .find(|c| c.direction == Direction::Destabilising)
    }

    /// The first destabilising boundary of the given kind (the oscillatory or divergent
    /// critical speed in Pacejka's sense, whether or not the system was already unstable).
    pub fn first_of(&self, kind: CrossingKind) -> Option<&Crossing> {
        let list = match kind {
            CrossingKind::Oscillatory => &self.oscillatory,
            CrossingKind::Divergent => &self.divergent,
        };
        list.iter()
            .find(|c| c.direction == Direction::Destabilising)
    }
}

/// The critical speed of `model` with `params` (in [`ctc_runtime::ModelInfo::params`] order;
/// the speed entry is ignored): the lowest speed in the default range (1–100 m/s) at which the
/// stability margin `max Re λ` crosses zero from below, or `None` if it stays stable (or never
/// destabilises). See [`critical_speeds`] for all crossings and explicit settings.
pub fn critical_speed(model: &dyn Model, params: &[f64]) -> Result<Option<Crossing>, LinearError> {
    Ok(
        critical_speeds(model, params, &CriticalSettings::default())?
            .first()
            .cloned(),
    )
}

/// Every zero crossing, for `V` in `[speed_min, speed_max]`, of the stability margin
/// `α(V) = max Re λ(J(V))` (over non-neutral eigenvalues, see
/// [`super::EigenSettings::neutral_tol`]) and of its oscillatory and divergent parts; see
/// [`CriticalSpeeds`].
///
/// Method: the margins are sampled at `samples` equally spaced speeds (one eigenvalue solve
/// each); each sign change is refined by Brent's method on that margin, which near a crossing
/// is the real part of the crossing eigenvalue, an analytic function of `V` (the tracked pair's
/// `Re λ` for a Hopf point, the real root for a divergence), to `rel_tol · |V|`. A divergent
/// crossing is then polished on `det J(V)` (whose simple zero it is, and which, unlike the
/// margin, is not affected by the neutral tolerance) when `det J` changes sign on the sampling
/// interval. The kind of an overall crossing is read off the crossing eigenvalue on the
/// unstable side of the final bracket: complex → oscillatory, real → divergent. A sign change
/// of a part margin that is a jump, not a crossing (two unstable real roots merging into an
/// unstable pair), is recognised by the margin not vanishing at the bracket and dropped.
pub fn critical_speeds(
    model: &dyn Model,
    params: &[f64],
    settings: &CriticalSettings,
) -> Result<CriticalSpeeds, LinearError> {
    CriticalSolver::new(model, params, settings)?.solve()
}

/// The reusable state of a critical-speed search (buffers, settings), for sweeps.
pub(crate) struct CriticalSolver<'m> {
    pub(super) lin: Linearizer<'m>,
    values: EigenSolver,
    vectors: EigenSolver,
    groups: Groups,
    pub(super) settings: CriticalSettings,
    pub(super) grid: Vec<f64>,
}

impl<'m> CriticalSolver<'m> {
    pub(crate) fn new(
        model: &'m dyn Model,
        params: &[f64],
        settings: &CriticalSettings,
    ) -> Result<Self, LinearError> {
        settings.check()?;
        let lin = Linearizer::new(model, params, settings.equilibrium_tol)?;
        let n = lin.n();
        let groups = Groups::new(lin.info());
        let grid = linspace(
            settings.speed_min,
            settings.speed_max,
            settings.samples,
            "speed range",
        )?;
        Ok(Self {
            lin,
            values: EigenSolver::new(n, false),
            vectors: EigenSolver::new(n, true),
            groups,
            settings: settings.clone(),
            grid,
        })
    }

    pub(crate) fn set_param(&mut self, index: usize, value: f64) -> Result<(), LinearError> {
        Ok(self.lin.set_param(index, value)?)
    }

    /// The margins `[α, α_osc, α_div]` at `speed`; a part without eigenvalues is `−f64::MAX`
    /// (finite, so Brent's interpolation stays defined).
    pub(super) fn margins(&mut self, speed: f64) -> Result<[f64; 3], LinearError> {
        let n = self.lin.n();
        let j = self.lin.eval(speed)?;
        let zero = self.settings.neutral_tol * inf_norm(j, n);
        self.values
            .solve(j)
            .map_err(|_| LinearError::Core(CoreError::NoConvergence { speed: Some(speed) }))?;
        self.values.predict_from_last();
        let mut m = [-f64::MAX; 3];
        for &l in &self.values.values {
            let c = contribution(l, zero);
            let part = if l.im != 0.0 { 1 } else { 2 };
            m[part] = m[part].max(c);
            m[0] = m[0].max(c);
        }
        Ok(m)
    }

    /// `det J(V)`.
    pub(super) fn det(&mut self, speed: f64) -> Result<f64, LinearError> {
        let n = self.lin.n();
        let j = self.lin.eval(speed)?;
        Ok(DMatrix::from_column_slice(n, n, j).determinant())
    }

    pub(crate) fn solve(&mut self) -> Result<CriticalSpeeds, LinearError> {
        let grid = std::mem::take(&mut self.grid);
        let result = self.solve_on(&grid);
        self.grid = grid;
        result
    }

    fn solve_on(&mut self, grid: &[f64]) -> Result<CriticalSpeeds, LinearError> {
        let mut samples = Vec::with_capacity(grid.len());
        for &v in grid {
            samples.push(self.margins(v)?);
        }
        let mut found = CriticalSpeeds {
            crossings: Vec::new(),
            oscillatory: Vec::new(),
            divergent: Vec::new(),
            speed_min: grid[0],
            speed_max: grid[grid.len() - 1],
            stable_at_min: samples[0][0] < 0.0,
            stable_at_max: samples[samples.len() - 1][0] < 0.0,
        };
        for i in 0..grid.len() - 1 {
            let (a, b) = (grid[i], grid[i + 1]);
            let (sa, sb) = (samples[i], samples[i + 1]);
            let changed = |w: usize| (sa[w] < 0.0) != (sb[w] < 0.0);
            let mut parts: Vec<Crossing> = Vec::new();
            for (w, kind) in [(1, CrossingKind::Oscillatory), (2, CrossingKind::Divergent)] {
                if changed(w)
                    && let Some(c) = self.refine(a, b, sa[w], sb[w], w, Some(kind))?
                {
                    parts.push(c.clone());
                    match kind {
                        CrossingKind::Oscillatory => found.oscillatory.push(c),
                        CrossingKind::Divergent => found.divergent.push(c),
                    }
                }
            }
            if changed(0) {
                let direction = if sa[0] < 0.0 {
                    Direction::Destabilising
                } else {
                    Direction::Restabilising
                };
                // The usual case: exactly one part margin crossed, the same way; the overall
                // crossing is that one.
                let same: Vec<&Crossing> =
                    parts.iter().filter(|c| c.direction == direction).collect();
                let c = if same.len() == 1 && parts.len() == 1 {
                    Some(same[0].clone())
                } else {
                    self.refine(a, b, sa[0], sb[0], 0, None)?
                };
                found.crossings.extend(c);
            }
        }
        Ok(found)
    }

    /// Refines the sign change of margin `w` (0 overall, 1 oscillatory, 2 divergent) on
    /// `[a, b]`, whose end values are `fa`, `fb`; `None` if it is a jump, not a crossing.
    fn refine(
        &mut self,
        a: f64,
        b: f64,
        fa: f64,
        fb: f64,
        w: usize,
        kind: Option<CrossingKind>,
    ) -> Result<Option<Crossing>, LinearError> {
        let direction = if fa < 0.0 {
            Direction::Destabilising
        } else {
            Direction::Restabilising
        };
        let xtol = self.settings.rel_tol * a.abs().max(b.abs());
        let max_iter = self.settings.max_iter;
        let br = brent(
            |v| Ok::<_, LinearError>(self.margins(v)?[w]),
            a,
            b,
            fa,
            fb,
            xtol,
            max_iter,
        )?;
        let mut speed = br.root;
        let n = self.lin.n();
        let jump_tol = JUMP_TOL * inf_norm(self.lin.eval(speed)?, n);
        // An exact zero is a crossing; otherwise the final bracket is tight, and both its ends
        // must be near zero.
        if br.f_root != 0.0 && br.f_root.abs().max(br.f_other.abs()) > jump_tol {
            return Ok(None);
        }
        let unstable_side = if br.f_root >= 0.0 { br.root } else { br.other };
        let kind = match kind {
            Some(k) => k,
            None => self.classify_kind(unstable_side, None)?.0,
        };
        if kind == CrossingKind::Divergent {
            speed = self.polish_on_det(speed, a, b, xtol)?;
        }
        let (_, (eigenvalue, label)) = self.classify_kind(speed, Some(kind))?;
        Ok(Some(Crossing {
            speed,
            speed_kmh: kmh(speed),
            kind,
            frequency_hz: eigenvalue.im.abs() / std::f64::consts::TAU,
            direction,
            eigenvalue: [eigenvalue.re, eigenvalue.im.abs()],
            label,
        }))
    }

    /// Moves a divergent crossing found at `speed` (in `[a, b]`) onto the nearest zero of
    /// `det J`: the bracket `speed ± δ` is widened by factors of 4 from `δ = xtol` until `det J`
    /// changes sign across it (or it reaches `[a, b]`), then refined by Brent. Without a sign
    /// change (e.g. a structural zero eigenvalue makes `det J ≡ 0`) `speed` is kept.
    fn polish_on_det(&mut self, speed: f64, a: f64, b: f64, xtol: f64) -> Result<f64, LinearError> {
        let mut delta = xtol.max(f64::EPSILON * speed.abs());
        loop {
            let (lo, hi) = ((speed - delta).max(a), (speed + delta).min(b));
            let (dl, dh) = (self.det(lo)?, self.det(hi)?);
            if dl == 0.0 {
                return Ok(lo);
            }
            if dh == 0.0 {
                return Ok(hi);
            }
            if (dl > 0.0) != (dh > 0.0) {
                let max_iter = self.settings.max_iter;
                let d = brent(|v| self.det(v), lo, hi, dl, dh, xtol, max_iter)?;
                return Ok(d.root);
            }
            if lo <= a && hi >= b {
                return Ok(speed);
            }
            delta *= 4.0;
        }
    }

    /// The crossing eigenvalue at `speed` and its label. With `kind = None` it is the
    /// non-neutral eigenvalue of largest real part, and its kind is returned; with a given
    /// kind it is the complex eigenvalue (`Im > 0`) of largest real part (oscillatory) or the
    /// real eigenvalue of smallest magnitude (divergent).
    pub(super) fn classify_kind(
        &mut self,
        speed: f64,
        kind: Option<CrossingKind>,
    ) -> Result<(CrossingKind, (Complex<f64>, String)), LinearError> {
        let n = self.lin.n();
        let j = self.lin.eval(speed)?;
        let zero = self.settings.neutral_tol * inf_norm(j, n);
        self.vectors
            .solve(j)
            .map_err(|_| LinearError::Core(CoreError::NoConvergence { speed: Some(speed) }))?;
        let vals = &self.vectors.values;
        let pick = match kind {
            None => (0..n)
                .filter(|&k| modulus(vals[k]) > zero && vals[k].im >= 0.0)
                .max_by(|&x, &y| vals[x].re.total_cmp(&vals[y].re)),
            Some(CrossingKind::Oscillatory) => (0..n)
                .filter(|&k| vals[k].im > 0.0)
                .max_by(|&x, &y| vals[x].re.total_cmp(&vals[y].re)),
            Some(CrossingKind::Divergent) => (0..n)
                .filter(|&k| vals[k].im == 0.0)
                .min_by(|&x, &y| vals[x].re.abs().total_cmp(&vals[y].re.abs())),
        };
        // A crossing always has a candidate: α changed sign, so some non-neutral eigenvalue
        // is there; fall back to the largest real part if the kind's set is empty.
        let k = pick.unwrap_or_else(|| {
            (0..n)
                .max_by(|&x, &y| vals[x].re.total_cmp(&vals[y].re))
                .unwrap_or(0)
        });
        let l = vals[k];
        let kind = kind.unwrap_or(if l.im != 0.0 {
            CrossingKind::Oscillatory
        } else {
            CrossingKind::Divergent
        });
        let part = participation(&self.vectors.vectors, n);
        let (label, _) = self.groups.dominant(&part[k * n..(k + 1) * n]);
        Ok((kind, (l, label.to_string())))
    }
}
