// The arm world's 3D view in the world view (view3d.js): loaded the first time the arm world
// shows, so the rest of the page works where the 3D view cannot; its sphere drags are applied
// to the world as cone specs, and the backend it draws with is named under it.

import { $ } from './dom.js';
import { guard } from './guard.js';

/** The 3D view's place in the world view (see the module comment). */
export class ArmViewSlot {
  /** @param {import('./world-session.js').WorldSession} session the view's world. */
  constructor(session) {
    this.session = session;
    /** The attached view (view3d.js's `attachArmView`), or null. */
    this.view = null;
    /** The view on its way, or null. */
    this.pending = null;
  }

  /** Starts the 3D view when the world is the arm's and no view is there or on its way. */
  ensure() {
    const { session } = this;
    if (session.state.env !== 'arm' || this.view || this.pending) return;
    const canvas = $('arm-view');
    const label = $('arm-view-backend');
    label.textContent = 'starting…';
    // Loaded on demand, so the rest of the page works even where the 3D view cannot.
    this.pending = import('./view3d.js')
      .then(({ attachArmView }) => attachArmView(canvas, session.api, () => session.world, (proposition, spec) => {
        guard(() => session.apply(session.world.set_spec(proposition, { kind: 'cone', ...spec })));
      }))
      .then((view) => {
        this.view = view;
        label.textContent = view.backend;
        canvas.dataset.backend = view.backend;
        this.redraw();
      })
      .catch((err) => {
        label.textContent = `unavailable: ${err?.message ?? err}`;
        canvas.dataset.backend = 'none';
      });
  }

  /** Draws the view again (when there is one). */
  redraw() {
    if (this.view) guard(() => this.view.redraw());
  }

  /** The proposition whose sphere is under CSS pixel (x, y) of the view, or null. */
  pick(x, y) {
    return this.view ? this.view.view.pick(this.session.world, x, y) ?? null : null;
  }
}
