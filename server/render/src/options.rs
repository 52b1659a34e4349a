//! What a render call may change besides the frame: cone marching, march limits, effects.

/// Options of one render. `None` fields take the scene's catalog `look` value.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// Run the cone prepass and start primary rays at its distance.
    pub cone: bool,
    /// Cone tile size K (one cone per K x K pixels).
    pub cone_tile: u32,
    /// Step cap of the cone march.
    pub cone_steps: u32,
    /// The cone stops when the distance falls below stop * cone radius (>= 1).
    pub cone_stop: f32,
    pub max_steps: Option<u32>,
    /// Hit threshold in pixel footprints.
    pub hit_px: Option<f32>,
    pub max_dist: Option<f32>,
    /// Divide steps by the scene's declared Lipschitz bound (off only to show the holes).
    pub relaxation: bool,
    /// Force a step scale (e.g. 0.25 for tiny-step reference renders); overrides relaxation.
    pub step_scale: Option<f32>,
    pub reflections: Option<u32>,
    pub shadows: bool,
    pub ao: bool,
    pub bloom: bool,
    /// Also read back the HDR buffer (rgba16float as f32; alpha = primary hit distance, -1 miss).
    pub read_hdr: bool,
    /// Also read back the cone prepass's start distance per tile (row-major; empty when off).
    pub read_cone: bool,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            cone: true,
            cone_tile: 8,
            cone_steps: 64,
            cone_stop: 1.0,
            max_steps: None,
            hit_px: None,
            max_dist: None,
            relaxation: true,
            step_scale: None,
            reflections: None,
            shadows: true,
            ao: true,
            bloom: true,
            read_hdr: false,
            read_cone: false,
        }
    }
}
