// The paper's Fig. 6 in the page: the world view's policy (`siams-agent` events) rolls out
// episodes of its own scenario, an episode per task so the page stays responsive; the wasm
// `Embedding` (crates/web/src/embedding.rs, the same rollouts as `siams embed`) projects their
// embeddings to 3-D by PCA and colours each point by its next symbol and by its spec. This
// module runs the collection and says where it stands; embedding-plot.js draws the points in a
// canvas you can rotate and reads out the one under the pointer.

import { $ } from './dom.js';
import { EmbeddingPlot } from './embedding-plot.js';
import { onPageEvent } from './events.js';
import { readNumber } from './fields.js';
import { guard } from './guard.js';

/** The largest seed the seed field takes. */
const MAX_SEED = 0xffffffff;

/**
 * Starts the card. `api` is the wasm exports. The world view announces the policy that drives
 * its agent with a `siams-agent` event on `window` (detail: `{bytes, label}`, or null).
 */
export function startEmbedding(api) {
  const plot = new EmbeddingPlot($('embed-canvas'));
  const run = $('embed-run');
  let agent = null; // {bytes, label} of the world view's policy
  let figureOf = null; // the policy the figure shows ({bytes, label})
  let collecting = null; // {embedding, of, timer} while collecting

  const status = (text) => {
    $('embed-status').textContent = text;
  };

  function renderButtons() {
    run.textContent = collecting ? 'Stop' : 'Collect';
    run.disabled = !collecting && !agent;
  }

  /** Says what the figure shows (or how to make one); nothing while collecting. */
  function describe() {
    if (!collecting) status(figureText(plot.figure, figureOf, agent));
  }

  /** Starts collecting the fields' episodes of the world view's policy. */
  function start() {
    const read = readFields();
    if (typeof read === 'string') {
      status(read);
      return;
    }
    let embedding;
    try {
      embedding = new api.Embedding(agent.bytes, read.seed, read.episodes);
    } catch (err) {
      status(`Could not collect: ${err.message ?? err}`);
      return;
    }
    collecting = { embedding, of: agent, timer: setTimeout(() => guard(next), 0) };
    status(`Episode 0 of ${read.episodes}…`);
    renderButtons();
  }

  /** Collects the next episode, or ends the collection when it is done or fails. */
  function next() {
    const { embedding } = collecting;
    const progress = embedding.step();
    if (!progress.ok) {
      finish(`Stopped: ${progress.error.message}`);
      return;
    }
    if (embedding.is_done()) {
      finish();
      return;
    }
    status(`Episode ${progress.episodes} of ${progress.of}: ${progress.points.toLocaleString('en')} steps with a next symbol…`);
    collecting.timer = setTimeout(() => guard(next), 0);
  }

  /** Ends the collection and draws what it gathered (also when stopped early). */
  function finish(message = null) {
    const { embedding, of, timer } = collecting;
    clearTimeout(timer);
    collecting = null;
    const result = embedding.figure();
    embedding.free();
    renderButtons();
    if (!result.ok) {
      status(message ?? `No figure: ${result.error.message}`);
      return;
    }
    figureOf = of;
    plot.show(result);
    describe();
    if (message) status(message);
  }

  plot.listen();
  run.addEventListener('click', () => guard(() => (collecting ? finish('Stopped early: the figure shows the episodes collected.') : start())));
  onPageEvent('agent', (detail) => guard(() => {
    agent = detail;
    renderButtons();
    describe();
  }));

  // For the browser tests and the curious.
  window.siamsEmbedding = {
    figure: () => plot.figure,
    collecting: () => collecting !== null,
    view: () => ({ ...plot.view }),
    /** Where point `i` of the figure is drawn, in CSS pixels from the canvas's corner. */
    screenPoint: (i) => plot.screenPoint(i),
  };
  renderButtons();
  describe();
  plot.draw();
}

/**
 * The episodes and seed the fields ask for, or the message that says why they cannot be used.
 *
 * @returns {{episodes: number, seed: number} | string}
 */
function readFields() {
  const episodes = readNumber($('embed-episodes'), { whole: true, min: 1 });
  const seed = readNumber($('embed-seed'), { whole: true, min: 0 });
  if (!episodes.ok) return episodes.message;
  if (!seed.ok) return seed.message;
  if (seed.value > MAX_SEED) return `Seed: ${seed.value} is above ${MAX_SEED}`;
  return { episodes: episodes.value, seed: seed.value };
}

/**
 * What the card says of `figure` (made with the policy `figureOf`) while the world view's
 * policy is `agent`: how to make one, or what it shows and whether the policy changed since.
 */
function figureText(figure, figureOf, agent) {
  if (!figure) {
    return agent
      ? `Collect episodes of ${agent.label} to see its embeddings.`
      : 'No policy drives the world view\'s agent yet: its shipped agent loads, or train one below.';
  }
  const [a, b, c] = figure.explained_variance_ratio.map((r) => `${(100 * r).toFixed(1)} %`);
  let stale = '';
  if (!agent) stale = ` Made with ${figureOf.label}; the world view has no policy now.`;
  else if (agent.bytes !== figureOf.bytes) stale = ` Made with ${figureOf.label}: the world view's policy has changed since.`;
  return `${figure.points.length.toLocaleString('en')} steps of ${figure.episodes} episodes, `
    + `${figure.embedding_dim}-dimensional embeddings; the three components explain ${a}, ${b} and ${c} of their variance.${stale}`;
}
