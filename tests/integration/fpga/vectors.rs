//! The vectors committed under tests/vectors (read by `make -C rtl test`) are exactly what
//! the bit-exact model writes today: the RTL is checked against the current model.

use raybeat_fpga::float::Fmt;
use raybeat_lab::fpga::vectors::{float_dir, float_vectors, COMMITTED, SEED};

#[test]
fn committed_float_vectors_equal_the_model_output() {
    let root = crate::support::repo("tests/vectors");
    for (frac, n) in COMMITTED {
        let f = Fmt::new(frac);
        for (op, text) in float_vectors(f, n, SEED) {
            let p = float_dir(&root, f).join(format!("{op}.hex"));
            let committed = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e} (run `cargo run -- fpga vectors`)", p.display()));
            assert!(committed == text, "{} is stale: run `cargo run -- fpga vectors`", p.display());
            assert_eq!(text.lines().count(), n);
        }
    }
}

#[test]
fn committed_gpu_frame_vectors_equal_the_model_output() {
    let root = crate::support::repo("tests/vectors/gpu");
    let files = raybeat_lab::fpga::vectors::gpu_vector_files();
    assert!(files.len() >= 21, "every scene plus the cap/shade case");
    for (name, text) in files {
        let p = root.join(&name);
        let committed = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e} (run `cargo run -- fpga vectors`)", p.display()));
        assert!(committed == text, "{} is stale: run `cargo run -- fpga vectors`", p.display());
    }
}

#[test]
fn speed_register_files_are_the_source_camera_registers() {
    // `rtl/sim/cpu_frames.py` times the harness on these files: they must be exactly what
    // `Registers::source_camera` writes, so the timed frame is the one the cycle tables count.
    use raybeat_fpga::float::FP27;
    use raybeat_fpga::registers::Registers;
    use raybeat_fpga::sdf::FpgaScene;
    let root = crate::support::repo("tests/vectors/speed");
    for scene in [FpgaScene::Box, FpgaScene::Crosses] {
        let p = root.join(format!("{}.regs", scene.name()));
        let committed = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        let lines: Vec<&str> = committed.lines().filter(|l| !l.starts_with('#')).collect();
        let want: Vec<String> = Registers::source_camera(scene, 640, 480).bits(FP27).writes().iter().map(|(a, v)| format!("w {a:x} {v:x}")).collect();
        assert_eq!(lines, want, "{} differs from Registers::source_camera", p.display());
    }
}
