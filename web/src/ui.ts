// DOM bindings of the control bar, the parameter panel, the overlays and the shortcuts.
// No rendering or networking here: main.ts wires these to the player, socket and renderer.

import type { Catalog, ParamFrame, ParamsView, SceneDef } from './types';

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;

export const el = {
  view: $<HTMLCanvasElement>('view'),
  spectrum: $<HTMLCanvasElement>('spectrum'),
  gpuError: $<HTMLDivElement>('gpu-error'),
  play: $<HTMLButtonElement>('play'),
  seek: $<HTMLInputElement>('seek'),
  clock: $<HTMLSpanElement>('clock'),
  libraryToggle: $<HTMLButtonElement>('library-toggle'),
  library: $<HTMLElement>('library'),
  nowPlaying: $<HTMLSpanElement>('now-playing'),
  upload: $<HTMLInputElement>('upload'),
  scenes: $<HTMLSelectElement>('scenes'),
  mood: $<HTMLSpanElement>('mood'),
  bpm: $<HTMLElement>('bpm-value'),
  beatDot: $<HTMLElement>('beat-dot'),
  stats: $<HTMLSpanElement>('stats'),
  offset: $<HTMLInputElement>('offset'),
  offsetValue: $<HTMLOutputElement>('offset-value'),
  mic: $<HTMLButtonElement>('mic'),
  fpga: $<HTMLButtonElement>('fpga'),
  fpgaView: $<HTMLDivElement>('fpga-view'),
  fpgaCanvas: $<HTMLCanvasElement>('fpga-canvas'),
  fpgaStats: $<HTMLDivElement>('fpga-stats'),
  full: $<HTMLButtonElement>('full'),
  panelToggle: $<HTMLButtonElement>('panel-toggle'),
  bar: $<HTMLElement>('bar'),
  panel: $<HTMLElement>('panel'),
  params: $<HTMLDivElement>('params'),
  dropHint: $<HTMLDivElement>('drop-hint'),
  toast: $<HTMLDivElement>('toast'),
  audio: $<HTMLAudioElement>('audio'),
};

let toastTimer = 0;
export function toast(text: string): void {
  el.toast.textContent = text;
  el.toast.classList.add('show');
  clearTimeout(toastTimer);
  toastTimer = window.setTimeout(() => el.toast.classList.remove('show'), 4000);
}

export function showGpuError(reason: string): void {
  el.gpuError.hidden = false;
  el.gpuError.textContent = `WebGPU is not available, so raybeat cannot draw here.\n\n${reason}\n\nUse a browser with WebGPU enabled (Chrome/Edge 113+, or chromium with --enable-unsafe-webgpu). Audio analysis and the API keep working.`;
}

const fmt = (s: number) => `${Math.floor(s / 60)}:${String(Math.floor(s % 60)).padStart(2, '0')}`;

/** Keeps --bar-h at the control bar's height (it wraps onto more lines in a narrow window),
 * so the side panels end above it instead of under it. */
export function trackBarHeight(): void {
  const set = () => document.documentElement.style.setProperty('--bar-h', `${el.bar.offsetHeight}px`);
  new ResizeObserver(set).observe(el.bar);
  set();
}

export function renderScenes(cat: Catalog, active: string): void {
  el.scenes.replaceChildren(
    ...cat.scenes.map((s, i) => {
      const o = document.createElement('option');
      o.value = s.name;
      o.textContent = `${i + 1}. ${s.name}`;
      o.selected = s.name === active;
      return o;
    }),
  );
}

/** Builds one slider per parameter; `onChange(name, value|null)` (null = back to the rig). */
export function renderParams(scene: SceneDef, view: ParamsView, onChange: (name: string, v: number | null) => void): void {
  el.params.replaceChildren(
    ...scene.params.map((p) => {
      const wrap = document.createElement('div');
      wrap.className = 'param';
      const overridden = p.name in view.overrides;
      const value = overridden ? view.overrides[p.name] : p.default;
      wrap.innerHTML = `<label><span>${p.name}${p.unit ? ` (${p.unit})` : ''}</span><span><input type="checkbox" ${overridden ? '' : 'checked'} title="driven by the music"/> auto</span></label><input type="range" min="${p.min}" max="${p.max}" step="${(p.max - p.min) / 200}" value="${value}" data-param="${p.name}"/><output>${value.toFixed(3)}</output>`;
      const range = wrap.querySelector('input[type=range]') as HTMLInputElement;
      const auto = wrap.querySelector('input[type=checkbox]') as HTMLInputElement;
      const out = wrap.querySelector('output') as HTMLOutputElement;
      range.oninput = () => {
        auto.checked = false;
        out.textContent = Number(range.value).toFixed(3);
        onChange(p.name, Number(range.value));
      };
      auto.onchange = () => onChange(p.name, auto.checked ? null : Number(range.value));
      wrap.dataset.param = p.name;
      return wrap;
    }),
  );
}

/** Live readouts from the frame on screen (values the rig resolved show in the panel). */
export function updateReadouts(f: ParamFrame, duration: number, fps: number, lagMs: number, quality = ''): void {
  el.bpm.textContent = f.beat.bpm ? f.beat.bpm.toFixed(1) : '–';
  el.beatDot.style.opacity = String(0.15 + 0.85 * f.beat.pulse);
  el.mood.textContent = f.mood.label === 'unknown' ? 'mood …' : `${f.mood.label} · E ${f.mood.energy.toFixed(2)} V ${f.mood.valence.toFixed(2)}`;
  el.mood.className = `badge mood-${f.mood.label}`;
  el.stats.textContent = `${fps.toFixed(0)} fps${quality ? ` · ${quality}` : ''} · lag ${lagMs.toFixed(0)} ms`;
  el.clock.textContent = `${fmt(el.audio.currentTime)} / ${fmt(duration || 0)}`;
  if (duration > 0 && document.activeElement !== el.seek) el.seek.value = String(el.audio.currentTime / duration);
  for (const wrap of el.params.children) {
    const name = (wrap as HTMLElement).dataset.param;
    const auto = wrap.querySelector('input[type=checkbox]') as HTMLInputElement | null;
    if (name && auto?.checked && name in f.params) {
      (wrap.querySelector('input[type=range]') as HTMLInputElement).value = String(f.params[name]);
      (wrap.querySelector('output') as HTMLOutputElement).textContent = f.params[name].toFixed(3);
    }
  }
}

/** The spectrum overlay: 64 bars from the frame's bands. */
export function drawSpectrum(f: ParamFrame): void {
  const c = el.spectrum;
  const w = (c.width = c.clientWidth);
  const h = (c.height = c.clientHeight);
  const g = c.getContext('2d');
  if (!g || !f.bands.length) return;
  g.clearRect(0, 0, w, h);
  const bw = w / f.bands.length;
  f.bands.forEach((b, i) => {
    g.fillStyle = `hsl(${200 + i * 2}, 80%, ${40 + 30 * b}%)`;
    g.fillRect(i * bw + 1, h * (1 - b), bw - 2, h * b);
  });
}
