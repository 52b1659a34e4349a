//! Evaluation following mir_eval's definitions (checked against mir_eval 0.8.2 itself by
//! `scripts/analysis/check_scorer.py`; see docs/analysis.md):
//!
//! * onset F-measure: events matched one-to-one within +-50 ms (`mir_eval.onset.f_measure`);
//! * beat F-measure: the same matching at +-70 ms after discarding beats before 5 s in both
//!   lists (`mir_eval.beat.trim_beats`, `mir_eval.beat.f_measure`);
//! * CMLc / CMLt: `mir_eval.beat.continuity` on the annotated metrical level (phase and
//!   period tolerance 0.175), after the same trimming.
//!
//! mir_eval matches with a maximum bipartite matching; for points on a line with a symmetric
//! window, matching greedily in time order gives a maximum matching too, which is what
//! [`match_events`] does.

/// Precision, recall and F-measure.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Prf {
    pub precision: f64,
    pub recall: f64,
    pub f_measure: f64,
}

/// Number of one-to-one matches between sorted `reference` and `estimate` within `window`
/// seconds (inclusive, as mir_eval's `<=`).
pub fn match_events(reference: &[f64], estimate: &[f64], window: f64) -> usize {
    let (mut i, mut j, mut n) = (0, 0, 0);
    while i < reference.len() && j < estimate.len() {
        let d = estimate[j] - reference[i];
        if d.abs() <= window {
            n += 1;
            i += 1;
            j += 1;
        } else if d < 0.0 {
            j += 1;
        } else {
            i += 1;
        }
    }
    n
}

fn sorted(v: &[f64]) -> Vec<f64> {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    s.sort_by(|a, b| a.total_cmp(b));
    s
}

/// Precision/recall/F with mir_eval's conventions (0 when either list is empty).
pub fn prf(reference: &[f64], estimate: &[f64], window: f64) -> Prf {
    let (r, e) = (sorted(reference), sorted(estimate));
    if r.is_empty() || e.is_empty() {
        return Prf::default();
    }
    let m = match_events(&r, &e, window) as f64;
    let precision = m / e.len() as f64;
    let recall = m / r.len() as f64;
    let f_measure = if precision + recall == 0.0 { 0.0 } else { 2.0 * precision * recall / (precision + recall) };
    Prf { precision, recall, f_measure }
}

/// `mir_eval.onset.f_measure` with its default 50 ms window.
pub fn onset_f(reference: &[f64], estimate: &[f64]) -> Prf {
    prf(reference, estimate, 0.05)
}

/// `mir_eval.beat.trim_beats`: drops beats before `min_time` (5 s by default).
pub fn trim_beats(beats: &[f64], min_time: f64) -> Vec<f64> {
    sorted(beats).into_iter().filter(|b| *b >= min_time).collect()
}

/// `mir_eval.beat.f_measure` after trimming both lists at 5 s (70 ms window).
pub fn beat_f(reference: &[f64], estimate: &[f64]) -> f64 {
    prf(&trim_beats(reference, 5.0), &trim_beats(estimate, 5.0), 0.07).f_measure
}

/// Continuity scores on the annotated metrical level: (CMLc, CMLt).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Continuity {
    /// Correct metrical level: longest continuous run / all correct, over the beats.
    pub cml_c: f64,
    pub cml_t: f64,
    /// Allowed metrical levels: the best of the reference, its off-beat, double and both
    /// half-tempo versions (a tracker on the "and" or at twice the tempo still scores).
    pub aml_c: f64,
    pub aml_t: f64,
}

/// `mir_eval.beat.continuity` (CMLc, CMLt, AMLc, AMLt) after trimming at 5 s.
pub fn continuity(reference: &[f64], estimate: &[f64]) -> Continuity {
    let r = trim_beats(reference, 5.0);
    let e = trim_beats(estimate, 5.0);
    let base = continuity_untrimmed(&r, &e, 0.175, 0.175);
    let (mut aml_c, mut aml_t) = (base.cml_c, base.cml_t);
    for v in reference_variations(&r) {
        let c = continuity_untrimmed(&v, &e, 0.175, 0.175);
        aml_c = aml_c.max(c.cml_c);
        aml_t = aml_t.max(c.cml_t);
    }
    Continuity { aml_c, aml_t, ..base }
}

/// mir_eval's metrical variations of a reference: off-beat, double tempo, half tempo on the
/// odd and on the even beats (the original is scored separately).
fn reference_variations(r: &[f64]) -> Vec<Vec<f64>> {
    if r.len() < 2 {
        return Vec::new();
    }
    // double: the reference with the midpoint of every interval inserted
    let mut double = Vec::with_capacity(2 * r.len());
    for w in r.windows(2) {
        double.push(w[0]);
        double.push(0.5 * (w[0] + w[1]));
    }
    double.push(r[r.len() - 1]);
    let off_beat: Vec<f64> = double.iter().skip(1).step_by(2).copied().collect();
    let half_odd: Vec<f64> = r.iter().step_by(2).copied().collect();
    let half_even: Vec<f64> = r.iter().skip(1).step_by(2).copied().collect();
    vec![off_beat, double, half_odd, half_even]
}

/// The continuity algorithm on already-trimmed, sorted lists.
pub fn continuity_untrimmed(r: &[f64], e: &[f64], phase_tol: f64, period_tol: f64) -> Continuity {
    // mir_eval needs at least two beats in each list to form intervals.
    if r.len() < 2 || e.len() < 2 {
        return Continuity::default();
    }
    let n = r.len().max(e.len());
    let mut used = vec![false; r.len()];
    let mut success = vec![false; e.len()];
    for m in 0..e.len() {
        let (nearest, min_diff) = r
            .iter()
            .enumerate()
            .map(|(i, x)| (i, (e[m] - x).abs()))
            .fold((0, f64::INFINITY), |b, c| if c.1 < b.1 { c } else { b });
        if used[nearest] {
            continue;
        }
        let (ref_interval, est_interval) = if m == 0 || nearest == 0 {
            let ri = if nearest + 1 < r.len() { r[nearest + 1] - r[nearest] } else { r[nearest] - r[nearest - 1] };
            let ei = if m + 1 < e.len() { e[m + 1] - e[m] } else { e[m] - e[m - 1] };
            (ri, ei)
        } else {
            (r[nearest] - r[nearest - 1], e[m] - e[m - 1])
        };
        let (phase, period) = if ref_interval == 0.0 {
            (if min_diff == 0.0 { 1.0 } else { f64::INFINITY }, if est_interval == 0.0 { 0.0 } else { f64::INFINITY })
        } else {
            ((min_diff / ref_interval).abs(), (1.0 - est_interval / ref_interval).abs())
        };
        if phase < phase_tol && period < period_tol {
            used[nearest] = true;
            success[m] = true;
        }
    }
    let mut longest = 0usize;
    let mut run = 0usize;
    for &s in &success {
        if s {
            run += 1;
            longest = longest.max(run);
        } else {
            run = 0;
        }
    }
    let total = success.iter().filter(|s| **s).count();
    Continuity { cml_c: longest as f64 / n as f64, cml_t: total as f64 / n as f64, ..Default::default() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matching_is_one_to_one_and_window_inclusive() {
        // Two estimates near one reference: only one may match.
        assert_eq!(match_events(&[1.0], &[0.98, 1.01], 0.05), 1);
        assert_eq!(match_events(&[1.0, 2.0], &[1.04, 2.0601], 0.05), 1);
        let p = prf(&[1.0, 2.0, 3.0, 4.0], &[1.01, 2.2, 3.0], 0.05);
        assert!((p.precision - 2.0 / 3.0).abs() < 1e-12 && (p.recall - 0.5).abs() < 1e-12);
    }

    #[test]
    fn greedy_matching_finds_the_maximum_where_naive_nearest_would_not() {
        // r = [1.00, 1.08], e = [1.04, 1.12] at 50 ms: the maximum matching pairs both.
        assert_eq!(match_events(&[1.0, 1.08], &[1.04, 1.12], 0.05), 2);
    }

    #[test]
    fn perfect_and_offbeat_trackers_score_as_mir_eval_defines() {
        let r: Vec<f64> = (0..40).map(|i| i as f64 * 0.5).collect();
        assert_eq!(beat_f(&r, &r), 1.0);
        let c = continuity(&r, &r);
        assert_eq!((c.cml_c, c.cml_t), (1.0, 1.0));
        let off: Vec<f64> = r.iter().map(|b| b + 0.25).collect();
        assert_eq!(beat_f(&r, &off), 0.0);
        assert_eq!(continuity(&r, &off).cml_t, 0.0);
    }
}
