//! Lipschitz probe: runs `shaders/tools/lipschitz.wgsl` (the scene's own WGSL) over random
//! point pairs in the scene's probe region and returns the largest |f(a)-f(b)| / |a-b|.

use raybeat_render::uniforms::Globals;
use raybeat_render::{RenderOptions, Renderer};
use raybeat_core::error::Result;
use raybeat_core::frame::ParamFrame;
use raybeat_core::scene::SceneDef;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LipschitzEstimate {
    /// Largest difference quotient seen.
    pub max_ratio: f32,
    /// Pairs where a distance was not finite.
    pub non_finite: u32,
    pub pairs: u32,
}

/// Sample `invocations * pairs_each` pairs at separation `separation` for `scene` under
/// the parameters of `frame` (resolved by the rig), on the renderer's device.
pub fn lipschitz_probe(
    renderer: &mut Renderer,
    scene: &SceneDef,
    frame: &ParamFrame,
    separation: f32,
    invocations: u32,
    pairs_each: u32,
    seed: u32,
) -> Result<LipschitzEstimate> {
    let globals = Globals::new(frame, scene, 64, 64, &RenderOptions::default());
    renderer.queue().write_buffer(renderer.globals_buffer(), 0, globals.as_bytes());
    let probe: [f32; 8] = [
        scene.probe.centre[0],
        scene.probe.centre[1],
        scene.probe.centre[2],
        scene.probe.half_size,
        separation,
        seed as f32,
        pairs_each as f32,
        0.0,
    ];
    let device = renderer.device().clone();
    let probe_buf = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("probe"),
        size: 32,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    renderer.queue().write_buffer(&probe_buf, 0, bytemuck::cast_slice(&probe));
    let out = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("probe out"),
        size: 16,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    renderer.queue().write_buffer(&out, 0, &[0u8; 16]);
    let read = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("probe read"),
        size: 16,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let bg = renderer.tool_bind_group("lipschitz", &[("probe_out", &out), ("probe", &probe_buf)])?;
    let [x, y, z] = renderer.tool_workgroups("lipschitz", invocations)?;
    let pipeline = renderer.tool_pipeline("lipschitz", scene)?;
    let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("probe") });
    {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("probe"), timestamp_writes: None });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &bg, &[]);
        pass.dispatch_workgroups(x, y, z);
    }
    enc.copy_buffer_to_buffer(&out, 0, &read, 0, 16);
    renderer.queue().submit([enc.finish()]);
    let bytes = renderer.read_buffer(&read)?;
    let word = |i: usize| u32::from_le_bytes([bytes[4 * i], bytes[4 * i + 1], bytes[4 * i + 2], bytes[4 * i + 3]]);
    Ok(LipschitzEstimate { max_ratio: f32::from_bits(word(0)), non_finite: word(1), pairs: word(2) })
}
