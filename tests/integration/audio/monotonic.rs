//! Beats, downbeats and onsets go forward, and beats are never closer than 0.4 of the beat
//! period, in the song lists (offline) and in the live pipeline's frames and beat log: over
//! every rendered song, the demo, and seeded random and adversarial signals (issue 21: a
//! beat list went back by under a millisecond, and a visual pulse fired twice).
//!
//! The period a beat is held to is the one the frames report around it. The tracker places a
//! beat at an onset hop inside a frame, and a frame reports the followed tempo at its end, so
//! the shorter of the periods of the frame before and the frame with the beat is the one the
//! tracker followed, unless within that one frame the tempo estimate was refreshed before the
//! hop and the harmonic cue changed the metrical level at the beat (then the beat is held to a
//! period the tracker did not use). The exact bound, against the period the tracker
//! followed, is checked by the unit tests in server/core/src/audio/beat.rs.
//!
//! Before the fix the groove test failed (a beat 1.1 ms before the previous one), and so did
//! the adversarial one (two pulses in adjacent frames at a tempo jump).

use crate::audio::real_music::{rendered_songs, skip_or_fail};
use crate::support::signals::{beat_times, clicks, silence};
use rand::{Rng, SeedableRng};
use raybeat_core::audio::{decode_file, demo_song, run_analyzer, AnalyzerConfig, DecodedAudio};
use raybeat_core::frame::ParamFrame;
use raybeat_core::pipeline::LivePipeline;

const SR: u32 = 44_100;
/// The property's bound, as issue 21 states it.
const MIN_GAP: f64 = 0.4;

fn increasing(what: &str, name: &str, v: &[f64]) {
    for w in v.windows(2) {
        assert!(w[1] > w[0], "{name}: {what} {:.4} then {:.4}", w[0], w[1]);
    }
}

/// Shorter of the beat periods reported by frame `k` and the one before it.
fn period_around(name: &str, frames: &[ParamFrame], k: usize) -> f64 {
    let bpm = frames[k.saturating_sub(1)].beat.bpm.max(frames[k].beat.bpm) as f64;
    assert!(bpm.is_finite() && bpm > 0.0, "{name}: frame {k} reports {bpm} BPM");
    60.0 / bpm
}

/// The checks on one run's frames and lists. `beats` may be the whole-file list, which ends
/// with the music (a prefix of the beats the frames carry), or the live log (all of them).
/// Returns the number of beat intervals checked.
fn check(name: &str, frames: &[ParamFrame], beats: &[f64], downbeats: &[f64], onsets: &[f64], fps: f64) -> usize {
    increasing("onset", name, onsets);
    increasing("beat", name, beats);
    increasing("downbeat", name, downbeats);
    for d in downbeats {
        assert!(beats.contains(d), "{name}: downbeat {d:.4} is not a beat");
    }
    // one beat per pulse: each frame with on_beat carries exactly the next beat (two beats
    // in one frame would show as an index jump, a pulse standing for both)
    let pulses: Vec<usize> = frames.iter().enumerate().filter(|(_, f)| f.beat.on_beat).map(|(k, _)| k).collect();
    for (n, &k) in pulses.iter().enumerate() {
        assert_eq!(frames[k].beat.index, n as i64, "{name}: frame {k} is pulse {n}");
    }
    assert!(beats.len() <= pulses.len(), "{name}: {} beats, {} pulses", beats.len(), pulses.len());
    for i in 1..beats.len() {
        let p = period_around(name, frames, pulses[i]);
        let gap = beats[i] - beats[i - 1];
        assert!(gap >= MIN_GAP * p, "{name}: beats {:.4} and {:.4} are {gap:.4} s apart, period {p:.4}", beats[i - 1], beats[i]);
    }
    // The pulses, as the frames show them: a beat is in the frame whose interval holds the
    // hop that emitted it, so two pulses the tracker kept 0.4 period apart can show up to
    // one frame (plus a sample's rounding of the frame boundary) closer.
    for w in pulses.windows(2) {
        let p = period_around(name, frames, w[1]);
        let gap = frames[w[1]].time - frames[w[0]].time;
        assert!(gap >= MIN_GAP * p - 1.0 / fps - 1e-4, "{name}: pulses at frames {} and {} are {gap:.4} s apart, period {p:.4}", w[0], w[1]);
    }
    beats.len().saturating_sub(1)
}

/// Analyses `audio` offline (the song lists) and live (a `LivePipeline` fed in ragged
/// chunks from `seed`), checks both, and checks that live gave the offline lists.
fn check_both(name: &str, audio: &DecodedAudio, seed: u64) -> usize {
    let cfg = AnalyzerConfig::default();
    let fps = cfg.fps as f64;
    let off = run_analyzer(audio, &cfg, &mut |_| {}).expect("offline analysis");
    let n = check(name, &off.frames, &off.beats, &off.downbeats, &off.onsets, fps);

    let mut live = LivePipeline::new(audio.sample_rate, audio.channels, cfg).expect("pipeline");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let (mut frames, mut beats) = (Vec::new(), Vec::new());
    let mut i = 0;
    while i < audio.interleaved.len() {
        let len = rng.random_range(1..20_000).min(audio.interleaved.len() - i);
        frames.extend(live.push(&audio.interleaved[i..i + len]));
        beats.extend(live.take_beats());
        i += len;
    }
    frames.extend(live.finish());
    beats.extend(live.take_beats());
    let onsets: Vec<f64> = frames.iter().flat_map(|f| f.onset_times.iter().copied()).collect();
    // the live downbeats: the beats of the frames the tracker put at a bar start
    let downbeats: Vec<f64> = frames.iter().filter(|f| raybeat_core::audio::analyzer::is_downbeat(f)).map(|f| beats[f.beat.index as usize]).collect();
    check(&format!("{name} (live)"), &frames, &beats, &downbeats, &onsets, fps);
    // every beat the live clock placed has its own pulse, and the offline lists are the live ones
    let pulses = frames.iter().filter(|f| f.beat.on_beat).count();
    assert_eq!(beats.len(), pulses, "{name}: live beat log and pulses");
    assert_eq!(onsets, off.onsets, "{name}: live and offline onsets");
    assert_eq!(&beats[..off.beats.len()], &off.beats[..], "{name}: the offline beats are the live ones up to the end of the music");
    assert_eq!(&downbeats[..off.downbeats.len()], &off.downbeats[..], "{name}: live and offline downbeats");
    println!("{name}: {} beats ({} to the end of the music), {} downbeats, {} onsets", beats.len(), off.beats.len(), off.downbeats.len(), onsets.len());
    n
}

#[test]
fn every_rendered_song_and_the_demo_keep_beats_onsets_and_downbeats_in_order() {
    let songs = match rendered_songs() {
        Ok(s) => s,
        Err(why) => return skip_or_fail("monotonic corpus", why),
    };
    let mut files: Vec<_> = songs.into_iter().map(|(_, wav)| wav).collect();
    let amen = crate::support::repo("tests/data/generated/amen_x20.wav");
    assert!(amen.is_file(), "render_songs.sh makes {}", amen.display());
    files.push(amen);
    assert_eq!(files.len(), 11);
    let mut intervals = 0;
    for (k, wav) in files.iter().enumerate() {
        let audio = decode_file(wav).unwrap();
        intervals += check_both(&wav.file_name().unwrap().to_string_lossy(), &audio, k as u64);
    }
    intervals += check_both("demo", &demo_song().audio, 99);
    assert!(intervals > 1500, "only {intervals} beat intervals checked");
}

/// Sums signals of equal rate (the longest sets the length).
fn mix(parts: &[DecodedAudio]) -> DecodedAudio {
    let n = parts.iter().map(|p| p.interleaved.len()).max().unwrap_or(0);
    let mut out = vec![0.0f32; n];
    for p in parts {
        out.iter_mut().zip(&p.interleaved).for_each(|(o, x)| *o += x);
    }
    DecodedAudio { sample_rate: SR, channels: 1, interleaved: out }
}

/// Clicks on every eighth note of a tempo that starts at `bpm` and changes by `drift` BPM per
/// beat (`on` on the beats, `off` between), over held tones whose pitch changes on every
/// beat: the tempo estimator doubles the tempo and the harmonic cue halves it and moves the
/// grid, the path that re-emitted beats (a tempo drift is what made the re-found beat land
/// a fraction of a millisecond early).
fn eighth_groove(secs: f64, bpm: f64, drift: f64, on: f32, off: f32, swing: f64) -> DecodedAudio {
    let mut beats = Vec::new();
    let (mut t, mut b) = (0.25, bpm);
    while t < secs - 0.1 {
        beats.push(t);
        t += 60.0 / b;
        b += drift;
    }
    let offbeats: Vec<f64> = beats.windows(2).map(|w| w[0] + swing * (w[1] - w[0])).collect();
    let mut audio = mix(&[clicks(SR, secs, &beats, on), clicks(SR, secs, &offbeats, off)]);
    let notes = [220.0f64, 293.66, 246.94, 329.63, 261.63, 196.0];
    for (i, x) in audio.interleaved.iter_mut().enumerate() {
        let t = i as f64 / SR as f64;
        let k = beats.partition_point(|&b| b <= t);
        let tone = |n: usize| (std::f64::consts::TAU * notes[n % notes.len()] * t).sin();
        // crossfaded over 10 ms, so the changes add little onset strength
        let y = if k == 0 {
            tone(0)
        } else {
            let w = ((t - beats[k - 1]) / 0.01).clamp(0.0, 1.0);
            w * tone(k) + (1.0 - w) * tone(k - 1)
        };
        *x += (0.15 * y) as f32;
    }
    audio
}

/// White noise of `amp` in each (start, length) burst.
fn noise_bursts(secs: f64, bursts: &[(f64, f64)], amp: f32, rng: &mut impl Rng) -> DecodedAudio {
    let mut v = vec![0.0f32; (secs * SR as f64) as usize];
    for &(start, len) in bursts {
        let a = ((start * SR as f64) as usize).min(v.len());
        let b = (((start + len) * SR as f64) as usize).min(v.len());
        v[a..b].iter_mut().for_each(|x| *x = amp * rng.random_range(-1.0..1.0f32));
    }
    DecodedAudio { sample_rate: SR, channels: 1, interleaved: v }
}

/// Clicks at a tempo that jumps: `(bpm, seconds)` segments one after the other.
fn tempo_jumps(segments: &[(f64, f64)]) -> DecodedAudio {
    let mut times = Vec::new();
    let mut start = 0.1;
    for &(bpm, secs) in segments {
        times.extend(beat_times(bpm, start, start + secs));
        start = times.last().copied().unwrap_or(start) + 60.0 / bpm;
    }
    clicks(SR, start + 1.0, &times, 0.5)
}

#[test]
fn the_eighth_note_groove_that_re_emitted_beats_keeps_them_in_order() {
    // 88 BPM speeding up by 0.05 BPM a beat: beats 8.0699 then 8.0688, 15.5011 then 15.4992
    // before the fix; 92 BPM: a beat emitted a period late and the next 6 ms after it.
    let n = check_both("groove 88 0.6/0.4 +0.05", &eighth_groove(40.0, 88.0, 0.05, 0.6, 0.4, 0.5), 1)
        + check_both("groove 92 0.5/0.5 +0.05", &eighth_groove(40.0, 92.0, 0.05, 0.5, 0.5, 0.5), 2);
    assert!(n > 150, "only {n} beat intervals checked");
}

#[test]
fn adversarial_signals_keep_beats_onsets_and_downbeats_in_order() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
    let secs = 30.0;
    let mut cases: Vec<(String, DecodedAudio)> = vec![
        ("tempo jumps 90 -> 168 -> 74".into(), tempo_jumps(&[(90.0, 12.0), (168.0, 12.0), (74.0, 12.0)])),
        ("tempo jumps 200 -> 60 -> 130".into(), tempo_jumps(&[(200.0, 10.0), (60.0, 12.0), (130.0, 10.0)])),
        ("one click".into(), clicks(SR, 10.0, &[3.0], 0.8)),
        ("two clicks 3 ms apart".into(), clicks(SR, 10.0, &[3.0, 3.003], 0.8)),
    ];
    // silence gaps: 120 BPM with two 4 s holes
    let ticks: Vec<f64> = beat_times(120.0, 0.2, secs).into_iter().filter(|t| !(8.0..12.0).contains(t) && !(19.0..23.0).contains(t)).collect();
    cases.push(("120 BPM with silent gaps".into(), clicks(SR, secs, &ticks, 0.5)));
    // near double tempo: 150 BPM eighths, every other one late by up to a tenth of an eighth
    let p = 60.0 / 150.0;
    let eighths: Vec<f64> = (0..(secs / (0.5 * p)) as usize - 1).map(|i| 0.1 + i as f64 * 0.5 * p + if i % 2 == 1 { rng.random_range(0.0..0.05) * p } else { 0.0 }).collect();
    cases.push(("near double tempo".into(), clicks(SR, secs, &eighths, 0.5)));
    // a steady beat with extra clicks 0.4-0.6 of a period after some beats
    let p = 60.0 / 110.0;
    let mut odd = beat_times(110.0, 0.1, secs);
    for i in 0..odd.len() {
        if rng.random_bool(0.5) {
            odd.push(odd[i] + rng.random_range(0.4..0.6) * p);
        }
    }
    odd.sort_by(|a, b| a.total_cmp(b));
    cases.push(("beats with clicks at 0.4-0.6 period".into(), clicks(SR, secs, &odd, 0.5)));
    // noise bursts over a beat, and on their own
    let bursts: Vec<(f64, f64)> = (0..25).map(|_| (rng.random_range(0.0..secs), rng.random_range(0.02..0.5))).collect();
    let noise = noise_bursts(secs, &bursts, 0.3, &mut rng);
    cases.push(("noise bursts over 128 BPM".into(), mix(&[noise.clone(), clicks(SR, secs, &beat_times(128.0, 0.1, secs), 0.4)])));
    cases.push(("noise bursts".into(), noise));
    // eighth-note grooves: the harmonic cue's paths, at random tempi, accents, swing, drift
    for k in 0..6 {
        let (bpm, drift) = (rng.random_range(62.0..100.0), rng.random_range(-0.08..0.08));
        let (on, swing) = (rng.random_range(0.3..0.7f32), [0.5, 0.6, 0.67][rng.random_range(0..3)]);
        cases.push((format!("groove {k}: {bpm:.1} BPM {drift:+.3}/beat, on {on:.2}, swing {swing}"), eighth_groove(secs, bpm, drift, on, 1.0 - on, swing)));
    }
    // random inter-onset intervals
    for k in 0..4 {
        let (lo, hi) = [(0.05, 0.3), (0.1, 1.0), (0.2, 0.6), (0.3, 2.0)][k];
        let mut t = 0.1;
        let mut times = Vec::new();
        while t < secs {
            times.push(t);
            t += rng.random_range(lo..hi);
        }
        cases.push((format!("random IOIs {lo}-{hi} s"), clicks(SR, secs, &times, rng.random_range(0.1..0.9))));
    }
    let mut intervals = 0;
    for (k, (name, audio)) in cases.iter().enumerate() {
        intervals += check_both(name, audio, 100 + k as u64);
    }
    assert!(intervals > 600, "only {intervals} beat intervals checked");
}

#[test]
fn silence_has_no_beats_no_onsets_and_no_pulse() {
    let audio = silence(SR, 2, 20.0);
    let off = run_analyzer(&audio, &AnalyzerConfig::default(), &mut |_| {}).unwrap();
    assert!(off.beats.is_empty() && off.onsets.is_empty() && off.downbeats.is_empty());
    assert!(off.frames.iter().all(|f| !f.beat.on_beat && !f.onset));
    check_both("silence", &audio, 7);
}
