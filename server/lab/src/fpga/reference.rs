//! The f32 reference: the FPGA's march algorithm in WGSL (`shaders/fpga/`), run headless on
//! wgpu (Vulkan, software fallback adapter = lavapipe), for the fidelity benchmark.

use raybeat_core::{Error, Result};
use raybeat_fpga::gpu::Status;
use raybeat_fpga::registers::Registers;
use raybeat_fpga::sdf::FpgaScene;

const COMMON: &str = include_str!("../../../../shaders/fpga/common.wgsl");
const MARCH: &str = include_str!("../../../../shaders/fpga/march.wgsl");

fn scene_source(s: FpgaScene) -> &'static str {
    match s {
        FpgaScene::Box => include_str!("../../../../shaders/fpga/scene_box.wgsl"),
        FpgaScene::Crosses => include_str!("../../../../shaders/fpga/scene_crosses.wgsl"),
        FpgaScene::BoxMinusSphere => include_str!("../../../../shaders/fpga/scene_box_minus_sphere.wgsl"),
        FpgaScene::Shapes => include_str!("../../../../shaders/fpga/scene_shapes.wgsl"),
        FpgaScene::Menger => include_str!("../../../../shaders/fpga/scene_menger.wgsl"),
        FpgaScene::Sierpinski => include_str!("../../../../shaders/fpga/scene_sierpinski.wgsl"),
    }
}

/// The composed WGSL of one scene: common, the scene's constants from
/// `rtl/scenes/scenes.json` (`SCENE_LEVELS` where it has levels), the scene, the marcher
/// (only that scene's code).
pub fn wgsl(scene: FpgaScene) -> String {
    let consts = scene.levels().map(|l| format!("const SCENE_LEVELS: i32 = {l};\n")).unwrap_or_default();
    format!("{COMMON}\n{consts}{}\n{MARCH}", scene_source(scene))
}

/// One reference pixel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefPixel {
    pub status: Status,
    pub iter: u32,
    pub depth: f32,
}

/// A device on the software adapter, owned by the reference renderer.
pub struct Reference {
    device: wgpu::Device,
    queue: wgpu::Queue,
}

impl Reference {
    /// Open lavapipe (Vulkan, `force_fallback_adapter`). Missing: `Error::Unavailable`.
    pub fn new() -> Result<Reference> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = wgpu::Backends::VULKAN;
        let instance = wgpu::Instance::new(desc);
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::default(),
            force_fallback_adapter: true,
            compatible_surface: None,
            apply_limit_buckets: false,
        }))
        .map_err(|e| Error::Unavailable(format!("no software Vulkan adapter ({e}); install mesa-vulkan-drivers and libvulkan1")))?;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("raybeat fpga reference"),
            required_features: wgpu::Features::empty(),
            required_limits: wgpu::Limits::default(),
            ..Default::default()
        }))
        .map_err(|e| Error::Unavailable(format!("could not open the software adapter: {e}")))?;
        Ok(Reference { device, queue })
    }

    /// March every pixel of `regs`' frame in f32.
    pub fn render(&self, scene: FpgaScene, regs: &Registers) -> Result<Vec<RefPixel>> {
        regs.validate()?;
        let (w, h) = (regs.width, regs.height);
        let mut u = Vec::<u8>::with_capacity(112);
        let f = |u: &mut Vec<u8>, v: f32| u.extend_from_slice(&v.to_le_bytes());
        for v in regs.eye.iter().chain([&0.0]) {
            f(&mut u, *v);
        }
        for row in &regs.look_at {
            for v in row.iter().chain([&0.0]) {
                f(&mut u, *v);
            }
        }
        for v in &regs.params {
            f(&mut u, *v);
        }
        f(&mut u, regs.zplane);
        f(&mut u, regs.eps);
        f(&mut u, regs.max_depth);
        for v in [u32::from(regs.rep_power), u32::from(regs.iter_cap), w, h, 0] {
            u.extend_from_slice(&v.to_le_bytes());
        }
        let d = &self.device;
        let uniform = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("fpga regs"),
            size: u.len() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        self.queue.write_buffer(&uniform, 0, &u);
        let out_size = u64::from(w * h) * 16;
        let out = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("fpga out"),
            size: out_size,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let read = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("fpga readback"),
            size: out_size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let entry = |binding, ty| wgpu::BindGroupLayoutEntry { binding, visibility: wgpu::ShaderStages::COMPUTE, ty, count: None };
        let bgl = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("fpga"),
            entries: &[
                entry(0, wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, has_dynamic_offset: false, min_binding_size: None }),
                entry(1, wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Storage { read_only: false }, has_dynamic_offset: false, min_binding_size: None }),
            ],
        });
        let layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("fpga"), bind_group_layouts: &[Some(&bgl)], immediate_size: 0 });
        let scope = d.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = d.create_shader_module(wgpu::ShaderModuleDescriptor { label: Some(scene.name()), source: wgpu::ShaderSource::Wgsl(wgsl(scene).into()) });
        let pipeline = d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(scene.name()),
            layout: Some(&layout),
            module: &module,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: None,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::Internal(format!("fpga reference pipeline {}: {e}", scene.name())));
        }
        let bg = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("fpga"),
            layout: &bgl,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() }, wgpu::BindGroupEntry { binding: 1, resource: out.as_entire_binding() }],
        });
        let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("fpga") });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("fpga"), timestamp_writes: None });
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &bg, &[]);
            pass.dispatch_workgroups(w.div_ceil(8), h.div_ceil(8), 1);
        }
        enc.copy_buffer_to_buffer(&out, 0, &read, 0, out_size);
        self.queue.submit([enc.finish()]);
        let slice = read.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        d.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| Error::Internal(format!("GPU poll failed: {e}")))?;
        rx.recv()
            .map_err(|_| Error::Internal("buffer map callback dropped".into()))?
            .map_err(|e| Error::Internal(format!("buffer map failed: {e}")))?;
        let bytes = slice.get_mapped_range().map_err(|e| Error::Internal(format!("mapped range: {e:?}")))?.to_vec();
        read.unmap();
        let word = |c: &[u8], i: usize| u32::from_le_bytes([c[4 * i], c[4 * i + 1], c[4 * i + 2], c[4 * i + 3]]);
        Ok(bytes
            .chunks(16)
            .map(|c| RefPixel {
                status: match word(c, 0) {
                    1 => Status::Hit,
                    2 => Status::Miss,
                    3 => Status::Cap,
                    _ => Status::Active,
                },
                iter: word(c, 1),
                depth: f32::from_bits(word(c, 2)),
            })
            .collect())
    }
}
