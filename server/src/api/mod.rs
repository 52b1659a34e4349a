//! api subsystem (see lib.rs for the map).
pub mod fpga_ws;
