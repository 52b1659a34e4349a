//! Headless wgpu renderer over `shaders/` (the same WGSL the page runs).
//!
//! * [`shaders`]: embedded WGSL and the manifest's composition order per pass
//! * [`uniforms`]: the `Globals` block packed from a ParamFrame
//! * [`gpu`]: adapter and device setup (kept apart from rendering)
//! * [`Renderer`]: pipelines per scene, passes cone -> march -> bloom -> tonemap
//! * [`compare`]: image metrics and PNG files; [`video`]: PNG sequences and ffmpeg export

pub mod compare;
pub mod gpu;
mod options;
mod probe;
mod renderer;
pub mod shaders;
mod stats;
pub mod synthetic;
pub mod uniforms;
pub mod video;

pub use options::RenderOptions;
pub use probe::LipschitzEstimate;
pub use renderer::{RenderOutput, Renderer, MAX_SIZE};
pub use stats::EvalStats;
