// The world view's table of mapping specifications: one row per proposition, a number field
// per spec value, with the spec ranges in force; world.js applies the edits.

import { roundTo } from './fields.js';
import { guard } from './guard.js';

/**
 * Shows every spec of `state` in the table body `body`; `force` overwrites the focused field
 * too (after an edit). `onEdit(proposition, row)` runs when one of a row's fields changes.
 */
export function renderSpecTable(body, state, force, onEdit) {
  const rows = body.querySelectorAll('tr');
  const fresh = rows.length !== state.areas.length
    || [...rows].some((tr, i) => tr.dataset.proposition !== state.areas[i].proposition
      || tr.dataset.kind !== state.areas[i].spec.kind);
  if (fresh) body.replaceChildren(...state.areas.map((a) => specRow(a, onEdit)));
  state.areas.forEach((a, i) => {
    const tr = body.children[i];
    tr.classList.toggle('next', a.is_next);
    tr.classList.toggle('holds', a.holds);
    const ranges = state.ranges[a.spec.kind];
    for (const input of tr.querySelectorAll('input')) {
      const field = input.dataset.field;
      const range = ranges[field];
      input.min = range.min;
      input.max = range.max;
      input.disabled = range.min === range.max;
      if (force || document.activeElement !== input) input.value = roundTo(a.spec[field], 3);
    }
  });
}

function specRow(a, onEdit) {
  const tr = document.createElement('tr');
  tr.dataset.proposition = a.proposition;
  tr.dataset.kind = a.spec.kind;
  tr.dataset.testid = 'spec-row';
  const name = document.createElement('th');
  name.scope = 'row';
  name.textContent = a.proposition;
  const kind = document.createElement('td');
  kind.textContent = a.spec.kind;
  const fields = document.createElement('td');
  fields.className = 'spec-fields';
  for (const { name: field, label, step } of a.fields) {
    const l = document.createElement('label');
    const input = document.createElement('input');
    input.type = 'number';
    input.step = step;
    input.dataset.field = field;
    input.dataset.testid = `spec-${a.proposition}-${field}`;
    input.addEventListener('change', () => guard(() => onEdit(a.proposition, tr)));
    l.append(`${label} `, input);
    fields.appendChild(l);
  }
  tr.append(name, kind, fields);
  return tr;
}
