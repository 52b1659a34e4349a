//! Causal downbeat and metre estimate: how many beats a bar holds (2, 3 or 4) and which beat
//! position starts it.
//!
//! At every beat the tracker closes the beat interval that just ended and, two beats later
//! (when the interval after it is known too), scores the beat with five cues, each divided by
//! its own running mean so that none dominates by scale:
//! * **chroma change**: a 12-bin chroma of the interval's mean log spectrum (the onset
//!   detector's own spectrum, no extra FFT; bins of 60-2000 Hz folded to their nearest pitch
//!   class) against the interval before: 1 - cosine. Chords change at bar lines;
//! * **two-beat chroma change**: the same over the two intervals after the beat against the
//!   two before, which a passing note or a drum fill moves less;
//! * **low accent**: the strongest rise of the bins below [`DownbeatConfig::low_hz`] from two
//!   hops before the beat through the first quarter of its interval: the kick and the bass
//!   note land on the first beat of a bar;
//! * **accent** (the same over all bins) and **harmony** (the mean change of the whole log
//!   spectrum), off by default: drums dominate both, and a snare on 2 and 4 changes the
//!   spectrum as much as a chord on 1 (measured on the tune half, docs/analysis.md).
//!
//! For each metre m in {2, 3, 4} and each position k < m, a decaying mean of the score of the
//! beats with index = k (mod m) is kept. A metre's evidence is the margin of its best position
//! over its second best, times the metre's prior ([`DownbeatConfig::prior_2`],
//! [`DownbeatConfig::prior_3`]; 4/4 has 1). Why the margin over the second and not over the
//! mean: a 4/4 bar with a strong first and a weaker third beat puts a clear winner on both
//! 2-position phases, while its 4-position profile has only a modest gap between 1 and 3; a
//! true 2/4 shows no gap at all between positions 0 and 2 of the 4-profile, which the margin
//! sees and a best-minus-mean would not. A prior on 2 below 1 settles the 2-versus-4
//! ambiguity (both score F 0.67 when wrong) towards the more common metre.
//!
//! The metre and the position move only when the new choice beats the current one by
//! `switch_margin`, so a bar does not flip on one ambiguous beat. Measured on the development
//! corpus in docs/analysis.md.

use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// The longest bar the tracker considers (and the frame's `bar_phase` describes).
pub const MAX_BEATS_PER_BAR: usize = 4;
/// The bar length before any evidence (and the one sequencer patterns are written in).
pub const DEFAULT_BEATS_PER_BAR: usize = 4;
const METRES: [usize; 3] = [2, 3, 4];
/// Pitched range of the chroma (Hz).
const CHROMA_HZ: (f32, f32) = (60.0, 2000.0);

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DownbeatConfig {
    /// Memory of the evidence in 4-beat bars (each mean decays by exp(-1/(4 memory)) per beat).
    pub memory_bars: f32,
    /// How much larger another position's (or metre's) evidence must be before the bar moves
    /// there.
    pub switch_margin: f32,
    /// Weights of the five cues in a beat's score (0 leaves a cue out).
    pub chroma_weight: f32,
    pub chroma2_weight: f32,
    pub low_accent_weight: f32,
    pub accent_weight: f32,
    pub harmony_weight: f32,
    /// Upper edge (Hz) of the bins of the low accent.
    pub low_hz: f32,
    /// Priors of 2/4 and 3/4 against 4/4 (0 turns a metre off; both 0 = 4/4 only).
    pub prior_2: f32,
    pub prior_3: f32,
    /// How much larger another metre's evidence must be before the bar length changes.
    pub metre_margin: f32,
    /// Beats heard before the metre may leave 4/4.
    pub min_beats: u32,
}

impl Default for DownbeatConfig {
    fn default() -> Self {
        DownbeatConfig {
            memory_bars: 8.0,
            switch_margin: 1.1,
            chroma_weight: 1.0,
            chroma2_weight: 1.0,
            low_accent_weight: 1.0,
            accent_weight: 0.0,
            harmony_weight: 0.0,
            low_hz: 300.0,
            prior_2: 0.7,
            prior_3: 0.7,
            metre_margin: 1.5,
            min_beats: 12,
        }
    }
}

/// A decaying mean of the score per bar position, for one metre.
#[derive(Clone, Copy, Default)]
struct Profile {
    sum: [f64; MAX_BEATS_PER_BAR],
    weight: [f64; MAX_BEATS_PER_BAR],
}

impl Profile {
    fn mean(&self, k: usize) -> f64 {
        if self.weight[k] > 0.0 {
            self.sum[k] / self.weight[k]
        } else {
            0.0
        }
    }

    /// Best position of an m-beat bar and its margin over the second best.
    fn best(&self, m: usize) -> (usize, f64) {
        let mut best = 0;
        for k in 1..m {
            if self.mean(k) > self.mean(best) {
                best = k;
            }
        }
        let second = (0..m).filter(|&k| k != best).map(|k| self.mean(k)).fold(f64::MIN, f64::max);
        (best, self.mean(best) - second)
    }
}

/// Running mean of one cue (starts at its first value).
#[derive(Clone, Copy, Default)]
struct Norm {
    mean: f64,
    seen: bool,
}

/// Below this running mean a cue says nothing (a cosine distance of rounding noise, or the
/// rise of a constant spectrum, must not be scaled up to the size of a chord change).
const CUE_FLOOR: f64 = 1e-3;

impl Norm {
    fn scaled(&mut self, x: f64, keep: f64) -> f64 {
        if !self.seen {
            self.mean = x;
            self.seen = true;
        } else {
            self.mean = keep * self.mean + (1.0 - keep) * x;
        }
        if self.mean > CUE_FLOOR {
            x / self.mean
        } else {
            0.0
        }
    }
}

/// What one closed beat interval leaves for the scores.
#[derive(Clone, Copy)]
struct Closed {
    chroma: [f32; 12],
    accent: f32,
    low_accent: f32,
    harmony: f64,
}

fn cosine_distance(a: &[f32; 12], b: &[f32; 12]) -> f64 {
    let (mut ab, mut aa, mut bb) = (0.0f64, 0.0f64, 0.0f64);
    for (x, y) in a.iter().zip(b) {
        ab += (*x as f64) * (*y as f64);
        aa += (*x as f64) * (*x as f64);
        bb += (*y as f64) * (*y as f64);
    }
    if aa > 0.0 && bb > 0.0 {
        1.0 - ab / (aa * bb).sqrt()
    } else {
        0.0
    }
}

fn add12(a: &[f32; 12], b: &[f32; 12]) -> [f32; 12] {
    std::array::from_fn(|i| a[i] + b[i])
}

pub struct DownbeatTracker {
    cfg: DownbeatConfig,
    decay: f64,
    /// Pitch class of each log-spectrum value (-1 outside [`CHROMA_HZ`]).
    pitch_class: Vec<i8>,
    /// Values of the log spectrum below `low_hz` (the first ones: it is in rising frequency).
    low_bins: usize,
    /// Sum of the log spectra of the hops since the last beat, and their count.
    sum: Vec<f32>,
    count: u32,
    /// The previous hop's low bins, and the onset flux and low flux of each hop since the last
    /// beat; the last two hops' low flux and flux of the interval before.
    prev_low: Vec<f32>,
    flux: Vec<f32>,
    low_flux: Vec<f32>,
    tail: [f32; 2],
    low_tail: [f32; 2],
    /// Mean spectrum of the previous beat interval (empty until one was closed).
    prev: Vec<f32>,
    /// The last four closed intervals, oldest first.
    closed: VecDeque<Closed>,
    norms: [Norm; 5],
    profiles: [Profile; 3],
    /// Beats emitted so far (the next beat gets this index, as `Beat::index` does).
    beats: i64,
    /// Beats per bar now, and the beat position (index mod `metre`) that starts a bar.
    metre: usize,
    slot: usize,
}

impl DownbeatTracker {
    /// `hz`: the centre frequency of each value of the log spectra [`Self::hop`] gets, rising.
    pub fn new(hz: &[f32], cfg: DownbeatConfig) -> Self {
        let bins = hz.len();
        let pitch_class = hz
            .iter()
            .map(|&f| if f >= CHROMA_HZ.0 && f <= CHROMA_HZ.1 { (12.0 * (f / 440.0).log2()).round().rem_euclid(12.0) as i8 } else { -1 })
            .collect();
        let low_bins = hz.iter().take_while(|&&f| f < cfg.low_hz).count().clamp(1, bins.max(1));
        DownbeatTracker {
            decay: (-1.0 / (cfg.memory_bars.max(0.1) as f64 * DEFAULT_BEATS_PER_BAR as f64)).exp(),
            cfg,
            pitch_class,
            low_bins,
            sum: vec![0.0; bins],
            count: 0,
            prev_low: Vec::with_capacity(low_bins),
            flux: Vec::with_capacity(256),
            low_flux: Vec::with_capacity(256),
            tail: [0.0; 2],
            low_tail: [0.0; 2],
            prev: Vec::with_capacity(bins),
            closed: VecDeque::with_capacity(5),
            norms: [Norm::default(); 5],
            profiles: [Profile::default(); 3],
            beats: 0,
            metre: DEFAULT_BEATS_PER_BAR,
            slot: 0,
        }
    }

    /// One onset hop's log spectrum and onset flux.
    pub fn hop(&mut self, log_spectrum: &[f32], flux: f32) {
        for (s, &x) in self.sum.iter_mut().zip(log_spectrum) {
            *s += x;
        }
        self.count += 1;
        let low = &log_spectrum[..self.low_bins.min(log_spectrum.len())];
        let rise = if self.prev_low.len() == low.len() {
            low.iter().zip(&self.prev_low).map(|(x, p)| (x - p).max(0.0)).sum::<f32>() / low.len().max(1) as f32
        } else {
            0.0
        };
        self.prev_low.clear();
        self.prev_low.extend_from_slice(low);
        if self.flux.len() < 4096 {
            self.flux.push(if flux.is_finite() { flux } else { 0.0 });
            self.low_flux.push(if rise.is_finite() { rise } else { 0.0 });
        }
    }

    fn prior(&self, m: usize) -> f64 {
        match m {
            2 => self.cfg.prior_2 as f64,
            3 => self.cfg.prior_3 as f64,
            _ => 1.0,
        }
    }

    /// A beat was emitted: closes the interval since the previous one.
    pub fn beat(&mut self) {
        let index = self.beats;
        self.beats += 1;
        if self.count == 0 {
            // no hop between two beats: the history no longer lines up with beat indices
            self.closed.clear();
            return;
        }
        let inv = 1.0 / self.count as f32;
        self.sum.iter_mut().for_each(|s| *s *= inv);
        // the accents of the beat that opened this interval: from two hops before it (the
        // tail of the interval before) through the first quarter of its own
        let head = self.flux.len().div_ceil(4).max(1).min(self.flux.len());
        let peak = |tail: &[f32; 2], v: &[f32]| tail.iter().chain(&v[..head]).copied().fold(0.0f32, f32::max);
        let (accent, low_accent) = (peak(&self.tail, &self.flux), peak(&self.low_tail, &self.low_flux));
        let mut chroma = [0.0f32; 12];
        for (&pc, &x) in self.pitch_class.iter().zip(&self.sum) {
            if pc >= 0 {
                chroma[pc as usize] += x;
            }
        }
        // off by default (weight 0): then not computed
        let harmony = if self.cfg.harmony_weight != 0.0 && self.prev.len() == self.sum.len() {
            self.sum.iter().zip(&self.prev).map(|(a, b)| (a - b).abs() as f64).sum::<f64>() / self.sum.len().max(1) as f64
        } else {
            0.0
        };
        if self.closed.len() == 4 {
            self.closed.pop_front();
        }
        self.closed.push_back(Closed { chroma, accent, low_accent, harmony });
        if self.closed.len() == 4 && index >= 2 {
            // closed[i] is the interval opened by beat index - 4 + i: score beat index - 2
            let c = &self.closed;
            let chroma1 = cosine_distance(&c[2].chroma, &c[1].chroma);
            let chroma2 = cosine_distance(&add12(&c[2].chroma, &c[3].chroma), &add12(&c[0].chroma, &c[1].chroma));
            let cues = [chroma1, chroma2, c[2].low_accent as f64, c[2].accent as f64, c[2].harmony];
            if cues.iter().all(|x| x.is_finite()) {
                self.score(index - 2, cues);
            }
        }
        let keep_tail = |v: &[f32]| {
            let n = v.len();
            [if n >= 2 { v[n - 2] } else { 0.0 }, if n >= 1 { v[n - 1] } else { 0.0 }]
        };
        self.tail = keep_tail(&self.flux);
        self.low_tail = keep_tail(&self.low_flux);
        std::mem::swap(&mut self.prev, &mut self.sum);
        self.sum.resize(self.prev.len(), 0.0);
        self.sum.iter_mut().for_each(|s| *s = 0.0);
        self.count = 0;
        self.flux.clear();
        self.low_flux.clear();
    }

    fn score(&mut self, beat: i64, cues: [f64; 5]) {
        let keep = self.decay;
        let c = &self.cfg;
        let weights = [c.chroma_weight, c.chroma2_weight, c.low_accent_weight, c.accent_weight, c.harmony_weight];
        let mut s = 0.0;
        for ((w, norm), x) in weights.into_iter().zip(self.norms.iter_mut()).zip(cues) {
            if w != 0.0 {
                s += w as f64 * norm.scaled(x, keep);
            }
        }
        for (p, &m) in self.profiles.iter_mut().zip(&METRES) {
            let k = beat.rem_euclid(m as i64) as usize;
            for j in 0..m {
                p.sum[j] *= keep;
                p.weight[j] *= keep;
            }
            p.sum[k] += s;
            p.weight[k] += 1.0;
        }
        self.choose();
    }

    fn profile(&self, m: usize) -> &Profile {
        &self.profiles[METRES.iter().position(|&x| x == m).unwrap_or(METRES.len() - 1)]
    }

    fn choose(&mut self) {
        let margin = self.cfg.switch_margin as f64;
        if self.beats >= self.cfg.min_beats as i64 {
            let margin = self.cfg.metre_margin as f64;
            let evidence = |m: usize| self.prior(m) * self.profile(m).best(m).1;
            let current = evidence(self.metre);
            let mut pick = self.metre;
            for m in METRES {
                let e = evidence(m);
                if self.prior(m) > 0.0 && e > 0.0 && e > margin * current.max(0.0) && e > evidence(pick) {
                    pick = m;
                }
            }
            if pick != self.metre {
                self.metre = pick;
                self.slot = self.profile(pick).best(pick).0;
                return;
            }
        }
        let p = self.profile(self.metre);
        let (best, _) = p.best(self.metre);
        // a position not scored yet has no mean to lose against
        let all_heard = p.weight[..self.metre].iter().all(|&w| w > 0.0);
        if all_heard && best != self.slot && p.mean(best) > margin * p.mean(self.slot) {
            self.slot = best;
        }
    }

    /// Position of beat `index` inside its bar, 0 = downbeat.
    pub fn bar_position(&self, index: i64) -> i64 {
        (index - self.slot as i64).rem_euclid(self.metre as i64)
    }

    /// Beat index mod [`Self::beats_per_bar`] of the downbeats.
    pub fn slot(&self) -> usize {
        self.slot
    }

    /// Beats per bar now (2, 3 or 4).
    pub fn beats_per_bar(&self) -> usize {
        self.metre
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Beats 0..n, as in the analyzer: beat b is emitted, then the hops of the interval
    /// [b, b+1) arrive, then beat b+1 closes that interval. The spectrum has a bass bin (100 Hz)
    /// and three pitched ones (A, C, E); `chord(b)` fills the pitched ones over the whole
    /// interval, `accent(b)` is the first hop's bass level and flux (0.1 in the other hops).
    fn run(cfg: DownbeatConfig, n: i64, chord: impl Fn(i64) -> [f32; 3], accent: impl Fn(i64) -> f32) -> DownbeatTracker {
        let mut d = DownbeatTracker::new(&[100.0, 440.0, 523.25, 659.25], cfg);
        d.beat(); // beat 0
        for b in 0..n {
            for h in 0..10 {
                let (low, flux) = if h == 0 { (accent(b), accent(b)) } else { (0.1, 0.1) };
                let [x, y, z] = chord(b);
                d.hop(&[low, x, y, z], flux);
            }
            d.beat(); // beat b + 1
        }
        d
    }

    const CHORDS: [[f32; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

    #[test]
    fn the_bar_starts_where_the_spectrum_changes_every_fourth_beat() {
        // chords change at beats 2, 6, 10, ...
        let d = run(DownbeatConfig::default(), 40, |b| CHORDS[((b + 2) / 4 % 3) as usize], |_| 1.0);
        assert_eq!((d.beats_per_bar(), d.slot()), (4, 2));
        assert_eq!(d.bar_position(42), 0);
        assert_eq!(d.bar_position(43), 1);
    }

    #[test]
    fn no_change_anywhere_keeps_the_first_beat_as_the_bar_start() {
        let d = run(DownbeatConfig::default(), 20, |_| [0.5, 0.5, 0.0], |_| 1.0);
        assert_eq!((d.beats_per_bar(), d.slot()), (4, 0));
        let d = run(DownbeatConfig::default(), 20, |_| [0.0; 3], |_| 0.0); // silence
        assert_eq!((d.beats_per_bar(), d.slot()), (4, 0));
    }

    fn all_metres() -> DownbeatConfig {
        DownbeatConfig { prior_2: 0.7, prior_3: 1.0, ..DownbeatConfig::default() }
    }

    #[test]
    fn chords_every_third_beat_make_a_three_beat_bar() {
        // chords change at beats 1, 4, 7, ...; the first beat of each bar is also louder
        let d = run(all_metres(), 48, |b| CHORDS[((b + 2) / 3 % 3) as usize], |b| if b % 3 == 1 { 2.0 } else { 1.0 });
        assert_eq!((d.beats_per_bar(), d.slot()), (3, 1));
        // and the 4/4-only tracker cannot say so
        let only4 = DownbeatConfig { prior_2: 0.0, prior_3: 0.0, ..DownbeatConfig::default() };
        let d4 = run(only4, 48, |b| CHORDS[((b + 2) / 3 % 3) as usize], |b| if b % 3 == 1 { 2.0 } else { 1.0 });
        assert_eq!(d4.beats_per_bar(), 4);
    }

    #[test]
    fn a_strong_first_and_weaker_third_beat_stays_a_four_beat_bar() {
        // chords change every 4 beats from beat 0; accents 2 on beat 1 of the bar, 1.5 on 3
        let accent = |b: i64| match b % 4 {
            0 => 2.0,
            2 => 1.5,
            _ => 1.0,
        };
        let d = run(all_metres(), 64, |b| CHORDS[(b / 4 % 3) as usize], accent);
        assert_eq!((d.beats_per_bar(), d.slot()), (4, 0));
    }

    #[test]
    fn the_same_accent_every_second_beat_makes_a_two_beat_bar() {
        let d = run(all_metres(), 48, |b| CHORDS[((b + 1) / 2 % 3) as usize], |b| if b % 2 == 1 { 2.0 } else { 1.0 });
        assert_eq!(d.beats_per_bar(), 2);
        assert_eq!(d.bar_position(47), 0);
    }
}
