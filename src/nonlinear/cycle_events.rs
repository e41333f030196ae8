//! Bifurcations of cycles along a branch read off the Floquet multipliers of neighbouring
//! orbits: period doubling (a real multiplier through −1) and Neimark–Sacker (a complex pair
//! through the unit circle), with a warning where the multipliers are too inaccurate to decide.

use serde::Serialize;

use super::continuation::BranchPoint;

/// A bifurcation of cycles between two neighbouring orbits of a branch.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CycleEvent {
    /// The speed where `|μ| − 1` of the crossing multiplier is zero, interpolated linearly in
    /// the arclength index between the two orbits.
    pub speed: f64,
    /// The amplitude there, interpolated likewise.
    pub amplitude: f64,
    /// The crossing multiplier `[re, im]` on the orbit after the crossing.
    pub multiplier: [f64; 2],
    /// The indices of the two orbits in the branch.
    pub between: [usize; 2],
}

/// The bifurcations of cycles found along a branch.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct CycleEvents {
    /// Period doublings: a real negative multiplier crosses −1.
    pub period_doublings: Vec<CycleEvent>,
    /// Neimark–Sacker (torus) bifurcations: a complex pair crosses the unit circle.
    pub neimark_sacker: Vec<CycleEvent>,
    /// `None`, or how many neighbour pairs could not be decided because a multiplier of the
    /// kind lies within the multipliers' accuracy of the unit circle.
    pub multiplier_warning: Option<String>,
}

/// The multipliers of one orbit outside the unit circle, by kind: `(real negative, complex
/// pairs)`, counting only those farther than `tol` from the circle, and whether a multiplier of
/// either kind lies within `tol` of it (undecided). A multiplier is real when
/// `|Im μ| ≤ tol`. `trivial` (the multiplier closest to 1) is skipped.
fn outside(mu: &[[f64; 2]], trivial: usize, tol: f64) -> (usize, usize, bool) {
    let (mut neg, mut pairs, mut near) = (0, 0, false);
    for (i, m) in mu.iter().enumerate() {
        if i == trivial {
            continue;
        }
        let r = m[0].hypot(m[1]);
        let real = m[1].abs() <= tol;
        if real && m[0] > 0.0 {
            continue;
        }
        if (r - 1.0).abs() <= tol {
            near = true;
        } else if r > 1.0 {
            if real {
                neg += 1;
            } else if m[1] > 0.0 {
                pairs += 1;
            }
        }
    }
    (neg, pairs, near)
}

/// The index of the multiplier closest to 1.
fn trivial_index(mu: &[[f64; 2]]) -> usize {
    (0..mu.len())
        .min_by(|&i, &j| {
            let d = |m: [f64; 2]| (m[0] - 1.0).hypot(m[1]);
            d(mu[i]).total_cmp(&d(mu[j]))
        })
        .unwrap_or(0)
}

/// The period doublings and Neimark–Sacker bifurcations along `branch`, each orbit's
/// multipliers known to `tolerance[k]` (its [`super::Floquet::tolerance`]).
///
/// Between orbits `k` and `k + 1` the number of real negative multipliers outside the unit
/// circle changes at a period doubling, the number of complex pairs outside at a
/// Neimark–Sacker bifurcation; a change is reported only when neither orbit has a multiplier of
/// those kinds within its tolerance of the circle, otherwise the pair counts as undecided in
/// the warning. Where a change is found, the multiplier that crossed is the one of that kind
/// whose modulus is closest to 1 on each side, and the crossing is placed where `|μ| − 1`
/// interpolates to zero.
pub fn cycle_events(branch: &[BranchPoint], tolerance: &[f64]) -> CycleEvents {
    let mut ev = CycleEvents::default();
    let mut undecided = 0;
    let info: Vec<(usize, usize, bool)> = branch
        .iter()
        .zip(tolerance)
        .map(|(b, &tol)| outside(&b.floquet, trivial_index(&b.floquet), tol))
        .collect();
    for k in 1..info.len() {
        let ((n0, p0, near0), (n1, p1, near1)) = (info[k - 1], info[k]);
        if near0 || near1 {
            // A multiplier on the circle to within its accuracy may have crossed (or be about
            // to) without the counts showing it: not decidable.
            undecided += 1;
            continue;
        }
        let (a, b) = (&branch[k - 1], &branch[k]);
        let tol = tolerance[k - 1].max(tolerance[k]);
        if n0 != n1 {
            let real_negative = |m: [f64; 2]| m[1].abs() <= tol && m[0] < 0.0;
            ev.period_doublings.push(locate(a, b, k, real_negative));
        }
        if p0 != p1 {
            ev.neimark_sacker
                .push(locate(a, b, k, |m: [f64; 2]| m[1].abs() > tol));
        }
    }
    ev.multiplier_warning = (undecided > 0).then(|| {
        format!(
            "{undecided} neighbour pair(s) of orbits undecided for period doubling or Neimark–Sacker: a negative or complex multiplier lies within the multipliers' accuracy of the unit circle"
        )
    });
    ev
}

/// The crossing between orbits `a` (index `k − 1`) and `b` (index `k`) of the multiplier of
/// the kind `of_kind`, the one nearest the unit circle on each side.
fn locate(
    a: &BranchPoint,
    b: &BranchPoint,
    k: usize,
    of_kind: impl Fn([f64; 2]) -> bool,
) -> CycleEvent {
    let nearest = |bp: &BranchPoint| {
        let t = trivial_index(&bp.floquet);
        bp.floquet
            .iter()
            .enumerate()
            .filter(|(i, m)| *i != t && of_kind(**m))
            .map(|(_, m)| *m)
            .min_by(|x, y| {
                (x[0].hypot(x[1]) - 1.0)
                    .abs()
                    .total_cmp(&(y[0].hypot(y[1]) - 1.0).abs())
            })
            .unwrap_or([f64::NAN, f64::NAN])
    };
    let (ma, mb) = (nearest(a), nearest(b));
    let (ra, rb) = (ma[0].hypot(ma[1]) - 1.0, mb[0].hypot(mb[1]) - 1.0);
    let t = if (ra - rb).abs() > 0.0 && (ra * rb) <= 0.0 {
        ra / (ra - rb)
    } else {
        0.5
    };
    CycleEvent {
        speed: a.speed + t * (b.speed - a.speed),
        amplitude: a.amplitude + t * (b.amplitude - a.amplitude),
        multiplier: mb,
        between: [k - 1, k],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A branch point at speed `v` with the trivial multiplier 1 and `others`.
    fn point(v: f64, others: &[[f64; 2]]) -> BranchPoint {
        let mut floquet = vec![[1.0, 0.0]];
        floquet.extend_from_slice(others);
        BranchPoint {
            speed: v,
            amplitude: v / 10.0,
            period: 1.0,
            stable: None,
            floquet,
        }
    }

    #[test]
    fn a_real_multiplier_through_minus_one_is_a_period_doubling_where_it_crosses() {
        // μ(v) = −(0.8 + 0.1 v) crosses −1 at v = 2; a stable real positive one beside it.
        // (An orbit at v = 2 itself, |μ| = 1, would be undecided: the grid skips it.)
        let branch: Vec<BranchPoint> = [0.0, 1.5, 2.5, 3.0]
            .iter()
            .map(|&v| point(v, &[[-(0.8 + 0.1 * v), 0.0], [0.3, 0.0]]))
            .collect();
        let ev = cycle_events(&branch, &[1e-10; 4]);
        assert_eq!(ev.period_doublings.len(), 1, "{ev:?}");
        let pd = &ev.period_doublings[0];
        assert_eq!(pd.between, [1, 2]);
        assert!((pd.speed - 2.0).abs() < 1e-12, "{}", pd.speed);
        assert!(ev.neimark_sacker.is_empty());
    }

    #[test]
    fn a_complex_pair_through_the_unit_circle_is_a_neimark_sacker_point() {
        // r(v) = 0.9 + 0.05 v crosses 1 at v = 2, at the angle 1 rad.
        let pair = |v: f64| {
            let r = 0.9 + 0.05 * v;
            [
                [r * 1f64.cos(), r * 1f64.sin()],
                [r * 1f64.cos(), -r * 1f64.sin()],
            ]
        };
        let branch: Vec<BranchPoint> = [0.0, 1.0, 3.0, 4.0]
            .iter()
            .map(|&v| point(v, &pair(v)))
            .collect();
        let ev = cycle_events(&branch, &[1e-10; 4]);
        assert!(ev.period_doublings.is_empty());
        assert_eq!(ev.neimark_sacker.len(), 1);
        assert!((ev.neimark_sacker[0].speed - 2.0).abs() < 1e-12);
    }

    #[test]
    fn multipliers_within_their_accuracy_of_the_circle_are_a_warning_not_an_event() {
        // |μ| = 1 ± 1e-6 with a tolerance of 1e-5: the side is noise.
        let branch = vec![
            point(0.0, &[[-(1.0 - 1e-6), 0.0]]),
            point(1.0, &[[-(1.0 + 1e-6), 0.0]]),
        ];
        let ev = cycle_events(&branch, &[1e-5; 2]);
        assert!(ev.period_doublings.is_empty());
        assert!(ev.multiplier_warning.is_some());
        // The same crossing with accurate multipliers is an event.
        let ev = cycle_events(&branch, &[1e-9; 2]);
        assert_eq!(ev.period_doublings.len(), 1);
    }

    #[test]
    fn a_real_positive_multiplier_through_one_is_neither() {
        // A fold of cycles: a real multiplier through +1 is not a period doubling.
        let branch = vec![point(0.0, &[[0.9, 0.0]]), point(1.0, &[[1.1, 0.0]])];
        let ev = cycle_events(&branch, &[1e-10; 2]);
        assert!(ev.period_doublings.is_empty() && ev.neimark_sacker.is_empty());
    }
}
