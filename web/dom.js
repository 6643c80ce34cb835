// @ts-check
// The page's one DOM helper: the element of an id in index.html. Typed as an input (value,
// checked, disabled), which most lookups are; the few canvases, tables and selects name their
// type where they are looked up: $<HTMLCanvasElement>("view") in TypeScript, a JSDoc cast here.
/**
 * @template {HTMLElement} [T=HTMLInputElement]
 * @param {string} id
 * @returns {T}
 */
export function $(id) {
  return /** @type {T} */ (document.getElementById(id));
}
