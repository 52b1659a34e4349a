//! Streaming decimation by a power of two, for analyses that read only the low part of the
//! spectrum.
//!
//! The harmonic cue's chroma reads 60-2000 Hz. At 44.1 kHz an eighth of the sample rate
//! (5512.5 Hz) still holds that band, and a 512-point FFT there has the same 10.8 Hz bins
//! and the same 93 ms window as a 4096-point FFT at the full rate, for an eighth of the
//! transform's work.
//!
//! The decimation is a chain of halving stages, each a half-band low-pass (a Kaiser-windowed
//! sinc cut at a quarter of its input rate, so every other tap is zero) followed by keeping
//! every second sample. A stage must stop only what its own halving folds onto the kept band
//! `0..keep_hz` (`rate/2 - keep_hz .. rate/2`); whatever it folds elsewhere stays outside the
//! band, or lands where a later stage stops it. So the early stages, where the rate is high,
//! have wide transition bands and few taps: at 44.1 kHz and 60 dB the stages have 11, 15 and
//! 31 taps, of which 7, 9 and 17 are not zero: 7.9 multiply-adds per input sample, where one
//! low-pass cut at the final Nyquist frequency before keeping every eighth sample needs 107
//! taps (13.4 per input sample).

/// The largest power-of-two factor that keeps at least `min_rate_hz` of sample rate, at most
/// `max_factor`.
pub fn factor_for(sample_rate: f64, min_rate_hz: f64, max_factor: usize) -> usize {
    let mut d = 1;
    while d * 2 <= max_factor && sample_rate / (d * 2) as f64 >= min_rate_hz {
        d *= 2;
    }
    d
}

/// Modified Bessel function of the first kind, order 0 (its power series; it converges fast
/// for the Kaiser window's arguments, at most about 10).
fn bessel_i0(x: f64) -> f64 {
    let (mut sum, mut term, q) = (1.0, 1.0, x * x / 4.0);
    for k in 1..60 {
        term *= q / (k * k) as f64;
        sum += term;
        if term < sum * 1e-17 {
            break;
        }
    }
    sum
}

/// Taps of a half-band low-pass (cut at a quarter of the rate) whose transition band is
/// `transition` wide (as a fraction of the rate) with `atten_db` of stopband, from Kaiser's
/// design formulas. The length is `4k + 3`, so the end taps are not zero.
pub fn half_band(transition: f64, atten_db: f64) -> Vec<f64> {
    let a = atten_db.max(21.0);
    let beta = if a > 50.0 { 0.1102 * (a - 8.7) } else { 0.5842 * (a - 21.0).powf(0.4) + 0.07886 * (a - 21.0) };
    let dw = std::f64::consts::TAU * transition;
    let min_len = ((a - 8.0) / (2.285 * dw)).ceil() as usize + 1;
    let mut len = min_len.max(3);
    while len % 4 != 3 {
        len += 1;
    }
    let centre = (len - 1) as f64 / 2.0;
    let i0_beta = bessel_i0(beta);
    let mut taps: Vec<f64> = (0..len)
        .map(|j| {
            let x = j as f64 - centre;
            // sinc cut at 1/4 cycle per sample: exactly 0 at even offsets from the centre
            let sinc = if x == 0.0 {
                0.5
            } else if (x as i64) % 2 == 0 {
                0.0
            } else {
                (std::f64::consts::FRAC_PI_2 * x).sin() / (std::f64::consts::PI * x)
            };
            let r = x / centre;
            sinc * bessel_i0(beta * (1.0 - r * r).max(0.0).sqrt()) / i0_beta
        })
        .collect();
    let dc: f64 = taps.iter().sum();
    taps.iter_mut().for_each(|t| *t /= dc);
    taps
}

/// One halving stage: the half-band filter, and its input's last `len - 1` samples.
#[derive(Clone)]
struct Stage {
    /// The taps at even positions `h[0], h[2], ..., h[len-1]` (those at odd positions are 0
    /// but the centre's).
    even: Vec<f32>,
    centre: f32,
    /// Input samples kept from the last block, then the new block (scratch).
    buf: Vec<f32>,
    history: usize,
    /// Scratch: the buffer's odd- and even-indexed samples.
    odd: Vec<f32>,
    evens: Vec<f32>,
}

impl Stage {
    fn new(taps: &[f64]) -> Self {
        let len = taps.len();
        Stage {
            even: taps.iter().step_by(2).map(|&t| t as f32).collect(),
            centre: taps[(len - 1) / 2] as f32,
            buf: vec![0.0; len - 1],
            history: len - 1,
            odd: Vec::new(),
            evens: Vec::new(),
        }
    }

    /// Filters `x` (an even number of samples, continuing the stream) and appends every
    /// second output to `out`: those whose newest input is the second of each pair.
    ///
    /// With `H = len - 1` samples of history, output `m`'s inputs are `buf[2m + 1 ..= 2m + len]`
    /// (its newest sample, `buf[H + 1 + 2m]`, is the second of pair `m`). The taps at even
    /// positions `2i` read `buf[2m + 1 + 2i] = odd[m + i]`, a contiguous run in `m`, so
    /// sixteen outputs accumulate side by side (eight: 86 M instructions on music000, sixteen:
    /// 67 M, the same bits); the centre tap (odd position `2c + 1`) reads
    /// `buf[2m + 2c + 2]`.
    fn push(&mut self, x: &[f32], out: &mut Vec<f32>) {
        debug_assert!(x.len().is_multiple_of(2));
        // `buf` holds exactly the history here (cut back at the end of the last push)
        self.buf.extend_from_slice(x);
        let count = x.len() / 2;
        const B: usize = 16;
        let taps = self.even.len();
        let c = (taps - 1) / 2; // the centre tap is at position 2c + 1
        // padded with zeros so that every block reads whole runs and writes whole blocks
        let blocks = count.div_ceil(B) * B;
        self.odd.clear();
        self.odd.extend(self.buf.chunks_exact(2).map(|p| p[1]));
        self.odd.resize(blocks + taps, 0.0);
        self.evens.clear();
        self.evens.extend(self.buf.chunks_exact(2).map(|p| p[0]));
        self.evens.resize(blocks + c + 1 + B, 0.0);
        let base = out.len();
        out.resize(base + blocks, 0.0);
        for (m, dst) in (0..blocks).step_by(B).zip(out[base..].chunks_exact_mut(B)) {
            let seg = &self.odd[m..m + taps + B - 1];
            // the centre reads buf[2(m + j) + 2c + 2] = evens[m + j + c + 1]
            let mid: &[f32; B] = self.evens[m + c + 1..m + c + 1 + B].try_into().expect("padded");
            let mut acc = [0.0f32; B];
            for j in 0..B {
                acc[j] = self.centre * mid[j];
            }
            for (i, &h) in self.even.iter().enumerate() {
                for j in 0..B {
                    acc[j] += h * seg[i + j];
                }
            }
            dst.copy_from_slice(&acc);
        }
        out.truncate(base + count);
        let keep = self.buf.len() - self.history;
        self.buf.copy_within(keep.., 0);
        self.buf.truncate(self.history);
    }

    /// Gain of the stage's filter at `f` cycles per input sample.
    fn gain(&self, f: f64) -> f64 {
        let len = 2 * self.even.len() - 1;
        let tap = |j: usize| {
            if j.is_multiple_of(2) {
                self.even[j / 2] as f64
            } else if j == (len - 1) / 2 {
                self.centre as f64
            } else {
                0.0
            }
        };
        let w = std::f64::consts::TAU * f;
        let (re, im) = (0..len).fold((0.0, 0.0), |(re, im), j| (re + tap(j) * (w * j as f64).cos(), im - tap(j) * (w * j as f64).sin()));
        (re * re + im * im).sqrt()
    }
}

/// Streaming decimation by `factor` (a power of two) that keeps `0..keep_hz`.
#[derive(Clone)]
pub struct Decimator {
    factor: usize,
    stages: Vec<Stage>,
    /// Input delay in samples at the input rate (the stages' delays added up).
    delay: usize,
    scratch: [Vec<f32>; 2],
}

impl Decimator {
    /// `keep_hz` must lie below a quarter of every stage's input rate (`sample_rate / factor`
    /// above `2 keep_hz`; [`factor_for`] with `min_rate_hz` of 2.5 `keep_hz` ensures it).
    /// `factor` 1 passes the input through.
    pub fn new(sample_rate: f64, factor: usize, keep_hz: f64, atten_db: f64) -> Self {
        let factor = factor.max(1).next_power_of_two();
        let (mut stages, mut delay, mut rate, mut step) = (Vec::new(), 0, sample_rate, 1);
        while step < factor {
            // the stage keeps 0..keep_hz and stops rate/2 - keep_hz .. rate/2
            let transition = ((rate / 2.0 - 2.0 * keep_hz) / rate).max(0.02);
            let taps = half_band(transition, atten_db);
            delay += step * (taps.len() - 1) / 2;
            stages.push(Stage::new(&taps));
            rate /= 2.0;
            step *= 2;
        }
        Decimator { factor, stages, delay, scratch: [Vec::new(), Vec::new()] }
    }

    pub fn factor(&self) -> usize {
        self.factor
    }

    /// Taps of each stage.
    pub fn stage_lengths(&self) -> Vec<usize> {
        self.stages.iter().map(|s| 2 * s.even.len() - 1).collect()
    }

    /// The chain's delay in input samples: an output stands for the input this far before
    /// its newest sample.
    pub fn delay(&self) -> usize {
        self.delay
    }

    /// Feeds the next `x.len()` input samples (a multiple of `factor`) and appends the
    /// `x.len() / factor` outputs they complete to `out`.
    pub fn push(&mut self, x: &[f32], out: &mut Vec<f32>) {
        debug_assert!(x.len().is_multiple_of(self.factor));
        let n = self.stages.len();
        if n == 0 {
            out.extend_from_slice(x);
            return;
        }
        // the first stage reads `x` itself (each stage copies its input into its own buffer)
        let [a, b] = &mut self.scratch;
        for (k, s) in self.stages.iter_mut().enumerate() {
            let src: &[f32] = if k == 0 { x } else { a };
            if k + 1 == n {
                s.push(src, out);
            } else {
                b.clear();
                s.push(src, b);
                std::mem::swap(a, b);
            }
        }
    }

    /// Gain of each stage at `hz` (the input rate halves from one stage to the next).
    pub fn stage_gains(&self, sample_rate: f64, hz: f64) -> Vec<f64> {
        let mut rate = sample_rate;
        self.stages
            .iter()
            .map(|s| {
                let g = s.gain(hz / rate);
                rate /= 2.0;
                g
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors_keep_the_rate_asked_for() {
        assert_eq!(factor_for(44_100.0, 5000.0, 64), 8);
        assert_eq!(factor_for(48_000.0, 5000.0, 64), 8);
        assert_eq!(factor_for(192_000.0, 5000.0, 64), 32);
        assert_eq!(factor_for(16_000.0, 5000.0, 64), 2);
        assert_eq!(factor_for(8_000.0, 5000.0, 64), 1);
        assert_eq!(factor_for(192_000.0, 5000.0, 4), 4);
    }

    #[test]
    fn half_bands_have_zeros_at_even_offsets_and_the_length_asked_for() {
        for tr in [0.1, 0.137, 0.2, 0.4] {
            let h = half_band(tr, 60.0);
            let c = (h.len() - 1) / 2;
            assert_eq!(h.len() % 4, 3, "transition {tr}: length {}", h.len());
            assert!(h.len() as f64 >= 52.0 / (2.285 * std::f64::consts::TAU * tr), "transition {tr}: {} taps", h.len());
            for (j, t) in h.iter().enumerate() {
                if j != c && (j as i64 - c as i64) % 2 == 0 {
                    assert_eq!(*t, 0.0, "tap {j}");
                }
            }
        }
        assert_eq!(Decimator::new(44_100.0, 8, 2000.0, 60.0).stage_lengths(), vec![11, 15, 31]);
    }

    /// Amplitude of a sine at `f` cycles per sample in `y` (least squares against sin and cos).
    fn amplitude(y: &[f32], f: f64) -> f64 {
        let w = std::f64::consts::TAU * f;
        let (mut ss, mut cc, mut sy, mut cy, mut sc) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (i, &v) in y.iter().enumerate() {
            let (s, c) = (w * i as f64).sin_cos();
            ss += s * s;
            cc += c * c;
            sc += s * c;
            sy += s * v as f64;
            cy += c * v as f64;
        }
        let det = ss * cc - sc * sc;
        let (a, b) = ((sy * cc - cy * sc) / det, (cy * ss - sy * sc) / det);
        (a * a + b * b).sqrt()
    }

    /// Decimates a unit sine at `hz` in blocks of 512 and measures the output's amplitude at
    /// the frequency it lands on.
    fn through(sr: f64, factor: usize, hz: f64) -> f64 {
        let mut d = Decimator::new(sr, factor, 2000.0, 60.0);
        let x: Vec<f32> = (0..32 * 512).map(|i| (std::f64::consts::TAU * hz * i as f64 / sr).sin() as f32).collect();
        let mut y = Vec::new();
        for block in x.chunks(512) {
            d.push(block, &mut y);
        }
        let out_rate = sr / factor as f64;
        let folded = (hz % out_rate).min(out_rate - hz % out_rate);
        amplitude(&y[y.len() / 4..], folded / out_rate)
    }

    #[test]
    fn the_chain_keeps_the_band_and_stops_what_would_alias_onto_it() {
        for (sr, factor) in [(44_100.0, 8), (48_000.0, 8), (96_000.0, 16), (16_000.0, 2)] {
            let out_rate = sr / factor as f64;
            for hz in [60.0, 440.0, 1000.0, 1990.0] {
                let g = 20.0 * through(sr, factor, hz).log10();
                assert!(g.abs() < 0.05, "{sr}/{factor}: {hz} Hz passes at {g:.3} dB");
            }
            // inputs that fold onto 60..2000 Hz: within 2000 Hz of a multiple of the output rate
            let mut k = 1.0;
            while k * out_rate - 2000.0 < sr / 2.0 {
                for off in [-1990.0, -1500.0, -700.0, -100.0, 100.0, 900.0, 1990.0] {
                    let hz: f64 = k * out_rate + off;
                    if hz < sr / 2.0 - 1.0 && (hz % out_rate).min(out_rate - hz % out_rate) > 60.0 {
                        let g = 20.0 * through(sr, factor, hz).log10();
                        assert!(g < -59.0, "{sr}/{factor}: {hz} Hz (folds into the band) only {g:.1} dB down");
                    }
                }
                k += 1.0;
            }
        }
    }

    #[test]
    fn the_output_lags_the_input_by_the_stated_delay_and_blocks_do_not_matter() {
        let sr = 44_100.0;
        let x: Vec<f32> = (0..8192).map(|i| (std::f64::consts::TAU * 300.0 * i as f64 / sr).sin() as f32).collect();
        let mut one = Decimator::new(sr, 8, 2000.0, 60.0);
        let mut whole = Vec::new();
        one.push(&x, &mut whole);
        let mut split = Decimator::new(sr, 8, 2000.0, 60.0);
        let mut parts = Vec::new();
        for block in x.chunks(64) {
            split.push(block, &mut parts);
        }
        assert_eq!(whole.len(), 1024);
        assert_eq!(whole, parts, "block sizes change nothing");
        // output m's newest input is sample 8m + 7; it stands for sample 8m + 7 - delay
        for m in [200usize, 511, 1000] {
            let want = x[8 * m + 7 - one.delay()];
            assert!((whole[m] - want).abs() < 2e-3, "output {m}: {} against {want}", whole[m]);
        }
        let mut id = Decimator::new(8000.0, 1, 2000.0, 60.0);
        let mut y = Vec::new();
        id.push(&[0.5, -0.25], &mut y);
        assert_eq!(y, vec![0.5, -0.25]);
    }

    #[test]
    fn each_stage_stops_its_own_fold_band() {
        let sr = 44_100.0;
        let d = Decimator::new(sr, 8, 2000.0, 60.0);
        let mut rate = sr;
        for (s, _) in d.stage_lengths().iter().enumerate() {
            for hz in [rate / 2.0 - 2000.0, rate / 2.0 - 1000.0, rate / 2.0] {
                let g = 20.0 * d.stage_gains(sr, hz)[s].log10();
                assert!(g < -59.0, "stage {s} at {hz} Hz: {g:.1} dB");
            }
            let g = 20.0 * d.stage_gains(sr, 2000.0)[s].log10();
            assert!(g.abs() < 0.02, "stage {s} passes 2000 Hz at {g:.3} dB");
            rate /= 2.0;
        }
    }
}
