// Whether a key press is typing: the page's one-letter shortcuts (space, s, 1-9, m, f, g, p, l,
// arrows) must leave text fields, sliders and menus alone.

/** The fields of an event target this needs; a DOM Element has them, so do test doubles. */
export interface KeyTarget {
  tagName?: string;
  isContentEditable?: boolean;
}

/** True for inputs of every type (the search box, but also the seek and offset sliders, whose
 * arrow keys already move them), selects, text areas and editable content. */
export function isTypingTarget(target: EventTarget | KeyTarget | null): boolean {
  if (!target || typeof target !== 'object') return false;
  const t = target as KeyTarget;
  const tag = (t.tagName ?? '').toUpperCase();
  return tag === 'INPUT' || tag === 'SELECT' || tag === 'TEXTAREA' || t.isContentEditable === true;
}
