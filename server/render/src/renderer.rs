//! The headless renderer: builds every pass from `shaders/manifest.json` (composition,
//! bind-group layouts) on a device it is handed, caches pipelines per scene and render
//! targets per size, and returns the RGBA8 image with per-pass SDF evaluation counts.

use super::options::RenderOptions;
use super::shaders::{self, BindingDef, PassDef};
use super::stats::EvalStats;
use super::uniforms::{Globals, GLOBALS_SIZE};
use raybeat_core::error::{Error, Result};
use raybeat_core::frame::ParamFrame;
use raybeat_core::scene::{catalog, SceneDef};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::Instant;

const HDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
const LDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
const STATS_BYTES: u64 = 32;
/// Largest render size accepted (keeps buffers inside default limits).
pub const MAX_SIZE: u32 = 4096;

/// One rendered frame.
#[derive(Debug, Clone)]
pub struct RenderOutput {
    pub width: u32,
    pub height: u32,
    /// Row-major RGBA8, sRGB encoded, `width * height * 4` bytes.
    pub rgba: Vec<u8>,
    /// HDR buffer as f32 RGBA when `RenderOptions::read_hdr` (alpha = primary hit distance, -1 miss).
    pub hdr: Option<Vec<[f32; 4]>>,
    /// Cone start distance per tile (row-major, ceil(W/K) per row) when
    /// `RenderOptions::read_cone` and the cone is on.
    pub cone: Option<Vec<f32>>,
    pub stats: EvalStats,
    /// Wall-clock milliseconds from submit to the GPU finishing (readback copies included).
    pub gpu_ms: f64,
}

impl RenderOutput {
    /// Number of non-finite values (NaN or infinity) in the HDR buffer, if it was read.
    pub fn hdr_non_finite(&self) -> Option<usize> {
        self.hdr.as_ref().map(|h| h.iter().flat_map(|p| p.iter()).filter(|v| !v.is_finite()).count())
    }
}

struct ScenePipelines {
    cone: wgpu::ComputePipeline,
    march: wgpu::ComputePipeline,
}

struct Level {
    size: (u32, u32),
    texture: wgpu::Texture,
    view: wgpu::TextureView,
}

struct Targets {
    width: u32,
    height: u32,
    tiles: (u32, u32),
    /// Kept alive with the bind groups that use it.
    cone: wgpu::Buffer,
    cone_read: wgpu::Buffer,
    hdr: Level,
    down: Vec<Level>,
    up: Vec<Level>,
    ldr: Level,
    ldr_read: wgpu::Buffer,
    ldr_row: u32,
    hdr_read: wgpu::Buffer,
    hdr_row: u32,
    cone_bg: wgpu::BindGroup,
    march_bg: wgpu::BindGroup,
    prefilter_bg: wgpu::BindGroup,
    down_bgs: Vec<wgpu::BindGroup>,
    up_bgs: Vec<wgpu::BindGroup>,
    tonemap_bg: wgpu::BindGroup,
}

struct Layout {
    bind_group: wgpu::BindGroupLayout,
    pipeline: wgpu::PipelineLayout,
}

pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    layouts: HashMap<String, Layout>,
    post: HashMap<String, wgpu::ComputePipeline>,
    scenes: HashMap<String, ScenePipelines>,
    tools: HashMap<(String, String), wgpu::ComputePipeline>,
    globals: wgpu::Buffer,
    stats: wgpu::Buffer,
    stats_read: wgpu::Buffer,
    targets: Option<Targets>,
    uncaptured: Arc<Mutex<Option<String>>>,
}

fn binding_type(b: &BindingDef) -> wgpu::BindingType {
    match b.kind.as_str() {
        "uniform" => wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, has_dynamic_offset: false, min_binding_size: None },
        "storage_read" => wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: true },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        "storage_read_write" => wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: false },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        "texture_float" => wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: false },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        "storage_texture_write" => wgpu::BindingType::StorageTexture {
            access: wgpu::StorageTextureAccess::WriteOnly,
            format: if b.format.as_deref() == Some("rgba8unorm") { LDR_FORMAT } else { HDR_FORMAT },
            view_dimension: wgpu::TextureViewDimension::D2,
        },
        other => panic!("manifest binding kind {other:?} (render_shaders tests check the kinds)"),
    }
}

fn tv(l: &Level) -> wgpu::BindingResource<'_> {
    wgpu::BindingResource::TextureView(&l.view)
}

fn div_ceil(a: u32, b: u32) -> u32 {
    a.div_ceil(b)
}

fn align_row(bytes: u32) -> u32 {
    bytes.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
}

/// IEEE half to f32 (for the HDR readback).
fn f16_to_f32(h: u16) -> f32 {
    let sign = if h & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exp = ((h >> 10) & 0x1f) as i32;
    let frac = (h & 0x3ff) as f32;
    match exp {
        0 => sign * frac * 2f32.powi(-24),
        31 => {
            if frac == 0.0 {
                sign * f32::INFINITY
            } else {
                f32::NAN
            }
        }
        e => sign * (1.0 + frac / 1024.0) * 2f32.powi(e - 15),
    }
}

impl Renderer {
    /// A renderer on `device`. Builds the bind-group layouts of every manifest pass; the
    /// pipelines are compiled on first use (per scene) and cached.
    pub fn new(device: wgpu::Device, queue: wgpu::Queue) -> Renderer {
        let uncaptured = Arc::new(Mutex::new(None));
        let slot = uncaptured.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            if let Ok(mut s) = slot.lock() {
                s.get_or_insert_with(|| e.to_string());
            }
        }));
        let m = shaders::manifest();
        let mut layouts = HashMap::new();
        for pass in m.passes.iter().chain(&m.tools) {
            let entries: Vec<wgpu::BindGroupLayoutEntry> = pass
                .bindings
                .iter()
                .map(|b| wgpu::BindGroupLayoutEntry {
                    binding: b.binding,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: binding_type(b),
                    count: None,
                })
                .collect();
            let bind_group = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(&pass.name), entries: &entries });
            let pipeline = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(&pass.name),
                bind_group_layouts: &[Some(&bind_group)],
                immediate_size: 0,
            });
            layouts.insert(pass.name.clone(), Layout { bind_group, pipeline });
        }
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("globals"),
            size: GLOBALS_SIZE as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let stats = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("stats"),
            size: STATS_BYTES,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let stats_read = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("stats readback"),
            size: STATS_BYTES,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Renderer {
            device,
            queue,
            layouts,
            post: HashMap::new(),
            scenes: HashMap::new(),
            tools: HashMap::new(),
            globals,
            stats,
            stats_read,
            targets: None,
            uncaptured,
        }
    }

    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }

    fn take_uncaptured(&self) -> Result<()> {
        match self.uncaptured.lock().ok().and_then(|mut s| s.take()) {
            Some(e) => Err(Error::Internal(format!("GPU error: {e}"))),
            None => Ok(()),
        }
    }

    /// Compile one pass (for `scene` if per-scene), catching validation errors as `Error`.
    fn build_pipeline(&self, pass: &PassDef, scene: Option<&SceneDef>) -> Result<wgpu::ComputePipeline> {
        let src = shaders::compose(pass, scene)?;
        let label = match scene {
            Some(s) => format!("{}:{}", pass.name, s.name),
            None => pass.name.clone(),
        };
        let layout = &self.layouts[&pass.name];
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = self.device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(&label),
            source: wgpu::ShaderSource::Wgsl(src.into()),
        });
        let pipeline = self.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(&label),
            layout: Some(&layout.pipeline),
            module: &module,
            entry_point: Some(&pass.entry),
            compilation_options: Default::default(),
            cache: None,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::Internal(format!("pipeline {label}: {e}")));
        }
        Ok(pipeline)
    }

    fn ensure_post(&mut self) -> Result<()> {
        for name in ["bloom_prefilter", "bloom_down", "bloom_up", "tonemap"] {
            if !self.post.contains_key(name) {
                let p = self.build_pipeline(shaders::manifest().pass(name)?, None)?;
                self.post.insert(name.to_string(), p);
            }
        }
        Ok(())
    }

    fn ensure_scene(&mut self, scene: &SceneDef) -> Result<()> {
        if !self.scenes.contains_key(&scene.name) {
            let m = shaders::manifest();
            let cone = self.build_pipeline(m.pass("cone")?, Some(scene))?;
            let march = self.build_pipeline(m.pass("march")?, Some(scene))?;
            self.scenes.insert(scene.name.clone(), ScenePipelines { cone, march });
        }
        Ok(())
    }

    /// A per-scene tool pipeline (e.g. the Lipschitz probe), cached.
    pub fn tool_pipeline(&mut self, tool: &str, scene: &SceneDef) -> Result<(&wgpu::ComputePipeline, &wgpu::BindGroupLayout)> {
        let key = (tool.to_string(), scene.name.clone());
        if !self.tools.contains_key(&key) {
            let p = self.build_pipeline(shaders::manifest().pass(tool)?, Some(scene))?;
            self.tools.insert(key.clone(), p);
        }
        Ok((&self.tools[&key], &self.layouts[tool].bind_group))
    }

    pub fn globals_buffer(&self) -> &wgpu::Buffer {
        &self.globals
    }

    fn texture(&self, label: &str, size: (u32, u32), format: wgpu::TextureFormat, extra: wgpu::TextureUsages) -> Level {
        let texture = self.device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d { width: size.0, height: size.1, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::STORAGE_BINDING | extra,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        Level { size, texture, view }
    }

    fn bind_group(&self, pass: &str, resources: &[(u32, wgpu::BindingResource<'_>)]) -> wgpu::BindGroup {
        let entries: Vec<wgpu::BindGroupEntry> =
            resources.iter().map(|(b, r)| wgpu::BindGroupEntry { binding: *b, resource: r.clone() }).collect();
        self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(pass),
            layout: &self.layouts[pass].bind_group,
            entries: &entries,
        })
    }

    fn ensure_targets(&mut self, width: u32, height: u32, tile: u32) {
        let tiles = (div_ceil(width, tile), div_ceil(height, tile));
        if let Some(t) = &self.targets {
            if t.width == width && t.height == height && t.tiles == tiles {
                return;
            }
        }
        let sampled = wgpu::TextureUsages::TEXTURE_BINDING;
        let hdr = self.texture("hdr", (width, height), HDR_FORMAT, sampled | wgpu::TextureUsages::COPY_SRC);
        let levels = shaders::manifest().bloom_levels.max(2) as usize;
        let mut down = Vec::new();
        let mut size = (width, height);
        for i in 0..levels {
            size = (div_ceil(size.0, 2).max(1), div_ceil(size.1, 2).max(1));
            down.push(self.texture(&format!("bloom down {i}"), size, HDR_FORMAT, sampled));
        }
        let up: Vec<Level> = (0..levels - 1).map(|i| self.texture(&format!("bloom up {i}"), down[i].size, HDR_FORMAT, sampled)).collect();
        let ldr = self.texture("ldr", (width, height), LDR_FORMAT, wgpu::TextureUsages::COPY_SRC);
        let cone = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("cone distances"),
            size: (tiles.0 as u64 * tiles.1 as u64 * 4).max(16),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let ldr_row = align_row(width * 4);
        let hdr_row = align_row(width * 8);
        let readback = |label: &str, bytes: u64| {
            self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: bytes,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let ldr_read = readback("ldr readback", ldr_row as u64 * height as u64);
        let hdr_read = readback("hdr readback", hdr_row as u64 * height as u64);
        let cone_read = readback("cone readback", cone.size());
        let g = || self.globals.as_entire_binding();
        let cone_bg = self.bind_group("cone", &[(0, g()), (1, cone.as_entire_binding()), (2, self.stats.as_entire_binding())]);
        let march_bg =
            self.bind_group("march", &[(0, g()), (1, cone.as_entire_binding()), (2, self.stats.as_entire_binding()), (3, tv(&hdr))]);
        let prefilter_bg = self.bind_group("bloom_prefilter", &[(0, g()), (1, tv(&hdr)), (2, tv(&down[0]))]);
        let down_bgs = (1..levels).map(|i| self.bind_group("bloom_down", &[(0, g()), (1, tv(&down[i - 1])), (2, tv(&down[i]))])).collect();
        let up_bgs = (0..levels - 1)
            .map(|i| {
                let src = if i == levels - 2 { &down[levels - 1] } else { &up[i + 1] };
                self.bind_group("bloom_up", &[(0, g()), (1, tv(src)), (2, tv(&up[i])), (3, tv(&down[i]))])
            })
            .collect();
        let tonemap_bg = self.bind_group("tonemap", &[(0, g()), (1, tv(&hdr)), (2, tv(&up[0])), (3, tv(&ldr))]);
        self.targets = Some(Targets {
            width,
            height,
            tiles,
            cone,
            cone_read,
            hdr,
            down,
            up,
            ldr,
            ldr_read,
            ldr_row,
            hdr_read,
            hdr_row,
            cone_bg,
            march_bg,
            prefilter_bg,
            down_bgs,
            up_bgs,
            tonemap_bg,
        });
    }

    /// Render `scene` for a resolved `frame` (see `rig::Rig::resolve`; parameters missing
    /// from the frame take their defaults) at `width` x `height`.
    pub fn render(&mut self, scene: &str, frame: &ParamFrame, width: u32, height: u32, opts: &RenderOptions) -> Result<RenderOutput> {
        let def = catalog().require(scene)?.clone();
        if width == 0 || height == 0 || width > MAX_SIZE || height > MAX_SIZE {
            return Err(Error::bad_input("size", format!("{width}x{height}: each side must be 1..={MAX_SIZE}")));
        }
        if opts.cone_tile == 0 || opts.cone_tile > 64 {
            return Err(Error::bad_input("cone tile", "must be 1..=64 pixels"));
        }
        if !(opts.cone_stop >= 1.0 && opts.cone_stop.is_finite()) {
            return Err(Error::bad_input("cone stop", "must be >= 1 (stopping earlier would not be conservative)"));
        }
        self.ensure_post()?;
        self.ensure_scene(&def)?;
        self.ensure_targets(width, height, opts.cone_tile);
        let globals = Globals::new(frame, &def, width, height, opts);
        self.queue.write_buffer(&self.globals, 0, globals.as_bytes());
        self.queue.write_buffer(&self.stats, 0, &[0u8; STATS_BYTES as usize]);

        let t = self.targets.as_ref().expect("targets just ensured");
        let sp = &self.scenes[&def.name];
        let mut enc = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("frame"), timestamp_writes: None });
            if opts.cone {
                pass.set_pipeline(&sp.cone);
                pass.set_bind_group(0, &t.cone_bg, &[]);
                pass.dispatch_workgroups(div_ceil(t.tiles.0, 8), div_ceil(t.tiles.1, 8), 1);
            }
            pass.set_pipeline(&sp.march);
            pass.set_bind_group(0, &t.march_bg, &[]);
            pass.dispatch_workgroups(div_ceil(width, 8), div_ceil(height, 8), 1);

            let grid = |s: (u32, u32)| (div_ceil(s.0, 8), div_ceil(s.1, 8));
            pass.set_pipeline(&self.post["bloom_prefilter"]);
            pass.set_bind_group(0, &t.prefilter_bg, &[]);
            let (x, y) = grid(t.down[0].size);
            pass.dispatch_workgroups(x, y, 1);
            pass.set_pipeline(&self.post["bloom_down"]);
            for (i, bg) in t.down_bgs.iter().enumerate() {
                pass.set_bind_group(0, bg, &[]);
                let (x, y) = grid(t.down[i + 1].size);
                pass.dispatch_workgroups(x, y, 1);
            }
            pass.set_pipeline(&self.post["bloom_up"]);
            for i in (0..t.up_bgs.len()).rev() {
                pass.set_bind_group(0, &t.up_bgs[i], &[]);
                let (x, y) = grid(t.up[i].size);
                pass.dispatch_workgroups(x, y, 1);
            }
            pass.set_pipeline(&self.post["tonemap"]);
            pass.set_bind_group(0, &t.tonemap_bg, &[]);
            pass.dispatch_workgroups(div_ceil(width, 8), div_ceil(height, 8), 1);
        }
        let extent = wgpu::Extent3d { width, height, depth_or_array_layers: 1 };
        let copy = |enc: &mut wgpu::CommandEncoder, tex: &wgpu::Texture, buf: &wgpu::Buffer, row: u32| {
            enc.copy_texture_to_buffer(
                wgpu::TexelCopyTextureInfo { texture: tex, mip_level: 0, origin: wgpu::Origin3d::ZERO, aspect: wgpu::TextureAspect::All },
                wgpu::TexelCopyBufferInfo {
                    buffer: buf,
                    layout: wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(row), rows_per_image: Some(height) },
                },
                extent,
            );
        };
        copy(&mut enc, &t.ldr.texture, &t.ldr_read, t.ldr_row);
        if opts.read_hdr {
            copy(&mut enc, &t.hdr.texture, &t.hdr_read, t.hdr_row);
        }
        let read_cone = opts.read_cone && opts.cone;
        if read_cone {
            enc.copy_buffer_to_buffer(&t.cone, 0, &t.cone_read, 0, t.cone.size());
        }
        enc.copy_buffer_to_buffer(&self.stats, 0, &self.stats_read, 0, STATS_BYTES);
        let start = Instant::now();
        self.queue.submit([enc.finish()]);

        let ldr_bytes = self.read_buffer(&t.ldr_read)?;
        let gpu_ms = start.elapsed().as_secs_f64() * 1e3;
        let mut rgba = Vec::with_capacity((width * height * 4) as usize);
        for row in ldr_bytes.chunks(t.ldr_row as usize).take(height as usize) {
            rgba.extend_from_slice(&row[..(width * 4) as usize]);
        }
        let hdr = if opts.read_hdr {
            let bytes = self.read_buffer(&t.hdr_read)?;
            let mut px = Vec::with_capacity((width * height) as usize);
            for row in bytes.chunks(t.hdr_row as usize).take(height as usize) {
                for p in row[..(width * 8) as usize].chunks(8) {
                    let h = |i: usize| f16_to_f32(u16::from_le_bytes([p[2 * i], p[2 * i + 1]]));
                    px.push([h(0), h(1), h(2), h(3)]);
                }
            }
            Some(px)
        } else {
            None
        };
        let cone = if read_cone {
            let bytes = self.read_buffer(&t.cone_read)?;
            let n = (t.tiles.0 * t.tiles.1) as usize;
            Some(bytes.chunks(4).take(n).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect())
        } else {
            None
        };
        let stat_bytes = self.read_buffer(&self.stats_read)?;
        let mut counters = [0u32; 8];
        for (i, c) in stat_bytes.chunks(4).take(8).enumerate() {
            counters[i] = u32::from_le_bytes([c[0], c[1], c[2], c[3]]);
        }
        self.take_uncaptured()?;
        Ok(RenderOutput { width, height, rgba, hdr, cone, stats: EvalStats::from_counters(&counters, width as u64 * height as u64), gpu_ms })
    }

    /// Map a readback buffer, wait for the GPU, copy its bytes out and unmap.
    pub fn read_buffer(&self, buf: &wgpu::Buffer) -> Result<Vec<u8>> {
        let slice = buf.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| Error::Internal(format!("GPU poll failed: {e}")))?;
        rx.recv()
            .map_err(|_| Error::Internal("buffer map callback dropped".into()))?
            .map_err(|e| Error::Internal(format!("buffer map failed: {e}")))?;
        let data = slice.get_mapped_range().map_err(|e| Error::Internal(format!("mapped range: {e:?}")))?.to_vec();
        buf.unmap();
        Ok(data)
    }
}

#[cfg(test)]
mod tests {
    use super::f16_to_f32;

    #[test]
    fn half_floats_decode_including_the_non_finite_ones() {
        assert_eq!(f16_to_f32(0x3c00), 1.0);
        assert_eq!(f16_to_f32(0xc000), -2.0);
        assert_eq!(f16_to_f32(0x7bff), 65504.0);
        assert_eq!(f16_to_f32(0x0001), 2f32.powi(-24));
        assert!(f16_to_f32(0x7c00).is_infinite());
        assert!(f16_to_f32(0x7e00).is_nan());
    }
}
