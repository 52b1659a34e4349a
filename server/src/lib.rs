//! raybeat: music analysis that drives ray-marched SDF scenes.
//!
//! Subsystems, one folder each (see README "Layout"):
//! * [`audio`]  decode, spectrum, envelopes, onsets, tempo/beat, LFOs, the streaming Analyzer
//! * [`frame`]  `ParamFrame`, the one wire type every consumer reads
//! * [`scene`]  the scene catalog (parameters, ranges, default drivers)
//! * [`rig`]    how frame signals drive scene parameters
//! * [`mood`]   audio features, key/mode, the 2-10-3 MLP, the six visual configurations
//! * [`render`] headless wgpu renderer over `shaders/`
//! * [`fpga`]   bit-exact 27-bit float model and the Verilator GPU driver
//! * [`api`]    axum server: REST, WebSocket, static page

pub mod api;
pub mod audio;
pub mod error;
pub mod fpga;
pub mod frame;
pub mod mood;
pub mod pipeline;
pub mod render;
pub mod rig;
pub mod scene;

pub use error::{Error, Result};
pub use frame::ParamFrame;
