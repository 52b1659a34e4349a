// The FPGA view's size controller (web/src/fpga_size.ts) against simulated boards whose
// frame time grows with the pixels, as the model's cycles do.
import { describe, expect, it } from 'vitest';
import { FPGA_SIZES, FpgaSizeController } from '../src/fpga_size';

/** A view whose boards deliver `fpsAt(size index)` frames a second; `run(ms)` advances it. */
function sim(c: FpgaSizeController, fpsAt: (i: number) => number) {
  let t = 0;
  let nextFrame = 0;
  let nextCheck = 0;
  return (ms: number): number => {
    const end = t + ms;
    for (; t < end; t += 5) {
      if (t >= nextFrame) {
        c.frame(t);
        nextFrame = t + 1000 / fpsAt(c.index);
      }
      if (t >= nextCheck) {
        if (c.check(t)) nextFrame = t; // reconnected: the next frame comes at the new size's pace
        nextCheck = t + 500;
      }
    }
    return t;
  };
}

// a machine whose 320x240 box frames come at `fps320`: each size up costs 4x
const machine = (fps320: number) => (i: number) => fps320 * 4 ** (1 - i);

describe('FpgaSizeController', () => {
  it('keeps 320x240 where it holds 4 fps and the next size would not', () => {
    const c = new FpgaSizeController();
    sim(c, machine(6))(30000);
    expect(c.size).toBe('320x240');
    expect(c.fps).toBeGreaterThan(5);
  });

  it('drops to 160x120 when 320x240 falls below 4 fps, within one window and a bit, and stays', () => {
    const c = new FpgaSizeController();
    const run = sim(c, machine(2.5));
    let changedAt: number | null = null;
    for (let t = 0; t < 20000 && changedAt === null; ) {
      const before = c.index;
      t = run(500);
      if (c.index !== before) changedAt = t;
    }
    expect(c.size).toBe('160x120');
    expect(changedAt).toBeLessThanOrEqual(4500);
    run(30000);
    expect(c.size).toBe('160x120');
  });

  it('climbs to 640x480 on a machine fast enough for it, and stays there', () => {
    const c = new FpgaSizeController();
    sim(c, machine(25))(60000);
    expect(c.size).toBe('640x480');
  });

  it('does not flicker between two sizes when the larger one misses the target', () => {
    const c = new FpgaSizeController({ start: 0 });
    const seen = new Set<number>();
    const run = sim(c, machine(3.9));
    for (let i = 0; i < 120; i++) {
      run(500);
      seen.add(c.index);
    }
    // 160x120 at 15.6 fps promises 3.9 at 320x240: below 4 x 1.2, so it never tries
    expect([...seen]).toEqual([0]);
  });

  it('tries a size that missed the target at most once a minute', () => {
    // 160x120 at 20 fps promises 5 at 320x240, but 320x240 really gives 3.5 (worse than 4x)
    const c = new FpgaSizeController({ start: 0 });
    const run = sim(c, (i) => [20, 3.5, 0.9][i]);
    let moves = 0;
    for (let i = 0; i < 240; i++) {
      const before = c.index;
      run(500);
      if (c.index !== before) moves++;
    }
    // 120 s: up once, down, (blocked for 60 s), up again, down: 4 moves; without the block ~14
    expect(moves).toBeLessThanOrEqual(4);
    expect(moves).toBeGreaterThanOrEqual(2);
  });

  it('offers exactly the sizes the registers allow', () => {
    expect(FPGA_SIZES).toEqual(['160x120', '320x240', '640x480']);
  });
});
