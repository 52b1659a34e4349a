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

// On a software GPU (SwiftShader) the browser composites the page on the CPU, and a DOM
// write that changes nothing still invalidates layout and repaints the bar (hiding the bar
// altogether raised the page from 13 to 17 fps, scripts/screenshots/page_rate.mjs). So each
// readout is written only when it differs from what the element shows. The element itself is
// compared, not a copy of the last write: a slider the user dragged shows the user's value.
function setText(e: HTMLElement, text: string): void {
  if (e.textContent !== text) e.textContent = text;
}
function setValue(e: HTMLInputElement, v: number): void {
  if (Number(e.value) !== v) e.value = String(v);
}

/** Live readouts from the frame on screen (values the rig resolved show in the panel). */
export function updateReadouts(f: ParamFrame, duration: number, fps: number, lagMs: number, quality = ''): void {
  setText(el.bpm, f.beat.bpm ? f.beat.bpm.toFixed(1) : '–');
  // 16 steps of brightness are as many as the eye follows on a 10 px dot.
  const dot = (0.15 + 0.85 * Math.round(f.beat.pulse * 16) / 16).toFixed(3);
  if (el.beatDot.style.opacity !== dot) el.beatDot.style.opacity = dot;
  setText(el.mood, f.mood.label === 'unknown' ? 'mood …' : `${f.mood.label} · E ${f.mood.energy.toFixed(2)} V ${f.mood.valence.toFixed(2)}`);
  const mood = `badge mood-${f.mood.label}`;
  if (el.mood.className !== mood) el.mood.className = mood;
  setText(el.stats, `${fps.toFixed(0)} fps${quality ? ` · ${quality}` : ''} · lag ${lagMs.toFixed(0)} ms`);
  setText(el.clock, `${fmt(el.audio.currentTime)} / ${fmt(duration || 0)}`);
  // The seek bar moves in its own steps of 0.01 (index.html): rounded to them, it is written
  // when it moves, a 4-minute song every 2.4 s.
  if (duration > 0 && document.activeElement !== el.seek) setValue(el.seek, Math.round((el.audio.currentTime / duration) * 100) / 100);
  if (el.panel.hidden) return;
  for (const wrap of el.params.children) {
    const name = (wrap as HTMLElement).dataset.param;
    const auto = wrap.querySelector('input[type=checkbox]') as HTMLInputElement | null;
    if (name && auto?.checked && name in f.params) {
      setValue(wrap.querySelector('input[type=range]') as HTMLInputElement, f.params[name]);
      setText(wrap.querySelector('output') as HTMLOutputElement, f.params[name].toFixed(3));
    }
  }
}

let spectrumOf: ParamFrame | undefined;
/** The spectrum overlay: 64 bars from the frame's bands, redrawn only for a new frame. The
 * canvas is resized only when its box changes (each resize reallocates and clears it). */
export function drawSpectrum(f: ParamFrame): void {
  if (f === spectrumOf) return;
  spectrumOf = f;
  const c = el.spectrum;
  if (c.width !== c.clientWidth || c.height !== c.clientHeight) {
    c.width = c.clientWidth;
    c.height = c.clientHeight;
  }
  const { width: w, height: h } = c;
  const g = c.getContext('2d');
  if (!g || !f.bands.length) return;
  g.clearRect(0, 0, w, h);
  const bw = w / f.bands.length;
  f.bands.forEach((b, i) => {
    g.fillStyle = `hsl(${200 + i * 2}, 80%, ${40 + 30 * b}%)`;
    g.fillRect(i * bw + 1, h * (1 - b), bw - 2, h * b);
  });
}
