// Driving the world view's agent with its policy: a step at a time (Step policy), or running
// (Run policy) at the speed the select says, the second agent (rival.js) stepped beside it and
// a fresh episode a second after both have ended. Dragging an area meanwhile changes what the
// agent aims for.

import { $ } from './dom.js';
import { guard } from './guard.js';

/** The running policy's speeds: a step every `ms`, or (`null`) as many as a frame holds. */
const POLICY_SPEEDS = {
  slow: { ms: 500 },
  normal: { ms: 100 },
  fast: { ms: 20 },
  max: { ms: null },
};

/** How often the running policy's loop looks at the clock (ms). */
const TICK_MS = 16;

/** How long one frame of the fastest speed steps before it draws (ms). */
const FRAME_BUDGET_MS = 12;

/** How long an episode's outcome shows before the running policy starts a fresh one (ms). */
const OUTCOME_MS = 1000;

/** The policy's driving of the view's agent and the second agent (see the module comment). */
export class PolicyDriver {
  /**
   * @param {import('./world-session.js').WorldSession} session the view's world and policy.
   * @param {import('./rival.js').Rival} rival the second agent.
   */
  constructor(session, rival) {
    this.session = session;
    this.rival = rival;
    /** The Run-policy loop (an interval), while running. */
    this.timer = null;
    /** When the running policy last stepped (performance.now()). */
    this.lastStep = 0;
    /** When both episodes were seen ended while running (performance.now()), or null. */
    this.endedAt = null;
  }

  /** Whether the policy runs. */
  running() {
    return this.timer !== null;
  }

  /** Enables Run and Step while there is a policy; Run's label says what it does. */
  renderButtons() {
    const policy = this.session.policy;
    $('world-policy-run').disabled = !policy;
    $('world-policy-step').disabled = !policy || this.running();
    $('world-policy-run').textContent = this.running() ? 'Stop policy' : 'Run policy';
  }

  /** One policy step; at the episode's end, a fresh episode when running. */
  step() {
    const { session } = this;
    if (this.bothDone(session.state)) {
      if (this.running()) session.reset();
      return;
    }
    session.apply(this.stepBoth(session.state));
  }

  /** Stops the running policy (if it runs). */
  stop() {
    if (this.timer !== null) clearInterval(this.timer);
    this.timer = null;
    this.renderButtons();
  }

  /** Runs the policy, or stops it when it runs (the Run policy button). */
  toggle() {
    if (this.running()) {
      this.stop();
      return;
    }
    this.endedAt = null;
    this.timer = setInterval(() => guard(() => this.tick()), TICK_MS);
    this.renderButtons();
  }

  /**
   * What the running policy does at each look at the clock: a step when the speed's interval
   * has passed, or at `max` as many steps as fit in a frame's budget with one drawing; at an
   * episode's end the outcome shows for a second, then a fresh episode starts.
   */
  tick() {
    const { session } = this;
    if (this.bothDone(session.state)) {
      this.endedAt ??= performance.now();
      if (performance.now() - this.endedAt < OUTCOME_MS) return;
      this.endedAt = null;
      session.reset();
      return;
    }
    const speed = POLICY_SPEEDS[$('world-policy-speed').value] ?? POLICY_SPEEDS.normal;
    if (speed.ms !== null && performance.now() - this.lastStep < speed.ms) return;
    this.lastStep = performance.now();
    if (speed.ms !== null) {
      session.apply(this.stepBoth(session.state));
      return;
    }
    // As fast as possible: steps without drawing until the frame's budget is spent.
    let last = { ok: true, state: session.state };
    const until = performance.now() + FRAME_BUDGET_MS;
    do {
      last = this.stepBoth(last.state);
    } while (last.ok && !this.bothDone(last.state) && performance.now() < until);
    session.apply(last);
  }

  /**
   * One step of the view's policy and of the second agent's, each while its episode runs:
   * the view's result (`current` unchanged when only the second agent moved).
   */
  stepBoth(current) {
    this.rival.step();
    return current.done ? { ok: true, state: current } : this.session.world.policy_step();
  }

  /** Whether the episode is over for the view's agent (at `current`) and the second one. */
  bothDone(current) {
    return current.done && this.rival.done();
  }
}
