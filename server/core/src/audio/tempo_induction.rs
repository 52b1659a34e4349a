//! Tempo from the onset-strength signal (OSS): a running, exponentially forgetting
//! autocorrelation, read through a harmonic comb and a tempo prior, with an octave check.
//!
//! * The OSS (spectral flux per onset hop) minus its slow running mean feeds
//!   `acf[L] <- beta * acf[L] + o[n] * o[n-L]` for every lag up to four beats at 60 BPM.
//!   The forgetting time (`memory_s`) sets how fast a tempo change is followed; the cost is
//!   one multiply-add per lag per hop, so memory and time do not grow with the song.
//! * Each candidate tempo is scored by the mean autocorrelation at 1..4 beat lags (fractional
//!   lags interpolated; the acf is lightly smoothed across lags), times a log-normal prior
//!   centred on 120 BPM. The comb gives sub-hop precision (the 4th harmonic quadruples it).
//! * Octave errors: a pulse train at 200 BPM also scores at 100 BPM, and the prior prefers
//!   100. If the autocorrelation at the half-beat lags (0.5, 1.5, 2.5, 3.5 beats) is nearly as
//!   strong as at the whole-beat lags, the faster level has no weaker off-beats, so it is the
//!   beat: the tempo is doubled. Real grooves accent the beat over the off-beat, which keeps
//!   their ratio well below the threshold.
//! * Hysteresis: a 3 s memory lets near-equal candidates (music008's 96 and its 4:3 rival
//!   128 BPM) trade places every few updates, and each change restarts the beat grid. So a
//!   tempo more than 4% from the last one (not an octave of it) must score `switch_margin`
//!   higher to replace it, and a doubling is kept while the half-beat ratio stays within
//!   `double_hold` of the threshold.
//! * Confidence: the comb score at the chosen lag relative to the zero-lag value (a
//!   normalised autocorrelation, 0..1).

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct TempoConfig {
    pub min_bpm: f32,
    pub max_bpm: f32,
    /// Forgetting time constant of the running autocorrelation.
    pub memory_s: f32,
    /// Centre and width (octaves) of the log-normal tempo prior.
    pub prior_bpm: f32,
    pub prior_octaves: f32,
    /// Half-beat / whole-beat autocorrelation ratio above which the tempo is doubled.
    pub double_ratio: f32,
    /// Re-estimate every this many seconds (0.1: 30 estimates per forgetting time; 0.05 gave
    /// the same beat, onset and downbeat scores on all ten test songs for 4.5% more of the
    /// analysis's instructions).
    pub update_s: f32,
    /// Audio needed before a first estimate.
    pub warmup_s: f32,
    /// Below this confidence the previous good tempo is kept.
    pub min_confidence: f32,
    /// A tempo more than 4% from the last estimate (and not an octave of it) replaces it only
    /// when it scores this much higher (a fraction) than the best tempo near the last
    /// estimate: near-equal candidates (a song's 4:3 pulses) do not trade places every update.
    pub switch_margin: f32,
    /// Once doubled, the tempo stays doubled while the half-beat ratio is at least
    /// `double_ratio - double_hold` (hysteresis).
    pub double_hold: f32,
    /// The octave check doubles a tempo only where the double is at most this (BPM): above
    /// it a listener taps the slower level even when the off-beats are as strong (16th-note
    /// grooves around 90-100 BPM, MMA's funk and hip-hop).
    pub double_max_bpm: f32,
    /// Time constant (s) of the running mean taken off the flux before the autocorrelation.
    pub mean_s: f32,
}

impl Default for TempoConfig {
    fn default() -> Self {
        TempoConfig {
            min_bpm: 60.0,
            max_bpm: 200.0,
            memory_s: 3.0,
            prior_bpm: 120.0,
            prior_octaves: 1.5,
            double_ratio: 0.85,
            update_s: 0.1,
            warmup_s: 2.0,
            min_confidence: 0.1,
            switch_margin: 0.1,
            double_hold: 0.1,
            double_max_bpm: 300.0,
            mean_s: 0.25,
        }
    }
}

/// Number of beat harmonics in the comb.
const HARMONICS: usize = 4;

/// One tap of the comb: the acf at a fractional lag, as the two neighbouring lags and their
/// interpolation weights. Beyond the stored range, where the acf reads as 0, the tap points at
/// the two zeros that pad `smooth` with weights 0: it adds +0.0, as the direct formula does,
/// with no branch in the scoring loop.
#[derive(Clone, Copy)]
struct Tap {
    i: usize,
    wa: f64,
    wb: f64,
}

/// A candidate tempo of the search grid with everything about it that does not change from
/// one estimate to the next: its prior and where its comb reads the acf. The search visits
/// the same grid points every update, so computing these once (instead of a log2, an exp, a
/// divide and four floors per candidate per update) gives the same scores, bit for bit.
#[derive(Clone, Copy)]
struct Candidate {
    bpm: f64,
    prior: f64,
    taps: [Tap; HARMONICS],
}

pub struct TempoEstimator {
    cfg: TempoConfig,
    /// OSS frames per second.
    rate: f64,
    /// Mean-removed OSS, newest first from `head`, stored twice (`hist[i] == hist[i + lags]`)
    /// so that `hist[head..head + lags]` is o[n], o[n-1], ... as one contiguous slice.
    hist: Vec<f32>,
    head: usize,
    acf: Vec<f32>,
    /// The smoothed acf (`acf.len()` values), then two zeros for the out-of-range taps.
    smooth: Vec<f64>,
    beta: f64,
    mean: f64,
    mean_k: f64,
    n: u64,
    since_update: u64,
    update_every: u64,
    /// The coarse 0.5 BPM grid.
    coarse: Vec<Candidate>,
    /// The 0.01 BPM grid around the coarse point `refine_for` (rebuilt when the coarse peak moves).
    refine: Vec<Candidate>,
    refine_for: Option<usize>,
    /// Current estimate (the last good one when confidence drops).
    pub bpm: Option<f32>,
    pub confidence: f32,
    /// With [`Self::bpm`]: the tempo before the octave check doubled it (None: not doubled).
    pub undoubled_bpm: Option<f32>,
    /// The last estimate before the octave check.
    held: Option<f64>,
}

impl TempoEstimator {
    pub fn new(rate: f64, cfg: TempoConfig) -> Self {
        let max_lag = (HARMONICS as f64 * rate * 60.0 / cfg.min_bpm as f64).ceil() as usize + 4;
        let lags = max_lag + 1;
        let mut t = TempoEstimator {
            rate,
            hist: vec![0.0; 2 * lags],
            head: 0,
            acf: vec![0.0; max_lag + 1],
            smooth: vec![0.0; max_lag + 1 + 2],
            beta: (-1.0 / (cfg.memory_s as f64 * rate)).exp(),
            mean: 0.0,
            mean_k: 1.0 - (-1.0 / (cfg.mean_s.max(1e-3) as f64 * rate)).exp(),
            n: 0,
            since_update: 0,
            update_every: ((cfg.update_s as f64 * rate).round() as u64).max(1),
            coarse: Vec::new(),
            refine: Vec::new(),
            refine_for: None,
            bpm: None,
            confidence: 0.0,
            undoubled_bpm: None,
            held: None,
            cfg,
        };
        let (lo, hi) = t.search_range();
        let mut b = lo;
        while b <= hi {
            t.coarse.push(t.candidate(b));
            b += 0.5;
        }
        t
    }

    /// Search range: 2% of slack at both ends, so that a song at exactly 200 (or 60) BPM,
    /// whose estimate wobbles by a fraction of a BPM, is not pushed to its octave.
    fn search_range(&self) -> (f64, f64) {
        (self.cfg.min_bpm as f64 * 0.98, self.cfg.max_bpm as f64 * 1.02)
    }

    fn tap(&self, lag: f64) -> Tap {
        let i = lag.floor();
        let f = lag - i;
        let i = i as usize;
        let n = self.acf.len();
        if i + 1 < n { Tap { i, wa: 1.0 - f, wb: f } } else { Tap { i: n, wa: 0.0, wb: 0.0 } }
    }

    fn candidate(&self, bpm: f64) -> Candidate {
        let lag = self.lag_of(bpm);
        Candidate { bpm, prior: self.prior(bpm), taps: std::array::from_fn(|h| self.tap((h + 1) as f64 * lag)) }
    }

    /// [`Self::score`] of a precomputed candidate: the same operations in the same order.
    #[inline(always)]
    fn score_of(smooth: &[f64], c: &Candidate) -> f64 {
        let mut s = 0.0;
        for t in &c.taps {
            let ab = &smooth[t.i..t.i + 2];
            s += ab[0] * t.wa + ab[1] * t.wb;
        }
        (s / HARMONICS as f64).max(0.0) * c.prior
    }

    /// Feeds one OSS value; returns true when the estimate was refreshed.
    pub fn push(&mut self, oss: f32) -> bool {
        self.mean += (oss as f64 - self.mean) * self.mean_k;
        let o = oss as f64 - self.mean;
        let lags = self.acf.len();
        self.head = (self.head + lags - 1) % lags;
        self.hist[self.head] = o as f32;
        self.hist[self.head + lags] = o as f32;
        // acf[L] = beta acf[L] + o[n] o[n-L]; hist[head + L] is o[n-L]: one forward pass that
        // the compiler vectorises.
        let (beta, o32) = (self.beta as f32, o as f32);
        for (a, &h) in self.acf.iter_mut().zip(&self.hist[self.head..self.head + lags]) {
            *a = beta * *a + o32 * h;
        }
        self.n += 1;
        self.since_update += 1;
        if self.since_update >= self.update_every && self.n as f64 >= self.cfg.warmup_s as f64 * self.rate {
            self.since_update = 0;
            self.estimate();
            return true;
        }
        false
    }

    fn lag_of(&self, bpm: f64) -> f64 {
        60.0 * self.rate / bpm
    }

    /// Smoothed acf at a fractional lag (0 beyond the stored range).
    fn at(&self, lag: f64) -> f64 {
        let i = lag.floor();
        let f = lag - i;
        let i = i as usize;
        if i + 1 >= self.acf.len() {
            return 0.0;
        }
        self.smooth[i] * (1.0 - f) + self.smooth[i + 1] * f
    }

    /// Mean acf at lags `(h + offset) * lag` for h = 1..=HARMONICS (offset -0.5 gives half beats).
    fn comb(&self, lag: f64, offset: f64) -> f64 {
        let mut s = 0.0;
        for h in 1..=HARMONICS {
            s += self.at((h as f64 + offset) * lag);
        }
        s / HARMONICS as f64
    }

    /// Largest smoothed acf within one lag of `lag`: pulse trains whose period falls
    /// between hops put their peaks on alternating neighbours.
    fn peak_at(&self, lag: f64) -> f64 {
        self.at(lag - 1.0).max(self.at(lag)).max(self.at(lag + 1.0))
    }

    /// Mean of [`Self::peak_at`] over 1..=HARMONICS beats (offset as in [`Self::comb`]).
    fn peak_comb(&self, lag: f64, offset: f64) -> f64 {
        (1..=HARMONICS).map(|h| self.peak_at((h as f64 + offset) * lag)).sum::<f64>() / HARMONICS as f64
    }

    fn prior(&self, bpm: f64) -> f64 {
        let oct = (bpm / self.cfg.prior_bpm as f64).log2() / self.cfg.prior_octaves as f64;
        (-0.5 * oct * oct).exp()
    }

    /// The direct form of a candidate's score ([`Self::score_of`] is the precomputed one).
    #[cfg(test)]
    fn score(&self, bpm: f64) -> f64 {
        self.comb(self.lag_of(bpm), 0.0).max(0.0) * self.prior(bpm)
    }

    fn estimate(&mut self) {
        // Light smoothing across lags so the comb sees pulse trains that fall between hops
        // (reflected at lag 0, clamped at the last lag; the interior without the index care).
        let n = self.acf.len();
        let a = |i: isize| self.acf[i.unsigned_abs().min(n - 1)] as f64;
        let edge = |i: usize| {
            let k = i as isize;
            (a(k - 2) + 2.0 * a(k - 1) + 3.0 * a(k) + 2.0 * a(k + 1) + a(k + 2)) / 9.0
        };
        if n >= 5 {
            for (s, w) in self.smooth[2..n - 2].iter_mut().zip(self.acf.windows(5)) {
                let w: [f64; 5] = std::array::from_fn(|k| w[k] as f64);
                *s = (w[0] + 2.0 * w[1] + 3.0 * w[2] + 2.0 * w[3] + w[4]) / 9.0;
            }
            for i in [0, 1, n - 2, n - 1] {
                self.smooth[i] = edge(i);
            }
        } else {
            for i in 0..n {
                self.smooth[i] = edge(i);
            }
        }
        let zero = self.smooth[0];
        if zero <= 1e-12 {
            self.confidence = 0.0;
            return;
        }
        let (lo, hi) = self.search_range();
        // coarse grid; every score is >= 0, so the first candidate always takes the lead
        let (mut best_i, mut best_s) = (0, f64::MIN);
        for (i, c) in self.coarse.iter().enumerate() {
            let s = Self::score_of(&self.smooth, c);
            if s > best_s {
                (best_i, best_s) = (i, s);
            }
        }
        let Some(best) = self.coarse.get(best_i).map(|c| c.bpm) else { return };
        // Refine around the coarse peak.
        if self.refine_for != Some(best_i) {
            self.refine.clear();
            let mut b = (best - 0.5).max(lo);
            while b <= (best + 0.5).min(hi) {
                let c = self.candidate(b);
                self.refine.push(c);
                b += 0.01;
            }
            self.refine_for = Some(best_i);
        }
        let (mut fine, mut fine_s) = (best, best_s);
        for c in &self.refine {
            let s = Self::score_of(&self.smooth, c);
            if s > fine_s {
                fine = c.bpm;
                fine_s = s;
            }
        }
        // tempi within 4% of each other count as the same for the hysteresis
        let same = 1.04f64.ln();
        if let Some(h) = self.held.filter(|_| self.cfg.switch_margin > 0.0) {
            // octaves (2:1, 1:2) are left to the octave check below and the harmonic cue
            let r = (fine / h).ln().abs();
            if r > same && (r - std::f64::consts::LN_2).abs() > same {
                // the best tempo within 0.25 BPM of the last estimate
                let (mut near, mut near_s) = (h, f64::MIN);
                for k in -5..=5 {
                    let b = (h + 0.05 * k as f64).clamp(lo, hi);
                    let s = Self::score_of(&self.smooth, &self.candidate(b));
                    if s > near_s {
                        (near, near_s) = (b, s);
                    }
                }
                if fine_s < (1.0 + self.cfg.switch_margin as f64) * near_s {
                    fine = near;
                }
            }
        }
        let mut bpm = fine;
        // doubled before: the tempo reported last is twice this one (doubled by the check, or
        // found there directly)
        let was_doubled = self.bpm.is_some_and(|b| (b as f64 / (2.0 * fine)).ln().abs() <= same);
        if 2.0 * bpm <= hi && 2.0 * bpm <= self.cfg.double_max_bpm as f64 {
            let lag = self.lag_of(bpm);
            let on = self.peak_comb(lag, 0.0);
            let off = self.peak_comb(lag, -0.5);
            let need = self.cfg.double_ratio - if was_doubled { self.cfg.double_hold } else { 0.0 };
            if on > 0.0 && off / on >= need as f64 {
                bpm *= 2.0;
            }
        }
        let conf = (self.comb(self.lag_of(bpm), 0.0) / zero).clamp(0.0, 1.0) as f32;
        self.confidence = conf;
        if conf >= self.cfg.min_confidence {
            self.bpm = Some(bpm as f32);
            self.undoubled_bpm = (bpm != fine).then_some(fine as f32);
            self.held = Some(fine);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn precomputed_candidates_score_bit_for_bit_like_the_direct_formula() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for rate in [172.265625f64, 86.1328125, 187.5] {
            let mut t = TempoEstimator::new(rate, TempoConfig::default());
            // a pulse train with noise, long enough for several estimates
            for n in 0..(6.0 * rate) as usize {
                let pulse = if n % 40 == 0 { 1.0 } else { 0.0 };
                t.push(pulse + rng.random_range(0.0f32..0.2));
            }
            assert!(t.bpm.is_some(), "rate {rate}: no estimate");
            let (lo, hi) = t.search_range();
            let mut checked = 0;
            for c in t.coarse.iter().chain(t.refine.iter()) {
                assert!(c.bpm >= lo && c.bpm <= hi);
                assert_eq!(TempoEstimator::score_of(&t.smooth, c).to_bits(), t.score(c.bpm).to_bits(), "{} BPM", c.bpm);
                checked += 1;
            }
            assert!(checked > 300, "only {checked} candidates");
        }
    }

    /// Pulses (one OSS hop wide) at `bpm_a` with amplitude 1 and, from `mix_from_s`, pulses at
    /// `bpm_b` with amplitude `amp_b` too; returns the estimator after `secs`.
    fn pulses(cfg: TempoConfig, bpm_a: f64, bpm_b: f64, amp_b: f32, mix_from_s: f64, secs: f64) -> TempoEstimator {
        let rate = 172.265625;
        let mut t = TempoEstimator::new(rate, cfg);
        let hit = |n: usize, bpm: f64| {
            let p = 60.0 * rate / bpm;
            let k = (n as f64 / p).round();
            (n as f64 - k * p).abs() < 0.5
        };
        for n in 0..(secs * rate) as usize {
            let mut x = if hit(n, bpm_a) { 1.0 } else { 0.0 };
            if n as f64 >= mix_from_s * rate && hit(n, bpm_b) {
                x += amp_b;
            }
            t.push(x);
        }
        t
    }

    /// The tempo before the octave check.
    fn undoubled(t: &TempoEstimator) -> f64 {
        t.undoubled_bpm.or(t.bpm).unwrap() as f64
    }

    #[test]
    fn a_near_equal_rival_tempo_does_not_take_over_but_a_clear_one_does() {
        let no_margin = TempoConfig { switch_margin: 0.0, ..TempoConfig::default() };
        // 96 BPM alone, then a slightly weaker 128 BPM train joins (the 4:3 rival of
        // music008); with the prior (centred on 120) the two score within a few per cent
        let t = pulses(no_margin, 96.0, 128.0, 0.8, 10.0, 30.0);
        assert!((undoubled(&t) - 128.0).abs() < 1.5, "without the margin: {} BPM (the case must favour 128 a little)", undoubled(&t));
        let t = pulses(TempoConfig::default(), 96.0, 128.0, 0.8, 10.0, 30.0);
        assert!((undoubled(&t) - 96.0).abs() < 1.0, "with the margin: {} BPM", undoubled(&t));
        // a rival twice as strong wins anyway
        let t = pulses(TempoConfig::default(), 96.0, 128.0, 2.0, 10.0, 30.0);
        assert!((undoubled(&t) - 128.0).abs() < 1.5, "a clear rival: {} BPM", undoubled(&t));
    }

    #[test]
    fn once_doubled_a_slightly_weaker_off_beat_keeps_the_doubling() {
        // 100 BPM beats, off-beat eighths as strong for 10 s (doubled to 200), then at
        // `later` of the beats' strength; an OSS rate with a whole number of hops per beat
        // (104) keeps the half-beat ratio steady
        let run = |cfg: TempoConfig, later: f32| {
            let rate = 100.0 / 60.0 * 104.0;
            let mut t = TempoEstimator::new(rate, cfg);
            for n in 0..(30.0 * rate) as usize {
                let a = if (n as f64) < 10.0 * rate { 1.0 } else { later };
                t.push(match n % 104 {
                    0 => 1.0,
                    52 => a,
                    _ => 0.0,
                });
            }
            t.bpm.unwrap()
        };
        let no_hold = TempoConfig { double_hold: 0.0, ..TempoConfig::default() };
        // a = 0.53: the ratio settles at 0.84 (measured), between double_ratio - double_hold
        // (0.75) and double_ratio (0.85)
        assert!((run(no_hold, 0.53) - 100.0).abs() < 1.0, "without the hold: {}", run(no_hold, 0.53));
        assert!((run(TempoConfig::default(), 0.53) - 200.0).abs() < 2.0, "with the hold: {}", run(TempoConfig::default(), 0.53));
        // a clearly weaker off-beat (ratio about 0.5) undoubles either way
        assert!((run(TempoConfig::default(), 0.25) - 100.0).abs() < 1.0, "a weak off-beat: {}", run(TempoConfig::default(), 0.25));
    }
}
