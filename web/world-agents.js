// Which policy drives the world view's agent, and which the second agent beside it (rival.js):
// the scenario's shipped one (agents.js) or the training panel's latest (`siams-policy`
// events), as the selects say. It shows what the policy is, or why there is none, starts the
// shipped agent running on arrival, and tells the page which policy drives the agent with
// `siams-agent` events (the Fig. 6 card listens).

import { describePolicy, shippedPolicy } from './agents.js';
import { $ } from './dom.js';
import { announce } from './events.js';
import { guard } from './guard.js';

/** The policies of the view's two agents (see the module comment). */
export class PolicyChoice {
  /**
   * @param {import('./world-session.js').WorldSession} session the view's world and policy.
   * @param {import('./rival.js').Rival} rival the second agent.
   * @param {import('./world-driver.js').PolicyDriver} driver runs the policy.
   */
  constructor(session, rival, driver) {
    this.session = session;
    this.rival = rival;
    this.driver = driver;
    /** @type {Uint8Array | null} The latest checkpoint from the training panel. */
    this.panelBytes = null;
    /** Whether the panel has sent a policy yet (the first one takes over). */
    this.panelSeen = false;
    /**
     * Whether the next policy to attach is to start running: on arrival (unless a test turns
     * it off), and after a link that says `run=1`.
     */
    this.runWhenAttached = window.siamsAutoplay !== false;
    /** The scenario whose shipped agent was last asked for. */
    this.attaching = null;
    /** Counts the policies attached, so the value map knows a new one. */
    this.serial = 0;
  }

  /** The policy source the select shows: `shipped` or `panel`. */
  source() {
    return $('world-policy-source').value;
  }

  /** Gives the view the chosen source's policy (and the second agent its own). */
  attach() {
    this.attachRival();
    if (this.source() === 'panel') {
      if (this.panelBytes) this.use(this.panelBytes, 'from the training panel');
      else this.none('none from the panel yet: train one below, or load a checkpoint');
      return;
    }
    const scenario = this.session.state.scenario;
    this.attaching = scenario;
    this.none('loading the shipped agent…');
    shippedPolicy(scenario).then(
      (bytes) => guard(() => this.shippedArrived(scenario, bytes)),
      (err) => guard(() => this.none(`the shipped agent did not load: ${err.message}`)),
    );
  }

  /** Takes `scenario`'s shipped policy file (null: none is shipped), unless the view moved on. */
  shippedArrived(scenario, bytes) {
    // The scenario or the source may have changed while the file came.
    if (this.source() !== 'shipped' || this.session.state.scenario !== scenario) return;
    if (!bytes) {
      this.none(`no agent is shipped for ${scenario}: train one below`);
      return;
    }
    this.use(bytes, 'shipped');
    if (this.session.policy && this.runWhenAttached) {
      this.runWhenAttached = false;
      if (!this.driver.running()) this.driver.toggle();
    }
  }

  /** Gives the second agent the chosen source's policy (none, the shipped one, the panel's). */
  attachRival() {
    const { rival } = this;
    const source = $('world-rival').value;
    const scenario = this.session.state.scenario;
    // Nothing to change: no redraw (an extra one as the page starts, with the arm's WebGPU
    // view coming up, made headless SwiftShader drop the training worker's WebGPU device).
    if (source === 'none' && rival.bytes === null) return;
    if (source === 'none') rival.setPolicy(null, '');
    else if (source === 'panel') rival.setPolicy(this.panelBytes, 'from the training panel');
    else {
      rival.setPolicy(null, '');
      shippedPolicy(scenario, 'rivals').then(
        (bytes) => guard(() => {
          if ($('world-rival').value !== 'shipped' || this.session.state.scenario !== scenario) return;
          if (bytes) rival.setPolicy(bytes, 'shipped');
          $('world-rival-note').textContent = bytes ? '' : `No second agent is shipped for ${scenario}.`;
          this.session.render();
        }),
        (err) => guard(() => { $('world-rival-note').textContent = `The second agent did not load: ${err.message}`; }),
      );
    }
    $('world-rival-note').textContent = source === 'panel' && !this.panelBytes
      ? 'None from the panel yet: train one below.' : '';
    this.session.render();
  }

  /** Takes the training panel's latest policy (a `siams-policy` event's checkpoint bytes). */
  takePanelPolicy(bytes) {
    this.panelBytes = bytes;
    // The panel's first policy takes over the agent; afterwards the select decides.
    if (!this.panelSeen) $('world-policy-source').value = 'panel';
    this.panelSeen = true;
    if (this.source() === 'panel') this.attach();
    else if ($('world-rival').value === 'panel') this.attachRival();
  }

  /** Has both agents take the most likely action (`greedy`) or sample theirs. */
  setGreedy(greedy) {
    this.session.world.set_policy_greedy(greedy);
    this.rival.setGreedy(greedy);
  }

  /** Drives the view's agent with the policy file `bytes` (`origin`: where it comes from). */
  use(bytes, origin) {
    const { session } = this;
    const result = session.world.set_policy(bytes, session.seed);
    session.policy = result.ok ? { ...result, serial: (this.serial += 1) } : null;
    if (result.ok) {
      const { label, about } = describePolicy(result, origin);
      showPolicy(label, about);
      announceAgent({ bytes, label: `${label} (${result.scenario})` });
    } else {
      showPolicy(`does not fit this world: ${result.error.message}`);
      announceAgent(null);
    }
    this.setGreedy($('world-policy-greedy').checked);
    if (!session.policy) this.driver.stop();
    this.driver.renderButtons();
  }

  /** No policy drives the view's agent; `label` says why. */
  none(label) {
    this.session.policy = null;
    announceAgent(null);
    showPolicy(label);
    this.driver.stop();
  }
}

/** Shows what the view's policy is (`label`) and what it was trained on (`about`). */
function showPolicy(label, about = '') {
  $('world-policy').textContent = label;
  $('world-policy-about').textContent = about;
}

/** Tells the page (the Fig. 6 card) which policy drives the agent: `{bytes, label}` or null. */
function announceAgent(agent) {
  announce('agent', agent);
}
