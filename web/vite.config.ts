// Vite builds the page from web/ into web/dist; the shaders are imported from ../shaders
// as text, so the page and the Rust renderer compose the very same files.
import { defineConfig } from 'vitest/config';
import { fileURLToPath } from 'node:url';

const here = fileURLToPath(new URL('.', import.meta.url));

export default defineConfig({
  root: here,
  base: './',
  build: { outDir: 'dist', emptyOutDir: true, target: 'es2022' },
  server: {
    fs: { allow: [fileURLToPath(new URL('..', import.meta.url))] },
    proxy: { '/api': { target: 'http://127.0.0.1:8080', ws: true } },
  },
  test: {
    include: ['tests/**/*.test.ts'],
    testTimeout: 180000,
    hookTimeout: 240000,
    fileParallelism: false,
  },
});
