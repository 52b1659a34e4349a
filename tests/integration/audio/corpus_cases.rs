//! Failure kinds of issue 21 on corpus material: bowed strings (soft attacks: onsets missed
//! or late) and keys in minor (fifth and relative errors). The pieces are the development
//! corpus's own, tune half only (scripts/corpus/cases.py builds them the way
//! scripts/corpus/build.py does, bit for bit, in seconds: the first 30 s, the quartets under
//! the three corpus soundfonts, the rest under TimGM6mb).
//! Each test prints its table; the floors pin what the analyser does today, the targets are
//! the (docs/analysis.md reports the whole corpus).

use super::real_music::skip_or_fail;
use raybeat_core::audio::decode::decode_file;
use raybeat_core::audio::{run_analyzer, AnalyzerConfig};
use raybeat_core::mood::key::Key;
use raybeat_lab::mood::key_score::mirex_score;
use raybeat_lab::score::onset_f;
use std::path::PathBuf;
use std::process::Command;

struct Case {
    id: String,
    kind: String,
    soundfont: String,
    wav: PathBuf,
    truth: serde_json::Value,
}

/// Builds (cached) and lists the cases; Err says what is missing.
fn cases() -> Result<Vec<Case>, String> {
    static ONE_BUILD: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _one = ONE_BUILD.lock().unwrap_or_else(|e| e.into_inner());
    let script = crate::support::repo("scripts/corpus/cases.py");
    let out = Command::new("python3").arg(&script).output().map_err(|e| format!("cannot run {}: {e}", script.display()))?;
    if !out.status.success() {
        return Err(format!("cases.py failed (needs music21, mma, fluidsynth, TimGM6mb: scripts/setup.sh): {}", String::from_utf8_lossy(&out.stderr).trim()));
    }
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            let [id, kind, soundfont, wav, truth] = f[..] else { return Err(format!("unexpected line {l:?}")) };
            let text = std::fs::read_to_string(crate::support::repo(truth)).map_err(|e| e.to_string())?;
            Ok(Case { id: id.into(), kind: kind.into(), soundfont: soundfont.into(), wav: crate::support::repo(wav), truth: serde_json::from_str(&text).map_err(|e| e.to_string())? })
        })
        .collect()
}

fn times(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().map(|a| a.iter().filter_map(|x| x.as_f64()).collect()).unwrap_or_default()
}

/// Median of (estimate - truth) over the truth onsets with an estimate within 50 ms,
/// the nearest one each: positive = late.
fn median_lag(truth: &[f64], est: &[f64]) -> Option<f64> {
    let mut lags: Vec<f64> = truth
        .iter()
        .filter_map(|&t| est.iter().map(|&e| e - t).filter(|d| d.abs() <= 0.05).min_by(|a, b| a.abs().total_cmp(&b.abs())))
        .collect();
    lags.sort_by(f64::total_cmp);
    (!lags.is_empty()).then(|| lags[lags.len() / 2])
}

/// Onset F, precision, recall and median lag of one rendering.
fn onsets_of(c: &Case, cfg: &AnalyzerConfig) -> (f64, f64, f64, f64) {
    let s = run_analyzer(&decode_file(&c.wav).unwrap(), cfg, &mut |_| {}).unwrap();
    let truth = times(&c.truth["onsets"]);
    let p = onset_f(&truth, &s.onsets);
    let lag = median_lag(&truth, &s.onsets).unwrap_or(f64::NAN);
    (p.f_measure, p.precision, p.recall, lag)
}

#[test]
fn bowed_strings_onsets_on_corpus_quartets() {
    let cases = match cases() {
        Ok(c) => c,
        Err(why) => return skip_or_fail("corpus cases", why),
    };
    let cfg = AnalyzerConfig::default();
    println!("| piece | soundfont | onset F | precision | recall | median lag ms |");
    let mut bowed = Vec::new();
    let mut struck = Vec::new();
    for c in &cases {
        let (f, p, r, lag) = onsets_of(c, &cfg);
        println!("| {} | {} | {f:.3} | {p:.3} | {r:.3} | {:.1} |", c.id, c.soundfont, lag * 1e3);
        if c.kind.starts_with("bowed") {
            bowed.push((format!("{} {}", c.id, c.soundfont), f, lag));
        } else {
            struck.push(lag);
        }
    }
    assert_eq!(bowed.len(), 6, "two quartets under three soundfonts");
    struck.sort_by(f64::total_cmp);
    let struck_lag = struck[struck.len() / 2];
    println!("median lag of the other pieces' onsets: {:.1} ms", struck_lag * 1e3);
    for (name, f, lag) in &bowed {
        assert!(*f >= FLOOR_BOWED_F, "{name}: onset F {f:.3} under the floor {FLOOR_BOWED_F}");
        assert!(lag - struck_lag <= MAX_BOWED_EXTRA_LAG_S, "{name}: matched onsets {:.1} ms later than the other pieces'", (lag - struck_lag) * 1e3);
    }
    let mean = bowed.iter().map(|b| b.1).sum::<f64>() / bowed.len() as f64;
    println!("bowed strings mean onset F {mean:.3} (floor {FLOOR_BOWED_MEAN_F})");
    assert!(mean >= FLOOR_BOWED_MEAN_F, "bowed strings mean onset F {mean:.3} under the floor {FLOOR_BOWED_MEAN_F}");
}

/// Floors under what these renderings gave in session 24, to catch a regression: onset F
/// 0.987 / 0.531 / 0.640 and 0.842 / 0.309 / 0.660 (TimGM6mb / MuseScore / OPL3; aubio on the
/// corpus run: 0.459 / 0.220 / 0.236 and 0.309 / 0.067 / 0.348), mean 0.661; matched onsets
/// 7-31 ms late (median) where the other cases' (five grooves and a chorale) are 2-7 ms: the
/// soft attack is found late, and
/// under MuseScore's strings half of them not at all. The onset target (0.80) is for
/// music outside bowed strings; these floors are not a target.
const FLOOR_BOWED_F: f64 = 0.25;
const FLOOR_BOWED_MEAN_F: f64 = 0.60;
const MAX_BOWED_EXTRA_LAG_S: f64 = 0.035;

#[test]
fn minor_keys_on_corpus_pieces() {
    let cases = match cases() {
        Ok(c) => c,
        Err(why) => return skip_or_fail("corpus cases", why),
    };
    println!("| piece | truth | estimate | MIREX |");
    let mut scores = Vec::new();
    for c in cases.iter().filter(|c| c.kind.ends_with("minor") && c.soundfont == "timgm6mb") {
        let truth = Key::parse(c.truth["key"].as_str().expect("a minor case has a key")).expect("key name");
        let audio = decode_file(&c.wav).unwrap();
        let m = raybeat_core::mood::song::mood_of_mono(&audio.mono(), audio.sample_rate).unwrap();
        let score = Key::parse(&m.key).map_or(0.0, |k| mirex_score(k, truth));
        println!("| {} | {} | {} | {:.1} |", c.id, truth.name(), m.key, score);
        scores.push(score);
    }
    assert_eq!(scores.len(), 7, "seven minor-key cases");
    let mean = scores.iter().sum::<f32>() / scores.len() as f32;
    println!("mean MIREX {mean:.3} (target 0.80 over the corpus's report half)");
    assert!(mean >= FLOOR_MINOR_MIREX, "mean MIREX {mean:.3} under the floor {FLOOR_MINOR_MIREX}");
}

/// Session 24: 0.929 (six of seven right; mma-funk1, Bb minor, read as Eb minor: a fifth).
const FLOOR_MINOR_MIREX: f32 = 0.85;
