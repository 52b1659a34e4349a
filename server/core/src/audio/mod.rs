//! audio subsystem: decode (symphonia), the demo song, spectrum, envelopes and transients,
//! onsets, tempo and beat tracking, LFOs and sequencers, and the streaming [`analyzer::Analyzer`]
//! that ties them into `ParamFrame`s. Scoring against truth lives in the lab crate.

pub mod analyzer;
pub mod decimate;
pub mod beat;
pub mod decode;
pub mod demo;
pub mod downbeat;
pub mod envelope;
pub mod fast_ln;
pub mod harmony;
pub mod lanes;
pub mod lfo;
pub mod onset;
pub mod spectrum;
pub mod tempo_induction;

pub use analyzer::{run_analyzer, Analyzer, AnalyzerConfig, SongAnalysis};
pub use decode::{decode_bytes, decode_file, encode_wav_i16, DecodedAudio};
pub use demo::{demo_song, DemoSong};
