// The WebSocket client of /api/ws: reconnects, keeps the newest frames in a FrameBuffer,
// and reports the audio clock (`position`) so the server's frames follow playback.

import { FrameBuffer } from './framebuffer';
import type { LibraryMsg, LibraryStatus } from './library_types';
import { PROTOCOL_VERSION, type ClientMsg, type ParamFrame, type ParamsView, type ServerMsg } from './types';

/** A frame as drawn: the ParamFrame and the uniform block the server packed for it. */
export interface Drawable {
  time: number;
  index: number;
  frame: ParamFrame;
  globals: number[];
}

export interface NetEvents {
  onParams(p: ParamsView): void;
  onProgress(song: string, progress: number, status: string): void;
  onError(code: string, message: string): void;
  onStatus(connected: boolean): void;
  /** The library's counts changed (the server sends this at most twice a second). */
  onLibrary?(library: LibraryStatus): void;
}

export class FrameSocket {
  readonly frames = new FrameBuffer<Drawable>();
  private ws?: WebSocket;
  private pending: string[] = [];
  /** Receipt lag of the last frames in ms (server send stamp to arrival). */
  lagMs = 0;
  framesReceived = 0;
  /** Song id of the newest frame (`live` in microphone mode). */
  lastSong = '';
  live = false;

  constructor(private readonly url: string, private readonly ev: NetEvents) {
    this.connect();
  }

  private connect(): void {
    const ws = new WebSocket(this.url);
    ws.binaryType = 'arraybuffer';
    ws.onopen = () => {
      this.ev.onStatus(true);
      ws.send(JSON.stringify({ type: 'hello', v: PROTOCOL_VERSION, client: 'page' } satisfies ClientMsg));
      for (const m of this.pending) ws.send(m);
      this.pending = [];
    };
    ws.onclose = () => {
      this.ev.onStatus(false);
      setTimeout(() => this.connect(), 1000);
    };
    ws.onmessage = (e) => {
      if (typeof e.data !== 'string') return;
      // `library` is not in the generated ServerMsg yet (issue 18); see library_types.ts.
      const msg = JSON.parse(e.data) as ServerMsg | LibraryMsg;
      switch (msg.type) {
        case 'frame':
          this.framesReceived++;
          this.lastSong = msg.song;
          this.lagMs = Date.now() - msg.sent_at_ms;
          this.frames.push({ time: msg.frame.time, index: msg.frame.index, frame: msg.frame, globals: msg.globals });
          break;
        case 'params_changed':
          this.ev.onParams(msg.params);
          break;
        case 'analysis_progress':
          this.ev.onProgress(msg.song, msg.progress, msg.status);
          break;
        case 'error':
          this.ev.onError(msg.code, msg.message);
          break;
        case 'library':
          this.ev.onLibrary?.(msg.library);
          break;
      }
    };
    this.ws = ws;
  }

  send(msg: ClientMsg): void {
    const text = JSON.stringify(msg);
    if (this.ws && this.ws.readyState === WebSocket.OPEN) this.ws.send(text);
    else this.pending.push(text);
  }

  sendPcm(samples: Float32Array): void {
    if (this.ws && this.ws.readyState === WebSocket.OPEN) this.ws.send(samples.buffer.slice(samples.byteOffset, samples.byteOffset + samples.byteLength));
  }

  play(song: string, position: number): void {
    this.frames.clear();
    this.send({ type: 'play', song, position });
  }
}
