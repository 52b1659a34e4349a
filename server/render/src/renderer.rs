//! The headless renderer: builds every pass from `shaders/manifest.json` (composition,
//! bind-group layouts, bindings, repeats, dispatch sizes) on a device it is handed, caches
//! pipelines per scene and render targets per size, and returns the RGBA8 image with
//! per-pass SDF evaluation counts. No binding slot or workgroup size is written here: every
//! bind group comes from [`Renderer::bind`] over a pass's declared bindings, every dispatch
//! from its declared `dispatch` and `workgroup`.

use super::options::RenderOptions;
use super::shaders::{self, BindingDef, Dispatch, Manifest, PassDef, ResourceRef};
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
    /// HDR buffer (after anti-aliasing) as f32 RGBA when `RenderOptions::read_hdr` (alpha =
    /// the pixel-centre ray's primary hit distance, -1 miss).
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

struct Level {
    size: (u32, u32),
    texture: wgpu::Texture,
    view: wgpu::TextureView,
}

/// A resource the passes bind, under its manifest name: a buffer, or a texture chain (a
/// plain texture is a chain of one level).
enum Bound {
    Buffer(wgpu::Buffer),
    Textures(Vec<Level>),
}

/// What one binding's resource reference resolved to.
enum Resolved<'a> {
    Buffer(&'a wgpu::Buffer),
    Texture(&'a Level),
}

/// The resources by manifest name, and the cone tile grid (the 2D size of a `grid: tiles` buffer).
struct Table {
    resources: HashMap<String, Bound>,
    tiles: (u32, u32),
}

impl Table {
    /// The resource `r` names at repeat index `i` ([`Manifest::resolve`]).
    fn resolve(&self, r: &ResourceRef, i: Option<u32>, m: &Manifest) -> Result<Resolved<'_>> {
        let (name, level) = m.resolve(r, i)?;
        match (self.resources.get(name), level) {
            (Some(Bound::Buffer(b)), None) => Ok(Resolved::Buffer(b)),
            (Some(Bound::Textures(levels)), None) if levels.len() == 1 => Ok(Resolved::Texture(&levels[0])),
            (Some(Bound::Textures(levels)), Some(k)) if (k as usize) < levels.len() => Ok(Resolved::Texture(&levels[k as usize])),
            _ => Err(Error::Internal(format!("no resource {name:?} (level {level:?}) to bind"))),
        }
    }

    /// The 2D size of `r` (a texture level, or a buffer laid out over the tile grid).
    fn size_of(&self, r: &ResourceRef, i: Option<u32>, m: &Manifest) -> Result<(u32, u32)> {
        match self.resolve(r, i, m)? {
            Resolved::Texture(l) => Ok(l.size),
            Resolved::Buffer(_) if m.resource(&r.name)?.grid.as_deref() == Some("tiles") => Ok(self.tiles),
            Resolved::Buffer(_) => Err(Error::Internal(format!("buffer {:?} has no 2D size (no grid)", r.name))),
        }
    }

    fn buffer(&self, name: &str) -> &wgpu::Buffer {
        match &self.resources[name] {
            Bound::Buffer(b) => b,
            Bound::Textures(_) => panic!("{name} is a texture"),
        }
    }

    fn texture(&self, name: &str) -> &wgpu::Texture {
        match &self.resources[name] {
            Bound::Textures(l) => &l[0].texture,
            Bound::Buffer(_) => panic!("{name} is a buffer"),
        }
    }
}

struct Targets {
    width: u32,
    height: u32,
    table: Table,
    cone_read: wgpu::Buffer,
    ldr_read: wgpu::Buffer,
    ldr_row: u32,
    hdr_read: wgpu::Buffer,
    hdr_row: u32,
    /// Per manifest pass, in order: one bind group and workgroup count per repeat index, in
    /// dispatch order.
    steps: Vec<Vec<(wgpu::BindGroup, Workgroups)>>,
}

/// One dispatch's workgroup counts: known when the frame is encoded, or read by the GPU from
/// a buffer an earlier pass wrote (manifest `dispatch: {indirect}`).
enum Workgroups {
    Direct([u32; 3]),
    Indirect(String),
}

struct Layout {
    bind_group: wgpu::BindGroupLayout,
    pipeline: wgpu::PipelineLayout,
}

pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    layouts: HashMap<String, Layout>,
    /// By (pass or tool, scene name; "" for a pass that is not per scene).
    pipelines: HashMap<(String, String), wgpu::ComputePipeline>,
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

fn pipeline_key(pass: &PassDef, scene: &SceneDef) -> (String, String) {
    (pass.name.clone(), if pass.per_scene { scene.name.clone() } else { String::new() })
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
            pipelines: HashMap::new(),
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

    /// The cached pipeline of `pass` (for `scene` if the pass is per scene), built on first use.
    fn ensure_pipeline(&mut self, pass: &PassDef, scene: &SceneDef) -> Result<(String, String)> {
        let key = pipeline_key(pass, scene);
        if !self.pipelines.contains_key(&key) {
            let p = self.build_pipeline(pass, pass.per_scene.then_some(scene))?;
            self.pipelines.insert(key.clone(), p);
        }
        Ok(key)
    }

    /// A manifest tool's pipeline for `scene` (e.g. the Lipschitz probe), cached.
    pub fn tool_pipeline(&mut self, tool: &str, scene: &SceneDef) -> Result<&wgpu::ComputePipeline> {
        let key = self.ensure_pipeline(shaders::manifest().pass(tool)?, scene)?;
        Ok(&self.pipelines[&key])
    }

    /// A tool's bind group from its declared bindings: `globals` and `stats` are the
    /// renderer's, the other resources the caller's buffers, by manifest resource name.
    pub fn tool_bind_group(&self, tool: &str, given: &[(&str, &wgpu::Buffer)]) -> Result<wgpu::BindGroup> {
        let mut resources = HashMap::from([
            ("globals".to_string(), Bound::Buffer(self.globals.clone())),
            ("stats".to_string(), Bound::Buffer(self.stats.clone())),
        ]);
        for (name, buf) in given {
            resources.insert(name.to_string(), Bound::Buffer((*buf).clone()));
        }
        self.bind(shaders::manifest().pass(tool)?, None, &Table { resources, tiles: (1, 1) })
    }

    /// Workgroups for `invocations` of a tool whose manifest dispatch is `given`.
    pub fn tool_workgroups(&self, tool: &str, invocations: u32) -> Result<[u32; 3]> {
        let pass = shaders::manifest().pass(tool)?;
        match pass.dispatch {
            Dispatch::Given(_) => Ok(pass.workgroups((invocations, 1))),
            Dispatch::SizeOf(_) | Dispatch::Indirect(_) => Err(Error::Internal(format!("{tool}: dispatch is not given by the caller"))),
        }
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

    /// The one place a bind group is made: each of `pass`'s declared bindings, at its declared
    /// binding number, gets the resource its `resource` reference names, resolved at repeat
    /// index `i` in `table`.
    fn bind(&self, pass: &PassDef, i: Option<u32>, table: &Table) -> Result<wgpu::BindGroup> {
        let m = shaders::manifest();
        let mut entries = Vec::with_capacity(pass.bindings.len());
        for b in &pass.bindings {
            let resource = match (b.is_buffer(), table.resolve(&b.resource, i, m)?) {
                (true, Resolved::Buffer(buf)) => buf.as_entire_binding(),
                (false, Resolved::Texture(l)) => wgpu::BindingResource::TextureView(&l.view),
                _ => return Err(Error::Internal(format!("{}: binding {} ({}) names {:?} of the wrong type", pass.name, b.binding, b.kind, b.resource.name))),
            };
            entries.push(wgpu::BindGroupEntry { binding: b.binding, resource });
        }
        Ok(self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(&pass.name),
            layout: &self.layouts[&pass.name].bind_group,
            entries: &entries,
        }))
    }

    fn ensure_targets(&mut self, width: u32, height: u32, tile: u32) -> Result<()> {
        let tiles = (width.div_ceil(tile), height.div_ceil(tile));
        if let Some(t) = &self.targets {
            if t.width == width && t.height == height && t.table.tiles == tiles {
                return Ok(());
            }
        }
        let m = shaders::manifest();
        let sampled = wgpu::TextureUsages::TEXTURE_BINDING;
        let hdr = self.texture("hdr", (width, height), HDR_FORMAT, sampled);
        let hdr_aa = self.texture("hdr_aa", (width, height), HDR_FORMAT, sampled | wgpu::TextureUsages::COPY_SRC);
        let mut down = Vec::new();
        let mut size = (width, height);
        for i in 0..m.levels("bloom_down")? {
            size = (size.0.div_ceil(2).max(1), size.1.div_ceil(2).max(1));
            down.push(self.texture(&format!("bloom down {i}"), size, HDR_FORMAT, sampled));
        }
        let up: Vec<Level> =
            (0..m.levels("bloom_up")? as usize).map(|i| self.texture(&format!("bloom up {i}"), down[i].size, HDR_FORMAT, sampled)).collect();
        let ldr = self.texture("ldr", (width, height), LDR_FORMAT, wgpu::TextureUsages::COPY_SRC);
        let cone = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("cone distances"),
            size: (tiles.0 as u64 * tiles.1 as u64 * 4).max(16),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let aa_sum = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("aa sample sums"),
            size: 16 * width as u64 * height as u64,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let aa_list = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("aa list"),
            size: 4 * (1 + width as u64 * height as u64),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let aa_args = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("aa dispatch"),
            size: 16,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::INDIRECT | wgpu::BufferUsages::COPY_DST,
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
        let resources = HashMap::from([
            ("globals".to_string(), Bound::Buffer(self.globals.clone())),
            ("stats".to_string(), Bound::Buffer(self.stats.clone())),
            ("cone".to_string(), Bound::Buffer(cone)),
            ("hdr".to_string(), Bound::Textures(vec![hdr])),
            ("hdr_aa".to_string(), Bound::Textures(vec![hdr_aa])),
            ("aa_sum".to_string(), Bound::Buffer(aa_sum)),
            ("aa_list".to_string(), Bound::Buffer(aa_list)),
            ("aa_args".to_string(), Bound::Buffer(aa_args)),
            ("bloom_down".to_string(), Bound::Textures(down)),
            ("bloom_up".to_string(), Bound::Textures(up)),
            ("ldr".to_string(), Bound::Textures(vec![ldr])),
        ]);
        let table = Table { resources, tiles };
        let mut steps = Vec::with_capacity(m.passes.len());
        for pass in &m.passes {
            let mut per_pass = Vec::new();
            for i in m.iterations(pass)? {
                let groups = match &pass.dispatch {
                    Dispatch::SizeOf(r) => Workgroups::Direct(pass.workgroups(table.size_of(r, i, m)?)),
                    Dispatch::Indirect(r) => match table.resolve(r, i, m)? {
                        Resolved::Buffer(_) => Workgroups::Indirect(r.name.clone()),
                        Resolved::Texture(_) => return Err(Error::Internal(format!("frame pass {}: indirect dispatch from a texture", pass.name))),
                    },
                    Dispatch::Given(what) => return Err(Error::Internal(format!("frame pass {} has a caller-given dispatch ({what})", pass.name))),
                };
                per_pass.push((self.bind(pass, i, &table)?, groups));
            }
            steps.push(per_pass);
        }
        self.targets = Some(Targets { width, height, table, cone_read, ldr_read, ldr_row, hdr_read, hdr_row, steps });
        Ok(())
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
        if opts.aa == 0 || opts.aa > 64 {
            return Err(Error::bad_input("aa", "samples per pixel must be 1..=64"));
        }
        if !(opts.cone_stop >= 1.0 && opts.cone_stop.is_finite()) {
            return Err(Error::bad_input("cone stop", "must be >= 1 (stopping earlier would not be conservative)"));
        }
        let m = shaders::manifest();
        let mut keys = Vec::with_capacity(m.passes.len());
        for pass in &m.passes {
            keys.push(self.ensure_pipeline(pass, &def)?);
        }
        self.ensure_targets(width, height, opts.cone_tile)?;
        let mut globals = Globals::new(frame, &def, width, height, opts);
        // The aa pass's extra samples (1..aa) in dispatches of at most `aa_chunk` each: one
        // invocation tracing many samples outruns lavapipe's per-invocation loop budget
        // (RenderOptions::aa_chunk). Each further dispatch is its own submit, after its
        // aa_range is written; the passes after aa run with the last.
        let chunk = opts.aa_chunk.max(1);
        let ranges: Vec<[u32; 2]> = (1..opts.aa).step_by(chunk as usize).map(|k| [k, (k + chunk).min(opts.aa)]).collect();
        let aa_index = m.passes.iter().position(|p| p.name == "aa").ok_or_else(|| Error::Internal("the manifest has no aa pass".into()))?;
        if let Some([a, b]) = ranges.first() {
            globals.aa_range = [*a as f32, *b as f32, 0.0, 0.0];
        }
        self.queue.write_buffer(&self.globals, 0, globals.as_bytes());
        self.queue.write_buffer(&self.stats, 0, &[0u8; STATS_BYTES as usize]);

        let t = self.targets.as_ref().expect("targets just ensured");
        // aa_flag appends to an empty list and raises the aa pass's workgroup count from 0.
        self.queue.write_buffer(t.table.buffer("aa_list"), 0, &[0u8; 4]);
        self.queue.write_buffer(t.table.buffer("aa_args"), 0, bytemuck::cast_slice(&[0u32, 1, 1, 0]));
        let start = Instant::now();
        // Passes [from, to) of the manifest, those whose `when` holds, into one compute pass.
        let encode = |enc: &mut wgpu::CommandEncoder, globals: &Globals, from: usize, to: usize| -> Result<()> {
            let mut cp = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("frame"), timestamp_writes: None });
            for ((pass, key), steps) in m.passes.iter().zip(&keys).zip(&t.steps).take(to).skip(from) {
                if let Some(w) = &pass.when {
                    if globals.component(&w.globals, w.component)? != w.equals {
                        continue;
                    }
                }
                cp.set_pipeline(&self.pipelines[key]);
                for (bg, groups) in steps {
                    cp.set_bind_group(0, bg, &[]);
                    match groups {
                        Workgroups::Direct([x, y, z]) => cp.dispatch_workgroups(*x, *y, *z),
                        Workgroups::Indirect(name) => cp.dispatch_workgroups_indirect(t.table.buffer(name), 0),
                    }
                }
            }
            Ok(())
        };
        let new_encoder = || self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        // One submit per chunk: the first from the cone pass through aa, each further one aa
        // alone, the last on to the tone map (without AA or with few samples: one, all passes).
        let chunks = ranges.len().max(1);
        let mut enc = new_encoder();
        for k in 0..chunks {
            if k > 0 {
                let [a, b] = ranges[k];
                globals.aa_range = [a as f32, b as f32, 0.0, 0.0];
                self.queue.write_buffer(&self.globals, 0, globals.as_bytes());
            }
            let from = if k == 0 { 0 } else { aa_index };
            let to = if k + 1 == chunks { m.passes.len() } else { aa_index + 1 };
            encode(&mut enc, &globals, from, to)?;
            if k + 1 < chunks {
                let done = std::mem::replace(&mut enc, new_encoder());
                self.queue.submit([done.finish()]);
            }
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
        copy(&mut enc, t.table.texture("ldr"), &t.ldr_read, t.ldr_row);
        if opts.read_hdr {
            // After anti-aliasing: what bloom and the tone map read (alpha: the centre ray's hit).
            copy(&mut enc, t.table.texture("hdr_aa"), &t.hdr_read, t.hdr_row);
        }
        let read_cone = opts.read_cone && opts.cone;
        if read_cone {
            let cone = t.table.buffer("cone");
            enc.copy_buffer_to_buffer(cone, 0, &t.cone_read, 0, cone.size());
        }
        enc.copy_buffer_to_buffer(&self.stats, 0, &self.stats_read, 0, STATS_BYTES);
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
            let n = (t.table.tiles.0 * t.table.tiles.1) as usize;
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
