// The page's FPGA view as a user sees it: frames a second, the view's size, and how far its
// frame's song time is behind the WebGPU view's (measured by the page, fpga.ts), while the
// demo plays in headless Chromium. Prints one markdown row per run for docs/fpga.md:
// | WebGPU scene | sizes | boards | frames drawn/s | view fps (median) | lag s (median) | |lag| max | /api/ws frames/s |
//
//   npm run build && cargo build --release --bin raybeat
//   node scripts/fpga/view_rate.mjs [--scene synthwave|lattice] [--boards K] [--size 320x240] [--seconds 20] [--webgpu-fps N]
//
// --scene is the page's WebGPU scene: synthwave (default) puts the box beside it, lattice
// its FPGA twin (crosses). Without --size the page's controller picks the size. The server's data folder is
// target/fpga-view-data, so the Verilator model is built once (about a minute) and reused.
import { join } from 'node:path';
import { root, arg, sleep, startServer, launchChromium } from '../screenshots/common.mjs';

const boards = arg('--boards', '');
const size = arg('--size', '');
const seconds = Number(arg('--seconds', '20'));
const scene = arg('--scene', 'synthwave');
// --webgpu-fps N caps the WebGPU view's draws (0: none at all), to see what it costs the
// FPGA view on a software adapter, where both share the CPU.
const webgpuFps = arg('--webgpu-fps', '');
const bin = join(root, 'target/release/raybeat');
const extra = boards ? ['--fpga-boards', boards] : [];
const { server, base } = await startServer(bin, extra, join(root, 'target/fpga-view-data'));
const browser = await launchChromium();
const median = (v) => (v.length ? [...v].sort((a, b) => a - b)[v.length >> 1] : NaN);
try {
  const page = await browser.newPage({ viewport: { width: 960, height: 540 } });
  const res = await fetch(`${base}api/params`, { method: 'PATCH', headers: { 'content-type': 'application/json' }, body: JSON.stringify({ scene }) });
  if (res.status !== 200) throw new Error(`PATCH /api/params: ${res.status}`);
  await page.goto(`${base}?quality=lowest${size ? `&fpga_size=${size}` : ''}`);
  await page.waitForFunction(() => (window).raybeat?.renderer, null, { timeout: 60000 });
  await page.evaluate(() => {
    (window).raybeat.player.audio.muted = true; // headless autoplay needs a muted element
    (window).raybeat.player.audio.loop = true; // the demo is 90 s: a first model build can outlast it
    (window).raybeat.selectSong('demo', true);
  });
  await page.waitForFunction(() => (window).raybeat.player.audio.currentTime > 0.5, null, { timeout: 30000 });
  if (webgpuFps !== '') {
    await page.evaluate((fps) => {
      const r = window.raybeat.renderer;
      const draw = r.draw.bind(r);
      let last = -1e9;
      r.draw = (f, g) => {
        const now = performance.now();
        if (fps <= 0 || now - last < 1000 / fps) return false;
        last = now;
        return draw(f, g);
      };
    }, Number(webgpuFps));
  }
  await page.click('#fpga');
  // the model is built on first use
  await page.waitForFunction(() => (window).raybeat.fpga?.framesDrawn > 0, null, { timeout: 400000, polling: 500 });
  await sleep(6000); // the size controller's first windows and the latency estimate settle
  const fps = [], lag = [], sizes = new Set();
  const t0 = Date.now();
  const frames0 = await page.evaluate(() => (window).raybeat.fpga.framesDrawn);
  const ws0 = await page.evaluate(() => (window).raybeat.socket.framesReceived);
  while (Date.now() - t0 < seconds * 1000) {
    await sleep(500);
    const st = await page.evaluate(() => ({ ...(window).raybeat.fpga }));
    if (st.fps !== null) fps.push(st.fps);
    if (st.lag !== null) lag.push(st.lag);
    sizes.add(st.size);
  }
  const el = (Date.now() - t0) / 1000;
  const frames = (await page.evaluate(() => (window).raybeat.fpga.framesDrawn)) - frames0;
  const wsFps = ((await page.evaluate(() => (window).raybeat.socket.framesReceived)) - ws0) / el;
  const text = await page.$eval('#fpga-stats', (e) => e.textContent);
  console.log(`| ${scene} | ${[...sizes].join(' -> ')} | ${boards || 'default'} | ${(frames / el).toFixed(2)} | ${median(fps).toFixed(2)} | ${median(lag).toFixed(3)} | ${Math.max(...lag.map(Math.abs)).toFixed(3)} | ${wsFps.toFixed(1)} |`);
  console.log(`last stats line: ${text}`);
} finally {
  await browser.close();
  server.kill();
}
