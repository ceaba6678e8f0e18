// The page's link (link.js's format) in its address: written as the page's state changes, at
// most every `LINK_MS`; read on arrival and whenever the address's hash changes (a lesson's
// link, or one pasted into the address bar), each part handed to its owner — the playground's
// formula first (it picks the world), then the world view's, the training form's and the
// classroom's fields — with a note naming what could not be used. And the share box, which
// shows and copies the link or the world's command lines.

import { $ } from './dom.js';
import { onPageEvent } from './events.js';
import { guard } from './guard.js';
import { linkNote, readLink, writeLink } from './link.js';

/** How often the address follows the page's state at most (ms). */
const LINK_MS = 250;

/**
 * A part of the page with fields in the link (each may be missing: a part that failed to
 * start).
 *
 * @typedef {{linkFields(): [string, string][], applyLink(fields: Map<string, string>): string[]}} LinkedPart
 */

/** The page's link (see the module comment). */
export class PageLink {
  /**
   * @param {{formula(): string, show(text?: string): void}} playground the formula field.
   * @param {{world: (LinkedPart & {commandLines(): string}) | null, training: LinkedPart | null,
   *   classroom: LinkedPart | null}} parts the parts with fields of their own, in the link's order.
   */
  constructor(playground, { world, training, classroom }) {
    this.playground = playground;
    this.world = world;
    this.parts = [world, training, classroom];
    /** A pending write of the link, or 0. */
    this.timer = 0;
  }

  /** Writes the page's state into its address, at most every LINK_MS. */
  save() {
    if (this.timer) return;
    this.timer = setTimeout(() => guard(() => {
      this.timer = 0;
      this.write();
    }), LINK_MS);
  }

  /** Puts the page's state into its address now. */
  write() {
    const fields = [['f', this.playground.formula()], ...this.parts.flatMap((part) => part?.linkFields() ?? [])];
    history.replaceState(null, '', writeLink(fields) || location.pathname);
  }

  /**
   * Sets the page up from a link's hash: the formula first (it picks the world), then the
   * world's and the form's fields; a note names what could not be used.
   */
  open(hash) {
    const link = readLink(hash);
    this.playground.show(link.fields.get('f'));
    link.fields.delete('f');
    const notes = [
      ...link.notes,
      ...this.parts.flatMap((part) => guard(() => part?.applyLink(link.fields)) ?? []),
      ...[...link.fields.keys()].map((k) => `${JSON.stringify(k)} is not a field of a siams link`),
    ];
    const note = linkNote(notes);
    $('link-note').textContent = note ?? '';
    $('link-note').hidden = !note;
  }

  /**
   * Follows the address's hash, writes the address when the world or the form change, and
   * binds Copy link and Copy command.
   */
  listen() {
    // A lesson's link (or one pasted into the address bar) sets the page up without a reload.
    // The event's own address, not `location.hash`: the page's pending write of its state into
    // the address (save) may run between the navigation and this event, and would undo it.
    addEventListener('hashchange', (event) => guard(() => this.open(new URL(event.newURL).hash)));
    onPageEvent('link', () => this.save());
    for (const id of ['world', 'train']) $(id).addEventListener('change', () => this.save());
    $('copy-link').addEventListener('click', () => guard(() => {
      clearTimeout(this.timer);
      this.timer = 0;
      this.write();
      share(location.href, 'Link');
    }));
    $('copy-command').addEventListener('click', () => guard(() => share(this.world.commandLines(), 'Command')));
  }
}

/** Shows `text` in the share box (to copy by hand where the clipboard is not allowed) and copies it. */
function share(text, what) {
  const out = $('share-text');
  out.value = text;
  out.hidden = false;
  out.rows = text.split('\n').length;
  navigator.clipboard?.writeText(text).then(
    () => text === out.value && ($('share-status').textContent = `${what} copied.`),
    () => ($('share-status').textContent = `The browser did not allow copying: select the ${what.toLowerCase()} above.`),
  );
}
