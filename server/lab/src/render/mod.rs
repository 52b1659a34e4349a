//! Render research tooling (the renderer itself is `raybeat_render`).
//!
//! * [`compare`]   image differences (golden tests, cone on/off, the benchmark)
//! * [`flip`]      the FLIP image metric (the speed-against-accuracy bench)
//! * [`looks`]     luminance span, channel balance and colourfulness (issue 19's contact sheet)
//! * [`probe`]     the Lipschitz probe over a scene's own WGSL
//! * [`synthetic`] deterministic frames with no audio, for goldens, tests and the bench

pub mod compare;
pub mod flip;
pub mod looks;
pub mod probe;
pub mod synthetic;

pub use probe::{lipschitz_probe, LipschitzEstimate};
