// The page in front of a class: presentation mode (`present=1` in the address: only the world
// and the lessons, large), the header's section links (which scroll, without touching the
// address that holds the page's state), and a lesson's "what to watch" note, shown in the card
// the lesson is about and scrolled into view.

import { $ } from './dom.js';

/**
 * Starts the classroom controls. `onChange()` runs when the presentation mode changes (the
 * page writes its address then).
 *
 * @returns {{ applyLink(fields: Map<string, string>): string[], linkFields(): [string, string][],
 *   openLesson(lesson: { title: string, label: string, watch: string, section: string }): void }}
 */
export function startClassroom({ onChange }) {
  const note = $('lesson-watch');
  const home = { parent: note.parentElement, next: note.nextElementSibling };
  const presentButton = $('present');

  function setPresent(on) {
    document.body.classList.toggle('present', on);
    presentButton.setAttribute('aria-pressed', String(on));
    presentButton.textContent = on ? 'Leave presentation' : 'Present';
  }
  const presenting = () => document.body.classList.contains('present');

  presentButton.addEventListener('click', () => {
    setPresent(!presenting());
    onChange();
    $('world').scrollIntoView({ block: 'start' });
  });

  // The section links scroll to their card and move the keyboard focus to its heading; the
  // address keeps the page's state (a `#world` there would be read as a link).
  for (const a of document.querySelectorAll('.sections a')) {
    a.addEventListener('click', (event) => {
      event.preventDefault();
      show(a.getAttribute('href').slice(1));
    });
  }

  /** Scrolls the card `id` to the top of the window and focuses its heading. */
  function show(id) {
    const card = $(id);
    if (!card) return;
    if (presenting() && !card.closest('.stage')) {
      setPresent(false);
      onChange();
    }
    card.scrollIntoView({ block: 'start' });
    const heading = card.querySelector('h2');
    if (heading) {
      heading.tabIndex = -1;
      heading.focus({ preventScroll: true });
    }
  }

  $('lesson-watch-done').addEventListener('click', () => {
    note.hidden = true;
  });

  return {
    /** Takes `present` from a link's fields; returns notes on what it could not use. */
    applyLink(fields) {
      const value = fields.get('present');
      fields.delete('present');
      // A link without it (a lesson's) leaves the mode as it is.
      if (value === undefined) return [];
      setPresent(value === '1');
      return value === '1' || value === '0' ? [] : [`present=${JSON.stringify(value)} is not 1 or 0`];
    },
    /** The link's field for the presentation mode (none when off). */
    linkFields() {
      return presenting() ? [['present', '1']] : [];
    },
    /** Shows what to watch for a lesson's link, in the card it is about, and scrolls there. */
    openLesson({ title, label, watch, section }) {
      $('lesson-watch-title').textContent = `${title} (${label}):`;
      $('lesson-watch-text').textContent = watch;
      if (section === 'world') {
        home.parent.insertBefore(note, home.next);
      } else {
        $(section).querySelector('h2').after(note);
      }
      note.hidden = false;
      show(section);
    },
  };
}
