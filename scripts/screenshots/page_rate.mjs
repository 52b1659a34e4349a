// How fast the page draws as a user opens it: headless Chromium on SwiftShader at 960x540
// (the browser test's setting), the demo playing, the quality controller free (or a level
// pinned). Prints, per second: frames drawn, requestAnimationFrame callbacks, the GPU time
// of the last frame, the level; then the median over the last half and the time from
// opening to the first second at or over --target fps. Also times a click on play: from the
// click to the audio element's first 'playing' event, measured in the page.
//
//   npm run build && cargo build --release --bin raybeat
//   node scripts/screenshots/page_rate.mjs [--quality lowest] [--seconds 12] [--target 20] [--scene menger] [--web DIR]
//
// --web serves another build of the page (e.g. one of an earlier commit, for a side-by-side run).
import { join } from 'node:path';
import { root, arg, sleep, startServer, launchChromium } from './common.mjs';

const seconds = Number(arg('--seconds', '12'));
const target = Number(arg('--target', '20'));
const quality = arg('--quality', '');
const scene = arg('--scene', '');
const { server, base } = await startServer(join(root, 'target/release/raybeat'), [], undefined, arg('--web', join(root, 'web/dist')));
const browser = await launchChromium();
const median = (v) => (v.length ? [...v].sort((a, b) => a - b)[v.length >> 1] : NaN);
try {
  if (scene) await fetch(`${base}api/params`, { method: 'PATCH', headers: { 'content-type': 'application/json' }, body: JSON.stringify({ scene }) });
  const page = await browser.newPage({ viewport: { width: 960, height: 540 } });
  await page.addInitScript(() => {
    const w = window;
    w.__rafs = 0;
    const raf = w.requestAnimationFrame.bind(w);
    w.requestAnimationFrame = (cb) => raf((t) => { w.__rafs++; cb(t); });
  });
  const opened = Date.now();
  await page.goto(`${base}${quality ? `?quality=${quality}` : ''}`);
  await page.waitForFunction(() => window.raybeat?.renderer, null, { timeout: 60000 });
  // The click on play, timed in the page: click -> the element's 'playing' event.
  const clickMs = await page.evaluate(async () => {
    const a = window.raybeat.player.audio;
    a.muted = true; // headless autoplay needs a muted element
    const t0 = performance.now();
    const playing = new Promise((ok) => a.addEventListener('playing', () => ok(performance.now() - t0), { once: true }));
    document.querySelector('#play').click();
    return await playing;
  });
  const rows = [];
  let reached = null;
  let prev = await page.evaluate(() => ({ drawn: window.raybeat.renderer.framesDone ?? 0, rafs: window.__rafs, at: performance.now() }));
  for (let s = 0; s < seconds; s++) {
    await sleep(1000);
    const now = await page.evaluate(() => ({ drawn: window.raybeat.renderer.framesDone ?? 0, rafs: window.__rafs, at: performance.now(), gpu: window.raybeat.renderer.lastGpuMs, level: `${window.raybeat.quality.level.name} x${(window.raybeat.quality.scale ?? window.raybeat.quality.level.scale).toFixed(3)} (${document.querySelector('#view').width}x${document.querySelector('#view').height})` }));
    const dt = (now.at - prev.at) / 1000;
    const row = { t: (Date.now() - opened) / 1000, fps: (now.drawn - prev.drawn) / dt, raf: (now.rafs - prev.rafs) / dt, gpu: now.gpu, level: now.level };
    rows.push(row);
    if (reached === null && row.fps >= target) reached = row.t;
    console.log(`${row.t.toFixed(1).padStart(5)} s  drawn ${row.fps.toFixed(1).padStart(5)}/s  rAF ${row.raf.toFixed(1).padStart(5)}/s  gpu ${row.gpu.toFixed(1).padStart(6)} ms  ${row.level}`);
    prev = now;
  }
  const late = rows.slice(rows.length >> 1);
  console.log(`median over the last ${late.length} s: drawn ${median(late.map((r) => r.fps)).toFixed(1)}/s, rAF ${median(late.map((r) => r.raf)).toFixed(1)}/s, gpu ${median(late.map((r) => r.gpu)).toFixed(1)} ms; first second at >= ${target} fps: ${reached === null ? 'never' : `${reached.toFixed(1)} s after opening`}; click to playing: ${clickMs.toFixed(0)} ms`);
} finally {
  await browser.close();
  server.kill();
}
