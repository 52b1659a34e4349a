// Generated from server/api/src/{protocol,params,library}.rs (ts-rs) by `BLESS=1 cargo test -p raybeat-api protocol_typescript`; do not edit.

import type { Mapping, ParamFrame } from './frame';

/** Version of the WebSocket protocol (`hello.v`). */
export const PROTOCOL_VERSION = 1;

/**
 * Client to server.
 */
export type ClientMsg = { "type": "hello", v: number, client?: string, } | { "type": "play", song: string, position: number, } | { "type": "position", t: number, } | { "type": "pause" } | { "type": "seek", t: number, } | { "type": "set_params", scene: string | null, overrides: { [key in string]: number | null }, mappings: Array<Mapping>, reset_mappings: Array<string>, } | { "type": "live_start", sample_rate: number, } | { "type": "live_stop" };

/**
 * Server to client.
 */
export type ServerMsg = { "type": "hello", v: number, server: string, fps: number, frame_version: number, } | { "type": "frame", song: string, playing: boolean, sent_at_ms: number, globals: Array<number>, frame: ParamFrame, } | { "type": "params_changed", params: ParamsView, } | { "type": "analysis_progress", song: string, progress: number, status: string, } | { "type": "library", library: LibraryStatus, } | { "type": "error", code: string, message: string, };

/**
 * What `GET /api/params` returns and `params_changed` carries: the active scene's view.
 */
export type ParamsView = { revision: number, scene: string, overrides: { [key in string]: number }, mappings: { [key in string]: Mapping }, };

/**
 * `PATCH /api/params` and the WebSocket `set_params`: every field optional. An override
 * set to `null` is removed; `reset_mappings` names parameters that go back to their default driver.
 */
export type ParamsPatch = { scene: string | null, overrides: { [key in string]: number | null }, mappings: Array<Mapping>, reset_mappings: Array<string>, };

/**
 * The JSON a client sees for a song (one row of the library list).
 */
export type SongInfo = { id: string,
/**
 * From the file's tags, else its name.
 */
title: string, artist: string | null, album: string | null, track: number | null, kind: "demo" | "library" | "upload",
/**
 * "queued", "analyzing", "ready" or "failed".
 */
status: "queued" | "analyzing" | "ready" | "failed",
/**
 * 0..1 while analysing.
 */
progress: number, duration_s: number | null, sample_rate: number | null, channels: number | null, tempo_bpm: number | null, tempo_confidence: number | null,
/**
 * "A minor"
 */
key: string | null,
/**
 * The key on the Camelot wheel, "8A" (what DJ software shows).
 */
camelot: string | null,
/**
 * "happy", "sad" or "angry".
 */
mood: "happy" | "sad" | "angry" | null, energy: number | null, valence: number | null, beats: number | null, onsets: number | null, error: string | null, audio_url: string, };

/**
 * The library's counts (`GET /api/library`, every page of `GET /api/songs`, the `library`
 * WebSocket message).
 */
export type LibraryStatus = { total: number, ready: number, analyzing: number, queued: number, failed: number,
/**
 * 0..1 over all songs (a song in analysis counts by its fraction).
 */
progress: number, scanning: boolean,
/**
 * Analyses started since the server started (0 after a restart with nothing new).
 */
analysed_since_start: number, };

/**
 * A page of the library list.
 */
export type SongPage = {
/**
 * Songs matching the query (all pages).
 */
total: number, offset: number, limit: number, songs: Array<SongInfo>, library: LibraryStatus, };
