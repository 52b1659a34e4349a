//! Harmonic change as a metrical-level and phase cue (after Goto & Muraoka's chord-change
//! cue): chords and bass notes change on the beat far more often than on the off-beat, so a
//! chroma-change signal sampled on the two half-beat grids of a candidate tempo tells which of
//! them holds the beats, where onset strength alone may point at the off-beat.
//!
//! Used only to second-guess the tempo estimator's octave doubling: where the autocorrelation
//! doubles a tempo `T0` (its off-beats are as strong as its beats, so the beat could be the
//! eighth note) but the harmony changes clearly more on one of `T0`'s two half-beat grids than
//! on the other, the beat is at `T0`, on that grid. A song whose tempo is not doubled is never
//! touched, nor is one without a clear harmonic contrast (click tracks, drum loops).
//!
//! The signal: a 12-bin chroma of a Hann FFT of about 93 ms every two onset hops, from the
//! bins in 60-2000 Hz (pitched instruments; each bin to its nearest pitch class),
//! unit-normalised; change = 1 - cosine(chroma now, chroma 80 ms before). The FFT runs on the
//! signal decimated to about 5.5 kHz ([`super::decimate`]): at 44.1 kHz 512 points at an
//! eighth of the rate, the same 10.8 Hz bins as 4096 points at the full rate, for an eighth
//! of the work (the 4096-point transform and its chroma were a third of the analysis). A grid
//! position's change is the largest change in the 150 ms after it (the window ends after the
//! note). All of it is causal: the analyzer feeds it hop by hop and asks only about the past.
//!
//! The chroma is computed lazily. Every chroma frame's input samples are kept for as far
//! back as [`HarmonicCue::judge`] can ask (about 14 s), but they are decimated and their FFT,
//! chroma and change computed only when it asks about a doubled tempo, for the frames it
//! reads. The decimation filters are FIR, so an output depends only on a bounded stretch of
//! input: restarted from fresh filters that much earlier (`lead` frames), the pipeline gives
//! the same bits as one that ran from the stream's start. A song whose tempo is never doubled
//! (most of them) computes none of it, and a doubled one computes each frame once, as before.
//! Run eagerly, the chroma was 50 M and the decimation 31 M of the 639 M instructions
//! `analyze()` took for music000; the price is the kept input, 2.5 MB at 44.1 kHz.

use super::decimate::{factor_for, Decimator};
use super::spectrum::Spectrum;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct HarmonyConfig {
    /// Off: the tempo estimator's doubling stands as it is.
    pub enabled: bool,
    /// A doubled tempo is halved when the mean change on one half-beat grid of the undoubled
    /// tempo is at least `contrast` times that on the other (a click track at 200 BPM reaches
    /// 1.23: a click's noise burst changes the chroma too, a little differently on the two
    /// grids, which sit differently on the chroma hops) ...
    pub contrast: f32,
    /// ... and stays halved until the contrast falls below `release` (hysteresis).
    pub release: f32,
    /// How many beats of the undoubled tempo (back from the last beat) are compared.
    pub beats: usize,
    /// A longer comparison, over `long_beats` beats, halves at the lower `long_contrast`: a
    /// small difference that persists over many beats is evidence, where the click track's
    /// differences cancel (its grids sample the chroma hops in a cycle: contrast up to 1.32
    /// over 12 beats, at most 1.05 over 24). Once halved, the release is judged on the
    /// longest comparison the history allows.
    pub long_beats: usize,
    pub long_contrast: f32,
    /// Below this mean change on both grids there is no harmonic evidence (silence, drums).
    pub min_change: f32,
    /// To start halving, the grid with more change must also have the larger change at this
    /// fraction of the beats compared (a sign test: 9 of 12 happens by chance with
    /// probability 0.07 where neither grid is favoured).
    pub min_wins: f32,
}

impl Default for HarmonyConfig {
    fn default() -> Self {
        HarmonyConfig { enabled: true, contrast: 1.3, release: 1.05, beats: 12, long_beats: 24, long_contrast: 1.15, min_change: 0.02, min_wins: 0.75 }
    }
}

/// Seconds between two chroma frames compared by the change signal.
const LAG_S: f64 = 0.08;
/// A position's change is the largest in this many seconds after it.
const AFTER_S: f64 = 0.15;
/// Pitched range of the chroma.
const LO_HZ: f32 = 60.0;
const HI_HZ: f32 = 2000.0;
/// The decimated rate keeps at least this much (2.5 x [`HI_HZ`]: room for the low-pass's
/// transition band between 2000 Hz and the first frequency that folds onto it).
const MIN_RATE_HZ: f64 = 5000.0;
/// Stopband of the decimation filter (chroma is a coarse feature: aliases 60 dB down do not
/// move it).
const STOP_DB: f64 = 60.0;

/// What the harmonic cue says about the beat at the undoubled tempo.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verdict {
    /// The beat is at the undoubled tempo.
    pub halve: bool,
    /// The last emitted beat lies on the grid with less change: the beat is half an
    /// undoubled period away from it.
    pub off_phase: bool,
}

pub struct HarmonicCue {
    cfg: HarmonyConfig,
    sample_rate: f64,
    decimator: Decimator,
    /// A fresh copy of the filters, for restarts.
    pristine: Decimator,
    /// The input of the last `raw_frames` chroma frames (`frame_samples` each; frame `j` in
    /// slot `j % raw_frames`).
    raw: Vec<f32>,
    raw_frames: usize,
    /// Decimated samples since the pipeline's last (re)start, counted from the stream start.
    decimated: u64,
    /// The newest `spectrum.size()` decimated samples (ring).
    low: Vec<f32>,
    /// Decimated samples per chroma frame (`frame_samples / factor`, exact).
    per_frame: u64,
    /// Scratch: a chroma frame's new decimated samples.
    fresh: Vec<f32>,
    /// The filter's delay in seconds: a chroma frame describes the audio this much before
    /// its end.
    delay_s: f64,
    spectrum: Spectrum,
    /// (bin, pitch class) of every bin in the pitched range.
    bins: Vec<(usize, u8)>,
    /// Onset hops per chroma frame, and samples per chroma frame.
    every: u32,
    frame_samples: f64,
    hops: u64,
    /// The last `lag + 1` chroma vectors (ring), for the change against `lag` frames back.
    chroma: Vec<[f32; 12]>,
    lag: usize,
    /// Change per chroma frame (ring, a power of two long), and the number of frames so far.
    change: Vec<f32>,
    frames: u64,
    /// Frames before `done` went through the pipeline since its last (re)start; those from
    /// `valid_from` on have their change in `change`, and `chroma` holds the chroma of the
    /// `lag + 1` frames before `done`.
    done: u64,
    valid_from: u64,
    /// How many frames back `judge` can ask about, and how many frames a restart needs
    /// before its changes are exact (the filters' memory, the FFT window, the change lag).
    reach: u64,
    lead: u64,
    halved: bool,
}

impl HarmonicCue {
    /// `hop`: onset hop in samples; `max_period_s`: the longest undoubled beat period asked about.
    pub fn new(sample_rate: u32, hop: usize, max_period_s: f64, cfg: HarmonyConfig) -> Self {
        let sr = sample_rate as f64;
        let n = 1usize << ((0.093 * sr).log2().round().clamp(8.0, 16.0) as u32);
        let every = ((0.0116 * sr / hop as f64).round() as u32).max(1);
        let frame_samples = (every as usize * hop) as f64;
        let bin_hz = sr / n as f64;
        let factor = factor_for(sr, MIN_RATE_HZ, n / 256);
        let decimator = Decimator::new(sr, factor, HI_HZ as f64, STOP_DB);
        let n_low = n / factor;
        let bins = (1..n_low / 2)
            .filter_map(|k| {
                let hz = k as f64 * bin_hz;
                ((LO_HZ as f64..=HI_HZ as f64).contains(&hz))
                    .then(|| (k, ((12.0 * (hz / 440.0).log2()).round() as i64).rem_euclid(12) as u8))
            })
            .collect();
        let lag = ((LAG_S * sr / frame_samples).round() as usize).max(1);
        let keep = (((cfg.beats.max(cfg.long_beats) as f64 + 1.0) * max_period_s + 1.0) * sr / frame_samples).ceil() as usize;
        let fs = frame_samples as usize;
        // the hop (a power of two, at least 1/16 of a window near 23 ms) is longer than the
        // factor (a power of two of at most sr / 5000 samples), so it is a multiple of it at
        // every rate and hop accepted (a unit test checks them all)
        assert!(fs.is_multiple_of(factor), "a chroma frame is a whole number of decimated samples");
        let per_frame = fs / factor;
        // frames until a restarted filter chain's outputs are exact: each stage remembers its
        // last len - 1 inputs, at its own rate (a stage's input sample spans 2^k raw ones)
        let memory: usize = decimator.stage_lengths().iter().enumerate().map(|(k, len)| (len + 1) << k).sum();
        let warm = memory.div_ceil(fs) + 1;
        let win = n_low.div_ceil(per_frame);
        let lead = warm + win + lag;
        let raw_frames = keep + lead + 1;
        HarmonicCue {
            cfg,
            sample_rate: sr,
            pristine: decimator.clone(),
            raw: vec![0.0; raw_frames * fs],
            raw_frames,
            decimated: 0,
            low: vec![0.0; n_low],
            per_frame: per_frame as u64,
            fresh: Vec::with_capacity(per_frame),
            delay_s: decimator.delay() as f64 / sr,
            decimator,
            spectrum: Spectrum::new(n_low),
            bins,
            every,
            frame_samples,
            hops: 0,
            chroma: vec![[0.0; 12]; lag + 1],
            lag,
            change: vec![0.0; keep.next_power_of_two()],
            frames: 0,
            done: 0,
            valid_from: 0,
            reach: keep as u64,
            lead: lead as u64,
            halved: false,
        }
    }

    /// Samples of audio each chroma frame reads (the analyzer's ring must hold this many):
    /// the new samples since the last frame (the decimation filters keep their own history).
    pub fn window(&self) -> usize {
        self.frame_samples as usize
    }

    pub fn config(&self) -> &HarmonyConfig {
        &self.cfg
    }

    /// Called once per onset hop; returns true when it wants the newest [`Self::window`]
    /// samples for a chroma frame (pass them to [`Self::frame`]).
    pub fn hop(&mut self) -> bool {
        self.hops += 1;
        self.cfg.enabled && self.hops.is_multiple_of(self.every as u64)
    }

    /// One chroma frame's samples, the newest (`older` then `newer`, as the analyzer's ring
    /// holds them), ending at stream time `frames * frame_samples`: stored; decimation and
    /// chroma wait until [`Self::judge`] needs them.
    /// Slices that do not add up to [`Self::window`] are taken as silence (the stream's
    /// start, before a whole window has been heard).
    pub fn frame(&mut self, older: &[f32], newer: &[f32]) {
        let w = self.window();
        let slot = (self.frames as usize % self.raw_frames) * w;
        let dst = &mut self.raw[slot..slot + w];
        if older.len() + newer.len() == w {
            dst[..older.len()].copy_from_slice(older);
            dst[older.len()..].copy_from_slice(newer);
        } else {
            dst.fill(0.0);
        }
        self.frames += 1;
    }

    /// Brings the change of frames `from..frames` (those within reach) up to date: continues
    /// the pipeline where it stopped, or restarts it from fresh filters `lead` frames before
    /// `from` when it stopped further back than that or started after `from`.
    fn compute_from(&mut self, from: u64) {
        let from = from.max(self.frames.saturating_sub(self.reach));
        if from < self.valid_from || from > self.done + self.lead {
            let start = from.saturating_sub(self.lead);
            self.decimator = self.pristine.clone();
            self.low.fill(0.0);
            self.chroma.fill([0.0; 12]);
            self.decimated = start * self.per_frame;
            self.done = start;
            // from the stream's start the pipeline is the one that ran from the start
            self.valid_from = if start == 0 { 0 } else { start + self.lead };
        }
        while self.done < self.frames {
            self.process(self.done);
            self.done += 1;
        }
    }

    /// Decimates frame `j`'s stored input and, unless it only warms the filters up, computes
    /// its chroma and change (`j - lag` went through just before).
    fn process(&mut self, j: u64) {
        let w = self.window();
        let slot = (j as usize % self.raw_frames) * w;
        self.fresh.clear();
        self.decimator.push(&self.raw[slot..slot + w], &mut self.fresh);
        let n = self.low.len();
        for &y in &self.fresh {
            self.low[(self.decimated as usize) & (n - 1)] = y;
            self.decimated += 1;
        }
        if j + (self.lag as u64) < self.valid_from {
            return; // neither this frame's change nor any change it enters is exact yet
        }
        let split = (self.decimated as usize) & (n - 1);
        let (newer_low, older_low) = self.low.split_at(split);
        let mags = self.spectrum.compute_from(older_low, newer_low);
        let mut c = [0.0f32; 12];
        for &(k, pc) in &self.bins {
            c[pc as usize] += mags[k];
        }
        let norm = c.iter().map(|x| x * x).sum::<f32>().sqrt();
        if norm > 1e-9 {
            c.iter_mut().for_each(|x| *x /= norm);
        } else {
            c = [0.0; 12];
        }
        let slots = self.chroma.len();
        let now = (j as usize) % slots;
        self.chroma[now] = c;
        // the slot `lag` frames back is the one after `now` in a ring of lag + 1
        let then = &self.chroma[(now + 1) % slots];
        let past_norm = then.iter().map(|x| x * x).sum::<f32>();
        let ch = if j >= self.lag as u64 && norm > 1e-9 && past_norm > 0.5 {
            1.0 - c.iter().zip(then).map(|(a, b)| a * b).sum::<f32>()
        } else {
            0.0
        };
        let m = self.change.len() - 1;
        self.change[(j as usize) & m] = ch.max(0.0);
    }

    /// Stream time (s) at which chroma frame `j` ends.
    fn end_time(&self, j: u64) -> f64 {
        (j + 1) as f64 * self.frame_samples / self.sample_rate
    }

    /// The first frame that ends at or after `t` (frame j ends at `end_time(j)` in the
    /// stream, but describes the audio `delay_s` earlier).
    fn first_frame(&self, t: f64) -> u64 {
        let per = self.frame_samples / self.sample_rate;
        (((t + self.delay_s) / per).ceil() - 1.0).max(0.0) as u64
    }

    /// Largest change of the frames ending in `[t, t + AFTER_S]`, or None if they are not all
    /// in the stored history yet (or any more).
    fn at(&self, t: f64) -> Option<f32> {
        let j0 = self.first_frame(t);
        let per = self.frame_samples / self.sample_rate;
        let t = t + self.delay_s;
        let j1 = ((t + AFTER_S) / per).floor() as i64 - 1;
        let oldest = self.frames.saturating_sub(self.reach);
        if j1 < j0 as i64 || j1 as u64 >= self.frames || j0 < oldest {
            return None;
        }
        debug_assert!(self.end_time(j0) >= t - 1e-9);
        debug_assert!(j0 >= self.valid_from && (j1 as u64) < self.done, "frames asked for were computed");
        let m = self.change.len() - 1;
        Some((j0..=j1 as u64).map(|j| self.change[(j as usize) & m]).fold(0.0, f32::max))
    }

    /// Verdict on a doubled tempo, asked when a beat is emitted: `last_beat` is its time,
    /// `undoubled_s` the undoubled period. The grids compared are `last_beat - k P` and
    /// `last_beat - k P + P / 2` for k = 1..=beats. Not doubled (or no evidence yet): no halving.
    pub fn judge(&mut self, last_beat: f64, undoubled_s: Option<f64>) -> Verdict {
        let keep = Verdict { halve: false, off_phase: false };
        let Some(p) = undoubled_s.filter(|_| self.cfg.enabled) else {
            self.halved = false;
            return keep;
        };
        let (short, long) = (self.cfg.beats, self.cfg.long_beats.max(self.cfg.beats));
        // the oldest frame read below is the first one of the oldest grid position
        self.compute_from(self.first_frame(last_beat - long as f64 * p));
        let mut sums = Sums::default();
        let mut short_sums = None;
        for k in 1..=long {
            let t = last_beat - k as f64 * p;
            match (self.at(t), self.at(t + 0.5 * p)) {
                (Some(a), Some(b)) => sums.add(a, b),
                // not enough history for the short comparison: no new verdict yet
                _ if k <= short => return Verdict { halve: self.halved, off_phase: false },
                // enough for the short one only
                _ => break,
            }
            if k == short {
                short_sums = Some(sums);
            }
        }
        let short_sums = short_sums.expect("the loop reaches the short comparison or returns");
        let long_sums = (sums.n == long).then_some(sums);
        // the release and the phase come from the longest comparison available
        let widest = long_sums.unwrap_or(short_sums);
        if widest.on.max(widest.off) < self.cfg.min_change as f64 * widest.n as f64 {
            self.halved = false;
            return keep;
        }
        self.halved = decide(&self.cfg, self.halved, &short_sums, long_sums.as_ref());
        Verdict { halve: self.halved, off_phase: self.halved && widest.off > widest.on }
    }
}

/// Whether the tempo is (or stays) halved, from the short comparison and, when the history
/// holds it, the long one. Halving needs either comparison to pass its contrast with the
/// grid of the larger mean also winning `min_wins` of the beats (a few large changes, a
/// click's noise or one fill, can lift a mean, not a majority); staying halved needs only
/// the release contrast, on the longest comparison available.
fn decide(cfg: &HarmonyConfig, halved: bool, short: &Sums, long: Option<&Sums>) -> bool {
    if halved {
        return long.unwrap_or(short).contrast() >= cfg.release as f64;
    }
    let passes = |s: &Sums, need: f32| s.contrast() >= need as f64 && s.wins() >= cfg.min_wins as f64;
    passes(short, cfg.contrast) || long.is_some_and(|l| passes(l, cfg.long_contrast))
}

/// Running sums of the change on the two half-beat grids over the beats compared so far.
#[derive(Debug, Clone, Copy, Default)]
struct Sums {
    on: f64,
    off: f64,
    on_wins: usize,
    off_wins: usize,
    n: usize,
}

impl Sums {
    fn add(&mut self, a: f32, b: f32) {
        self.on += a as f64;
        self.off += b as f64;
        self.on_wins += usize::from(a > b);
        self.off_wins += usize::from(b > a);
        self.n += 1;
    }

    /// The larger grid mean over the smaller.
    fn contrast(&self) -> f64 {
        self.on.max(self.off) / self.on.min(self.off).max(1e-9)
    }

    /// The share of the beats at which the grid with the larger mean had the larger change.
    fn wins(&self) -> f64 {
        (if self.on >= self.off { self.on_wins } else { self.off_wins }) as f64 / self.n.max(1) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tone whose pitch changes every `period` seconds at `phase`, held in between.
    fn chord_changes(sr: u32, secs: f64, period: f64, phase: f64) -> Vec<f32> {
        let notes = [261.63f64, 392.0, 329.63, 440.0];
        (0..(secs * sr as f64) as usize)
            .map(|i| {
                let t = i as f64 / sr as f64;
                let k = ((t - phase) / period).floor().rem_euclid(notes.len() as f64) as usize;
                (0.3 * (2.0 * std::f64::consts::PI * notes[k] * t).sin()) as f32
            })
            .collect()
    }

    const SR: u32 = 44_100;
    const HOP: usize = 256;

    /// A cue with default settings (undoubled periods up to 1 s) that has heard `x`, hop by hop.
    fn cue_after(x: &[f32]) -> HarmonicCue {
        let mut cue = HarmonicCue::new(SR, HOP, 1.0, HarmonyConfig::default());
        let n = cue.window();
        for end in (HOP..=x.len()).step_by(HOP) {
            if cue.hop() {
                // before a whole window has been heard: zero magnitudes, no change
                if end >= n { cue.frame(&x[end - n..end], &[]) } else { cue.frame(&[], &[]) }
            }
        }
        cue
    }

    #[test]
    fn changes_on_one_half_beat_grid_halve_the_tempo_and_name_the_phase() {
        // pitch changes every 0.6 s (100 BPM) at 0.1 s past the grid
        let x = chord_changes(SR, 14.0, 0.6, 0.1);
        let mut cue = cue_after(&x);
        let now = x.len() as f64 / SR as f64;
        // a beat on the change grid: halve, in phase
        let on_grid = 0.1 + ((now - 0.5 - 0.1) / 0.6).floor() * 0.6;
        assert_eq!(cue.judge(on_grid, Some(0.6)), Verdict { halve: true, off_phase: false });
        // a beat half a period off: halve, off phase
        let mut cue2 = cue_after(&x);
        assert_eq!(cue2.judge(on_grid - 0.3, Some(0.6)), Verdict { halve: true, off_phase: true });
        // not doubled: nothing to judge
        assert!(!cue.judge(on_grid, None).halve);
    }

    /// Sums over `n` beats with contrast `ratio`, the on grid larger at `wins` of them (and
    /// no change on either grid at the others, so they neither win nor move the ratio).
    fn sums(n: usize, ratio: f32, wins: usize) -> Sums {
        let mut s = Sums::default();
        for k in 0..n {
            if k < wins { s.add(0.2 * ratio, 0.2) } else { s.add(0.0, 0.0) }
        }
        assert!((s.contrast() - ratio as f64).abs() < 1e-5 && s.n == n);
        s
    }

    #[test]
    fn a_small_contrast_halves_only_when_it_persists_over_the_long_comparison() {
        let cfg = HarmonyConfig::default();
        assert_eq!((cfg.beats, cfg.long_beats, cfg.contrast, cfg.long_contrast), (12, 24, 1.3, 1.15));
        let short = sums(12, 1.2, 10);
        // 1.2 over 12 beats is below the short contrast: no verdict until the long history exists
        assert!(!decide(&cfg, false, &short, None));
        // ... and over 24 beats it passes the long one, with a clear majority
        assert!(decide(&cfg, false, &short, Some(&sums(24, 1.2, 20))));
        // a long contrast without a majority does not
        assert!(!decide(&cfg, false, &short, Some(&sums(24, 1.2, 14))));
        // a large contrast over the short comparison halves at once
        assert!(decide(&cfg, false, &sums(12, 1.4, 10), None));
        // once halved, the long comparison decides the release
        assert!(decide(&cfg, true, &sums(12, 1.01, 6), Some(&sums(24, 1.06, 13))));
        assert!(!decide(&cfg, true, &sums(12, 1.2, 10), Some(&sums(24, 1.04, 13))));
        assert!(decide(&cfg, true, &sums(12, 1.06, 7), None));
    }

    #[test]
    fn changes_on_both_half_beat_grids_leave_the_doubled_tempo() {
        // pitch changes every 0.3 s: both half-beat grids of 0.6 s change alike
        let x = chord_changes(SR, 14.0, 0.3, 0.1);
        let mut cue = cue_after(&x);
        let now = x.len() as f64 / SR as f64;
        let beat = 0.1 + ((now - 0.5 - 0.1) / 0.6).floor() * 0.6;
        assert_eq!(cue.judge(beat, Some(0.6)), Verdict { halve: false, off_phase: false });
    }

    #[test]
    fn a_mean_lifted_by_a_few_beats_without_a_majority_leaves_the_doubled_tempo() {
        let p = 0.6;
        let judge_with = |min_wins: f32| {
            let mut cue = HarmonicCue::new(SR, HOP, 1.0, HarmonyConfig { min_wins, ..HarmonyConfig::default() });
            // 21 s of history with the same change everywhere...
            cue.frames = (21.0 * SR as f64 / cue.frame_samples) as u64;
            cue.done = cue.frames;
            cue.change.iter_mut().for_each(|c| *c = 0.1);
            // ... but three beats of the on-beat grid (k = 1..=3 back from 20 s) change a lot
            let last = 20.0;
            let per = cue.frame_samples / cue.sample_rate;
            let m = cue.change.len() - 1;
            for k in 1..=3 {
                let t = last - k as f64 * p + cue.delay_s;
                let (j0, j1) = ((t / per).ceil() as u64 - 1, ((t + AFTER_S) / per).floor() as u64 - 1);
                (j0..=j1).for_each(|j| cue.change[(j as usize) & m] = 0.5);
            }
            cue.judge(last, Some(p))
        };
        // mean on the on-beat grid (3 x 0.5 + 9 x 0.1) / 12 = 0.2, twice the off-beat mean
        assert!(judge_with(0.0).halve, "the mean contrast alone halves");
        // it wins 3 of 12 comparisons (the rest tie): not a majority
        assert!(!judge_with(HarmonyConfig::default().min_wins).halve);
    }

    #[test]
    fn lazily_computed_changes_equal_the_ones_computed_frame_by_frame_bit_for_bit() {
        // a cue that computes every frame as it arrives, and one asked only now and then
        // (with gaps longer than its reach, so it restarts, and short ones, so it continues)
        let x = chord_changes(SR, 40.0, 0.45, 0.07);
        let mut eager = HarmonicCue::new(SR, HOP, 1.0, HarmonyConfig::default());
        let mut lazy = HarmonicCue::new(SR, HOP, 1.0, HarmonyConfig::default());
        let n = eager.window();
        let asks = [3.1, 3.4, 21.0, 21.6, 22.2, 39.9];
        let mut next_ask = 0;
        let mut checked = 0;
        for end in (HOP..=x.len()).step_by(HOP) {
            for cue in [&mut eager, &mut lazy] {
                if cue.hop() {
                    if end >= n { cue.frame(&x[end - n..end], &[]) } else { cue.frame(&[], &[]) }
                }
            }
            eager.compute_from(0);
            let now = end as f64 / SR as f64;
            if next_ask < asks.len() && now >= asks[next_ask] {
                next_ask += 1;
                let (a, b) = (eager.judge(now - 0.2, Some(0.45)), lazy.judge(now - 0.2, Some(0.45)));
                assert_eq!(a, b, "verdict at {now:.2} s");
                let m = lazy.change.len() - 1;
                for j in lazy.valid_from.max(lazy.frames.saturating_sub(lazy.reach))..lazy.frames {
                    let (e, l) = (eager.change[(j as usize) & m], lazy.change[(j as usize) & m]);
                    assert_eq!(e.to_bits(), l.to_bits(), "frame {j} at {now:.2} s");
                    checked += 1;
                }
            }
        }
        assert_eq!(next_ask, asks.len());
        assert!(checked > 2000, "only {checked} frames compared");
        assert!(lazy.valid_from > 0, "the lazy cue restarted (and skipped frames)");
        assert!(eager.change.iter().any(|&c| c > 0.1), "the signal changes the chroma");
    }

    #[test]
    fn every_accepted_sample_rate_gives_whole_decimated_frames() {
        // HarmonicCue::new asserts it; the analyzer accepts 8-192 kHz and 1-16 onset hops per
        // window (powers of two)
        for sr in (8_000..=192_000).step_by(1_000).chain([11_025, 22_050, 44_100, 88_200, 176_400]) {
            for hops_per_window in [1, 2, 4, 8, 16] {
                let hop = super::super::onset::onset_hop(sr, hops_per_window);
                let cue = HarmonicCue::new(sr, hop, 1.0, HarmonyConfig::default());
                assert_eq!(cue.per_frame * cue.pristine.factor() as u64, cue.frame_samples as u64, "{sr} Hz, {hops_per_window} hops");
            }
        }
    }

    #[test]
    fn silence_gives_no_harmonic_evidence() {
        let x = vec![0.0f32; 14 * SR as usize];
        let mut cue = cue_after(&x);
        assert!(!cue.judge(13.0, Some(0.6)).halve);
    }
}
