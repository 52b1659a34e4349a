//! Evaluation on the committed features: models trained on the training pieces, scored on
//! the held-out pieces; key detection scored by MIREX weights. `raybeat mood eval` prints
//! the markdown tables that docs/mood.md quotes.

use super::baselines::{Logistic, NearestCentroid};
use super::corpus::Table;
use super::dataset::{parse_csv, test_rows, training_rows};
use super::key_score::mirex_score;
use raybeat_core::mood::key::Key;
use raybeat_core::mood::mlp::{argmax, Mlp, TrainConfig, CLASSES};
use raybeat_core::{Error, Result};
use std::fmt::Write;

#[derive(Debug, Clone, PartialEq)]
pub struct ModelScore {
    pub name: &'static str,
    pub parameters: usize,
    pub train_accuracy: f32,
    pub test_accuracy: f32,
    pub test_correct: usize,
}

#[derive(Debug, Clone, PartialEq)]
pub struct KeyScore {
    pub renderings: usize,
    pub mirex: f32,
    /// Counts of correct, fifth, relative, parallel, other.
    pub counts: [usize; 5],
}

#[derive(Debug, Clone)]
pub struct Report {
    pub train_rows: usize,
    pub test_rows: usize,
    pub train_pieces: usize,
    pub test_pieces: usize,
    pub models: Vec<ModelScore>,
    /// MLP confusion on the test rows: `confusion[truth][predicted]`.
    pub confusion: [[usize; 3]; 3],
    pub key_test: KeyScore,
    pub key_all: KeyScore,
}

fn accuracy(data: &[([f32; 2], usize)], predict: impl Fn([f32; 2]) -> usize) -> (f32, usize) {
    let correct = data.iter().filter(|(x, y)| predict(*x) == *y).count();
    (correct as f32 / data.len().max(1) as f32, correct)
}

fn key_score(pairs: &[(Key, Key)]) -> KeyScore {
    let mut counts = [0usize; 5];
    let mut total = 0.0;
    for (est, truth) in pairs {
        let s = mirex_score(*est, *truth);
        total += s;
        let slot = match s {
            1.0 => 0,
            0.5 => 1,
            0.3 => 2,
            0.2 => 3,
            _ => 4,
        };
        counts[slot] += 1;
    }
    KeyScore { renderings: pairs.len(), mirex: total / pairs.len().max(1) as f32, counts }
}

/// Evaluate features.csv text.
pub fn evaluate(text: &str, what: &str, cfg: &TrainConfig) -> Result<Report> {
    let samples = parse_csv(text, what)?;
    let to_xy = |v: Vec<super::dataset::Sample>| v.into_iter().map(|s| (s.x, s.class.index())).collect::<Vec<_>>();
    let train = to_xy(training_rows(&samples));
    let test = to_xy(test_rows(&samples));
    if test.is_empty() {
        return Err(Error::bad_input(what, "no rows with split=test to evaluate on"));
    }
    let mlp = Mlp::train(&train, cfg);
    let nc = NearestCentroid::fit(&train);
    let lr = Logistic::fit(&train, 3000, 2.0);
    let mut models = Vec::new();
    let mut score = |name, parameters, f: &dyn Fn([f32; 2]) -> usize| {
        let (train_accuracy, _) = accuracy(&train, f);
        let (test_accuracy, test_correct) = accuracy(&test, f);
        models.push(ModelScore { name, parameters, train_accuracy, test_accuracy, test_correct });
    };
    score("nearest centroid", NearestCentroid::PARAMETERS, &|x| nc.predict(x));
    score("logistic regression", Logistic::PARAMETERS, &|x| lr.predict(x));
    score("MLP 2-10-3 (ReLU)", Mlp::PARAMETERS, &|x| argmax(&mlp.probs(x)));
    let mut confusion = [[0usize; 3]; 3];
    for (x, y) in &test {
        confusion[*y][argmax(&mlp.probs(*x))] += 1;
    }

    let t = Table::parse(text, what)?;
    let [piece, split, kref, known, kest] = ["piece", "split", "key_ref", "key_known", "key_est"].map(|c| t.column(c));
    let (piece, split, kref, known, kest) = (piece?, split?, kref?, known?, kest?);
    let mut pieces = (std::collections::BTreeSet::new(), std::collections::BTreeSet::new());
    let (mut key_test, mut key_all) = (Vec::new(), Vec::new());
    for (line, row) in &t.rows {
        let is_test = t.field(row, *line, split)? == "test";
        let p = t.field(row, *line, piece)?.to_string();
        if is_test { pieces.1.insert(p) } else { pieces.0.insert(p) };
        if t.field(row, *line, known)? != "1" {
            continue;
        }
        let truth = Key::parse(t.field(row, *line, kref)?).ok_or_else(|| Error::bad_input(what, format!("line {line}: bad key_ref")))?;
        // An undetected key ("unknown") scores 0, as a key a tritone away does.
        match Key::parse(t.field(row, *line, kest)?) {
            Some(est) => {
                key_all.push((est, truth));
                if is_test {
                    key_test.push((est, truth));
                }
            }
            None => {
                let far = Key { tonic: (truth.tonic + 6) % 12, mode: truth.mode };
                key_all.push((far, truth));
                if is_test {
                    key_test.push((far, truth));
                }
            }
        }
    }
    Ok(Report {
        train_rows: train.len(),
        test_rows: test.len(),
        train_pieces: pieces.0.len(),
        test_pieces: pieces.1.len(),
        models,
        confusion,
        key_test: key_score(&key_test),
        key_all: key_score(&key_all),
    })
}

impl Report {
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "Rows: {} train ({} pieces), {} test ({} held-out pieces).\n", self.train_rows, self.train_pieces, self.test_rows, self.test_pieces);
        let _ = writeln!(s, "| model | parameters | train accuracy | held-out accuracy |");
        let _ = writeln!(s, "|---|---:|---:|---:|");
        for m in &self.models {
            let _ = writeln!(s, "| {} | {} | {:.1}% | {:.1}% ({}/{}) |", m.name, m.parameters, 100.0 * m.train_accuracy, 100.0 * m.test_accuracy, m.test_correct, self.test_rows);
        }
        let _ = writeln!(s, "\nMLP confusion on held-out renderings (rows: label, columns: predicted):\n");
        let _ = writeln!(s, "| label | happy | sad | angry |");
        let _ = writeln!(s, "|---|---:|---:|---:|");
        for (i, c) in CLASSES.iter().enumerate() {
            let r = self.confusion[i];
            let _ = writeln!(s, "| {} | {} | {} | {} |", c.name(), r[0], r[1], r[2]);
        }
        let _ = writeln!(s, "\nKey detection (chorales, score key; MIREX weights 1 / 0.5 / 0.3 / 0.2):\n");
        let _ = writeln!(s, "| renderings | n | MIREX score | correct | fifth | relative | parallel | other |");
        let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|---:|");
        for (name, k) in [("held-out pieces", &self.key_test), ("all pieces", &self.key_all)] {
            let c = k.counts;
            let _ = writeln!(s, "| {name} | {} | {:.3} | {} | {} | {} | {} | {} |", k.renderings, k.mirex, c[0], c[1], c[2], c[3], c[4]);
        }
        s
    }
}
