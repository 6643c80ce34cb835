// @ts-check
// The view's state: what more than one panel reads or changes, and the URL hash that reopens
// it, in both directions. changed() says that something a link keeps has changed; the hash is
// written 150 ms after the last change (a drag changes it at every step), and the body's
// data-hash-pending is "true" until then, for tests that wait for the final hash. A hash changed
// from outside (a named view's link, the address bar, back and forward) is handed to the open()
// listeners as parseViewHash gives it; the page's own writes replace the hash without that event.
import { parseViewHash } from "./view_hash.js";

// formatHash() is the hash the page would write now.
export function createViewState(formatHash) {
  const state = {
    dataset: "",
    elements: "all",          // "all" or an array of ids
    brush: null,              // { l0, l1, d0, d1 }: the statistics brush the elements come from, if any
    highlight: null,          // id of the element picked (or found), drawn highlighted
    size: [960, 640],         // rendered pixels
    detail: null,             // GET /datasets/{name}: bounds of the centres, metadata (its domain)
    picked: null,             // the last picked point (world), for "box at pick"
  };
  const opened = [];
  let timer = 0;

  function changed() {
    clearTimeout(timer);
    document.body.dataset.hashPending = "true";
    timer = setTimeout(() => {
      history.replaceState(null, "", `${location.pathname}${location.search}${formatHash()}`);
      document.body.dataset.hashPending = "false";
    }, 150);
  }

  window.addEventListener("hashchange", () => {
    clearTimeout(timer);  // what the page was about to write is no longer the view
    document.body.dataset.hashPending = "false";
    const view = parseViewHash(location.hash);
    for (const listener of opened) listener(view);
  });

  return {
    state,
    changed,
    // The view the URL names now.
    linked: () => parseViewHash(location.hash),
    // listener(view) when the hash is changed from outside.
    onOpen: (listener) => opened.push(listener),
  };
}
