//! raybeat-core: everything between a song and a [`ParamFrame`], with no GPU, no server and
//! no simulator (docs/architecture.md).
//!
//! * [`audio`]    decode, spectrum, envelopes, onsets, tempo/beat, LFOs, the streaming Analyzer
//! * [`frame`]    `ParamFrame`, the one wire type every consumer reads
//! * [`mood`]     features, key/mode, energy/valence, the 2-10-3 MLP, the six configurations
//! * [`scene`]    the scene catalog (parameters, ranges, default drivers)
//! * [`signal`]   the frame signals a mapping reads ("hits.bass", "lfo:sway", ...)
//! * [`rig`]      how frame signals drive scene parameters and the camera
//! * [`generated`] the check behind the committed files generated for the page
//! * [`pipeline`] Analyzer + mood tracker: [`analyze_song`] (offline) and [`LivePipeline`]

pub mod audio;
pub mod error;
pub mod frame;
pub mod generated;
pub mod mood;
pub mod pipeline;
pub mod rig;
pub mod scene;
pub mod signal;
pub mod size;
pub mod song_analysis;

pub use error::{Error, Result};
pub use frame::ParamFrame;
pub use pipeline::{analyze_song, LivePipeline, SongData};
pub use song_analysis::{SongAnalyzer, SongSummary};

/// The source tree this build came from: the workspace root, two folders above each crate.
/// `rtl/`, `shaders/` and `web/` are looked for there when no setting names them.
pub fn source_tree() -> std::path::PathBuf {
    let krate = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    krate.ancestors().nth(2).unwrap_or(krate).to_path_buf()
}
