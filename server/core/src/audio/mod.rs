//! audio subsystem: decode (symphonia), the demo song, spectrum, envelopes and transients,
//! onsets, tempo and beat tracking, LFOs and sequencers, and the streaming [`analyzer::Analyzer`]
//! that ties them into `ParamFrame`s. Scoring against truth lives in the lab crate.

pub mod analyzer;
mod bass_phase;
pub mod decimate;
mod beat;
pub mod decode;
pub mod demo;
mod downbeat;
mod envelope;
mod fast_ln;
pub mod harmony;
mod lanes;
mod lfo;
mod onset;
pub mod spectrum;
mod tempo_induction;

pub use analyzer::{run_analyzer, Analyzer, AnalyzerConfig, SongAnalysis};
// The stages' settings, as `AnalyzerConfig` holds them (the stages themselves are private).
pub use bass_phase::BassPhaseConfig;
pub use beat::BeatConfig;
pub use downbeat::DownbeatConfig;
pub use envelope::TransientConfig;
pub use harmony::HarmonyConfig;
pub use lfo::{LfoConfig, SequencerConfig};
pub use onset::{onset_hop, OnsetConfig};
pub use tempo_induction::TempoConfig;
pub use decode::{decode_bytes, decode_file, encode_wav_i16, DecodedAudio};
pub use demo::{demo_song, DemoSong};
