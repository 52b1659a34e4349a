//! Window and song features summarised from a run of [`FrameFeatures`]: the same function
//! serves a 10-second live window and a whole song.

use super::frames::FrameFeatures;
use super::key::{estimate_key_with, KeyEstimate, KeyMethod};
use serde::{Deserialize, Serialize};

/// Frames below this level (dBFS) are silence: left out of dynamic range and averages.
const SILENCE_DB: f32 = -70.0;

/// Audio features of a stretch of music. Every field is finite.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Features {
    /// Seconds of audio summarised.
    pub seconds: f32,
    /// Mean power in dBFS (full-scale sine = -3 dB), floored at -100.
    pub loudness_db: f32,
    /// 95th minus 10th percentile of the per-frame level (non-silent frames), dB.
    pub dynamic_range_db: f32,
    /// Onsets per second (peaks of the spectral flux).
    pub onset_rate: f32,
    /// Power-weighted mean spectral centroid, Hz.
    pub centroid_hz: f32,
    /// Power-weighted mean 85% rolloff, Hz.
    pub rolloff_hz: f32,
    /// Mean onset strength (rectified log-magnitude flux per frame).
    pub flux: f32,
    /// Tempo, BPM, as the caller measured it (the Analyzer's beat tracker, see
    /// [`super::window_tempo`]).
    pub tempo_bpm: f32,
    /// Confidence of that tempo, 0..1.
    pub tempo_confidence: f32,
    /// Mean attack sharpness (see `FrameFeatures::attack`), 0..~1.
    pub percussiveness: f32,
    /// Power-weighted mean sensory roughness of the chroma frames (see
    /// [`super::frames::roughness`]); 0 for silence.
    #[serde(default)]
    pub roughness: f32,
    /// Summed chroma (as `KeyMethod::SHIPPED` sums it), normalised to a maximum of 1.
    pub chroma: [f32; 12],
    /// Key from the chroma; `None` for silence or flat chroma.
    pub key: Option<KeyEstimate>,
}

fn to_db(power: f32) -> f32 {
    (10.0 * power.max(1e-10).log10()).max(-100.0)
}

fn percentile(sorted: &[f32], q: f32) -> f32 {
    if sorted.is_empty() {
        return 0.0;
    }
    let i = ((sorted.len() - 1) as f32 * q).round() as usize;
    sorted[i]
}

/// Onset frames: local maxima of the flux over +-3 frames that exceed the mean of the
/// surrounding ~0.5 s by a margin, at least 50 ms apart.
pub fn onset_frames(flux: &[f32], frame_rate: f32) -> Vec<usize> {
    let half = ((0.25 * frame_rate) as usize).max(3);
    let gap = ((0.05 * frame_rate) as usize).max(1);
    let mut out: Vec<usize> = Vec::new();
    for i in 0..flux.len() {
        let lo = i.saturating_sub(3);
        let hi = (i + 4).min(flux.len());
        if flux[lo..hi].iter().any(|&v| v > flux[i]) {
            continue;
        }
        let wl = i.saturating_sub(half);
        let wh = (i + half + 1).min(flux.len());
        let mean = flux[wl..wh].iter().sum::<f32>() / (wh - wl) as f32;
        if flux[i] > 1.5 * mean + 0.5 && out.last().is_none_or(|&l| i - l >= gap) {
            out.push(i);
        }
    }
    out
}

/// Summarise frames (at `frame_rate` frames per second) into features; `tempo` is (BPM,
/// confidence) of the same stretch, from [`super::window_tempo::window_tempo`].
pub fn summarize(frames: &[FrameFeatures], frame_rate: f32, tempo: (f32, f32)) -> Features {
    let n = frames.len();
    let seconds = n as f32 / frame_rate.max(1e-6);
    let mean_power = frames.iter().map(|f| f.power as f64).sum::<f64>() / n.max(1) as f64;
    let mut levels: Vec<f32> = frames.iter().map(|f| to_db(f.power)).filter(|&d| d > SILENCE_DB).collect();
    levels.sort_by(f32::total_cmp);
    let dynamic_range_db = percentile(&levels, 0.95) - percentile(&levels, 0.10);

    let (mut wsum, mut c, mut r) = (0.0f64, 0.0f64, 0.0f64);
    for f in frames {
        wsum += f.power as f64;
        c += (f.power * f.centroid_hz) as f64;
        r += (f.power * f.rolloff_hz) as f64;
    }
    let (centroid_hz, rolloff_hz) = if wsum > 1e-12 { ((c / wsum) as f32, (r / wsum) as f32) } else { (0.0, 0.0) };

    let flux: Vec<f32> = frames.iter().map(|f| f.flux).collect();
    let onsets = onset_frames(&flux, frame_rate);
    let (tempo_bpm, tempo_confidence) = tempo;
    let mean = |v: &dyn Fn(&FrameFeatures) -> f32| frames.iter().map(v).sum::<f32>() / n.max(1) as f32;

    let (mut rw, mut rs) = (0.0f64, 0.0f64);
    for f in frames {
        if let Some(r) = f.roughness {
            rw += f.power as f64;
            rs += (f.power * r) as f64;
        }
    }
    let roughness = if rw > 1e-12 { (rs / rw) as f32 } else { 0.0 };

    let method = KeyMethod::SHIPPED;
    let chroma = method.summed_chroma(frames.iter().filter_map(|f| f.chroma));
    Features {
        seconds,
        loudness_db: to_db(mean_power as f32),
        dynamic_range_db,
        onset_rate: if seconds > 0.0 { onsets.len() as f32 / seconds } else { 0.0 },
        centroid_hz,
        rolloff_hz,
        flux: mean(&|f| f.flux),
        tempo_bpm,
        tempo_confidence,
        percussiveness: mean(&|f| f.attack),
        roughness,
        chroma,
        key: estimate_key_with(&chroma, &method),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_click_track_gives_its_onset_rate() {
        // Synthetic onset strength: one spike every 0.5 s (120 BPM) at 100 frames/s.
        let fr = 100.0;
        let flux: Vec<f32> = (0..1000).map(|i| if i % 50 == 0 { 10.0 } else { 0.1 }).collect();
        assert_eq!(onset_frames(&flux, fr).len(), 20);
    }

    #[test]
    fn silence_summarises_to_finite_neutral_features() {
        let frames = vec![
            FrameFeatures { power: 0.0, centroid_hz: 0.0, rolloff_hz: 0.0, flux: 0.0, attack: 0.0, chroma: Some([0.0; 12]), roughness: Some(0.0) };
            500
        ];
        let f = summarize(&frames, 86.0, (120.0, 0.0));
        assert_eq!(f.loudness_db, -100.0);
        assert_eq!(f.onset_rate, 0.0);
        assert!(f.key.is_none());
        assert_eq!(f.dynamic_range_db, 0.0);
        assert!(summarize(&[], 86.0, (120.0, 0.0)).loudness_db.is_finite());
    }
}
