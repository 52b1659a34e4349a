// The page's WebGPU renderer. It composes every pass from shaders/manifest.json, the same
// list the Rust renderer (server/render/src/shaders.rs) reads, so both run identical WGSL:
// cone prepass -> march (HDR rgba16float) -> bloom down/up chain -> tone map (rgba8) ->
// copy to the canvas. The uniform block arrives packed by the server with every frame
// (`frame message .globals`, packed by render::uniforms::Globals); the page only fills in
// what depends on its canvas size. Pipelines are built per scene on first use and cached.

import manifest from '../../shaders/manifest.json';
import type { Catalog, ParamFrame } from './types';
import type { Gpu } from './gpu';

const sources = import.meta.glob('../../shaders/**/*.wgsl', { query: '?raw', import: 'default', eager: true }) as Record<string, string>;

interface Binding { binding: number; name: string; kind: string; resource: string; format?: string }
interface Pass { name: string; per_scene: boolean; files: string[]; entry: string; workgroup: number[]; bindings: Binding[] }

const passes = manifest.passes as Pass[];
const pass = (name: string) => {
  const p = passes.find((x) => x.name === name);
  if (!p) throw new Error(`shaders/manifest.json has no pass '${name}'`);
  return p;
};

function source(file: string): string {
  const text = sources[`../../shaders/${file}`];
  if (text === undefined) throw new Error(`shader file ${file} (named by the manifest) is missing`);
  return text;
}

/** The WGSL of one pass: its files in manifest order, the scene slot replaced. */
export function composeWgsl(p: Pass, sceneFile: string | undefined): string {
  return p.files.map((f) => (f === manifest.scene_slot ? source(sceneFile ?? '') : source(f))).join('\n');
}

function layoutEntry(b: Binding): GPUBindGroupLayoutEntry {
  const visibility = GPUShaderStage.COMPUTE;
  switch (b.kind) {
    case 'uniform':
      return { binding: b.binding, visibility, buffer: { type: 'uniform' } };
    case 'storage_read':
      return { binding: b.binding, visibility, buffer: { type: 'read-only-storage' } };
    case 'storage_read_write':
      return { binding: b.binding, visibility, buffer: { type: 'storage' } };
    case 'storage_texture_write':
      return { binding: b.binding, visibility, storageTexture: { access: 'write-only', format: b.format as GPUTextureFormat } };
    case 'texture_float':
      return { binding: b.binding, visibility, texture: { sampleType: 'unfilterable-float' } };
    default:
      throw new Error(`unknown binding kind ${b.kind} in shaders/manifest.json`);
  }
}

interface Built { pipeline: GPUComputePipeline; layout: GPUBindGroupLayout }

interface Targets {
  width: number;
  height: number;
  cone: GPUBuffer;
  hdr: GPUTexture;
  down: GPUTexture[];
  up: GPUTexture[];
  ldr: GPUTexture;
}

export interface Renderer {
  /** Draws `frame` (with the server-packed `globals`) onto the canvas. */
  draw(frame: ParamFrame, globals: number[]): void;
  /** Renders off-screen at w x h and returns the RGBA8 bytes (tests compare with headless). */
  capture(frame: ParamFrame, globals: number[], w: number, h: number): Promise<Uint8Array>;
  /** Frame time of the last draw in ms (CPU side submit to queue done). */
  lastGpuMs: number;
}

const FLOATS = manifest.resources.globals.size / 4;
const ceilDiv = (a: number, b: number) => Math.floor((a + b - 1) / b);

export async function createRenderer(gpu: Gpu, canvas: HTMLCanvasElement, catalog: Catalog): Promise<Renderer> {
  const { device } = gpu;
  const cache = new Map<string, Built>();
  const globals = device.createBuffer({ size: manifest.resources.globals.size, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
  const stats = device.createBuffer({ size: manifest.resources.stats.size, usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST });
  const packed = new Float32Array(FLOATS);
  const levels = manifest.bloom_levels;

  const build = (p: Pass, scene?: string): Built => {
    const key = p.per_scene ? `${p.name}:${scene}` : p.name;
    let b = cache.get(key);
    if (!b) {
      const file = scene ? (catalog.scenes.find((s) => s.name === scene)?.file as string | undefined) : undefined;
      if (p.per_scene && !file) throw new Error(`scene '${scene}' is not in the catalog`);
      const module = device.createShaderModule({ label: key, code: composeWgsl(p, file) });
      const layout = device.createBindGroupLayout({ label: key, entries: p.bindings.map(layoutEntry) });
      const pipeline = device.createComputePipeline({ label: key, layout: device.createPipelineLayout({ bindGroupLayouts: [layout] }), compute: { module, entryPoint: p.entry } });
      b = { pipeline, layout };
      cache.set(key, b);
    }
    return b;
  };

  const tex = (w: number, h: number, format: GPUTextureFormat, extra = 0) =>
    device.createTexture({ size: [Math.max(1, w), Math.max(1, h)], format, usage: GPUTextureUsage.STORAGE_BINDING | GPUTextureUsage.TEXTURE_BINDING | extra });

  let targets: Targets | undefined;
  const ensureTargets = (width: number, height: number): Targets => {
    if (targets && targets.width === width && targets.height === height) return targets;
    if (targets) [targets.hdr, targets.ldr, ...targets.down, ...targets.up].forEach((t) => t.destroy());
    const down: GPUTexture[] = [];
    let w = ceilDiv(width, 2);
    let h = ceilDiv(height, 2);
    for (let i = 0; i < levels; i++) {
      down.push(tex(w, h, 'rgba16float'));
      w = Math.max(1, ceilDiv(w, 2));
      h = Math.max(1, ceilDiv(h, 2));
    }
    const up = down.slice(0, levels - 1).map((d) => tex(d.width, d.height, 'rgba16float'));
    targets = {
      width,
      height,
      // Sized for the smallest tile (1 px), so any Globals.cone.x fits.
      cone: device.createBuffer({ size: 4 * width * height, usage: GPUBufferUsage.STORAGE }),
      hdr: tex(width, height, 'rgba16float'),
      down,
      up,
      ldr: tex(width, height, 'rgba8unorm', GPUTextureUsage.COPY_SRC),
    };
    return targets;
  };

  const resource = (t: Targets, name: string, i: number): GPUBindingResource => {
    if (name === 'globals') return { buffer: globals };
    if (name === 'stats') return { buffer: stats };
    if (name === 'cone') return { buffer: t.cone };
    if (name === 'hdr') return t.hdr.createView();
    if (name === 'ldr') return t.ldr.createView();
    if (name === 'bloom_down[0]') return t.down[0].createView();
    if (name === 'bloom_down[i]') return t.down[i].createView();
    if (name === 'bloom_down[i-1]') return t.down[i - 1].createView();
    if (name === 'bloom_up[0]') return (levels > 1 ? t.up[0] : t.down[0]).createView();
    if (name === 'bloom_up[i]') return t.up[i].createView();
    if (name === 'bloom_up[i+1] or bloom_down[last]') return (i === levels - 2 ? t.down[levels - 1] : t.up[i + 1]).createView();
    throw new Error(`unknown resource ${name} in shaders/manifest.json`);
  };

  const encodePasses = (frame: ParamFrame, g: number[], t: Targets): GPUCommandEncoder => {
    packed.set(g.slice(0, FLOATS));
    // Only the canvas size is the page's own: resolution and the pixel angle (docs/render.md).
    packed[0] = t.width;
    packed[1] = t.height;
    packed[2] = 1 / t.width;
    packed[3] = 1 / t.height;
    packed[19] = (2 * packed[11]) / t.height; // cam_up.w = 2 tan(fov/2) / height; cam_eye.w = tan(fov/2)
    device.queue.writeBuffer(globals, 0, packed);
    device.queue.writeBuffer(stats, 0, new Uint32Array(manifest.resources.stats.size / 4));
    const enc = device.createCommandEncoder();
    const cp = enc.beginComputePass();
    const run = (p: Pass, inv: [number, number], i = 0, scene?: string) => {
      const b = build(p, scene);
      cp.setPipeline(b.pipeline);
      cp.setBindGroup(0, device.createBindGroup({ layout: b.layout, entries: p.bindings.map((x) => ({ binding: x.binding, resource: resource(t, x.resource, i) })) }));
      cp.dispatchWorkgroups(ceilDiv(inv[0], p.workgroup[0]), ceilDiv(inv[1], p.workgroup[1]));
    };
    const tile = Math.max(1, packed[36]);
    if (packed[37] === 1) run(pass('cone'), [ceilDiv(t.width, tile), ceilDiv(t.height, tile)], 0, frame.scene);
    run(pass('march'), [t.width, t.height], 0, frame.scene);
    run(pass('bloom_prefilter'), [t.down[0].width, t.down[0].height]);
    for (let i = 1; i < levels; i++) run(pass('bloom_down'), [t.down[i].width, t.down[i].height], i);
    for (let i = levels - 2; i >= 0; i--) run(pass('bloom_up'), [t.up[i].width, t.up[i].height], i);
    run(pass('tonemap'), [t.width, t.height]);
    cp.end();
    return enc;
  };

  const r: Renderer = {
    lastGpuMs: 0,
    draw(frame, g) {
      const dpr = Math.min(window.devicePixelRatio || 1, 2);
      const w = Math.max(1, Math.floor(canvas.clientWidth * dpr * renderScale));
      const h = Math.max(1, Math.floor(canvas.clientHeight * dpr * renderScale));
      if (canvas.width !== w || canvas.height !== h) {
        canvas.width = w;
        canvas.height = h;
      }
      const t = ensureTargets(w, h);
      const enc = encodePasses(frame, g, t);
      enc.copyTextureToTexture({ texture: t.ldr }, { texture: gpu.context.getCurrentTexture() }, [w, h]);
      const t0 = performance.now();
      device.queue.submit([enc.finish()]);
      void device.queue.onSubmittedWorkDone().then(() => (r.lastGpuMs = performance.now() - t0));
    },
    async capture(frame, g, w, h) {
      const t = ensureTargets(w, h);
      const enc = encodePasses(frame, g, t);
      const bpr = ceilDiv(w * 4, 256) * 256;
      const buf = device.createBuffer({ size: bpr * h, usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ });
      enc.copyTextureToBuffer({ texture: t.ldr }, { buffer: buf, bytesPerRow: bpr }, [w, h]);
      device.queue.submit([enc.finish()]);
      await buf.mapAsync(GPUMapMode.READ);
      const src = new Uint8Array(buf.getMappedRange());
      const out = new Uint8Array(w * h * 4);
      for (let y = 0; y < h; y++) out.set(src.subarray(y * bpr, y * bpr + w * 4), y * w * 4);
      buf.unmap();
      buf.destroy();
      return out;
    },
  };
  return r;
}

/** Render resolution relative to the canvas (software adapters need fewer pixels). */
export let renderScale = 0.5;
export function setRenderScale(s: number): void {
  renderScale = Math.min(1, Math.max(0.1, s));
}
