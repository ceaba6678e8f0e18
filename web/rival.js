// A second agent beside the world view's own, on the same map: its own `WorldView` kept at
// the view's scenario, task, specs, spec ranges and episode (seed and resets), driven by
// another policy (the shipped Naive agent, or the training panel's), stepped with the view's
// policy, and drawn with its own trail — so the paper's comparison of methods can be watched.

import { statusWord } from './status-text.js';
import { Trails } from './trails.js';

/** The second agent (see the module comment). */
export class Rival {
  constructor(api) {
    this.api = api;
    this.bytes = null; // the rival's policy file, or null: no rival
    this.origin = '';
    this.view = null; // its WorldView, once synced
    this.state = null; // its last state
    this.info = null; // its policy's {method, obs, …}, when it fits the scenario
    this.problem = null; // why it cannot run here, if it cannot
    this.trails = new Trails();
    this.greedy = false;
  }

  /** Uses the policy file `bytes` (`origin`: where it comes from), or none. */
  setPolicy(bytes, origin) {
    this.bytes = bytes;
    this.origin = origin;
    this.view?.free();
    this.view = null;
    this.state = null;
    this.info = null;
    this.problem = null;
    this.trails = new Trails();
  }

  /** Whether a rival runs beside the view's agent now. */
  active() {
    return Boolean(this.view && this.info);
  }

  /** Whether the rival's episode is over (or there is none to run). */
  done() {
    return !this.active() || this.state.done;
  }

  /** Takes the most likely action (or samples), as the view's agent does. */
  setGreedy(greedy) {
    this.greedy = greedy;
    if (this.active()) this.view.set_policy_greedy(greedy);
  }

  /** Brings the rival's world to the view's state `p`: scenario, ranges, task, specs, episode. */
  sync(p) {
    if (!this.bytes) return;
    if (!this.view || this.state.scenario !== p.scenario) this.start(p);
    if (!this.active()) return;
    const use = (result) => {
      if (result?.ok) this.state = result.state;
    };
    if (this.state.paper_ranges !== p.paper_ranges) use(this.view.set_paper_ranges(p.paper_ranges));
    if (this.state.task !== p.task) use(this.view.set_formula(p.task));
    for (const area of p.areas) {
      const mine = this.state.areas.find((a) => a.proposition === area.proposition);
      if (mine && JSON.stringify(mine.spec) !== JSON.stringify(area.spec)) {
        use(this.view.set_spec(area.proposition, area.spec));
      }
    }
    // A fresh episode of the view's is a fresh one of the rival's, from the same start.
    if (p.steps === 0 && (this.state.steps !== 0 || this.state.seed !== p.seed)) use(this.view.reset(p.seed));
    this.trails.observe(this.state);
  }

  /** A fresh world of `p`'s scenario with the rival's policy, or why it cannot run there. */
  start(p) {
    this.view?.free();
    this.view = new this.api.WorldView(p.scenario);
    this.state = this.view.state().state;
    const result = this.view.set_policy(this.bytes, p.seed);
    this.info = result.ok ? result : null;
    this.problem = result.ok ? null : result.error.message;
    if (this.info) this.view.set_policy_greedy(this.greedy);
    this.trails = new Trails();
  }

  /** One step of the rival's policy, unless its episode is over. */
  step() {
    if (this.done()) return;
    const result = this.view.policy_step();
    // Its trail takes the step when the view draws next (`sync`).
    if (result.ok) this.state = result.state;
  }

  /** Forgets the rival's trails but its place now. */
  clearTrails() {
    this.trails.clear();
  }

  /** Draws its trail and its agent, a ring in `colour`, with `toCanvas` and the map's scale. */
  draw(g, toCanvas, scale, colour) {
    if (!this.active()) return;
    this.trails.draw(g, toCanvas, colour);
    const [cx, cy] = toCanvas(this.state.agent[0], this.state.agent[1]);
    const r = (this.state.agent_radius ?? 0.12) * scale;
    g.save();
    g.beginPath();
    g.arc(cx, cy, r, 0, 2 * Math.PI);
    g.lineWidth = 3;
    g.strokeStyle = colour;
    g.stroke();
    if (this.state.heading_deg !== null) {
      const h = (this.state.heading_deg * Math.PI) / 180;
      g.beginPath();
      g.moveTo(cx, cy);
      g.lineTo(cx + Math.cos(h) * 0.7 * scale, cy - Math.sin(h) * 0.7 * scale);
      g.stroke();
    }
    g.restore();
  }

  /** One line on where the rival stands, or why it does not run. */
  describe() {
    if (!this.bytes) return '';
    if (this.problem) return `Beside it (${this.origin}): does not fit this world — ${this.problem}`;
    if (!this.active()) return '';
    const s = this.state;
    return `Beside it, the cyan ring: ${this.info.method} on ${this.info.obs}, ${this.origin} — `
      + `step ${s.steps}, ${statusWord(s.status)}`;
  }
}
