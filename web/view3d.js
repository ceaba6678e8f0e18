// The 3D view of the arm world (crates/web/src/view3d): creates the wasm `ArmView` on a canvas
// (WebGPU, else WebGL2) and wires the pointer to it — drag empty space to orbit, the wheel to
// zoom, drag a detectable sphere to change its cone spec (plain drag: around the cone's axis,
// θ and r_c; Shift+drag: along it, d and r_c). It draws on demand only: after each orbit, zoom,
// drag, resize, and whenever the page calls `redraw()`.

/** Radians of orbit per CSS pixel dragged. */
const ORBIT_PER_PIXEL = 0.008;
/** Zoom factor per wheel delta unit (pixels): exp(deltaY · ZOOM_PER_DELTA). */
const ZOOM_PER_DELTA = 0.0015;
/** How many times a view whose GPU device was lost is made again before giving up. */
const MAX_RECOVERIES = 3;

function report(err) {
  if (window.siamsReportError) window.siamsReportError(err);
}

/**
 * Attaches the 3D view to `canvas`.
 *
 * @param {HTMLCanvasElement} canvas the canvas to draw on (sized by CSS; the drawing buffer
 *   follows its size times devicePixelRatio)
 * @param {object} wasm the page's wasm exports (`window.wasmBindings`), with `ArmView`
 * @param {() => object | null} getWorld returns the current `WorldView` (or null while none)
 * @param {(prop: string, spec: {d: number, r_c: number, theta_deg: number, r_d: number}) => void}
 *   onSpecDrag called with each dragged, clamped spec; the page applies it (set_spec) — the
 *   view never changes the world itself
 * @returns {Promise<{view: object, backend: string, redraw: () => void, detach: () => void}>}
 *   (`view` and `backend` are getters: a view whose GPU device is lost is made again on the
 *   same canvas, up to MAX_RECOVERIES times); rejects when neither WebGPU nor WebGL2 works
 */
export async function attachArmView(canvas, wasm, getWorld, onSpecDrag) {
  let view = await wasm.ArmView.create(canvas);
  canvas.dataset.backend = view.backend();

  let recoveries = 0;
  let recovering = false;
  /** Replaces a view whose device was lost (headless SwiftShader WebGPU loses devices). */
  function recover() {
    if (recovering || recoveries >= MAX_RECOVERIES) return;
    recovering = true;
    recoveries += 1;
    wasm.ArmView.create(canvas)
      .then((fresh) => {
        const old = view;
        view = fresh;
        old.free();
        canvas.dataset.backend = view.backend();
        fitted = [0, 0]; // the fresh view has its own surface to size
        fit();
      })
      // The canvas keeps its first context kind: when that one cannot come back, stay blank.
      .catch(() => {})
      .finally(() => {
        recovering = false;
      });
  }

  let frame = 0;
  /** Draws once at the next animation frame (several requests make one frame). */
  function redraw() {
    if (frame) return;
    frame = requestAnimationFrame(() => {
      frame = 0;
      const world = getWorld();
      if (!world) return;
      try {
        if (view.is_lost()) {
          recover();
          return;
        }
        view.draw(world);
      } catch (err) {
        report(err);
      }
    });
  }

  let fitted = [0, 0]; // the surface's size after the last fit
  function fit() {
    const ratio = window.devicePixelRatio || 1;
    const width = Math.max(1, Math.round(canvas.clientWidth * ratio));
    const height = Math.max(1, Math.round(canvas.clientHeight * ratio));
    if (width === fitted[0] && height === fitted[1]) return;
    fitted = [width, height];
    try {
      view.resize(width, height);
    } catch (err) {
      report(err);
    }
    redraw();
  }

  function position(event) {
    const rect = canvas.getBoundingClientRect();
    return [event.clientX - rect.left, event.clientY - rect.top];
  }

  /** The pointer's gesture: null, {kind: 'orbit', x, y} or {kind: 'sphere', prop}. */
  let gesture = null;

  function onPointerDown(event) {
    if (event.button !== 0) return;
    const world = getWorld();
    if (!world) return;
    const [x, y] = position(event);
    let prop;
    try {
      prop = view.pick(world, x, y);
    } catch (err) {
      report(err);
      return;
    }
    gesture = prop ? { kind: 'sphere', prop } : { kind: 'orbit', x, y };
    canvas.style.cursor = prop ? 'grabbing' : 'move';
    canvas.setPointerCapture(event.pointerId);
    event.preventDefault();
  }

  function onPointerMove(event) {
    const world = getWorld();
    if (!world) return;
    const [x, y] = position(event);
    try {
      if (!gesture) {
        canvas.style.cursor = view.pick(world, x, y) ? 'grab' : '';
      } else if (gesture.kind === 'orbit') {
        view.orbit(-(x - gesture.x) * ORBIT_PER_PIXEL, (y - gesture.y) * ORBIT_PER_PIXEL);
        gesture.x = x;
        gesture.y = y;
        redraw();
      } else {
        const spec = view.drag_spec(world, gesture.prop, x, y, event.shiftKey);
        if (spec) {
          onSpecDrag(gesture.prop, spec);
          redraw();
        }
      }
    } catch (err) {
      report(err);
    }
  }

  function onPointerUp(event) {
    if (!gesture) return;
    gesture = null;
    canvas.style.cursor = '';
    if (canvas.hasPointerCapture(event.pointerId)) canvas.releasePointerCapture(event.pointerId);
  }

  function onWheel(event) {
    event.preventDefault();
    try {
      view.zoom(Math.exp(event.deltaY * ZOOM_PER_DELTA));
    } catch (err) {
      report(err);
    }
    redraw();
  }

  canvas.addEventListener('pointerdown', onPointerDown);
  canvas.addEventListener('pointermove', onPointerMove);
  canvas.addEventListener('pointerup', onPointerUp);
  canvas.addEventListener('pointercancel', onPointerUp);
  canvas.addEventListener('wheel', onWheel, { passive: false });
  canvas.style.touchAction = 'none';
  // Resizing the surface changes the canvas's own size: fitting in the observer's callback
  // would notify it again within the frame (the browser's "ResizeObserver loop" error).
  let fitFrame = 0;
  const observer = new ResizeObserver(() => {
    if (fitFrame) return;
    fitFrame = requestAnimationFrame(() => {
      fitFrame = 0;
      fit();
    });
  });
  observer.observe(canvas);
  fit();

  function detach() {
    observer.disconnect();
    canvas.removeEventListener('pointerdown', onPointerDown);
    canvas.removeEventListener('pointermove', onPointerMove);
    canvas.removeEventListener('pointerup', onPointerUp);
    canvas.removeEventListener('pointercancel', onPointerUp);
    canvas.removeEventListener('wheel', onWheel);
    if (frame) cancelAnimationFrame(frame);
    frame = 0;
    if (fitFrame) cancelAnimationFrame(fitFrame);
    fitFrame = 0;
  }

  return {
    get view() {
      return view;
    },
    get backend() {
      return view.backend();
    },
    redraw,
    detach,
  };
}
