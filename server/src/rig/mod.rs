//! rig subsystem (see lib.rs for the map).
