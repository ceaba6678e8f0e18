// The playground's progression: its formula stepped through sets of true propositions (the
// wasm `Playground`), where it stands after each step and the steps' history; and the
// progression automaton (automaton.js), with the playground's state and the world's
// (`siams-world` events) highlighted.

import { drawAutomaton } from './automaton.js';
import { $ } from './dom.js';
import { onPageEvent } from './events.js';
import { guard } from './guard.js';
import { statusLine } from './status-text.js';

/** The playground's progression (see the module comment). */
export class Progression {
  /** @param {any} api the wasm exports. */
  constructor(api) {
    this.playground = new api.Playground();
    /** @type {string | null} The canonical text of the formula being progressed. */
    this.formula = null;
    /** The drawn automaton of `formula`. */
    this.automaton = drawAutomaton($('automaton'), null);
    /** @type {string | null} The world's formula now (its `siams-world` events). */
    this.worldFormula = null;
  }

  /**
   * Progresses the formula `source` from its start.
   *
   * @returns {boolean} whether the playground took it.
   */
  set(source) {
    const set = guard(() => this.playground.set_formula(source));
    if (!set || !set.ok) return false;
    this.formula = set.formula;
    this.renderAutomaton();
    this.renderProgress();
    return true;
  }

  /** Shows the formula's start and a checkbox per proposition, then where it stands. */
  renderProgress() {
    $('progress-start').textContent = this.formula ?? '';
    const box = $('prop-checkboxes');
    for (const old of box.querySelectorAll('label')) old.remove();
    const props = guard(() => this.playground.propositions(), []);
    props.forEach((name, i) => {
      const label = document.createElement('label');
      label.className = 'prop';
      const check = document.createElement('input');
      check.type = 'checkbox';
      check.value = name;
      check.id = `prop-${i}`;
      check.dataset.testid = 'prop-toggle';
      check.dataset.prop = name;
      label.append(check, ` ${name}`);
      box.appendChild(label);
    });
    $('no-props').hidden = props.length > 0;
    $('step-error').hidden = true;
    this.renderNow();
  }

  /** Draws the formula's automaton. */
  renderAutomaton() {
    const view = guard(() => this.playground.automaton());
    this.automaton = drawAutomaton($('automaton'), view);
    const note = $('automaton-note');
    note.textContent = view?.note ?? '';
    note.hidden = !view?.note;
  }

  /** Marks the playground's current state and the world's in the automaton. */
  highlight() {
    const now = guard(() => this.playground.current());
    this.automaton.highlight({ playground: now?.ok ? now.formula : null, world: this.worldFormula });
  }

  /** Shows where the formula stands now, and the history of its steps. */
  renderNow() {
    const now = guard(() => this.playground.current());
    if (!now || !now.ok) return;
    this.highlight();
    $('progress-formula').textContent = now.formula;
    const status = $('progress-status');
    status.textContent = statusLine(now.status);
    status.className = `status status-${now.status}`;
    status.dataset.status = now.status;
    $('step').disabled = now.status !== 'pending';
    const rows = (guard(() => this.playground.history(), []) || []).map(historyRow);
    $('history-body').replaceChildren(...rows);
  }

  /** Steps the formula with the propositions checked (then unchecks them). */
  step() {
    const checked = () => [...$('prop-checkboxes').querySelectorAll('input:checked')];
    const props = checked().map((c) => c.value);
    const r = guard(() => this.playground.step(props));
    if (!r) return;
    const error = $('step-error');
    if (!r.ok) {
      error.textContent = r.error.message;
      error.hidden = false;
      return;
    }
    error.hidden = true;
    for (const c of checked()) c.checked = false;
    this.renderNow();
  }

  /** Binds Step and Reset, and follows the world's formula. */
  listen() {
    $('step').addEventListener('click', () => guard(() => this.step()));
    $('reset').addEventListener('click', () => guard(() => {
      this.playground.reset();
      $('step-error').hidden = true;
      this.renderNow();
    }));
    onPageEvent('world', (detail) => guard(() => {
      if (detail.formula === this.worldFormula) return;
      this.worldFormula = detail.formula;
      this.highlight();
    }));
  }
}

/** A row of the history table for the step `h`: its number, true propositions, formula, status. */
function historyRow(h) {
  const tr = document.createElement('tr');
  tr.dataset.testid = 'history-row';
  tr.className = `row-${h.status}`;
  const cells = [String(h.step), h.true_props.length ? h.true_props.join(', ') : '∅', h.formula, h.status];
  cells.forEach((c, i) => {
    const td = document.createElement('td');
    if (i === 2) {
      const code = document.createElement('code');
      code.textContent = c;
      td.appendChild(code);
    } else {
      td.textContent = c;
    }
    tr.appendChild(td);
  });
  return tr;
}
