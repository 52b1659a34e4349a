// The library panel's logic without a DOM: the query string of GET /api/songs, how a row's
// values read, which rows a scroll position shows, and which pages of 100 to fetch for them.
// library_view.ts draws it; tests/library.test.ts tests it in node.

import type { LibraryStatus, SongInfo, SongPage, SongStatus, SortKey, SortOrder } from './library_types';

/** Rows per request: a screenful or two, and far under the server's limit of 500. */
export const PAGE_SIZE = 100;
export const MAX_LIMIT = 500;
/** Pixel height of one row; the view sets it as --row-h so the CSS draws what the maths assumes. */
export const ROW_HEIGHT = 26;
/** What a value the analysis has not produced (or could not) reads as. */
export const UNKNOWN = '–';

export interface SongQuery {
  q: string;
  sort: SortKey;
  order: SortOrder;
  offset: number;
  limit: number;
}

/** `q=…&sort=…&order=…&offset=…&limit=…`; an empty search is left out (the server reads it as all),
 * offset and limit are clamped to what the server accepts rather than earning a 400. */
export function songsQueryString(query: Partial<SongQuery>): string {
  const p = new URLSearchParams();
  const q = query.q?.trim();
  if (q) p.set('q', q);
  if (query.sort) p.set('sort', query.sort);
  if (query.order) p.set('order', query.order);
  if (query.offset !== undefined) p.set('offset', String(Math.max(0, Math.floor(query.offset) || 0)));
  if (query.limit !== undefined) p.set('limit', String(Math.min(MAX_LIMIT, Math.max(1, Math.floor(query.limit) || 1))));
  return p.toString();
}

const known = (x: number | null | undefined): x is number => typeof x === 'number' && Number.isFinite(x);

/** m:ss, or h:mm:ss from an hour (DJ mixes are that long). */
export function formatDuration(seconds: number | null | undefined): string {
  if (!known(seconds) || seconds < 0) return UNKNOWN;
  const s = Math.round(seconds);
  const ss = String(s % 60).padStart(2, '0');
  const m = Math.floor(s / 60);
  return m >= 60 ? `${Math.floor(m / 60)}:${String(m % 60).padStart(2, '0')}:${ss}` : `${m}:${ss}`;
}

/** One decimal, like the tempo readout in the bar; 0 means the tracker found no tempo. */
export function formatBpm(bpm: number | null | undefined): string {
  return known(bpm) && bpm > 0 ? bpm.toFixed(1) : UNKNOWN;
}

// Camelot wheel: the number is the position on the circle of fifths, A minor, B major.
// Used only when the server sent a key but no camelot code (it is meant to send both).
const MAJOR = ['B', 'F#', 'C#', 'G#', 'D#', 'A#', 'F', 'C', 'G', 'D', 'A', 'E'];
const MINOR = ['G#', 'D#', 'A#', 'F', 'C', 'G', 'D', 'A', 'E', 'B', 'F#', 'C#'];
const FLAT_TO_SHARP: Record<string, string> = { Db: 'C#', Eb: 'D#', Gb: 'F#', Ab: 'G#', Bb: 'A#', Cb: 'B', Fb: 'E', 'E#': 'F', 'B#': 'C' };

/** "A minor" -> "8A", "Db major" -> "3B"; null for anything else. */
export function camelotOf(key: string | null | undefined): string | null {
  const m = /^\s*([A-Ga-g])([#b♯♭]?)\s*(major|minor|maj|min)\s*$/i.exec(key ?? '');
  if (!m) return null;
  const accidental = m[2].replace('♯', '#').replace('♭', 'b');
  const name = m[1].toUpperCase() + accidental;
  const note = FLAT_TO_SHARP[name] ?? name;
  const minor = m[3].toLowerCase().startsWith('min');
  const i = (minor ? MINOR : MAJOR).indexOf(note);
  return i < 0 ? null : `${i + 1}${minor ? 'A' : 'B'}`;
}

/** "8A A minor": the Camelot code DJs mix by, then the name; either alone if that is all there is. */
export function formatKey(camelot: string | null | undefined, key: string | null | undefined): string {
  const text = [camelot || camelotOf(key), key].filter(Boolean).join(' ');
  return text || UNKNOWN;
}

/** 1..12 from "8A" (the view colours keys by their place on the wheel), else null. */
export function camelotNumber(camelot: string | null | undefined): number | null {
  const m = /^(1[0-2]|[1-9])[AB]$/i.exec(camelot ?? '');
  return m ? Number(m[1]) : null;
}

export function formatMood(mood: string | null | undefined): string {
  return mood || UNKNOWN;
}

export function formatText(s: string | null | undefined): string {
  return s?.trim() || UNKNOWN;
}

/** The status cell: its text, its tooltip (a failure's error) and the bar to draw (0..1) while analysing. */
export function formatStatus(s: Pick<SongInfo, 'status' | 'progress' | 'error'>): { text: string; tooltip: string; progress: number | null } {
  const p = known(s.progress) ? Math.min(1, Math.max(0, s.progress)) : 0;
  switch (s.status) {
    case 'queued':
      return { text: 'queued', tooltip: 'waiting for analysis', progress: null };
    case 'analyzing':
      return { text: `analyzing ${Math.floor(p * 100)}%`, tooltip: 'being analysed', progress: p };
    case 'failed':
      return { text: 'failed', tooltip: s.error || 'analysis failed (no reason given)', progress: null };
    case 'ready':
      return { text: '✓', tooltip: 'analysed', progress: null };
    default:
      return { text: String(s.status ?? UNKNOWN), tooltip: '', progress: null };
  }
}

/** The panel's progress line, e.g. "ready 812 of 1234 · analyzing 2 · queued 417 · failed 3 · 66%". */
export function formatLibraryStatus(l: LibraryStatus | null | undefined): string {
  if (!l) return 'library …';
  const parts = [`ready ${l.ready} of ${l.total}`];
  if (l.analyzing) parts.push(`analyzing ${l.analyzing}`);
  if (l.queued) parts.push(`queued ${l.queued}`);
  if (l.failed) parts.push(`failed ${l.failed}`);
  if (l.ready < l.total) parts.push(`${Math.floor((known(l.progress) ? l.progress : 0) * 100)}%`);
  if (l.scanning) parts.push('scanning folder…');
  return parts.join(' · ');
}

/** One column of the panel: the header, the sort key the server knows it by, the cell text. */
export interface Column {
  id: string;
  label: string;
  /** the header's tooltip */
  hint: string;
  sort: SortKey | null;
  text(s: SongInfo): string;
}

export const COLUMNS: Column[] = [
  { id: 'title', label: 'Title', hint: 'Sort by title', sort: 'title', text: (s) => formatText(s.title) },
  { id: 'artist', label: 'Artist', hint: 'Sort by artist', sort: 'artist', text: (s) => formatText(s.artist) },
  { id: 'bpm', label: 'BPM', hint: 'Sort by tempo', sort: 'bpm', text: (s) => formatBpm(s.tempo_bpm) },
  { id: 'key', label: 'Key', hint: 'Sort by key, in Camelot wheel order (1A, 1B, 2A, …)', sort: 'key', text: (s) => formatKey(s.camelot, s.key) },
  { id: 'mood', label: 'Mood', hint: 'Sort by mood (happy, sad, angry)', sort: 'mood', text: (s) => formatMood(s.mood) },
  { id: 'dur', label: 'Time', hint: 'Sort by duration', sort: 'duration', text: (s) => formatDuration(s.duration_s) },
  { id: 'status', label: 'Status', hint: 'Analysis status', sort: null, text: (s) => formatStatus(s).text },
];

/** Rows [first, last) a list scrolled to `scrollTop` shows, with `overscan` rows either side
 * so a short scroll does not show blanks before the next draw. */
export function visibleRange(scrollTop: number, viewport: number, rowHeight: number, total: number, overscan = 8): { first: number; last: number } {
  if (total <= 0 || rowHeight <= 0) return { first: 0, last: 0 };
  const top = Math.max(0, scrollTop || 0);
  const first = Math.min(total, Math.max(0, Math.floor(top / rowHeight) - overscan));
  const last = Math.min(total, Math.ceil((top + Math.max(0, viewport || 0)) / rowHeight) + overscan);
  return { first, last: Math.max(first, last) };
}

/** Page numbers (of `pageSize` rows) that hold rows [first, last). */
export function pagesFor(first: number, last: number, pageSize = PAGE_SIZE): number[] {
  const out: number[] = [];
  if (last <= first) return out;
  for (let p = Math.floor(first / pageSize); p <= Math.floor((last - 1) / pageSize); p++) out.push(p);
  return out;
}

/** One fetch the pager asked for; hand it back with its response to `accept`. */
export interface PageRequest {
  seq: number;
  page: number;
  query: SongQuery;
}

/** What `patchProgress` changed: the row's status (refetch: BPM, key and order may change),
 * only its progress (redraw), or nothing because the song is on no page held. */
export type ProgressChange = 'status' | 'progress' | 'absent';

/**
 * The rows the server has sent for the current search and sort, by page, and the rules for
 * what to fetch. Every request gets a sequence number; a response is dropped when it answers
 * an older search or sort (issued before the last reset) or when its page already holds a
 * newer answer, so a slow old response never overwrites a newer one.
 */
export class SongPager {
  q = '';
  sort: SortKey = 'title';
  order: SortOrder = 'asc';
  /** Songs matching the search; null until the first answer to it. */
  total: number | null = null;
  library: LibraryStatus | null = null;
  private seq = 0;
  /** Answers to requests numbered below this belong to an earlier search or sort. */
  private resetSeq = 1;
  /** Pages fetched by requests numbered below this are still shown but fetched again. */
  private staleSeq = 1;
  private totalSeq = 0;
  private pages = new Map<number, { seq: number; rows: SongInfo[] }>();
  private inflight = new Map<number, number>();

  constructor(readonly pageSize = PAGE_SIZE) {}

  /** A new search text; false (and nothing resets) when it searches the same as before. */
  setSearch(q: string): boolean {
    const t = q.trim();
    if (t === this.q) return false;
    this.q = t;
    this.reset();
    return true;
  }

  /** Sorting by the column sorted by flips the order; another column starts ascending. */
  setSort(sort: SortKey): void {
    this.order = sort === this.sort && this.order === 'asc' ? 'desc' : 'asc';
    this.sort = sort;
    this.reset();
  }

  private reset(): void {
    this.resetSeq = this.staleSeq = this.seq + 1;
    this.pages.clear();
    this.inflight.clear();
    this.total = null;
  }

  /** The songs changed on the server: keep showing what is held, but fetch it again when shown. */
  invalidate(): void {
    this.staleSeq = this.seq + 1;
  }

  /** Requests for the pages holding rows [first, last) that are not held fresh and not already
   * being fetched fresh. Until the first answer gives the total, only the first page. */
  request(first: number, last: number): PageRequest[] {
    const pages = this.total === null ? [0] : pagesFor(first, Math.min(last, this.total), this.pageSize);
    const out: PageRequest[] = [];
    for (const page of pages) {
      const held = this.pages.get(page);
      if (held && held.seq >= this.staleSeq) continue;
      if ((this.inflight.get(page) ?? 0) >= this.staleSeq) continue;
      const seq = ++this.seq;
      this.inflight.set(page, seq);
      out.push({ seq, page, query: { q: this.q, sort: this.sort, order: this.order, offset: page * this.pageSize, limit: this.pageSize } });
    }
    return out;
  }

  /** Takes a response; false when it is stale and was dropped. */
  accept(req: PageRequest, res: SongPage): boolean {
    if (this.inflight.get(req.page) === req.seq) this.inflight.delete(req.page);
    if (req.seq < this.resetSeq) return false;
    const held = this.pages.get(req.page);
    if (held && held.seq > req.seq) return false;
    this.pages.set(req.page, { seq: req.seq, rows: res.songs });
    if (req.seq > this.totalSeq) {
      this.totalSeq = req.seq;
      this.total = res.total;
      this.library = res.library ?? this.library;
      // Songs went away: pages past the end would show rows that are no longer there.
      for (const p of this.pages.keys()) if (p * this.pageSize >= res.total && p !== 0) this.pages.delete(p);
    }
    return true;
  }

  /** A request failed: forget it so the next draw asks again. True when it was for the current search. */
  fail(req: PageRequest): boolean {
    if (this.inflight.get(req.page) === req.seq) this.inflight.delete(req.page);
    return req.seq >= this.resetSeq;
  }

  /** Row `i` of the current search, if its page is held. */
  row(i: number): SongInfo | undefined {
    if (i < 0 || (this.total !== null && i >= this.total)) return undefined;
    return this.pages.get(Math.floor(i / this.pageSize))?.rows[i % this.pageSize];
  }

  find(id: string): SongInfo | undefined {
    for (const { rows } of this.pages.values()) {
      const s = rows.find((r) => r.id === id);
      if (s) return s;
    }
    return undefined;
  }

  /** Applies an `analysis_progress` message to the row it is about, if held. */
  patchProgress(id: string, progress: number, status: string): ProgressChange {
    const s = this.find(id);
    if (!s) return 'absent';
    const changed = s.status !== status;
    s.progress = progress;
    s.status = status as SongStatus;
    return changed ? 'status' : 'progress';
  }
}
