// Which FPGA scene the page's FPGA view asks for, given the WebGPU scene.
import { describe, expect, it } from 'vitest';
import catalog from '../../shaders/scenes/catalog.json';
import { fpgaSceneFor } from '../src/fpga';

// The names server/fpga/src/sdf.rs (FpgaScene::parse) accepts for its six scenes.
const FPGA_NAMES = ['box', 'crosses', 'lattice', 'box_minus_sphere', 'cube_minus_sphere', 'shapes', 'menger', 'sierpinski'];

describe('the FPGA view', () => {
  it('asks for the twin of a scene the GPU has and for the box otherwise', () => {
    expect(fpgaSceneFor('menger')).toBe('menger');
    expect(fpgaSceneFor('lattice')).toBe('lattice');
    expect(fpgaSceneFor('synthwave')).toBe('box');
    expect(fpgaSceneFor(undefined)).toBe('box');
    for (const s of catalog.scenes) expect(FPGA_NAMES).toContain(fpgaSceneFor(s.name));
  });
});
