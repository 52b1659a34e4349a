//! raybeat's scorer against mir_eval 0.8.2 itself: tests/data/mir_eval_cases.json holds
//! synthetic cases (jitter/drops/extras, off-beat, double tempo, drift) with the values
//! mir_eval computed (regenerate: python3 scripts/analysis/check_scorer.py).

use raybeat_lab::score::{beat_f, continuity, onset_f};

#[test]
fn scorer_matches_mir_eval_on_recorded_cases() {
    let path = crate::support::repo("tests/data/mir_eval_cases.json");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let cases = v["cases"].as_array().unwrap();
    assert!(cases.len() >= 10);
    let f = |x: &serde_json::Value| x.as_array().unwrap().iter().map(|t| t.as_f64().unwrap()).collect::<Vec<f64>>();
    for (i, c) in cases.iter().enumerate() {
        let (r, e) = (f(&c["reference"]), f(&c["estimate"]));
        let want = |k: &str| c[k].as_f64().unwrap();
        let cont = continuity(&r, &e);
        let got = [onset_f(&r, &e).f_measure, beat_f(&r, &e), cont.cml_c, cont.cml_t, cont.aml_c, cont.aml_t];
        let exp = [want("onset_f"), want("beat_f"), want("cml_c"), want("cml_t"), want("aml_c"), want("aml_t")];
        for (k, (g, w)) in got.iter().zip(exp.iter()).enumerate() {
            assert!((g - w).abs() < 1e-9, "case {i} metric {k}: raybeat {g} mir_eval {w}");
        }
    }
}
