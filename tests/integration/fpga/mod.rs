use raybeat_fpga::model::check_verilator;

mod cli;
mod model;
mod reference;
mod service;
mod unavailable;
mod vectors;
mod view;
mod ws;

/// True when Verilator runs; without it a test is skipped, except in the full suite
/// (`RAYBEAT_REQUIRE_MUSIC`), where a missing Verilator is a failure.
fn verilator_or_skip() -> bool {
    if check_verilator().is_ok() {
        return true;
    }
    assert!(std::env::var_os("RAYBEAT_REQUIRE_MUSIC").is_none(), "verilator is needed by the full suite");
    eprintln!("SKIPPED: verilator not installed");
    false
}
