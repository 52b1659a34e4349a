// What the screenshot scripts share: a `raybeat serve` on a temporary data folder, and
// Debian's chromium with WebGPU on SwiftShader (the flags the browser tests use).
import { chromium } from 'playwright-core';
import { spawn } from 'node:child_process';
import { mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';

export const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
export const arg = (name, dflt) => {
  const i = process.argv.indexOf(name);
  return i > 0 ? process.argv[i + 1] : dflt;
};

/** Starts `bin serve` with `extra` arguments (and a temporary data folder unless `data`
 * names one, the built page of web/dist unless `web` names another); resolves to
 * { server, base } once it prints its URL. */
export async function startServer(bin, extra = [], data = undefined, web = join(root, 'web/dist')) {
  const args = ['serve', '--addr', '127.0.0.1:0', '--data', data ?? mkdtempSync(join(tmpdir(), 'raybeat-shots-')), '--web', web, ...extra];
  const server = spawn(bin, args, { stdio: ['ignore', 'pipe', 'inherit'] });
  const base = await new Promise((ok, fail) => {
    server.stdout.on('data', (b) => {
      const m = /http:\/\/[0-9.:]+\//.exec(b.toString());
      if (m) ok(m[0]);
    });
    server.on('exit', (c) => fail(new Error(`raybeat serve exited with ${c}`)));
  });
  return { server, base };
}

/** Waits until `/api/songs/<id>` reports ready (3 minutes at most). */
export async function waitReady(base, id) {
  for (let i = 0; i < 900; i++) {
    const s = await (await fetch(`${base}api/songs/${id}`)).json();
    if (s.status === 'ready') return;
    await sleep(200);
  }
  throw new Error(`${id} not analysed`);
}

export function launchChromium() {
  return chromium.launch({
    executablePath: '/usr/bin/chromium',
    ignoreDefaultArgs: true,
    args: ['--headless=new', '--no-sandbox', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync', `--user-data-dir=${mkdtempSync(join(tmpdir(), 'raybeat-chromium-'))}`, '--remote-debugging-pipe', '--no-startup-window', '--enable-unsafe-webgpu', '--enable-features=Vulkan', '--use-vulkan=swiftshader', '--use-angle=swiftshader', '--autoplay-policy=no-user-gesture-required'],
  });
}
