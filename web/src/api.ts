// REST calls (see /api/openapi.json).

import type { Catalog, ParamsPatch, ParamsView, SongInfo } from './types';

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

export const api = {
  songs: async (): Promise<SongInfo[]> => (await check(await fetch('/api/songs'))).json(),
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
