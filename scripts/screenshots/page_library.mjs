// A screenshot of the page's library panel for docs/library.md: docs/page-library.png.
// Makes a small tagged music folder from the demo song (ffmpeg: six slices as MP3 with
// title/artist/album tags), serves it with `raybeat serve --music`, waits for every song to
// be analysed, opens the panel (`l`), sorts by BPM and plays one song.
//   node scripts/screenshots/page_library.mjs [--bin target/debug/raybeat] [--out docs]
// Needs `npm run build` (web/dist), a built binary and ffmpeg.
import { execFileSync } from 'node:child_process';
import { mkdirSync, mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { arg, launchChromium, root, sleep, startServer, waitReady } from './common.mjs';

const bin = resolve(arg('--bin', join(root, 'target/debug/raybeat')));
const out = resolve(arg('--out', join(root, 'docs')));

// The demo's WAV comes from a first server run's data folder.
const first = await startServer(bin);
await waitReady(first.base, 'demo');
const demoWav = join(tmpdir(), `raybeat-demo-${process.pid}.wav`);
const wav = Buffer.from(await (await fetch(`${first.base}api/songs/demo/audio`)).arrayBuffer());
(await import('node:fs')).writeFileSync(demoWav, wav);
first.server.kill();

const music = mkdtempSync(join(tmpdir(), 'raybeat-music-'));
const songs = [
  ['Morning Drive', 'The Demo Band', 'Sunny Side', 4, 28],
  ['Rain on Glass', 'The Demo Band', 'Grey Days', 36, 24],
  ['Engine Room', 'Hard Clock', 'Pressure', 62, 26],
  ['Afterglow', 'Hard Clock', 'Pressure', 70, 18],
  ['Slow Tide', 'Low Water', 'Grey Days', 40, 20],
  ['First Light', 'Low Water', 'Sunny Side', 8, 22],
];
for (const [title, artist, album, start, len] of songs) {
  const dir = join(music, artist, album);
  mkdirSync(dir, { recursive: true });
  execFileSync('ffmpeg', ['-loglevel', 'error', '-y', '-ss', String(start), '-t', String(len), '-i', demoWav, '-c:a', 'libmp3lame', '-b:a', '160k', '-metadata', `title=${title}`, '-metadata', `artist=${artist}`, '-metadata', `album=${album}`, join(dir, `${title}.mp3`)]);
}

const { server, base } = await startServer(bin, ['--music', music]);
let browser;
try {
  for (let i = 0; i < 900; i++) {
    const l = await (await fetch(`${base}api/library`)).json();
    if (l.total === songs.length + 1 && l.ready === l.total) break;
    await sleep(200);
  }
  browser = await launchChromium();
  const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
  page.on('console', (m) => m.type() === 'error' && console.error('page:', m.text()));
  // The look of the page's old fixed setting: the quality controller would pick the
  // coarsest level on SwiftShader.
  await page.goto(`${base}?quality=medium`);
  await page.waitForFunction(() => window.raybeat?.renderer, null, { timeout: 60000 });
  await page.evaluate(() => (window.raybeat.player.audio.muted = true));
  await page.keyboard.press('l');
  await sleep(1500);
  await page.getByText('BPM', { exact: true }).first().click();
  await sleep(1000);
  await page.getByText('Engine Room').first().click();
  await page.waitForFunction(() => window.raybeat.player.audio.currentTime > 1.0, null, { timeout: 30000 });
  await page.evaluate(() => window.raybeat.player.audio.pause());
  await sleep(6000);
  await page.screenshot({ path: join(out, 'page-library.png') });
  console.log(`wrote ${join(out, 'page-library.png')}`);
} finally {
  await browser?.close();
  server.kill();
}
