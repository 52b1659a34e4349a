// The library API's shapes (issue 18, /work/notes/issue18-contract.md), written by hand until
// the Rust side exports them through ts-rs into ./generated/; then this file re-exports those.

export type SongKind = 'demo' | 'library' | 'upload';
export type SongStatus = 'queued' | 'analyzing' | 'ready' | 'failed';
export type MoodLabel = 'happy' | 'sad' | 'angry';

/** One song as `GET /api/songs` lists it (one row of the library panel). */
export interface SongInfo {
  id: string;
  title: string;
  artist: string | null;
  album: string | null;
  track: number | null;
  kind: SongKind;
  status: SongStatus;
  /** 0..1 while analysing. */
  progress: number;
  duration_s: number | null;
  sample_rate: number | null;
  channels: number | null;
  tempo_bpm: number | null;
  tempo_confidence: number | null;
  /** "A minor" */
  key: string | null;
  /** "8A": what DJ software shows */
  camelot: string | null;
  mood: MoodLabel | null;
  energy: number | null;
  valence: number | null;
  beats: number | null;
  onsets: number | null;
  error: string | null;
  /** "/api/songs/<id>/audio" */
  audio_url: string;
}

/** `GET /api/songs/{id}`: the row plus the song's full mood (its timeline), when analysed. */
export interface SongDetail extends SongInfo {
  mood_detail: unknown;
}

/** Counts over the whole library, whatever the page's search. */
export interface LibraryStatus {
  total: number;
  ready: number;
  analyzing: number;
  queued: number;
  failed: number;
  /** 0..1 over the whole library */
  progress: number;
  /** a folder scan is running */
  scanning: boolean;
}

/** One page of `GET /api/songs?q=&sort=&order=&offset=&limit=`. */
export interface SongPage {
  /** songs matching q, not just this page */
  total: number;
  offset: number;
  limit: number;
  songs: SongInfo[];
  library: LibraryStatus;
}

export type SortKey = 'title' | 'artist' | 'album' | 'bpm' | 'key' | 'mood' | 'duration' | 'added';
export type SortOrder = 'asc' | 'desc';

/** The new WebSocket message, sent at most twice a second while the library changes. */
export interface LibraryMsg {
  type: 'library';
  library: LibraryStatus;
}
