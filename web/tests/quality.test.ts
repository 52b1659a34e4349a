// The quality controller against simulated GPUs: it must reach a level that holds the frame
// rate quickly on a slow GPU, climb on a fast one, and not flicker at a boundary.
import { describe, expect, it } from 'vitest';
import { G, GLOBALS_FLOATS } from '../src/generated/globals';
import { LADDER, MEDIUM, QualityController, applyLevel, type Level } from '../src/quality';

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

  it('on a fast GPU climbs from medium to the finest level and stays there', () => {
    const c = new QualityController({ target: 60 });
    const trace = run(c, gpu(2), 30);
    expect(trace[trace.length - 1].index).toBe(0);
    const changes = trace.filter((p, i) => i > 0 && p.index !== trace[i - 1].index).length;
    expect(changes).toBe(MEDIUM);
  });

  it('does not flicker at a boundary: at most one change every few seconds', () => {
    // medium just misses 60 fps, low makes it with room but not enough to climb back.
    const c = new QualityController({ target: 60 });
    const trace = run(c, gpu(19), 60);
    const changes = trace.filter((p, i) => i > 0 && p.index !== trace[i - 1].index);
    expect(changes.length).toBeLessThanOrEqual(60 / 3);
    for (let i = 1; i < changes.length; i++) expect(changes[i].t - changes[i - 1].t).toBeGreaterThanOrEqual(c.opts.holdMs);
  });

  it('applies a level to the packed Globals: caps steps and bounces, floors the hit threshold, turns shading off', () => {
    const packed = new Float32Array(GLOBALS_FLOATS);
    packed[G.march + 0] = 300;
    packed[G.march + 1] = 0.5;
    packed[G.shading + 0] = 2;
    packed[G.shading + 1] = 1;
    packed[G.shading + 2] = 1;
    packed[G.cone + 1] = 1;
    const lowest = LADDER[LADDER.length - 1];
    applyLevel(packed, lowest);
    expect([packed[G.march], packed[G.march + 1], packed[G.shading], packed[G.shading + 1], packed[G.shading + 2], packed[G.cone + 1]]).toEqual([lowest.maxSteps, lowest.hitPx, 0, 0, 0, 0]);
    // The finest level leaves the scene's own look alone.
    const own = new Float32Array(GLOBALS_FLOATS);
    own[G.march] = 300;
    own[G.march + 1] = 0.5;
    own[G.shading + 1] = 1;
    own[G.cone + 1] = 1;
    const before = own.slice();
    applyLevel(own, LADDER[0]);
    expect(own).toEqual(before);
  });
});
