// The page's WebGPU renderer. It composes every pass from shaders/manifest.json, the same
// list the Rust renderer (server/render/src/shaders.rs) reads, so both run identical WGSL:
// cone prepass -> march (HDR rgba16float) -> aa (adaptive supersampling) -> bloom down/up chain -> tone map (rgba8) ->
// copy to the canvas. The uniform block arrives packed by the server with every frame
// (`frame message .globals`, packed by render::uniforms::Globals); the page only fills in
// what depends on its canvas size, at the offsets generated from the Rust layout
// (./generated/globals.ts). Pipelines are built per scene on first use and cached.
// No binding slot, workgroup size or pass order is written here: the frame runs the
// manifest's passes in order, and `bindGroup` binds each from its declared bindings.

import manifestJson from '../../shaders/manifest.json';
import type { Catalog, ParamFrame } from './types';
import type { Gpu } from './gpu';
import { G, G_FLOATS, GLOBALS_FLOATS, GLOBALS_SIZE, type GlobalsField } from './generated/globals';
import { applyLevel, type Level as QualityLevel } from './quality';

const sources = import.meta.glob('../../shaders/**/*.wgsl', { query: '?raw', import: 'default', eager: true }) as Record<string, string>;

/** A level of a texture chain: absolute, relative to the repeat index i, or the last one. */
type Level = number | 'i' | 'i-1' | 'i+1' | 'last';
/** What a binding binds (shaders/manifest.json "note"). */
export interface ResourceRef { name: string; level?: Level; else?: ResourceRef }
interface Binding { binding: number; name: string; kind: string; resource: ResourceRef; format?: string }
interface Pass {
  name: string;
  per_scene: boolean;
  files: string[];
  entry: string;
  workgroup: [number, number, number];
  when?: { globals: string; component: number; equals?: number };
  repeat?: { over: string; from: number; order: 'ascending' | 'descending' };
  dispatch: { size_of: ResourceRef } | { given: string } | { indirect: ResourceRef };
  bindings: Binding[];
}
interface ResourceDef { type: string; size?: unknown; grid?: string; levels?: { of: string; minus: number } }
interface Manifest { scene_slot: string; stats_off: { file: string; with: string }; bloom_levels: number; resources: Record<string, ResourceDef>; passes: Pass[]; tools: Pass[] }

const manifest = manifestJson as unknown as Manifest;
if (manifest.resources.globals.size !== GLOBALS_SIZE) throw new Error('shaders/manifest.json globals size differs from the generated Globals layout');

/** Levels of the texture chain `name` (1 for any other resource), as declared. */
export function chainLevels(name: string): number {
  const r = manifest.resources[name];
  if (!r) throw new Error(`shaders/manifest.json has no resource '${name}'`);
  if (!r.levels) return 1;
  if (r.levels.of !== 'bloom_levels') throw new Error(`resource ${name}: levels of '${r.levels.of}'`);
  return manifest.bloom_levels - r.levels.minus;
}

/** The repeat indices of a pass in dispatch order ([undefined] for a pass that runs once). */
export function iterations(p: Pass): (number | undefined)[] {
  if (!p.repeat) return [undefined];
  const out: number[] = [];
  for (let i = p.repeat.from; i < chainLevels(p.repeat.over); i++) out.push(i);
  return p.repeat.order === 'descending' ? out.reverse() : out;
}

/** The level index `level` names in a chain of `count` levels at repeat index i, or undefined past its ends. */
export function resolveLevel(level: Level, i: number | undefined, count: number): number | undefined {
  let at: number | undefined;
  if (typeof level === 'number') at = level;
  else if (level === 'last') at = count - 1;
  else if (i === undefined) at = undefined;
  else at = level === 'i' ? i : level === 'i-1' ? i - 1 : i + 1;
  return at !== undefined && at >= 0 && at < count ? at : undefined;
}

/** What `r` names at repeat index i: the resource and, for a texture chain, the level (a
 *  level past the chain's end takes `r.else`). The Rust renderer binds by the same rule
 *  (server/render/src/shaders.rs `Manifest::resolve`). */
export function resolveRef(r: ResourceRef, i: number | undefined): { name: string; level?: number } {
  const def = manifest.resources[r.name];
  if (!def) throw new Error(`shaders/manifest.json has no resource '${r.name}'`);
  const chain = def.type === 'texture_chain';
  if (chain !== (r.level !== undefined)) throw new Error(`resource ${r.name}: ${chain ? 'a texture chain needs a level' : 'has no levels'}`);
  if (!chain) return { name: r.name };
  const k = resolveLevel(r.level!, i, chainLevels(r.name));
  if (k !== undefined) return { name: r.name, level: k };
  if (r.else) return resolveRef(r.else, i);
  throw new Error(`${r.name}: level ${r.level} at i = ${i} is past the chain's end`);
}

/** The manifest's frame passes (in frame order), then its tools. */
export const manifestPasses = (): readonly Pass[] => [...manifest.passes, ...manifest.tools];

function source(file: string): string {
  const text = sources[`../../shaders/${file}`];
  if (text === undefined) throw new Error(`shader file ${file} (named by the manifest) is missing`);
  return text;
}

/** The WGSL of one pass: its files in manifest order, the scene slot replaced. The page never
 * reads the evaluation counters, so by default it composes with the manifest's `stats_off`
 * file in their place (same image; on SwiftShader the counters' barrier and atomics cost a
 * third of a small frame). */
export function composeWgsl(p: Pass, sceneFile: string | undefined, stats = false): string {
  const file = (f: string) => (!stats && f === manifest.stats_off.file ? manifest.stats_off.with : f);
  return p.files.map((f) => (f === manifest.scene_slot ? source(sceneFile ?? '') : source(file(f)))).join('\n');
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
  hdrAa: GPUTexture;
  aaSum: GPUBuffer;
  aaList: GPUBuffer;
  aaArgs: GPUBuffer;
  down: GPUTexture[];
  up: GPUTexture[];
  ldr: GPUTexture;
}

export interface Renderer {
  /** Draws `frame` (with the server-packed `globals`) onto the canvas; false (and nothing
   * drawn) while the previous frame is still on the GPU. */
  draw(frame: ParamFrame, globals: number[]): boolean;
  /** Renders off-screen at w x h and returns the RGBA8 bytes (tests compare with headless). */
  capture(frame: ParamFrame, globals: number[], w: number, h: number): Promise<Uint8Array>;
  /** Frame time of the last draw in ms (CPU side submit to queue done). */
  lastGpuMs: number;
  /** Frames drawn to the canvas so far (finished on the GPU). */
  framesDone: number;
  /** True while the last `draw` waited for its scene's pipelines to compile (nothing drawn). */
  compiling: boolean;
  /** The quality ladder's level for the page's draws (none: the scene's own look). */
  level: QualityLevel | undefined;
  /** Called when a drawn frame has finished on the GPU: its GPU time and the time it finished. */
  onFrameDone: ((gpuMs: number, at: number) => void) | undefined;
}

const ceilDiv = (a: number, b: number) => Math.floor((a + b - 1) / b);
/** Component `c` of the Globals field `name` in a packed block. */
const component = (packed: Float32Array, name: string, c: number): number => {
  const f = name as GlobalsField;
  if (!(f in G) || c >= G_FLOATS[f]) throw new Error(`Globals has no ${name}[${c}] (shaders/manifest.json)`);
  return packed[G[f] + c];
};
type Bound = { buffer: GPUBuffer } | { textures: GPUTexture[] };
type Resolved = { buffer: GPUBuffer } | { texture: GPUTexture };
/** What the aa_list count and the aa pass's indirect dispatch start each frame from. */
const AA_LIST_EMPTY = new Uint32Array([0]);
const AA_ARGS_NONE = new Uint32Array([0, 1, 1, 0]);
const isBufferKind = (kind: string) => kind === 'uniform' || kind === 'storage_read' || kind === 'storage_read_write';

/** Workgroups to dispatch for `invocations` (x, y): ceil-divided by the pass's declared size. */
export function workgroups(p: Pass, invocations: [number, number]): [number, number, number] {
  return [ceilDiv(invocations[0], Math.max(1, p.workgroup[0])), ceilDiv(invocations[1], Math.max(1, p.workgroup[1])), 1];
}

export async function createRenderer(gpu: Gpu, canvas: HTMLCanvasElement, catalog: Catalog): Promise<Renderer> {
  const { device } = gpu;
  const cache = new Map<string, Built>();
  const globals = device.createBuffer({ size: GLOBALS_SIZE, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
  // Bound (the layouts declare it) but never written or read: the page composes its passes
  // without the counters (manifest stats_off), so it is not zeroed each frame either.
  const stats = device.createBuffer({ size: manifest.resources.stats.size as number, usage: GPUBufferUsage.STORAGE });
  const packed = new Float32Array(GLOBALS_FLOATS);

  // Pipelines are compiled asynchronously: on a software adapter a scene's passes take
  // seconds to compile, and a synchronous build held the first frame (and a scene switch)
  // that long. Until a frame's pipelines are ready, `draw` draws nothing (the canvas keeps
  // the previous scene's image) and reports `compiling`; `capture` waits for them.
  const pending = new Map<string, Promise<void>>();
  const failed = new Map<string, unknown>();
  /** The pipeline constants of lighting/lighting.wgsl for a level: a feature the level turns
   * off is compiled out (no level: the full module, as headless compiles it). */
  const variant = (level?: QualityLevel): Record<string, number> =>
    level ? { SHADOWS_ON: Number(level.shadows), AO_ON: Number(level.ao), REFLECTIONS_ON: Number(level.reflections > 0) } : { SHADOWS_ON: 1, AO_ON: 1, REFLECTIONS_ON: 1 };
  const lit = (p: Pass) => p.files.includes('lighting/lighting.wgsl');
  const keyOf = (p: Pass, scene: string | undefined, level?: QualityLevel): string =>
    (p.per_scene ? `${p.name}:${scene}` : p.name) + (lit(p) ? `:${Object.values(variant(level)).join('')}` : '');
  const compile = (p: Pass, scene?: string, level?: QualityLevel): Promise<void> => {
    const key = keyOf(p, scene, level);
    if (failed.has(key)) throw failed.get(key);
    if (cache.has(key)) return Promise.resolve();
    let job = pending.get(key);
    if (!job) {
      const file = scene ? (catalog.scenes.find((s) => s.name === scene)?.file as string | undefined) : undefined;
      if (p.per_scene && !file) throw new Error(`scene '${scene}' is not in the catalog`);
      const module = device.createShaderModule({ label: key, code: composeWgsl(p, file) });
      const layout = device.createBindGroupLayout({ label: key, entries: p.bindings.map(layoutEntry) });
      const constants = lit(p) ? variant(level) : undefined;
      job = device
        .createComputePipelineAsync({ label: key, layout: device.createPipelineLayout({ bindGroupLayouts: [layout] }), compute: { module, entryPoint: p.entry, ...(constants ? { constants } : {}) } })
        .then(
          (pipeline) => void cache.set(key, { pipeline, layout }),
          (e: unknown) => void failed.set(key, e),
        )
        .finally(() => pending.delete(key));
      pending.set(key, job);
    }
    return job;
  };
  /** Starts compiling every pass of `scene` at full quality; resolves when all are ready (throws a failed build's error). */
  const prepare = async (scene: string): Promise<void> => {
    await Promise.all(manifest.passes.map((p) => compile(p, scene)));
    for (const p of manifest.passes) compile(p, scene); // rethrows a failure
  };
  /** Whether the passes this frame runs are compiled for `level` (starting those that are
   * not). A pass its `when` turns off (the cone at the coarse levels) is compiled when it is
   * first used. */
  const ready = (scene: string, runs: (p: Pass) => boolean, level?: QualityLevel): boolean => {
    let all = true;
    for (const p of manifest.passes) {
      if (!runs(p)) continue;
      void compile(p, scene, level);
      all &&= cache.has(keyOf(p, scene, level));
    }
    return all;
  };
  const build = (p: Pass, scene: string, level?: QualityLevel): Built => {
    const b = cache.get(keyOf(p, scene, level));
    if (!b) throw new Error(`pipeline ${p.name} used before it was compiled`);
    return b;
  };

  const tex = (w: number, h: number, format: GPUTextureFormat, extra = 0) =>
    device.createTexture({ size: [Math.max(1, w), Math.max(1, h)], format, usage: GPUTextureUsage.STORAGE_BINDING | GPUTextureUsage.TEXTURE_BINDING | extra });

  let targets: Targets | undefined;
  const ensureTargets = (width: number, height: number): Targets => {
    if (targets && targets.width === width && targets.height === height) return targets;
    if (targets) [targets.hdr, targets.hdrAa, targets.ldr, ...targets.down, ...targets.up, targets.cone, targets.aaSum, targets.aaList, targets.aaArgs].forEach((t) => t.destroy());
    const down: GPUTexture[] = [];
    let w = ceilDiv(width, 2);
    let h = ceilDiv(height, 2);
    for (let i = 0; i < chainLevels('bloom_down'); i++) {
      down.push(tex(w, h, 'rgba16float'));
      w = Math.max(1, ceilDiv(w, 2));
      h = Math.max(1, ceilDiv(h, 2));
    }
    const up = down.slice(0, chainLevels('bloom_up')).map((d) => tex(d.width, d.height, 'rgba16float'));
    targets = {
      width,
      height,
      // Sized for the smallest tile (1 px), so any Globals.cone.x fits.
      cone: device.createBuffer({ size: 4 * width * height, usage: GPUBufferUsage.STORAGE }),
      hdr: tex(width, height, 'rgba16float'),
      hdrAa: tex(width, height, 'rgba16float'),
      // The aa pass's running sums between its dispatches (manifest aa_sum): bound because the
      // aa module declares it; the page's levels trace a pixel's samples in one dispatch, so
      // the shader never reads or writes it here.
      aaSum: device.createBuffer({ size: 16 * width * height, usage: GPUBufferUsage.STORAGE }),
      // The pixels aa_flag lists and the aa pass's indirect dispatch over them (manifest
      // aa_list, aa_args), reset before each frame in encodePasses.
      aaList: device.createBuffer({ size: 4 * (1 + width * height), usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST }),
      aaArgs: device.createBuffer({ size: 16, usage: GPUBufferUsage.STORAGE | GPUBufferUsage.INDIRECT | GPUBufferUsage.COPY_DST }),
      down,
      up,
      ldr: tex(width, height, 'rgba8unorm', GPUTextureUsage.COPY_SRC),
    };
    return targets;
  };

  /** The resources by manifest name. */
  const table = (t: Targets): Record<string, Bound> => ({
    globals: { buffer: globals },
    stats: { buffer: stats },
    cone: { buffer: t.cone },
    hdr: { textures: [t.hdr] },
    hdr_aa: { textures: [t.hdrAa] },
    aa_sum: { buffer: t.aaSum },
    aa_list: { buffer: t.aaList },
    aa_args: { buffer: t.aaArgs },
    bloom_down: { textures: t.down },
    bloom_up: { textures: t.up },
    ldr: { textures: [t.ldr] },
  });

  /** The resource `r` names at repeat index i (`resolveRef`), from the table. */
  const resolve = (res: Record<string, Bound>, r: ResourceRef, i: number | undefined): Resolved => {
    const { name, level } = resolveRef(r, i);
    const b = res[name];
    if (b && 'buffer' in b && level === undefined) return b;
    if (b && 'textures' in b) {
      const tex = b.textures[level ?? 0];
      if (tex && (level !== undefined || b.textures.length === 1)) return { texture: tex };
    }
    throw new Error(`no resource '${name}' (level ${level}) to bind`);
  };

  /** The one place a bind group is made: each declared binding gets the resource it names. */
  const bindGroup = (p: Pass, layout: GPUBindGroupLayout, res: Record<string, Bound>, i: number | undefined): GPUBindGroup =>
    device.createBindGroup({
      label: p.name,
      layout,
      entries: p.bindings.map((b) => {
        const r = resolve(res, b.resource, i);
        if (isBufferKind(b.kind) !== ('buffer' in r)) throw new Error(`${p.name}: binding ${b.binding} (${b.kind}) names ${b.resource.name} of the wrong type`);
        return { binding: b.binding, resource: 'buffer' in r ? { buffer: r.buffer } : r.texture.createView() };
      }),
    });

  /** Invocations of one dispatch of `p` (x, y): the declared resource's 2D size. */
  const invocations = (p: Pass, res: Record<string, Bound>, i: number | undefined, t: Targets): [number, number] => {
    if (!('size_of' in p.dispatch)) throw new Error(`frame pass ${p.name} has a caller-given dispatch`);
    const r = resolve(res, p.dispatch.size_of, i);
    if ('texture' in r) return [r.texture.width, r.texture.height];
    if (manifest.resources[p.dispatch.size_of.name]?.grid !== 'tiles') throw new Error(`buffer ${p.dispatch.size_of.name} has no 2D size`);
    const tile = Math.max(1, packed[G.cone]); // Globals.cone.x, the tile size
    return [ceilDiv(t.width, tile), ceilDiv(t.height, tile)];
  };

  /** The Globals of a frame, packed: the server's, with the quality ladder's level applied
   * (the page's own draws; a capture is the full quality the headless renderer draws, so the
   * two stay comparable). The canvas size is set by `encodePasses`. */
  const pack = (g: number[], level?: QualityLevel): void => {
    packed.set(g.slice(0, GLOBALS_FLOATS));
    if (level) applyLevel(packed, level);
  };
  /** Whether pass `p` runs for the packed Globals (its `when`). */
  const runs = (p: Pass): boolean => !p.when || component(packed, p.when.globals, p.when.component) === (p.when.equals ?? 1);

  const encodePasses = (frame: ParamFrame, t: Targets, level?: QualityLevel): GPUCommandEncoder => {
    // Only the canvas size is the page's own: resolution and the pixel angle (docs/render.md).
    packed[G.resolution + 0] = t.width;
    packed[G.resolution + 1] = t.height;
    packed[G.resolution + 2] = 1 / t.width;
    packed[G.resolution + 3] = 1 / t.height;
    // cam_up.w = 2 tan(fov/2) / height; cam_eye.w = tan(fov/2)
    packed[G.cam_up + 3] = (2 * packed[G.cam_eye + 3]) / t.height;
    device.queue.writeBuffer(globals, 0, packed);
    // aa_flag appends to an empty list and raises the aa pass's workgroup count from 0.
    device.queue.writeBuffer(t.aaList, 0, AA_LIST_EMPTY);
    device.queue.writeBuffer(t.aaArgs, 0, AA_ARGS_NONE);
    const enc = device.createCommandEncoder();
    const cp = enc.beginComputePass();
    const res = table(t);
    for (const p of manifest.passes) {
      if (!runs(p)) continue;
      const b = build(p, frame.scene, level);
      cp.setPipeline(b.pipeline);
      for (const i of iterations(p)) {
        cp.setBindGroup(0, bindGroup(p, b.layout, res, i));
        if ('indirect' in p.dispatch) {
          const r = resolve(res, p.dispatch.indirect, i);
          if (!('buffer' in r)) throw new Error(`${p.name}: indirect dispatch from a texture`);
          cp.dispatchWorkgroupsIndirect(r.buffer, 0);
        } else {
          cp.dispatchWorkgroups(...workgroups(p, invocations(p, res, i, t)));
        }
      }
    }
    cp.end();
    return enc;
  };

  let inFlight = false;
  const r: Renderer = {
    lastGpuMs: 0,
    framesDone: 0,
    compiling: false,
    level: undefined,
    onFrameDone: undefined,
    draw(frame, g) {
      // One frame on the GPU at a time: a slow GPU draws fewer frames instead of queueing
      // them (a queue of frames is what froze the page: input waited behind it).
      if (inFlight) return false;
      pack(g, r.level);
      r.compiling = !ready(frame.scene, runs, r.level);
      if (r.compiling) return false;
      const dpr = Math.min(window.devicePixelRatio || 1, 2);
      const w = Math.max(1, Math.floor(canvas.clientWidth * dpr * renderScale));
      const h = Math.max(1, Math.floor(canvas.clientHeight * dpr * renderScale));
      if (canvas.width !== w || canvas.height !== h) {
        canvas.width = w;
        canvas.height = h;
      }
      const t = ensureTargets(w, h);
      const enc = encodePasses(frame, t, r.level);
      enc.copyTextureToTexture({ texture: t.ldr }, { texture: gpu.context.getCurrentTexture() }, [w, h]);
      const t0 = performance.now();
      device.queue.submit([enc.finish()]);
      inFlight = true;
      void device.queue.onSubmittedWorkDone().then(() => {
        const done = performance.now();
        inFlight = false;
        r.lastGpuMs = done - t0;
        r.framesDone++;
        r.onFrameDone?.(r.lastGpuMs, done);
      });
      return true;
    },
    async capture(frame, g, w, h) {
      await prepare(frame.scene);
      const t = ensureTargets(w, h);
      pack(g);
      const enc = encodePasses(frame, t);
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
  renderScale = Math.min(1, Math.max(0.05, s));
}
