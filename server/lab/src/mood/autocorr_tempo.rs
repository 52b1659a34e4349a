//! Tempo from the onset strength: autocorrelation over a BPM range, weighted by a
//! log-Gaussian prior, with the onset strength smoothed and the winning lag refined between
//! integer frames.
//!
//! Why the smoothing and the refinement: a beat period is rarely a whole number of frames
//! (120 BPM at 22050 Hz / 512 = 21.53 frames). The autocorrelation of a spiky onset
//! strength then splits the beat's peak between lags 21 and 22, while twice the period
//! (43.07 frames) lands on a whole lag and keeps its full height, so the half tempo won
//! (docs/notes/mood-tried.md; an ignored click-track test showed it before this module). A Gaussian of a few tens
//! of milliseconds widens every peak to a few frames, so an integer lag always sits near the
//! top; a parabola through the best lag and its neighbours then gives the fractional period.

/// How the tempo is searched. The features used [`TempoMethod::SMOOTHED`] until the
/// Analyzer's beat tracker replaced it ([`raybeat_core::mood::window_tempo`]); all of them stay so
/// `raybeat mood variants` can compare them on the training pieces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TempoMethod {
    pub min_bpm: f32,
    pub max_bpm: f32,
    /// Centre of the log-Gaussian prior, BPM.
    pub prior_bpm: f32,
    /// Standard deviation of the prior, octaves.
    pub prior_octaves: f32,
    /// Standard deviation of the Gaussian smoothing of the onset strength, seconds (0: none).
    pub smooth_s: f32,
    /// Refine the best lag with a parabola through its neighbours.
    pub interpolate: bool,
    /// Add half the autocorrelation at twice the lag to each lag's score, so a period whose
    /// double is also periodic (a beat, not a subdivision) is preferred (Ellis 2007's
    /// two-level tempo period strength).
    pub double_lag: bool,
}

impl TempoMethod {
    /// The method before this module: 60-180 BPM, prior 120 BPM / 1 octave, integer lags.
    pub const INTEGER_LAGS: TempoMethod =
        TempoMethod { min_bpm: 60.0, max_bpm: 180.0, prior_bpm: 120.0, prior_octaves: 1.0, smooth_s: 0.0, interpolate: false, double_lag: false };

    /// What the features used before [`raybeat_core::mood::window_tempo`] (chosen on the training pieces).
    pub const SMOOTHED: TempoMethod =
        TempoMethod { min_bpm: 60.0, max_bpm: 180.0, prior_bpm: 120.0, prior_octaves: 1.0, smooth_s: 0.02, interpolate: true, double_lag: false };
}

/// Gaussian smoothing with standard deviation `sigma` frames (kernel cut at 3 sigma).
fn smooth(x: &[f32], sigma: f32) -> Vec<f32> {
    if !(sigma > 0.05) {
        return x.to_vec();
    }
    let half = (3.0 * sigma).ceil() as isize;
    let kernel: Vec<f32> = (-half..=half).map(|k| (-0.5 * (k as f32 / sigma).powi(2)).exp()).collect();
    let n = x.len() as isize;
    (0..n)
        .map(|i| {
            let (mut acc, mut w) = (0.0, 0.0);
            for (j, kv) in (-half..=half).zip(&kernel) {
                let t = i + j;
                if (0..n).contains(&t) {
                    acc += kv * x[t as usize];
                    w += kv;
                }
            }
            acc / w
        })
        .collect()
}

/// Tempo (BPM) and confidence (autocorrelation at the beat period over lag 0, 0..1) with
/// [`TempoMethod::SMOOTHED`]. Too little signal gives the prior's tempo with confidence 0.
pub fn tempo(flux: &[f32], frame_rate: f32) -> (f32, f32) {
    tempo_with(flux, frame_rate, &TempoMethod::SMOOTHED)
}

/// Tempo and confidence with a given method.
pub fn tempo_with(flux: &[f32], frame_rate: f32, m: &TempoMethod) -> (f32, f32) {
    let fallback = (m.prior_bpm, 0.0);
    if !(frame_rate > 0.0) || flux.is_empty() {
        return fallback;
    }
    let s = smooth(flux, m.smooth_s * frame_rate);
    let n = s.len();
    let mean = s.iter().sum::<f32>() / n as f32;
    let x: Vec<f32> = s.iter().map(|v| v - mean).collect();
    let r0: f32 = x.iter().map(|v| v * v).sum();
    let lag_min = (60.0 * frame_rate / m.max_bpm).floor().max(1.0) as usize;
    let lag_max = (60.0 * frame_rate / m.min_bpm).ceil() as usize;
    let longest = if m.double_lag { 2 * lag_max + 1 } else { lag_max + 1 };
    if !(r0 > 1e-9) || n < longest * 2 {
        return fallback;
    }
    let r = |lag: usize| (0..n - lag).map(|i| x[i] * x[i + lag]).sum::<f32>() / r0;
    let weight = |bpm: f32| {
        let octaves = (bpm / m.prior_bpm).log2() / m.prior_octaves;
        (-0.5 * octaves * octaves).exp()
    };
    let mut best = (lag_min, f32::NEG_INFINITY, f32::NEG_INFINITY);
    for lag in lag_min..=lag_max {
        let v = r(lag);
        let strength = if m.double_lag { v + 0.5 * r(2 * lag) } else { v };
        let score = strength * weight(60.0 * frame_rate / lag as f32);
        if score > best.2 {
            best = (lag, v, score);
        }
    }
    let (lag, peak, _) = best;
    let (mut period, mut height) = (lag as f32, peak);
    if m.interpolate && lag > 1 {
        let (a, c) = (r(lag - 1), r(lag + 1));
        let curvature = a - 2.0 * peak + c;
        // Only a true local maximum is refined; an edge of the range or a slope stays put.
        if curvature < 0.0 && peak >= a && peak >= c {
            let delta = (0.5 * (a - c) / curvature).clamp(-0.5, 0.5);
            period += delta;
            height = peak - 0.25 * (a - c) * delta;
        }
    }
    let bpm = 60.0 * frame_rate / period;
    if bpm.is_finite() {
        (bpm, height.clamp(0.0, 1.0))
    } else {
        fallback
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn clicks(period_frames: f32, frames: usize) -> Vec<f32> {
        // One spike on the frame nearest each beat, like a click's onset strength.
        let mut v = vec![0.1; frames];
        let mut t: f32 = 0.0;
        while (t.round() as usize) < frames {
            v[t.round() as usize] = 10.0;
            t += period_frames;
        }
        v
    }

    #[test]
    fn a_click_track_gives_its_tempo_at_a_whole_number_of_frames() {
        let (bpm, conf) = tempo(&clicks(50.0, 1000), 100.0);
        assert!((bpm - 120.0).abs() < 1.0, "bpm {bpm}");
        assert!(conf > 0.8, "confidence {conf}");
    }

    #[test]
    fn a_beat_between_two_lags_is_not_read_at_half_tempo() {
        // Regression for the integer-lag defect: 120 BPM at 22050/512 frames/s is 21.53 frames.
        let fr = 22050.0 / 512.0;
        let flux = clicks(60.0 * fr / 120.0, 600);
        let (old, _) = tempo_with(&flux, fr, &TempoMethod::INTEGER_LAGS);
        assert!((old - 60.0).abs() < 2.0, "the old method read {old} (the defect this pins)");
        let (bpm, conf) = tempo(&flux, fr);
        assert!((bpm - 120.0).abs() < 1.5, "bpm {bpm}");
        assert!(conf > 0.5, "confidence {conf}");
    }

    #[test]
    fn silence_and_short_input_fall_back_to_the_prior_with_no_confidence() {
        assert_eq!(tempo(&[0.0; 1000], 86.0), (120.0, 0.0));
        assert_eq!(tempo(&[1.0, 5.0, 1.0], 86.0), (120.0, 0.0));
        assert_eq!(tempo(&[], 86.0), (120.0, 0.0));
    }
}
