// The FPGA view's size: the largest of the sizes the model's registers offer that keeps
// the view at `minFps` frames a second. A frame's cycles grow with its pixels, so one size
// up costs about 4x: the view goes up only when the measured rate, divided by 4, still
// clears the target with `headroom` to spare, held for `upHold` ms; it goes down as soon as
// a `window` of frames falls below the target, and a size left that way is not tried again
// for `retryAfter` ms (a machine whose next size costs more than 4x would otherwise flicker).

export const FPGA_SIZES = ['160x120', '320x240', '640x480'] as const;
export type FpgaSize = (typeof FPGA_SIZES)[number];

export interface SizeOptions {
  minFps: number;
  /** Start at this index of FPGA_SIZES. */
  start: number;
  /** ms of frames each rate is measured over. */
  window: number;
  /** ms the rate must allow the next size up before the view moves up. */
  upHold: number;
  /** Margin over minFps the next size up must promise. */
  headroom: number;
  /** ms a size that had to be left for missing the target is not tried again. */
  retryAfter: number;
}

const DEFAULTS: SizeOptions = { minFps: 4, start: 1, window: 3000, upHold: 6000, headroom: 1.2, retryAfter: 60000 };

export class FpgaSizeController {
  readonly opts: SizeOptions;
  index: number;
  /** The rate measured over the last full window (frames a second), or null before one. */
  fps: number | null = null;
  private since: number | null = null;
  private frames = 0;
  private upSince: number | null = null;
  /** Size index left for missing the target, and until when it stays untried. */
  private failed: { index: number; until: number } | null = null;

  constructor(opts: Partial<SizeOptions> = {}) {
    this.opts = { ...DEFAULTS, ...opts };
    this.index = Math.min(FPGA_SIZES.length - 1, Math.max(0, this.opts.start));
  }

  get size(): FpgaSize {
    return FPGA_SIZES[this.index];
  }

  /** A frame arrived at `now` (ms). The first frame at a size starts its clock: a model
   * that had to start is not counted against the size. */
  frame(now: number): void {
    if (this.since === null) {
      this.since = now;
      this.frames = 0;
      return;
    }
    this.frames++;
  }

  /** Called every few hundred ms; true when the size changed (the view reconnects). */
  check(now: number): boolean {
    if (this.since === null) return false;
    const elapsed = now - this.since;
    if (elapsed < this.opts.window) return false;
    const fps = (this.frames * 1000) / elapsed;
    this.fps = fps;
    this.since = now;
    this.frames = 0;
    if (fps < this.opts.minFps && this.index > 0) {
      this.failed = { index: this.index, until: now + this.opts.retryAfter };
      return this.move(-1);
    }
    const upPromise = fps / 4;
    const blocked = this.failed !== null && this.failed.index === this.index + 1 && now < this.failed.until;
    if (!blocked && upPromise >= this.opts.minFps * this.opts.headroom && this.index < FPGA_SIZES.length - 1) {
      this.upSince ??= now;
      if (now - this.upSince >= this.opts.upHold) return this.move(1);
    } else {
      this.upSince = null;
    }
    return false;
  }

  private move(step: number): boolean {
    this.index += step;
    this.since = null;
    this.upSince = null;
    return true;
  }
}
