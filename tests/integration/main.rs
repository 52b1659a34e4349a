//! raybeat's integration tests: one binary, a module per subsystem (docs/architecture.md).
//! `cargo test --test integration render::` runs one subsystem.

mod api;
mod audio;
mod fpga;
mod layout;
mod library;
mod mood;
mod pipeline;
mod render;
mod support;
