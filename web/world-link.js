// The world view's part of the page's link (link.js): its scenario, seed, the agent's source,
// speed and greedy choice, the second agent, whether the agent runs, and every spec; and what
// runs the same world natively: the command lines of `siams eval` and `siams env render`, and
// the specs as the CLI's `--specs` file.

import { $ } from './dom.js';
import { defaultChoice, shortestF32 } from './fields.js';
import { scenarioNames } from './scenarios.js';
import { MAX_SEED } from './world-session.js';

/** The selects a link names: its key → the select's id. */
const CHOICES = [['agent', 'world-policy-source'], ['speed', 'world-policy-speed'], ['beside', 'world-rival']];

/**
 * What the link reads and sets of the world view (world.js's card).
 *
 * @typedef {object} LinkedView
 * @property {import('./world-session.js').WorldSession} session the world and its state.
 * @property {import('./world-driver.js').PolicyDriver} driver runs the policy.
 * @property {import('./world-agents.js').PolicyChoice} agents chooses the policies.
 * @property {(scenario: string, options?: {fresh?: boolean}) => void} useScenario shows a
 *   scenario's world (a fresh one when `fresh`).
 * @property {(source: string) => void} setTask has the world follow a formula.
 * @property {(force?: boolean) => void} renderSpecs shows the specs (`force`: in the focused
 *   field too).
 */

/** The world view's link fields and native command lines (see the module comment). */
export class WorldLink {
  /** @param {LinkedView} view */
  constructor(view) {
    this.view = view;
  }

  /**
   * The world's fields of the page's link: scenario, seed, what is not at its default, specs.
   *
   * @returns {[string, string][]}
   */
  fields() {
    const { session, driver, agents } = this.view;
    const { state } = session;
    /** @type {[string, string][]} */
    const fields = [['s', state.scenario], ['seed', String(session.seed)]];
    if (agents.source() !== 'shipped') fields.push(['agent', agents.source()]);
    if ($('world-rival').value !== 'none') fields.push(['beside', $('world-rival').value]);
    if ($('world-policy-speed').value !== 'normal') fields.push(['speed', $('world-policy-speed').value]);
    if ($('world-policy-greedy').checked) fields.push(['greedy', '1']);
    if (driver.running()) fields.push(['run', '1']);
    for (const a of state.areas) {
      const values = a.fields.map(({ name }) => String(shortestF32(a.spec[name])));
      fields.push([`spec.${a.proposition}`, values.join(',')]);
    }
    return fields;
  }

  /**
   * Takes the world's fields of a link, deleting them from `fields`.
   *
   * @param {Map<string, string>} fields
   * @returns {string[]} notes on what could not be used.
   */
  apply(fields) {
    const { agents } = this.view;
    const notes = [];
    const take = (key) => {
      const value = fields.get(key);
      fields.delete(key);
      return value;
    };
    this.takeScenario(take('s'), notes);
    const run = take('run');
    if (run !== undefined) agents.runWhenAttached = run === '1';
    this.takeSeed(take('seed'), notes);
    for (const [key, id] of CHOICES) this.takeChoice(key, $(id), take(key), notes);
    const greedy = take('greedy');
    if (greedy !== undefined) {
      $('world-policy-greedy').checked = greedy === '1';
      agents.setGreedy(greedy === '1');
    }
    for (const key of [...fields.keys()].filter((k) => k.startsWith('spec.'))) this.takeSpec(key, take(key), notes);
    agents.attach();
    this.view.renderSpecs(true);
    return notes;
  }

  /**
   * A link's scenario (`s`) sets the world up afresh: what the link does not say is at its
   * default, as it was when the link was made.
   */
  takeScenario(scenario, notes) {
    if (scenario === undefined) return;
    const { view } = this;
    if (!scenarioNames().includes(scenario)) {
      notes.push(`s = ${JSON.stringify(scenario)} is not a scenario (${scenarioNames().join(', ')})`);
      return;
    }
    view.driver.stop();
    this.resetFields();
    view.useScenario(scenario, { fresh: true });
    if (view.session.task !== null) view.setTask(view.session.task);
    if (view.session.state.scenario !== scenario) notes.push(`s = ${scenario} does not have the formula's propositions`);
  }

  /** A link's seed: a fresh episode of it, when it is a whole number the seed field takes. */
  takeSeed(text, notes) {
    if (text === undefined) return;
    const { session } = this.view;
    const n = Number(text);
    if (text.trim() !== '' && Number.isInteger(n) && n >= 0 && n <= MAX_SEED) {
      session.seed = n;
      $('world-seed').value = String(n);
      session.reset();
    } else {
      notes.push(`seed = ${JSON.stringify(text)} is not a whole number in [0, ${MAX_SEED}]`);
    }
  }

  /** A link's choice `value` of the select `select` (its field `key`), when it is an option. */
  takeChoice(key, select, value, notes) {
    if (value === undefined) return;
    if ([...select.options].some((o) => o.value === value)) select.value = value;
    else notes.push(`${key} = ${JSON.stringify(value)} is not one of ${[...select.options].map((o) => o.value).join(', ')}`);
  }

  /** A link's spec field `key` (`spec.PROP`, its values `text`): set, when the world takes it. */
  takeSpec(key, text, notes) {
    const { session } = this.view;
    const proposition = key.slice('spec.'.length);
    const area = session.state.areas.find((a) => a.proposition === proposition);
    if (!area) {
      notes.push(`${key}: ${proposition} is not a proposition of ${session.state.scenario}`);
      return;
    }
    const names = area.fields.map(({ name }) => name);
    const values = text.split(',').map((v) => (v.trim() === '' ? NaN : Number(v)));
    if (values.length !== names.length) {
      notes.push(`${key} = ${text}: a ${area.spec.kind} spec has ${names.length} values (${names.join(', ')})`);
      return;
    }
    const spec = { kind: area.spec.kind };
    names.forEach((name, i) => { spec[name] = values[i]; });
    const result = session.world.set_spec(proposition, spec);
    if (result.ok) session.apply(result);
    else notes.push(`${key} = ${text}: ${result.error.message}`);
  }

  /**
   * Puts what a link of the world can name back at the page's defaults (the seed, the agent's
   * source, speed and greedy choice): a link leaves out what was at its default when it was
   * made, so a lesson's link after another lesson starts from those. (Whether the agent runs
   * stays the page's own choice on arrival.)
   */
  resetFields() {
    const seedInput = $('world-seed');
    this.view.session.seed = Number(seedInput.defaultValue);
    seedInput.value = seedInput.defaultValue;
    for (const [, id] of CHOICES) $(id).value = defaultChoice($(id));
    $('world-policy-greedy').checked = $('world-policy-greedy').defaultChecked;
  }

  /**
   * The command lines that run this world natively: `siams eval` of the shipped agent on the
   * task with every spec fixed as the page shows it, and `siams env render` of the top view.
   */
  commandLines() {
    const { state, seed } = this.view.session;
    const specs = this.fields()
      .filter(([key]) => key.startsWith('spec.'))
      .map(([key, values]) => `--spec ${key.slice('spec.'.length)}=${values}`)
      .join(' ');
    const taskText = shellQuote(state.task);
    return [
      `siams eval --checkpoint web/policies/${state.scenario}.bin --tasks ${taskText} ${specs} --episodes 100 --seed ${seed}`,
      `siams env render --scenario ${state.scenario} --seed ${seed} --formula ${taskText} ${specs} --view top --out world.png`,
    ].join('\n');
  }
}

/** The specs of `state` as the CLI's `--specs FILE` reads them: `{scenario, specs: {PROP: spec}}`. */
export function specFile(state) {
  const specs = Object.fromEntries(state.areas.map((a) => [a.proposition, a.spec]));
  return { scenario: state.scenario, specs };
}

/** `s` quoted for a POSIX shell. */
function shellQuote(s) {
  return `'${s.replaceAll("'", "'\\''")}'`;
}
