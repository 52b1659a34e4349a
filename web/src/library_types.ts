// The library API's shapes. SongInfo, SongPage and the library counts are generated from the
// Rust definitions (server/api/src/library.rs, ./generated/protocol.ts); the names below are
// the page's views of them and the query's vocabulary (server/store/src/query.rs).

import type { ServerMsg, SongInfo } from './generated/protocol';

export type { LibraryStatus, SongInfo, SongPage } from './generated/protocol';
export type SongKind = SongInfo['kind'];
export type SongStatus = SongInfo['status'];
export type MoodLabel = NonNullable<SongInfo['mood']>;

/** `GET /api/songs/{id}`: the row plus the song's full mood (its timeline), when analysed. */
export interface SongDetail extends SongInfo {
  mood_detail: unknown;
  beat_times: number[] | null;
  downbeat_times: number[] | null;
}

export type SortKey = 'title' | 'artist' | 'album' | 'bpm' | 'key' | 'mood' | 'duration' | 'added';
export type SortOrder = 'asc' | 'desc';

/** The `library` WebSocket message, sent at most twice a second while the library changes. */
export type LibraryMsg = Extract<ServerMsg, { type: 'library' }>;
