//! fpga: the ray-marching GPU's bit-exact software model and the driver of its Verilator model.
//!
//! * [`float`]     bit-exact model of the RTL's 1.8.18 float (and other fraction widths)
//! * [`arith`]     the arithmetic trait the model is written against (RTL float or f32)
//! * [`sdf`]       the SDF blocks and scenes, in the RTL's operation order
//! * [`gpu`]       ray generator, marching step, colour and the ring's cycle count
//! * [`latency`]   the RTL's pipeline latencies (checked against the harness)
//! * [`registers`] the register file, filled from a `ParamFrame`
//! * [`model`]     build and drive the Verilator harness
//! * [`service`]   `FpgaService`: the boards (model processes) of each scene, capped
//! * [`view`]      frame-interleaved views: K boards per scene and size, shared by clients

pub mod arith;
pub mod float;
pub mod gpu;
pub mod latency;
pub mod model;
pub mod registers;
pub mod sdf;
pub mod service;
pub mod view;

pub use registers::Registers;
pub use service::{FpgaFrame, FpgaService};
pub use view::{BoardFrame, Clock, FrameAhead, Subscription, ViewEvent, ViewKey};

// The f32 WGSL reference render and the RTL test vectors are the lab crate's (raybeat_lab::fpga).
