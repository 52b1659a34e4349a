// TypeScript mirror of server/core/src/frame.rs (ParamFrame, version 1) and the protocol
// messages of docs/protocol.md.

export interface Groups { bass: number; mid: number; high: number; all: number }

export interface ParamFrame {
  version: number;
  index: number;
  time: number;
  bands: number[];
  waveform: number[];
  levels: Groups;
  stereo: [number, number];
  hits: Groups;
  hit_integrals: Groups;
  onset: boolean;
  onset_strength: number;
  onset_times: number[];
  beat: { bpm: number; confidence: number; phase: number; bar_phase: number; index: number; pulse: number; on_beat: boolean; locked: boolean };
  lfos: Record<string, number>;
  mood: { label: string; energy: number; valence: number; probs: [number, number, number]; config_id: number; blend: number };
  visual: { color_shift: number[]; channels: boolean[]; fog: number; flight: number[]; exposure: number; bloom: number; preferred_scenes: string[] };
  scene: string;
  camera: { eye: [number, number, number]; target: [number, number, number]; up: [number, number, number]; fov_y: number };
  params: Record<string, number>;
}

export interface ParamsView {
  revision: number;
  scene: string;
  overrides: Record<string, number>;
  mappings: Record<string, unknown>;
}

export type ServerMsg =
  | { type: 'hello'; v: number; server: string; fps: number; frame_version: number }
  | { type: 'frame'; song: string; playing: boolean; sent_at_ms: number; globals: number[]; frame: ParamFrame }
  | { type: 'params_changed'; params: ParamsView }
  | { type: 'analysis_progress'; song: string; progress: number; status: string }
  | { type: 'error'; code: string; message: string };

export interface SongInfo {
  id: string;
  title: string;
  kind: 'demo' | 'library' | 'upload';
  status: 'analyzing' | 'ready' | 'failed';
  progress: number;
  duration_s: number | null;
  tempo_bpm: number | null;
  mood: { label?: string; energy?: number; valence?: number; key?: string } | null;
  error: string | null;
  audio_url: string;
}

export interface ParamDef { name: string; min: number; max: number; default: number; unit?: string; description?: string }
export interface SceneDef { name: string; description?: string; params: ParamDef[]; [k: string]: unknown }
export interface Catalog { scenes: SceneDef[]; [k: string]: unknown }
