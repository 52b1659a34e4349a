// The quality controller against simulated GPUs: it must reach a level that holds the frame
// rate quickly on a slow GPU, climb on a fast one, and not flicker at a boundary.
import { describe, expect, it } from 'vitest';
import { G, GLOBALS_FLOATS } from '../src/generated/globals';
import { LADDER, QualityController, applyLevel, type Level } from '../src/quality';

/** A GPU whose frame costs `mediumMs` at the medium level, scaling with pixels and steps. */
const gpu = (mediumMs: number) => (l: Level) => {
  const pixels = (l.scale / 0.5) ** 2;
  const steps = Math.min(1, l.maxSteps / 200);
  const shading = (l.shadows ? 1 : 0.7) * (l.ao ? 1 : 0.85);
  return mediumMs * pixels * (0.3 + 0.7 * steps) * shading;
};

/** Runs the controller for `seconds` of simulated time; the level index after each frame. */
function run(c: QualityController, cost: (l: Level) => number, seconds: number, vsyncMs = 1000 / 60) {
  let now = 0;
  const trace: { t: number; index: number }[] = [];
  while (now < seconds * 1000) {
    const ms = cost(c.level);
    now += Math.max(ms, vsyncMs);
    c.frame(now, ms);
    trace.push({ t: now, index: c.index });
  }
  return trace;
}

describe('quality controller', () => {
  it('on a GPU that draws 1 frame a second at medium, holds >= 20 fps within 5 s', () => {
    const c = new QualityController({ target: 60 });
    const cost = gpu(1000);
    const trace = run(c, cost, 5);
    const at5 = trace[trace.length - 1];
    expect(1000 / cost(LADDER[at5.index])).toBeGreaterThanOrEqual(20);
  });

  it('on a fast GPU climbs from the coarsest level to the finest within 3 s and stays there', () => {
    const c = new QualityController({ target: 60 });
    expect(c.index).toBe(LADDER.length - 1);
    const trace = run(c, gpu(2), 30);
    expect(trace[trace.length - 1].index).toBe(0);
    expect(trace.find((p) => p.t >= 3000)!.index).toBe(0);
    const changes = trace.filter((p, i) => i > 0 && p.index !== trace[i - 1].index).length;
    expect(changes).toBeLessThanOrEqual(LADDER.length - 1);
  });

  // A software adapter as measured on SwiftShader at 960x540 (scripts/screenshots/page_rate.mjs):
  // compositing the page costs about 30 ms a frame whatever is drawn, and a pixel about 5 us
  // at the coarsest level.
  const software = (c: QualityController) => () => 30 + 960 * 540 * c.scale ** 2 * 0.005;

  it('on a software adapter trims the scale below the coarsest level to hold >= 20 fps within 5 s, not to the floor', () => {
    const c = new QualityController({ target: 60 });
    let now = 0;
    const fpsAt: number[] = [];
    while (now < 10_000) {
      const ms = software(c)();
      now += ms;
      c.frame(now, ms);
      if (now >= 5000) fpsAt.push(1000 / software(c)());
    }
    expect(Math.min(...fpsAt)).toBeGreaterThanOrEqual(20);
    expect(c.index).toBe(LADDER.length - 1);
    expect(c.scale).toBeLessThan(LADDER[LADDER.length - 1].scale);
    expect(c.scale).toBeGreaterThan(c.opts.minScale);
  });

  it('does not shrink the picture for a target the GPU cannot reach at any size', () => {
    // 30 ms to composite, pixels nearly free: 33 fps at the coarsest level, never 60.
    const c = new QualityController({ target: 60 });
    run(c, () => 30 + 960 * 540 * c.scale ** 2 * 0.00001, 20);
    expect(c.index).toBe(LADDER.length - 1);
    expect(c.trim).toBe(1);
  });

  it('frames held back while pipelines compile do not count as a slow GPU', () => {
    const c = new QualityController({ target: 60 });
    run(c, gpu(2), 10);
    expect(c.index).toBe(0);
    // a scene switch: 4 s of compiling, during which the page restarts the window each frame
    for (let t = 10_000; t < 14_000; t += 16) c.restart();
    c.frame(14_000, 2);
    c.frame(14_016, 2);
    expect(c.index).toBe(0);
  });

  it('does not flicker at a boundary: at most one change every few seconds', () => {
    // medium just misses 60 fps, low makes it with room but not enough to climb back.
    const c = new QualityController({ target: 60 });
    const trace = run(c, gpu(19), 60);
    const changes = trace.filter((p, i) => i > 0 && p.index !== trace[i - 1].index);
    expect(changes.length).toBeLessThanOrEqual(60 / 3);
    for (let i = 1; i < changes.length; i++) expect(changes[i].t - changes[i - 1].t).toBeGreaterThanOrEqual(c.opts.holdMs);
  });

  it('applies a level to the packed Globals: caps steps and bounces, floors the hit threshold, turns shading off, AA at the finest level only', () => {
    // The fields a level touches, as the server packs them with the default RenderOptions.
    const serverPacked = (): Float32Array => {
      const p = new Float32Array(GLOBALS_FLOATS);
      p.set([300, 0.5], G.march);
      p.set([2, 1, 1], G.shading);
      p[G.cone + 1] = 1;
      p.set([1, 1], G.relax + 1);
      p.set([48, 5, 1, 0.5], G.cost);
      p.set([1, 0.1, 0.1, 0], G.aa);
      p.set([1, 1], G.aa_range);
      return p;
    };
    const packed = serverPacked();
    const lowest = LADDER[LADDER.length - 1];
    applyLevel(packed, lowest);
    expect([packed[G.march], packed[G.march + 1], packed[G.shading], packed[G.shading + 1], packed[G.shading + 2], packed[G.cone + 1]]).toEqual([lowest.maxSteps, lowest.hitPx, 0, 0, 0, 0]);
    expect([packed[G.aa], packed[G.aa + 3], packed[G.aa_range], packed[G.aa_range + 1]]).toEqual([1, 0, 1, 1]);
    // The finest level leaves the scene's own look alone but for the savings that do not
    // show, and adds 2 samples where neighbours differ (no bounce off surfaces <= 0.1).
    const own = serverPacked();
    const expected = own.slice();
    applyLevel(own, LADDER[0]);
    expected.set([1.6, 1.6], G.relax + 1);
    expected.set([32, 3, 0, 1.5], G.cost);
    expected[G.aa] = 2;
    expected[G.aa + 3] = 1;
    expected[G.aa_range + 1] = 2; // both samples' ray in one dispatch: [1, 2)
    expected[G.reflect + 3] = 0.1;
    expect(own).toEqual(expected);
  });
});
