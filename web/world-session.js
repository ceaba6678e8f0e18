// The world view's shared state, which world.js and its parts (the world-*.js modules) read
// and change: the wasm `WorldView` (a fresh one for each scenario), its latest state, the
// episode seed and the task in force, the policy that drives the agent, and the error box.

import { $ } from './dom.js';
import { guard } from './guard.js';

/** The largest episode seed the seed field takes (its `max`). */
export const MAX_SEED = 0xffffffff;

/** The world view's state (see the module comment). */
export class WorldSession {
  /**
   * A world of `scenario`.
   *
   * @param {any} api the wasm exports (crates/web).
   * @param {string} scenario
   */
  constructor(api, scenario) {
    this.api = api;
    /** The wasm `WorldView`. */
    this.world = new api.WorldView(scenario);
    /** Its latest state (crates/web's `WorldState`). */
    this.state = this.world.state().state;
    /** The episode seed in force (the seed field's last valid value). */
    this.seed = 1;
    /** @type {string | null} The formula text the world was last asked to follow. */
    this.task = null;
    /**
     * @type {any} The policy that drives the agent (the world's `set_policy` result, with a
     *   `serial` number that tells a new one), or null.
     */
    this.policy = null;
    /** Draws the view after each change of state (world.js sets it). */
    this.render = () => {};
  }

  /**
   * Shows `message` in the world's error box; none hides the box.
   *
   * @param {string | null} message
   */
  showError(message) {
    const box = $('world-error');
    box.textContent = message ?? '';
    box.hidden = !message;
  }

  /**
   * Applies a `{ok, state}` / `{ok, error}` result of the world's and draws the view.
   *
   * @returns {boolean} whether it was ok.
   */
  apply(result) {
    if (!result) return false;
    if (!result.ok) {
      this.showError(result.error.message);
      this.render();
      return false;
    }
    this.showError(null);
    this.state = result.state;
    this.render();
    return true;
  }

  /** Starts a fresh episode at the seed in force. */
  reset() {
    return this.apply(this.world.reset(this.seed));
  }

  /**
   * Replaces the world with a fresh one of `scenario` (at its default specs), at the start of
   * an episode of the seed in force; nothing is drawn.
   *
   * @returns {boolean} whether the world could be made.
   */
  replace(scenario) {
    const next = guard(() => new this.api.WorldView(scenario));
    if (!next) return false;
    this.world.free();
    this.world = next;
    this.state = this.world.reset(this.seed).state;
    return true;
  }
}
