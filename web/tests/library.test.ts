// The library panel's rules, without a DOM or a server (library.ts, timing.ts, keys.ts, and the
// URL api.songs asks for): what the page sends, what it keeps, what it shows.
import { afterEach, describe, expect, it, vi } from 'vitest';
import { api } from '../src/api';
import { isTypingTarget } from '../src/keys';
import {
  PAGE_SIZE,
  SongPager,
  UNKNOWN,
  camelotNumber,
  camelotOf,
  formatBpm,
  formatDuration,
  formatKey,
  formatLibraryStatus,
  formatMood,
  formatStatus,
  formatText,
  pagesFor,
  songsQueryString,
  visibleRange,
} from '../src/library';
import type { LibraryStatus, SongInfo, SongPage } from '../src/library_types';
import { debounce, throttle } from '../src/timing';

const lib: LibraryStatus = { total: 3, ready: 1, analyzing: 1, queued: 0, failed: 1, progress: 0.5, scanning: false, analysed_since_start: 2 };

function song(id: string, over: Partial<SongInfo> = {}): SongInfo {
  return {
    id, title: `title ${id}`, artist: null, album: null, track: null, kind: 'library', status: 'ready', progress: 1,
    duration_s: null, sample_rate: null, channels: null, tempo_bpm: null, tempo_confidence: null, key: null, camelot: null,
    mood: null, energy: null, valence: null, beats: null, onsets: null, error: null, audio_url: `/api/songs/${id}/audio`, ...over,
  };
}

/** A page as the server would answer `req`: rows named `${tag}${row index}`. */
function answer(offset: number, total: number, tag: string, limit = PAGE_SIZE): SongPage {
  const n = Math.max(0, Math.min(limit, total - offset));
  return { total, offset, limit, songs: Array.from({ length: n }, (_, i) => song(`${tag}${offset + i}`)), library: lib };
}

describe('songsQueryString', () => {
  it('encodes q, sort, order, offset and limit', () => {
    expect(songsQueryString({ q: 'daft', sort: 'bpm', order: 'desc', offset: 200, limit: 100 })).toBe('q=daft&sort=bpm&order=desc&offset=200&limit=100');
  });

  it('encodes what a search may hold so the server decodes it back unchanged', () => {
    const q = 'a minor & 8A ünïcode/100%+?#=';
    const qs = songsQueryString({ q, sort: 'key', order: 'asc', offset: 0, limit: 100 });
    expect(qs).not.toMatch(/[ #?]/); // nothing that would end the query or the URL
    expect(qs.split('&')).toHaveLength(5); // the & in the search is escaped
    const back = new URLSearchParams(qs);
    expect(back.get('q')).toBe(q);
    expect([...back.keys()]).toEqual(['q', 'sort', 'order', 'offset', 'limit']);
  });

  it('leaves out an empty or blank search and trims the rest', () => {
    expect(songsQueryString({ q: '', sort: 'title', order: 'asc', offset: 0, limit: 100 })).toBe('sort=title&order=asc&offset=0&limit=100');
    expect(songsQueryString({ q: '   ' })).toBe('');
    expect(new URLSearchParams(songsQueryString({ q: '  sad  ' })).get('q')).toBe('sad');
  });

  it('clamps offset and limit to what the server accepts', () => {
    const p = (o: number, l: number) => new URLSearchParams(songsQueryString({ offset: o, limit: l }));
    expect(p(-5, 1000).get('offset')).toBe('0');
    expect(p(-5, 1000).get('limit')).toBe('500');
    expect(p(12.7, 0).get('offset')).toBe('12');
    expect(p(12.7, 0).get('limit')).toBe('1');
    expect(p(NaN, NaN).get('offset')).toBe('0');
  });
});

describe('api', () => {
  afterEach(() => vi.unstubAllGlobals());

  it('songs() asks GET /api/songs with the query string and returns the page', async () => {
    const page = answer(0, 1, 's');
    const fetch = vi.fn(async () => new Response(JSON.stringify(page), { status: 200 }));
    vi.stubGlobal('fetch', fetch);
    expect(await api.songs({ q: 'a b', sort: 'artist', order: 'asc', offset: 100, limit: 100 })).toEqual(page);
    expect(fetch).toHaveBeenCalledWith('/api/songs?q=a+b&sort=artist&order=asc&offset=100&limit=100');
  });

  it('turns the server error body into the error message', async () => {
    const body = { error: { code: 'bad_request', message: 'unknown sort "colour"' } };
    vi.stubGlobal('fetch', vi.fn(async () => new Response(JSON.stringify(body), { status: 400, statusText: 'Bad Request' })));
    await expect(api.songs({ sort: 'title' })).rejects.toThrow('unknown sort "colour"');
  });

  it('library() and rescan() call their endpoints', async () => {
    const fetch = vi.fn(async () => new Response(JSON.stringify(lib), { status: 202 }));
    vi.stubGlobal('fetch', fetch);
    expect(await api.library()).toEqual(lib);
    expect(await api.rescan()).toEqual(lib);
    expect(fetch.mock.calls).toEqual([['/api/library'], ['/api/library/rescan', { method: 'POST' }]]);
  });
});

describe('visible range', () => {
  it('covers the rows in view plus the overscan, clamped to the list', () => {
    expect(visibleRange(0, 260, 26, 10000, 5)).toEqual({ first: 0, last: 15 });
    expect(visibleRange(2600, 260, 26, 10000, 5)).toEqual({ first: 95, last: 115 });
    expect(visibleRange(2613, 260, 26, 10000, 0)).toEqual({ first: 100, last: 111 }); // a half row at each end
    expect(visibleRange(26 * 9990, 260, 26, 10000, 5)).toEqual({ first: 9985, last: 10000 });
  });

  it('handles an empty list, elastic over-scroll and a list shorter than the view', () => {
    expect(visibleRange(0, 500, 26, 0)).toEqual({ first: 0, last: 0 });
    expect(visibleRange(-40, 260, 26, 100, 0)).toEqual({ first: 0, last: 10 });
    expect(visibleRange(0, 1000, 26, 3)).toEqual({ first: 0, last: 3 });
    expect(visibleRange(99999, 260, 26, 3, 0)).toEqual({ first: 3, last: 3 });
  });

  it('maps a row range to the pages holding it', () => {
    expect(pagesFor(0, 15)).toEqual([0]);
    expect(pagesFor(95, 115)).toEqual([0, 1]);
    expect(pagesFor(100, 200)).toEqual([1]);
    expect(pagesFor(10, 10)).toEqual([]);
  });
});

describe('SongPager', () => {
  it('asks for the first page only until the total is known, then for the pages in view', () => {
    const p = new SongPager();
    const [first, ...none] = p.request(0, 5000);
    expect(none).toEqual([]);
    expect(first.query).toEqual({ q: '', sort: 'title', order: 'asc', offset: 0, limit: 100 });
    expect(p.request(0, 30)).toEqual([]); // already on its way
    expect(p.accept(first, answer(0, 1234, 'a'))).toBe(true);
    expect(p.total).toBe(1234);
    expect(p.library).toEqual(lib);
    expect(p.row(0)?.id).toBe('a0');
    const more = p.request(95, 215);
    expect(more.map((r) => r.query.offset)).toEqual([100, 200]);
    expect(p.request(1200, 99999).map((r) => r.page)).toEqual([12]); // not past the total
  });

  it('drops the answer to an older search that arrives after the newer one', () => {
    const p = new SongPager();
    p.setSearch('da');
    const [older] = p.request(0, 30);
    p.setSearch('daft');
    const [newer] = p.request(0, 30);
    expect(newer.seq).toBeGreaterThan(older.seq);
    expect(newer.query.q).toBe('daft');
    expect(p.accept(newer, answer(0, 2, 'daft'))).toBe(true);
    expect(p.accept(older, answer(0, 50, 'da'))).toBe(false);
    expect(p.total).toBe(2);
    expect(p.row(0)?.id).toBe('daft0');
    expect(p.row(2)).toBeUndefined();
  });

  it('drops an older search answer arriving first too, and keeps waiting for the newer one', () => {
    const p = new SongPager();
    const [older] = p.request(0, 30);
    p.setSort('bpm');
    expect(p.accept(older, answer(0, 9, 'title'))).toBe(false);
    expect(p.total).toBeNull();
    const [newer] = p.request(0, 30);
    expect(newer.query).toMatchObject({ sort: 'bpm', order: 'asc', offset: 0 });
  });

  it('keeps the newest answer for a page when refreshes of it come back out of order', () => {
    const p = new SongPager();
    const [a] = p.request(0, 30);
    p.accept(a, answer(0, 10, 'a'));
    p.invalidate();
    const [b] = p.request(0, 30);
    p.invalidate();
    const [c] = p.request(0, 30);
    expect(c.seq).toBeGreaterThan(b.seq);
    expect(p.accept(c, answer(0, 11, 'c'))).toBe(true);
    expect(p.accept(b, answer(0, 10, 'b'))).toBe(false);
    expect(p.row(0)?.id).toBe('c0');
    expect(p.total).toBe(11);
  });

  it('shows held rows while a refresh is on its way, and refetches once per invalidation', () => {
    const p = new SongPager();
    const [a] = p.request(0, 30);
    p.accept(a, answer(0, 10, 'a'));
    expect(p.request(0, 30)).toEqual([]); // fresh
    p.invalidate();
    const [b] = p.request(0, 30);
    expect(b.page).toBe(0);
    expect(p.row(0)?.id).toBe('a0');
    expect(p.request(0, 30)).toEqual([]); // the refresh is in flight
  });

  it('fetches again after a failure, and says whether the failure was for the current search', () => {
    const p = new SongPager();
    const [a] = p.request(0, 30);
    expect(p.fail(a)).toBe(true);
    const [b] = p.request(0, 30);
    expect(b.page).toBe(0);
    p.setSearch('x');
    expect(p.fail(b)).toBe(false);
  });

  it('flips the order when sorting by the same column again, starts ascending on another', () => {
    const p = new SongPager();
    expect([p.sort, p.order]).toEqual(['title', 'asc']);
    p.setSort('title');
    expect([p.sort, p.order]).toEqual(['title', 'desc']);
    p.setSort('title');
    expect(p.order).toBe('asc');
    p.setSort('title');
    p.setSort('key');
    expect([p.sort, p.order]).toEqual(['key', 'asc']);
  });

  it('does not reset for the same search with other spacing', () => {
    const p = new SongPager();
    expect(p.setSearch('  ')).toBe(false);
    expect(p.setSearch('sad ')).toBe(true);
    expect(p.setSearch(' sad')).toBe(false);
  });

  it('drops pages past a total that shrank', () => {
    const p = new SongPager();
    const [a] = p.request(0, 10);
    p.accept(a, answer(0, 250, 'a'));
    const reqs = p.request(195, 215);
    reqs.forEach((r) => p.accept(r, answer(r.query.offset, 250, 'a')));
    expect(p.row(210)?.id).toBe('a210');
    p.invalidate();
    const [again] = p.request(0, 10);
    p.accept(again, answer(0, 150, 'b'));
    expect(p.total).toBe(150);
    expect(p.row(210)).toBeUndefined();
    expect(p.row(120)?.id).toBe('a120'); // still held, and refetched when in view
  });

  it('patches progress into a held row and tells a status change from a progress step', () => {
    const p = new SongPager();
    const [a] = p.request(0, 10);
    p.accept(a, { ...answer(0, 1, 'a'), songs: [song('a0', { status: 'queued', progress: 0 })] });
    expect(p.patchProgress('a0', 0.1, 'analyzing')).toBe('status');
    expect(p.patchProgress('a0', 0.43, 'analyzing')).toBe('progress');
    expect(p.find('a0')).toMatchObject({ status: 'analyzing', progress: 0.43 });
    expect(p.patchProgress('elsewhere', 0.5, 'analyzing')).toBe('absent');
  });
});

describe('formatting', () => {
  it('duration as m:ss (h:mm:ss from an hour), unknown as a dash', () => {
    expect(formatDuration(null)).toBe(UNKNOWN);
    expect(formatDuration(undefined)).toBe(UNKNOWN);
    expect(formatDuration(NaN)).toBe(UNKNOWN);
    expect(formatDuration(-1)).toBe(UNKNOWN);
    expect(formatDuration(0)).toBe('0:00');
    expect(formatDuration(59.6)).toBe('1:00');
    expect(formatDuration(185.2)).toBe('3:05');
    expect(formatDuration(3725)).toBe('1:02:05');
  });

  it('BPM with one decimal, none or zero as a dash', () => {
    expect(formatBpm(128)).toBe('128.0');
    expect(formatBpm(127.46)).toBe('127.5');
    expect(formatBpm(null)).toBe(UNKNOWN);
    expect(formatBpm(0)).toBe(UNKNOWN);
  });

  it('key as Camelot then name, from whatever is known', () => {
    expect(formatKey('8A', 'A minor')).toBe('8A A minor');
    expect(formatKey(null, 'A minor')).toBe('8A A minor'); // the code derived from the name
    expect(formatKey('8A', null)).toBe('8A');
    expect(formatKey(null, 'Lydian-ish')).toBe('Lydian-ish');
    expect(formatKey(null, null)).toBe(UNKNOWN);
    expect(formatKey('', '')).toBe(UNKNOWN);
  });

  it('Camelot codes of the 24 keys, sharps and flats alike', () => {
    expect(camelotOf('C major')).toBe('8B');
    expect(camelotOf('A minor')).toBe('8A');
    expect(camelotOf('B major')).toBe('1B');
    expect(camelotOf('G# minor')).toBe('1A');
    expect(camelotOf('Ab minor')).toBe('1A');
    expect(camelotOf('Db major')).toBe('3B');
    expect(camelotOf('F# minor')).toBe('11A');
    expect(camelotOf('e minor')).toBe('9A');
    expect(camelotOf('E major')).toBe('12B');
    expect(camelotOf(null)).toBeNull();
    expect(camelotOf('H minor')).toBeNull();
    const all = ['C', 'C#', 'D', 'D#', 'E', 'F', 'F#', 'G', 'G#', 'A', 'A#', 'B'].flatMap((n) => [`${n} major`, `${n} minor`]).map(camelotOf);
    expect(new Set(all).size).toBe(24);
    expect(camelotNumber('12B')).toBe(12);
    expect(camelotNumber('8a')).toBe(8);
    expect(camelotNumber('13A')).toBeNull();
    expect(camelotNumber(null)).toBeNull();
  });

  it('mood and text, unknown as a dash', () => {
    expect(formatMood('sad')).toBe('sad');
    expect(formatMood(null)).toBe(UNKNOWN);
    expect(formatText(null)).toBe(UNKNOWN);
    expect(formatText('  ')).toBe(UNKNOWN);
    expect(formatText('Daft Punk')).toBe('Daft Punk');
  });

  it('status: queued, analyzing with its percentage, failed with the error as tooltip', () => {
    expect(formatStatus({ status: 'queued', progress: 0, error: null }).text).toBe('queued');
    expect(formatStatus({ status: 'analyzing', progress: 0.437, error: null })).toEqual({ text: 'analyzing 43%', tooltip: 'being analysed', progress: 0.437 });
    expect(formatStatus({ status: 'analyzing', progress: NaN, error: null }).text).toBe('analyzing 0%');
    expect(formatStatus({ status: 'failed', progress: 0.2, error: 'unsupported codec' })).toMatchObject({ text: 'failed', tooltip: 'unsupported codec' });
    expect(formatStatus({ status: 'failed', progress: 0, error: null }).tooltip).toMatch(/failed/);
    expect(formatStatus({ status: 'ready', progress: 1, error: null }).progress).toBeNull();
  });

  it('the library line: ready N of M, then only the counts that are not zero', () => {
    expect(formatLibraryStatus(null)).toBe('library …');
    expect(formatLibraryStatus({ total: 1234, ready: 812, analyzing: 2, queued: 417, failed: 3, progress: 0.667, scanning: true, analysed_since_start: 815 })).toBe('ready 812 of 1234 · analyzing 2 · queued 417 · failed 3 · 66% · scanning folder…');
    expect(formatLibraryStatus({ total: 5, ready: 5, analyzing: 0, queued: 0, failed: 0, progress: 1, scanning: false, analysed_since_start: 0 })).toBe('ready 5 of 5');
  });
});

describe('keys', () => {
  it('counts inputs, selects, text areas and editable content as typing', () => {
    expect(isTypingTarget({ tagName: 'INPUT' })).toBe(true);
    expect(isTypingTarget({ tagName: 'select' })).toBe(true);
    expect(isTypingTarget({ tagName: 'TEXTAREA' })).toBe(true);
    expect(isTypingTarget({ tagName: 'DIV', isContentEditable: true })).toBe(true);
    expect(isTypingTarget({ tagName: 'BUTTON' })).toBe(false);
    expect(isTypingTarget({ tagName: 'BODY', isContentEditable: false })).toBe(false);
    expect(isTypingTarget(null)).toBe(false);
  });
});

describe('timing', () => {
  afterEach(() => vi.useRealTimers());

  it('debounce runs once with the last value, 150 ms after the last call; flush runs it now', () => {
    vi.useFakeTimers();
    const f = vi.fn();
    const d = debounce(f, 150);
    d('d');
    vi.advanceTimersByTime(100);
    d('da');
    vi.advanceTimersByTime(100);
    d('daf');
    vi.advanceTimersByTime(149);
    expect(f).not.toHaveBeenCalled();
    vi.advanceTimersByTime(1);
    expect(f.mock.calls).toEqual([['daf']]);
    d('x');
    d.flush();
    expect(f.mock.calls).toEqual([['daf'], ['x']]);
    vi.advanceTimersByTime(500);
    expect(f).toHaveBeenCalledTimes(2);
    d('y');
    d.cancel();
    vi.advanceTimersByTime(500);
    expect(f).toHaveBeenCalledTimes(2);
  });

  it('throttle runs at once, then at most every 500 ms, with one trailing call', () => {
    vi.useFakeTimers();
    const f = vi.fn();
    const t = throttle(f, 500);
    t();
    expect(f).toHaveBeenCalledTimes(1);
    for (let i = 0; i < 10; i++) {
      vi.advanceTimersByTime(40);
      t();
    }
    expect(f).toHaveBeenCalledTimes(1);
    vi.advanceTimersByTime(99);
    expect(f).toHaveBeenCalledTimes(1);
    vi.advanceTimersByTime(1);
    expect(f).toHaveBeenCalledTimes(2); // 500 ms after the first
    vi.advanceTimersByTime(2000);
    expect(f).toHaveBeenCalledTimes(2); // nothing asked since
    t();
    expect(f).toHaveBeenCalledTimes(3);
  });
});
