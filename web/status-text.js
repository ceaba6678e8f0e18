// The words for where a task stands — crates/web's status of a formula, `pending`, `true` or
// `false` — written once for the playground (app.js), the world view (world-status.js) and the
// second agent's line (rival.js).

/** Each status in a word: the task is accomplished, or violated (it can no longer be). */
const WORDS = { pending: 'pending', true: 'accomplished', false: 'violated' };

/**
 * The world view's word for `status`: `pending`, `accomplished` or `violated` (any other
 * status as it is).
 *
 * @param {string} status
 * @returns {string}
 */
export function statusWord(status) {
  return WORDS[status] ?? status;
}

/**
 * The playground's line for `status`, which names the formula's value too: `true: the task is
 * accomplished`, `false: the task can no longer be accomplished`, or `pending`.
 *
 * @param {string} status
 * @returns {string}
 */
export function statusLine(status) {
  if (status === 'true') return `true: the task is ${WORDS.true}`;
  if (status === 'false') return `false: the task can no longer be ${WORDS.true}`;
  return statusWord(status);
}
