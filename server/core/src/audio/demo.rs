//! The embedded demo song, synthesised in code so every command works with `--demo` and no file.
//!
//! 44.1 kHz stereo, about 71 s: 16 bars of a drum/bass/chord groove at 120 BPM, a quiet
//! 4-bar passage of soft pads (no drums, about -30 dB), then 18 bars of the groove at 140 BPM.
//! Progression Am-F-C-G, one chord per bar. Because we place every note ourselves, the exact
//! beat times and percussive onset times are known and returned with the audio.
//!
//! Deterministic: noise comes from a fixed-seed xorshift, so the samples are identical on
//! every run and every machine (plain f32/f64 arithmetic, no platform-dependent calls other
//! than `sin`/`exp`, whose results the tests never compare bit for bit across machines).

use super::decode::DecodedAudio;
use std::f64::consts::TAU;
use std::sync::OnceLock;

/// The demo track and its ground truth.
#[derive(Debug, Clone)]
pub struct DemoSong {
    pub audio: DecodedAudio,
    /// Every beat (quarter note) in seconds, including the quiet passage.
    pub beats: Vec<f64>,
    /// Every percussive note start in seconds (drums, bass, chord stabs; not the slow pads),
    /// merged when closer than 20 ms.
    pub onsets: Vec<f64>,
    /// (start time in seconds, BPM) for each tempo section.
    pub tempo_segments: Vec<(f64, f32)>,
}

/// The demo song, synthesised once and cached.
pub fn demo_song() -> &'static DemoSong {
    static SONG: OnceLock<DemoSong> = OnceLock::new();
    SONG.get_or_init(synthesise)
}

const SR: u32 = 44_100;

/// One section of the arrangement.
struct Section {
    bars: usize,
    bpm: f64,
    quiet: bool,
}

const SECTIONS: [Section; 3] = [
    Section { bars: 16, bpm: 120.0, quiet: false },
    Section { bars: 4, bpm: 120.0, quiet: true },
    Section { bars: 18, bpm: 140.0, quiet: false },
];

/// Chord roots (MIDI note numbers) and minor/major flag, one per bar: Am F C G.
const PROGRESSION: [(u8, bool); 4] = [(57, true), (53, false), (60, false), (55, false)];

fn midi_hz(n: f64) -> f64 {
    440.0 * 2f64.powf((n - 69.0) / 12.0)
}

/// Tiny deterministic PRNG (xorshift32) for the noise instruments.
struct Noise(u32);
impl Noise {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 17;
        self.0 ^= self.0 << 5;
        (self.0 as f64 / u32::MAX as f64) * 2.0 - 1.0
    }
}

/// Stereo mix buffer with helpers that add one note at a time.
struct Mix {
    l: Vec<f64>,
    r: Vec<f64>,
}

impl Mix {
    /// Adds `len_s` seconds of `voice(t)` starting at `start_s`, panned (0 = left, 1 = right).
    fn add(&mut self, start_s: f64, len_s: f64, pan: f64, mut voice: impl FnMut(f64) -> f64) {
        let start = (start_s * SR as f64).round() as usize;
        let len = (len_s * SR as f64) as usize;
        let (gl, gr) = ((1.0 - pan).sqrt(), pan.sqrt());
        // A 10 ms fade at the end: a note cut off mid-swing would click (a false onset).
        let fade = (0.01 * SR as f64) as usize;
        for i in 0..len {
            let idx = start + i;
            if idx >= self.l.len() {
                break;
            }
            let tail = ((len - i) as f64 / fade as f64).min(1.0);
            let v = voice(i as f64 / SR as f64) * tail;
            self.l[idx] += v * gl;
            self.r[idx] += v * gr;
        }
    }
}

fn kick(mix: &mut Mix, t0: f64) {
    let mut phase = 0.0;
    mix.add(t0, 0.35, 0.5, |t| {
        let f = 50.0 + 110.0 * (-t / 0.03).exp();
        phase += TAU * f / SR as f64;
        0.9 * phase.sin() * (-t / 0.12).exp()
    });
}

fn snare(mix: &mut Mix, t0: f64, noise: &mut Noise) {
    let mut prev = 0.0;
    mix.add(t0, 0.25, 0.42, |t| {
        let n = noise.next();
        let hp = n - 0.6 * prev;
        prev = n;
        0.35 * hp * (-t / 0.07).exp() + 0.3 * (TAU * 185.0 * t).sin() * (-t / 0.04).exp()
    });
}

fn hat(mix: &mut Mix, t0: f64, noise: &mut Noise, gain: f64) {
    let mut prev = 0.0;
    mix.add(t0, 0.08, 0.65, |t| {
        let n = noise.next();
        let hp = n - prev; // first difference: a crude high-pass, the hat's sizzle
        prev = n;
        gain * hp * (-t / 0.018).exp()
    });
}

fn bass(mix: &mut Mix, t0: f64, note: f64, len: f64) {
    let f = midi_hz(note);
    mix.add(t0, len, 0.5, |t| {
        let env = (t / 0.004).min(1.0) * (-t / 0.25).exp();
        let w = TAU * f * t;
        0.35 * env * (w.sin() + 0.5 * (2.0 * w).sin() + 0.25 * (3.0 * w).sin())
    });
}

fn chord_notes(bar: usize) -> [f64; 3] {
    let (root, minor) = PROGRESSION[bar % PROGRESSION.len()];
    let third = if minor { 3.0 } else { 4.0 };
    let r = root as f64;
    [r, r + third, r + 7.0]
}

fn stab(mix: &mut Mix, t0: f64, bar: usize) {
    for (i, n) in chord_notes(bar).iter().enumerate() {
        let f = midi_hz(*n);
        let pan = 0.25 + 0.25 * i as f64;
        mix.add(t0, 1.0, pan, |t| {
            let env = (t / 0.005).min(1.0) * (-t / 0.3).exp();
            0.09 * env * ((TAU * f * t).sin() + 0.3 * (TAU * 2.0 * f * t).sin())
        });
    }
}

/// Soft sustained pad with a slow attack: audible, but deliberately not an onset.
fn pad(mix: &mut Mix, t0: f64, len: f64, bar: usize) {
    for (i, n) in chord_notes(bar).iter().enumerate() {
        let f = midi_hz(*n);
        let pan = 0.2 + 0.3 * i as f64;
        mix.add(t0, len, pan, |t| {
            let env = (t / 0.6).min(1.0) * ((len - t) / 0.3).clamp(0.0, 1.0);
            0.012 * env * (TAU * f * t).sin()
        });
    }
}

fn synthesise() -> DemoSong {
    let total_s: f64 = SECTIONS.iter().map(|s| s.bars as f64 * 4.0 * 60.0 / s.bpm).sum::<f64>() + 1.5;
    let n = (total_s * SR as f64) as usize;
    let mut mix = Mix { l: vec![0.0; n], r: vec![0.0; n] };
    let mut noise = Noise(0x1234_5678);
    let mut beats = Vec::new();
    let mut onsets = Vec::new();
    let mut tempo_segments: Vec<(f64, f32)> = Vec::new();
    let mut t = 0.0f64;
    let mut bar_no = 0usize;
    for sec in SECTIONS.iter() {
        if tempo_segments.last().map(|s| s.1 as f64) != Some(sec.bpm) {
            tempo_segments.push((t, sec.bpm as f32));
        }
        let beat = 60.0 / sec.bpm;
        for _ in 0..sec.bars {
            let bass_note = chord_notes(bar_no)[0] - 24.0;
            if sec.quiet {
                pad(&mut mix, t, 4.0 * beat, bar_no);
            } else {
                stab(&mut mix, t, bar_no);
                onsets.push(t);
            }
            for b in 0..4 {
                let tb = t + b as f64 * beat;
                beats.push(tb);
                if sec.quiet {
                    continue;
                }
                if b % 2 == 0 {
                    kick(&mut mix, tb);
                } else {
                    snare(&mut mix, tb, &mut noise);
                }
                bass(&mut mix, tb, bass_note, 0.9 * beat);
                onsets.push(tb);
                // Hats on every eighth, the off-beat ones softer: a real groove's accents.
                hat(&mut mix, tb, &mut noise, 0.12);
                hat(&mut mix, tb + beat / 2.0, &mut noise, 0.07);
                onsets.push(tb + beat / 2.0);
            }
            t += 4.0 * beat;
            bar_no += 1;
        }
    }
    // A final kick and chord so the song ends on the downbeat.
    kick(&mut mix, t);
    stab(&mut mix, t, 0);
    onsets.push(t);
    beats.push(t);

    onsets.sort_by(|a, b| a.total_cmp(b));
    let mut merged: Vec<f64> = Vec::new();
    for o in onsets {
        if merged.last().is_none_or(|&m| o - m > 0.02) {
            merged.push(o);
        }
    }
    let peak = mix.l.iter().chain(mix.r.iter()).fold(0.0f64, |m, v| m.max(v.abs()));
    let gain = if peak > 0.0 { 0.9 / peak } else { 1.0 };
    let mut interleaved = Vec::with_capacity(2 * n);
    for i in 0..n {
        interleaved.push((mix.l[i] * gain) as f32);
        interleaved.push((mix.r[i] * gain) as f32);
    }
    DemoSong {
        audio: DecodedAudio { sample_rate: SR, channels: 2, interleaved },
        beats,
        onsets: merged,
        tempo_segments,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn demo_song_meets_its_brief() {
        let s = demo_song();
        let d = s.audio.duration_s();
        assert!((60.0..=90.0).contains(&d), "duration {d}");
        assert_eq!(s.audio.channels, 2);
        assert!(s.tempo_segments.len() >= 2, "needs a tempo change: {:?}", s.tempo_segments);
        assert!(s.audio.interleaved.iter().all(|v| v.is_finite() && v.abs() <= 0.9001));
        // Beats are strictly increasing and match the declared tempo in each section.
        for w in s.beats.windows(2) {
            let ibi = w[1] - w[0];
            let bpm = s.tempo_segments.iter().rev().find(|seg| seg.0 <= w[0] + 1e-9).unwrap().1 as f64;
            assert!((ibi - 60.0 / bpm).abs() < 1e-9, "ibi {ibi} at {}", w[0]);
        }
    }

    #[test]
    fn demo_song_has_a_quiet_passage() {
        let s = demo_song();
        let mono = s.audio.mono();
        let rms = |a: f64, b: f64| {
            let (i, j) = ((a * SR as f64) as usize, (b * SR as f64) as usize);
            (mono[i..j].iter().map(|v| (*v as f64).powi(2)).sum::<f64>() / (j - i) as f64).sqrt()
        };
        let loud = rms(4.0, 12.0);
        let quiet = rms(33.0, 39.0);
        let db = 20.0 * (quiet / loud).log10();
        assert!(db < -20.0, "quiet passage only {db:.1} dB below the groove");
        assert!(quiet > 0.0);
    }
}
