// REST calls (see /api/openapi.json).

import { songsQueryString, type SongQuery } from './library';
import type { LibraryStatus, SongDetail, SongInfo, SongPage } from './library_types';
import type { Catalog, ParamsPatch, ParamsView } from './types';

async function check(res: Response): Promise<Response> {
  if (res.ok) return res;
  let message = `${res.status} ${res.statusText}`;
  try {
    const body = await res.json();
    if (body?.error?.message) message = body.error.message;
  } catch {
    /* not JSON */
  }
  throw new Error(message);
}

/** Where a song's audio is (the server's `audio_url`), for a song known only by its id. */
export const songAudioUrl = (id: string): string => `/api/songs/${encodeURIComponent(id)}/audio`;

export const api = {
  /** One page of the library: the songs matching `q`, sorted, from `offset`. */
  songs: async (query: Partial<SongQuery> = {}): Promise<SongPage> => (await check(await fetch(`/api/songs?${songsQueryString(query)}`))).json(),
  song: async (id: string): Promise<SongDetail> => (await check(await fetch(`/api/songs/${encodeURIComponent(id)}`))).json(),
  library: async (): Promise<LibraryStatus> => (await check(await fetch('/api/library'))).json(),
  /** Starts a scan of the music folder; the answer (202) is the status as the scan starts. */
  rescan: async (): Promise<LibraryStatus> => (await check(await fetch('/api/library/rescan', { method: 'POST' }))).json(),
  scenes: async (): Promise<Catalog> => (await check(await fetch('/api/scenes'))).json(),
  // the FPGA scene table (rtl/scenes/scenes.json); web/src/fpga.ts types and checks it
  fpgaScenes: async (): Promise<unknown> => (await check(await fetch('/api/fpga/scenes'))).json(),
  params: async (): Promise<ParamsView> => (await check(await fetch('/api/params'))).json(),
  patchParams: async (patch: Partial<ParamsPatch>): Promise<ParamsView> =>
    (await check(await fetch('/api/params', { method: 'PATCH', headers: { 'content-type': 'application/json' }, body: JSON.stringify(patch) }))).json(),
  upload: async (file: File): Promise<SongInfo> => {
    const form = new FormData();
    form.append('file', file, file.name);
    return (await check(await fetch('/api/songs', { method: 'POST', body: form }))).json();
  },
  deleteSong: async (id: string): Promise<void> => {
    await check(await fetch(`/api/songs/${encodeURIComponent(id)}`, { method: 'DELETE' }));
  },
};
