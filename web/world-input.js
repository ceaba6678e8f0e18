// The person's input on the world view: dragging a detectable area's disc on the map (or its
// rim, to resize it), the cursor over a disc, and the keys that drive the agent by hand, which
// take it over from the policy.

import { guard } from './guard.js';
import { mapTransform } from './world-map.js';

/**
 * Lets the pointer drag the areas on the canvas `map`.
 *
 * @param {HTMLCanvasElement} map
 * @param {import('./world-session.js').WorldSession} session the view's world.
 */
export function listenToMap(map, session) {
  let drag = null; // {proposition, rim} while a disc is being dragged

  /** The floor point under the pointer of `event`. */
  function floorPoint(event) {
    const rect = map.getBoundingClientRect();
    const cx = ((event.clientX - rect.left) / rect.width) * map.width;
    const cy = ((event.clientY - rect.top) / rect.height) * map.height;
    return mapTransform(map, session.state).toWorld(cx, cy);
  }

  map.addEventListener('pointerdown', (event) => guard(() => {
    map.focus();
    const [x, y] = floorPoint(event);
    const grabbed = session.world.grab(x, y);
    if (!grabbed) return;
    drag = grabbed;
    map.setPointerCapture(event.pointerId);
    map.classList.add('dragging');
    event.preventDefault();
  }));
  map.addEventListener('pointermove', (event) => guard(() => {
    const { world } = session;
    const [x, y] = floorPoint(event);
    if (!drag) {
      map.style.cursor = world.grab(x, y) ? 'grab' : 'default';
      return;
    }
    session.apply(drag.rim ? world.drag_rim(drag.proposition, x, y) : world.drag_area(drag.proposition, x, y));
  }));
  const endDrag = () => {
    drag = null;
    map.classList.remove('dragging');
  };
  map.addEventListener('pointerup', endDrag);
  map.addEventListener('pointercancel', endDrag);
}

/**
 * Lets the keys the world knows drive the agent while the focus is in `card` (but not in one of
 * its fields); `takeOver()` runs first (it stops the policy).
 *
 * @param {HTMLElement} card
 * @param {import('./world-session.js').WorldSession} session
 * @param {() => void} takeOver
 */
export function listenToKeys(card, session, takeOver) {
  card.addEventListener('keydown', (event) => guard(() => {
    if (event.target instanceof HTMLInputElement || event.target instanceof HTMLSelectElement) return;
    if (event.altKey || event.ctrlKey || event.metaKey || !session.world.handles_key(event.key)) return;
    event.preventDefault();
    // Driving by hand takes the agent over from the policy.
    takeOver();
    session.apply(session.world.key(event.key));
  }));
}
