//! Mode-curve grouping: the tracked modes of a speed sweep as labelled curves, the same
//! grouping, labels and colour indices in every chart of an analysis.

use std::collections::BTreeMap;

use crate::linear::{ModeSummary, SpeedPoint};

/// One tracked mode across a sweep: its summary at each speed (None where the slot is not a
/// mode there, e.g. two real eigenvalues that merged into a pair) and a legend label.
#[derive(Clone, Debug, PartialEq)]
pub struct ModeCurve {
    /// The legend label: the mode's most frequent label, numbered when several curves share it
    /// ("yaw 1", "yaw 2"), with " (real)" for a mode that is never oscillatory.
    pub label: String,
    /// Palette index, the same in every chart.
    pub color: usize,
    /// `(speed, summary)` at every speed of the sweep.
    pub points: Vec<(f64, Option<ModeSummary>)>,
}

impl ModeCurve {
    /// Whether the mode is a complex pair (`Im λ > 0`) at some speed.
    pub fn oscillatory(&self) -> bool {
        self.points
            .iter()
            .any(|(_, s)| s.as_ref().is_some_and(|s| s.im > 0.0))
    }

    /// `(speed, f(summary))` at every speed, NaN where the mode is absent or `f` gives none.
    pub fn values(&self, f: impl Fn(&ModeSummary) -> Option<f64>) -> Vec<(f64, f64)> {
        self.points
            .iter()
            .map(|(v, s)| (*v, s.as_ref().and_then(&f).unwrap_or(f64::NAN)))
            .collect()
    }
}

/// The most frequent label of a mode's summaries and their mean frequency [Hz].
fn label_and_frequency(points: &[(f64, Option<ModeSummary>)]) -> (String, f64) {
    let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
    let mut fsum = 0.0;
    let mut fnum = 0usize;
    for s in points.iter().filter_map(|(_, s)| s.as_ref()) {
        *counts.entry(s.label.as_ref()).or_default() += 1;
        fsum += s.frequency_hz;
        fnum += 1;
    }
    let label = counts
        .iter()
        .max_by_key(|(_, c)| **c)
        .map_or("mode", |(l, _)| l)
        .to_owned();
    let mean_f = if fnum > 0 { fsum / fnum as f64 } else { 0.0 };
    (label, mean_f)
}

/// Groups the modes by tracked id. Each curve is labelled by its most frequent label, numbered
/// by mean frequency when several modes share a label and a character ("yaw 1", "yaw 2"),
/// sorted by label and frequency; curve `i` gets palette colour `i`.
pub fn mode_curves(points: &[SpeedPoint]) -> Vec<ModeCurve> {
    let mut by_id: BTreeMap<usize, Vec<(f64, Option<ModeSummary>)>> = BTreeMap::new();
    for pt in points {
        for m in &pt.modes {
            by_id.entry(m.id).or_default();
        }
    }
    for pt in points {
        for (id, list) in by_id.iter_mut() {
            list.push((pt.speed, pt.modes.iter().find(|m| m.id == *id).cloned()));
        }
    }
    let mut curves: Vec<(String, f64, ModeCurve)> = by_id
        .into_values()
        .map(|points| {
            let (label, mean_f) = label_and_frequency(&points);
            let curve = ModeCurve {
                label: label.clone(),
                color: 0,
                points,
            };
            (label, mean_f, curve)
        })
        .collect();
    curves.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    // Number the modes sharing a label and a character (oscillatory or real) by frequency.
    let keys: Vec<(String, bool, f64)> = curves
        .iter()
        .map(|(l, f, c)| (l.clone(), c.oscillatory(), *f))
        .collect();
    curves
        .into_iter()
        .enumerate()
        .map(|(i, (label, f, mut curve))| {
            let osc = curve.oscillatory();
            let same = |l: &String, o: bool| *l == label && o == osc;
            if keys.iter().filter(|(l, o, _)| same(l, *o)).count() > 1 {
                let k = keys
                    .iter()
                    .filter(|(l, o, g)| same(l, *o) && *g < f)
                    .count()
                    + 1;
                curve.label = format!("{label} {k}");
            }
            if !osc {
                curve.label.push_str(" (real)");
            }
            curve.color = i;
            curve
        })
        .collect()
}
