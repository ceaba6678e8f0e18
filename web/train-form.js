// The training panel's form: the TrainConfig it describes, its defaults (crates/web's for the
// scenario, `train_form_defaults`; the page's own for the workers field), a loaded run's
// configuration put back into it, which of its fields a run in progress still takes, and its
// part of the page's link (`train.NAME` for the control `train-NAME`).

import { $ } from './dom.js';
import { defaultChoice, readNumber, shortestF32 } from './fields.js';

/**
 * The form's numeric fields: id → [path in the TrainConfig, whether it is a whole number]. Their
 * defaults, and the selects', are crates/web's (`train_form_defaults`), never written here.
 *
 * @type {Record<string, [string[], boolean]>}
 */
const NUMBERS = {
  'train-seed': [['seed'], true],
  'train-envs': [['ppo', 'envs'], true],
  'train-steps': [['ppo', 'steps'], true],
  'train-lr': [['ppo', 'lr'], false],
  'train-epochs': [['ppo', 'epochs'], true],
  'train-minibatch': [['ppo', 'minibatch_size'], true],
  'train-workers': [['ppo', 'shards'], true],
  'train-entropy': [['ppo', 'entropy_coef'], false],
  'train-test-every': [['test', 'every_updates'], true],
  'train-test-episodes': [['test', 'episodes_per_task'], true],
  'train-total': [['total_steps'], true],
};

/**
 * The CPU workers a pixel run gets unless the form says otherwise: one per core (the training
 * worker and its helpers, web/shard-worker.js), at most four. Each minibatch is split into as
 * many shards (`ppo.shards`). A `state` run gets one: its small products cost nearly as much
 * for half a minibatch as for a whole one, so a helper gained nothing there (measured:
 * docs/results/bench/page-workers-2026-12-21).
 */
const PIXEL_WORKERS = Math.max(1, Math.min(navigator.hardwareConcurrency || 1, 4));

/** Form fields a run in progress still takes: its step budget, and how often it is drawn. */
const CHANGEABLE = new Set(['train-total', 'train-draw-every']);

/** Form fields that may stay empty: the trainer then uses the scenario's default. */
const OPTIONAL = new Set(['train-entropy']);

/** The form's selects that hold a TrainConfig field: id → the field. */
const CHOICES = {
  'train-method': 'method',
  'train-curriculum': 'curriculum',
  'train-obs': 'obs',
  'train-gaussian-std': 'gaussian_std',
};

/** The field whose default is the page's own, not the config's (followWorkersDefault). */
const PAGE_DEFAULT = new Set(['train-workers']);

/** Form fields of some scenarios only (disabled, and not sent, for the others). */
const SCENARIO_ONLY = { 'train-gaussian-std': 'arm' };

/** Whether the form field `id` applies to `scenario`. */
const appliesTo = (id, scenario) => (SCENARIO_ONLY[id] ?? scenario) === scenario;

/** The form's controls: its selects and fields. */
const formControls = () => [.../** @type {NodeListOf<HTMLSelectElement | HTMLInputElement>} */ (
  document.querySelectorAll('#train-form select, #train-form input'))];

/** The value at `path` in `config` (undefined where it has none). */
function valueAt(config, path) {
  let at = config;
  for (const key of path) at = at?.[key];
  return at;
}

/**
 * The TrainConfig the form describes; throws a message naming a field that does not hold a
 * non-negative number (a whole one where the config needs one). Upper bounds are the trainer's
 * to check: its error names the config field and its limit.
 *
 * @returns {import('./protocol.js').TrainConfig}
 */
export function configFromForm() {
  const scenario = $('train-scenario').value;
  /** @type {import('./protocol.js').TrainConfig} */
  const config = {
    scenario,
    method: $('train-method').value,
    curriculum: $('train-curriculum').value,
    obs: $('train-obs').value,
    ppo: {},
    test: {},
  };
  if (appliesTo('train-gaussian-std', scenario)) config.gaussian_std = $('train-gaussian-std').value;
  for (const [id, [path, whole]] of Object.entries(NUMBERS)) {
    const input = $(id);
    // An empty optional field leaves the scenario's default to the trainer.
    if (OPTIONAL.has(id) && input.value.trim() === '' && !input.validity.badInput) continue;
    const read = readNumber(input, { whole, min: 0 });
    if (!read.ok) throw new Error(read.message);
    let at = config;
    for (const key of path.slice(0, -1)) at = at[key];
    at[path[path.length - 1]] = read.value;
  }
  return config;
}

/**
 * Puts a run's configuration back into the form (after loading a checkpoint).
 *
 * @param {import('./protocol.js').TrainConfig} config
 */
export function formFromConfig(config) {
  $('train-scenario').value = config.scenario;
  $('train-method').value = config.method;
  $('train-curriculum').value = config.curriculum;
  $('train-obs').value = config.obs;
  $('train-gaussian-std').value = config.gaussian_std ?? 'state_independent';
  for (const [id, [path]] of Object.entries(NUMBERS)) {
    const at = valueAt(config, path);
    if (at !== undefined) $(id).value = String(at);
  }
}

/** The workers field's default for the chosen observation; its value follows while untouched. */
export function followWorkersDefault() {
  const field = $('train-workers');
  const untouched = field.value === field.defaultValue;
  field.defaultValue = String($('train-obs').value === 'pixels' ? PIXEL_WORKERS : 1);
  if (untouched) field.value = field.defaultValue;
}

/**
 * Makes the form's defaults those of a run of the chosen scenario, as crates/web describes it
 * (`api.train_form_defaults`): each field and select still at its old default takes the new
 * one, a value typed or chosen stays, and an optional field shows its default as placeholder.
 */
export function followScenarioDefaults(api) {
  const result = api.train_form_defaults($('train-scenario').value);
  if (!result.ok) throw new Error(result.error.message);
  const { config } = result;
  for (const [id, [path]] of Object.entries(NUMBERS)) {
    if (PAGE_DEFAULT.has(id)) continue;
    const value = valueAt(config, path);
    const input = $(id);
    if (OPTIONAL.has(id)) {
      input.placeholder = `default: ${String(shortestF32(value))}`;
      continue;
    }
    const untouched = input.value === input.defaultValue;
    input.defaultValue = String(value);
    if (untouched) input.value = input.defaultValue;
  }
  for (const [id, key] of Object.entries(CHOICES)) {
    const select = $(id);
    const untouched = select.value === defaultChoice(select);
    for (const option of select.options) option.defaultSelected = option.value === config[key];
    if (untouched) select.value = config[key];
  }
  followWorkersDefault();
}

/**
 * Enables the form's controls that apply: to the chosen scenario, and, once a run exists
 * (`haveRun`), only those a run still takes (its configuration is fixed; the step budget can
 * be raised, the drawing changed).
 */
export function enableForm(haveRun) {
  const scenario = $('train-scenario').value;
  for (const el of formControls()) {
    el.disabled = (haveRun && !CHANGEABLE.has(el.id)) || !appliesTo(el.id, scenario);
  }
}

/**
 * The form's part of the page's link: every control that is not at its default.
 *
 * @returns {[string, string][]}
 */
export function formLinkFields() {
  return formControls()
    .filter((el) => (el instanceof HTMLSelectElement
      ? el.value !== defaultChoice(el)
      : el.value !== el.defaultValue))
    .map((el) => [`train.${el.id.slice('train-'.length)}`, el.value]);
}

/**
 * Takes the form's fields of a link, deleting them from `fields`.
 *
 * @param {any} api the wasm exports (the scenario's defaults).
 * @param {Map<string, string>} fields
 * @returns {string[]} notes on what could not be used.
 */
export function applyFormLink(api, fields) {
  const notes = [];
  // The scenario first: the other fields' defaults follow it.
  const scenario = fields.get('train.scenario');
  if (scenario !== undefined && [...$('train-scenario').options].some((o) => o.value === scenario)) {
    $('train-scenario').value = scenario;
    followScenarioDefaults(api);
  }
  // The observation next: the workers field's default follows it.
  const obs = fields.get('train.obs');
  if (obs !== undefined && [...$('train-obs').options].some((o) => o.value === obs)) {
    $('train-obs').value = obs;
    followWorkersDefault();
  }
  for (const el of formControls()) {
    const key = `train.${el.id.slice('train-'.length)}`;
    const value = fields.get(key);
    if (value === undefined) continue;
    fields.delete(key);
    const note = el instanceof HTMLSelectElement ? takeChoice(el, key, value) : takeNumber(/** @type {HTMLInputElement} */ (el), key, value);
    if (note) notes.push(note);
  }
  return notes;
}

/** Sets the select `el` (its link field `key`) to `value`; a note when it is not an option. */
function takeChoice(el, key, value) {
  if ([...el.options].some((o) => o.value === value)) {
    el.value = value;
    return null;
  }
  return `${key} = ${JSON.stringify(value)} is not one of ${[...el.options].map((o) => o.value).join(', ')}`;
}

/** Sets the field `el` (its link field `key`) to `value`; a note, and no change, when it cannot hold it. */
function takeNumber(el, key, value) {
  const before = el.value;
  el.value = value;
  const read = readNumber(el, { whole: NUMBERS[el.id]?.[1] ?? false, min: 0 });
  if (read.ok || (OPTIONAL.has(el.id) && value.trim() === '')) return null;
  el.value = before;
  return `${key}: ${read.message}`;
}
