//! The embedded demo song, synthesised in code so every command works with `--demo` and no file.
//!
//! 44.1 kHz stereo, 88.8 s: a tour of the three moods the mood analysis tells apart
//! (docs/mood.md). Each section is written with the cues that analysis reads (mode, tempo,
//! loudness, brightness, attack), and [`DemoSong::sections`] says which is which, so a test
//! can check that each one reads as intended:
//!
//! * **happy**, 0-29.0 s, 15 bars at 124 BPM, C major: I-V-IV-V (C G F G) three times, then
//!   I-V-I; a bell melody on the major scale over bright, harmonic-rich plucked chords and a
//!   plucked bass, four-on-the-floor kick, claps and open hats; staccato, moderately loud
//!   (about 7 dB under the angry part). Major + mid-fast + bright. Its last bar drops the hats
//!   and claps (see [`happy_bar`]).
//! * **break**, 29.0-34.8 s, 3 bars at 124 BPM: soft pads only (F, Bb, A: they lead into D
//!   minor), no drums, about 28 dB under the happy groove. The beat clock must hold its tempo
//!   through it.
//! * **sad**, 34.8-61.8 s, 9 bars at 80 BPM, D minor: i-iv-v-i (Dm Gm Am Dm) on dark pads (few
//!   harmonics), a held bass and a legato lead with slow attacks, about 14 dB under the happy
//!   part. Minor + slow + soft + dark. A soft kick and rim mark every beat and nothing sounds
//!   between the beats, so the tempo reads 80, not 160.
//! * **angry**, 61.8-88.8 s, 17 bars at 160 BPM and the final downbeat at 87.3 s, E minor: a
//!   power-chord riff (E5 A5 E5 C5 ...) on hard-driven, soft-clipped saws with a hard-clipped
//!   bass; kick and snare on the beats, hats and chugs on every eighth; mastered loud (soft
//!   clipped), it is the loudest part and sets the song's peak. Minor + fast + loud + harsh.
//!
//! The sad tempo is exactly half the angry one, so the tracker's grid carries on into the
//! angry part. Because we place every note ourselves, the exact beat times, percussive onset
//! times, tempo sections and mood sections are known and returned with the audio.
//!
//! Deterministic: noise comes from a fixed-seed xorshift, so the samples are identical on
//! every run and every machine (plain f32/f64 arithmetic, no platform-dependent calls other
//! than `sin`/`cos`/`exp`/`powf`, whose results the tests never compare bit for bit across
//! machines; the distortion is a rational soft clipper, not `tanh`).

use super::decode::DecodedAudio;
use std::f64::consts::TAU;
use std::sync::OnceLock;

/// The demo track and its ground truth.
#[derive(Debug, Clone)]
pub struct DemoSong {
    pub audio: DecodedAudio,
    /// Every beat (quarter note) in seconds, including the break, and the final downbeat.
    pub beats: Vec<f64>,
    /// Every sharply attacked note start in seconds (drums, plucks, bells, bass notes, guitar
    /// chugs; not the slow-attack pads, legato leads and held basses), merged when closer
    /// than 20 ms.
    pub onsets: Vec<f64>,
    /// (start time in seconds, BPM) for each tempo section (the break keeps the happy tempo).
    pub tempo_segments: Vec<(f64, f32)>,
    /// The arrangement's sections in order, contiguous from 0 to the end of the audio.
    pub sections: Vec<DemoSection>,
}

/// One section of the demo and the mood it is written to convey.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DemoSection {
    pub start_s: f64,
    /// Where the next section starts (the last one: the end of the audio).
    pub end_s: f64,
    /// "happy", "sad", "angry", or "break" (soft pads between happy and sad).
    pub mood: &'static str,
    pub bpm: f32,
    /// The key it is written in, named as the key estimate names keys ("C major").
    pub key: &'static str,
}

/// The demo song, synthesised once and cached.
pub fn demo_song() -> &'static DemoSong {
    static SONG: OnceLock<DemoSong> = OnceLock::new();
    SONG.get_or_init(synthesise)
}

const SR: u32 = 44_100;
const SRF: f64 = SR as f64;

/// Silence after the final downbeat, where its chord rings out.
const TAIL_S: f64 = 1.5;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Mood {
    Happy,
    Break,
    Sad,
    Angry,
}

impl Mood {
    fn name(self) -> &'static str {
        match self {
            Mood::Happy => "happy",
            Mood::Break => "break",
            Mood::Sad => "sad",
            Mood::Angry => "angry",
        }
    }
}

/// One section of the arrangement.
struct Part {
    mood: Mood,
    bars: usize,
    bpm: f64,
    key: &'static str,
    /// Gain of the whole part, dB (before the song is normalised to its peak): sets the
    /// loudness differences between the moods.
    level_db: f64,
    /// Drive of the soft clipper the part is mastered through, if any ([`Bus::saturate`]).
    drive: Option<f64>,
}

const PARTS: [Part; 4] = [
    // Gently limited: the kick, clap and bass peaks no higher than the angry part's.
    Part { mood: Mood::Happy, bars: 15, bpm: 124.0, key: "C major", level_db: 2.0, drive: Some(1.0) },
    Part { mood: Mood::Break, bars: 3, bpm: 124.0, key: "D minor", level_db: 2.0, drive: None },
    Part { mood: Mood::Sad, bars: 9, bpm: 80.0, key: "D minor", level_db: -16.0, drive: None },
    // Driven hard: the loudest part, and the one that sets the song's peak.
    Part { mood: Mood::Angry, bars: 17, bpm: 160.0, key: "E minor", level_db: 0.0, drive: Some(1.6) },
];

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

/// One part's stereo buffer, from sample `start` of the song on, that adds one note at a
/// time. Each part has its own, so it can be levelled and mastered on its own.
struct Bus {
    start: usize,
    l: Vec<f64>,
    r: Vec<f64>,
    /// Gain of the part (its `level_db`).
    level: f64,
}

impl Bus {
    fn new(start_s: f64, len_s: f64, level_db: f64) -> Self {
        let n = (len_s * SRF) as usize;
        Bus { start: (start_s * SRF).round() as usize, l: vec![0.0; n], r: vec![0.0; n], level: 10f64.powf(level_db / 20.0) }
    }

    /// Adds `len_s` seconds of `voice(t)` starting at `start_s`, panned (0 = left, 1 = right).
    fn add(&mut self, start_s: f64, len_s: f64, pan: f64, mut voice: impl FnMut(f64) -> f64) {
        let start = ((start_s * SRF).round() as usize).saturating_sub(self.start);
        let len = (len_s * SRF) as usize;
        let (gl, gr) = ((1.0 - pan).sqrt() * self.level, pan.sqrt() * self.level);
        // A 10 ms fade at the end: a note cut off mid-swing would click (a false onset).
        let fade = (0.01 * SRF) as usize;
        let end = (start + len).min(self.l.len());
        for (i, (l, r)) in self.l[start.min(end)..end].iter_mut().zip(&mut self.r[start.min(end)..end]).enumerate() {
            let left = len - i;
            let v = voice(i as f64 / SRF) * if left < fade { left as f64 / fade as f64 } else { 1.0 };
            *l += v * gl;
            *r += v * gr;
        }
    }

    /// Mastered loud: a soft clipper over the whole part, as a hard-driven limiter on a
    /// loud mix: the drum peaks are squashed and the average level comes up to meet them.
    fn saturate(&mut self, drive: f64) {
        for v in self.l.iter_mut().chain(self.r.iter_mut()) {
            *v = soft_clip(drive * *v);
        }
    }

    /// Adds the part into the song's buffers.
    fn mix_into(&self, l: &mut [f64], r: &mut [f64]) {
        for (i, (a, b)) in self.l.iter().zip(&self.r).enumerate() {
            if let (Some(x), Some(y)) = (l.get_mut(self.start + i), r.get_mut(self.start + i)) {
                *x += a;
                *y += b;
            }
        }
    }
}

/// The part being written, the noise source and the onset truth that the instruments write
/// to. Every instrument with a sharp attack records its own note starts, so the truth cannot
/// drift from the notes.
struct Studio {
    mix: Bus,
    noise: Noise,
    onsets: Vec<f64>,
}

impl Studio {
    fn onset(&mut self, t: f64) {
        self.onsets.push(t);
    }
}

/// Attack ramp: 0 to 1 in `attack_s`.
fn rise(t: f64, attack_s: f64) -> f64 {
    (t / attack_s).min(1.0)
}

/// One-pole low-pass (the "dark" and "cabinet" filters).
struct LowPass {
    a: f64,
    y: f64,
}

impl LowPass {
    fn new(cutoff_hz: f64) -> Self {
        LowPass { a: 1.0 - (-TAU * cutoff_hz / SRF).exp(), y: 0.0 }
    }
    fn step(&mut self, x: f64) -> f64 {
        self.y += self.a * (x - self.y);
        self.y
    }
}

/// An exponential decay, exp(-t / `time_s`), stepped one sample at a time (a multiply a
/// sample instead of an `exp`, in the instruments that play on every eighth).
struct Fade {
    v: f64,
    k: f64,
}

impl Fade {
    fn new(time_s: f64) -> Self {
        Fade { v: 1.0, k: (-1.0 / (time_s * SRF)).exp() }
    }
    fn step(&mut self) -> f64 {
        let v = self.v;
        self.v *= self.k;
        v
    }
}

/// Soft clipper: the Pade approximation of tanh, exactly +-1 from +-3 on (where its slope
/// reaches 0). Plain arithmetic: cheaper than `tanh`, and the same on every machine.
fn soft_clip(x: f64) -> f64 {
    let x = x.clamp(-3.0, 3.0);
    x * (27.0 + x * x) / (27.0 + 9.0 * x * x)
}

/// Band-limited sawtooth (PolyBLEP): a plain saw would alias into inharmonic partials,
/// which blur the chroma the key estimate reads.
struct Saw {
    phase: f64,
    dt: f64,
}

impl Saw {
    fn new(hz: f64, phase: f64) -> Self {
        Saw { phase, dt: hz / SRF }
    }
    fn step(&mut self) -> f64 {
        let (p, dt) = (self.phase, self.dt);
        let blep = if p < dt {
            let x = p / dt;
            2.0 * x - x * x - 1.0
        } else if p > 1.0 - dt {
            let x = (p - 1.0) / dt;
            x * x + 2.0 * x + 1.0
        } else {
            0.0
        };
        self.phase += dt;
        if self.phase >= 1.0 {
            self.phase -= 1.0;
        }
        2.0 * p - 1.0 - blep
    }
}

/// The harmonics of one note as rotating phasors: one complex multiply a sample instead of
/// a `sin` and an `exp` per harmonic (which made the song slow to build), each harmonic
/// with its own amplitude and fade.
struct Partials {
    /// (re, im) of the phasor, its per-sample rotation (cos, sin), amplitude, per-sample fade.
    osc: Vec<[f64; 6]>,
}

impl Partials {
    /// `spec`: (harmonic number, amplitude, decay time constant in seconds, `f64::INFINITY`
    /// for none). Harmonics above 18 kHz are left out.
    fn new(f: f64, spec: impl IntoIterator<Item = (f64, f64, f64)>) -> Self {
        let osc = spec
            .into_iter()
            .filter(|(h, _, _)| h * f < 18_000.0)
            .map(|(h, amp, decay_s)| {
                let w = TAU * h * f / SRF;
                [1.0, 0.0, w.cos(), w.sin(), amp, (-1.0 / (decay_s * SRF)).exp()]
            })
            .collect();
        Partials { osc }
    }

    fn step(&mut self) -> f64 {
        let mut out = 0.0;
        for o in &mut self.osc {
            out += o[4] * o[1];
            let (re, im) = (o[0] * o[2] - o[1] * o[3], o[0] * o[3] + o[1] * o[2]);
            o[0] = re;
            o[1] = im;
            o[4] *= o[5];
        }
        out
    }
}

/// First difference of white noise: a crude high-pass, the sizzle of hats and cymbals.
fn sizzle(noise: &mut Noise, prev: &mut f64) -> f64 {
    let n = noise.next();
    let hp = n - *prev;
    *prev = n;
    hp
}

// ---- shared drums -------------------------------------------------------------------------

/// Hi-hat: high-passed noise; `decay_s` 0.015 is closed, 0.08 open.
fn hat(s: &mut Studio, t0: f64, gain: f64, decay_s: f64) {
    s.onset(t0);
    let (mut prev, mut fade) = (0.0, Fade::new(decay_s));
    s.mix.add(t0, (6.0 * decay_s).max(0.06), 0.65, |_| gain * sizzle(&mut s.noise, &mut prev) * fade.step());
}

// ---- happy: bright, plucky, staccato ------------------------------------------------------

/// Four-on-the-floor kick: a fast pitch drop (the thump), short decay.
fn pop_kick(s: &mut Studio, t0: f64) {
    s.onset(t0);
    let mut phase = 0.0;
    s.mix.add(t0, 0.3, 0.5, |t| {
        let f = 50.0 + 120.0 * (-t / 0.025).exp();
        phase += TAU * f / SRF;
        0.55 * phase.sin() * (-t / 0.1).exp()
    });
}

/// Clap on 2 and 4: three quick noise bursts (the hands, all within 20 ms: one onset), then
/// a short tail, band-limited around 1-3 kHz.
fn clap(s: &mut Studio, t0: f64) {
    s.onset(t0);
    let (mut prev, mut lp) = (0.0, LowPass::new(3000.0));
    s.mix.add(t0, 0.25, 0.45, |t| {
        let n = lp.step(sizzle(&mut s.noise, &mut prev));
        let bursts: f64 = (0..3).map(|k| t - 0.007 * k as f64).filter(|d| *d >= 0.0).map(|d| (-d / 0.004).exp()).sum();
        n * (0.7 * bursts + 0.5 * (-t / 0.06).exp())
    });
}

/// A plucked string: six harmonics, the higher ones dying faster, as a real pluck's do
/// (bright at the attack, rounder after it). Six, not more: the 7th is a flat seventh,
/// which would blur the key.
fn pluck_tone(f: f64, decay_s: f64) -> Partials {
    Partials::new(f, (1..=6).map(|h| (h as f64, 1.0 / h as f64, decay_s / (h as f64).sqrt())))
}

/// Staccato chord pluck (the happy part's harmony).
fn pluck_chord(s: &mut Studio, t0: f64, notes: &[f64]) {
    s.onset(t0);
    for (i, n) in notes.iter().enumerate() {
        let mut tone = pluck_tone(midi_hz(*n), 0.15);
        s.mix.add(t0, 0.3, 0.3 + 0.2 * i as f64, |t| 0.13 * rise(t, 0.002) * tone.step());
    }
}

/// Plucky bass on every eighth (root and octave in turn).
fn pluck_bass(s: &mut Studio, t0: f64, note: f64) {
    s.onset(t0);
    let mut tone = pluck_tone(midi_hz(note), 0.08);
    s.mix.add(t0, 0.2, 0.5, |t| 0.16 * rise(t, 0.003) * tone.step());
}

/// Bell-like lead (a glockenspiel): a ringing sine whose 2nd-4th harmonics ring briefly,
/// bright at the strike.
fn bell(s: &mut Studio, t0: f64, note: f64) {
    s.onset(t0);
    let mut tone = Partials::new(midi_hz(note), [(1.0, 1.0, 0.3), (2.0, 0.5, 0.06), (3.0, 0.3, 0.04), (4.0, 0.2, 0.03)]);
    s.mix.add(t0, 0.6, 0.6, |t| 0.24 * rise(t, 0.001) * tone.step());
}

/// I, V, IV, V of C major, voice-led around middle C, with the bass root of each. Major
/// chords only: with I-V-vi-IV a 10 s mood window heavy on Am-F read A minor, so the
/// "happy" part showed angry for ten seconds.
const HAPPY_CHORDS: [([f64; 3], f64); 4] =
    [([60.0, 64.0, 67.0], 36.0), ([59.0, 62.0, 67.0], 43.0), ([60.0, 65.0, 69.0], 41.0), ([59.0, 62.0, 67.0], 43.0)];

/// The bell melody, (eighth of the bar, MIDI note) per bar over the four chords: phrase A
/// (arpeggios of the chord on the major scale) and phrase B (higher, stepwise).
const HAPPY_MELODY_A: [&[(usize, f64)]; 4] = [
    &[(0, 76.0), (2, 79.0), (3, 84.0), (5, 79.0), (7, 76.0)],
    &[(0, 74.0), (2, 79.0), (3, 83.0), (5, 79.0), (7, 74.0)],
    &[(0, 72.0), (2, 77.0), (3, 81.0), (5, 77.0), (7, 72.0)],
    &[(0, 71.0), (2, 74.0), (3, 79.0), (5, 77.0), (6, 76.0), (7, 74.0)],
];
const HAPPY_MELODY_B: [&[(usize, f64)]; 4] = [
    &[(0, 79.0), (1, 79.0), (3, 81.0), (4, 79.0), (6, 76.0)],
    &[(0, 74.0), (2, 74.0), (3, 76.0), (4, 79.0), (6, 83.0)],
    &[(0, 84.0), (2, 81.0), (3, 77.0), (5, 81.0), (7, 77.0)],
    &[(0, 83.0), (2, 81.0), (3, 79.0), (4, 77.0), (6, 74.0)],
];
/// The last bar: up the tonic triad to the high C.
const HAPPY_ENDING: &[(usize, f64)] = &[(0, 72.0), (1, 76.0), (2, 79.0), (3, 84.0)];

/// The happy part's 15 bars, (chord, melody) each: I-V-IV-V three times with the melody
/// A A B, then I-V-I, so the part ends on the tonic.
fn happy_plan(bar: usize) -> (usize, &'static [(usize, f64)]) {
    match bar {
        0..=7 => (bar % 4, HAPPY_MELODY_A[bar % 4]),
        8..=11 => (bar % 4, HAPPY_MELODY_B[bar % 4]),
        12 => (0, HAPPY_MELODY_A[0]),
        13 => (1, HAPPY_MELODY_A[1]),
        _ => (0, HAPPY_ENDING),
    }
}

/// One happy bar: everything on the eighth-note grid, and something on every eighth. The
/// last bar stops the hats and claps: without their broadband hits the groove fades from
/// the tempo tracker's memory sooner, so it finds the slow tempo after the break in time.
fn happy_bar(s: &mut Studio, t: f64, beat: f64, bar: usize, last: bool) {
    let eighth = beat / 2.0;
    let (chord, melody) = happy_plan(bar);
    let (notes, root) = HAPPY_CHORDS[chord];
    for e in 0..8 {
        let te = t + e as f64 * eighth;
        if e % 2 == 0 {
            pop_kick(s, te);
        }
        if !last {
            // open hats on the off-beats: the lift of a dance groove
            hat(s, te, if e % 2 == 0 { 0.12 } else { 0.14 }, if e % 2 == 0 { 0.015 } else { 0.08 });
            if e == 2 || e == 6 {
                clap(s, te);
            }
        }
        pluck_bass(s, te, root + if e % 2 == 0 { 0.0 } else { 12.0 });
        if [0, 3, 6].contains(&e) {
            pluck_chord(s, te, &notes);
        }
    }
    for &(e, note) in melody {
        bell(s, t + e as f64 * eighth, note);
    }
}

// ---- break: soft pads ----------------------------------------------------------------------

/// Soft sustained pad with a slow attack: audible, but deliberately not an onset.
fn pad(s: &mut Studio, t0: f64, len: f64, notes: &[f64], gain: f64) {
    for (i, n) in notes.iter().enumerate() {
        let mut tone = Partials::new(midi_hz(*n), [(1.0, 1.0, f64::INFINITY), (2.0, 0.15, f64::INFINITY)]);
        s.mix.add(t0, len, 0.2 + 0.3 * i as f64, |t| gain * rise(t, 0.6) * ((len - t) / 0.4).clamp(0.0, 1.0) * tone.step());
    }
}

/// F, Bb, A: IV of the happy key, then VI and V of D minor, so the break leads into the
/// sad part.
const BREAK_CHORDS: [[f64; 3]; 3] = [[57.0, 60.0, 65.0], [58.0, 62.0, 65.0], [57.0, 61.0, 64.0]];

fn break_bar(s: &mut Studio, t: f64, beat: f64, bar: usize) {
    // Each pad overlaps the next by a little: legato, no gap for an onset to stand out of.
    pad(s, t, 4.0 * beat + 0.3, &BREAK_CHORDS[bar % 3], 0.006);
}

// ---- sad: slow, soft, dark, legato ---------------------------------------------------------

/// Soft kick: a low sine thump with little pitch drop and a muffled thud (noise below
/// ~1 kHz) instead of a click; gentle, but a clear onset on beats 1 and 3.
fn soft_kick(s: &mut Studio, t0: f64) {
    s.onset(t0);
    let mut phase = 0.0;
    let mut lp = LowPass::new(1000.0);
    s.mix.add(t0, 0.5, 0.5, |t| {
        let f = 48.0 + 30.0 * (-t / 0.04).exp();
        phase += TAU * f / SRF;
        let thud = lp.step(s.noise.next()) * (-t / 0.015).exp();
        rise(t, 0.003) * (0.8 * phase.sin() * (-t / 0.18).exp() + 3.0 * thud)
    });
}

/// Rim knock on beats 2 and 4: a woody tone near 1 kHz and a low-passed noise snap (no
/// bright sizzle): dark enough for the sad part, sharp enough to mark the beat. Short, so
/// it adds little to the part's loudness but a clear rise to the onset strength the tempo
/// tracker reads.
fn rim(s: &mut Studio, t0: f64) {
    s.onset(t0);
    let mut lp = LowPass::new(4000.0);
    let mut wood = Partials::new(410.0, [(2.0, 1.0, 0.015), (3.0, 0.6, 0.015)]);
    s.mix.add(t0, 0.1, 0.4, |t| {
        let snap = lp.step(s.noise.next()) * (-t / 0.01).exp();
        0.3 * rise(t, 0.001) * (0.6 * wood.step() + 5.0 * snap)
    });
}

/// Legato lead: a sine with a weak 2nd and 3rd harmonic (dark, flute-like), a slow 80 ms swell
/// (not an onset: every note starts on a beat, where the kick or rim already marks one) and
/// held into the next note.
fn soft_lead(s: &mut Studio, t0: f64, len: f64, note: f64) {
    let mut tone = Partials::new(midi_hz(note), [(1.0, 1.0, f64::INFINITY), (2.0, 0.12, f64::INFINITY), (3.0, 0.04, f64::INFINITY)]);
    s.mix.add(t0, len + 0.15, 0.55, |t| 0.16 * rise(t, 0.08) * ((len + 0.15 - t) / 0.15).clamp(0.0, 1.0) * tone.step());
}

/// Held bass, one note a bar, 40 ms attack (its start is the kick's onset).
fn soft_bass(s: &mut Studio, t0: f64, len: f64, note: f64) {
    let mut tone = Partials::new(midi_hz(note), [(1.0, 1.0, f64::INFINITY), (2.0, 0.2, f64::INFINITY)]);
    s.mix.add(t0, len + 0.1, 0.5, |t| 0.3 * rise(t, 0.04) * ((len + 0.1 - t) / 0.2).clamp(0.0, 1.0) * tone.step());
}

/// i-iv-v-i in D natural minor (Dm Gm Am Dm), with the bass note of each: the tonic triad
/// twice in four bars, so the key reads as D minor (not G minor or F major).
const SAD_CHORDS: [([f64; 3], f64); 4] =
    [([57.0, 62.0, 65.0], 38.0), ([58.0, 62.0, 67.0], 43.0), ([57.0, 60.0, 64.0], 45.0), ([57.0, 62.0, 65.0], 38.0)];

/// The legato melody, (beat of the bar, MIDI note, length in beats) per bar: two phrases on
/// D natural minor leaning on D, F and A, then the tonic held for the last bar.
const SAD_MELODY: [&[(usize, f64, f64)]; 9] = [
    &[(0, 69.0, 2.0), (2, 74.0, 2.0)],
    &[(0, 74.0, 2.0), (2, 70.0, 2.0)],
    &[(0, 72.0, 2.0), (2, 69.0, 2.0)],
    &[(0, 65.0, 2.0), (2, 62.0, 2.0)],
    &[(0, 69.0, 2.0), (2, 77.0, 2.0)],
    &[(0, 74.0, 3.0), (3, 70.0, 1.0)],
    &[(0, 72.0, 2.0), (2, 76.0, 1.0), (3, 72.0, 1.0)],
    &[(0, 74.0, 2.0), (2, 69.0, 2.0)],
    &[(0, 62.0, 4.0)],
];

/// One sad bar: drums on the beats only (nothing between them that could make 160 BPM
/// look like the beat), pad, bass and melody all legato.
fn sad_bar(s: &mut Studio, t: f64, beat: f64, bar: usize) {
    let (chord, root) = SAD_CHORDS[bar % 4];
    for b in 0..4 {
        let tb = t + b as f64 * beat;
        if b % 2 == 0 {
            soft_kick(s, tb);
        } else {
            rim(s, tb);
        }
    }
    pad(s, t, 4.0 * beat + 0.4, &chord, 0.05);
    soft_bass(s, t, 4.0 * beat, root);
    for &(b, note, len) in SAD_MELODY[bar.min(SAD_MELODY.len() - 1)] {
        soft_lead(s, t + b as f64 * beat, len * beat, note);
    }
}

// ---- angry: fast, loud, distorted ----------------------------------------------------------

/// Rock kick: a hard pitch drop with a click on top.
fn rock_kick(s: &mut Studio, t0: f64) {
    s.onset(t0);
    let mut phase = 0.0;
    s.mix.add(t0, 0.25, 0.5, |t| {
        let f = 50.0 + 160.0 * (-t / 0.02).exp();
        phase += TAU * f / SRF;
        phase.sin() * (-t / 0.09).exp() + 0.3 * s.noise.next() * (-t / 0.003).exp()
    });
}

/// Snare: a noise crack and a 190 Hz body.
fn rock_snare(s: &mut Studio, t0: f64, gain: f64) {
    s.onset(t0);
    let mut prev = 0.0;
    s.mix.add(t0, 0.25, 0.42, |t| {
        let n = sizzle(&mut s.noise, &mut prev);
        gain * (0.6 * n * (-t / 0.08).exp() + 0.5 * (TAU * 190.0 * t).sin() * (-t / 0.04).exp())
    });
}

/// Crash cymbal at phrase starts (on a kick, so not an onset of its own).
fn crash(s: &mut Studio, t0: f64) {
    let mut prev = 0.0;
    s.mix.add(t0, 1.0, 0.7, |t| 0.07 * sizzle(&mut s.noise, &mut prev) * (-t / 0.3).exp());
}

/// Distorted power chord (root, fifth, octave; two slightly detuned saws each, as a doubled
/// guitar), driven into a soft clipper and low-passed like a guitar cabinet. `open`: a
/// ringing chord on the beat; else a palm-muted chug (short and softer). `len`: seconds
/// until the next one.
fn power_chord(s: &mut Studio, t0: f64, root: f64, open: bool, len: f64, pan: f64) {
    s.onset(t0);
    let mut saws: Vec<Saw> = [0.0, 7.0, 12.0]
        .iter()
        .flat_map(|iv| {
            let f = midi_hz(root + iv);
            [Saw::new(f * 0.998, 0.1), Saw::new(f * 1.003, 0.6)]
        })
        .collect();
    let mut cab = LowPass::new(8000.0);
    let (decay, gain) = if open { (0.25, 0.3) } else { (0.05, 0.22) };
    let (mut pick, mut body) = (Fade::new(decay), Fade::new(2.0 * decay));
    s.mix.add(t0, len, pan, |t| {
        let x: f64 = saws.iter_mut().map(Saw::step).sum::<f64>() / 6.0;
        // Driving hard into the clipper gives the sustain and the buzz; the envelope after
        // it keeps each attack sharp.
        let dist = soft_clip(8.0 * x * (0.3 + 0.7 * pick.step()));
        gain * rise(t, 0.002) * cab.step(dist) * (0.4 + 0.6 * body.step())
    });
}

/// Hard-clipped saw bass an octave under the riff, on every eighth.
fn dist_bass(s: &mut Studio, t0: f64, note: f64, len: f64) {
    s.onset(t0);
    let mut saw = Saw::new(midi_hz(note), 0.0);
    let (mut lp, mut fade) = (LowPass::new(1200.0), Fade::new(0.3));
    s.mix.add(t0, len, 0.5, |t| 0.35 * rise(t, 0.002) * lp.step((3.0 * saw.step()).clamp(-1.0, 1.0)) * fade.step());
}

/// The four-bar riff in E minor: a power-chord root per beat, E5 A5 E5 C5 | E5 A5 E5 B5 |
/// E5 A5 E5 C5 | A5 B5 C5 B5. Bare fifths carry no third, so the mode comes from what is
/// stressed: E and B (tonic and fifth) most, then A, C and F#; no G5 or D5, whose G and D
/// (tonic and fifth of the relative major) would tip the key to G major. The chord changes
/// on every beat, so the harmony never favours every other beat (which reads as half tempo).
const ANGRY_RIFF: [[f64; 4]; 4] = [[40.0, 45.0, 40.0, 48.0], [40.0, 45.0, 40.0, 47.0], [40.0, 45.0, 40.0, 48.0], [45.0, 47.0, 48.0, 47.0]];

/// One angry bar: kick on 1 and 3, snare on 2 and 4, hats, guitars and bass on every eighth;
/// the last bar a snare fill on every eighth.
fn angry_bar(s: &mut Studio, t: f64, beat: f64, bar: usize, last: bool) {
    let eighth = beat / 2.0;
    if bar.is_multiple_of(4) {
        crash(s, t);
    }
    for e in 0..8 {
        let te = t + e as f64 * eighth;
        let root = ANGRY_RIFF[bar % 4][e / 2];
        let on_beat = e % 2 == 0;
        if e == 0 || e == 4 {
            rock_kick(s, te);
        }
        if e == 2 || e == 6 {
            rock_snare(s, te, 1.0);
        } else if last {
            rock_snare(s, te, 0.6);
        }
        hat(s, te, if on_beat { 0.25 } else { 0.18 }, 0.02);
        power_chord(s, te, root, on_beat, eighth, 0.15);
        power_chord(s, te, root, on_beat, eighth, 0.85);
        dist_bass(s, te, root - 12.0, eighth);
    }
}

/// The final downbeat: kick, crash and a ringing E5.
fn final_hit(s: &mut Studio, t: f64) {
    rock_kick(s, t);
    crash(s, t);
    power_chord(s, t, 40.0, true, TAIL_S, 0.15);
    power_chord(s, t, 40.0, true, TAIL_S, 0.85);
    dist_bass(s, t, 28.0, TAIL_S);
}

/// How long a part's notes may ring past its end (into the next part).
const RING_S: f64 = 2.0;

fn synthesise() -> DemoSong {
    let music_s: f64 = PARTS.iter().map(|p| p.bars as f64 * 4.0 * 60.0 / p.bpm).sum();
    let n = ((music_s + TAIL_S) * SRF) as usize;
    let (mut l, mut r) = (vec![0.0; n], vec![0.0; n]);
    let mut s = Studio { mix: Bus::new(0.0, 0.0, 0.0), noise: Noise(0x1234_5678), onsets: Vec::new() };
    let mut beats = Vec::new();
    let mut tempo_segments: Vec<(f64, f32)> = Vec::new();
    let mut sections = Vec::new();
    let mut t = 0.0f64;
    for (k, part) in PARTS.iter().enumerate() {
        if tempo_segments.last().map(|s| s.1 as f64) != Some(part.bpm) {
            tempo_segments.push((t, part.bpm as f32));
        }
        let beat = 60.0 / part.bpm;
        let start = t;
        s.mix = Bus::new(t, part.bars as f64 * 4.0 * beat + RING_S, part.level_db);
        for bar in 0..part.bars {
            match part.mood {
                Mood::Happy => happy_bar(&mut s, t, beat, bar, bar + 1 == part.bars),
                Mood::Break => break_bar(&mut s, t, beat, bar),
                Mood::Sad => sad_bar(&mut s, t, beat, bar),
                Mood::Angry => angry_bar(&mut s, t, beat, bar, bar + 1 == part.bars),
            }
            beats.extend((0..4).map(|b| t + b as f64 * beat));
            t += 4.0 * beat;
        }
        if k + 1 == PARTS.len() {
            // The song ends on the downbeat after the last bar.
            final_hit(&mut s, t);
            beats.push(t);
        }
        if let Some(drive) = part.drive {
            s.mix.saturate(drive);
        }
        s.mix.mix_into(&mut l, &mut r);
        sections.push(DemoSection { start_s: start, end_s: t, mood: part.mood.name(), bpm: part.bpm as f32, key: part.key });
    }
    let duration = n as f64 / SRF;
    if let Some(last) = sections.last_mut() {
        last.end_s = duration;
    }

    let mut onsets = std::mem::take(&mut s.onsets);
    onsets.sort_by(|a, b| a.total_cmp(b));
    let mut merged: Vec<f64> = Vec::new();
    for o in onsets {
        if merged.last().is_none_or(|&m| o - m > 0.02) {
            merged.push(o);
        }
    }
    let peak = l.iter().chain(r.iter()).fold(0.0f64, |m, v| m.max(v.abs()));
    let gain = if peak > 0.0 { 0.9 / peak } else { 1.0 };
    let mut interleaved = Vec::with_capacity(2 * n);
    for i in 0..n {
        interleaved.push((l[i] * gain) as f32);
        interleaved.push((r[i] * gain) as f32);
    }
    DemoSong {
        audio: DecodedAudio { sample_rate: SR, channels: 2, interleaved },
        beats,
        onsets: merged,
        tempo_segments,
        sections,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RMS of the mono mix between two times.
    fn rms(s: &DemoSong, a: f64, b: f64) -> f64 {
        let mono = s.audio.mono();
        let (i, j) = ((a * SRF) as usize, (b * SRF) as usize);
        (mono[i..j].iter().map(|v| (*v as f64).powi(2)).sum::<f64>() / (j - i) as f64).sqrt()
    }

    fn section(s: &DemoSong, mood: &str) -> DemoSection {
        *s.sections.iter().find(|x| x.mood == mood).unwrap()
    }

    #[test]
    fn demo_song_meets_its_brief() {
        let s = demo_song();
        let d = s.audio.duration_s();
        assert!((80.0..=100.0).contains(&d), "duration {d}");
        assert_eq!(s.audio.channels, 2);
        assert!(s.tempo_segments.len() >= 3, "needs two tempo changes: {:?}", s.tempo_segments);
        assert!(s.audio.interleaved.iter().all(|v| v.is_finite() && v.abs() <= 0.9001));
        // Beats are strictly increasing and match the declared tempo in each section.
        for w in s.beats.windows(2) {
            let ibi = w[1] - w[0];
            let bpm = s.tempo_segments.iter().rev().find(|seg| seg.0 <= w[0] + 1e-9).unwrap().1 as f64;
            assert!((ibi - 60.0 / bpm).abs() < 1e-9, "ibi {ibi} at {}", w[0]);
        }
        // Onsets are sorted, merged, and inside the music.
        assert!(s.onsets.windows(2).all(|w| w[1] - w[0] > 0.02));
        assert!(*s.onsets.last().unwrap() <= *s.beats.last().unwrap() + 1e-9);
    }

    #[test]
    fn demo_song_has_a_quiet_passage() {
        let s = demo_song();
        let brk = section(s, "break");
        let happy = section(s, "happy");
        // Skip the happy part's last notes ringing into the break.
        let quiet = rms(s, brk.start_s + 0.6, brk.end_s - 0.1);
        let loud = rms(s, happy.start_s + 4.0, happy.start_s + 12.0);
        let db = 20.0 * (quiet / loud).log10();
        println!("break {db:.1} dB under the happy groove");
        assert!(db < -25.0, "quiet passage only {db:.1} dB below the groove");
        assert!(quiet > 0.0);
    }

    #[test]
    fn demo_sections_are_contiguous_and_differ_in_loudness_as_designed() {
        let s = demo_song();
        let secs = &s.sections;
        assert_eq!(secs.iter().map(|x| x.mood).collect::<Vec<_>>(), ["happy", "break", "sad", "angry"]);
        assert_eq!(secs[0].start_s, 0.0);
        assert!(secs.windows(2).all(|w| (w[1].start_s - w[0].end_s).abs() < 1e-9 && w[0].end_s > w[0].start_s));
        assert!((secs.last().unwrap().end_s - s.audio.duration_s()).abs() < 1e-6);
        // One tempo segment per tempo section, starting with its section.
        for x in secs {
            let seg = s.tempo_segments.iter().rev().find(|g| g.0 <= x.start_s + 1e-9).unwrap();
            assert_eq!(seg.1, x.bpm, "{} section", x.mood);
        }
        // Loudness: the interior of each mood section (2 s in from its edges).
        let level = |mood: &str| {
            let x = section(s, mood);
            20.0 * rms(s, x.start_s + 2.0, x.end_s.min(*s.beats.last().unwrap()) - 2.0).log10()
        };
        let (happy, sad, angry) = (level("happy"), level("sad"), level("angry"));
        println!("RMS dBFS: happy {happy:.1}, sad {sad:.1}, angry {angry:.1}");
        assert!(angry > happy + 4.0, "angry {angry:.1} dB is not clearly the loudest (happy {happy:.1})");
        assert!((12.0..=18.0).contains(&(happy - sad)), "sad {sad:.1} dB should be 12-18 dB below happy {happy:.1}");
    }

    /// Each mood section on its own reads in the mode and at the tempo it is written in (the
    /// mood labels come from a model still being calibrated, so they are not checked here).
    #[test]
    fn demo_sections_read_in_their_mode_and_tempo() {
        let s = demo_song();
        let mono = s.audio.mono();
        for x in s.sections.iter().filter(|x| x.mood != "break") {
            let (i, j) = ((x.start_s * SRF) as usize, ((x.end_s * SRF) as usize).min(mono.len()));
            let f = crate::mood::song::features_of(&mono[i..j], SR).unwrap();
            let key = f.key.expect("a key in every mood section");
            println!("{}: {} (mode margin {:+.3}), {:.2} BPM", x.mood, key.key.name(), key.mode_margin, f.tempo_bpm);
            let major = key.key.mode == crate::mood::key::Mode::Major;
            assert_eq!(major, x.key.ends_with("major"), "the {} section reads {}, written in {}", x.mood, key.key.name(), x.key);
            assert!((f.tempo_bpm / x.bpm - 1.0).abs() < 0.02, "the {} section reads {} BPM, written at {}", x.mood, f.tempo_bpm, x.bpm);
        }
    }
}
