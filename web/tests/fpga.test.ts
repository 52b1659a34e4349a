// Which FPGA scene the page's FPGA view asks for, given the WebGPU scene: read from the FPGA
// scene table (rtl/scenes/scenes.json, which GET /api/fpga/scenes serves).
import { afterEach, describe, expect, it, vi } from 'vitest';
import catalog from '../../shaders/scenes/catalog.json';
import scenesJson from '../../rtl/scenes/scenes.json';
import { fpgaSceneFor, loadFpgaScenes, type FpgaSceneTable } from '../src/fpga';

const table = scenesJson as FpgaSceneTable;
const names = table.scenes.map((s) => s.name);

describe('the FPGA view', () => {
  afterEach(() => vi.unstubAllGlobals());

  it('asks for the scene whose webgpu_scene is the page scene, and for the default otherwise', () => {
    for (const row of table.scenes) {
      if (row.webgpu_scene !== null) expect(fpgaSceneFor(table, row.webgpu_scene)).toBe(row.name);
    }
    // the browser test relies on synthwave showing the box
    expect(table.scenes.some((s) => s.webgpu_scene === 'synthwave')).toBe(false);
    expect(fpgaSceneFor(table, 'synthwave')).toBe(table.default_scene);
    expect(table.default_scene).toBe('box');
    expect(fpgaSceneFor(table, undefined)).toBe(table.default_scene);
    for (const s of catalog.scenes) expect(names).toContain(fpgaSceneFor(table, s.name));
  });

  it('finds every webgpu_scene of the table in the WebGPU catalog', () => {
    const webgpu = catalog.scenes.map((s) => s.name);
    for (const row of table.scenes) if (row.webgpu_scene !== null) expect(webgpu).toContain(row.webgpu_scene);
  });

  it('loads the table from GET /api/fpga/scenes and says so when that fails', async () => {
    vi.stubGlobal('fetch', vi.fn(async () => new Response(JSON.stringify(table), { status: 200 })));
    expect(await loadFpgaScenes()).toEqual(table);
    expect(vi.mocked(fetch).mock.calls[0][0]).toBe('/api/fpga/scenes');
    vi.stubGlobal('fetch', vi.fn(async () => new Response('{"error":{"message":"no such route"}}', { status: 404, statusText: 'Not Found' })));
    await expect(loadFpgaScenes()).rejects.toThrow(/FPGA scene table \(GET \/api\/fpga\/scenes\): no such route/);
    vi.stubGlobal('fetch', vi.fn(async () => new Response('[1, 2]', { status: 200 })));
    await expect(loadFpgaScenes()).rejects.toThrow(/did not answer with the FPGA scene table/);
  });
});
