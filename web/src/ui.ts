/**
 * Small DOM helpers shared by the views: element lookup, element creation, the message line,
 * loading overlays, operator-only controls and file downloads.
 */
import type { Role } from './protocol';

/** The element with this id; throws if index.html lacks it (a programming error). */
export function byId<T extends HTMLElement = HTMLElement>(id: string): T {
  const e = document.getElementById(id);
  if (!e) throw new Error(`index.html has no #${id}`);
  return e as T;
}

/** A new element with attributes (`testid` becomes data-testid) and children. */
export function el<K extends keyof HTMLElementTagNameMap>(
  tag: K,
  attrs: Record<string, string> = {},
  ...children: (Node | string)[]
): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'testid') e.dataset.testid = v;
    else if (k === 'class') e.className = v;
    else e.setAttribute(k, v);
  }
  e.append(...children);
  return e;
}

/** Replaces a select's options with [value, label] pairs and selects `value` when present. */
export function fillSelect(select: HTMLSelectElement, options: [string, string][], value?: string) {
  select.replaceChildren(...options.map(([v, label]) => el('option', { value: v }, label)));
  if (value !== undefined && options.some(([v]) => v === value)) select.value = value;
}

let messageTimer = 0;

/** Shows a line in the message area (errors stay until the next message; info fades). */
export function showMessage(text: string, kind: 'error' | 'info' = 'error') {
  const line = byId('message');
  line.textContent = text;
  line.className = `message ${kind}`;
  window.clearTimeout(messageTimer);
  if (kind === 'info') messageTimer = window.setTimeout(() => (line.textContent = ''), 6000);
}

/** Reports a failed promise in the message area. */
export const reportError = (e: unknown) => showMessage(e instanceof Error ? e.message : String(e));

/** Shows a spinner with `text` over `container` (positioned), or removes it when text is null. */
export function setBusy(container: HTMLElement, text: string | null) {
  let overlay = container.querySelector<HTMLElement>(':scope > .busy');
  if (text === null) {
    overlay?.remove();
    return;
  }
  if (!overlay) {
    overlay = el('div', { class: 'busy' });
    container.append(overlay);
  }
  overlay.replaceChildren(el('span', { class: 'spinner' }), el('span', {}, text));
}

const OPERATOR_ONLY = 'An operator token is needed: open the page as /?token=<token>, which `skytopia serve` prints';

/**
 * Enables a control for operators; for viewers disables it and says why in its tooltip. `busy`, the
 * reason another operator page is in control, disables it for an operator too.
 */
export function gate(control: HTMLButtonElement | HTMLInputElement, role: Role | null, busy = '') {
  const allowed = role === 'operator' && !busy;
  control.disabled = !allowed;
  control.title = allowed ? '' : role === 'viewer' ? OPERATOR_ONLY : role === 'operator' ? busy : 'Not connected';
}

/** Offers a blob as a file download. */
export function download(blob: Blob, filename: string) {
  const a = el('a', { href: URL.createObjectURL(blob), download: filename });
  document.body.append(a);
  a.click();
  a.remove();
  window.setTimeout(() => URL.revokeObjectURL(a.href), 10000);
}

export const fixed = (x: number | undefined | null, digits = 2) =>
  typeof x === 'number' && Number.isFinite(x) ? x.toFixed(digits) : '—';
