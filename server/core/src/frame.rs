//! `ParamFrame`: the one wire type every consumer reads.
//!
//! The Analyzer produces one frame per analysis tick (default 60 per second of *song time*);
//! the page, the headless renderer and the FPGA driver all consume it. The schema is
//! documented in `docs/frame.md`; bump [`FRAME_VERSION`] on any incompatible change.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::Arc;

/// Version of the serialised frame layout. Consumers reject frames of another major version.
pub const FRAME_VERSION: u32 = 1;

/// Number of log-spaced spectrum bands carried in every frame.
pub const NUM_BANDS: usize = 64;

/// Number of points of the downsampled oscilloscope waveform.
pub const WAVEFORM_POINTS: usize = 128;

/// The four band groups used by level and transient envelopes.
#[cfg_attr(test, derive(ts_rs::TS))]
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Groups {
    /// 20-150 Hz
    pub bass: f32,
    /// 150-2000 Hz
    pub mid: f32,
    /// 2-16 kHz
    pub high: f32,
    /// the whole spectrum
    pub all: f32,
}

impl Groups {
    pub fn as_array(&self) -> [f32; 4] {
        [self.bass, self.mid, self.high, self.all]
    }
    pub fn from_array(a: [f32; 4]) -> Self {
        Groups { bass: a[0], mid: a[1], high: a[2], all: a[3] }
    }
}

/// Tempo and the tracked beat clock.
#[cfg_attr(test, derive(ts_rs::TS))]
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Beat {
    /// Current tempo estimate in beats per minute (60-200), or the locked tempo.
    pub bpm: f32,
    /// Confidence of the tempo estimate, 0..1.
    pub confidence: f32,
    /// Position inside the current beat, 0..1 (0 = on the beat).
    pub phase: f32,
    /// Position inside the current bar, 0..1 (a bar is the tracked metre's 2, 3 or 4 beats).
    pub bar_phase: f32,
    /// Index of the current beat since the start of tracking (-1 before the first beat).
    pub index: i64,
    /// 1.0 on the frame a beat falls in, decaying towards 0 until the next.
    pub pulse: f32,
    /// True on the one frame whose interval contains a beat.
    pub on_beat: bool,
    /// True when the BPM was locked by the user rather than estimated.
    pub locked: bool,
}

/// Mood as heard in the audio (see `mood/`).
#[cfg_attr(test, derive(ts_rs::TS))]
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Mood {
    /// "happy", "sad" or "angry" ("unknown" until enough audio was heard).
    pub label: String,
    pub energy: f32,
    pub valence: f32,
    /// Probabilities for [happy, sad, angry].
    pub probs: [f32; 3],
    /// Which of the six visual configurations is active (0..6).
    pub config_id: u8,
    /// Blend weight 0..1 from the previous configuration towards `config_id`.
    pub blend: f32,
}

/// A mood's colour grade for the WebGPU renderer (the FPGA keeps its channel enables and
/// colour shifts: that is its 3-bit hardware). The material stage moves every surface, sky
/// and emission colour onto a two-hue gradient (`base_hue` to `accent_hue`, following the
/// scene's own hue so its patterns stay) at `saturation`; the post stage applies `contrast`
/// and tints fog and glow. `strength` 0 leaves the scene's own colours (no mood heard).
#[cfg_attr(test, derive(ts_rs::TS))]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Palette {
    /// Hue of the main surfaces, in turns (0 red, 1/3 green, 2/3 blue).
    pub base_hue: f32,
    /// Hue of the scene's secondary colours, in turns.
    pub accent_hue: f32,
    /// Saturation multiplier of the graded colours (1 = the scene's own).
    pub saturation: f32,
    /// Contrast of the final image about mid grey (1 = unchanged).
    pub contrast: f32,
    /// Fog colour, linear RGB (mixed over the scene's by `strength`).
    pub fog_color: [f32; 3],
    /// Near-miss glow colour, linear RGB (mixed over the scene's by `strength`).
    pub glow_color: [f32; 3],
    /// 0 = the scene's own colours, 1 = the full grade.
    pub strength: f32,
}

impl Palette {
    pub fn all_finite(&self) -> bool {
        let p = self;
        [p.base_hue, p.accent_hue, p.saturation, p.contrast, p.strength].iter().chain(&p.fog_color).chain(&p.glow_color).all(|v| v.is_finite())
    }
}

impl Default for Palette {
    fn default() -> Self {
        Palette { base_hue: 0.0, accent_hue: 0.5, saturation: 1.0, contrast: 1.0, fog_color: [0.0; 3], glow_color: [0.0; 3], strength: 0.0 }
    }
}

/// The visual configuration chosen by mood x energy (one of six), as the FPGA source used it
/// and extended for the WebGPU renderer. Filled by `mood/`, read by the page, the headless
/// renderer and the FPGA driver. Values are already blended between the previous and the
/// target configuration (`Mood::config_id`, `Mood::blend`).
#[cfg_attr(test, derive(ts_rs::TS))]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Visual {
    /// Depth-band shifts per channel R, G, B and fog (powers of two on the FPGA).
    pub color_shift: [f32; 4],
    /// Channel enables R, G, B, fog: the FPGA's colour path only (the WebGPU renderer
    /// grades with `palette` instead; a channel kill there destroys the image).
    pub channels: [bool; 4],
    /// The colour grade of the WebGPU renderer.
    pub palette: Palette,
    /// Fog density multiplier for the WebGPU renderer.
    pub fog: f32,
    /// Camera flight: speed, turn, rate.
    pub flight: [f32; 3],
    /// Tone-mapping exposure and bloom intensity.
    pub exposure: f32,
    pub bloom: f32,
    /// Scenes this configuration prefers (catalog names).
    pub preferred_scenes: Vec<String>,
}

impl Default for Visual {
    fn default() -> Self {
        Visual {
            color_shift: [4.0, 5.0, 3.0, 2.0],
            channels: [true; 4],
            palette: Palette::default(),
            fog: 1.0,
            flight: [0.05, 0.01, 0.001],
            exposure: 1.0,
            bloom: 0.5,
            preferred_scenes: Vec::new(),
        }
    }
}

/// Camera resolved by the rig for this frame (world units, radians).
#[cfg_attr(test, derive(ts_rs::TS))]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Camera {
    pub eye: [f32; 3],
    pub target: [f32; 3],
    pub up: [f32; 3],
    /// Vertical field of view in radians.
    pub fov_y: f32,
}

impl Default for Camera {
    fn default() -> Self {
        Camera { eye: [0.0, 0.0, 5.0], target: [0.0; 3], up: [0.0, 1.0, 0.0], fov_y: 1.0 }
    }
}

/// One analysis frame.
#[cfg_attr(test, derive(ts_rs::TS))]
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ParamFrame {
    /// Layout version, always [`FRAME_VERSION`] when produced by this build.
    pub version: u32,
    /// Frame index since the start of the stream.
    pub index: u64,
    /// Song time in seconds at the start of this frame's interval: frame k's `time` is
    /// `k / fps`, so the frame for song time t is at index `floor(t * fps)`.
    pub time: f64,
    /// 64 log-spaced bands 20 Hz-16 kHz, 0..1 (mapping in docs/frame.md).
    pub bands: Vec<f32>,
    /// Downsampled waveform (peak-preserving), -1..1.
    pub waveform: Vec<f32>,
    /// Smoothed RMS level envelopes per band group, 0..1.
    pub levels: Groups,
    /// Left and right channel levels (equal for mono), 0..1.
    pub stereo: [f32; 2],
    /// Transient ("hit") output envelopes per band group, 0..1.
    pub hits: Groups,
    /// Running integrals of the hit envelopes, in hit-seconds.
    pub hit_integrals: Groups,
    /// True when an onset was detected in this frame's interval.
    pub onset: bool,
    /// Onset strength (rectified spectral flux above threshold), >= 0.
    pub onset_strength: f32,
    /// True time in seconds of the onsets reported in this frame (usually 0 or 1 entries).
    pub onset_times: Vec<f64>,
    pub beat: Beat,
    /// Named LFO and sequencer outputs, on the tracked beat clock. The names are shared
    /// (`Arc<str>`): every frame's map holds the same names, and cloning a `String` per name
    /// per frame was 1.5% of the analysis's instructions (serialised as plain strings).
    pub lfos: BTreeMap<Arc<str>, f32>,
    pub mood: Mood,
    /// Visual configuration from the mood (palette, fog, flight, exposure, bloom).
    pub visual: Visual,
    /// Active scene name (catalog key); empty when no scene has been resolved yet.
    pub scene: String,
    /// Camera resolved by the rig.
    pub camera: Camera,
    /// Resolved scene parameters after the rig and user overrides (name -> value).
    pub params: BTreeMap<String, f32>,
}

impl ParamFrame {
    /// A neutral frame at `time` (silence), with all vectors at their documented lengths.
    pub fn silent(time: f64) -> Self {
        ParamFrame {
            version: FRAME_VERSION,
            time,
            bands: vec![0.0; NUM_BANDS],
            waveform: vec![0.0; WAVEFORM_POINTS],
            beat: Beat { bpm: 120.0, index: -1, ..Default::default() },
            mood: Mood { label: "unknown".into(), probs: [1.0 / 3.0; 3], ..Default::default() },
            ..Default::default()
        }
    }

    /// True when every float in the frame is finite (tests assert this everywhere).
    pub fn all_finite(&self) -> bool {
        let groups = [self.levels, self.hits, self.hit_integrals];
        self.time.is_finite()
            && self.bands.iter().all(|v| v.is_finite())
            && self.waveform.iter().all(|v| v.is_finite())
            && groups.iter().all(|g| g.as_array().iter().all(|v| v.is_finite()))
            && self.stereo.iter().all(|v| v.is_finite())
            && self.onset_strength.is_finite()
            && self.onset_times.iter().all(|v| v.is_finite())
            && [self.beat.bpm, self.beat.confidence, self.beat.phase, self.beat.bar_phase, self.beat.pulse]
                .iter()
                .all(|v| v.is_finite())
            && self.lfos.values().all(|v| v.is_finite())
            && self.params.values().all(|v| v.is_finite())
            && [self.mood.energy, self.mood.valence, self.mood.blend].iter().all(|v| v.is_finite())
            && self.mood.probs.iter().all(|v| v.is_finite())
            && self.visual.color_shift.iter().chain(self.visual.flight.iter()).all(|v| v.is_finite())
            && [self.visual.fog, self.visual.exposure, self.visual.bloom, self.camera.fov_y].iter().all(|v| v.is_finite())
            && self.visual.palette.all_finite()
            && self.camera.eye.iter().chain(self.camera.target.iter()).chain(self.camera.up.iter()).all(|v| v.is_finite())
    }
}

/// Where the frame types are committed for the page, and the command that rewrites them.
pub const FRAME_TS_PATH: &str = "web/src/generated/frame.ts";
pub const FRAME_TS_REGENERATE: &str = "cargo test -p raybeat-core frame_typescript";

#[cfg(test)]
mod tests {
    use super::*;

    /// The page's frame types: ts-rs declarations of the serialised structs (u64/i64 are
    /// JSON numbers here, as serde_json writes them) and the layout constants.
    fn frame_typescript() -> String {
        use ts_rs::{Config, TS};
        fn decl<T: TS>(cfg: &Config) -> String {
            format!("{}export {}\n\n", T::docs().unwrap_or_default(), T::decl(cfg))
        }
        let cfg = Config::new().with_large_int("number");
        let header = format!(
            "// Generated from server/core/src/frame.rs and rig/mod.rs (ts-rs) by `BLESS=1 {FRAME_TS_REGENERATE}`; do not edit.\n\n\
             /** Version of the serialised frame layout. */\nexport const FRAME_VERSION = {FRAME_VERSION};\n\
             /** Spectrum bands in every frame. */\nexport const NUM_BANDS = {NUM_BANDS};\n\
             /** Points of the downsampled waveform. */\nexport const WAVEFORM_POINTS = {WAVEFORM_POINTS};\n\n"
        );
        crate::generated::typescript_file(&header, [
            decl::<Groups>(&cfg),
            decl::<Beat>(&cfg),
            decl::<Mood>(&cfg),
            decl::<Palette>(&cfg),
            decl::<Visual>(&cfg),
            decl::<Camera>(&cfg),
            decl::<ParamFrame>(&cfg),
            decl::<crate::rig::Mapping>(&cfg),
        ])
    }

    /// web/src/generated/frame.ts is what these definitions generate: the page's ParamFrame
    /// is never a hand-written mirror.
    #[test]
    fn frame_typescript_matches_the_committed_file() {
        crate::generated::check_or_bless(FRAME_TS_PATH, &frame_typescript(), FRAME_TS_REGENERATE);
    }

    #[test]
    fn silent_frame_round_trips_through_json() {
        let f = ParamFrame::silent(1.5);
        let s = serde_json::to_string(&f).unwrap();
        let g: ParamFrame = serde_json::from_str(&s).unwrap();
        assert_eq!(f, g);
        assert_eq!(g.version, FRAME_VERSION);
        assert_eq!(g.bands.len(), NUM_BANDS);
        assert!(g.all_finite());
    }

    #[test]
    fn nan_anywhere_is_caught_by_all_finite() {
        let mut f = ParamFrame::silent(0.0);
        f.bands[10] = f32::NAN;
        assert!(!f.all_finite());
        let mut f = ParamFrame::silent(0.0);
        f.params.insert("x".into(), f32::INFINITY);
        assert!(!f.all_finite());
    }
}
