//! The 2-10-3 model: inference pinned against hand-computed weights, the versioned model
//! file, and the trainer's determinism and reproducibility of the shipped weights.

use raybeat_lab::mood::dataset::{read_csv, test_rows, training_rows};
use raybeat_core::mood::affect::{allowed, ENERGY_CALIBRATION, VALENCE_CALIBRATION};
use raybeat_core::mood::mlp::{argmax, Mlp, TrainConfig, CLASSES};
use raybeat_core::mood::model::{ModelFile, MODEL_VERSION};

/// Hidden units 0..2 carry energy, valence and (0.5 - energy); logits are
/// happy = 0.1 + 2 h1, sad = h2, angry = -0.2 + 3 h0.
const KNOWN: &str = r#"{
  "format": "raybeat-mood-mlp", "version": 2,
  "inputs": ["energy", "valence"], "classes": ["happy", "sad", "angry"],
  "train": {"config": {"seed": 0, "epochs": 0, "learning_rate": 0.0}, "rows": 0, "data": "hand-made"},
  "weights": {
    "w1": [[1,0],[0,1],[-1,0],[0,0],[0,0],[0,0],[0,0],[0,0],[0,0],[0,0]],
    "b1": [0,0,0.5,0,0,0,0,0,0,0],
    "w2": [[0,2,0,0,0,0,0,0,0,0],[0,0,1,0,0,0,0,0,0,0],[3,0,0,0,0,0,0,0,0,0]],
    "b2": [0.1,0,-0.2]
  }
}"#;

fn features_csv() -> std::path::PathBuf {
    crate::support::repo("data/mood/features.csv")
}

#[test]
fn inference_matches_hand_computed_probabilities_for_known_weights() {
    let m = ModelFile::parse(KNOWN, "known").unwrap().weights;
    // x = (0.8, 0.3): h = (0.8, 0.3, 0) -> logits (0.7, 0, 2.2); the ReLU zeroes h2.
    let p = m.probs([0.8, 0.3]);
    for (a, b) in p.iter().zip([0.1672723, 0.083065, 0.7496627]) {
        assert!((a - b).abs() < 1e-6, "{p:?}");
    }
    // x = (0.2, 0.9): h = (0.2, 0.9, 0.3) -> logits (1.9, 0.3, 0.4).
    let p = m.probs([0.2, 0.9]);
    for (a, b) in p.iter().zip([0.7017412, 0.1416791, 0.1565796]) {
        assert!((a - b).abs() < 1e-6, "{p:?}");
    }
    for (a, b) in m.logits([0.8, 0.3]).iter().zip([0.7, 0.0, 2.2]) {
        assert!((a - b).abs() < 1e-6);
    }
}

#[test]
fn a_model_file_of_another_version_is_rejected_with_a_clear_error() {
    let wrong = KNOWN.replace("\"version\": 2", "\"version\": 1");
    let e = ModelFile::parse(&wrong, "old.json").unwrap_err();
    assert!(e.is_bad_input());
    let msg = e.to_string();
    assert!(msg.contains("old.json") && msg.contains("version 1") && msg.contains(&format!("version {MODEL_VERSION}")), "{msg}");
    let e = ModelFile::parse(&KNOWN.replace("\"version\": 2,", ""), "x").unwrap_err();
    assert!(e.to_string().contains("no version"), "{e}");
    let e = ModelFile::parse(&KNOWN.replace("raybeat-mood-mlp", "something-else"), "x").unwrap_err();
    assert!(e.to_string().contains("not a raybeat mood model"), "{e}");
    assert!(ModelFile::parse("{", "x").unwrap_err().to_string().contains("not JSON"));
}

/// Regression for the FPGA source: its ARM side ordered the moods differently from the
/// Python side, so moods arrived swapped. The order is in the file and checked.
#[test]
fn a_model_file_with_another_class_order_is_rejected() {
    let swapped = KNOWN.replace(r#"["happy", "sad", "angry"]"#, r#"["happy", "angry", "sad"]"#);
    let e = ModelFile::parse(&swapped, "x").unwrap_err();
    assert!(e.to_string().contains("class order"), "{e}");
}

#[test]
fn a_model_file_with_a_missing_weight_row_is_rejected() {
    let short = KNOWN.replace("[0,0],[0,0]]", "[0,0]]");
    assert!(ModelFile::parse(&short, "x").unwrap_err().is_bad_input());
}

#[test]
fn a_saved_model_loads_back_identically() {
    let m = ModelFile::parse(KNOWN, "known").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.json");
    m.save(&path).unwrap();
    assert_eq!(ModelFile::load(&path).unwrap(), m);
}

fn committed_training_data() -> (Vec<([f32; 2], usize)>, Vec<([f32; 2], usize)>) {
    let rows = read_csv(&features_csv()).unwrap();
    let xy = |v: Vec<raybeat_lab::mood::dataset::Sample>| v.iter().map(|s| (s.x, s.class.index())).collect::<Vec<_>>();
    (xy(training_rows(&rows)), xy(test_rows(&rows)))
}

#[test]
fn the_trainer_is_deterministic_for_a_seed_and_depends_on_it() {
    let (train, _) = committed_training_data();
    let cfg = TrainConfig { epochs: 20, ..TrainConfig::default() };
    let a = Mlp::train(&train, &cfg);
    let b = Mlp::train(&train, &cfg);
    assert_eq!(a, b, "same data and seed must give bit-identical weights");
    let c = Mlp::train(&train, &TrainConfig { seed: cfg.seed + 1, ..cfg });
    assert_ne!(a, c);
    assert!(a.all_finite());
}

#[test]
fn training_lowers_the_cross_entropy_of_the_logits() {
    let (train, _) = committed_training_data();
    let cfg = TrainConfig::default();
    let before = Mlp::init(cfg.seed).loss(&train);
    let after = Mlp::train(&train, &cfg).loss(&train);
    assert!(after < 0.5 * before, "loss {before} -> {after}");
}

/// The shipped weights are exactly what `raybeat mood train data/mood/features.csv` makes
/// with the recorded settings: nobody edited them by hand.
#[test]
fn the_shipped_model_is_reproduced_by_training_on_the_committed_csv() {
    let shipped = ModelFile::shipped();
    let (train, test) = committed_training_data();
    assert_eq!(shipped.train.rows, train.len());
    let again = Mlp::train(&train, &shipped.train.config);
    assert_eq!(again, shipped.weights);
    // And it is as good on the held-out pieces as docs/mood.md says (>= 90%).
    let correct = test.iter().filter(|(x, y)| argmax(&shipped.weights.probs(*x)) == *y).count();
    let acc = correct as f32 / test.len() as f32;
    assert!(acc >= 0.90, "held-out accuracy {acc}");
}

/// The shipped model follows the circumplex (issue 19): over a 101 x 101 grid of (energy,
/// valence), its class is never one the rule forbids: valence above 0.55 is happy, below
/// 0.45 it is angry above energy 0.55 and sad below 0.45, and energy below 0.45 is never
/// angry. (The previous model called energy 0.58, valence 0.87 angry.)
#[test]
fn the_shipped_model_follows_the_quadrant_rule_over_a_grid() {
    let m = ModelFile::shipped().weights;
    let mut broken = Vec::new();
    for i in 0..=100 {
        for j in 0..=100 {
            let (e, v) = (i as f32 / 100.0, j as f32 / 100.0);
            let class = CLASSES[argmax(&m.probs([e, v]))];
            if !allowed(e, v, class) {
                broken.push(format!("({e:.2}, {v:.2}) -> {}", class.name()));
            }
        }
    }
    assert!(broken.is_empty(), "{} grid points break the rule: {:?}", broken.len(), &broken[..broken.len().min(20)]);
    assert_eq!(CLASSES[argmax(&m.probs([0.58, 0.87]))].name(), "happy");
}

/// The calibration constants in affect.rs are what fitting the committed CSV's training rows
/// gives (`raybeat mood calibrate data/mood/features.csv`), and the CSV's energy and valence
/// columns are those constants applied to its raw columns: nobody tuned them by hand or on
/// the held-out pieces.
#[test]
fn the_calibration_is_refitted_from_the_committed_training_rows() {
    let text = std::fs::read_to_string(features_csv()).unwrap();
    let (e, v) = raybeat_lab::mood::calibrate::fit_table(&text, "features.csv").unwrap();
    for (fitted, shipped, name) in [(e, ENERGY_CALIBRATION, "energy"), (v, VALENCE_CALIBRATION, "valence")] {
        assert!((fitted.scale - shipped.scale).abs() < 0.01 * shipped.scale.abs() + 1e-3, "{name} scale: fitted {fitted:?}, shipped {shipped:?}");
        assert!((fitted.center - shipped.center).abs() < 1e-3, "{name} center: fitted {fitted:?}, shipped {shipped:?}");
    }
    let t = raybeat_lab::mood::corpus::Table::parse(&text, "features.csv").unwrap();
    let col = |n: &str| t.column(n).unwrap();
    let (ce, cv, cer, cvr) = (col("energy"), col("valence"), col("energy_raw"), col("valence_raw"));
    for (line, row) in &t.rows {
        let n = |c| t.number(row, *line, c).unwrap();
        assert!((ENERGY_CALIBRATION.apply(n(cer)) - n(ce)).abs() < 2e-4, "line {line}: energy column is not the calibrated raw energy");
        assert!((VALENCE_CALIBRATION.apply(n(cvr)) - n(cv)).abs() < 2e-4, "line {line}: valence column is not the calibrated raw valence");
    }
}
