// The events that tie the page's parts together, each name written once with what it carries
// (type-checked by tsc: `announce` and `onPageEvent` take a name of `PageEvents` and its detail):
//
//   formula   playground.js → world.js             a valid formula's text, the world's new task
//   world     world.js → progression.js             where the world's formula stands
//   link      world.js → page-link.js               the world changed what the address holds
//   scenario  world.js → train.js                   the world's scenario, the panel's until a run
//   policy    train.js → world.js                   the panel's latest policy (its bytes)
//   agent     world-agents.js → embedding.js        the policy that drives the agent, or null

/**
 * What each event carries.
 *
 * @typedef {object} PageEvents
 * @property {string} formula the formula's text.
 * @property {{formula: string, status: string}} world the world's formula as progressed and its
 *   status.
 * @property {undefined} link nothing.
 * @property {string} scenario the scenario's name.
 * @property {Uint8Array} policy a policy file's or checkpoint's bytes.
 * @property {{bytes: Uint8Array, label: string} | null} agent the driving policy.
 */

/** The events' names on `window`. */
const NAMES = Object.freeze({
  formula: 'siams-formula',
  world: 'siams-world',
  link: 'siams-link',
  scenario: 'siams-scenario',
  policy: 'siams-policy',
  agent: 'siams-agent',
});

/**
 * Tells the page's other parts of `event`, with `detail`.
 *
 * @template {keyof PageEvents} K
 * @param {K} event
 * @param {PageEvents[K]} [detail]
 */
export function announce(event, detail) {
  dispatchEvent(new CustomEvent(NAMES[event], { detail }));
}

/**
 * Calls `listener` with the detail of every `event` from now on.
 *
 * @template {keyof PageEvents} K
 * @param {K} event
 * @param {(detail: PageEvents[K]) => void} listener
 */
export function onPageEvent(event, listener) {
  addEventListener(NAMES[event], (/** @type {CustomEvent} */ e) => listener(e.detail));
}
