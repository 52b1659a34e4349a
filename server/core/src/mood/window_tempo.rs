//! The tempo the mood features use: the Analyzer's beat tracker, summarised over a window.
//!
//! Why not the window's own autocorrelation (`raybeat_lab::mood::autocorr_tempo`, in the lab crate): that estimator has no
//! octave check, so a groove whose kick repeats every two beats reads at half tempo. The
//! built-in demo song (120 then 140 BPM) read 60 and 70 BPM, which pulled its valence down
//! and its label from happy to angry. The Analyzer's tracker (comb over four beat lags, an
//! octave check, a prior) is the one the beat scores in docs/analysis.md measure, so mood
//! reads the same tempo the page's beat clock shows. The old estimator stays for the
//! comparison table of `raybeat mood variants`.

use crate::audio::analyzer::{Analyzer, AnalyzerConfig};
use crate::frame::ParamFrame;
use crate::Result;

/// Tempo when nothing was estimated (the old estimator's prior), with confidence 0.
pub const FALLBACK_BPM: f32 = 120.0;

/// One Analyzer frame's tempo.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TempoReading {
    pub bpm: f32,
    pub confidence: f32,
}

impl TempoReading {
    pub fn of(frame: &ParamFrame) -> TempoReading {
        TempoReading { bpm: frame.beat.bpm, confidence: frame.beat.confidence }
    }

    /// Frames before the tracker's first estimate carry confidence 0 and a placeholder BPM.
    fn estimated(&self) -> bool {
        self.confidence > 0.0 && self.bpm.is_finite() && self.bpm > 0.0
    }
}

/// Tempo of a window: the median BPM of its estimated frames (a tempo change inside the
/// window gives the tempo held longest), and their mean confidence. No estimated frame:
/// ([`FALLBACK_BPM`], 0).
pub fn window_tempo<'a>(readings: impl IntoIterator<Item = &'a TempoReading>) -> (f32, f32) {
    let est: Vec<&TempoReading> = readings.into_iter().filter(|r| r.estimated()).collect();
    if est.is_empty() {
        return (FALLBACK_BPM, 0.0);
    }
    let mut bpms: Vec<f32> = est.iter().map(|r| r.bpm).collect();
    bpms.sort_by(f32::total_cmp);
    let confidence = est.iter().map(|r| r.confidence).sum::<f32>() / est.len() as f32;
    (bpms[bpms.len() / 2], confidence.clamp(0.0, 1.0))
}

/// Tempo readings of a whole mono signal, one per Analyzer frame, and the frame rate.
pub fn song_readings(mono: &[f32], sample_rate: u32) -> Result<(Vec<TempoReading>, f32)> {
    let cfg = AnalyzerConfig::default();
    let fps = cfg.fps;
    let mut analyzer = Analyzer::new(sample_rate, 1, cfg)?;
    let mut out = Vec::with_capacity((mono.len() as f64 * fps as f64 / sample_rate as f64) as usize + 2);
    // Chunks keep the frame vectors small; the Analyzer is chunk-size independent.
    for chunk in mono.chunks(1 << 16) {
        out.extend(analyzer.push(chunk).iter().map(TempoReading::of));
    }
    out.extend(analyzer.finish().iter().map(TempoReading::of));
    Ok((out, fps))
}

/// The readings covering `start_s..end_s` of a series at `fps` frames per second.
pub fn slice(readings: &[TempoReading], fps: f32, start_s: f32, end_s: f32) -> &[TempoReading] {
    let a = ((start_s * fps).round().max(0.0) as usize).min(readings.len());
    let b = ((end_s * fps).round().max(0.0) as usize).clamp(a, readings.len());
    &readings[a..b]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r(bpm: f32, confidence: f32) -> TempoReading {
        TempoReading { bpm, confidence }
    }

    #[test]
    fn frames_before_the_first_estimate_are_left_out_of_the_median() {
        let v = [r(120.0, 0.0), r(120.0, 0.0), r(120.0, 0.0), r(90.0, 0.6), r(91.0, 0.8)];
        let (bpm, conf) = window_tempo(&v);
        assert_eq!(bpm, 91.0);
        assert!((conf - 0.7).abs() < 1e-6);
    }

    #[test]
    fn no_estimate_gives_the_fallback_with_no_confidence() {
        assert_eq!(window_tempo(&[r(120.0, 0.0)]), (FALLBACK_BPM, 0.0));
        assert_eq!(window_tempo(&[]), (FALLBACK_BPM, 0.0));
        assert_eq!(window_tempo(&[r(f32::NAN, 0.5)]), (FALLBACK_BPM, 0.0));
    }

    #[test]
    fn the_tempo_held_longest_in_a_window_wins() {
        let mut v = vec![r(120.0, 0.9); 30];
        v.extend(vec![r(140.0, 0.9); 70]);
        assert_eq!(window_tempo(&v).0, 140.0);
    }

    #[test]
    fn a_slice_is_clamped_to_the_series() {
        let v = vec![r(100.0, 0.5); 100];
        assert_eq!(slice(&v, 10.0, 2.0, 5.0).len(), 30);
        assert_eq!(slice(&v, 10.0, 8.0, 50.0).len(), 20);
        assert_eq!(slice(&v, 10.0, 20.0, 30.0).len(), 0);
    }
}
