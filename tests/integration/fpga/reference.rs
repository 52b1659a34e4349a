//! The f32 WGSL reference of the FPGA scenes (`shaders/fpga/`, composed by
//! `raybeat_lab::fpga::reference::wgsl`) validates for every scene, with the level count of
//! `rtl/scenes/scenes.json` declared for the scenes that have levels (no adapter needed).

use naga::valid::{Capabilities, ValidationFlags, Validator};
use raybeat_fpga::sdf::FpgaScene;
use raybeat_lab::fpga::reference::wgsl;

#[test]
fn every_fpga_reference_shader_validates_with_the_scene_tables_levels() {
    for s in FpgaScene::ALL {
        let src = wgsl(s);
        let module = naga::front::wgsl::parse_str(&src).unwrap_or_else(|e| panic!("{}: {}", s.name(), e.emit_to_string(&src)));
        Validator::new(ValidationFlags::all(), Capabilities::empty()).validate(&module).unwrap_or_else(|e| panic!("{}: {}", s.name(), e.emit_to_string(&src)));
        let declared = src.lines().find_map(|l| l.strip_prefix("const SCENE_LEVELS: i32 = ")).map(|v| v.trim_end_matches(';').parse::<u32>().unwrap());
        assert_eq!(declared, s.levels(), "{}: SCENE_LEVELS", s.name());
    }
}
