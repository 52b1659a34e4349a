//! Causal onset detection: spectral flux on adaptively whitened log magnitudes, half-wave
//! rectified, against an adaptive threshold (a multiple of the median of the recent flux plus
//! a floor).
//!
//! The detector runs on its own hop (5.8 ms at 44.1 kHz by default: a quarter of the 23 ms
//! window, see [`onset_hop`] and [`OnsetConfig::hops_per_window`]), independent of the frame
//! rate, so onset times are precise even at 30 fps. A peak at hop
//! `c` is confirmed one hop later (the flux must have stopped rising), so the detection delay
//! is one hop plus the window's own delay; the reported onset time corrects for both (see
//! [`OnsetDetector::time_offset_s`]).

use super::fast_ln;
use super::spectrum::Spectrum;
use serde::{Deserialize, Serialize};

/// Onset-detector settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct OnsetConfig {
    /// Gain inside the log compression `ln(1 + gain * |X|)` of the flux the tempo and beat
    /// trackers read (0 < gain <= 1e9).
    pub log_gain: f32,
    /// Threshold = `floor + ratio * median(flux over the last median_window_s)`.
    pub threshold_ratio: f32,
    pub threshold_floor: f32,
    pub median_window_s: f32,
    /// ... or `floor + average_ratio * mean(flux over the previous 100 ms)` when larger.
    pub average_ratio: f32,
    /// Minimum time between two onsets.
    pub min_interval_s: f32,
    /// Hops per analysis window (a power of two, 1-16): the window is about 23 ms (the power
    /// of two nearest 4 x 5.8 ms, 1024 samples at 44.1/48 kHz) and the hop this fraction of
    /// it. 4 (5.8 ms hops) by default; 2 (11.6 ms) makes the whole analysis about 1.4x faster
    /// but reports onsets and beats later and less precisely (docs/analysis.md, "The onset
    /// hop").
    pub hops_per_window: u32,
    /// Frequency range of the bins that vote (Hz).
    pub lo_hz: f32,
    pub hi_hz: f32,
    /// Adaptive whitening of the flux the peak picker reads (Stowell & Plumbley 2007): each
    /// bin's magnitude is divided by a memory of its own recent peak, which falls by 60 dB in
    /// `whiten_s` seconds (0 turns whitening off: the picker then reads the trackers' flux)
    /// and never below `whiten_floor` (the level below which a bin counts as silent), then
    /// compressed by `ln(1 + whiten_gain * x)`. A soft note in a bin that has been quiet then
    /// rises as far as a loud one. The trackers keep the plain flux: they need the accents
    /// (a kick louder than a hi-hat) that whitening evens out. The whitened spectrum pools
    /// adjacent bins in pairs (the larger of the two: 86 Hz at 44.1 kHz), which halves its
    /// cost; on the dev songs it picks as well as every bin (onset F 0.975 against 0.973).
    pub whiten_s: f32,
    pub whiten_floor: f32,
    pub whiten_gain: f32,
    /// Upper edge (Hz) of the bass band whose flux [`FluxStep::bass`] reports beside the
    /// broadband flux: the voting bins from `lo_hz` up to this (kick drums and bass notes,
    /// which mark the beat where hi-hats and strums fill every off-beat as strongly).
    pub bass_hz: f32,
    /// Spectral tilt of the flux the trackers read: each voting bin's rise weighs
    /// `(f / 1 kHz)^-tilt` (weights scaled to a mean of 1). 0 = every bin alike, so that the
    /// bins above 2 kHz, seven eighths of them, hold seven eighths of the vote and a bright
    /// open hi-hat outvotes a kick; 1 = every octave alike. The peak picker's whitened flux
    /// is not tilted.
    pub tilt: f32,
    /// The threshold's floor also grows with the flux's long-run level: `threshold_floor +
    /// floor_mean_ratio * mean(picking flux over about floor_mean_s)`. A fixed floor that
    /// keeps noise out of a loud mix is above every soft attack of a quiet choir; a floor
    /// that follows the music's own level is not. 0 = the fixed floor alone.
    pub floor_mean_ratio: f32,
    pub floor_mean_s: f32,
}

impl Default for OnsetConfig {
    fn default() -> Self {
        OnsetConfig {
            log_gain: 1000.0,
            threshold_ratio: 1.2,
            threshold_floor: 0.015,
            median_window_s: 0.3,
            average_ratio: 1.0,
            min_interval_s: 0.05,
            hops_per_window: 4,
            lo_hz: 30.0,
            hi_hz: 16_000.0,
            whiten_s: 3.0,
            whiten_floor: 1e-4,
            whiten_gain: 10.0,
            bass_hz: 200.0,
            tilt: 0.0,
            floor_mean_ratio: 0.3,
            floor_mean_s: 5.0,
        }
    }
}

/// The onset window in samples: four times the power of two nearest 5.8 ms (1024 at
/// 44.1/48 kHz).
pub fn onset_window(sample_rate: u32) -> usize {
    let target = sample_rate as f64 * 0.0058;
    let p = target.log2().round().clamp(5.0, 12.0) as u32;
    4 << p
}

/// Hop of the onset detector in samples: the window over `hops_per_window`
/// ([`OnsetConfig::hops_per_window`], a power of two, validated).
pub fn onset_hop(sample_rate: u32, hops_per_window: u32) -> usize {
    onset_window(sample_rate) / hops_per_window.max(1) as usize
}

/// One detected onset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Onset {
    /// Estimated true time in seconds.
    pub time: f64,
    /// Flux above the threshold at the peak.
    pub strength: f32,
}

/// Output of one detector hop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FluxStep {
    /// Raw flux of this hop (the onset-strength signal the tempo tracker reads).
    pub flux: f32,
    /// The peak picker's flux (whitened, see [`OnsetConfig::whiten_s`]) above its adaptive
    /// threshold, >= 0.
    pub above: f32,
    /// An onset confirmed at this hop (its peak was the previous hop).
    pub onset: Option<Onset>,
    /// The peak picker's flux before its threshold (the whitened flux; `flux` when whitening
    /// is off): soft attacks rise in it as far as loud ones.
    pub white: f32,
    /// The flux of the bass band alone ([`OnsetConfig::bass_hz`]), on the same scale as
    /// `flux` (a mean over its bins).
    pub bass: f32,
}

/// Spectral flux of one log-compressed spectrum: the mean rectified rise of `ln(1 + gain·x)`
/// over the spectrum two hops back, max-filtered over 3 bins.
struct LogFlux {
    gain: f32,
    /// Log spectra of the last two hops (ring of 2), the reference is the older one.
    prev: [Vec<f32>; 2],
    /// The slot of `prev` that holds the newest log spectrum.
    newest: usize,
    /// Scratch: this hop's log spectrum, swapped into `prev` when done (no copy).
    cur: Vec<f32>,
    /// Per bin: the rectified rise of this hop over the reference (scratch).
    rise: Vec<f32>,
    /// Per-bin weights of the flux (mean 1), or None for the plain mean.
    weights: Option<Vec<f32>>,
}

impl LogFlux {
    fn new(bins: usize, gain: f32) -> Self {
        LogFlux { gain, prev: [vec![0.0; bins], vec![0.0; bins]], newest: 0, cur: vec![0.0; bins], rise: vec![0.0; bins], weights: None }
    }

    /// The mean rise of the first `bins` bins at the last step.
    fn band_mean(&self, bins: usize) -> f32 {
        let n = bins.min(self.rise.len());
        if n == 0 {
            return 0.0;
        }
        let m = self.rise[..n].iter().sum::<f32>() / n as f32;
        if m.is_finite() { m } else { 0.0 }
    }

    /// The log spectrum of the last step (zeros before the first).
    fn latest(&self) -> &[f32] {
        &self.prev[self.newest]
    }

    /// Flux of `mags` (one value per voting bin, >= 0); `slot` (the hop count mod 2) names
    /// the stored spectrum two hops back, which this one then replaces.
    fn step(&mut self, mags: &[f32], slot: usize) -> f32 {
        let gain = self.gain;
        // the argument is >= 1 (gain > 0 is validated): in fast_ln's range
        let log = |m: f32| fast_ln::ln(1.0 + gain * m);
        // Difference against the spectrum two hops back, max-filtered over 3 bins (as in
        // SuperFlux): noise and vibrato wiggle from hop to hop and bin to bin, so they no
        // longer read as rises, while a real attack still rises in every bin.
        let reference = &self.prev[slot];
        let n = self.cur.len().min(mags.len());
        // rise[k] = max(cur[k] - max(ref[k-1..=k+1]), 0), edges clamped. Both spectra are
        // logs of values >= 1 (finite, >= 0), so a plain comparison gives f32::max's value
        // and the loop vectorises. The log and the rise are one pass over the bins.
        let mx = |a: f32, b: f32| if a > b { a } else { b };
        let rise = |cur: f32, l: f32, c: f32, r: f32| {
            let d = cur - mx(mx(c, l), r);
            if d > 0.0 { d } else { 0.0 }
        };
        let (cur, out) = (&mut self.cur[..n], &mut self.rise[..n]);
        if n == 1 {
            cur[0] = log(mags[0]);
            out[0] = rise(cur[0], reference[0], reference[0], reference[0]);
        } else if n > 1 {
            cur[0] = log(mags[0]);
            out[0] = rise(cur[0], reference[0], reference[0], reference[1]);
            let inner = out[1..n - 1].iter_mut().zip(cur[1..n - 1].iter_mut()).zip(&mags[1..n - 1]);
            let refs = reference[..n - 2].iter().zip(&reference[1..n - 1]).zip(&reference[2..n]);
            for (((o, c), &m), ((&l, &mid), &r)) in inner.zip(refs) {
                *c = log(m);
                *o = rise(*c, l, mid, r);
            }
            cur[n - 1] = log(mags[n - 1]);
            out[n - 1] = rise(cur[n - 1], reference[n - 2], reference[n - 1], reference[n - 1]);
        }
        // summed in eight lanes (an in-order sum of ~370 values was one long dependency chain)
        let flux = match &self.weights {
            Some(w) => self.rise[..n].iter().zip(w).map(|(r, w)| r * w).sum::<f32>() / n as f32,
            None => super::lanes::sum(&self.rise[..n]) / n as f32,
        };
        std::mem::swap(&mut self.prev[slot], &mut self.cur);
        self.newest = slot;
        if flux.is_finite() { flux } else { 0.0 }
    }
}

/// Adaptive whitening: each pair of bins over a memory of its own recent peak.
struct Whitening {
    /// Per-hop factor of the peak memory.
    decay: f32,
    floor: f32,
    peaks: Vec<f32>,
    /// This hop's whitened magnitudes, one per pair of voting bins, in [0, 1].
    white: Vec<f32>,
    flux: LogFlux,
}

impl Whitening {
    fn apply(&mut self, mags: &[f32]) {
        let (d, fl) = (self.decay, self.floor);
        // the larger of each pair (an odd last bin stands alone); a plain comparison, so the
        // loop vectorises (magnitudes are finite and >= 0)
        let pairs = mags.chunks_exact(2);
        if let (Some(w), [last]) = (self.white.last_mut(), pairs.remainder()) {
            *w = *last;
        }
        for (w, m) in self.white.iter_mut().zip(pairs) {
            *w = if m[1] > m[0] { m[1] } else { m[0] };
        }
        // peak = max(|X|, floor, decay * peak): the floor (> 0, validated) keeps the quotient
        // finite and in [0, 1]
        for (w, p) in self.white.iter_mut().zip(self.peaks.iter_mut()) {
            let m = *w;
            let peak = m.max(fl).max(d * *p);
            *p = peak;
            *w = m / peak;
        }
    }
}

pub struct OnsetDetector {
    cfg: OnsetConfig,
    spectrum: Spectrum,
    hop: usize,
    sample_rate: u32,
    /// The voting bins `lo_bin..hi_bin` (each is one value of the log spectrum).
    lo_bin: usize,
    hi_bin: usize,
    /// Voting bins in the bass band (from `lo_bin`).
    bass_bins: usize,
    /// The flux of the plain log spectrum (the trackers' onset strength).
    accent: LogFlux,
    /// The whitened flux the peak picker reads, when `whiten_s` > 0.
    whitening: Option<Whitening>,
    /// Ring of recent picking-flux values for the median.
    recent: Vec<f32>,
    recent_pos: usize,
    /// The same values kept sorted (by `total_cmp`): one value leaves and one enters per
    /// hop, so the median is read off instead of selected from a copy every hop.
    sorted: Vec<f32>,
    /// Ring of the flux over the last ~100 ms, for the moving-average part of the threshold.
    short: Vec<f32>,
    short_pos: usize,
    /// Flux of the last hops, oldest first: [n-5, ..., n-1].
    flux_hist: [f32; 5],
    thr_prev: f32,
    /// Running mean of the picking flux (for the floor), and its per-hop factor.
    long_mean: f32,
    long_k: f32,
    hops: u64,
    last_onset: f64,
    time_offset_s: f64,
}

impl OnsetDetector {
    pub fn new(sample_rate: u32, cfg: OnsetConfig) -> Self {
        let hop = onset_hop(sample_rate, cfg.hops_per_window);
        let win = onset_window(sample_rate);
        let bin_hz = sample_rate as f32 / win as f32;
        let lo = ((cfg.lo_hz / bin_hz).ceil() as usize).max(1);
        let hi = ((cfg.hi_hz / bin_hz).floor() as usize).min(win / 2).max(lo + 1);
        let bins = hi - lo;
        let med_len = ((cfg.median_window_s as f64 * sample_rate as f64 / hop as f64).round() as usize).max(3);
        OnsetDetector {
            cfg,
            spectrum: Spectrum::new(win),
            hop,
            sample_rate,
            accent: {
                let mut f = LogFlux::new(bins, cfg.log_gain);
                if cfg.tilt != 0.0 {
                    let w: Vec<f32> = (lo..hi).map(|k| (k as f32 * bin_hz / 1000.0).powf(-cfg.tilt)).collect();
                    let mean = w.iter().sum::<f32>() / w.len() as f32;
                    f.weights = Some(w.iter().map(|x| x / mean).collect());
                }
                f
            },
            whitening: (cfg.whiten_s > 0.0).then(|| Whitening {
                // 60 dB (a factor 1e-3) in whiten_s
                decay: 10f32.powf(-3.0 * hop as f32 / sample_rate as f32 / cfg.whiten_s),
                floor: cfg.whiten_floor,
                peaks: vec![0.0; bins.div_ceil(2)],
                white: vec![0.0; bins.div_ceil(2)],
                flux: LogFlux::new(bins.div_ceil(2), cfg.whiten_gain),
            }),
            lo_bin: lo,
            hi_bin: hi,
            bass_bins: ((cfg.bass_hz / bin_hz).floor() as usize + 1).saturating_sub(lo).min(bins),
            recent: vec![0.0; med_len],
            recent_pos: 0,
            sorted: vec![0.0; med_len],
            short: vec![0.0; ((0.1 * sample_rate as f64 / hop as f64).round() as usize).max(2)],
            short_pos: 0,
            flux_hist: [0.0; 5],
            thr_prev: f32::INFINITY,
            long_mean: 0.0,
            long_k: 1.0 - (-(hop as f32) / (sample_rate as f32 * cfg.floor_mean_s.max(1e-3))).exp(),
            hops: 0,
            last_onset: f64::NEG_INFINITY,
            // Where a click's flux peak falls relative to the end of the analysis window,
            // measured on isolated clicks (tests/integration/audio/onsets.rs pins it): against the
            // spectrum two hops back, the flux peaks when the click is about half-way in.
            time_offset_s: 0.48 * win as f64 / sample_rate as f64,
        }
    }

    pub fn hop(&self) -> usize {
        self.hop
    }

    pub fn window(&self) -> usize {
        self.spectrum.size()
    }

    /// Seconds between the end of a hop's window and the time of an onset whose flux peaks there.
    pub fn time_offset_s(&self) -> f64 {
        self.time_offset_s
    }

    /// Worst-case delay between an onset and its detection: one hop of confirmation plus the
    /// window offset.
    pub fn latency_s(&self) -> f64 {
        self.time_offset_s + self.hop as f64 / self.sample_rate as f64
    }

    /// Log-compressed (not whitened) spectrum of the last processed hop (one value per
    /// voting bin).
    pub fn log_spectrum(&self) -> &[f32] {
        self.accent.latest()
    }

    /// Centre frequency (Hz) of each value of [`Self::log_spectrum`].
    pub fn log_spectrum_hz(&self) -> Vec<f32> {
        let bin_hz = self.sample_rate as f32 / self.window() as f32;
        (self.lo_bin..self.hi_bin).map(|k| k as f32 * bin_hz).collect()
    }

    /// Replaces one occurrence of `old` in the sorted `v` by `new`, keeping it sorted: the
    /// elements between the two positions shift by one.
    fn replace_sorted(v: &mut [f32], old: f32, new: f32) {
        let at = v.partition_point(|x| x.total_cmp(&old).is_lt());
        let to = v.partition_point(|x| x.total_cmp(&new).is_lt());
        if to > at {
            // new goes after old's slot: shift (at, to) left by one
            v.copy_within(at + 1..to, at);
            v[to - 1] = new;
        } else {
            v.copy_within(to..at, to + 1);
            v[to] = new;
        }
    }

    /// Processes one hop: its window is the newest `window()` mono samples, `older` then
    /// `newer` (the two halves of a ring buffer), and ends at `end_time` seconds (the time of
    /// its last sample + 1).
    pub fn process(&mut self, older: &[f32], newer: &[f32], end_time: f64) -> FluxStep {
        let slot = (self.hops % 2) as usize;
        // the voting bins only: the whitening's pairs must not reach past them (with an odd
        // count its last pair took the first bin above `hi_hz`)
        let mags = &self.spectrum.compute_from(older, newer)[self.lo_bin..self.hi_bin];
        let flux = self.accent.step(mags, slot);
        // The peak picker reads the whitened flux where whitening is on, the plain one else.
        let pick = match &mut self.whitening {
            Some(w) => {
                w.apply(mags);
                w.flux.step(&w.white, slot)
            }
            None => flux,
        };
        // Adaptive threshold from the median of the recent picking flux (this hop included).
        let leaving = std::mem::replace(&mut self.recent[self.recent_pos], pick);
        self.recent_pos = (self.recent_pos + 1) % self.recent.len();
        Self::replace_sorted(&mut self.sorted, leaving, pick);
        let median = &self.sorted[self.sorted.len() / 2];
        // Moving average of the last ~100 ms (before this hop): right after a strong onset it
        // stays high, so the ragged decay of a noisy hit cannot fire a second onset.
        let avg = self.short.iter().sum::<f32>() / self.short.len() as f32;
        self.short[self.short_pos] = pick;
        self.short_pos = (self.short_pos + 1) % self.short.len();
        self.long_mean += (pick - self.long_mean) * self.long_k;
        let floor = self.cfg.threshold_floor + self.cfg.floor_mean_ratio * self.long_mean;
        let thr = floor + (self.cfg.threshold_ratio * *median).max(self.cfg.average_ratio * avg);

        // The previous hop is a peak if it rose above its neighbours and its threshold.
        let f1 = self.flux_hist[4];
        let before = self.flux_hist[..4].iter().cloned().fold(0.0f32, f32::max);
        let hop_s = self.hop as f64 / self.sample_rate as f64;
        let mut onset = None;
        if self.hops >= 2 && f1 > before && f1 >= pick && f1 > self.thr_prev {
            let t = end_time - hop_s - self.time_offset_s;
            if t - self.last_onset >= self.cfg.min_interval_s as f64 {
                self.last_onset = t;
                onset = Some(Onset { time: t.max(0.0), strength: f1 - self.thr_prev });
            }
        }
        self.flux_hist.rotate_left(1);
        self.flux_hist[4] = pick;
        self.thr_prev = thr;
        self.hops += 1;
        FluxStep { flux, above: (pick - thr).max(0.0), onset, white: pick, bass: self.accent.band_mean(self.bass_bins) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn sorted_window_median_equals_select_on_the_ring_every_hop() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for len in [3usize, 4, 52, 53] {
            let mut ring = vec![0.0f32; len];
            let mut sorted = vec![0.0f32; len];
            for i in 0..2000 {
                // repeated values and zeros too, as real flux has
                let x = if i % 7 == 0 { 0.0 } else { (rng.random_range(0..50) as f32) * 0.125 };
                let old = std::mem::replace(&mut ring[i % len], x);
                OnsetDetector::replace_sorted(&mut sorted, old, x);
                let mut want = ring.clone();
                want.sort_by(|a, b| a.total_cmp(b));
                assert_eq!(sorted, want, "len {len} step {i}");
                let mut sel = ring.clone();
                let (_, m, _) = sel.select_nth_unstable_by(len / 2, |a, b| a.total_cmp(b));
                assert_eq!(sorted[len / 2], *m);
            }
        }
    }

    /// The largest tracker flux of a sine burst at `hz` starting mid-signal.
    fn burst_flux(hz: f32, tilt: f32) -> f32 {
        let sr = 44_100u32;
        let mut d = OnsetDetector::new(sr, OnsetConfig { tilt, ..Default::default() });
        let (hop, win) = (d.hop, onset_window(sr));
        let x: Vec<f32> = (0..sr as usize / 2)
            .map(|i| {
                // a 10 ms raised-cosine fade-in: an abrupt start would be a click in every bin
                let t = (i as f32 - sr as f32 / 4.0) / sr as f32;
                let fade = if t < 0.0 { 0.0 } else if t < 0.01 { 0.5 - 0.5 * (std::f32::consts::PI * t / 0.01).cos() } else { 1.0 };
                fade * 0.5 * (std::f32::consts::TAU * hz * i as f32 / sr as f32).sin()
            })
            .collect();
        let mut best = 0.0f32;
        let mut end = win;
        while end <= x.len() {
            best = best.max(d.process(&x[end - win..end], &[], end as f64 / sr as f64).flux);
            end += hop;
        }
        best
    }

    #[test]
    fn tilt_moves_the_trackers_vote_from_high_bins_to_low_ones() {
        // one bin's worth of attack either way: the plain mean weighs it alike wherever it is
        let (lo0, hi0) = (burst_flux(100.0, 0.0), burst_flux(8000.0, 0.0));
        let (lo1, hi1) = (burst_flux(100.0, 0.5), burst_flux(8000.0, 0.5));
        assert!(lo0 > 0.0 && hi0 > 0.0);
        // (8000 / 100)^0.5 ~ 9: the low burst gains about that much on the high one
        let gain = (lo1 / hi1) / (lo0 / hi0);
        println!("low/high flux: plain {:.3}, tilt 0.5 {:.3}: x{gain:.2}", lo0 / hi0, lo1 / hi1);
        assert!((5.0..15.0).contains(&gain), "tilt 0.5 moved the low/high ratio by {gain}");
    }
}
