//! `raybeat bench <what>`: benchmarks that print tables (speed lives here, never in tests).
//! Each module holds its command-line arguments and its `run`; the binary only dispatches.
//!
//! * [`analysis`] real-time factor of the audio analysis, side by side with aubio
//! * [`render`]   cone marching on/off per scene ([`render_diagnose`] attributes the cone
//!   on/off differences; [`render_quality`]: speed against FLIP per level and switch)
//! * [`fpga`]     the Verilator model's speed, cycles against cores, fidelity against f32
//! * [`fpga_boards`] the FPGA view's frames a second against boards K and size
//! * [`server`]   WebSocket load against a real server on loopback
//! * [`library`]  a music folder of N songs: first scan, memory, restart, query latency
//! * [`chart`]    the chart data the benches write (drawn by scripts/charts/draw.py)

pub mod analysis;
pub mod chart;
pub mod fpga;
pub mod fpga_boards;
pub mod library;
pub mod render;
pub mod render_diagnose;
pub mod render_quality;
pub mod server;
