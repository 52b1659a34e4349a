// Frames arrive from the server a little ahead of playback; the page keeps the recent ones
// in song-time order and draws the one for `audio.currentTime + output latency + offset`.
// Pure logic (no DOM), unit-tested in tests/framebuffer.test.ts.

export interface FrameLike {
  time: number;
  index: number;
}

export class FrameBuffer<F extends FrameLike> {
  private frames: F[] = [];
  constructor(private readonly capacity = 240) {}

  /** Inserts a frame; a frame far behind the newest (a seek backwards) resets the buffer. */
  push(frame: F): void {
    const last = this.frames[this.frames.length - 1];
    if (last && frame.time < last.time - 1.0) this.frames = [];
    let i = this.frames.length;
    while (i > 0 && this.frames[i - 1].time > frame.time) i--;
    if (i > 0 && this.frames[i - 1].index === frame.index) this.frames[i - 1] = frame;
    else this.frames.splice(i, 0, frame);
    if (this.frames.length > this.capacity) this.frames.splice(0, this.frames.length - this.capacity);
  }

  /** The newest frame whose time is <= t, else the oldest one (or undefined when empty). */
  at(t: number): F | undefined {
    const f = this.frames;
    if (f.length === 0) return undefined;
    let lo = 0;
    let hi = f.length - 1;
    if (f[0].time > t) return f[0];
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (f[mid].time <= t) lo = mid;
      else hi = mid - 1;
    }
    return f[lo];
  }

  get length(): number {
    return this.frames.length;
  }

  clear(): void {
    this.frames = [];
  }
}
