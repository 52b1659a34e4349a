//! Mood from the audio itself (no Spotify features): frame and window features, key and
//! mode from a chromagram, energy and valence, the 2-10-3 MLP, and the six visual
//! configurations with dwell, hysteresis and beat-aligned blending. See docs/mood.md.
//!
//! * [`frames`]    streaming per-hop spectral features and chroma
//! * [`features`]  window / song summaries (loudness, onsets, tempo, key, ...)
//! * [`key`]       key profiles and chroma summing, MIREX key score
//! * [`beat_tempo`] the tempo the features use: the Analyzer's beat tracker over a window
//! * [`tempo`]     the window autocorrelation tempo it replaced (kept for `mood variants`)
//! * [`affect`]    energy and valence formulas
//! * [`mlp`], [`baselines`], [`dataset`], [`model`], [`eval`]  classifier, data and scoring
//! * [`configs`], [`selector`], [`tracker`]  the visual configurations and the live tracker
//! * [`song`]      offline analysis of a whole song; [`corpus`] the rendered data set
//! * [`variants`]  tempo and key method comparison on the training renderings only

pub mod affect;
pub mod baselines;
pub mod beat_tempo;
pub mod configs;
pub mod corpus;
pub mod dataset;
pub mod eval;
pub mod features;
pub mod frames;
pub mod key;
pub mod mlp;
pub mod model;
pub mod selector;
pub mod song;
pub mod tempo;
pub mod tracker;
pub mod variants;

pub use song::{analyze_mono, analyze_song, Section, SongMood};
pub use tracker::MoodTracker;
