//! Without Verilator the service answers `Error::Unavailable` with an install hint and
//! keeps working for later calls (its own process: it changes the environment).

use raybeat::fpga::registers::Registers;
use raybeat::fpga::sdf::FpgaScene;
use raybeat::fpga::FpgaService;
use raybeat::Error;

#[tokio::test]
async fn missing_verilator_is_a_clear_unavailable_error() {
    std::env::set_var("RAYBEAT_VERILATOR", "/nonexistent/verilator");
    let cache = tempfile::tempdir().unwrap();
    let svc = FpgaService::with_model(cache.path(), 4, true);
    let regs = Registers::source_camera(FpgaScene::Box, 16, 12);
    for _ in 0..2 {
        match svc.render("box", &regs).await {
            Err(Error::Unavailable(msg)) => assert!(msg.contains("verilator"), "{msg}"),
            other => panic!("expected Unavailable, got {other:?}"),
        }
    }
}
