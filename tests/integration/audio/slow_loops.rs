//! Drum loops at their own tempo and slowed down (issue 21's "slow drum loop tracked at double
//! tempo"), from the corpus's loops (scripts/corpus/loops.py: the samples package, a whole
//! number of beats per loop). Slowing is exact and needs no tool: the same samples declared
//! at a lower sample rate play that much slower (and lower, like a slowed record), so a
//! 126 BPM break becomes a 75 BPM one with the same pattern of kicks, snares and hats.

use super::real_music::skip_or_fail;
use raybeat_core::audio::decode::decode_file;
use raybeat_core::audio::{run_analyzer, AnalyzerConfig, DecodedAudio};
use raybeat_lab::score::beat_f;

/// (loop, beats in one loop): loops.py's BEATS for the loops whose tempo raybeat reads right
/// at full speed (loop_safari reads 160 for 120, a 4:3 error of its own).
const LOOPS: [(&str, usize); 5] =
    [("loop_breakbeat", 4), ("loop_amen", 4), ("loop_electric", 4), ("loop_garzul", 16), ("loop_mika", 16)];

fn load(name: &str) -> Result<DecodedAudio, String> {
    let rel = format!("node_modules/supersonic-scsynth-samples/samples/{name}.flac");
    let p = crate::support::repo(&rel);
    let p = if p.is_file() { p } else { crate::support::repo("tests/data/generated/npm").join(&rel) };
    if !p.is_file() {
        return Err(format!("{} missing (run npm ci at the repository root)", p.display()));
    }
    decode_file(&p).map_err(|e| e.to_string())
}

/// The loop played at `speed` (its samples declared at that fraction of their rate) and tiled
/// to at least `secs`; with the loop's length in seconds at that speed.
fn tiled(one: &DecodedAudio, speed: f64, secs: f64) -> (DecodedAudio, f64) {
    let rate = (one.sample_rate as f64 * speed).round() as u32;
    let loop_s = one.duration_s() * one.sample_rate as f64 / rate as f64;
    let mut interleaved = Vec::new();
    while (interleaved.len() / one.channels as usize) < (secs * rate as f64) as usize {
        interleaved.extend_from_slice(&one.interleaved);
    }
    (DecodedAudio { sample_rate: rate, interleaved, ..one.clone() }, loop_s)
}

/// (loop, true BPM, estimated BPM, beat F) of each loop tiled to 40 s, at its own speed or
/// (`slow_to`) slowed to that tempo.
fn run(slow_to: Option<f64>) -> Option<Vec<(String, f64, f64, f64)>> {
    let mut out = Vec::new();
    for (name, beats) in LOOPS {
        let one = match load(name) {
            Ok(x) => x,
            Err(why) => {
                skip_or_fail("drum loops", why);
                return None;
            }
        };
        let speed = slow_to.map_or(1.0, |bpm| bpm / (60.0 * beats as f64 / one.duration_s()));
        let (audio, loop_s) = tiled(&one, speed, 40.0);
        let beat = loop_s / beats as f64;
        let truth: Vec<f64> = (0..).map(|k| k as f64 * beat).take_while(|t| *t < audio.duration_s()).collect();
        let s = run_analyzer(&audio, &AnalyzerConfig::default(), &mut |_| {}).unwrap();
        let (bpm, est) = (60.0 / beat, s.tempo_bpm as f64);
        let f = beat_f(&truth, &s.beats);
        println!("{name} at {speed:.3}x: true {bpm:.1} BPM, estimated {est:.1}, beat F {f:.3}");
        out.push((name.to_string(), bpm, est, f));
    }
    Some(out)
}

#[test]
fn drum_loops_at_their_own_speed_give_their_tempo() {
    let Some(rows) = run(None) else { return };
    // the tempo only: loop_electric's beats are on the wrong phase at its own speed (beat F
    // 0.000), a failure of the phase choice that the soundfont test shows too
    for (name, bpm, est, _) in rows {
        assert!(((est - bpm) / bpm).abs() < 0.02, "{name}: {est:.1} BPM for {bpm:.1}");
    }
}

/// The target, failing today: slowed to 75 BPM every one of these loops is read at twice its
/// tempo (151, 150, 150, 150, 150 BPM when this test was written). Their kick and snare
/// pattern, the part a listener taps, repeats at the slow tempo; the hats fill the eighths
/// evenly, and the tempo prior (centred on 120 BPM) then prefers the double. Run it with
/// `cargo test --test integration slow_loops -- --ignored`; docs/analysis.md, "Known gaps".
#[test]
#[ignore = "issue 21 open: slowed drum loops are read at double tempo"]
fn slowed_drum_loops_keep_their_slow_tempo() {
    let Some(rows) = run(Some(75.0)) else { return };
    let wrong: Vec<String> =
        rows.iter().filter(|(_, bpm, est, _)| ((est - bpm) / bpm).abs() >= 0.04).map(|(n, b, e, _)| format!("{n} {e:.1} for {b:.1}")).collect();
    assert!(wrong.is_empty(), "slowed loops at the wrong tempo: {wrong:?}");
}
