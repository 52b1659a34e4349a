// The FPGA model's frames from /api/fpga/ws, drawn beside the WebGPU view.
// Messages (server/api/src/fpga_ws.rs, docs/fpga.md): binary frames — "RBF1", width u16 LE,
// height u16 LE, frame index u64 LE, then width x height x 3 RGB bytes — and JSON
// `stats` / `error` messages.

import { api } from './api';
import { FPGA_SIZES, FpgaSizeController, type FpgaSize } from './fpga_size';

// The FPGA scene table: rtl/scenes/scenes.json (its "fields" say what each field means),
// served by GET /api/fpga/scenes. The page fetches it once at start.
export interface FpgaSceneRow {
  name: string;
  id: number;
  aliases: string[];
  webgpu_scene: string | null;
  same_geometry: boolean;
  levels: number | null;
  rtl_latency: string;
  description: string;
}
export interface FpgaSceneTable {
  default_scene: string;
  scenes: FpgaSceneRow[];
}

// Fetches the table; a failure is an Error that says which request failed and why.
export async function loadFpgaScenes(): Promise<FpgaSceneTable> {
  let t: FpgaSceneTable;
  try {
    t = (await api.fpgaScenes()) as FpgaSceneTable;
  } catch (e) {
    throw new Error(`cannot load the FPGA scene table (GET /api/fpga/scenes): ${e instanceof Error ? e.message : e}`);
  }
  if (!Array.isArray(t?.scenes) || typeof t.default_scene !== 'string' || !t.scenes.every((s) => typeof s?.name === 'string')) {
    throw new Error('GET /api/fpga/scenes did not answer with the FPGA scene table (rtl/scenes/scenes.json)');
  }
  return t;
}

// The FPGA scene the view shows beside WebGPU scene `scene`: the row whose webgpu_scene it
// is, else the table's default_scene (the box, the source design's own scene) rather than
// an error.
export function fpgaSceneFor(table: FpgaSceneTable, scene: string | undefined): string {
  return table.scenes.find((s) => scene !== undefined && s.webgpu_scene === scene)?.name ?? table.default_scene;
}

/** What the view shows beside its image, also read by the browser test. */
export interface FpgaViewState {
  size: FpgaSize;
  /** Frames a second over the last window. */
  fps: number | null;
  /** Median of the last frames' (WebGPU song time at drawing - the frame's song time), s. */
  lag: number | null;
  framesDrawn: number;
}

export interface FpgaViewOptions {
  /** The song time the WebGPU view shows now (s): frames are drawn when it reaches theirs. */
  songTime: () => number;
  /** A fixed size (`?fpga_size=`); otherwise the controller picks it. */
  size?: string | null;
}

interface Stats {
  type: 'stats';
  seq: number;
  time: number;
  width: number;
  height: number;
  cycles: number;
  mean_iterations: number;
  board: number;
  boards: number;
  latency_ms: number;
}

export function startFpgaView(scene: string, canvas: HTMLCanvasElement, text: HTMLElement, opts: FpgaViewOptions): { stop: () => void; state: FpgaViewState } {
  const sizes = new FpgaSizeController();
  const pinned = FPGA_SIZES.indexOf(opts.size as FpgaSize);
  if (pinned >= 0) sizes.index = pinned;
  const state: FpgaViewState = { size: sizes.size, fps: null, lag: null, framesDrawn: 0 };
  const lags: number[] = [];
  let ws: WebSocket | undefined;
  let stopped = false;
  let retry: ReturnType<typeof setTimeout> | undefined;
  // The binary frame comes first, its stats (with the song time it shows) right after.
  let pixels: ArrayBuffer | undefined;
  let shownSeq = -1;
  let last: Stats | undefined;

  const show = () => {
    if (!last) return;
    const fps = state.fps === null ? '…' : state.fps.toFixed(1);
    const lag = state.lag === null ? '…' : state.lag.toFixed(2);
    text.textContent = `FPGA ${scene} · ${last.width}x${last.height} · ${fps} fps · lag ${lag} s · board ${last.board + 1}/${last.boards} · ${Number(last.cycles).toLocaleString()} cycles · ${Number(last.mean_iterations).toFixed(1)} iterations/px`;
  };

  const draw = (buf: ArrayBuffer, st: Stats) => {
    // frames arrive in order, but a timer set for a later song time may fire after a newer one
    if (stopped || st.seq <= shownSeq) return;
    shownSeq = st.seq;
    const head = new DataView(buf, 0, 16);
    const w = head.getUint16(4, true);
    const h = head.getUint16(6, true);
    const rgb = new Uint8Array(buf, 16);
    if (w * h * 3 > rgb.length) return;
    if (canvas.width !== w || canvas.height !== h) {
      canvas.width = w;
      canvas.height = h;
    }
    const g = canvas.getContext('2d');
    if (!g) return;
    const img = g.createImageData(w, h);
    for (let i = 0, j = 0; i < w * h; i++, j += 3) {
      img.data[i * 4] = rgb[j];
      img.data[i * 4 + 1] = rgb[j + 1];
      img.data[i * 4 + 2] = rgb[j + 2];
      img.data[i * 4 + 3] = 255;
    }
    g.putImageData(img, 0, 0);
    state.framesDrawn++;
    lags.push(opts.songTime() - st.time);
    if (lags.length > 10) lags.shift();
    state.lag = [...lags].sort((a, b) => a - b)[lags.length >> 1];
    last = st;
    show();
  };

  const connect = () => {
    if (stopped) return;
    state.size = sizes.size;
    const url = `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/api/fpga/ws?scene=${encodeURIComponent(scene)}&size=${sizes.size}`;
    const sock = new WebSocket(url);
    ws = sock;
    sock.binaryType = 'arraybuffer';
    sock.onmessage = (e) => {
      if (stopped || sock !== ws) return;
      if (typeof e.data !== 'string') {
        const buf = e.data as ArrayBuffer;
        const magic = buf.byteLength >= 16 ? String.fromCharCode(...new Uint8Array(buf, 0, 4)) : '';
        pixels = magic === 'RBF1' ? buf : undefined;
        return;
      }
      const m = JSON.parse(e.data);
      if (m.type === 'error') {
        text.textContent = `FPGA model: ${m.message}`;
        if (m.code === 'busy') {
          // the server closes a socket over its process cap and says when to come back
          clearTimeout(retry);
          retry = setTimeout(connect, (Number(m.retry_after_s) || 5) * 1000);
        }
        return;
      }
      if (m.type !== 'stats' || !pixels) return;
      const buf = pixels;
      pixels = undefined;
      sizes.frame(performance.now());
      // Rendered for the song time it will arrive at: draw it when the WebGPU view gets there.
      const wait = m.time - opts.songTime();
      if (wait > 0.01) setTimeout(() => draw(buf, m), Math.min(wait, 1) * 1000);
      else draw(buf, m);
    };
    sock.onclose = () => {
      if (!stopped && sock === ws && !retry) text.textContent += ' (closed)';
    };
    sock.onopen = () => {
      retry = undefined;
    };
  };

  // The size follows the measured rate (unless pinned): a change reconnects at the new size.
  const every = setInterval(() => {
    const changed = sizes.check(performance.now());
    state.fps = sizes.fps;
    show();
    if (changed && pinned < 0) {
      ws?.close();
      shownSeq = -1;
      lags.length = 0;
      connect();
    } else if (changed) {
      sizes.index = pinned;
    }
  }, 500);
  connect();
  return {
    state,
    stop: () => {
      stopped = true;
      clearInterval(every);
      clearTimeout(retry);
      ws?.close();
    },
  };
}
