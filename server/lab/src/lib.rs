//! raybeat-lab: the research side of raybeat, kept out of the runtime crates. Nothing that
//! runs in `raybeat serve` or `raybeat render` depends on this crate (docs/architecture.md).
//!
//! * [`score`], [`midi_truth`]  mir_eval-style scoring and exact truth read from MIDI files
//! * [`mood`]   the mood data set, its evaluation, baselines and method comparisons
//! * [`render`] image metrics, the Lipschitz probe and synthetic frames for render tests
//! * [`fpga`]   the f32 WGSL reference of the FPGA GPU and the RTL test vectors
//! * [`bench`](mod@bench)  the `raybeat bench` benchmarks
//! * [`stats`]  small statistics shared by the benches (median)

pub mod bench;
pub mod fpga;
pub mod midi_truth;
pub mod mood;
pub mod render;
pub mod score;
pub mod stats;
