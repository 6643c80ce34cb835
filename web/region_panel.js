// @ts-check
// The region panel: cutting into a population and selecting by place. A clipping plane or slab
// (across x, y, z or the view direction, moved by a slider over the data set's extent) is a
// render setting: the server clips every ray, so elements the plane crosses are cut through,
// their cross sections shown on the plane. A box (its corners as numbers, or moved to the picked
// point) selects the elements whose centre lines pass through it, and the cut's slab those lying
// within it, by the element API's spatial query, together with the statistics brush. "Others
// faint" shows what is not selected lighter and desaturated instead of hiding it.
import { $ } from "./dom.js";
const AXES = { x: [1, 0, 0], y: [0, 1, 0], z: [0, 0, 1] };
const CORNERS = ["box-lo-x", "box-lo-y", "box-lo-z", "box-hi-x", "box-hi-y", "box-hi-z"];

const round = (v) => Number(v.toPrecision(6));
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];

// bounds(): the data set's {lo, hi} around every sample centre (or null); viewDirection(): the
// camera's forward unit vector; onClip() sends the settings; onBox() applies the selection anew;
// onContext() sends the scene; onChange() redraws the overlay.
export function createRegionPanel({ bounds, viewDirection, onClip, onBox, onContext, onChange }) {
  let normal = [0, 0, 1];  // of the plane, before "flip"

  // The extent of the data set along the normal: [least, greatest] of dot(corner, n).
  function extent(n) {
    const b = bounds();
    if (!b) return [0, 1];
    let lo = Infinity, hi = -Infinity;
    for (let i = 0; i < 8; i++) {
      const corner = [i & 1 ? b.hi[0] : b.lo[0], i & 2 ? b.hi[1] : b.lo[1], i & 4 ? b.hi[2] : b.lo[2]];
      lo = Math.min(lo, dot(corner, n));
      hi = Math.max(hi, dot(corner, n));
    }
    return [lo, hi];
  }

  // The clip field of the settings ({point, normal, thickness?}), or null.
  function clip() {
    const mode = $("clip-mode").value;
    if (mode === "none") return null;
    const [lo, hi] = extent(normal);
    const at = lo + (Number($("clip-at").value) / 1000) * (hi - lo);
    const sign = $("clip-flip").checked ? -1 : 1;
    const out = { point: normal.map((v) => round(v * at)), normal: normal.map((v) => round(sign * v)) };
    if (mode === "slab") out.thickness = Math.max(1e-6, Number($("clip-thickness").value) || 1);
    return out;
  }

  function chooseNormal() {
    const axis = $("clip-axis").value;
    normal = axis === "view" ? viewDirection() : AXES[axis];
  }

  // The cut's slab as the spatial query takes it ("point,normal,thickness"), when it selects.
  function slabParameter() {
    const c = clip();
    if (!c || c.thickness === undefined || !$("slab-select").checked) return null;
    return [...c.point, ...c.normal, c.thickness].join(",");
  }
  // The spatial query's parameters: box and slab, those in use.
  function query() {
    const q = {};
    if (boxParameter()) q.box = boxParameter();
    if (slabParameter()) q.slab = slabParameter();
    $("slab-select").dataset.slab = q.slab || "";  // what the page asks for, for tests and curious users
    return q;
  }

  // The selection box as the spatial query takes it ("lo_x,…,hi_z"), or null when off.
  function boxParameter() {
    const b = box();
    return b ? [...b.lo, ...b.hi].join(",") : null;
  }
  // The corners as entered {lo, hi} (sorted per axis), or null while they are not numbers.
  function corners() {
    const v = CORNERS.map((id) => Number($(id).value));
    if (!v.every(Number.isFinite)) return null;
    return { lo: [0, 1, 2].map((i) => Math.min(v[i], v[i + 3])), hi: [0, 1, 2].map((i) => Math.max(v[i], v[i + 3])) };
  }
  // The selection box, or null when off.
  function box() {
    return $("box-on").checked ? corners() : null;
  }
  function setBox(lo, hi) {
    CORNERS.forEach((id, i) => { $(id).value = String(round(i < 3 ? lo[i] : hi[i - 3])); });
  }
  // On first use the box takes the middle third of the data set's extent.
  function ensureBox() {
    if (CORNERS.every((id) => $(id).value !== "")) return;
    const b = bounds();
    if (!b) return;
    const third = b.lo.map((v, i) => (b.hi[i] - v) / 3);
    setBox(b.lo.map((v, i) => v + third[i]), b.lo.map((v, i) => v + 2 * third[i]));
  }
  // The box centred on a point (a pick's), keeping its size.
  function moveBoxTo(point) {
    ensureBox();
    const b = corners();
    const half = b ? b.hi.map((v, i) => (v - b.lo[i]) / 2) : [1, 1, 1];
    setBox(point.map((v, i) => v - half[i]), point.map((v, i) => v + half[i]));
    $("box-on").checked = true;
    onChange();
    onBox();
  }
  // Another selection replaced the box's and the slab's (the box's corners stay for next time).
  function switchOffBox() {
    $("slab-select").checked = false;
    if (!$("box-on").checked) return;
    $("box-on").checked = false;
    onChange();
  }
  // A box from a link: lo_x, lo_y, lo_z, hi_x, hi_y, hi_z, switched on.
  function restoreBox(values) {
    setBox(values.slice(0, 3), values.slice(3));
    $("box-on").checked = true;
    onChange();
  }
  // The cut as a link keeps it: "mode,nx,ny,nz,at,flip,thickness,selects" (the normal itself, so
  // that a cut across the view stays where it was), or null without one.
  function cutParameter() {
    const mode = $("clip-mode").value;
    if (mode === "none") return null;
    return [mode, ...normal.map(round), $("clip-at").value, $("clip-flip").checked ? 1 : 0, $("clip-thickness").value,
      $("slab-select").checked ? 1 : 0].join(",");
  }
  function restoreCut(text) {
    const [mode, ...rest] = text.split(",");
    const v = rest.map(Number);
    if (!["plane", "slab"].includes(mode) || v.length !== 7 || !v.every(Number.isFinite) || Math.hypot(v[0], v[1], v[2]) === 0) return;
    normal = v.slice(0, 3);
    const axis = Object.keys(AXES).find((k) => AXES[k].every((c, i) => c === normal[i]));
    $("clip-mode").value = mode;
    $("clip-axis").value = axis || "view";
    $("clip-at").value = String(v[3]);
    $("clip-flip").checked = v[4] === 1;
    $("clip-thickness").value = String(v[5]);
    $("clip-thickness").disabled = $("slab-select").disabled = mode !== "slab";
    $("slab-select").checked = mode === "slab" && v[6] === 1;
  }
  // A link without a cut: none (the page's own state, nothing sent).
  function removeCut() {
    $("clip-mode").value = "none";
    $("clip-thickness").disabled = $("slab-select").disabled = true;
    $("slab-select").checked = false;
  }
  // A new data set: the box is placed afresh and nothing is selected by place; the cut stays as
  // set (moved over the new extent).
  function reset() {
    for (const id of CORNERS) $(id).value = "";
    $("box-on").checked = false;
    $("slab-select").checked = false;
    onChange();
  }

  // A moved slab that selects selects anew (once the slider is let go).
  const slabMoved = () => { if (slabParameter()) onBox(); };
  $("clip-mode").addEventListener("change", () => {
    const slab = $("clip-mode").value === "slab";
    $("clip-thickness").disabled = $("slab-select").disabled = !slab;
    const selecting = $("slab-select").checked;
    if (!slab) $("slab-select").checked = false;
    chooseNormal();
    onClip();
    onChange();
    if (selecting) onBox();
  });
  $("clip-axis").addEventListener("change", () => { chooseNormal(); onClip(); slabMoved(); });
  for (const id of ["clip-at", "clip-flip", "clip-thickness"]) {
    $(id).addEventListener(id === "clip-at" ? "input" : "change", () => {
      if ($("clip-axis").value === "view" && id === "clip-at") chooseNormal();
      onClip();
      if (id !== "clip-at") slabMoved();
    });
  }
  $("clip-at").addEventListener("change", slabMoved);
  $("slab-select").addEventListener("change", onBox);
  $("box-on").addEventListener("change", () => {
    ensureBox();
    onChange();
    onBox();
  });
  for (const id of CORNERS) $(id).addEventListener("change", () => { onChange(); if ($("box-on").checked) onBox(); });
  $("context-faint").addEventListener("change", onContext);
  $("domain-box").addEventListener("change", onChange);
  $("clip-thickness").disabled = $("slab-select").disabled = true;

  return {
    clip, box, boxParameter, query, moveBoxTo, restoreBox, switchOffBox, reset, cutParameter, restoreCut, removeCut,
    context: () => ($("context-faint").checked ? "faint" : "hidden"),
    showDomain: () => $("domain-box").checked,
  };
}
