// The song clock is the <audio> element's playback position, never summed frame deltas.
// The frame to draw is the one for currentTime + output latency + the user's offset.

export class Player {
  readonly audio: HTMLAudioElement;
  song?: string;
  /** User offset in seconds (the latency slider; Bluetooth speakers need ~0.2 s). */
  offset = 0;
  private lastReport = 0;

  constructor(audio: HTMLAudioElement, private readonly report: (t: number) => void) {
    this.audio = audio;
  }

  private ctx?: AudioContext;

  /** Output latency of the audio path as the browser reports it (0 when it does not). The
   * context is only read for its latency figures; the <audio> element plays on its own. */
  outputLatency(): number {
    if (!this.ctx && typeof AudioContext !== 'undefined') this.ctx = new AudioContext();
    if (!this.ctx) return 0;
    return (this.ctx.baseLatency || 0) + (this.ctx.outputLatency || 0);
  }

  /** Song time whose frame should be on screen now. */
  displayTime(): number {
    return this.audio.currentTime + this.outputLatency() + this.offset;
  }

  load(song: string, url: string): void {
    this.song = song;
    this.audio.src = url;
    this.audio.load();
  }

  /** Called every animation frame: reports the audio clock to the server 4 times a second. */
  tick(now: number): void {
    if (!this.song || this.audio.paused) return;
    if (now - this.lastReport > 250) {
      this.lastReport = now;
      this.report(this.audio.currentTime);
    }
  }
}
