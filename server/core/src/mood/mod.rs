//! Mood from the audio itself (no Spotify features): frame and window features, key and
//! mode from a chromagram, energy and valence, the 2-10-3 MLP, and the six visual
//! configurations with dwell, hysteresis and beat-aligned blending. See docs/mood.md.
//!
//! * [`frames`]    streaming per-hop spectral features and chroma
//! * [`features`]  window / song summaries (loudness, onsets, tempo, key, ...)
//! * [`key`]       key profiles and chroma summing, MIREX key score
//! * [`window_tempo`] the tempo the features use: the Analyzer's beat tracker over a window
//! * [`affect`]    energy and valence formulas
//! * [`mlp`], [`model`]  the classifier and its shipped weights
//! * [`configs`], [`selector`], [`tracker`]  the visual configurations and the live tracker
//! * [`song`]      offline mood of a whole song
//!
//! The data set, the evaluation, the baselines and the method comparisons are in the lab
//! crate (`raybeat_lab::mood`).

pub mod affect;
pub mod window_tempo;
pub mod configs;
pub mod features;
pub mod frames;
pub mod key;
pub mod mlp;
pub mod model;
pub mod selector;
pub mod song;
pub mod tracker;

pub use song::{mood_of_mono, mood_of_song, Section, SongMood};
pub use tracker::MoodTracker;
