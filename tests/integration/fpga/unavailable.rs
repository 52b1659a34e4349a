//! Without Verilator the service answers `Error::Unavailable` with an install hint and
//! keeps working for later calls (in a process of its own, started with the variable set).

use raybeat_fpga::registers::Registers;
use raybeat_fpga::sdf::FpgaScene;
use raybeat_fpga::FpgaService;
use raybeat_core::Error;

#[tokio::test]
async fn missing_verilator_is_a_clear_unavailable_error() {
    let test = "fpga::unavailable::missing_verilator_is_a_clear_unavailable_error";
    if !crate::support::in_own_process(test, &[("RAYBEAT_VERILATOR", "/nonexistent/verilator")]) {
        return;
    }
    let cache = tempfile::tempdir().unwrap();
    let svc = std::sync::Arc::new(FpgaService::with_model(cache.path(), 4, true));
    let regs = Registers::source_camera(FpgaScene::Box, 16, 12);
    for _ in 0..2 {
        match svc.render("box", &regs).await {
            Err(Error::Unavailable(msg)) => assert!(msg.contains("verilator"), "{msg}"),
            other => panic!("expected Unavailable, got {other:?}"),
        }
    }
}
