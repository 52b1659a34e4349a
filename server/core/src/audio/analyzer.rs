//! The streaming, causal `Analyzer`: interleaved samples in, `ParamFrame`s out.
//!
//! Everything is driven sample by sample from one counter, so the frames depend only on the
//! samples, never on how they were chunked: a live stream pushed in 7-sample pieces and a
//! whole file pushed at once give bit-identical frames. The offline [`run_analyzer`] is exactly
//! `new` + `push` + `finish`.
//!
//! Timing: frame `k` covers samples `[floor(k sr / fps), floor((k+1) sr / fps))`, its `time` is
//! `k / fps` (the start of the interval) and it is emitted once the last of those samples has
//! been pushed. Its spectrum is the `fft_size` samples ending at the end of the interval;
//! beat phase, pulse and LFOs are evaluated at the end of the interval (the newest instant
//! the analyzer has heard). Onsets and beats carry their own true times.

use super::bass_phase::{BassPhase, BassPhaseConfig};
use super::beat::{BeatConfig, BeatTracker};
use super::downbeat::{DownbeatConfig, DownbeatTracker};
use super::decode::{validate_format, DecodedAudio};
use super::envelope::{Envelope, Transient, TransientConfig};
use super::harmony::{HarmonicCue, HarmonyConfig};
use super::lfo::{self, LfoConfig, SequencerConfig};
use super::onset::{OnsetConfig, OnsetDetector};
use super::spectrum::{amp_to_unit, BandMap, Spectrum};
use super::tempo_induction::{TempoConfig, TempoEstimator};
use crate::frame::{Beat, Groups, ParamFrame, NUM_BANDS, WAVEFORM_POINTS};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::ops::Bound::{Excluded, Unbounded};

/// Band-group frequency ranges (Hz) for levels and hits: bass, mid, high, all.
pub const GROUP_RANGES_HZ: [(f32, f32); 4] = [(20.0, 150.0), (150.0, 2000.0), (2000.0, 16_000.0), (20.0, 16_000.0)];

/// Largest absolute sample value let through; beyond it samples are clamped (as are NaN/Inf,
/// which become 0) so no arithmetic downstream can overflow.
pub const SAMPLE_LIMIT: f32 = 16.0;

/// Everything the analysis can be told. Unknown fields in JSON fall back to the defaults.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(default)]
pub struct AnalyzerConfig {
    /// Frames per second of song time (1-1000).
    pub fps: f32,
    /// FFT size of the display spectrum: a power of two, 256-16384.
    pub fft_size: usize,
    /// A user-locked tempo (30-300 BPM); the beat phase is still tracked from the audio.
    pub lock_bpm: Option<f32>,
    /// Level envelopes' attack and release (seconds).
    pub level_attack_s: f32,
    pub level_release_s: f32,
    pub transient: TransientConfig,
    pub onset: OnsetConfig,
    pub tempo: TempoConfig,
    pub beat: BeatConfig,
    pub downbeat: DownbeatConfig,
    /// The harmonic-change check on the tempo's octave doubling.
    pub harmony: HarmonyConfig,
    /// The bass band's vote on the beat against its off-beat.
    pub bass_phase: BassPhaseConfig,
    pub lfos: Vec<LfoConfig>,
    pub sequencers: Vec<SequencerConfig>,
}

impl Default for AnalyzerConfig {
    fn default() -> Self {
        AnalyzerConfig {
            fps: 60.0,
            fft_size: 2048,
            lock_bpm: None,
            level_attack_s: 0.01,
            level_release_s: 0.2,
            transient: TransientConfig::default(),
            onset: OnsetConfig::default(),
            tempo: TempoConfig::default(),
            beat: BeatConfig::default(),
            downbeat: DownbeatConfig::default(),
            harmony: HarmonyConfig::default(),
            bass_phase: BassPhaseConfig::default(),
            lfos: lfo::default_lfos(),
            sequencers: lfo::default_sequencers(),
        }
    }
}

fn check_bpm(what: &str, bpm: f32) -> Result<()> {
    if !(bpm.is_finite() && (30.0..=300.0).contains(&bpm)) {
        return Err(Error::bad_input(what, format!("{bpm} BPM is outside 30-300")));
    }
    Ok(())
}

impl AnalyzerConfig {
    /// Rejects settings the analysis cannot honour, naming the offending field.
    pub fn validate(&self) -> Result<()> {
        if !(self.fps.is_finite() && (1.0..=1000.0).contains(&self.fps)) {
            return Err(Error::bad_input("fps", format!("{} is outside 1-1000", self.fps)));
        }
        if !self.fft_size.is_power_of_two() || !(256..=16384).contains(&self.fft_size) {
            return Err(Error::bad_input("fft_size", format!("{} is not a power of two in 256-16384", self.fft_size)));
        }
        if let Some(b) = self.lock_bpm {
            check_bpm("lock_bpm", b)?;
        }
        let times = [self.level_attack_s, self.level_release_s, self.transient.out_attack_s, self.transient.out_decay_s];
        if times.iter().any(|t| !t.is_finite() || *t < 0.0) {
            return Err(Error::bad_input("envelope times", "must be finite and >= 0"));
        }
        let g = self.onset.log_gain;
        if !(g.is_finite() && g > 0.0 && g <= 1e9) {
            return Err(Error::bad_input("onset.log_gain", format!("{g} is outside (0, 1e9]")));
        }
        let hw = self.onset.hops_per_window;
        if !(hw.is_power_of_two() && hw <= 16) {
            return Err(Error::bad_input("onset.hops_per_window", format!("{hw} is not a power of two in 1-16")));
        }
        let (ws, wf, wg) = (self.onset.whiten_s, self.onset.whiten_floor, self.onset.whiten_gain);
        if !(ws.is_finite() && (0.0..=3600.0).contains(&ws) && wf.is_finite() && wf > 0.0 && wg.is_finite() && wg > 0.0 && wg <= 1e9) {
            return Err(Error::bad_input("onset.whiten_*", format!("whiten_s {ws}, whiten_floor {wf}, whiten_gain {wg}: need 0 <= whiten_s <= 3600, whiten_floor > 0, 0 < whiten_gain <= 1e9")));
        }
        let (bh, bw) = (self.onset.bass_hz, self.beat.bass_weight);
        if !(bh.is_finite() && (0.0..=2000.0).contains(&bh) && bw.is_finite() && (0.0..=100.0).contains(&bw) && self.beat.white_weight.is_finite() && (0.0..=100.0).contains(&self.beat.white_weight)) {
            return Err(Error::bad_input("onset.bass_hz / beat.bass_weight / beat.white_weight", format!("bass_hz {bh}, bass_weight {bw}, white_weight {}: need 0 <= bass_hz <= 2000, 0 <= the weights <= 100", self.beat.white_weight)));
        }
        let tilt = self.onset.tilt;
        if !(tilt.is_finite() && (0.0..=2.0).contains(&tilt)) {
            return Err(Error::bad_input("onset.tilt", format!("{tilt} is outside [0, 2]")));
        }
        let bp = &self.bass_phase;
        if !((1..=64).contains(&bp.beats) && bp.ratio.is_finite() && bp.ratio >= 1.0 && (1..=64).contains(&bp.wins)) {
            return Err(Error::bad_input("bass_phase", format!("beats {}, ratio {}, wins {}: need 1 <= beats <= 64, ratio >= 1, 1 <= wins <= 64", bp.beats, bp.ratio, bp.wins)));
        }
        let hw = self.beat.half_weight;
        if !(hw.is_finite() && (0.0..=1.0).contains(&hw)) {
            // at 1 a beat and its off-beat score the same onsets: no phase could win
            return Err(Error::bad_input("beat.half_weight", format!("{hw} is outside [0, 1]")));
        }
        let (fr, fs) = (self.onset.floor_mean_ratio, self.onset.floor_mean_s);
        if !(fr.is_finite() && (0.0..=100.0).contains(&fr) && fs.is_finite() && fs > 0.0) {
            return Err(Error::bad_input("onset.floor_mean_*", format!("floor_mean_ratio {fr}, floor_mean_s {fs}: need 0 <= floor_mean_ratio <= 100, floor_mean_s > 0")));
        }
        let t = &self.tempo;
        if !(t.min_bpm >= 30.0 && t.max_bpm <= 300.0 && t.min_bpm < t.max_bpm && t.memory_s > 0.0 && t.mean_s.is_finite() && t.mean_s > 0.0 && (0.0..=10.0).contains(&t.switch_margin) && (0.0..=1.0).contains(&t.double_hold)) {
            return Err(Error::bad_input("tempo", "needs 30 <= min_bpm < max_bpm <= 300, memory_s > 0, mean_s > 0, 0 <= switch_margin <= 10, 0 <= double_hold <= 1"));
        }
        let h = &self.harmony;
        let ratio_ok = |x: f32| x.is_finite() && x >= 1.0;
        if !(ratio_ok(h.contrast) && ratio_ok(h.release) && ratio_ok(h.long_contrast) && (2..=64).contains(&h.beats) && (h.beats..=64).contains(&h.long_beats) && h.min_change.is_finite() && (0.0..=1.0).contains(&h.min_wins)) {
            return Err(Error::bad_input("harmony", "needs contrast, release and long_contrast >= 1, 2 <= beats <= long_beats <= 64, finite min_change, 0 <= min_wins <= 1"));
        }
        let d = &self.downbeat;
        let weights = [d.memory_bars, d.harmony_weight, d.chroma_weight, d.chroma2_weight, d.accent_weight, d.low_accent_weight, d.low_hz, d.prior_2, d.prior_3];
        if !(weights.iter().all(|x| x.is_finite() && *x >= 0.0) && d.memory_bars > 0.0 && d.low_hz > 0.0 && (1.0..=10.0).contains(&d.switch_margin) && (1.0..=10.0).contains(&d.metre_margin)) {
            return Err(Error::bad_input("downbeat", "needs memory_bars > 0, low_hz > 0, weights and priors finite and >= 0, 1 <= switch_margin, metre_margin <= 10"));
        }
        for l in &self.lfos {
            if !(l.period_bars.is_finite() && l.period_bars > 0.0 && l.min.is_finite() && l.max.is_finite()) {
                return Err(Error::bad_input(format!("lfo {}", l.name), "period_bars must be > 0, range finite"));
            }
        }
        Ok(())
    }
}

/// Per-frame accumulators, reset after each frame.
struct FrameAcc {
    /// Sums of squares of the left and right samples, each in [`SQ_LANES`] lanes by the
    /// sample's stream position mod 4 (so the sums do not depend on how the input was chunked).
    sum_sq: [[f64; SQ_LANES]; 2],
    wave: Vec<f32>,
    onsets: Vec<f64>,
    onset_strength: f32,
    beats: Vec<f64>,
}

/// Streaming analyzer; memory is fixed at construction (bounded by the analysis windows).
pub struct Analyzer {
    cfg: AnalyzerConfig,
    sample_rate: u32,
    channels: u16,
    /// 1 / channels: the per-sample mix multiplies (a divide per sample showed in the profile).
    inv_channels: f32,
    ring: Vec<f32>,
    total: u64,
    carry: Vec<f32>,
    onset: OnsetDetector,
    next_hop_end: u64,
    tempo: TempoEstimator,
    beat: BeatTracker,
    downbeat: DownbeatTracker,
    harmony: HarmonicCue,
    bass_phase: BassPhase,
    /// The harmonic cue put the beat at the undoubled tempo (see [`super::harmony`]).
    halved: bool,
    spectrum: Spectrum,
    bands: BandMap,
    group_bins: [(usize, usize); 4],
    frame_index: u64,
    frame_start: u64,
    next_frame_end: u64,
    acc: FrameAcc,
    levels: [Envelope; 4],
    stereo: [Envelope; 2],
    hits: [Transient; 4],
    beat_index: i64,
    last_beat: Option<f64>,
    seq_trigger: Vec<Option<f64>>,
    /// Every frame's `lfos` map: the LFO and sequencer names with placeholder values, cloned
    /// per frame (inserting the names one by one searched and rebalanced the map every frame).
    lfo_keys: std::collections::BTreeMap<std::sync::Arc<str>, f32>,
    /// Per LFO, then per sequencer: the position of its name in `lfo_keys` (sorted order).
    lfo_slot: Vec<usize>,
    /// This frame's values by position in `lfo_keys` (scratch).
    lfo_vals: Vec<f32>,
    lock_bpm: Option<f32>,
    beat_log: Vec<f64>,
    sanitised: u64,
}

/// Cap on beat times kept for [`Analyzer::take_beats`] when nobody drains them.
const BEAT_LOG_CAP: usize = 4096;

impl Analyzer {
    pub fn new(sample_rate: u32, channels: u16, cfg: AnalyzerConfig) -> Result<Self> {
        validate_format("stream", sample_rate, channels)?;
        cfg.validate()?;
        let onset = OnsetDetector::new(sample_rate, cfg.onset);
        let onset_hz = onset.log_spectrum_hz();
        let hop = onset.hop();
        let harmony = HarmonicCue::new(sample_rate, hop, 60.0 / cfg.tempo.min_bpm as f64, cfg.harmony);
        let ring_len = cfg.fft_size.max(onset.window()).max(harmony.window()).next_power_of_two();
        let hop_s = hop as f64 / sample_rate as f64;
        let tempo = TempoEstimator::new(1.0 / hop_s, cfg.tempo);
        // the longest beat period either history must hold (30 BPM at least)
        let max_period_s = 60.0 / cfg.tempo.min_bpm.min(30.0) as f64;
        let beat = BeatTracker::new(hop_s, onset.time_offset_s(), max_period_s, cfg.beat);
        let bass_phase = BassPhase::new(hop_s, onset.time_offset_s(), max_period_s, cfg.bass_phase);
        let bin_hz = sample_rate as f32 / cfg.fft_size as f32;
        let nyq_bin = cfg.fft_size / 2 + 1;
        let group_bins = GROUP_RANGES_HZ.map(|(lo, hi)| {
            let a = ((lo / bin_hz).ceil() as usize).min(nyq_bin);
            let b = ((hi / bin_hz).ceil() as usize).clamp(a, nyq_bin);
            (a, b)
        });
        let max_frame = (sample_rate as f64 / cfg.fps as f64).ceil() as usize + 1;
        let env = Envelope::new(cfg.level_attack_s, cfg.level_release_s);
        let names = || cfg.lfos.iter().map(|l| &l.name).chain(cfg.sequencers.iter().map(|s| &s.name));
        let lfo_keys: std::collections::BTreeMap<std::sync::Arc<str>, f32> = names().map(|n| (n.as_str().into(), 0.0)).collect();
        // a name's position among the sorted keys is the number of keys before it
        let lfo_slot: Vec<usize> = names().map(|n| lfo_keys.range::<str, _>((Unbounded, Excluded(n.as_str()))).count()).collect();
        let mut a = Analyzer {
            sample_rate,
            channels,
            inv_channels: 1.0 / channels.max(1) as f32,
            ring: vec![0.0; ring_len],
            total: 0,
            carry: Vec::with_capacity(channels as usize),
            next_hop_end: hop as u64,
            onset,
            tempo,
            beat,
            downbeat: DownbeatTracker::new(&onset_hz, cfg.downbeat),
            harmony,
            bass_phase,
            halved: false,
            spectrum: Spectrum::new(cfg.fft_size),
            bands: BandMap::new(sample_rate, cfg.fft_size),
            group_bins,
            frame_index: 0,
            frame_start: 0,
            next_frame_end: 0,
            acc: FrameAcc {
                sum_sq: [[0.0; SQ_LANES]; 2],
                wave: Vec::with_capacity(max_frame),
                onsets: Vec::new(),
                onset_strength: 0.0,
                beats: Vec::new(),
            },
            levels: [env; 4],
            stereo: [env; 2],
            hits: std::array::from_fn(|_| Transient::new(cfg.transient)),
            beat_index: -1,
            last_beat: None,
            seq_trigger: vec![None; cfg.sequencers.len()],
            lfo_vals: vec![0.0; lfo_keys.len()],
            lfo_keys,
            lfo_slot,
            lock_bpm: cfg.lock_bpm,
            beat_log: Vec::new(),
            sanitised: 0,
            cfg,
        };
        a.next_frame_end = a.frame_boundary(1);
        Ok(a)
    }

    fn frame_boundary(&self, k: u64) -> u64 {
        (k as f64 * self.sample_rate as f64 / self.cfg.fps as f64).floor() as u64
    }

    pub fn config(&self) -> &AnalyzerConfig {
        &self.cfg
    }

    pub fn sample_rate(&self) -> u32 {
        self.sample_rate
    }

    /// Locks the tempo (None: estimate it from the audio again).
    pub fn set_lock_bpm(&mut self, bpm: Option<f32>) {
        // An out-of-range lock is ignored rather than poisoning the clock.
        self.lock_bpm = bpm.filter(|b| check_bpm("lock_bpm", *b).is_ok());
    }

    /// Delay from a true onset to the sample at which the analyzer detects it. A frame carrying
    /// it is complete at most one frame period (1/fps) later.
    pub fn latency_s(&self) -> f64 {
        self.onset.latency_s()
    }

    /// Number of NaN/Inf/out-of-range samples replaced so far.
    pub fn sanitised_samples(&self) -> u64 {
        self.sanitised
    }

    /// Beat times emitted since the last call (at most the newest 4096 are kept).
    pub fn take_beats(&mut self) -> Vec<f64> {
        std::mem::take(&mut self.beat_log)
    }

    /// Pushes interleaved samples (any length, not necessarily whole sample frames) and
    /// returns the frames completed by them.
    pub fn push(&mut self, interleaved: &[f32]) -> Vec<ParamFrame> {
        let mut out = Vec::new();
        self.push_into(interleaved, &mut out);
        out
    }

    /// [`Self::push`] appending the frames to `out` (the offline path fills one vector
    /// reserved for the whole song, with no vector per chunk to grow and move).
    pub fn push_into(&mut self, interleaved: &[f32], out: &mut Vec<ParamFrame>) {
        let ch = self.channels as usize;
        let mut rest = interleaved;
        if !self.carry.is_empty() {
            let need = ch - self.carry.len();
            let take = need.min(rest.len());
            self.carry.extend_from_slice(&rest[..take]);
            rest = &rest[take..];
            if self.carry.len() == ch {
                let frame = std::mem::take(&mut self.carry);
                self.sample_frame(&frame, out);
                self.carry = frame;
                self.carry.clear();
            }
        }
        let whole = rest.len() / ch;
        let (body, tail) = rest.split_at(whole * ch);
        // Runs of samples up to the next onset hop or frame boundary go through one tight
        // loop; the boundaries are handled exactly where the per-sample path handled them
        // (hop first when both fall on the same sample), so the frames are the same for any
        // chunking of the input.
        let mut i = 0;
        while i < whole {
            let until = (self.next_hop_end.min(self.next_frame_end) - self.total) as usize;
            debug_assert!(until > 0, "a boundary at the current sample was not handled");
            let n = until.min(whole - i);
            self.mix_run(&body[i * ch..(i + n) * ch]);
            i += n;
            self.boundaries(out);
        }
        self.carry.extend_from_slice(tail);
    }

    /// Mixes, sanitises and stores a run of whole sample frames that crosses no boundary.
    fn mix_run(&mut self, run: &[f32]) {
        // Almost every run is clean (finite, within the limit): then mono and stereo skip the
        // per-sample checks and go through straight loops, with the same values as the
        // sample-at-a-time path below.
        let clean = run.iter().fold(true, |ok, x| ok & (x.abs() <= SAMPLE_LIMIT));
        if clean && self.channels <= 2 {
            let start = self.acc.wave.len();
            if self.channels == 1 {
                self.acc.wave.extend_from_slice(run);
            } else {
                self.acc.wave.extend(run.chunks_exact(2).map(|f| (f[0] + f[1]) * 0.5));
            }
            add_squares(&mut self.acc.sum_sq, self.total, run, self.channels as usize);
            ring_write(&mut self.ring, self.total, &self.acc.wave[start..]);
            self.total += (self.acc.wave.len() - start) as u64;
            return;
        }
        let mask = self.ring.len() - 1;
        let mut sq = self.acc.sum_sq;
        let mut store = |a: &mut Self, l: f32, r: f32, mono: f32| {
            let lane = (a.total % SQ_LANES as u64) as usize;
            a.ring[(a.total as usize) & mask] = mono;
            a.total += 1;
            sq[0][lane] += (l as f64) * (l as f64);
            sq[1][lane] += (r as f64) * (r as f64);
            a.acc.wave.push(mono);
        };
        match self.channels {
            1 => {
                for &x in run {
                    let m = self.clean(x);
                    store(self, m, m, m);
                }
            }
            2 => {
                for f in run.chunks_exact(2) {
                    let (l, r) = (self.clean(f[0]), self.clean(f[1]));
                    store(self, l, r, (l + r) * 0.5);
                }
            }
            ch => {
                for f in run.chunks_exact(ch as usize) {
                    let (l, r, mono) = self.mix(f);
                    store(self, l, r, mono);
                }
            }
        }
        self.acc.sum_sq = sq;
    }

    /// Runs the onset hop and emits the frame whose boundary the stream has just reached.
    fn boundaries(&mut self, out: &mut Vec<ParamFrame>) {
        if self.total == self.next_hop_end {
            self.onset_hop();
        }
        if self.total == self.next_frame_end {
            out.push(self.emit_frame());
        }
    }

    /// Ends the stream: completes the current partial frame with silence and returns it
    /// (an incomplete trailing sample frame is dropped).
    pub fn finish(&mut self) -> Vec<ParamFrame> {
        let mut out = Vec::new();
        self.carry.clear();
        if self.total > self.frame_start {
            let zeros = vec![0.0f32; self.channels as usize];
            while out.is_empty() {
                self.sample_frame(&zeros, &mut out);
            }
        }
        out
    }

    fn clean(&mut self, x: f32) -> f32 {
        if x.is_finite() && x.abs() <= SAMPLE_LIMIT {
            x
        } else {
            self.sanitised += 1;
            if x.is_finite() {
                x.clamp(-SAMPLE_LIMIT, SAMPLE_LIMIT)
            } else {
                0.0
            }
        }
    }

    /// Left, right and mono mix of one sample frame of any channel count, sanitised.
    fn mix(&mut self, f: &[f32]) -> (f32, f32, f32) {
        let mut sum = 0.0f32;
        let (mut l, mut r) = (0.0, 0.0);
        for (i, &x) in f.iter().enumerate() {
            let x = self.clean(x);
            if i == 0 {
                l = x;
            } else if i == 1 {
                r = x;
            }
            sum += x;
        }
        (l, r, sum * self.inv_channels)
    }

    fn sample_frame(&mut self, f: &[f32], out: &mut Vec<ParamFrame>) {
        self.mix_run(f);
        self.boundaries(out);
    }

    /// The newest `n` mono samples, oldest first, as the ring's two pieces (the ring's length
    /// is a power of two of at least `n`).
    fn recent(ring: &[f32], total: u64, n: usize) -> (&[f32], &[f32]) {
        let start = (total as usize).wrapping_sub(n) & (ring.len() - 1);
        let first = n.min(ring.len() - start);
        (&ring[start..start + first], &ring[..n - first])
    }

    /// The tempo the beat clock follows: the user's lock, else the estimate (undoubled where
    /// the harmonic cue put the beat there).
    fn followed_bpm(&self) -> Option<f32> {
        let est = if self.halved { self.tempo.undoubled_bpm.or(self.tempo.bpm) } else { self.tempo.bpm };
        self.lock_bpm.or(est)
    }

    fn onset_hop(&mut self) {
        self.next_hop_end += self.onset.hop() as u64;
        let now = self.total as f64 / self.sample_rate as f64;
        let (older, newer) = Self::recent(&self.ring, self.total, self.onset.window());
        let step = self.onset.process(older, newer, now);
        if let Some(o) = step.onset {
            self.acc.onsets.push(o.time);
        }
        self.acc.onset_strength = self.acc.onset_strength.max(step.above);
        let oss = step.flux + self.cfg.beat.white_weight * step.white;
        self.tempo.push(oss);
        self.downbeat.hop(self.onset.log_spectrum(), step.flux);
        if self.harmony.hop() {
            let (older, newer) = Self::recent(&self.ring, self.total, self.harmony.window());
            self.harmony.frame(older, newer);
        }
        let undoubled = self.tempo.undoubled_bpm.filter(|_| self.lock_bpm.is_none());
        let bpm = self.followed_bpm();
        let phase_oss = oss + self.cfg.beat.bass_weight * step.bass;
        self.bass_phase.push(step.bass);
        if let Some(bt) = self.beat.step(phase_oss, now, bpm) {
            let p0 = undoubled.map(|b| 60.0 / b as f64);
            let v = self.harmony.judge(bt, p0);
            self.halved = v.halve;
            if let (true, Some(p0)) = (v.off_phase, p0) {
                self.beat.shift_grid(-0.5 * p0);
            } else if p0.is_none() && self.bass_phase.judge(bt, self.beat.period_s) {
                // not doubled (a doubled grid's half period is a sixteenth): the low band's
                // beat is the other half of the grid
                self.beat.flip_phase();
            }
            self.downbeat.beat();
            self.acc.beats.push(bt);
            if self.beat_log.len() >= BEAT_LOG_CAP {
                self.beat_log.remove(0);
            }
            self.beat_log.push(bt);
        }
    }

    fn emit_frame(&mut self) -> ParamFrame {
        let k = self.frame_index;
        let n = (self.next_frame_end - self.frame_start) as usize;
        let dt = n as f32 / self.sample_rate as f32;
        let te = self.next_frame_end as f64 / self.sample_rate as f64;
        let mut frame = ParamFrame::silent(k as f64 / self.cfg.fps as f64);
        frame.index = k;

        let (older, newer) = Self::recent(&self.ring, self.total, self.spectrum.size());
        let mags = self.spectrum.compute_from(older, newer);
        self.bands.bands(mags, &mut frame.bands[..NUM_BANDS]);
        let mut raw = [0.0f32; 4];
        for (g, ss) in group_sums(mags, &self.group_bins).into_iter().enumerate() {
            // Sum of squared normalised magnitudes / 3 = mean square of the signal in the
            // band (a Hann-windowed sine spreads 1.5 A^2 over its bins; its power is A^2/2).
            raw[g] = amp_to_unit((ss / 3.0).sqrt(), 0.0);
        }
        let mut lv = [0.0f32; 4];
        let mut hv = [0.0f32; 4];
        let mut hi = [0.0f32; 4];
        for g in 0..4 {
            lv[g] = self.levels[g].step(raw[g], dt);
            hv[g] = self.hits[g].step(raw[g], dt);
            hi[g] = self.hits[g].integral as f32;
        }
        frame.levels = Groups::from_array(lv);
        frame.hits = Groups::from_array(hv);
        frame.hit_integrals = Groups::from_array(hi);
        for c in 0..2 {
            let q = &self.acc.sum_sq[c];
            let rms = (((q[0] + q[1]) + (q[2] + q[3])) / n.max(1) as f64).sqrt() as f32;
            frame.stereo[c] = self.stereo[c].step(amp_to_unit(rms, 0.0), dt);
        }
        fill_waveform(&self.acc.wave, &mut frame.waveform[..WAVEFORM_POINTS]);

        frame.onset = !self.acc.onsets.is_empty();
        frame.onset_times = std::mem::take(&mut self.acc.onsets);
        frame.onset_strength = self.acc.onset_strength;

        let on_beat = !self.acc.beats.is_empty();
        for &bt in &self.acc.beats {
            self.beat_index += 1;
            self.last_beat = Some(bt);
            // sequencer steps count from a bar start (plus one bar, so the first beats before
            // the first downbeat are steps too)
            let m = self.downbeat.beats_per_bar() as i64;
            let since_bar = self.beat_index - self.downbeat.slot() as i64 + m;
            for (i, s) in self.cfg.sequencers.iter().enumerate() {
                if lfo::sequencer_step_active(s, since_bar.div_euclid(m), since_bar.rem_euclid(m), m) {
                    self.seq_trigger[i] = Some(bt);
                }
            }
        }
        self.acc.beats.clear();
        let locked = self.lock_bpm.is_some();
        let bpm = self.followed_bpm();
        let period = self.beat.period_s.max(1e-3);
        let (phase, pulse) = match self.last_beat {
            Some(lb) => {
                let since = (te - lb).max(0.0);
                let ph = (since / period).min(0.9999) as f32;
                let pulse = if on_beat { 1.0 } else { (-since / (0.25 * period)).exp() as f32 };
                (ph, pulse)
            }
            None => (0.0, 0.0),
        };
        let bar_beat = if self.beat_index >= 0 { self.downbeat.bar_position(self.beat_index) as f32 } else { 0.0 };
        let beats_per_bar = self.downbeat.beats_per_bar() as f64;
        frame.beat = Beat {
            bpm: bpm.unwrap_or(frame.beat.bpm),
            confidence: if locked { 1.0 } else { self.tempo.confidence },
            phase,
            bar_phase: (bar_beat + phase) / beats_per_bar as f32,
            index: self.beat_index,
            pulse,
            on_beat,
            locked,
        };
        // LFO periods are in bars: count beats from the bar start
        let beat_pos = if self.beat_index >= 0 { (self.beat_index - self.downbeat.slot() as i64) as f64 + phase as f64 } else { 0.0 };
        // Written in the order the names were inserted before, so a repeated name keeps the
        // later value as an insert would.
        let (lfos, seqs) = self.lfo_slot.split_at(self.cfg.lfos.len());
        for (l, &slot) in self.cfg.lfos.iter().zip(lfos) {
            self.lfo_vals[slot] = lfo::lfo_value(l, beat_pos / beats_per_bar);
        }
        for ((s, &slot), trig) in self.cfg.sequencers.iter().zip(seqs).zip(&self.seq_trigger) {
            self.lfo_vals[slot] = lfo::sequencer_env(s, trig.map(|t| te - t));
        }
        frame.lfos = self.lfo_keys.clone();
        for (v, x) in frame.lfos.values_mut().zip(&self.lfo_vals) {
            *v = *x;
        }

        self.acc.sum_sq = [[0.0; SQ_LANES]; 2];
        self.acc.wave.clear();
        self.acc.onset_strength = 0.0;
        self.frame_index += 1;
        self.frame_start = self.next_frame_end;
        self.next_frame_end = self.frame_boundary(self.frame_index + 1);
        frame
    }
}

/// Per band group, the sum of the squared magnitudes over its bins (in lanes, see
/// [`super::lanes`]). With the default groups "all" is bass, mid and high end to end, so its
/// sum is theirs.
fn group_sums(mags: &[f32], bins: &[(usize, usize); 4]) -> [f32; 4] {
    let [(a0, b0), (a1, b1), (a2, b2), (a3, b3)] = *bins;
    let ss = |a: usize, b: usize| super::lanes::sum_squares(&mags[a..b]);
    let (bass, mid, high) = (ss(a0, b0), ss(a1, b1), ss(a2, b2));
    let all = if b0 == a1 && b1 == a2 && a3 == a0 && b3 == b2 { bass + mid + high } else { ss(a3, b3) };
    [bass, mid, high, all]
}

/// Lanes of the per-frame sums of squares (one long chain of dependent f64 additions per
/// channel was the latency bound of the sample loop).
const SQ_LANES: usize = 4;

/// Adds the squares of a clean mono (`ch` 1) or stereo (`ch` 2) run starting at stream
/// position `t0` to the lanes, sample `t` into lane `t mod 4`.
fn add_squares(sq: &mut [[f64; SQ_LANES]; 2], t0: u64, run: &[f32], ch: usize) {
    let frames = run.len() / ch;
    let sqr = |x: f32| (x as f64) * (x as f64);
    let one = |sq: &mut [[f64; SQ_LANES]; 2], t: u64, f: &[f32]| {
        let lane = (t % SQ_LANES as u64) as usize;
        sq[0][lane] += sqr(f[0]);
        sq[1][lane] += sqr(f[ch - 1]);
    };
    let head = ((SQ_LANES - (t0 % SQ_LANES as u64) as usize) % SQ_LANES).min(frames);
    for j in 0..head {
        one(sq, t0 + j as u64, &run[j * ch..(j + 1) * ch]);
    }
    let body_frames = (frames - head) / SQ_LANES * SQ_LANES;
    let body = &run[head * ch..(head + body_frames) * ch];
    let [left, right] = sq;
    if ch == 2 {
        // The lanes interleaved as the samples are (left of lane 0, right of lane 0, left of
        // lane 1, ...), so each block of four sample frames is two four-wide converts,
        // multiplies and adds (with the lanes apart the compiler gathered every sample on its
        // own). Each lane adds the same values in the same order as below.
        let mut acc: [f64; 2 * SQ_LANES] = std::array::from_fn(|j| if j % 2 == 0 { left[j / 2] } else { right[j / 2] });
        add_stereo_squares(&mut acc, body);
        for l in 0..SQ_LANES {
            [left[l], right[l]] = [acc[2 * l], acc[2 * l + 1]];
        }
    } else {
        for c in body.chunks_exact(SQ_LANES * ch) {
            for l in 0..SQ_LANES {
                left[l] += sqr(c[l * ch]);
                right[l] += sqr(c[l * ch + ch - 1]);
            }
        }
    }
    for j in head + body_frames..frames {
        one(sq, t0 + j as u64, &run[j * ch..(j + 1) * ch]);
    }
}

/// Adds the squares of interleaved stereo blocks of [`SQ_LANES`] sample frames to `acc`,
/// sample `j` of each block to `acc[j]`. Kept out of line: inlined into [`add_squares`], the
/// accumulators went back to two-wide vectors (twice the instructions).
#[inline(never)]
fn add_stereo_squares(acc: &mut [f64; 2 * SQ_LANES], body: &[f32]) {
    let mut a = *acc;
    let (blocks, _) = body.as_chunks::<{ 2 * SQ_LANES }>();
    for c in blocks {
        for j in 0..2 * SQ_LANES {
            a[j] += (c[j] as f64) * (c[j] as f64);
        }
    }
    *acc = a;
}

/// Stores `src`, the samples from stream position `total` on, into the power-of-two `ring`
/// (only the newest `ring.len()` of them matter).
fn ring_write(ring: &mut [f32], total: u64, src: &[f32]) {
    let len = ring.len();
    let skip = src.len().saturating_sub(len);
    let (src, total) = (&src[skip..], total + skip as u64);
    let start = (total as usize) & (len - 1);
    let first = src.len().min(len - start);
    ring[start..start + first].copy_from_slice(&src[..first]);
    ring[..src.len() - first].copy_from_slice(&src[first..]);
}

/// Peak-preserving downsample: each output point is the sample of largest magnitude in its
/// slice of the frame (sign kept); with fewer samples than points, samples repeat.
pub fn fill_waveform(samples: &[f32], out: &mut [f32]) {
    let (m, p) = (samples.len(), out.len());
    if m == 0 {
        out.iter_mut().for_each(|v| *v = 0.0);
        return;
    }
    if m < p {
        return waveform_by_division(samples, out);
    }
    // Every slice holds `len` or `len + 1` samples. The scan of the first `len` is unrolled
    // for a length known at compile time (1-16 covers 8-192 kHz at 60 fps and more), so the
    // trip count never varies (a slice length alternating between 5 and 6 mispredicted its
    // loop exit every few points) and no lanes need gathering (scanning four points side by
    // side compiled to gather instructions, the slowest part of the frame).
    macro_rules! fixed {
        ($($l:literal)*) => {
            match m / p {
                $($l => waveform_scan::<$l>(samples, out),)*
                _ => waveform_by_division(samples, out),
            }
        };
    }
    fixed!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16)
}

/// The sample of larger magnitude, `best` on a tie: scanning in order keeps the first loudest.
#[inline(always)]
fn louder(s: f32, best: f32) -> f32 {
    if s.abs() > best.abs() { s } else { best }
}

/// [`fill_waveform`] where every slice holds `L` or `L + 1` samples (`m / p == L`).
fn waveform_scan<const L: usize>(samples: &[f32], out: &mut [f32]) {
    let (m, p) = (samples.len(), out.len());
    // Slice boundaries i m / p stepped exactly by quotient and remainder: two 64-bit divides
    // per point (256 per frame) cost more than the scan itself.
    let (dq, dr) = (m / p, m % p);
    let (mut a, mut r) = (0usize, 0usize);
    for o in out.iter_mut() {
        let mut b = a + dq;
        r += dr;
        if r >= p {
            r -= p;
            b += 1;
        }
        let seg: &[f32; L] = samples[a..a + L].try_into().expect("a slice holds at least L samples");
        let mut best = seg[0];
        for &s in &seg[1..] {
            best = louder(s, best);
        }
        // the extra sample where the slice has one: read unconditionally and kept by a mask
        // (written as a select, it compiled to a branch on the data that mispredicted often)
        let extra = samples[(a + L).min(m - 1)];
        let take = u32::from(b - a > L) & u32::from(extra.abs() > best.abs());
        let mask = take.wrapping_neg();
        best = f32::from_bits((extra.to_bits() & mask) | (best.to_bits() & !mask));
        *o = best.clamp(-1.0, 1.0);
        a = b;
    }
}

/// [`fill_waveform`] for any lengths, each slice's bounds by division: fewer samples than
/// points (samples repeat), slices longer than the unrolled scans, and the reference the
/// unit test holds them to.
fn waveform_by_division(samples: &[f32], out: &mut [f32]) {
    let (m, p) = (samples.len(), out.len());
    for (i, o) in out.iter_mut().enumerate() {
        let a = i * m / p;
        let b = ((i + 1) * m / p).max(a + 1).min(m);
        let mut best = samples[a.min(m - 1)];
        for &s in &samples[a.min(m - 1)..b] {
            best = louder(s, best);
        }
        *o = best.clamp(-1.0, 1.0);
    }
}

/// The whole-file beat list ends where the music ends: beats later than half a beat period
/// (the median inter-beat interval) after the file's last onset are dropped.
///
/// The live clock free-runs through quiet passages on purpose (a visualiser keeps time through
/// a break), so it also ticks through a song's reverb tail and trailing silence. Offline the
/// whole file is known: a mid-song break is followed by onsets and keeps its beats, but beats
/// after the last onset of the file mark nothing one hears. Half a period is the largest
/// distance at which a beat is still nearer the last onset than any other grid point is, so
/// the beat that last onset belongs to (on time or up to half a beat late) is kept. The
/// frames are not touched: they are the live output, and stay equal to it bit for bit.
/// Without onsets (or under two beats) the list is left as it is: there is no end to find.
pub fn trim_beats_after_the_music(beats: &mut Vec<f64>, onsets: &[f64]) {
    let Some(&last_onset) = onsets.iter().max_by(|a, b| a.total_cmp(b)) else { return };
    if beats.len() < 2 {
        return;
    }
    let mut ibis: Vec<f64> = beats.windows(2).map(|w| w[1] - w[0]).collect();
    ibis.sort_by(|a, b| a.total_cmp(b));
    let period = ibis[ibis.len() / 2];
    let end = last_onset + 0.5 * period;
    beats.retain(|&b| b <= end);
}

/// Whether a frame holds a beat the tracker put at a bar start (its `beat.index` is then
/// the downbeat's place in the beat list). The frame does not carry the bar's length m (2 to
/// 4 beats), and needs not: `bar_phase` = (position + phase) / m is below (1 + phase) / 4 at
/// position 0 for every m >= 2 and at or above it at any later position for every m <= 4.
pub fn is_downbeat(f: &ParamFrame) -> bool {
    f.beat.on_beat && f.beat.index >= 0 && f.beat.bar_phase + 1e-4 < (1.0 + f.beat.phase) / 4.0
}

/// A song's beat list, downbeats, tempo and tempo confidence.
pub struct SongLists {
    pub beats: Vec<f64>,
    pub downbeats: Vec<f64>,
    pub tempo_bpm: f32,
    pub confidence: f32,
}

/// The song-level lists from what the frames carried, for the in-memory analysis and the
/// streaming one alike: every beat the clock placed, the onsets, the beat indices of the
/// downbeat frames, the positive tempo confidences and the last frame's tempo. The beats
/// end with the music ([`trim_beats_after_the_music`]); the tempo is 60 / the median
/// inter-beat interval (the last estimate, or 120, under 2 beats); the confidence is the
/// median.
pub fn song_lists(mut beats: Vec<f64>, onsets: &[f64], downbeat_beats: &[usize], mut confidences: Vec<f32>, last_bpm: Option<f32>) -> SongLists {
    trim_beats_after_the_music(&mut beats, onsets);
    let downbeats: Vec<f64> = downbeat_beats.iter().filter_map(|&i| beats.get(i).copied()).collect();
    let mut ibis: Vec<f64> = beats.windows(2).map(|w| w[1] - w[0]).collect();
    let tempo_bpm = if ibis.is_empty() {
        last_bpm.unwrap_or(120.0)
    } else {
        ibis.sort_by(|a, b| a.total_cmp(b));
        (60.0 / ibis[ibis.len() / 2]) as f32
    };
    confidences.sort_by(|a, b| a.total_cmp(b));
    let confidence = confidences.get(confidences.len() / 2).copied().unwrap_or(0.0);
    SongLists { beats, downbeats, tempo_bpm, confidence }
}

/// The result of analysing a whole file.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SongAnalysis {
    pub frames: Vec<ParamFrame>,
    /// Beat times of the whole file: the live frames' beats up to the end of the music
    /// ([`trim_beats_after_the_music`]); the frames themselves keep every beat the clock ticked.
    pub beats: Vec<f64>,
    /// The beats the tracker placed at a bar start (as the frames' `bar_phase` saw them then).
    pub downbeats: Vec<f64>,
    pub onsets: Vec<f64>,
    /// Song tempo: 60 / median inter-beat interval (the last estimate when under 2 beats).
    pub tempo_bpm: f32,
    /// Median tempo confidence over the frames that had an estimate.
    pub confidence: f32,
    pub duration_s: f64,
    pub sample_rate: u32,
    pub channels: u16,
}

/// The streaming Analyzer run over a whole decoded song, then `finish`: the audio features
/// and the song's beat, downbeat and onset lists, without mood. Most callers want
/// [`crate::analyze_song`] (this plus the mood tracker). `progress` receives 0..1.
pub fn run_analyzer(audio: &DecodedAudio, cfg: &AnalyzerConfig, progress: &mut dyn FnMut(f32)) -> Result<SongAnalysis> {
    audio.validate("audio")?;
    let mut an = Analyzer::new(audio.sample_rate, audio.channels, cfg.clone())?;
    let chunk = 1 << 16;
    let total = audio.interleaved.len();
    let mut frames = Vec::with_capacity((audio.duration_s() * cfg.fps as f64) as usize + 2);
    let mut beats = Vec::new();
    let mut done = 0;
    for c in audio.interleaved.chunks(chunk) {
        an.push_into(c, &mut frames);
        beats.extend(an.take_beats());
        done += c.len();
        progress(done as f32 / total as f32);
    }
    frames.extend(an.finish());
    beats.extend(an.take_beats());
    let onsets: Vec<f64> = frames.iter().flat_map(|f| f.onset_times.iter().copied()).collect();
    let downbeat_beats: Vec<usize> = frames.iter().filter(|f| is_downbeat(f)).map(|f| f.beat.index as usize).collect();
    let confidences: Vec<f32> = frames.iter().map(|f| f.beat.confidence).filter(|c| *c > 0.0).collect();
    let lists = song_lists(beats, &onsets, &downbeat_beats, confidences, frames.last().map(|f| f.beat.bpm));
    let (beats, downbeats, tempo_bpm, confidence) = (lists.beats, lists.downbeats, lists.tempo_bpm, lists.confidence);
    progress(1.0);
    Ok(SongAnalysis {
        frames,
        beats,
        downbeats,
        onsets,
        tempo_bpm,
        confidence,
        duration_s: audio.duration_s(),
        sample_rate: audio.sample_rate,
        channels: audio.channels,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn unrolled_waveform_scans_equal_the_division_loop_bit_for_bit() {
        // frame lengths from under one sample per point to past the unrolled lengths, with
        // ties of equal magnitude and opposite sign (the first one must win) and large values
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let p = WAVEFORM_POINTS;
        let mut compared = 0;
        for m in (1..40).chain((p - 3..=17 * p + 5).step_by(7)) {
            let x: Vec<f32> = (0..m)
                .map(|i| match i % 11 {
                    3 => 0.5,
                    4 => -0.5,
                    7 => rng.random_range(-3.0f32..3.0),
                    _ => rng.random_range(-1.0f32..1.0),
                })
                .collect();
            let (mut fast, mut reference) = (vec![9.0f32; p], vec![7.0f32; p]);
            fill_waveform(&x, &mut fast);
            waveform_by_division(&x, &mut reference);
            for (i, (f, r)) in fast.iter().zip(&reference).enumerate() {
                assert_eq!(f.to_bits(), r.to_bits(), "{m} samples, point {i}");
            }
            compared += 1;
        }
        assert!(compared > 300);
    }
}
