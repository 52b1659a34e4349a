// The quality ladder and its controller: the page picks the level (render scale, march step
// cap and hit threshold, shading features) that holds a target frame rate on the GPU it
// has, so a weak GPU (SwiftShader, an old integrated chip) gets a coarse picture that moves
// instead of a fine one that freezes the page. Pure logic: the renderer applies a level to
// the Globals it uploads, main.ts feeds the controller each finished frame's times.

import { G } from './generated/globals';

export interface Level {
  name: string;
  /** Render resolution relative to the canvas. */
  scale: number;
  /** Cap on the march's step count (the scene's own cap when lower). */
  maxSteps: number;
  /** Floor on the hit threshold, pixel footprints (coarser levels stop earlier). */
  hitPx: number;
  /** Cap on reflection bounces. */
  reflections: number;
  shadows: boolean;
  ao: boolean;
  /** The cone prepass (at a few thousand pixels its dispatch costs more than it saves). */
  cone: boolean;
  /** Samples in pixels whose neighbours differ (adaptive supersampling, the aa pass; 1 = off). */
  aa: number;
}

/** From finest to coarsest; `medium` is the page's old fixed setting (scale 0.5, the scene's own look). */
export const LADDER: readonly Level[] = [
  { name: 'ultra', scale: 1.0, maxSteps: 1e9, hitPx: 0, reflections: 8, shadows: true, ao: true, cone: true, aa: 2 },
  { name: 'high', scale: 0.75, maxSteps: 1e9, hitPx: 0, reflections: 8, shadows: true, ao: true, cone: true, aa: 1 },
  { name: 'medium', scale: 0.5, maxSteps: 1e9, hitPx: 0, reflections: 8, shadows: true, ao: true, cone: true, aa: 1 },
  { name: 'low', scale: 0.4, maxSteps: 128, hitPx: 1, reflections: 1, shadows: true, ao: false, cone: true, aa: 1 },
  { name: 'lower', scale: 0.3, maxSteps: 96, hitPx: 1.5, reflections: 0, shadows: false, ao: false, cone: true, aa: 1 },
  { name: 'minimal', scale: 0.2, maxSteps: 64, hitPx: 2, reflections: 0, shadows: false, ao: false, cone: false, aa: 1 },
  { name: 'lowest', scale: 0.12, maxSteps: 48, hitPx: 3, reflections: 0, shadows: false, ao: false, cone: false, aa: 1 },
];

export const MEDIUM = LADDER.findIndex((l) => l.name === 'medium');

/** Writes `level` over the Globals the server packed (march, shading, cost and AA fields). */
export function applyLevel(packed: Float32Array, level: Level): void {
  packed[G.march + 0] = Math.min(packed[G.march + 0], level.maxSteps);
  packed[G.march + 1] = Math.max(packed[G.march + 1], level.hitPx);
  packed[G.shading + 0] = Math.min(packed[G.shading + 0], level.reflections);
  if (!level.shadows) packed[G.shading + 1] = 0;
  if (!level.ao) packed[G.shading + 2] = 0;
  if (!level.cone) packed[G.cone + 1] = 0;
  // Every level takes the headless `aa` level's savings that do not show (docs/render.md,
  // "Quality switches": mean FLIP within a few % each): shadow and cone rays over-relaxed by
  // 1.6, at most 32 shadow steps of up to 1.5, 3 AO taps and none at reflection hits.
  packed[G.relax + 1] = Math.max(packed[G.relax + 1], 1.6);
  packed[G.relax + 2] = Math.max(packed[G.relax + 2], 1.6);
  packed[G.cost + 0] = Math.min(packed[G.cost + 0], 32);
  packed[G.cost + 1] = Math.min(packed[G.cost + 1], 3);
  packed[G.cost + 2] = 0;
  packed[G.cost + 3] = Math.max(packed[G.cost + 3], 1.5);
  // AA is the ladder's: on at the finest level only (the headless `aa` level costs 1.0-1.6x
  // a frame on lavapipe, docs/render.md), its extra samples tracing no bounce off surfaces
  // reflecting <= 0.1 (the headless `aa` level's saving).
  packed[G.aa + 0] = Math.max(level.aa, 1);
  packed[G.aa + 3] = level.aa > 1 ? 1 : 0;
  // Every extra sample in one dispatch: the ladder's few never outrun a loop budget
  // (RenderOptions::aa_chunk splits more on the headless side).
  packed[G.aa_range + 0] = 1;
  packed[G.aa_range + 1] = Math.max(level.aa, 1);
  if (level.aa > 1) packed[G.reflect + 3] = Math.max(packed[G.reflect + 3], 0.1);
}

export interface ControllerOptions {
  /** Frames per second to hold. */
  target: number;
  /** Level index to start at. */
  start: number;
  /** After a change, measure this long before the next (ms): hysteresis against flicker. */
  holdMs: number;
  /** Step up only after the GPU took under this share of the frame budget for `upAfterMs`. */
  upShare: number;
  upAfterMs: number;
  /** Below the coarsest level the render scale shrinks further, but only to hold this rate
   * (a target the GPU cannot reach, e.g. 60 fps where compositing the page alone takes
   * 30 ms, must not shrink the picture to nothing). */
  minFps: number;
  /** The smallest render scale that trimming reaches: 0.07 of a 960x540 canvas is 67x37
   * pixels, where the menger is still a corridor; at 0.05 it was a blur. */
  minScale: number;
}

/** Starts at the coarsest level: a weak GPU's first frame at `medium` took 8.5 s on SwiftShader
 * (the page froze that long); a fast GPU climbs from there in a few hold periods. */
export const DEFAULTS: ControllerOptions = { target: 60, start: LADDER.length - 1, holdMs: 700, upShare: 0.45, upAfterMs: 3000, minFps: 20, minScale: 0.07 };

/**
 * Picks the level and the render scale from measured frames.
 * - Down: when the frame rate over the last hold period is under 85% of the target, by as
 *   many levels as the shortfall needs (each level is about 1.5-2x cheaper), so a page at
 *   1 fps reaches its level in seconds, not minutes.
 * - Below the coarsest level: the render scale is trimmed (pixels in proportion to the
 *   shortfall) while the rate is under `minFps`, and grown back above 1.5x `minFps`.
 * - Up: at first (until the first step down) by as many levels as the GPU's spare time
 *   predicts, each hold period; after that one level after the GPU stayed well inside the
 *   budget for `upAfterMs`. A trimmed scale is restored before any level is climbed.
 */
export class QualityController {
  readonly opts: ControllerOptions;
  index: number;
  /** Render scale relative to the level's own (1 unless trimmed below the coarsest level). */
  trim = 1;
  private since: number | null = null;
  private frames = 0;
  private gpuMax = 0;
  private fastSince: number | null = null;
  private probing = true;

  constructor(opts: Partial<ControllerOptions> = {}) {
    this.opts = { ...DEFAULTS, ...opts };
    this.index = Math.min(LADDER.length - 1, Math.max(0, this.opts.start));
  }

  get level(): Level {
    return LADDER[this.index];
  }

  /** The render scale to draw at: the level's, trimmed. */
  get scale(): number {
    return this.level.scale * this.trim;
  }

  /** Forget the current measurement window (frames held back while pipelines compiled are
   * not the GPU being slow). */
  restart(): void {
    this.since = null;
    this.fastSince = null;
  }

  /** A frame finished at `now` (ms) after `gpuMs` of GPU work; true when the level or scale changed. */
  frame(now: number, gpuMs: number): boolean {
    if (this.since === null) {
      this.since = now;
      this.frames = 0;
      this.gpuMax = 0;
      return false;
    }
    this.frames++;
    this.gpuMax = Math.max(this.gpuMax, gpuMs);
    const elapsed = now - this.since;
    const budget = 1000 / this.opts.target;
    const o = this.opts;
    // Fast frames: count how long the GPU has had room to spare.
    if (gpuMs < o.upShare * budget) this.fastSince ??= now;
    else this.fastSince = null;
    if (elapsed < o.holdMs) return false;
    const fps = (this.frames * 1000) / elapsed;
    const last = LADDER.length - 1;
    let next = this.index;
    let trim = this.trim;
    const roomy = this.gpuMax < o.upShare * budget;
    if (fps < 0.85 * o.target && this.index < last) {
      // Each level costs roughly half the one above (the scale's pixels, fewer steps).
      const steps = Math.max(1, Math.round(Math.log2(o.target / Math.max(fps, 0.1)) / 1.2));
      next = Math.min(last, this.index + steps);
      this.probing = false;
    } else if (this.index === last && fps < o.minFps && this.scale > o.minScale) {
      // Pixels in proportion to the shortfall, at most halved per period.
      trim = Math.max(o.minScale / this.level.scale, trim * Math.max(0.7, Math.min(0.95, Math.sqrt(fps / o.minFps))));
      this.probing = false;
    } else if (trim < 1 && (fps > 1.5 * o.minFps || roomy)) {
      trim = Math.min(1, trim * 1.15);
    } else if (this.probing && roomy && this.index > 0) {
      // The GPU's spare time predicts how many levels up still fit (each ~2x dearer).
      const steps = Math.max(1, Math.floor(Math.log2((o.upShare * budget) / Math.max(this.gpuMax, 0.05)) / 1.2));
      next = Math.max(0, this.index - steps);
    } else if (this.fastSince !== null && now - this.fastSince >= o.upAfterMs && roomy) {
      next = Math.max(0, this.index - 1);
      this.fastSince = null;
    }
    this.since = now;
    this.frames = 0;
    this.gpuMax = 0;
    if (next === this.index && trim === this.trim) return false;
    if (next !== this.index) trim = 1;
    this.index = next;
    this.trim = trim;
    return true;
  }
}
