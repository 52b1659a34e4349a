// The page composes each pass from shaders/manifest.json exactly as the Rust renderer does
// (server/render/src/shaders.rs): every named file exists and the scene slot is filled.
import { describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import manifest from '../../shaders/manifest.json';
import catalog from '../../shaders/scenes/catalog.json';

const shaders = resolve(__dirname, '../../shaders');

describe('shader composition', () => {
  it('every pass of every scene composes from existing files with the scene slot replaced', async () => {
    // renderer.ts uses import.meta.glob, which vitest resolves like vite does.
    const { composeWgsl } = await import('../src/renderer');
    for (const pass of manifest.passes) {
      for (const scene of pass.per_scene ? catalog.scenes : [undefined]) {
        const read = (f: string) => readFileSync(resolve(shaders, f === manifest.scene_slot ? scene!.file : f), 'utf8');
        const wgsl = composeWgsl(pass as never, scene?.file, true);
        expect(wgsl).toBe(pass.files.map(read).join('\n'));
        expect(wgsl).toContain(`fn ${pass.entry}`);
        // What the page draws with: the counters' file replaced by their no-op twin.
        const off = composeWgsl(pass as never, scene?.file);
        expect(off).toBe(pass.files.map((f) => read(f === manifest.stats_off.file ? manifest.stats_off.with : f)).join('\n'));
        if (pass.files.includes(manifest.stats_off.file)) expect(off).not.toContain('workgroupBarrier');
      }
    }
  });
});

describe('manifest bindings', () => {
  it('resolve to the bind plan the Rust renderer resolves (tests/vectors/bind_plan.txt)', async () => {
    const { iterations, manifestPasses, resolveRef } = await import('../src/renderer');
    const name = (r: Parameters<typeof resolveRef>[0], i: number | undefined) => {
      const x = resolveRef(r, i);
      return x.level === undefined ? x.name : `${x.name}[${x.level}]`;
    };
    let plan = '';
    for (const p of manifestPasses()) {
      for (const i of iterations(p)) {
        plan += p.name + (i === undefined ? '' : ` i=${i}`) + (p.when ? ` when ${p.when.globals}[${p.when.component}]${(p.when.equals ?? 1) !== 1 ? `=${p.when.equals}` : ''}` : '') + ':';
        for (const b of p.bindings) plan += ` @${b.binding} ${b.name}=${name(b.resource, i)}`;
        const dispatch =
          'size_of' in p.dispatch ? `size_of ${name(p.dispatch.size_of, i)}` : 'indirect' in p.dispatch ? `indirect ${name(p.dispatch.indirect, i)}` : `given ${p.dispatch.given}`;
        plan += `; dispatch ${dispatch}; workgroup ${p.workgroup.join('x')}\n`;
      }
    }
    expect(plan).toBe(readFileSync(resolve(__dirname, '../../tests/vectors/bind_plan.txt'), 'utf8'));
  });
});
