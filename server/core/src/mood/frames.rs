//! Short-time analysis for mood: one [`FrameFeatures`] per hop of [`HOP`] samples.
//!
//! Two spectra are taken from the same stream: a 1024-point one every hop (loudness,
//! centroid, rolloff, flux, attack sharpness) and a 4096-point one every fourth hop (the
//! chromagram needs ~10 Hz bins to tell semitones apart above ~180 Hz). Both use a Hann
//! window; magnitudes are |X| / (N/2), so a full-scale sine reads about 1.0.
//! The extractor is streaming and keeps only the last 4096 samples, so the live tracker and
//! the offline song analysis run the very same code.

use realfft::{RealFftPlanner, RealToComplex};
use std::sync::Arc;

/// Samples between frames.
pub const HOP: usize = 512;
/// FFT size of the per-hop spectrum.
pub const FINE_FFT: usize = 1024;
/// FFT size of the chroma spectrum (taken every `CHROMA_EVERY` hops).
pub const CHROMA_FFT: usize = 4096;
pub const CHROMA_EVERY: usize = 4;
/// Chroma uses bins between these frequencies: below the low edge a 4096-point bin is wider
/// than a semitone at 44.1 kHz; above the high edge upper harmonics blur the pitch classes.
const CHROMA_LO_HZ: f32 = 180.0;
const CHROMA_HI_HZ: f32 = 2500.0;
/// Number of log-spaced bands used for the attack-sharpness measure.
const ATTACK_BANDS: usize = 24;

/// What one hop of audio contributes to the window and song features.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameFeatures {
    /// Mean power of the hop's samples (linear, full-scale sine = 0.5).
    pub power: f32,
    /// Spectral centroid in Hz (0 for silence).
    pub centroid_hz: f32,
    /// Frequency below which 85% of the spectral power lies, Hz.
    pub rolloff_hz: f32,
    /// Rectified log-magnitude spectral flux (onset strength), >= 0.
    pub flux: f32,
    /// Rectified band-magnitude increase relative to the band magnitudes, 0..~1: high for
    /// percussive, sharply attacked sound, near 0 for sustained legato sound.
    pub attack: f32,
    /// Pitch-class magnitudes C..B, present on every `CHROMA_EVERY`-th frame.
    pub chroma: Option<[f32; 12]>,
    /// Sensory roughness of the same 4096-point spectrum (see [`roughness`]), on the frames
    /// that carry `chroma`.
    pub roughness: Option<f32>,
}

/// Spectral peaks used for roughness: the strongest this many between these frequencies.
const ROUGH_PEAKS: usize = 16;
const ROUGH_LO_HZ: f32 = 50.0;
const ROUGH_HI_HZ: f32 = 5000.0;

/// Sensory roughness of a set of partials (frequency Hz, amplitude): the Plomp-Levelt
/// dissonance curve in Sethares' parameterisation, summed over pairs with weight a_i a_j
/// and divided by the sum of a_i^2, so it does not depend on loudness. A pure tone or an
/// octave reads 0; partials a few tens of Hz apart (a minor second in the middle register,
/// a distorted power chord's intermodulation) read high. Typical music: 0.01-0.15.
pub fn roughness(partials: &[(f32, f32)]) -> f32 {
    let energy: f32 = partials.iter().map(|p| p.1 * p.1).sum();
    if energy <= 1e-12 {
        return 0.0;
    }
    let mut sum = 0.0f32;
    for (i, &(f1, a1)) in partials.iter().enumerate() {
        for &(f2, a2) in &partials[i + 1..] {
            let s = 0.24 / (0.0207 * f1.min(f2) + 18.96);
            let df = (f2 - f1).abs();
            sum += a1 * a2 * ((-3.5 * s * df).exp() - (-5.75 * s * df).exp());
        }
    }
    (sum / energy).max(0.0)
}

/// Streaming frame extractor over mono samples.
pub struct FrameExtractor {
    sample_rate: u32,
    /// The last `CHROMA_FFT` samples (oldest first), zero-padded at the start.
    history: Vec<f32>,
    /// Samples received since the last frame.
    pending: usize,
    hops: u64,
    fine: Arc<dyn RealToComplex<f32>>,
    coarse: Arc<dyn RealToComplex<f32>>,
    fine_window: Vec<f32>,
    coarse_window: Vec<f32>,
    fine_in: Vec<f32>,
    coarse_in: Vec<f32>,
    fine_out: Vec<realfft::num_complex::Complex<f32>>,
    coarse_out: Vec<realfft::num_complex::Complex<f32>>,
    prev_log_mag: Vec<f32>,
    prev_bands: [f32; ATTACK_BANDS],
    band_of_bin: Vec<usize>,
    pc_of_bin: Vec<Option<usize>>,
    /// Lowest bin searched for the fundamental of a harmonic (~50 Hz).
    fundamental_min_bin: usize,
}

fn hann(n: usize) -> Vec<f32> {
    (0..n).map(|i| 0.5 - 0.5 * (2.0 * std::f32::consts::PI * i as f32 / n as f32).cos()).collect()
}

impl FrameExtractor {
    pub fn new(sample_rate: u32) -> Self {
        let mut planner = RealFftPlanner::<f32>::new();
        let fine = planner.plan_fft_forward(FINE_FFT);
        let coarse = planner.plan_fft_forward(CHROMA_FFT);
        let sr = sample_rate.max(1) as f32;
        // Log-spaced bands 40 Hz .. Nyquist for the attack measure.
        let lo = 40.0f32;
        let hi = (sr / 2.0).max(lo * 2.0);
        let band_of_bin = (0..=FINE_FFT / 2)
            .map(|k| {
                let f = (k as f32 * sr / FINE_FFT as f32).max(lo);
                let x = (f / lo).ln() / (hi / lo).ln();
                ((x * ATTACK_BANDS as f32) as usize).min(ATTACK_BANDS - 1)
            })
            .collect();
        let pc_of_bin = (0..=CHROMA_FFT / 2)
            .map(|k| {
                let f = k as f32 * sr / CHROMA_FFT as f32;
                if (CHROMA_LO_HZ..=CHROMA_HI_HZ).contains(&f) {
                    // MIDI note number; pitch class 0 = C.
                    let midi = 69.0 + 12.0 * (f / 440.0).log2();
                    Some((midi.round() as i64).rem_euclid(12) as usize)
                } else {
                    None
                }
            })
            .collect();
        FrameExtractor {
            sample_rate,
            history: vec![0.0; CHROMA_FFT],
            pending: 0,
            hops: 0,
            fine_in: fine.make_input_vec(),
            fine_out: fine.make_output_vec(),
            coarse_in: coarse.make_input_vec(),
            coarse_out: coarse.make_output_vec(),
            fine,
            coarse,
            fine_window: hann(FINE_FFT),
            coarse_window: hann(CHROMA_FFT),
            prev_log_mag: vec![0.0; FINE_FFT / 2 + 1],
            prev_bands: [0.0; ATTACK_BANDS],
            band_of_bin,
            pc_of_bin,
            fundamental_min_bin: (50.0 * CHROMA_FFT as f32 / sr).ceil() as usize,
        }
    }

    pub fn sample_rate(&self) -> u32 {
        self.sample_rate
    }

    /// Frames per second of audio.
    pub fn frame_rate(&self) -> f32 {
        self.sample_rate as f32 / HOP as f32
    }

    /// Feed mono samples; every completed hop yields one frame through `out`.
    /// Non-finite samples are treated as silence so no NaN reaches the features.
    pub fn push(&mut self, mono: &[f32], mut out: impl FnMut(FrameFeatures)) {
        let mut rest = mono;
        while !rest.is_empty() {
            let take = (HOP - self.pending).min(rest.len());
            self.history.drain(..take);
            self.history.extend(rest[..take].iter().map(|&s| if s.is_finite() { s.clamp(-8.0, 8.0) } else { 0.0 }));
            self.pending += take;
            rest = &rest[take..];
            if self.pending == HOP {
                self.pending = 0;
                out(self.frame());
            }
        }
    }

    fn frame(&mut self) -> FrameFeatures {
        let sr = self.sample_rate.max(1) as f32;
        let n = self.history.len();
        let hop = &self.history[n - HOP..];
        let power = hop.iter().map(|s| s * s).sum::<f32>() / HOP as f32;

        for (i, (dst, w)) in self.fine_in.iter_mut().zip(&self.fine_window).enumerate() {
            *dst = self.history[n - FINE_FFT + i] * w;
        }
        // Forward FFT of a buffer of the planned length cannot fail.
        let _ = self.fine.process(&mut self.fine_in, &mut self.fine_out);
        let scale = 2.0 / FINE_FFT as f32;
        let mut total = 0.0f32;
        let mut weighted = 0.0f32;
        let mut flux = 0.0f32;
        let mut bands = [0.0f32; ATTACK_BANDS];
        let bin_hz = sr / FINE_FFT as f32;
        let mags: Vec<f32> = self.fine_out.iter().map(|c| c.norm() * scale).collect();
        for (k, &m) in mags.iter().enumerate() {
            let p = m * m;
            total += p;
            weighted += p * k as f32 * bin_hz;
            let lm = (1.0 + 100.0 * m).ln();
            flux += (lm - self.prev_log_mag[k]).max(0.0);
            self.prev_log_mag[k] = lm;
            bands[self.band_of_bin[k]] += m;
        }
        let (centroid_hz, rolloff_hz) = if total > 1e-12 {
            let target = 0.85 * total;
            let mut acc = 0.0;
            let mut roll = 0.0;
            for (k, &m) in mags.iter().enumerate() {
                acc += m * m;
                if acc >= target {
                    roll = k as f32 * bin_hz;
                    break;
                }
            }
            (weighted / total, roll)
        } else {
            (0.0, 0.0)
        };
        let band_sum: f32 = bands.iter().sum();
        let rise: f32 = bands.iter().zip(&self.prev_bands).map(|(b, p)| (b - p).max(0.0)).sum();
        let attack = if band_sum > 1e-6 { rise / band_sum } else { 0.0 };
        self.prev_bands = bands;

        self.hops += 1;
        let (chroma, roughness) = if self.hops.is_multiple_of(CHROMA_EVERY as u64) {
            let (c, r) = self.chroma_and_roughness();
            (Some(c), Some(r))
        } else {
            (None, None)
        };
        FrameFeatures { power, centroid_hz, rolloff_hz, flux, attack, chroma, roughness }
    }

    fn chroma_and_roughness(&mut self) -> ([f32; 12], f32) {
        for (i, (dst, w)) in self.coarse_in.iter_mut().zip(&self.coarse_window).enumerate() {
            *dst = self.history[i] * w;
        }
        let _ = self.coarse.process(&mut self.coarse_in, &mut self.coarse_out);
        let scale = 2.0 / CHROMA_FFT as f32;
        let mags: Vec<f32> = self.coarse_out.iter().map(|c| c.norm() * scale).collect();
        let is_peak = |k: usize| k > 0 && k + 1 < mags.len() && mags[k] > mags[k - 1] && mags[k] >= mags[k + 1];
        // A stronger peak near k/h means this peak is probably that note's h-th harmonic.
        let has_stronger_fundamental = |k: usize, h: usize| {
            let f = k as f32 / h as f32;
            let c = f.round() as usize;
            (c.saturating_sub(1)..=c + 1).any(|j| j >= self.fundamental_min_bin && is_peak(j) && mags[j] > mags[k])
        };
        let mut chroma = [0.0f32; 12];
        // Only spectral peaks count (a bin above both neighbours): this keeps the broadband
        // floor of drums and noise from filling every pitch class. Peaks that look like the
        // 3rd or 5th harmonic of a stronger lower peak are damped: those harmonics sound a
        // fifth and a major third above the note and pulled the estimate to the dominant.
        for k in 1..mags.len() - 1 {
            if let Some(pc) = self.pc_of_bin[k] {
                if is_peak(k) {
                    let mut w = 1.0;
                    if has_stronger_fundamental(k, 3) {
                        w *= 0.2;
                    }
                    if has_stronger_fundamental(k, 5) {
                        w *= 0.2;
                    }
                    chroma[pc] += w * mags[k];
                }
            }
        }
        // Roughness from the strongest peaks (frequency refined by parabolic interpolation,
        // so two partials a few bins apart are placed where they really are).
        let bin_hz = self.sample_rate.max(1) as f32 / CHROMA_FFT as f32;
        let (lo, hi) = (((ROUGH_LO_HZ / bin_hz) as usize).max(1), ((ROUGH_HI_HZ / bin_hz) as usize).min(mags.len() - 2));
        let mut peaks: Vec<(f32, f32)> = (lo..=hi)
            .filter(|&k| is_peak(k))
            .map(|k| {
                let (a, b, c) = (mags[k - 1], mags[k], mags[k + 1]);
                let den = a - 2.0 * b + c;
                let off = if den.abs() > 1e-12 { (0.5 * (a - c) / den).clamp(-0.5, 0.5) } else { 0.0 };
                ((k as f32 + off) * bin_hz, b)
            })
            .collect();
        peaks.sort_by(|x, y| y.1.total_cmp(&x.1));
        peaks.truncate(ROUGH_PEAKS);
        (chroma, roughness(&peaks))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine(freq: f32, sr: u32, secs: f32) -> Vec<f32> {
        (0..(sr as f32 * secs) as usize).map(|i| (2.0 * std::f32::consts::PI * freq * i as f32 / sr as f32).sin()).collect()
    }

    #[test]
    fn a_sine_has_its_centroid_power_and_pitch_class() {
        let mut fx = FrameExtractor::new(44100);
        let mut frames = Vec::new();
        fx.push(&sine(440.0, 44100, 1.0), |f| frames.push(f));
        assert_eq!(frames.len(), 44100 / HOP);
        let last = frames.last().unwrap();
        assert!((last.power - 0.5).abs() < 0.01, "power {}", last.power);
        assert!((last.centroid_hz - 440.0).abs() < 30.0, "centroid {}", last.centroid_hz);
        let chroma = frames.iter().rev().find_map(|f| f.chroma).unwrap();
        let best = (0..12).max_by(|&a, &b| chroma[a].total_cmp(&chroma[b])).unwrap();
        assert_eq!(best, 9, "A is pitch class 9: {chroma:?}");
    }

    #[test]
    fn pushing_in_odd_chunks_gives_the_same_frames_as_one_push() {
        let x = sine(330.0, 22050, 0.5);
        let mut a = Vec::new();
        FrameExtractor::new(22050).push(&x, |f| a.push(f));
        let mut b = Vec::new();
        let mut fx = FrameExtractor::new(22050);
        for chunk in x.chunks(77) {
            fx.push(chunk, |f| b.push(f));
        }
        assert_eq!(a, b);
    }

    #[test]
    fn roughness_is_zero_for_one_tone_high_for_a_semitone_and_low_for_a_fifth() {
        assert_eq!(roughness(&[(440.0, 1.0)]), 0.0);
        let semitone = roughness(&[(440.0, 1.0), (466.2, 1.0)]);
        let fifth = roughness(&[(440.0, 1.0), (660.0, 1.0)]);
        let octave = roughness(&[(440.0, 1.0), (880.0, 1.0)]);
        assert!(semitone > 4.0 * fifth && fifth > octave, "semitone {semitone}, fifth {fifth}, octave {octave}");
        // Independent of loudness.
        assert!((roughness(&[(440.0, 0.5), (466.2, 0.5)]) - roughness(&[(440.0, 2.0), (466.2, 2.0)])).abs() < 1e-6);
    }

    #[test]
    fn a_minor_second_in_audio_reads_rougher_than_a_fifth() {
        let sr = 22050;
        let tone = |a: f32, b: f32| -> Vec<f32> { sine(a, sr, 1.0).iter().zip(sine(b, sr, 1.0)).map(|(x, y)| 0.3 * (x + y)).collect() };
        let rough = |x: &[f32]| {
            let mut v = Vec::new();
            FrameExtractor::new(sr).push(x, |f| v.extend(f.roughness));
            v.iter().skip(2).sum::<f32>() / (v.len() - 2) as f32
        };
        let (second, fifth) = (rough(&tone(440.0, 466.2)), rough(&tone(440.0, 660.0)));
        assert!(second > 3.0 * fifth, "minor second {second}, fifth {fifth}");
    }

    #[test]
    fn nan_samples_are_read_as_silence() {
        let mut frames = Vec::new();
        FrameExtractor::new(8000).push(&vec![f32::NAN; 4000], |f| frames.push(f));
        assert!(frames.iter().all(|f| f.power == 0.0 && f.flux == 0.0 && f.centroid_hz == 0.0));
    }
}
