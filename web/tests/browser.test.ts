// The page in Debian's chromium (WebGPU on SwiftShader), driven by playwright-core against
// a real `raybeat serve`. Needs `npm run build` and the debug binary (cargo test builds it,
// or set RAYBEAT_BIN). Saves a screenshot to web/tests/artifacts/page.png.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { chromium, type Browser, type Page } from 'playwright-core';
import { spawn, spawnSync, type ChildProcess } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { decodePng, meanAbsDiff } from './png';

const root = resolve(__dirname, '../..');
const bin = process.env.RAYBEAT_BIN ?? join(root, 'target/debug/raybeat');
const artifacts = join(root, 'web/tests/artifacts');
const W = 160;
const H = 90;

let server: ChildProcess;
let base = '';
let browser: Browser;
let page: Page;

const sleep = (ms: number) => new Promise((r) => setTimeout(r, ms));

async function capture(): Promise<{ frame: Record<string, unknown>; globals: number[]; rgba: Uint8Array }> {
  const r = await page.evaluate(async ([w, h]) => {
    const rb = (window as any).raybeat;
    const d = rb.socket.frames.at(rb.player.displayTime());
    const bytes: Uint8Array = await rb.renderer.capture(d.frame, d.globals, w, h);
    return { frame: d.frame, globals: d.globals, bytes: Array.from(bytes) };
  }, [W, H]);
  return { frame: r.frame, globals: r.globals, rgba: Uint8Array.from(r.bytes) };
}

function spread(rgba: Uint8Array): number {
  let min = 255, max = 0;
  for (let i = 0; i < rgba.length; i += 4) {
    const l = (rgba[i] + rgba[i + 1] + rgba[i + 2]) / 3;
    min = Math.min(min, l);
    max = Math.max(max, l);
  }
  return max - min;
}

beforeAll(async () => {
  if (!existsSync(join(root, 'web/dist/index.html'))) throw new Error('web/dist is missing: run `npm run build` first');
  if (!existsSync(bin)) throw new Error(`${bin} is missing: run \`cargo build\` first (or set RAYBEAT_BIN)`);
  if (!existsSync('/usr/bin/chromium')) throw new Error('Debian chromium is missing: apt-get install chromium');
  mkdirSync(artifacts, { recursive: true });
  const data = mkdtempSync(join(tmpdir(), 'raybeat-browser-'));
  server = spawn(bin, ['serve', '--addr', '127.0.0.1:0', '--data', data, '--web', join(root, 'web/dist')], { stdio: ['ignore', 'pipe', 'inherit'] });
  base = await new Promise<string>((ok, fail) => {
    server.stdout!.on('data', (b: Buffer) => {
      const m = /http:\/\/[0-9.:]+\//.exec(b.toString());
      if (m) ok(m[0]);
    });
    server.on('exit', (c) => fail(new Error(`raybeat serve exited with ${c}`)));
  });
  for (let i = 0; i < 600; i++) {
    const s = await (await fetch(`${base}api/songs/demo`)).json();
    if (s.status === 'ready') break;
    await sleep(200);
  }
  browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    ignoreDefaultArgs: true,
    args: ['--headless=new', '--no-sandbox', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync', '--disable-quic', `--user-data-dir=${mkdtempSync(join(tmpdir(), 'raybeat-chromium-'))}`, '--remote-debugging-pipe', '--no-startup-window', '--enable-unsafe-webgpu', '--enable-features=Vulkan', '--use-vulkan=swiftshader', '--use-angle=swiftshader', '--autoplay-policy=no-user-gesture-required', '--use-fake-device-for-media-stream', '--use-fake-ui-for-media-stream'],
  });
  page = await browser.newPage({ viewport: { width: 640, height: 400 } });
  page.on('console', (m) => m.type() === 'error' && console.error('page:', m.text()));
  await page.goto(base);
  await page.waitForFunction(() => (window as any).raybeat?.renderer || !document.getElementById('gpu-error')!.hidden, null, { timeout: 60000 });
  const gpuError = await page.$eval('#gpu-error', (e) => ((e as HTMLElement).hidden ? '' : e.textContent));
  if (gpuError) throw new Error(`the page reports: ${gpuError}`);
});

afterAll(async () => {
  await browser?.close();
  server?.kill();
});

describe('the page', () => {
  it('plays the demo song muted, receives frames and draws a non-blank canvas that changes between beats', async () => {
    await page.evaluate(() => {
      const rb = (window as any).raybeat;
      rb.player.audio.muted = true;
      rb.setRenderScale(0.25); // SwiftShader is slow: keep the live loop light while we capture
      rb.selectSong('demo', true);
    });
    await page.waitForFunction(() => (window as any).raybeat.player.audio.currentTime > 1.0, null, { timeout: 30000 });
    const n0 = await page.evaluate(() => (window as any).raybeat.socket.framesReceived);
    await sleep(1000);
    const n1 = await page.evaluate(() => (window as any).raybeat.socket.framesReceived);
    expect(n1 - n0).toBeGreaterThan(30);

    const a = await capture();
    expect(spread(a.rgba)).toBeGreaterThan(40);
    await sleep(700);
    const b = await capture();
    expect((b.frame.time as number) - (a.frame.time as number)).toBeGreaterThan(0.3);
    expect(meanAbsDiff(a.rgba, b.rgba)).toBeGreaterThan(1.0);
    await page.screenshot({ path: join(artifacts, 'page.png') });
  });

  it('switches scene through REST and the image changes', async () => {
    const before = await capture();
    const cat = await (await fetch(`${base}api/scenes`)).json();
    const other = cat.scenes.map((s: { name: string }) => s.name).find((n: string) => n !== before.frame.scene);
    const res = await fetch(`${base}api/params`, { method: 'PATCH', headers: { 'content-type': 'application/json' }, body: JSON.stringify({ scene: other }) });
    expect(res.status).toBe(200);
    await page.waitForFunction((s) => {
      const rb = (window as any).raybeat;
      return rb.socket.frames.at(rb.player.displayTime())?.frame.scene === s;
    }, other, { timeout: 10000 });
    const after = await capture();
    expect(after.frame.scene).toBe(other);
    expect(meanAbsDiff(before.rgba, after.rgba)).toBeGreaterThan(5);
    await page.screenshot({ path: join(artifacts, `page-${other}.png`) });
  });

  it('opens the library panel with l, lists the demo with its BPM and key, and a click on its row plays it', async () => {
    // The panel must not wait for the renderer: on SwiftShader a frame takes a tenth of a second or more.
    await page.keyboard.press('l');
    const row = page.locator('.lib-row[data-id="demo"]');
    await row.waitFor({ timeout: 5000 });
    const text = await row.textContent();
    expect(text).toMatch(/raybeat demo/);
    expect(text).toMatch(/\d+\.\d/); // the BPM column
    expect(text).toMatch(/\d{1,2}[AB]/); // the Camelot code
    await page.evaluate(() => (window as any).raybeat.selectSong('demo', false));
    await row.click();
    await page.waitForFunction(() => (window as any).raybeat.player.song === 'demo' && !(window as any).raybeat.player.audio.paused, null, { timeout: 5000 });
    await page.locator('#lib-close').click();
    expect(await page.locator('#library').isHidden()).toBe(true);
  });

  it('draws the same image as the headless renderer for the same frame (MAE <= 3/255)', async () => {
    const c = await capture();
    const dir = mkdtempSync(join(tmpdir(), 'raybeat-cmp-'));
    writeFileSync(join(dir, 'frame.json'), JSON.stringify(c.frame));
    const r = spawnSync(bin, ['render', '--frame', join(dir, 'frame.json'), '--size', `${W}x${H}`, '--out', join(dir, 'ref.png')], { encoding: 'utf8' });
    expect(r.status, r.stderr).toBe(0);
    const ref = decodePng(readFileSync(join(dir, 'ref.png')));
    expect([ref.width, ref.height]).toEqual([W, H]);
    writeFileSync(join(artifacts, 'page-capture.rgba'), c.rgba);
    const mae = meanAbsDiff(c.rgba, ref.rgba);
    console.log(`page vs headless (${c.frame.scene}, t=${(c.frame.time as number).toFixed(3)} s): MAE ${mae.toFixed(3)}/255`);
    expect(mae).toBeLessThanOrEqual(3);
  });

  it('shows the FPGA model frames beside the WebGPU view, following the live frames', async () => {
    // no FPGA scene has synthwave as its webgpu_scene (rtl/scenes/scenes.json): the view
    // shows the box (its Verilator model is built on first use, about a minute on two
    // cores, in the server's own data folder).
    const res = await fetch(`${base}api/params`, { method: 'PATCH', headers: { 'content-type': 'application/json' }, body: JSON.stringify({ scene: 'synthwave' }) });
    expect(res.status).toBe(200);
    await page.waitForFunction(() => (window as any).raybeat.socket.frames.at(1e9)?.frame.scene === 'synthwave', null, { timeout: 10000 });
    await page.click('#fpga');
    expect(await page.$eval('#fpga-view', (e) => (e as HTMLElement).hidden)).toBe(false);
    await page.waitForFunction(() => /cycles/.test(document.getElementById('fpga-stats')!.textContent ?? ''), null, { timeout: 280000, polling: 500 });
    expect(await page.$eval('#fpga-stats', (e) => e.textContent)).toMatch(/^FPGA box · 320x240 · .* fps · lag .* s · board 1\/\d+ · [\d,]+ cycles/);
    const image = () =>
      page.evaluate(() => {
        const c = document.getElementById('fpga-canvas') as HTMLCanvasElement;
        const d = c.getContext('2d')!.getImageData(0, 0, c.width, c.height).data;
        let lit = 0, sum = 0;
        for (let i = 0; i < d.length; i += 4) {
          if (d[i] + d[i + 1] + d[i + 2] > 0) lit++;
          sum = (sum * 31 + d[i] + 7 * d[i + 1] + 13 * d[i + 2]) >>> 0;
        }
        return { w: c.width, h: c.height, lit, sum };
      });
    const first = await image();
    expect(first.w * first.h).toBeGreaterThan(0);
    expect(first.lit).toBeGreaterThan(0);
    // Newer frames move the camera: play the song again (the model build may have outlasted
    // it) and a different image must follow.
    await page.evaluate(() => (window as any).raybeat.selectSong('demo', true));
    let next = first;
    for (let i = 0; i < 120 && next.sum === first.sum; i++) {
      await sleep(250);
      next = await image();
    }
    expect(next.sum).not.toBe(first.sum);
    // what the view measures of itself (rate, lag behind the WebGPU view): logged, not timed
    // here (a shared machine); scripts/fpga/view_rate.mjs measures it for docs/fpga.md
    await sleep(4000);
    const st = await page.evaluate(() => (window as any).raybeat.fpga);
    console.log(`FPGA view: ${st.size}, ${st.fps?.toFixed(1)} fps, lag ${st.lag?.toFixed(3)} s, ${st.framesDrawn} frames drawn`);
    expect(st.framesDrawn).toBeGreaterThan(1);
    expect(Number.isFinite(st.lag)).toBe(true);
    await page.screenshot({ path: join(artifacts, 'page-fpga.png') });
    await page.click('#fpga');
    expect(await page.$eval('#fpga-view', (e) => (e as HTMLElement).hidden)).toBe(true);
  }, 330000); // the model build: about 80 s here, more on a slower machine

  it('microphone mode streams PCM to the server and draws live frames', async () => {
    // chromium's fake capture device (a beeping tone) stands in for a microphone.
    await page.click('#mic');
    await page.waitForFunction(() => (window as any).raybeat.socket.lastSong === 'live', null, { timeout: 30000 });
    // The fake device beeps about once a second: some live frame must carry its level.
    await page.waitForFunction(() => {
      const d = (window as any).raybeat.socket.frames.at(1e9);
      return d && d.frame.levels.all > 0.01;
    }, null, { timeout: 15000, polling: 20 });
    await page.click('#mic');
  });
});
