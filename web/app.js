// The page's entry: starts its parts on the wasm API of crates/web, which Trunk publishes as
// `window.wasmBindings`. The playground (playground.js) announces each valid formula as a
// `siams-formula` event, which the world view (world.js) takes as its task; the world
// announces where its formula stands as `siams-world` events, which the playground's automaton
// highlights; the training panel (train.js) runs in a worker and announces each policy as
// `siams-policy`; the Fig. 6 card (embedding.js) follows the world's policy (`siams-agent`).
// The page's state is kept in its address (page-link.js), and the lessons (lessons.js) are
// links that set it up, shown to a class with the classroom's controls (classroom.js).

import { $ } from './dom.js';
import { startEmbedding } from './embedding.js';
import { guard } from './guard.js';
import { startClassroom } from './classroom.js';
import { renderLessons } from './lessons.js';
import { PageLink } from './page-link.js';
import { fillScenarioSelects } from './scenarios.js';
import { startPlayground } from './playground.js';
import { startTraining } from './train.js';
import { startWorld } from './world.js';

/** Resolves with the wasm exports once Trunk has initialised the module. */
function bindings() {
  return new Promise((resolve) => {
    if (window.wasmBindings && window.wasmBindings.analyze) {
      resolve(window.wasmBindings);
      return;
    }
    addEventListener('TrunkApplicationStarted', () => resolve(window.wasmBindings), { once: true });
  });
}

/** Starts the page's parts, sets it up from its address, and says it is ready. */
function start(api) {
  // Each part writes the address through the link, which starts once they all have.
  const save = () => link.save();
  // First: the world view and the training panel read their scenario select as they start.
  fillScenarioSelects(api);
  const playground = startPlayground(api, { onChange: save });
  // Before the world view, which announces its first policy (siams-agent) to it.
  guard(() => startEmbedding(api));
  const world = guard(() => startWorld(api));
  const training = guard(() => startTraining(api));
  const classroom = guard(() => startClassroom({ onChange: save }));
  const link = new PageLink(playground, { world, training, classroom });

  playground.enable();
  link.open(location.hash);
  renderLessons($('lessons'), (lesson) => guard(() => classroom?.openLesson(lesson)));
  link.listen();
  $('loading').hidden = true;
  // For the browser tests and the curious: when the page became ready, in ms since navigation.
  window.siamsReadyAt = performance.now();
  window.siamsReady = true;
}

bindings().then((api) => guard(() => start(api)));
