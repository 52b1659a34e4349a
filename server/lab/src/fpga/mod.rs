//! FPGA research tooling (the model itself is `raybeat_fpga`).
//!
//! * [`reference`](mod@reference) the f32 WGSL reference render (wgpu, lavapipe), for fidelity
//! * [`vectors`]   test vectors for the RTL testbenches, written from the bit-exact model

pub mod reference;
pub mod vectors;
