//! Fitting the energy and valence calibrations (`raybeat_core::mood::affect`): a
//! one-dimensional logistic regression of a class indicator on the raw score, on the
//! training rows of features.csv only. Energy: angry (1) against sad (0), the pair the
//! energy axis must split (happy lies on the other side of the valence boundary at any
//! energy). Valence: happy (1) against sad and angry (0).

use super::corpus::Table;
use raybeat_core::mood::affect::Calibration;
use raybeat_core::{Error, Result};

/// Maximum-likelihood `sigmoid(scale * (x - center))` for labelled points (targets smoothed,
/// see the module notes), by Newton's method on (a, b) of `sigmoid(a x + b)` with a tiny
/// ridge. Deterministic.
/// Smoothed targets: `LABEL_SMOOTHING` for the negative class, `1 - LABEL_SMOOTHING` for the positive.
pub const LABEL_SMOOTHING: f64 = 0.05;

pub fn fit(points: &[(f32, bool)]) -> Calibration {
    let (mut a, mut b) = (1.0f64, 0.0f64);
    let ridge = 1e-3;
    for _ in 0..100 {
        let (mut ga, mut gb, mut haa, mut hab, mut hbb) = (ridge * a, 0.0, ridge, 0.0, 1e-9);
        for &(x, y) in points {
            let x = x as f64;
            let p = 1.0 / (1.0 + (-(a * x + b)).exp());
            let r = p - if y { 1.0 - LABEL_SMOOTHING } else { LABEL_SMOOTHING };
            let w = (p * (1.0 - p)).max(1e-12);
            ga += r * x;
            gb += r;
            haa += w * x * x;
            hab += w * x;
            hbb += w;
        }
        let det = haa * hbb - hab * hab;
        if det.abs() < 1e-18 {
            break;
        }
        let (da, db) = ((hbb * ga - hab * gb) / det, (haa * gb - hab * ga) / det);
        a -= da;
        b -= db;
        if da.abs() < 1e-10 && db.abs() < 1e-10 {
            break;
        }
    }
    Calibration { scale: a as f32, center: (-b / a) as f32 }
}

/// (energy, valence) calibrations fitted on the training rows of features.csv text.
pub fn fit_table(text: &str, what: &str) -> Result<(Calibration, Calibration)> {
    let t = Table::parse(text, what)?;
    let [split, label, er, vr] = ["split", "label", "energy_raw", "valence_raw"].map(|c| t.column(c));
    let (split, label, er, vr) = (split?, label?, er?, vr?);
    let (mut energy, mut valence) = (Vec::new(), Vec::new());
    for (line, row) in &t.rows {
        if t.field(row, *line, split)? != "train" {
            continue;
        }
        let l = t.field(row, *line, label)?;
        let (e, v) = (t.number(row, *line, er)?, t.number(row, *line, vr)?);
        if l != "happy" {
            energy.push((e, l == "angry"));
        }
        valence.push((v, l == "happy"));
    }
    if energy.is_empty() || valence.is_empty() {
        return Err(Error::bad_input(what, "no training rows to calibrate on"));
    }
    Ok((fit(&energy), fit(&valence)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overlapping_classes_give_the_crossing_point_as_center() {
        // Class 1 around 0.7, class 0 around 0.3, overlapping: the centre is the midpoint.
        let mut pts = Vec::new();
        for i in 0..200 {
            let d = (i as f32 / 200.0 - 0.5) * 0.6;
            pts.push((0.7 + d, true));
            pts.push((0.3 + d, false));
        }
        let c = fit(&pts);
        assert!((c.center - 0.5).abs() < 5e-3, "{c:?}"); // the sample is not quite symmetric
        assert!(c.scale > 0.0 && c.scale.is_finite());
        assert!(c.apply(0.8) > 0.5 && c.apply(0.2) < 0.5);
    }
}
