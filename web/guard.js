// One guard for every handler of the page: a throw (a Rust panic, say) is shown in the page's
// error banner (web/panic.js) instead of being lost.

/** Runs `f`, reporting a throw in the banner; returns `fallback` then. */
export function guard(f, fallback = null) {
  try {
    return f();
  } catch (err) {
    window.siamsReportError(err);
    return fallback;
  }
}
