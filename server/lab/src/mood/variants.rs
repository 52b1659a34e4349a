//! Method comparison on the TRAINING renderings only: tempo and key variants scored against
//! the rendered tempo and the score key, so the shipped methods are chosen without looking
//! at the held-out pieces. Rows with `split=test` are skipped before their audio is read.
//! `raybeat mood variants data/mood/renders.csv` prints the tables docs/notes/mood-tried.md quotes.

use super::corpus::{read_raw_s16_stereo, Table, RENDER_SAMPLE_RATE};
use super::autocorr_tempo::{tempo_with, TempoMethod};
use super::key_score::mirex_score;
use raybeat_core::mood::key::{estimate_key_by, Key, KeyMethod, Mode, Profiles};
use raybeat_core::mood::song::frames_of;
use raybeat_core::mood::window_tempo::{song_readings, window_tempo};
use raybeat_core::{Error, Result};
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

/// What the comparison needs of one training rendering.
pub struct Rendering {
    pub piece: String,
    pub label: String,
    pub bpm_ref: f32,
    /// The score key, for chorales (`key_known = 1`) only.
    pub key_ref: Option<Key>,
    pub flux: Vec<f32>,
    pub frame_rate: f32,
    /// Tempo the shipped features use: the Analyzer's beat tracker over the rendering.
    pub analyzer_bpm: f32,
    pub chromas: Vec<[f32; 12]>,
}

/// Load the training renderings listed in renders.csv (paths relative to `root`).
pub fn load_training(renders: &Path, root: &Path, mut progress: impl FnMut(usize, usize)) -> Result<Vec<Rendering>> {
    let t = Table::read(renders)?;
    let [file, piece, split, label, key, known, bpm] = ["file", "piece", "split", "label", "key", "key_known", "bpm"].map(|c| t.column(c));
    let (file, piece, split, label, key, known, bpm) = (file?, piece?, split?, label?, key?, known?, bpm?);
    let train: Vec<_> = t.rows.iter().filter(|(line, row)| t.field(row, *line, split).is_ok_and(|s| s == "train")).collect();
    let mut out = Vec::new();
    for (i, (line, row)) in train.iter().enumerate() {
        let get = |c| t.field(row, *line, c);
        let mono = read_raw_s16_stereo(&root.join(get(file)?))?;
        let (frames, frame_rate) = frames_of(&mono, RENDER_SAMPLE_RATE);
        let key_ref = if get(known)? == "1" {
            Some(Key::parse(get(key)?).ok_or_else(|| Error::bad_input(renders.display().to_string(), format!("line {line}: bad key")))?)
        } else {
            None
        };
        out.push(Rendering {
            piece: get(piece)?.to_string(),
            label: get(label)?.to_string(),
            bpm_ref: t.number(row, *line, bpm)?,
            key_ref,
            flux: frames.iter().map(|f| f.flux).collect(),
            frame_rate,
            analyzer_bpm: window_tempo(&song_readings(&mono, RENDER_SAMPLE_RATE)?.0).0,
            chromas: frames.iter().filter_map(|f| f.chroma).collect(),
        });
        progress(i + 1, train.len());
    }
    if out.is_empty() {
        return Err(Error::bad_input(renders.display().to_string(), "no rows with split=train"));
    }
    Ok(out)
}

/// The tempo variants compared, with the names the table prints.
pub fn tempo_variants() -> Vec<(&'static str, TempoMethod)> {
    let s = TempoMethod { smooth_s: 0.02, interpolate: true, ..TempoMethod::INTEGER_LAGS };
    vec![
        ("integer lags, 60-180 BPM, prior 120 BPM / 1 oct (before)", TempoMethod::INTEGER_LAGS),
        ("smooth 20 ms + parabola, 60-180, prior 120 / 1 oct", s),
        ("smooth 40 ms + parabola, 60-180, prior 120 / 1 oct", TempoMethod { smooth_s: 0.04, ..s }),
        ("smooth 20 ms + parabola, 40-200, prior 120 / 1 oct", TempoMethod { min_bpm: 40.0, max_bpm: 200.0, ..s }),
        ("smooth 20 ms + parabola, 40-200, prior 120 / 1.5 oct", TempoMethod { min_bpm: 40.0, max_bpm: 200.0, prior_octaves: 1.5, ..s }),
        ("smooth 20 ms + parabola, 40-200, prior 100 / 1 oct", TempoMethod { min_bpm: 40.0, max_bpm: 200.0, prior_bpm: 100.0, ..s }),
        ("smooth 20 ms + parabola + double lag, 60-180, prior 120 / 1 oct", TempoMethod { double_lag: true, ..s }),
        ("smooth 20 ms + parabola + double lag, 40-200, prior 120 / 1 oct", TempoMethod { min_bpm: 40.0, max_bpm: 200.0, double_lag: true, ..s }),
    ]
}

/// The key variants compared (the learned profiles are added by [`key_table`]).
pub fn key_variants() -> Vec<(&'static str, KeyMethod)> {
    let kk = KeyMethod::PLAIN_KK;
    let t = KeyMethod { profiles: Profiles::TEMPERLEY, ..kk };
    vec![
        ("Krumhansl-Kessler, plain sum (before)", kk),
        ("Krumhansl-Kessler, log-compressed", KeyMethod { log_compress: true, ..kk }),
        ("Krumhansl-Kessler, frames normalised", KeyMethod { frame_normalise: true, ..kk }),
        ("Temperley, plain sum", t),
        ("Temperley, log-compressed", KeyMethod { log_compress: true, ..t }),
        ("Temperley, frames normalised", KeyMethod { frame_normalise: true, ..t }),
    ]
}

fn within(a: f32, b: f32, tol: f32) -> bool {
    (a / b - 1.0).abs() <= tol
}

/// Tempo within 4% of the rendered tempo, and how many read at double or half tempo.
pub fn tempo_table(data: &[Rendering]) -> String {
    let mut s = String::new();
    let sad = data.iter().filter(|r| r.label == "sad").count();
    let _ = writeln!(s, "| tempo method | within 4% (of {}) | sad within 4% (of {sad}) | double | half |", data.len());
    let _ = writeln!(s, "|---|---:|---:|---:|---:|");
    let mut rows: Vec<(&str, Box<dyn Fn(&Rendering) -> f32>)> = tempo_variants()
        .into_iter()
        .map(|(name, m)| (name, Box::new(move |r: &Rendering| tempo_with(&r.flux, r.frame_rate, &m).0) as Box<dyn Fn(&Rendering) -> f32>))
        .collect();
    rows.push(("Analyzer beat tracker, median of its frames (shipped)", Box::new(|r: &Rendering| r.analyzer_bpm)));
    for (name, read) in rows {
        let (mut ok, mut ok_sad, mut double, mut half) = (0, 0, 0, 0);
        for r in data {
            let bpm = read(r);
            if within(bpm, r.bpm_ref, 0.04) {
                ok += 1;
                ok_sad += usize::from(r.label == "sad");
            } else if within(bpm, 2.0 * r.bpm_ref, 0.04) {
                double += 1;
            } else if within(bpm, 0.5 * r.bpm_ref, 0.04) {
                half += 1;
            }
        }
        let _ = writeln!(s, "| {name} | {ok} | {ok_sad} | {double} | {half} |");
    }
    s
}

/// Summed chroma rotated so that the reference tonic is pitch class 0.
fn rotated(chroma: &[f32; 12], tonic: u8) -> [f32; 12] {
    let mut out = [0.0; 12];
    for (pc, v) in out.iter_mut().enumerate() {
        *v = chroma[(pc + tonic as usize) % 12];
    }
    out
}

/// Key profiles learned from renderings: the mean tonic-rotated summed chroma per mode.
pub fn learn_profiles<'a>(data: impl Iterator<Item = (&'a Rendering, [f32; 12])>) -> Profiles {
    let (mut major, mut minor) = ([0.0f32; 12], [0.0f32; 12]);
    for (r, chroma) in data {
        if let Some(k) = r.key_ref {
            let acc = if k.mode == Mode::Major { &mut major } else { &mut minor };
            for (a, b) in acc.iter_mut().zip(rotated(&chroma, k.tonic)) {
                *a += b;
            }
        }
    }
    Profiles { major, minor }
}

struct KeyTally {
    total: f32,
    n: usize,
    counts: [usize; 5],
}

impl KeyTally {
    fn new() -> Self {
        KeyTally { total: 0.0, n: 0, counts: [0; 5] }
    }
    fn add(&mut self, est: Option<Key>, truth: Key) {
        let s = est.map_or(0.0, |e| mirex_score(e, truth));
        self.total += s;
        self.n += 1;
        let slot = [1.0, 0.5, 0.3, 0.2].iter().position(|&w| w == s).unwrap_or(4);
        self.counts[slot] += 1;
    }
    fn row(&self, name: &str) -> String {
        let c = self.counts;
        format!("| {name} | {} | {:.3} | {} | {} | {} | {} | {} |\n", self.n, self.total / self.n.max(1) as f32, c[0], c[1], c[2], c[3], c[4])
    }
}

/// MIREX key score of each key variant on the training chorale renderings. The learned
/// profiles are scored by 5-fold cross-validation over training pieces (a piece's
/// renderings are never scored by profiles learned from that piece).
pub fn key_table(data: &[Rendering]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "| key method | n | MIREX (train) | correct | fifth | relative | parallel | other |");
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|---:|");
    let known: Vec<&Rendering> = data.iter().filter(|r| r.key_ref.is_some()).collect();
    for (name, m) in key_variants() {
        let mut tally = KeyTally::new();
        for r in &known {
            let c = m.summed_chroma(r.chromas.iter().copied());
            tally.add(estimate_key_by(&c, &m.profiles).map(|e| e.key), r.key_ref.unwrap_or(Key { tonic: 0, mode: Mode::Major }));
        }
        s.push_str(&tally.row(name));
    }
    let pieces: BTreeMap<&str, usize> = {
        let mut names: Vec<&str> = known.iter().map(|r| r.piece.as_str()).collect();
        names.sort();
        names.dedup();
        names.into_iter().enumerate().map(|(i, p)| (p, i % 5)).collect()
    };
    for (name, base) in [("learned profiles (5-fold by piece), plain sum", KeyMethod::PLAIN_KK), ("learned profiles (5-fold by piece), log-compressed", KeyMethod { log_compress: true, ..KeyMethod::PLAIN_KK })] {
        let sums: Vec<[f32; 12]> = known.iter().map(|r| base.summed_chroma(r.chromas.iter().copied())).collect();
        let mut tally = KeyTally::new();
        for fold in 0..5 {
            let fold_of = |r: &Rendering| pieces.get(r.piece.as_str()).copied();
            let profiles = learn_profiles(known.iter().zip(&sums).filter(|(r, _)| fold_of(r) != Some(fold)).map(|(r, c)| (*r, *c)));
            for (r, c) in known.iter().zip(&sums).filter(|(r, _)| fold_of(r) == Some(fold)) {
                tally.add(estimate_key_by(c, &profiles).map(|e| e.key), r.key_ref.unwrap_or(Key { tonic: 0, mode: Mode::Major }));
            }
        }
        s.push_str(&tally.row(name));
    }
    s
}

/// The learned profiles from ALL training chorale renderings (plain sum), scaled to a
/// maximum of 1 and printed as the Rust constants `key.rs` ships.
pub fn learned_profiles_text(data: &[Rendering]) -> String {
    let sums = data.iter().filter(|r| r.key_ref.is_some()).map(|r| (r, KeyMethod::PLAIN_KK.summed_chroma(r.chromas.iter().copied())));
    let p = learn_profiles(sums);
    let fmt = |v: [f32; 12]| {
        let m = v.iter().cloned().fold(0.0f32, f32::max).max(1e-9);
        v.iter().map(|x| format!("{:.3}", x / m)).collect::<Vec<_>>().join(", ")
    };
    format!("pub const LEARNED_MAJOR: [f32; 12] = [{}];\npub const LEARNED_MINOR: [f32; 12] = [{}];\n", fmt(p.major), fmt(p.minor))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rendering(tonic: u8, mode: Mode, chroma: [f32; 12]) -> Rendering {
        Rendering {
            piece: format!("p{tonic}"),
            label: "happy".into(),
            bpm_ref: 120.0,
            key_ref: Some(Key { tonic, mode }),
            flux: vec![],
            frame_rate: 86.0,
            analyzer_bpm: 120.0,
            chromas: vec![chroma],
        }
    }

    #[test]
    fn learned_profiles_are_the_tonic_rotated_mean_chroma() {
        let mut c = [0.0; 12];
        c[2] = 1.0; // D
        c[9] = 0.5; // A
        let r = rendering(2, Mode::Major, c);
        let p = learn_profiles([(&r, c)].into_iter());
        assert_eq!(p.major[0], 1.0, "the tonic moves to pitch class 0");
        assert_eq!(p.major[7], 0.5, "the fifth to 7");
        assert_eq!(p.minor, [0.0; 12]);
    }
}
