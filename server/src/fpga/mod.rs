//! fpga subsystem (see lib.rs for the map).
