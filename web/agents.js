// The shipped agents: one policy file per scenario in web/policies/ (trained natively; its
// README says how), and a second agent for some scenarios to run beside it (another method,
// trained alike), listed in web/policies/index.json and fetched when first shown — never
// before the page is ready. And the words that say what a policy is.

/** The list of shipped policy files: `{"policies": {SCENARIO: {"file": NAME}}, "rivals": {…}}`. */
const INDEX = new URL('./policies/index.json', import.meta.url);

let index = null; // the list, once asked for (a Promise)
const files = new Map(); // "list/scenario" → Promise of the policy file's bytes, or of null

/**
 * The shipped policy file of `scenario` in `list` (`policies`: the world view's agent;
 * `rivals`: the second agent beside it), or null when none is shipped. A file that fails to
 * arrive is an error (and is asked for again next time).
 *
 * @returns {Promise<Uint8Array | null>}
 */
export function shippedPolicy(scenario, list = 'policies') {
  index ??= fetch(INDEX).then((r) => {
    if (!r.ok) throw new Error(`the list of shipped agents did not load (HTTP ${r.status})`);
    return r.json();
  });
  const key = `${list}/${scenario}`;
  if (!files.has(key)) {
    const bytes = index.then(async (shipped) => {
      const entry = shipped[list]?.[scenario];
      if (!entry) return null;
      const r = await fetch(new URL(`./policies/${entry.file}`, import.meta.url));
      if (!r.ok) throw new Error(`${entry.file} did not load (HTTP ${r.status})`);
      return new Uint8Array(await r.arrayBuffer());
    });
    bytes.catch(() => files.delete(key));
    files.set(key, bytes);
  }
  return files.get(key);
}

const steps = (n) => (n >= 1e6 ? `${(n / 1e6).toFixed(1)} M` : n.toLocaleString('en'));

/**
 * What a policy is, in words: `{label, about}` for the world view's policy line and the
 * "trained on" line below it.
 *
 * @param {{method: string, obs: string, scenario: string, seed: number, about: Record<string, any>}} info
 *   the world's `set_policy` result.
 * @param {string} origin where it comes from ("shipped", "from the training panel").
 */
export function describePolicy(info, origin) {
  const a = info.about;
  const label = `${info.method} on ${info.obs}, ${origin}`;
  const trained = `Trained on: ${info.scenario}, seed ${info.seed}, ${steps(a.env_steps)} steps, `
    + `curriculum level ${a.level} of ${a.max_level}${a.completed ? ' (passed)' : ''}`;
  const rate = (s) => `${s.mean_success.toFixed(3)} over ${s.tasks} tasks × ${s.episodes_per_task} episodes`;
  const success = a.fresh
    ? `. Success on fresh specs: ${rate(a.fresh)}${a.holdout ? `; inside the held-out region: ${rate(a.holdout)}` : ''}.`
    : '. Not evaluated yet: the panel\'s tests are its only measure.';
  return { label, about: trained + success };
}
