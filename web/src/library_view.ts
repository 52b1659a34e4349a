// The library panel's DOM (the skeleton is #library in index.html): a search box, sortable
// column headers, and a virtual list that keeps only the rows in view (plus a few) in the DOM
// and fetches their pages from the server as it scrolls. The rules live in library.ts.

import { api } from './api';
import { COLUMNS, ROW_HEIGHT, SongPager, camelotNumber, camelotOf, formatLibraryStatus, formatStatus, visibleRange, type PageRequest } from './library';
import type { LibraryStatus, SongInfo } from './library_types';
import { debounce, throttle } from './timing';

export interface LibraryEvents {
  /** A row was clicked (or Enter pressed in the search box for the first row). */
  onPlay(song: SongInfo): void;
  onError(message: string): void;
  /** The panel opened or closed (the bar's button shows it). */
  onToggle?(open: boolean): void;
}

/** After a failed fetch, how long before a draw asks again (a draw comes with every progress message). */
const RETRY_MS = 2000;

function part<T extends HTMLElement>(root: HTMLElement, selector: string): T {
  const e = root.querySelector<T>(selector);
  if (!e) throw new Error(`library panel: ${selector} is missing from index.html`);
  return e;
}

export class LibraryView {
  readonly pager = new SongPager();
  private current = '';
  private drawQueued = false;
  private error = '';
  private retryAt = 0;
  /** Enter was pressed before the new search's first page came. */
  private playFirst = false;
  /** Row elements by row index: reused while in view, so a redraw (progress arrives many
   * times a second) never replaces the element under the pointer between press and release. */
  private shown = new Map<number, HTMLElement>();
  private readonly search: HTMLInputElement;
  private readonly status: HTMLElement;
  private readonly bar: HTMLElement;
  private readonly count: HTMLElement;
  private readonly grid: HTMLElement;
  private readonly scroll: HTMLElement;
  private readonly rows: HTMLElement;
  private readonly headers: { button: HTMLElement; sort: string | null; label: string }[] = [];
  private readonly searchSoon = debounce((q: string) => this.applySearch(q), 150);
  private readonly refreshSoon = throttle(() => this.refresh(), 500);

  constructor(private readonly root: HTMLElement, private readonly ev: LibraryEvents) {
    this.search = part(root, '#lib-search');
    this.status = part(root, '#lib-status');
    this.bar = part(root, '#lib-progress');
    this.count = part(root, '#lib-count');
    this.grid = part(root, '#lib-grid');
    this.scroll = part(root, '#lib-scroll');
    this.rows = part(root, '#lib-rows');
    root.style.setProperty('--row-h', `${ROW_HEIGHT}px`);
    this.buildHeader(part(root, '#lib-columns'));

    this.search.addEventListener('input', () => {
      this.playFirst = false;
      this.searchSoon(this.search.value);
    });
    this.search.addEventListener('keydown', (e) => this.searchKey(e));
    this.scroll.addEventListener('scroll', () => this.draw(), { passive: true });
    new ResizeObserver(() => this.draw()).observe(this.scroll);
    this.rows.addEventListener('click', (e) => {
      // The song the row shows, by id: a newer page (another sort) may have arrived since the
      // row was drawn, and the click is for what the user saw.
      const row = (e.target as Element).closest<HTMLElement>('.lib-row');
      const song = row?.dataset.id ? this.pager.find(row.dataset.id) : undefined;
      if (song) this.ev.onPlay(song);
    });
    part(root, '#lib-close').addEventListener('click', () => this.close());
    part(root, '#lib-rescan').addEventListener('click', () => {
      api.rescan().then((l) => this.setLibrary(l), (e: unknown) => this.ev.onError(`rescan: ${e instanceof Error ? e.message : e}`));
    });
  }

  get isOpen(): boolean {
    return !this.root.hidden;
  }

  open(): void {
    this.root.hidden = false;
    this.search.focus();
    this.search.select();
    this.refresh();
    this.ev.onToggle?.(true);
  }

  close(): void {
    // Focus left in a hidden field would swallow the page's shortcuts.
    if (this.root.contains(document.activeElement)) (document.activeElement as HTMLElement).blur();
    this.root.hidden = true;
    this.ev.onToggle?.(false);
  }

  toggle(): void {
    if (this.isOpen) this.close();
    else this.open();
  }

  /** The song playing: its row is highlighted. */
  setCurrent(id: string): void {
    this.current = id;
    this.draw();
  }

  /** The row of song `id`, if a page holding it has been fetched. */
  song(id: string): SongInfo | undefined {
    return this.pager.find(id);
  }

  /** New library counts (from /api/library or the `library` message); a changed total means
   * songs were added or removed, so the rows in view are fetched again. */
  setLibrary(l: LibraryStatus): void {
    const before = this.pager.library?.total;
    this.pager.library = l;
    this.showStatus();
    if (before !== undefined && before !== l.total) this.changed();
  }

  /** Fetches the rows in view again (after an upload, or when the panel opens). */
  refresh(): void {
    this.pager.invalidate();
    this.draw();
  }

  /** An `analysis_progress` message: the row's percentage is redrawn at once; a status change
   * (queued, ready, failed: BPM, key and the order change with it) refetches, throttled. */
  onProgress(id: string, progress: number, status: string): void {
    const change = this.pager.patchProgress(id, progress, status);
    if (change === 'status' || (change === 'absent' && status !== 'analyzing')) this.changed();
    if (change !== 'absent') this.draw();
  }

  private changed(): void {
    if (this.isOpen) this.refreshSoon();
    else this.pager.invalidate(); // fetched when the panel opens
  }

  /** Draws in a task of its own; many calls in one task draw once. Not on an animation
   * frame: on a weak GPU the page draws one frame a second or less, and the list must not
   * wait for the renderer (found by the library screenshot on SwiftShader: a sort showed
   * the old order for seconds). */
  draw(): void {
    if (this.drawQueued) return;
    this.drawQueued = true;
    setTimeout(() => {
      this.drawQueued = false;
      this.render();
    }, 0);
  }

  private render(): void {
    if (!this.isOpen) return;
    this.showStatus();
    const total = this.pager.total;
    const { first, last } = visibleRange(this.scroll.scrollTop, this.scroll.clientHeight, ROW_HEIGHT, total ?? 0);
    if (Date.now() >= this.retryAt) for (const req of this.pager.request(first, last)) this.load(req);
    // A new search or sort is on its way: leave the old rows up (dimmed) rather than blank the list.
    this.scroll.classList.toggle('pending', total === null);
    if (total === null) return;
    this.rows.style.height = `${total * ROW_HEIGHT}px`;
    this.grid.setAttribute('aria-rowcount', String(total + 1));
    for (const [i, row] of this.shown) {
      if (i < first || i >= last) {
        row.remove();
        this.shown.delete(i);
      }
    }
    for (let i = first; i < last; i++) {
      let row = this.shown.get(i);
      if (!row) {
        row = this.newRow(i);
        this.shown.set(i, row);
        this.rows.append(row);
      }
      this.fill(row, i, this.pager.row(i));
    }
  }

  private load(req: PageRequest): void {
    api.songs(req.query).then(
      (page) => {
        if (!this.pager.accept(req, page)) return;
        this.error = '';
        if (this.playFirst && req.page === 0) {
          this.playFirst = false;
          const s = this.pager.row(0);
          if (s) this.ev.onPlay(s);
        }
        this.draw();
      },
      (e: unknown) => {
        if (!this.pager.fail(req)) return;
        const message = e instanceof Error ? e.message : String(e);
        if (!this.error) this.ev.onError(`library: ${message}`);
        this.error = message;
        this.retryAt = Date.now() + RETRY_MS;
        setTimeout(() => this.draw(), RETRY_MS);
        this.showStatus();
      },
    );
  }

  private applySearch(q: string): void {
    if (!this.pager.setSearch(q)) return;
    this.scroll.scrollTop = 0;
    this.draw();
  }

  private searchKey(e: KeyboardEvent): void {
    if (e.key === 'Enter') {
      e.preventDefault();
      this.searchSoon.flush();
      const s = this.pager.total !== null ? this.pager.row(0) : undefined;
      if (s) this.ev.onPlay(s);
      else this.playFirst = true;
    } else if (e.key === 'Escape') {
      // First Escape clears the search, the second closes the panel.
      e.preventDefault();
      if (this.search.value) {
        this.search.value = '';
        this.searchSoon.cancel();
        this.applySearch('');
      } else this.close();
    }
  }

  private buildHeader(head: HTMLElement): void {
    for (const col of COLUMNS) {
      const cell = document.createElement(col.sort ? 'button' : 'span');
      cell.className = `c-${col.id}`;
      cell.setAttribute('role', 'columnheader');
      cell.title = col.hint;
      cell.textContent = col.label;
      if (col.sort) {
        const sort = col.sort;
        cell.addEventListener('click', () => {
          this.pager.setSort(sort);
          this.scroll.scrollTop = 0;
          this.draw();
        });
      }
      head.append(cell);
      this.headers.push({ button: cell, sort: col.sort, label: col.label });
    }
  }

  private newRow(i: number): HTMLElement {
    const row = document.createElement('div');
    row.className = 'lib-row';
    row.setAttribute('role', 'row');
    row.dataset.index = String(i);
    row.style.top = `${i * ROW_HEIGHT}px`;
    for (const col of COLUMNS) {
      const cell = document.createElement('span');
      cell.className = `c-${col.id}`;
      cell.setAttribute('role', 'gridcell');
      row.append(cell);
    }
    return row;
  }

  private fill(row: HTMLElement, i: number, s: SongInfo | undefined): void {
    const current = !!s && s.id === this.current;
    row.classList.toggle('odd', i % 2 === 1);
    row.classList.toggle('current', current);
    row.classList.toggle('loading', !s);
    row.setAttribute('aria-rowindex', String(i + 2)); // the header is row 1
    row.setAttribute('aria-selected', String(current));
    row.title = s ? [s.title, s.artist, s.album].filter(Boolean).join(' — ') : '';
    if (s) row.dataset.id = s.id;
    else delete row.dataset.id;
    const cells = row.children as HTMLCollectionOf<HTMLElement>;
    COLUMNS.forEach((col, c) => {
      cells[c].textContent = s ? col.text(s) : c === 0 ? '…' : '';
    });
    const key = cells[COLUMNS.findIndex((c) => c.id === 'key')];
    const mood = cells[COLUMNS.findIndex((c) => c.id === 'mood')];
    const status = cells[COLUMNS.findIndex((c) => c.id === 'status')];
    // Keys coloured by their place on the Camelot wheel, as DJ software does: neighbours mix.
    const n = camelotNumber(s?.camelot ?? camelotOf(s?.key));
    key.style.color = n ? `hsl(${(n - 1) * 30}, 70%, 68%)` : '';
    mood.className = `c-mood${s?.mood ? ` m-${s.mood}` : ''}`;
    const st = s ? formatStatus(s) : { text: '', tooltip: '', progress: null };
    status.title = st.tooltip;
    status.className = `c-status${s ? ` s-${s.status}` : ''}`;
    if (st.progress === null) status.style.removeProperty('--p');
    else status.style.setProperty('--p', `${(st.progress * 100).toFixed(1)}%`);
  }

  private showStatus(): void {
    const l = this.pager.library;
    this.status.textContent = formatLibraryStatus(l);
    this.bar.style.width = `${l ? Math.round(Math.min(1, Math.max(0, l.progress || 0)) * 1000) / 10 : 0}%`;
    const total = this.pager.total;
    this.count.classList.toggle('error', !!this.error);
    this.count.textContent = this.error
      ? `cannot list songs: ${this.error}`
      : total === null
        ? 'loading…'
        : this.pager.q
          ? `${total} ${total === 1 ? 'song matches' : 'songs match'} “${this.pager.q}”`
          : `${total} ${total === 1 ? 'song' : 'songs'}`;
    for (const h of this.headers) {
      const on = h.sort !== null && h.sort === this.pager.sort;
      h.button.textContent = on ? `${h.label} ${this.pager.order === 'asc' ? '▲' : '▼'}` : h.label;
      if (h.sort) h.button.setAttribute('aria-sort', on ? (this.pager.order === 'asc' ? 'ascending' : 'descending') : 'none');
    }
  }
}
