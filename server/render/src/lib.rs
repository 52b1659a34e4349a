//! Headless wgpu renderer over `shaders/` (the same WGSL the page runs).
//!
//! * [`shaders`]: embedded WGSL and the manifest's composition order per pass
//! * [`uniforms`]: the `Globals` block packed from a ParamFrame
//! * [`gpu`]: adapter and device setup (kept apart from rendering)
//! * [`Renderer`]: pipelines per scene, passes cone -> march -> aa -> bloom -> tonemap
//! * [`png`]: PNG files; [`video`]: PNG sequences and ffmpeg export
//! * [`sheet`]: contact sheets of labelled tiles ([`label`]: the 5x7 bitmap font)
//!
//! Image metrics, the Lipschitz probe and synthetic frames are the lab crate's.

pub mod gpu;
pub mod label;
mod options;
pub mod png;
mod renderer;
pub mod shaders;
pub mod sheet;
mod stats;
pub mod uniforms;
pub mod video;

pub use options::{RenderOptions, LEVELS};
pub use renderer::{RenderOutput, Renderer, MAX_SIZE};
pub use stats::EvalStats;
