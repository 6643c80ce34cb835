// @ts-check
// The page: wires the data panel, the statistics panel, the region panel, the live view, the
// settings and the status line to the server. State that a link should reopen (data set,
// selection, brush and box, context, camera) lives in the URL hash.
import { Api } from "./api.js";
import { FrameStream } from "./frame_stream.js";
import { OrbitCamera } from "./orbit_camera.js";
import { createDataPanel } from "./data_panel.js";
import { createLegend } from "./legend.js";
import { createElementFocus } from "./element_focus.js";
import { createLiveView } from "./live_view.js";
import { createNamedViews } from "./named_views.js";
import { createRegionPanel } from "./region_panel.js";
import { createSettingsPanel } from "./settings_panel.js";
import { createStatusLine } from "./status_line.js";
import { cameraBasis } from "./camera_math.js";
import { $ } from "./dom.js";
import { formatViewHash } from "./view_hash.js";
import { createViewState } from "./view_state.js";
import { createViewOverlay } from "./view_overlay.js";

const token = new URLSearchParams(location.search).get("token") || "";
const api = new Api(token);
const camera = new OrbitCamera();

// What more than one panel reads or changes, and the URL hash that reopens it (view_state.js).
const viewState = createViewState(currentHash);
const shared = viewState.state;
const writeHash = viewState.changed;
// A box, context and cut from a link, applied once the data set's details are in.
let linkedBox = null, linkedFaint = false, linkedCut = null;

// The statistics panel (createStatistics, below), if its library loads; its insideBrush(); and
// whether a brush or box is being applied (its selection then keeps them).
let stats = null, insideBrush = null, applyingSelection = false;

// --- the URL hash (web/view_hash.js): what a link reopens ---
function readHash(v) {
  if (v.dataset) shared.dataset = v.dataset;
  shared.brush = v.brush;
  shared.elements = v.elements;
  linkedBox = v.box;
  linkedFaint = v.faint;
  linkedCut = v.cut;
  if (v.camera) camera.decode(v.camera);
}
function currentHash() {
  return formatViewHash({
    dataset: shared.dataset, elements: shared.elements, brush: shared.brush, box: region.boxParameter(),
    selects: Object.keys(region.query()).length > 0, faint: region.context() === "faint", cut: region.cutParameter(),
    camera: camera.known ? camera.encode() : "",
  });
}

const statusLine = createStatusLine();
const showError = statusLine.showError;
const cellSize = () => (stats && stats.columns() ? stats.columns().cell_size : 1);
const legend = createLegend({ cellSize });
// The wireframes over the view: the selection box, and the field's domain where the metadata gives it.
function domain() {
  const m = shared.detail && shared.detail.metadata;
  const d = m && typeof m === "object" ? m.domain : null;
  return d && Array.isArray(d.lo) && Array.isArray(d.hi) && d.lo.length === 3 && d.hi.length === 3 ? d : null;
}
function wireframes() {
  const out = [];
  if (region.box()) out.push({ box: region.box(), color: "#ffb347", name: "selection" });
  if (region.showDomain() && domain()) out.push({ box: domain(), color: "#9aa4b5", name: "domain" });
  return out;
}
const overlay = createViewOverlay({ viewHeight: () => $("view").clientHeight, cellSize, boxes: wireframes });

const stream = new FrameStream(api, {
  restore: () => {
    if (!camera.known) view.forgetFit();
    return { ...settings.sceneFields(), ...settings.settingsFields(), camera: camera.known ? camera.toJSON() : "fit" };
  },
  onFrame: (header, bitmap) => {
    statusLine.frameArrived(header);
    if (!camera.known && view.answersFit(header.seq)) {
      camera.adopt(header.camera);
      writeHash();
    }
    if (camera.known) overlay.update(camera.toJSON());  // the fitted camera, or one from a link
    view.draw(header, bitmap);
    legend.show(header, stream.config && stream.config.color_map);
    showError("");
  },
  onHeader: (header) => view.heard(header),
  onState: statusLine.setConnection,
  onServerError: (field, message) => showError(message),
});
const send = (message) => {
  view.changed();  // the view is settled again only once a frame of what this asks has come
  stream.send(message);
};

// The panels call each other only from events, so a panel created later (view) can be named
// in the callbacks of one created earlier.
const settings = createSettingsPanel({
  shared, api, camera, send, showError,
  canReproject: () => view.canReproject(),
  onSceneSent: writeHash,
  fit: () => view.fit(),
  extraSettings: () => ({ clip: region.clip() }),
  extraScene: () => ({ context: region.context() }),
});
const data = createDataPanel({
  shared, api, showError,
  onShow: () => {
    settings.sendScene();
    view.fit();
  },
  onMarks: (selection, pickedId) => {
    // A selection made otherwise (table, keys, menu) replaces the brush's and the box's.
    if (!applyingSelection) {
      if (shared.brush) {
        shared.brush = null;
        if (stats) stats.setBrush(null);
      }
      region.switchOffBox();
    }
    if (stats) stats.mark(selection, pickedId);
  },
  onIsolate: (id) => data.showElements([id]),
  extraQuery: () => region.query(),
  onFlyTo: (id) => focus.flyTo(id).catch((e) => showError(e.message)),
  onFind: async (text) => {
    const element = await focus.find(text);
    if (element) {
      data.showFound(element);
      highlight(element.id);
    }
  },
  onDataset: () => {
    forgetDataset();
    shared.brush = null;
    loadDetail();
    if (stats) {
      stats.setBrush(null);
      stats.load(shared.dataset);
    }
  },
});

// --- the statistics panel: its plotting library comes from /vendor/ (de-server --vendor); without
// it the rest of the page works and the panel says what is missing ---
async function createStatistics() {
  try {
    const module = await import("./statistics_panel.js");
    insideBrush = module.insideBrush;
    stats = module.createStatisticsPanel({ api, showError, onBrush: (brush) => { shared.brush = brush; applySelection(); } });
  } catch (e) {
    $("stats-summary").textContent =
      `No statistics: the plotting library did not load (${e.message}); start de-server with --vendor BUILD/web-vendor.`;
  }
}
// The picked (or found) element is drawn highlighted in the next frames; null: none.
function highlight(id) {
  if (shared.highlight === id) return;
  shared.highlight = id;
  settings.sendSettings();
}

// The elements of a brush (positions in the statistics' columns → ids).
function brushIds(brush) {
  const columns = stats.columns();
  return insideBrush(columns, brush).map((i) => columns.id[i]);
}
// The ids the brush, the box and the slab select together ("all" when none is set): a brush
// alone by the statistics' columns, with a box or slab by the element API's spatial query with
// the brush's bounds as filters, so that the table (whose filter boxes take the same bounds)
// lists exactly what the view shows.
async function selectedIds() {
  const brush = shared.brush, q = region.query();
  if (!Object.keys(q).length) return brush ? brushIds(brush) : "all";
  if (brush) Object.assign(q, { min_length: brush.l0, max_length: brush.l1, min_scalar_difference: brush.d0, max_scalar_difference: brush.d1 });
  return (await api.elementStatistics(shared.dataset, q)).id;
}
async function applySelection() {
  applyingSelection = true;
  try {
    const ids = await selectedIds();
    if (ids !== "all" && !ids.length) {
      const q = region.query();
      const place = q.box && q.slab ? "passes through the box and lies in the slab" : q.box ? "passes through the box" : "lies in the slab";
      showError(Object.keys(q).length ? `No element ${place}${shared.brush ? " within the brush" : ""}.` : "No element lies in the brush.");
      return false;
    }
    await data.setFilters(shared.brush);
    data.showElements(ids);
    return true;
  } catch (e) {
    showError(e.message);
    return false;
  } finally {
    applyingSelection = false;
  }
}

// What belonged to the data set shown before: its pick, highlight, details, box and views.
function forgetDataset() {
  shared.highlight = null;
  shared.picked = null;
  shared.detail = null;
  region.reset();
  views.list();
}
// The data set's details (bounds for the cut and the box, the metadata's domain).
async function loadDetail() {
  const name = shared.dataset;
  try {
    const detail = await api.dataset(name);
    if (name === shared.dataset) shared.detail = detail;
  } catch (e) {
    showError(e.message);
  }
  overlay.redraw();
}
const region = createRegionPanel({
  bounds: () => shared.detail && shared.detail.bounds,
  viewDirection: () => cameraBasis(camera.toJSON()).forward,
  onClip: () => {
    settings.sendSettings();
    writeHash();
  },
  onBox: () => applySelection().then(writeHash),
  onContext: () => settings.sendScene(),  // the scene message writes the hash
  onChange: () => overlay.redraw(),
});
$("box-at-pick").addEventListener("click", () => {
  if (shared.picked) region.moveBoxTo(shared.picked);
  else showError("Pick a point on an element first.");
});

const view = createLiveView({
  shared, api, camera, send, showError,
  cameraSent: statusLine.cameraSent,
  onCameraMoved: () => {
    overlay.update(camera.toJSON());
    writeHash();
  },
  sendSettings: settings.sendSettings,
  maxPixels: () => stream.config && stream.config.limits.max_pixels,
  sceneFields: () => ({ ...settings.sceneFields(), clip: region.clip() }),
  onPicked: (hit) => {
    if (hit.hit) shared.picked = hit.point;
    data.showPicked(hit);
    highlight(hit.hit ? hit.element : null);
  },
  shortcuts: { a: () => data.showElements("all"), p: settings.save },
  reprojecting: settings.reprojecting,
});

const focus = createElementFocus({ shared, api, camera, showError, sendCamera: () => view.sendCamera() });
const views = createNamedViews({ shared, currentHash });

// The link's box, cut and context, brush and selection, applied to the data set's details
// (and its statistics loaded when `newDataset`); then what the elements list shows.
async function applyLinked(newDataset) {
  $("context-faint").checked = linkedFaint;
  if (linkedBox) region.restoreBox(linkedBox);
  else region.switchOffBox();
  if (linkedCut) region.restoreCut(linkedCut);
  else region.removeCut();
  if (stats) {
    if (newDataset) await stats.load(shared.dataset);
    stats.setBrush(shared.brush);
    if (shared.brush && !stats.columns()) shared.brush = null;
  } else {
    shared.brush = null;
  }
  if (shared.brush || Object.keys(region.query()).length) {
    const ids = await selectedIds();
    if (ids.length) shared.elements = ids;
    else shared.brush = null;
  }
  if (stats) stats.mark(shared.elements);
  await data.setFilters(shared.brush);
}

// A view opened from outside while the page runs (a named view, the address bar, back): the
// page takes it as it would at its start, and the running session is told.
async function openView(v) {
  if (v.dataset && ![.../** @type {HTMLSelectElement} */ ($("dataset")).options].some((o) => o.value === v.dataset && !o.disabled)) {
    showError(`The link names a data set this server does not have: "${v.dataset}".`);
    return;
  }
  view.changed();  // settled again only once a frame of the opened view has come
  const before = shared.dataset;
  readHash(v);
  const newDataset = shared.dataset !== before;
  if (newDataset) {
    $("dataset").value = shared.dataset;
    forgetDataset();
    await loadDetail();
  }
  await applyLinked(newDataset);
  settings.sendScene();
  settings.sendSettings();
  if (v.camera) view.sendCamera();
  else view.fit();
}
let opening = Promise.resolve();
viewState.onOpen((v) => {
  opening = opening.then(() => openView(v)).catch((e) => showError(`Cannot open the view: ${e.message}`));
});

async function main() {
  readHash(viewState.linked());
  await createStatistics();
  try {
    await data.loadDatasets();
    views.list();
    await loadDetail();
    await applyLinked(true);
    await stream.start();
    writeHash();
  } catch (e) {
    showError(e.status === 401
      ? "The access token is missing or wrong: open the URL de-server printed (it ends in ?token=…)."
      : `Cannot start: ${e.message}`);
    statusLine.setConnection("not connected");
  }
}
main();
