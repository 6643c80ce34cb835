// The page: wires the data panel, the live view and the status line to the server. State that
// a link should reopen (data set, selection, camera) lives in the URL hash.
import { Api, ApiError } from "./api.js";
import { FrameStream } from "./frame_stream.js";
import { OrbitCamera } from "./orbit_camera.js";

const $ = (id) => document.getElementById(id);
const token = new URLSearchParams(location.search).get("token") || "";
const api = new Api(token);
const camera = new OrbitCamera();
const canvas = $("view");
const ctx2d = canvas.getContext("2d");

const state = {
  dataset: "",
  elements: "all",          // "all" or an array of ids
  elementRows: [],          // statistics of the listed elements
  sort: "id", order: "asc",
  seq: 0,
  sentAt: new Map(),        // seq → time sent, for the latency readout
  size: [960, 640],
  frames: [],               // arrival times of recent frames (fps)
  lastHeader: null,
};

// --- URL hash: ds=NAME&el=all|1,2,3&cam=tx,ty,tz,dist,az,el,fovy ---
function readHash() {
  const h = new URLSearchParams(location.hash.slice(1));
  if (h.get("ds")) state.dataset = h.get("ds");
  const el = h.get("el");
  if (el && el !== "all") {
    const ids = el.split(",").map(Number).filter((v) => Number.isInteger(v) && v >= 0);
    if (ids.length) state.elements = ids;
  }
  if (h.get("cam")) camera.decode(h.get("cam"));
}
let hashTimer = 0;
function writeHash() {
  clearTimeout(hashTimer);
  hashTimer = setTimeout(() => {
    const h = new URLSearchParams();
    h.set("ds", state.dataset);
    h.set("el", state.elements === "all" ? "all" : state.elements.join(","));
    if (camera.known) h.set("cam", camera.encode());
    history.replaceState(null, "", `${location.pathname}${location.search}#${h.toString()}`);
  }, 150);
}

// --- errors and status ---
function showError(message) {
  const e = $("error");
  e.textContent = message;
  e.hidden = !message;
}
let connection = "starting";
function updateStatus() {
  const now = performance.now();
  state.frames = state.frames.filter((t) => now - t < 2000);
  const h = state.lastHeader;
  const parts = [connection, `${(state.frames.length / 2).toFixed(1)} fps`];
  if (h) {
    parts.push(`latency ${h.latency === undefined ? "–" : h.latency.toFixed(0) + " ms"}`,
      `render ${h.render_ms.toFixed(1)} ms`, `encode ${h.encode_ms.toFixed(1)} ms`,
      `${h.width}×${h.height}`, `accumulated ${h.accumulated}`, `q${h.quality}`);
  }
  $("status").textContent = parts.join(" · ");
}
setInterval(updateStatus, 500);

// --- what the server should show ---
function settingsFields() {
  return {
    width: state.size[0], height: state.size[1],
    shadows: $("shadows").checked,
    ao_samples: Math.max(0, Math.min(16, Number($("ao").value) || 0)),
    color_by: $("color-by").value,
    quality: Number($("quality").value),
    moving_quality: Math.min(Number($("quality").value), 60),
  };
}
function sceneFields() {
  return { dataset: state.dataset, elements: state.elements, shorten: $("shorten").checked, caps: $("caps").checked };
}
function sendScene() {
  stream.send({ type: "scene", ...sceneFields() });
  writeHash();
}
function sendSettings() {
  stream.send({ type: "settings", ...settingsFields() });
}

// Camera messages: at most one per animation frame, each with the next sequence number.
function postCamera(cam) {
  state.seq++;
  state.sentAt.set(state.seq, performance.now());
  if (state.sentAt.size > 500) state.sentAt.delete(state.sentAt.keys().next().value);  // none answered for long
  stream.send({ type: "camera", seq: state.seq, camera: cam });
}
let cameraQueued = false;
function sendCamera(fit = false) {
  if (fit) {
    camera.known = false;  // the next frame's header brings the fitted camera
    postCamera("fit");
    return;
  }
  if (cameraQueued) return;
  cameraQueued = true;
  requestAnimationFrame(() => {
    cameraQueued = false;
    postCamera(camera.toJSON());
    writeHash();
  });
}

// --- the live view ---
const stream = new FrameStream(api, {
  restore: () => ({ ...sceneFields(), ...settingsFields(), camera: camera.known ? camera.toJSON() : "fit" }),
  onFrame: (header, bitmap) => {
    // Latency of the first frame that answers a camera; sharper frames of it keep that figure.
    const sent = state.sentAt.get(header.seq);
    for (const seq of state.sentAt.keys()) if (seq <= header.seq) state.sentAt.delete(seq);  // answered or coalesced
    const previous = state.lastHeader;
    header.latency = sent !== undefined ? performance.now() - sent
      : previous && previous.seq === header.seq ? previous.latency : undefined;
    state.lastHeader = header;
    state.frames.push(performance.now());
    if (!camera.known) {
      camera.adopt(header.camera);
      writeHash();
    }
    ctx2d.imageSmoothingEnabled = true;
    ctx2d.drawImage(bitmap, 0, 0, canvas.width, canvas.height);
    bitmap.close();
    canvas.dataset.frames = String(Number(canvas.dataset.frames || 0) + 1);
    showError("");
  },
  onState: (text) => {
    connection = text;
    updateStatus();
  },
  onServerError: (field, message) => showError(message),
});

// Size: the canvas follows the window (throttled), at a device pixel ratio of at most 1.5 and
// within the server's pixel limit.
let resizeTimer = 0;
function resize() {
  clearTimeout(resizeTimer);
  resizeTimer = setTimeout(() => {
    const dpr = Math.min(window.devicePixelRatio || 1, 1.5);
    let w = Math.max(16, Math.round(canvas.clientWidth * dpr));
    let h = Math.max(16, Math.round(canvas.clientHeight * dpr));
    const max = (stream.config && stream.config.limits.max_pixels) || 4096 * 4096;
    if (w * h > max) {
      const s = Math.sqrt(max / (w * h));
      w = Math.floor(w * s);
      h = Math.floor(h * s);
    }
    if (w === state.size[0] && h === state.size[1]) return;
    state.size = [w, h];
    canvas.width = w;
    canvas.height = h;
    sendSettings();
  }, 120);
}
new ResizeObserver(resize).observe(canvas);

// Pointer: drag orbits (shift or right button pans), a click without movement picks, two
// fingers pinch to zoom.
let drag = null;
const touches = new Map();  // pointerId → last position, while two fingers are down
const spread = () => {
  const [a, b] = [...touches.values()];
  return Math.hypot(a.x - b.x, a.y - b.y);
};
canvas.addEventListener("contextmenu", (e) => e.preventDefault());
canvas.addEventListener("pointerdown", (e) => {
  canvas.setPointerCapture(e.pointerId);
  if (e.pointerType === "touch") touches.set(e.pointerId, { x: e.clientX, y: e.clientY });
  drag = { x: e.clientX, y: e.clientY, moved: 0, pan: e.shiftKey || e.button === 2 };
});
canvas.addEventListener("pointercancel", (e) => touches.delete(e.pointerId));
canvas.addEventListener("pointermove", (e) => {
  if (touches.has(e.pointerId) && touches.size === 2) {
    const before = spread();
    touches.set(e.pointerId, { x: e.clientX, y: e.clientY });
    if (camera.known && before > 0) {
      camera.zoom(before / Math.max(1, spread()));
      sendCamera();
    }
    if (drag) drag.moved += 10;  // a pinch is not a click
    return;
  }
  if (!drag || !camera.known) return;
  const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
  drag.x = e.clientX;
  drag.y = e.clientY;
  drag.moved += Math.abs(dx) + Math.abs(dy);
  if (drag.pan) camera.pan(dx, dy, canvas.clientHeight);
  else camera.orbit(dx, dy);
  sendCamera();
});
canvas.addEventListener("pointerup", (e) => {
  touches.delete(e.pointerId);
  const click = drag && drag.moved < 4;
  drag = null;
  if (click && e.button === 0) pick(e);
});
canvas.addEventListener("wheel", (e) => {
  e.preventDefault();
  if (!camera.known) return;
  camera.zoom(Math.exp(e.deltaY * 0.001));
  sendCamera();
}, { passive: false });
canvas.addEventListener("dblclick", () => sendCamera(true));

async function pick(e) {
  if (!camera.known) return;
  const r = canvas.getBoundingClientRect();
  const x = ((e.clientX - r.left) / r.width) * state.size[0];
  const y = ((e.clientY - r.top) / r.height) * state.size[1];
  try {
    const hit = await api.pick({ ...sceneFields(), camera: camera.toJSON(), width: state.size[0], height: state.size[1], x, y });
    const box = $("picked");
    box.hidden = false;
    if (!hit.hit) {
      box.textContent = "nothing under the cursor";
      return;
    }
    const row = state.elementRows.find((s) => s.id === hit.element);
    box.innerHTML = "";
    const title = document.createElement("strong");
    title.id = "picked-id";
    title.textContent = `element ${hit.element}`;
    box.append(title, document.createElement("br"));
    const lines = [`sample pair ${hit.sample}–${hit.sample + 1}`, `depth ${hit.depth.toFixed(2)}`];
    if (row) lines.push(`linear length ${row.linear_length.toFixed(2)}`, `Δφ ${row.scalar_difference.toFixed(3)}`,
      `${row.samples} samples`);
    box.append(lines.join(" · "));
  } catch (err) {
    showError(err.message);
  }
}

// --- data panel ---
async function loadDatasets() {
  const sets = await api.datasets();
  const select = $("dataset");
  select.innerHTML = "";
  for (const d of sets) {
    const o = document.createElement("option");
    o.value = d.name;
    o.textContent = d.error ? `${d.name} (unreadable)` : `${d.name} (${d.elements} element${d.elements === 1 ? "" : "s"})`;
    o.disabled = Boolean(d.error);
    select.append(o);
  }
  const usable = sets.filter((d) => !d.error);
  if (!usable.length) throw new ApiError(0, "", "the server has no readable data sets");
  if (!usable.some((d) => d.name === state.dataset)) state.dataset = usable[0].name;
  select.value = state.dataset;
}

async function loadElements() {
  const q = { limit: 10000, sort: state.sort, order: state.order };
  const filters = { "min-length": "min_length", "max-length": "max_length",
    "min-scalar": "min_scalar_difference", "max-scalar": "max_scalar_difference" };
  for (const [id, key] of Object.entries(filters)) if ($(id).value !== "") q[key] = $(id).value;
  const page = await api.elements(state.dataset, q);
  state.elementRows = page.elements;
  $("element-count").textContent = `${page.total} listed`;
  const body = $("elements").tBodies[0];
  body.innerHTML = "";
  const shown = new Set(state.elements === "all" ? [] : state.elements);
  for (const s of page.elements) {
    const tr = document.createElement("tr");
    tr.dataset.id = s.id;
    if (state.elements === "all" || shown.has(s.id)) tr.classList.add("shown");
    const box = document.createElement("input");
    box.type = "checkbox";
    box.checked = shown.has(s.id);
    const cells = [s.id, s.linear_length.toFixed(2), s.scalar_difference.toFixed(3), s.samples];
    const first = document.createElement("td");
    first.append(box);
    tr.append(first, ...cells.map((v) => Object.assign(document.createElement("td"), { textContent: v })));
    tr.addEventListener("click", (e) => {
      if (e.target === box) return;
      showElements([s.id]);  // a row click shows that element alone
    });
    body.append(tr);
  }
  for (const th of $("elements").tHead.rows[0].cells) {
    th.classList.toggle("sorted", th.dataset.sort === state.sort);
    th.classList.toggle("asc", state.order === "asc");
  }
}

function showElements(selection) {
  state.elements = selection;
  for (const tr of $("elements").tBodies[0].rows) {
    tr.classList.toggle("shown", selection === "all" || selection.includes(Number(tr.dataset.id)));
  }
  sendScene();
  sendCamera(true);
}

$("dataset").addEventListener("change", async () => {
  state.dataset = $("dataset").value;
  state.elements = "all";
  await loadElements().catch((e) => showError(e.message));
  sendScene();
  sendCamera(true);
});
for (const th of $("elements").tHead.rows[0].cells) {
  if (!th.dataset.sort) continue;
  th.addEventListener("click", () => {
    state.order = state.sort === th.dataset.sort && state.order === "asc" ? "desc" : "asc";
    state.sort = th.dataset.sort;
    loadElements().catch((e) => showError(e.message));
  });
}
for (const id of ["min-length", "max-length", "min-scalar", "max-scalar"]) {
  $(id).addEventListener("change", () => loadElements().catch((e) => showError(e.message)));
}
$("show-all").addEventListener("click", () => showElements("all"));
$("show-selected").addEventListener("click", () => {
  const ids = [...$("elements").tBodies[0].rows].filter((tr) => tr.cells[0].firstChild.checked).map((tr) => Number(tr.dataset.id));
  if (ids.length) showElements(ids);
});
for (const id of ["shadows", "ao", "color-by", "quality"]) $(id).addEventListener("change", sendSettings);
for (const id of ["shorten", "caps"]) $(id).addEventListener("change", sendScene);
$("fit").addEventListener("click", () => sendCamera(true));

$("save").addEventListener("click", async () => {
  try {
    const blob = await api.renderPng({ ...sceneFields(), camera: camera.known ? camera.toJSON() : "fit",
      width: state.size[0], height: state.size[1], shadows: $("shadows").checked,
      ao_samples: Math.max(4, Number($("ao").value) || 0), accumulate: 16, color_by: $("color-by").value });
    const a = document.createElement("a");
    a.href = URL.createObjectURL(blob);
    a.download = `${state.dataset}.png`;
    a.click();
    setTimeout(() => URL.revokeObjectURL(a.href), 10000);
  } catch (e) {
    showError(`save image: ${e.message}`);
  }
});

window.addEventListener("keydown", (e) => {
  if (e.target.tagName === "INPUT" || e.target.tagName === "SELECT") return;
  const step = 12;
  const keys = {
    a: () => showElements("all"), f: () => sendCamera(true), p: () => $("save").click(),
    ArrowLeft: () => { camera.orbit(-step, 0); sendCamera(); }, ArrowRight: () => { camera.orbit(step, 0); sendCamera(); },
    ArrowUp: () => { camera.orbit(0, -step); sendCamera(); }, ArrowDown: () => { camera.orbit(0, step); sendCamera(); },
    "+": () => { camera.zoom(0.9); sendCamera(); }, "-": () => { camera.zoom(1.1); sendCamera(); },
  };
  if (keys[e.key]) {
    keys[e.key]();
    e.preventDefault();
  }
});

// --- start ---
async function main() {
  readHash();
  try {
    await loadDatasets();
    await loadElements();
    await stream.start();
    writeHash();
  } catch (e) {
    connection = "not connected";
    showError(e.status === 401
      ? "The access token is missing or wrong: open the URL de-server printed (it ends in ?token=…)."
      : `Cannot start: ${e.message}`);
    updateStatus();
  }
}
main();
