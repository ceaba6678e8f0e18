// The scenario selects (the world's and the training panel's), filled from crates/web's
// `scenarios()` — Rust's `Scenario::ALL` and the page's label of each — so that no scenario
// name or label is written in the page.

import { $ } from './dom.js';

/** The selects that choose a scenario. */
const SCENARIO_SELECTS = ['world-scenario', 'train-scenario'];

/**
 * Fills every scenario select with crates/web's scenarios (the first one chosen); returns
 * their names.
 *
 * @param {any} api the wasm exports.
 * @returns {string[]}
 */
export function fillScenarioSelects(api) {
  /** @type {{name: string, label: string}[]} */
  const scenarios = api.scenarios();
  for (const id of SCENARIO_SELECTS) {
    const select = $(id);
    select.replaceChildren(...scenarios.map(({ name, label }) => new Option(label, name)));
  }
  return scenarios.map((s) => s.name);
}

/** The scenarios' names, as the world's select lists them (for messages about a bad name). */
export function scenarioNames() {
  return [...$('world-scenario').options].map((o) => o.value);
}
