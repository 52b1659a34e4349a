// The FPGA model's frames from /api/fpga/ws, drawn beside the WebGPU view.
// Messages (server/api/src/fpga_ws.rs, docs/fpga.md): binary frames — "RBF1", width u16 LE,
// height u16 LE, frame index u64 LE, then width x height x 3 RGB bytes — and JSON
// `stats` / `error` messages.

import { api } from './api';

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

export function startFpgaView(scene: string, canvas: HTMLCanvasElement, stats: HTMLElement): () => void {
  const ws = new WebSocket(`${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/api/fpga/ws?scene=${encodeURIComponent(scene)}`);
  ws.binaryType = 'arraybuffer';
  // After stop() this socket's late messages and close must not touch a newer view's text.
  let stopped = false;
  ws.onmessage = (e) => {
    if (stopped) return;
    if (typeof e.data === 'string') {
      const m = JSON.parse(e.data);
      if (m.type === 'error') stats.textContent = `FPGA model: ${m.message}`;
      else if (m.type === 'stats') {
        stats.textContent = `FPGA ${scene}: ${Number(m.cycles).toLocaleString()} cycles · ${Number(m.mean_iterations).toFixed(1)} iterations/px · ${Number(m.render_ms).toFixed(0)} ms/frame simulated`;
      }
      return;
    }
    const buf = e.data as ArrayBuffer;
    const head = new DataView(buf, 0, 16);
    if (buf.byteLength < 16 || String.fromCharCode(head.getUint8(0), head.getUint8(1), head.getUint8(2), head.getUint8(3)) !== 'RBF1') return;
    const w = head.getUint16(4, true);
    const h = head.getUint16(6, true);
    const rgb = new Uint8Array(buf, 16);
    if (w * h * 3 > rgb.length) return;
    canvas.width = w;
    canvas.height = h;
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
  };
  ws.onclose = () => {
    if (!stopped) stats.textContent += ' (closed)';
  };
  return () => {
    stopped = true;
    ws.close();
  };
}
