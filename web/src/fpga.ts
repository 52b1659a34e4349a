// The FPGA model's frames from /api/fpga/ws, drawn beside the WebGPU view.
// Messages: binary RGB frames (format in docs/fpga.md) and JSON stats / errors.

export function startFpgaView(scene: string, canvas: HTMLCanvasElement, stats: HTMLElement): () => void {
  const ws = new WebSocket(`${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/api/fpga/ws?scene=${encodeURIComponent(scene)}`);
  ws.binaryType = 'arraybuffer';
  let width = 0;
  let height = 0;
  ws.onmessage = (e) => {
    if (typeof e.data === 'string') {
      const m = JSON.parse(e.data);
      if (m.type === 'error') stats.textContent = `FPGA model: ${m.message}`;
      else if (m.type === 'stats' || m.type === 'frame') {
        width = m.width ?? width;
        height = m.height ?? height;
        stats.textContent = `FPGA ${scene}: ${m.cycles?.toLocaleString()} cycles · ${m.mean_iterations?.toFixed?.(1)} iters/px · ${m.fps?.toFixed?.(2) ?? '–'} sim fps`;
      }
      return;
    }
    const rgb = new Uint8Array(e.data as ArrayBuffer);
    const w = width || 160;
    const h = height || Math.floor(rgb.length / 3 / w);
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
  ws.onclose = () => (stats.textContent += ' (closed)');
  return () => ws.close();
}
