// Rate limits for UI work driven by fast events: typing (debounce) and server progress
// messages (throttle), so neither sends the server a request per keystroke or per message.

export interface Debounced<A extends unknown[]> {
  (...args: A): void;
  /** Runs a pending call now (Enter in the search box should not wait). */
  flush(): void;
  cancel(): void;
}

/** Calls `fn` with the latest arguments once `ms` have passed without another call. */
export function debounce<A extends unknown[]>(fn: (...args: A) => void, ms: number): Debounced<A> {
  let timer: ReturnType<typeof setTimeout> | undefined;
  let last: A | undefined;
  const run = () => {
    timer = undefined;
    const args = last!;
    last = undefined;
    fn(...args);
  };
  const d = (...args: A) => {
    last = args;
    clearTimeout(timer);
    timer = setTimeout(run, ms);
  };
  d.flush = () => {
    if (timer === undefined) return;
    clearTimeout(timer);
    run();
  };
  d.cancel = () => {
    clearTimeout(timer);
    timer = undefined;
    last = undefined;
  };
  return d;
}

/** Calls `fn` at once, then at most once per `ms`: calls in between fold into one at the end
 * of the interval, so the last change is never lost. */
export function throttle(fn: () => void, ms: number): () => void {
  let lastRun = -Infinity;
  let timer: ReturnType<typeof setTimeout> | undefined;
  const run = () => {
    timer = undefined;
    lastRun = Date.now();
    fn();
  };
  return () => {
    if (timer !== undefined) return;
    const wait = lastRun + ms - Date.now();
    if (wait <= 0) run();
    else timer = setTimeout(run, wait);
  };
}
