// @ts-check
// The URL hash that reopens a view, in both directions: ds=NAME&el=all|1,2,3&br=l0,l1,d0,d1
// &bx=x0,y0,z0,x1,y1,z1&ctx=faint&cut=mode,nx,ny,nz,at,flip,thickness,selects
// &cam=tx,ty,tz,dist,az,el,fovy. A brush, a box or a cut's slab that selects say whose elements
// are shown; then there is no el. What cannot be read is left out (null), never guessed.
// No DOM: the node tests (tests/web/) import it as it is.

// Numbers separated by commas, exactly `count` of them and all finite; otherwise null.
function numbers(text, count) {
  if (!text) return null;
  const v = text.split(",").map(Number);
  return v.length === count && v.every(Number.isFinite) ? v : null;
}

// The view a hash names: { dataset, elements ("all" or ids), brush ({l0, l1, d0, d1} or null),
// box (six numbers or null), faint, cut (the region panel's text or null), camera (the orbit
// camera's text or null) }.
export function parseViewHash(hash) {
  const h = new URLSearchParams(hash.replace(/^#/, ""));
  const br = numbers(h.get("br"), 4);
  const el = h.get("el");
  /** @type {"all" | number[]} */
  let elements = "all";
  if (el && el !== "all") {
    const ids = el.split(",").filter((s) => /^\d+$/.test(s)).map(Number).filter(Number.isSafeInteger);
    if (ids.length) elements = ids;
  }
  return {
    dataset: h.get("ds") || "",
    elements,
    brush: br ? { l0: br[0], l1: br[1], d0: br[2], d1: br[3] } : null,
    box: numbers(h.get("bx"), 6),
    faint: h.get("ctx") === "faint",
    cut: h.get("cut") || null,
    camera: h.get("cam") || null,
  };
}

// The hash of a view: `selects` says whether a box or a cut picks the elements (then, as with a
// brush, no el is written); box, cut and camera are their panels' own texts, or empty.
export function formatViewHash({ dataset, elements, brush, box, selects, faint, cut, camera }) {
  const h = new URLSearchParams();
  h.set("ds", dataset);
  if (brush) h.set("br", [brush.l0, brush.l1, brush.d0, brush.d1].join(","));
  if (box) h.set("bx", box);
  if (!brush && !selects) h.set("el", elements === "all" ? "all" : elements.join(","));
  if (faint) h.set("ctx", "faint");
  if (cut) h.set("cut", cut);
  if (camera) h.set("cam", camera);
  return `#${h.toString()}`;
}
