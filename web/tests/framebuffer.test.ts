import { describe, expect, it } from 'vitest';
import { FrameBuffer } from '../src/framebuffer';

const f = (index: number) => ({ index, time: index / 60 });

describe('FrameBuffer', () => {
  it('returns the newest frame not after the requested time', () => {
    const b = new FrameBuffer();
    for (let i = 0; i < 10; i++) b.push(f(i));
    expect(b.at(5 / 60 + 0.001)?.index).toBe(5);
    expect(b.at(100)?.index).toBe(9);
    expect(b.at(-1)?.index).toBe(0);
  });
  it('keeps order when frames arrive out of order and replaces duplicates', () => {
    const b = new FrameBuffer();
    [3, 1, 2, 2, 4].forEach((i) => b.push(f(i)));
    expect(b.length).toBe(4);
    expect(b.at(2.5 / 60)?.index).toBe(2);
  });
  it('resets on a seek backwards and stays bounded', () => {
    const b = new FrameBuffer(50);
    for (let i = 600; i < 700; i++) b.push(f(i));
    expect(b.length).toBe(50);
    b.push(f(10));
    expect(b.length).toBe(1);
    expect(b.at(0)?.index).toBe(10);
  });
});
