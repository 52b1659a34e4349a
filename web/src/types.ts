// The page's types. The frame and protocol types are generated from the Rust definitions
// (./generated/, by ts-rs; a Rust test fails when the committed files drift: run the
// command named at the top of each file with BLESS=1 to regenerate). Only the catalog's
// shape (shaders/scenes/catalog.json, read as JSON) is written here.

export type { Beat, Camera, Groups, Mapping, Mood, ParamFrame, Visual } from './generated/frame';
export { FRAME_VERSION, NUM_BANDS, WAVEFORM_POINTS } from './generated/frame';
export type { ClientMsg, LibraryStatus, ParamsPatch, ParamsView, ServerMsg, SongInfo, SongPage } from './generated/protocol';
export { PROTOCOL_VERSION } from './generated/protocol';

export interface ParamDef { name: string; min: number; max: number; default: number; unit?: string; description?: string }
export interface SceneDef { name: string; description?: string; params: ParamDef[]; [k: string]: unknown }
export interface Catalog { scenes: SceneDef[]; [k: string]: unknown }
