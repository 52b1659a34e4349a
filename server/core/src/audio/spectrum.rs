//! Magnitude spectrum (real FFT, Hann window) and the 64 log-spaced display bands.
//!
//! Conventions (also in docs/analysis.md):
//! * window: periodic Hann, `w[i] = 0.5 - 0.5 cos(2 pi i / N)`;
//! * magnitude normalisation: `|X_k| * 2 / sum(w)`, so a sine of amplitude A centred on a bin
//!   reads A at that bin (DC and Nyquist are halved accordingly);
//! * bands: edges `20 * (16000/20)^(b/64)` Hz; a band's amplitude is the largest bin magnitude
//!   inside it, or the magnitude interpolated at its centre when no bin falls inside (the low
//!   bands are narrower than one bin at 2048 points);
//! * band value: `clamp((20 log10(a) + TILT_DB_PER_OCT * log2(fc / 1 kHz) - FLOOR_DB) / -FLOOR_DB, 0, 1)`,
//!   i.e. -72 dB -> 0, 0 dBFS -> 1, with a +3 dB/octave tilt so that music's falling spectrum
//!   still moves the high bands.

use crate::frame::NUM_BANDS;
use rustfft::num_complex::Complex32;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

/// Lowest band edge (Hz).
pub const BAND_LO_HZ: f32 = 20.0;
/// Highest band edge (Hz).
pub const BAND_HI_HZ: f32 = 16_000.0;
/// dB value that maps to 0 (and 0 dBFS maps to 1).
pub const FLOOR_DB: f32 = -72.0;
/// Display tilt in dB per octave, relative to 1 kHz.
pub const TILT_DB_PER_OCT: f32 = 3.0;

/// Periodic Hann window of length `n`.
pub fn hann(n: usize) -> Vec<f32> {
    (0..n).map(|i| (0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / n as f64).cos()) as f32).collect()
}

/// 20 / ln 10: dB of an amplitude from its natural log.
const DB_PER_LN: f32 = 8.685_889;

/// Maps an amplitude (linear, 1 = full scale) to the documented 0..1 display scale.
pub fn amp_to_unit(amp: f32, tilt_db: f32) -> f32 {
    let db = 20.0 * amp.max(1e-9).log10() + tilt_db;
    ((db - FLOOR_DB) / -FLOOR_DB).clamp(0.0, 1.0)
}

/// A reusable windowed real FFT producing normalised magnitudes.
///
/// The real FFT is done the standard way (as the `realfft` crate does it, with the same
/// arithmetic, so the magnitudes are the same bits): the `n` real samples packed as `n/2`
/// complex ones, one complex FFT of `n/2`, then each pair of bins `k`, `n/2 - k` untangled with
/// a twiddle factor. Here the untangling goes straight to magnitudes in one pass, with no
/// complex spectrum written and read again; realfft's separate pass was 12% of the analysis
/// profile.
pub struct Spectrum {
    n: usize,
    window: Vec<f32>,
    fft: Arc<dyn Fft<f32>>,
    input: Vec<f32>,
    packed: Vec<Complex32>,
    output: Vec<Complex32>,
    scratch: Vec<Complex32>,
    /// `exp(-2 pi i k / n) / 2` for k = 1..(n/2 + 1)/2 (realfft's twiddles), real and
    /// imaginary parts apart.
    tw_re: Vec<f32>,
    tw_im: Vec<f32>,
    /// Scratch: the paired bins' real and imaginary parts, one array each.
    soa: [Vec<f32>; 4],
    mags: Vec<f32>,
    norm: f32,
}

impl Spectrum {
    /// `n` must be even and at least 4 (callers validate powers of two).
    pub fn new(n: usize) -> Self {
        let half = n / 2;
        let fft = FftPlanner::<f32>::new().plan_fft_forward(half);
        let window = hann(n);
        let sum: f32 = window.iter().sum();
        let twiddles: Vec<Complex32> = (1..(half + 1) / 2)
            .map(|k| {
                let angle = -2f64 * std::f64::consts::PI / n as f64 * k as f64;
                Complex32::new(angle.cos() as f32, angle.sin() as f32) * 0.5f32
            })
            .collect();
        let pairs = twiddles.len();
        Spectrum {
            n,
            input: vec![0.0; n],
            packed: vec![Complex32::new(0.0, 0.0); half],
            output: vec![Complex32::new(0.0, 0.0); half],
            scratch: vec![Complex32::new(0.0, 0.0); fft.get_outofplace_scratch_len()],
            fft,
            window,
            tw_re: twiddles.iter().map(|t| t.re).collect(),
            tw_im: twiddles.iter().map(|t| t.im).collect(),
            soa: std::array::from_fn(|_| vec![0.0; pairs]),
            mags: vec![0.0; half + 1],
            norm: 2.0 / sum,
        }
    }

    pub fn size(&self) -> usize {
        self.n
    }

    /// Buffer to fill with the newest `n` samples (oldest first) before [`Spectrum::compute`].
    pub fn input_mut(&mut self) -> &mut [f32] {
        &mut self.input
    }

    /// Windows the input buffer, transforms it and returns `n/2 + 1` normalised magnitudes.
    pub fn compute(&mut self) -> &[f32] {
        let input = std::mem::take(&mut self.input);
        self.compute_from(&input, &[]);
        self.input = input;
        &self.mags
    }

    /// [`Spectrum::compute`] of the `n` samples `older` followed by `newer` (the two halves of
    /// a ring buffer), read in place: the window is applied while packing, with no copy first.
    /// Lengths that do not add up to `n` give zero magnitudes.
    pub fn compute_from(&mut self, older: &[f32], newer: &[f32]) -> &[f32] {
        let half = self.n / 2;
        if older.len() + newer.len() != self.n {
            self.mags.iter_mut().for_each(|m| *m = 0.0);
            return &self.mags;
        }
        let (w_old, w_new) = self.window.split_at(older.len());
        let (p_old, mut p_new) = self.packed.split_at_mut(older.len() / 2);
        let pack = |p: &mut [Complex32], x: &[f32], w: &[f32]| {
            for ((p, x), w) in p.iter_mut().zip(x.chunks_exact(2)).zip(w.chunks_exact(2)) {
                *p = Complex32::new(x[0] * w[0], x[1] * w[1]);
            }
        };
        pack(p_old, older, w_old);
        let (mut newer, mut w_new) = (newer, w_new);
        if older.len() % 2 == 1 {
            // the pair that straddles the two halves
            let last = older.len() - 1;
            p_new[0] = Complex32::new(older[last] * w_old[last], newer[0] * w_new[0]);
            (p_new, newer, w_new) = (&mut p_new[1..], &newer[1..], &w_new[1..]);
        }
        pack(p_new, newer, w_new);
        self.fft.process_outofplace_with_scratch(&mut self.packed, &mut self.output, &mut self.scratch);
        let norm = self.norm;
        // sqrt of the squared norm: Complex::norm goes through libm's hypot, which was 12% of
        // the analysis profile; FFT outputs are far from where hypot's overflow care matters.
        let mag = |re: f32, im: f32| (re * re + im * im).sqrt() * norm;
        let first = self.output[0];
        self.mags[0] = mag(first.re + first.im, 0.0);
        self.mags[half] = mag(first.re - first.im, 0.0);
        // Bins k = 1..=pairs pair with n/2 - k: read straight from the FFT output (the
        // compiler de-interleaves and reverses four pairs at a time in registers; a separate
        // gather into plain arrays first cost a store and a load per value).
        let pairs = self.tw_re.len();
        let [xr, _, yr, _] = &mut self.soa;
        let xs = self.output[1..=pairs].iter();
        let ys = self.output[half - pairs..half].iter().rev();
        let tws = self.tw_re.iter().zip(&self.tw_im);
        for ((x, y), ((xr, yr), (&twr, &twi))) in xs.zip(ys).zip(xr.iter_mut().zip(yr.iter_mut()).zip(tws)) {
            let (sum_re, sum_im) = (x.re + y.re, x.im + y.im);
            let (diff_re, diff_im) = (x.re - y.re, x.im - y.im);
            let half_sum_re = 0.5 * sum_re;
            let half_diff_im = 0.5 * diff_im;
            let tw_re = sum_im * twr + diff_re * twi;
            let tw_im = sum_im * twi - diff_re * twr;
            // bin k into xr, bin n/2 - k into yr
            *xr = mag(half_sum_re + tw_re, half_diff_im + tw_im);
            *yr = mag(half_sum_re - tw_re, tw_im - half_diff_im);
        }
        self.mags[1..=pairs].copy_from_slice(xr);
        for (m, y) in self.mags[half - pairs..half].iter_mut().rev().zip(yr.iter()) {
            *m = *y;
        }
        if half % 2 == 0 && half >= 2 {
            // the centre bin n/4 is its own partner: conjugated, same magnitude
            let c = self.output[half / 2];
            self.mags[half / 2] = mag(c.re, c.im);
        }
        &self.mags
    }

    /// Magnitudes of the last [`Spectrum::compute`].
    pub fn mags(&self) -> &[f32] {
        &self.mags
    }
}

/// Precomputed mapping of FFT bins to the 64 display bands for one sample rate and FFT size.
pub struct BandMap {
    /// Per band: first and one-past-last bin inside it (may be empty).
    ranges: Vec<(usize, usize)>,
    /// Per band: centre frequency in bins (fractional), for bands with no bin inside.
    centre_bin: Vec<f32>,
    /// Per band: display tilt in dB.
    tilt: Vec<f32>,
    /// Per band: false when the band lies above Nyquist (always 0).
    valid: Vec<bool>,
    /// Per band: amplitudes below this map to exactly 0 ([`amp_to_unit`] clamps them), so
    /// `bands` sets them to 0 and takes the log of at least this bound. The bound sits
    /// 0.0009 dB under the floor, far beyond the few 1e-5 dB of f32 rounding in the dB
    /// mapping, so no amplitude that maps above 0 is below it.
    zero_below: Vec<f32>,
}

/// Edges of the display bands in Hz (`NUM_BANDS + 1` values).
pub fn band_edges() -> Vec<f32> {
    (0..=NUM_BANDS)
        .map(|b| BAND_LO_HZ * (BAND_HI_HZ / BAND_LO_HZ).powf(b as f32 / NUM_BANDS as f32))
        .collect()
}

impl BandMap {
    pub fn new(sample_rate: u32, fft_size: usize) -> Self {
        let bin_hz = sample_rate as f32 / fft_size as f32;
        let nyq = sample_rate as f32 / 2.0;
        let edges = band_edges();
        let mut ranges = Vec::with_capacity(NUM_BANDS);
        let mut centre_bin = Vec::with_capacity(NUM_BANDS);
        let mut tilt = Vec::with_capacity(NUM_BANDS);
        let mut valid = Vec::with_capacity(NUM_BANDS);
        for b in 0..NUM_BANDS {
            let (lo, hi) = (edges[b], edges[b + 1]);
            let first = (lo / bin_hz).ceil() as usize;
            let last = ((hi / bin_hz).ceil() as usize).min(fft_size / 2 + 1);
            ranges.push((first, last.max(first)));
            let fc = (lo * hi).sqrt();
            centre_bin.push(fc / bin_hz);
            tilt.push(TILT_DB_PER_OCT * (fc / 1000.0).log2());
            valid.push(fc < nyq);
        }
        let zero_below = tilt.iter().map(|t| (10f64.powf((FLOOR_DB - t) as f64 / 20.0) * 0.9999) as f32).collect();
        BandMap { ranges, centre_bin, tilt, valid, zero_below }
    }

    /// Fills `out` (64 values) with band amplitudes mapped to 0..1: [`amp_to_unit`] to within
    /// 1e-6 (the unit test sweeps every band from its zero bound to 0 dBFS and beyond).
    ///
    /// The amplitudes first, then the dB mapping of all 64 at once with [`super::fast_ln`]:
    /// one loop that vectorises, where a `log10` call per band was 2.7% of the analysis's
    /// instructions. Below a band's `zero_below` the value is exactly 0, as before; the log
    /// is taken of at least that bound, so its argument is always a normal positive float.
    pub fn bands(&self, mags: &[f32], out: &mut [f32]) {
        let mut amp = [0.0f32; NUM_BANDS];
        for (b, a) in amp.iter_mut().enumerate() {
            if self.valid[b] {
                *a = self.band_amp(mags, b);
            }
        }
        let out = &mut out[..NUM_BANDS];
        let (zb, tilt) = (&self.zero_below[..NUM_BANDS], &self.tilt[..NUM_BANDS]);
        for b in 0..NUM_BANDS {
            let db = DB_PER_LN * super::fast_ln::ln(amp[b].max(zb[b])) + tilt[b];
            let v = ((db - FLOOR_DB) / -FLOOR_DB).clamp(0.0, 1.0);
            out[b] = if amp[b] < zb[b] { 0.0 } else { v };
        }
    }

    /// Linear band amplitude (before the dB mapping).
    #[inline]
    pub fn band_amp(&self, mags: &[f32], b: usize) -> f32 {
        let (first, last) = self.ranges[b];
        if first < last && last <= mags.len() {
            let bins = &mags[first..last];
            if bins.len() < 8 {
                // the narrow bands: a plain fold (the lanes' set-up and reduction cost more
                // than a few comparisons); a maximum is the same in any order
                bins.iter().fold(0.0f32, |m, &x| if x > m { x } else { m })
            } else {
                // in lanes: the same maximum, without a chain of dependent comparisons
                super::lanes::max_from_zero(bins)
            }
        } else {
            let c = self.centre_bin[b];
            let i = c.floor() as usize;
            if i + 1 >= mags.len() {
                return 0.0;
            }
            let f = c - i as f32;
            mags[i] * (1.0 - f) + mags[i + 1] * f
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Plain O(N^2) DFT in f64: the reference the FFT path is checked against.
    fn naive_dft_mags(x: &[f32]) -> Vec<f64> {
        let n = x.len();
        let w = hann(n);
        let sum: f64 = w.iter().map(|v| *v as f64).sum();
        (0..=n / 2)
            .map(|k| {
                let (mut re, mut im) = (0.0f64, 0.0f64);
                for (i, &s) in x.iter().enumerate() {
                    let v = s as f64 * w[i] as f64;
                    let ph = -std::f64::consts::TAU * (k * i) as f64 / n as f64;
                    re += v * ph.cos();
                    im += v * ph.sin();
                }
                (re * re + im * im).sqrt() * 2.0 / sum
            })
            .collect()
    }

    #[test]
    fn fft_magnitudes_match_naive_dft_within_1e_5() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for &n in &[256usize, 1024, 2048] {
            let x: Vec<f32> = (0..n).map(|_| rng.random_range(-1.0f32..1.0)).collect();
            let mut s = Spectrum::new(n);
            s.input_mut().copy_from_slice(&x);
            let got = s.compute().to_vec();
            let want = naive_dft_mags(&x);
            let peak = want.iter().cloned().fold(0.0, f64::max);
            for (k, (g, w)) in got.iter().zip(want.iter()).enumerate() {
                assert!(((*g as f64) - w).abs() <= 1e-5 * peak.max(1.0), "n={n} bin {k}: fft {g} dft {w}");
            }
        }
    }

    #[test]
    fn ring_halves_at_any_split_give_the_same_magnitudes_as_one_buffer() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for &n in &[256usize, 1024] {
            let x: Vec<f32> = (0..n).map(|_| rng.random_range(-1.0f32..1.0)).collect();
            let mut s = Spectrum::new(n);
            s.input_mut().copy_from_slice(&x);
            let want = s.compute().to_vec();
            for split in [0, 1, 2, 3, n / 2 - 1, n / 2, n - 1, n] {
                let got = s.compute_from(&x[..split], &x[split..]).to_vec();
                assert_eq!(got, want, "n {n} split {split}");
            }
            assert!(s.compute_from(&x[..10], &[]).iter().all(|m| *m == 0.0), "wrong length gives zeros");
        }
    }

    #[test]
    fn bin_centred_sine_reads_its_amplitude() {
        let n = 2048;
        let mut s = Spectrum::new(n);
        let k = 93;
        for (i, x) in s.input_mut().iter_mut().enumerate() {
            *x = 0.5 * (std::f64::consts::TAU * (k * i) as f64 / n as f64).sin() as f32;
        }
        let m = s.compute();
        assert!((m[k] - 0.5).abs() < 1e-4, "got {}", m[k]);
    }

    #[test]
    fn sine_lands_in_the_band_that_contains_it() {
        let sr = 44_100;
        let n = 2048;
        let edges = band_edges();
        let map = BandMap::new(sr, n);
        let mut s = Spectrum::new(n);
        // Band centres from ~250 Hz up, where bands are wider than one FFT bin.
        for b in (24..NUM_BANDS).step_by(5) {
            let f = (edges[b] * edges[b + 1]).sqrt() as f64;
            for (i, x) in s.input_mut().iter_mut().enumerate() {
                *x = 0.5 * (std::f64::consts::TAU * f * i as f64 / sr as f64).sin() as f32;
            }
            let mags = s.compute().to_vec();
            let mut out = vec![0.0; NUM_BANDS];
            map.bands(&mags, &mut out);
            // Compare linear amplitudes: the display tilt would favour higher neighbours.
            let amps: Vec<f32> = (0..NUM_BANDS).map(|j| map.band_amp(&mags, j)).collect();
            let best = (0..NUM_BANDS).max_by(|a, c| amps[*a].total_cmp(&amps[*c])).unwrap();
            assert_eq!(best, b, "{f:.1} Hz peaked in band {best}, expected {b}");
            assert!(out[b] > 0.8, "band value {}", out[b]);
        }
    }

    #[test]
    fn skipping_the_log_below_the_floor_gives_amp_to_units_value_bit_for_bit() {
        // Amplitudes in a narrow sweep around every band's bound, and far below and above it:
        // the short cut in `bands` must give exactly what the full mapping gives.
        let map = BandMap::new(44_100, 2048);
        let mut checked_zero = 0;
        for b in 0..NUM_BANDS {
            let z = map.zero_below[b];
            for i in -2000..=2000 {
                for a in [z * (1.0 + i as f32 * 1e-6), z * 1e-3, z * 1e-9, 0.0] {
                    let full = amp_to_unit(a, map.tilt[b]);
                    if a < z {
                        assert_eq!(full.to_bits(), 0.0f32.to_bits(), "band {b} amp {a:e} maps to {full}");
                        checked_zero += 1;
                    }
                }
            }
        }
        assert!(checked_zero > 4000 * NUM_BANDS);
    }

    #[test]
    fn bands_map_amplitudes_as_amp_to_unit_does_within_1e_6() {
        // one bin per band carries the amplitude (a band's value is the largest of its bins,
        // or its centre's interpolation where it holds no bin), swept over 100 dB from just
        // under the band's zero bound
        let map = BandMap::new(44_100, 2048);
        let mut mags = vec![0.0f32; 1025];
        let mut out = vec![0.0f32; NUM_BANDS];
        let (mut worst, mut nonzero) = (0.0f32, 0);
        for step in 0..=4000 {
            let gain = 10f32.powf(step as f32 / 4000.0 * 5.0) * 0.999;
            mags.iter_mut().for_each(|m| *m = 0.0);
            let mut want = [0.0f32; NUM_BANDS];
            for b in 0..NUM_BANDS {
                let a = map.zero_below[b] * gain;
                let (first, last) = map.ranges[b];
                if first < last {
                    mags[first] = a;
                }
            }
            for (b, w) in want.iter_mut().enumerate() {
                let a = map.band_amp(&mags, b);
                *w = if !map.valid[b] || a < map.zero_below[b] { 0.0 } else { amp_to_unit(a, map.tilt[b]) };
            }
            map.bands(&mags, &mut out);
            for b in 0..NUM_BANDS {
                worst = worst.max((out[b] - want[b]).abs());
                assert_eq!(out[b] == 0.0, want[b] == 0.0, "band {b} gain {gain}: {} vs {}", out[b], want[b]);
                nonzero += usize::from(out[b] > 0.0 && out[b] < 1.0);
            }
        }
        eprintln!("largest difference {worst:e}");
        assert!(worst <= 1e-6, "largest difference {worst:e}");
        assert!(nonzero > 100_000, "{nonzero} values inside (0, 1)");
    }

    #[test]
    fn silence_maps_to_zero_bands_and_bands_above_nyquist_stay_zero() {
        let map = BandMap::new(8_000, 256);
        let mags = vec![1.0f32; 129];
        let mut out = vec![0.0; NUM_BANDS];
        map.bands(&mags, &mut out);
        let edges = band_edges();
        for b in 0..NUM_BANDS {
            if (edges[b] * edges[b + 1]).sqrt() >= 4000.0 {
                assert_eq!(out[b], 0.0, "band {b} above Nyquist");
            }
        }
        let zeros = vec![0.0f32; 129];
        map.bands(&zeros, &mut out);
        assert!(out.iter().all(|v| *v == 0.0));
    }
}
