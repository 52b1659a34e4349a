// raybeat page: straight-line set-up, then one animation loop.
import { api, songAudioUrl } from './api';
import { initGpu } from './gpu';
import { FrameSocket } from './net';
import { Player } from './player';
import { createRenderer, setRenderScale, type Renderer } from './renderer';
import { LADDER, QualityController } from './quality';
import { fpgaSceneFor, loadFpgaScenes, startFpgaView, type FpgaSceneTable, type FpgaViewState } from './fpga';
import { isTypingTarget } from './keys';
import { LibraryView } from './library_view';
import { startMic } from './mic';
import type { Catalog, ParamsView } from './types';
import { drawSpectrum, el, renderParams, renderScenes, showGpuError, toast, trackBarHeight, updateReadouts } from './ui';

const wsUrl = `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/api/ws`;
let catalog: Catalog = { scenes: [] };
let params: ParamsView | undefined;
let renderer: Renderer | undefined;
let stopMic: (() => void) | undefined;
let stopFpga: (() => void) | undefined;
let fpgaScene = '';
let fpgaView: FpgaViewState | undefined;
// The FPGA scene table, fetched once at start-up; if that failed, the error the FPGA view shows.
let fpgaScenes: FpgaSceneTable | Error = new Error('the FPGA scene table is not loaded yet');

// Connects the FPGA view to the FPGA scene beside the page's scene, or shows why it cannot.
const startFpga = () => {
  if (fpgaScenes instanceof Error) {
    el.fpgaStats.textContent = `FPGA model: ${fpgaScenes.message}`;
    return;
  }
  fpgaScene = fpgaSceneFor(fpgaScenes, params?.scene);
  const view = startFpgaView(fpgaScene, el.fpgaCanvas, el.fpgaStats, { songTime: () => player.displayTime(), size: new URLSearchParams(location.search).get('fpga_size') });
  fpgaView = view.state;
  stopFpga = view.stop;
};

// The library panel (library_view.ts): a click on a row plays that song.
const library = new LibraryView(el.library, {
  onPlay: (s) => selectSong(s.id, true),
  onError: (message) => toast(message),
  onToggle: (open) => {
    el.libraryToggle.classList.toggle('on', open);
    el.libraryToggle.setAttribute('aria-expanded', String(open));
  },
});
const refreshSongs = () => library.refresh();

const showParams = () => {
  const scene = catalog.scenes.find((s) => s.name === params?.scene);
  if (scene && params) {
    renderScenes(catalog, scene.name);
    renderParams(scene, params, (name, v) => void api.patchParams({ overrides: { [name]: v } }).catch((e) => toast(String(e))));
  }
};

const socket = new FrameSocket(wsUrl, {
  onParams: (p) => {
    params = p;
    showParams();
    // An open FPGA view follows the scene: reconnect when the FPGA scene beside it changes.
    if (stopFpga && !(fpgaScenes instanceof Error) && fpgaSceneFor(fpgaScenes, p.scene) !== fpgaScene) {
      stopFpga();
      startFpga();
    }
  },
  onProgress: (song, progress, status) => library.onProgress(song, progress, status),
  onLibrary: (l) => library.setLibrary(l),
  onError: (code, message) => toast(`${code}: ${message}`),
  onStatus: (up) => !up && toast('connection to the server lost, retrying…'),
});
const player = new Player(el.audio, (t) => socket.send({ type: 'position', t }));

// Plays song `id` (a library row, an upload, or the demo at start-up). The song need not be on
// a page the panel has fetched, nor analysed yet: its audio URL follows from its id, and the
// server starts frames once the analysis reaches the play position.
const selectSong = (id: string, autoplay: boolean) => {
  const s = library.song(id);
  player.load(id, s?.audio_url ?? songAudioUrl(id));
  socket.play(id, 0);
  socket.send({ type: 'pause' });
  library.setCurrent(id);
  showNowPlaying(id, s?.title);
  // A song whose audio the browser cannot decode says so instead of an unhandled rejection.
  if (autoplay) el.audio.play().catch((e: unknown) => toast(`cannot play ${s?.title ?? id}: ${e instanceof Error ? e.message : e}`));
};
const showNowPlaying = (id: string, title: string | undefined) => {
  el.nowPlaying.textContent = title ?? '';
  el.nowPlaying.title = title ? `Playing: ${title}` : '';
  if (title === undefined) {
    void api.song(id).then((d) => player.song === id && showNowPlaying(id, d.title ?? ''), () => undefined);
  }
};

const togglePlay = () => (el.audio.paused ? void el.audio.play() : el.audio.pause());
el.audio.onplay = () => {
  el.play.textContent = '❚❚';
  if (player.song) socket.send({ type: 'play', song: player.song, position: el.audio.currentTime });
};
el.audio.onpause = () => {
  el.play.textContent = '▶';
  socket.send({ type: 'pause' });
};
el.audio.onseeked = () => socket.send({ type: 'seek', t: el.audio.currentTime });
el.play.onclick = togglePlay;
el.seek.oninput = () => (el.audio.currentTime = Number(el.seek.value) * (el.audio.duration || 0));
el.libraryToggle.onclick = () => library.toggle();
el.scenes.onchange = () => void api.patchParams({ scene: el.scenes.value }).catch((e) => toast(String(e)));
el.offset.oninput = () => {
  player.offset = Number(el.offset.value);
  el.offsetValue.textContent = `${player.offset.toFixed(2)} s`;
};
el.full.onclick = () => (document.fullscreenElement ? void document.exitFullscreen() : void document.documentElement.requestFullscreen());
el.panelToggle.onclick = () => (el.panel.hidden = !el.panel.hidden);

const upload = async (file: File) => {
  toast(`uploading ${file.name}…`);
  try {
    const info = await api.upload(file);
    refreshSongs();
    toast(`${file.name} added; analysing`);
    selectSong(info.id, false);
  } catch (e) {
    toast(`${file.name}: ${e instanceof Error ? e.message : e}`);
  }
};
el.upload.onchange = () => el.upload.files?.[0] && void upload(el.upload.files[0]);
window.ondragover = (e) => {
  e.preventDefault();
  el.dropHint.hidden = false;
};
window.ondragleave = () => (el.dropHint.hidden = true);
window.ondrop = (e) => {
  e.preventDefault();
  el.dropHint.hidden = true;
  const f = e.dataTransfer?.files?.[0];
  if (f) void upload(f);
};

el.mic.onclick = async () => {
  if (stopMic) {
    stopMic();
    stopMic = undefined;
    socket.send({ type: 'live_stop' });
    el.mic.classList.remove('on');
    return;
  }
  try {
    const mic = await startMic((pcm) => socket.sendPcm(pcm));
    el.audio.pause();
    socket.frames.clear();
    socket.send({ type: 'live_start', sample_rate: mic.sampleRate });
    stopMic = mic.stop;
    el.mic.classList.add('on');
  } catch (e) {
    toast(`microphone: ${e instanceof Error ? e.message : e}`);
  }
};
el.fpga.onclick = () => {
  if (!el.fpgaView.hidden) {
    stopFpga?.();
    stopFpga = undefined;
    el.fpgaView.hidden = true;
  } else {
    el.fpgaView.hidden = false;
    startFpga();
  }
};

window.onkeydown = (e) => {
  // Typing (the library search above all) and the browser's own chords (Ctrl+L) are not shortcuts.
  if (isTypingTarget(e.target) || e.ctrlKey || e.metaKey || e.altKey) return;
  const scenes = catalog.scenes.map((s) => s.name);
  const i = scenes.indexOf(params?.scene ?? '');
  if (e.key === ' ') togglePlay();
  else if (e.key === 'ArrowRight') el.audio.currentTime += 5;
  else if (e.key === 'ArrowLeft') el.audio.currentTime = Math.max(0, el.audio.currentTime - 5);
  else if (e.key === 'f') el.full.click();
  else if (e.key === 'p') el.panelToggle.click();
  else if (e.key === 'l') library.toggle();
  else if (e.key === 'm') el.mic.click();
  else if (e.key === 'g') el.fpga.click();
  else if (e.key === 's' && scenes.length) void api.patchParams({ scene: scenes[(i + 1) % scenes.length] });
  else if (/^[1-9]$/.test(e.key) && scenes[Number(e.key) - 1]) void api.patchParams({ scene: scenes[Number(e.key) - 1] });
  else return;
  e.preventDefault();
};

// Start-up: catalog and the FPGA scene table first, the GPU in parallel; a missing GPU
// still leaves the UI, a missing FPGA table only the FPGA view (it shows the error). The
// library's counts come on their own: the panel fetches its rows when it opens.
trackBarHeight();
void api.library().then((l) => library.setLibrary(l), (e: unknown) => console.error('library:', e));
const [cat, fpgaTable] = await Promise.all([api.scenes(), loadFpgaScenes().catch((e: unknown) => (e instanceof Error ? e : new Error(String(e))))]);
catalog = cat;
fpgaScenes = fpgaTable;
if (fpgaScenes instanceof Error) console.error(fpgaScenes.message);
params = await api.params();
showParams();
selectSong('demo', false);
try {
  renderer = await createRenderer(await initGpu(el.view, (why) => showGpuError(why)), el.view, catalog);
} catch (e) {
  showGpuError(e instanceof Error ? e.message : String(e));
}

// The quality controller holds the target frame rate (`?fps=30` sets it; `?min_fps=12` the rate
// it shrinks the render scale below the coarsest level for; `?quality=high`
// pins a level, e.g. for screenshots) by moving along the ladder in quality.ts.
const query = new URLSearchParams(location.search);
const quality = new QualityController({ target: Number(query.get('fps')) || 60, ...(Number(query.get('min_fps')) > 0 ? { minFps: Number(query.get('min_fps')) } : {}) });
const pinned = LADDER.findIndex((l) => l.name === query.get('quality'));
if (pinned >= 0) quality.index = pinned;
const applyQuality = () => {
  setRenderScale(quality.scale);
  if (renderer) renderer.level = quality.level;
};
applyQuality();
let fpsCount = 0;
let fpsShown = 0;
let fpsSince = performance.now();
if (renderer) {
  renderer.onFrameDone = (gpuMs, at) => {
    fpsCount++;
    if (pinned < 0 && quality.frame(at, gpuMs)) applyQuality();
  };
}
const loop = (now: number) => {
  player.tick(now);
  const d = socket.frames.at(player.displayTime());
  if (d) {
    const frame = d.frame;
    if (renderer) {
      try {
        renderer.draw(frame, d.globals);
        if (renderer.compiling) quality.restart();
      } catch (e) {
        // A pipeline that failed to compile: say so and keep the rest of the page running
        // (the loop below must go on: audio, readouts, the FPGA view).
        showGpuError(e instanceof Error ? e.message : String(e));
        renderer = undefined;
      }
    } else fpsCount++;
    drawSpectrum(frame);
    if (now - fpsSince > 1000) {
      fpsShown = (fpsCount * 1000) / (now - fpsSince);
      fpsCount = 0;
      fpsSince = now;
    }
    updateReadouts(frame, el.audio.duration, fpsShown, socket.lagMs, renderer ? `${quality.level.name} ×${+quality.scale.toFixed(2)}` : '');
  }
  requestAnimationFrame(loop);
};
requestAnimationFrame(loop);

// Hooks for the browser test (tests/browser.test.ts) and for people poking in the console.
Object.assign(window, { raybeat: { socket, player, get renderer() { return renderer; }, get fpga() { return fpgaView; }, selectSong, refreshSongs, library, setRenderScale, quality } });
