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

/** Shows `err` in the page's error banner (web/panic.js), where there is one. */
function report(err) {
  if (window.siamsReportError) window.siamsReportError(err);
}

/**
 * Attaches the 3D view to `canvas`.
 *
 * @param {HTMLCanvasElement} canvas the canvas to draw on (sized by CSS; the drawing buffer
 *   follows its size times devicePixelRatio)
 * @param {any} wasm the page's wasm exports (`window.wasmBindings`), with `ArmView`
 * @param {() => object | null} getWorld returns the current `WorldView` (or null while none)
 * @param {(prop: string, spec: {d: number, r_c: number, theta_deg: number, r_d: number}) => void}
 *   onSpecDrag called with each dragged, clamped spec; the page applies it (set_spec) — the
 *   view never changes the world itself
 * @returns {Promise<{view: any, backend: string, redraw: () => void, detach: () => void}>}
 *   (`view` and `backend` are getters: a view whose GPU device is lost is made again on the
 *   same canvas, up to MAX_RECOVERIES times); rejects when neither WebGPU nor WebGL2 works
 */
export async function attachArmView(canvas, wasm, getWorld, onSpecDrag) {
  const view = await wasm.ArmView.create(canvas);
  canvas.dataset.backend = view.backend();
  const attached = new AttachedView(canvas, wasm, view, getWorld, onSpecDrag);
  attached.listen();
  return {
    get view() {
      return attached.view;
    },
    get backend() {
      return attached.view.backend();
    },
    redraw: () => attached.redraw(),
    detach: () => attached.detach(),
  };
}

/** The 3D view on its canvas, with the pointer wired to it (see `attachArmView`). */
class AttachedView {
  /**
   * @param {HTMLCanvasElement} canvas
   * @param {any} wasm
   * @param {any} view the wasm `ArmView` made on `canvas`.
   * @param {() => object | null} getWorld
   * @param {(prop: string, spec: object) => void} onSpecDrag
   */
  constructor(canvas, wasm, view, getWorld, onSpecDrag) {
    this.canvas = canvas;
    this.wasm = wasm;
    this.view = view;
    this.getWorld = getWorld;
    this.onSpecDrag = onSpecDrag;
    /** How many times the view has been made again after a lost device. */
    this.recoveries = 0;
    this.recovering = false;
    /** The animation frame that draws, or 0. */
    this.frame = 0;
    /** The surface's size after the last fit. */
    this.fitted = [0, 0];
    /** The animation frame that fits the surface to the canvas, or 0. */
    this.fitFrame = 0;
    /** The pointer's gesture: null, {kind: 'orbit', x, y} or {kind: 'sphere', prop}. */
    this.gesture = null;
    this.onPointerDown = this.onPointerDown.bind(this);
    this.onPointerMove = this.onPointerMove.bind(this);
    this.onPointerUp = this.onPointerUp.bind(this);
    this.onWheel = this.onWheel.bind(this);
    // Resizing the surface changes the canvas's own size: fitting in the observer's callback
    // would notify it again within the frame (the browser's "ResizeObserver loop" error).
    this.observer = new ResizeObserver(() => {
      if (this.fitFrame) return;
      this.fitFrame = requestAnimationFrame(() => {
        this.fitFrame = 0;
        this.fit();
      });
    });
  }

  /** Wires the pointer, the wheel and resizing to the view, and fits it to the canvas. */
  listen() {
    const { canvas } = this;
    canvas.addEventListener('pointerdown', this.onPointerDown);
    canvas.addEventListener('pointermove', this.onPointerMove);
    canvas.addEventListener('pointerup', this.onPointerUp);
    canvas.addEventListener('pointercancel', this.onPointerUp);
    canvas.addEventListener('wheel', this.onWheel, { passive: false });
    canvas.style.touchAction = 'none';
    this.observer.observe(canvas);
    this.fit();
  }

  /** Replaces a view whose device was lost (headless SwiftShader WebGPU loses devices). */
  recover() {
    if (this.recovering || this.recoveries >= MAX_RECOVERIES) return;
    this.recovering = true;
    this.recoveries += 1;
    this.wasm.ArmView.create(this.canvas)
      .then((fresh) => {
        const old = this.view;
        this.view = fresh;
        old.free();
        this.canvas.dataset.backend = this.view.backend();
        this.fitted = [0, 0]; // the fresh view has its own surface to size
        this.fit();
      })
      // The canvas keeps its first context kind: when that one cannot come back, stay blank.
      .catch(() => {})
      .finally(() => {
        this.recovering = false;
      });
  }

  /** Draws once at the next animation frame (several requests make one frame). */
  redraw() {
    if (this.frame) return;
    this.frame = requestAnimationFrame(() => {
      this.frame = 0;
      const world = this.getWorld();
      if (!world) return;
      try {
        if (this.view.is_lost()) {
          this.recover();
          return;
        }
        this.view.draw(world);
      } catch (err) {
        report(err);
      }
    });
  }

  /** Sizes the view's surface to the canvas's size times devicePixelRatio, when it changed. */
  fit() {
    const { canvas } = this;
    const ratio = window.devicePixelRatio || 1;
    const width = Math.max(1, Math.round(canvas.clientWidth * ratio));
    const height = Math.max(1, Math.round(canvas.clientHeight * ratio));
    if (width === this.fitted[0] && height === this.fitted[1]) return;
    this.fitted = [width, height];
    try {
      this.view.resize(width, height);
    } catch (err) {
      report(err);
    }
    this.redraw();
  }

  /** Where the pointer of `event` is, in CSS pixels from the canvas's corner. */
  position(event) {
    const rect = this.canvas.getBoundingClientRect();
    return [event.clientX - rect.left, event.clientY - rect.top];
  }

  /** Starts a gesture: dragging the sphere under the pointer, or orbiting. */
  onPointerDown(event) {
    if (event.button !== 0) return;
    const world = this.getWorld();
    if (!world) return;
    const [x, y] = this.position(event);
    let prop;
    try {
      prop = this.view.pick(world, x, y);
    } catch (err) {
      report(err);
      return;
    }
    this.gesture = prop ? { kind: 'sphere', prop } : { kind: 'orbit', x, y };
    this.canvas.style.cursor = prop ? 'grabbing' : 'move';
    this.canvas.setPointerCapture(event.pointerId);
    event.preventDefault();
  }

  /** Orbits, or drags the sphere's spec; without a gesture, shows whether a sphere is under the pointer. */
  onPointerMove(event) {
    const world = this.getWorld();
    if (!world) return;
    const [x, y] = this.position(event);
    const { gesture, view } = this;
    try {
      if (!gesture) {
        this.canvas.style.cursor = view.pick(world, x, y) ? 'grab' : '';
      } else if (gesture.kind === 'orbit') {
        view.orbit(-(x - gesture.x) * ORBIT_PER_PIXEL, (y - gesture.y) * ORBIT_PER_PIXEL);
        gesture.x = x;
        gesture.y = y;
        this.redraw();
      } else {
        const spec = view.drag_spec(world, gesture.prop, x, y, event.shiftKey);
        if (spec) {
          this.onSpecDrag(gesture.prop, spec);
          this.redraw();
        }
      }
    } catch (err) {
      report(err);
    }
  }

  /** Ends the gesture. */
  onPointerUp(event) {
    if (!this.gesture) return;
    this.gesture = null;
    this.canvas.style.cursor = '';
    if (this.canvas.hasPointerCapture(event.pointerId)) this.canvas.releasePointerCapture(event.pointerId);
  }

  /** Zooms with the wheel. */
  onWheel(event) {
    event.preventDefault();
    try {
      this.view.zoom(Math.exp(event.deltaY * ZOOM_PER_DELTA));
    } catch (err) {
      report(err);
    }
    this.redraw();
  }

  /** Unwires the view and cancels its pending frames. */
  detach() {
    const { canvas } = this;
    this.observer.disconnect();
    canvas.removeEventListener('pointerdown', this.onPointerDown);
    canvas.removeEventListener('pointermove', this.onPointerMove);
    canvas.removeEventListener('pointerup', this.onPointerUp);
    canvas.removeEventListener('pointercancel', this.onPointerUp);
    canvas.removeEventListener('wheel', this.onWheel);
    if (this.frame) cancelAnimationFrame(this.frame);
    this.frame = 0;
    if (this.fitFrame) cancelAnimationFrame(this.fitFrame);
    this.fitFrame = 0;
  }
}
