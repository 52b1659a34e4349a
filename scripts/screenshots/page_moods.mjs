// Screenshots of the page playing the demo song, one per mood section, for the README:
// docs/page-screenshot.png (the happy section) and docs/page-{happy,sad,angry}.png.
// Starts `raybeat serve` on a temporary data folder, opens the page in Debian's chromium
// (WebGPU on SwiftShader), plays the demo muted, seeks into each section and waits for the
// mood's blend (2-4 s) to finish while playing, pauses there (SwiftShader draws about one frame a second,
// so a playing song would move on before the shot) and waits for a few frames.
//   node scripts/screenshots/page_moods.mjs [--bin target/debug/raybeat] [--out docs]
// Needs `npm run build` (web/dist) and a built binary.
import { copyFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { arg, launchChromium, root, sleep, startServer, waitReady } from './common.mjs';

const bin = resolve(arg('--bin', join(root, 'target/debug/raybeat')));
const out = resolve(arg('--out', join(root, 'docs')));
const { server, base } = await startServer(bin);
let browser;
try {
  await waitReady(base, 'demo');
  browser = await launchChromium();
  const page = await browser.newPage({ viewport: { width: 960, height: 540 } });
  page.on('console', (m) => m.type() === 'error' && console.error('page:', m.text()));
  // The look of the page's old fixed setting: the quality controller would pick the
  // coarsest level on SwiftShader.
  await page.goto(`${base}?quality=medium`);
  await page.waitForFunction(() => window.raybeat?.renderer, null, { timeout: 60000 });
  await page.evaluate(() => {
    window.raybeat.player.audio.muted = true;
    window.raybeat.selectSong('demo', true);
  });
  await page.waitForFunction(() => window.raybeat.player.audio.currentTime > 0.5, null, { timeout: 30000 });
  // Well inside each mood section of the demo (server/core/src/audio/demo.rs), past the
  // dwell and the blend of the change into it.
  const sections = [['happy', 16], ['sad', 45], ['angry', 72]];
  for (const [mood, t] of sections) {
    await page.evaluate((t) => {
      const a = window.raybeat.player.audio;
      a.currentTime = t;
      return a.play();
    }, t);
    try {
      await page.waitForFunction((m) => {
        const rb = window.raybeat;
        const f = rb.socket.frames.at(rb.player.displayTime())?.frame;
        return f && f.mood.label === m && f.mood.blend >= 1;
      }, mood, { timeout: 60000 });
    } catch (e) {
      const got = await page.evaluate(() => { const rb = window.raybeat; const f = rb.socket.frames.at(rb.player.displayTime())?.frame; return { t: rb.player.audio.currentTime, d: rb.player.displayTime(), f: f && { time: f.time, label: f.mood.label, blend: f.mood.blend } }; });
      throw new Error(`no ${mood} frame at ${t} s: ${JSON.stringify(got)}`);
    }
    // Pause where the section shows (frames are sent while playing; a paused page keeps its last).
    await page.evaluate(() => window.raybeat.player.audio.pause());
    await sleep(4000); // a few frames on SwiftShader
    const file = join(out, `page-${mood}.png`);
    await page.screenshot({ path: file });
    const f = await page.evaluate(() => { const rb = window.raybeat; return rb.socket.frames.at(rb.player.displayTime()).frame; });
    console.log(`${file}: t ${f.time.toFixed(1)} s, ${f.mood.label} config ${f.mood.config_id}, ${f.beat.bpm.toFixed(1)} BPM, scene ${f.scene}`);
  }
  copyFileSync(join(out, 'page-happy.png'), join(out, 'page-screenshot.png'));
} finally {
  await browser?.close();
  server.kill();
}
