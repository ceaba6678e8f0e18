// The world view's words: where its task stands (status-text.js's word for it and, once the
// episode ends, its outcome), the episode's figures, and the note under the trace grid.

import { $ } from './dom.js';
import { statusWord } from './status-text.js';

/** Shows where the task of `state` (crates/web's `WorldState`) and its episode stand. */
export function renderStatus(state) {
  $('world-task').textContent = state.task;
  $('world-formula').textContent = state.formula;
  const status = $('world-status');
  status.textContent = statusWord(state.status);
  status.className = `status status-${state.status}`;
  status.dataset.status = state.status;
  $('world-steps').textContent = `${state.steps} / ${state.max_steps}`;
  $('world-reward').textContent = state.reward === null ? '–' : state.reward.toFixed(2);
  $('world-return').textContent = state.episode_return.toFixed(2);
  $('world-symbols').textContent = state.symbols.length ? state.symbols.join(', ') : '∅';
  $('world-next').textContent = state.next ?? 'none';
  const outcome = $('world-outcome');
  outcome.hidden = !state.done;
  if (state.done) {
    outcome.textContent = `${outcomeText(state)} (return ${state.episode_return.toFixed(2)}). Press Reset to play again.`;
    outcome.className = `banner ${state.status === 'true' ? 'banner-success' : 'banner-error'}`;
    outcome.dataset.status = state.status;
  }
}

/** How the episode of `state` ended, in words. */
function outcomeText(state) {
  if (state.status === 'true') return `Success: the task is ${statusWord('true')} in ${state.steps} steps`;
  if (state.status === 'false') return `The task was ${statusWord('false')} after ${state.steps} steps`;
  return `Time is up after ${state.steps} steps`;
}

/**
 * The note under the trace grid: how many steps `trace` has, which are shown, and how many
 * subformulas are left out.
 */
export function traceNote(trace) {
  const left = trace.rows_left_out;
  const shown = trace.first_step ? `, the latest ${trace.steps - trace.first_step} shown` : '';
  const leftOut = left ? `; ${left} smaller subformula${left === 1 ? '' : 's'} left out` : '';
  return `${trace.steps} steps${shown}${leftOut}.`;
}
