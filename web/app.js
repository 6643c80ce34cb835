// The page: wires the data panel, the statistics panel, the live view, the settings and the
// status line to the server. State that a link should reopen (data set, selection or brush,
// camera) lives in the URL hash.
import { Api } from "./api.js";
import { FrameStream } from "./frame_stream.js";
import { OrbitCamera } from "./orbit_camera.js";
import { createDataPanel } from "./data_panel.js";
import { createLegend } from "./legend.js";
import { createElementFocus } from "./element_focus.js";
import { createLiveView } from "./live_view.js";
import { createNamedViews } from "./named_views.js";
import { createSettingsPanel } from "./settings_panel.js";
import { createStatusLine } from "./status_line.js";
import { createViewOverlay } from "./view_overlay.js";

const token = new URLSearchParams(location.search).get("token") || "";
const api = new Api(token);
const camera = new OrbitCamera();

// What more than one panel reads or changes.
const shared = {
  dataset: "",
  elements: "all",          // "all" or an array of ids
  brush: null,              // { l0, l1, d0, d1 }: the statistics brush the elements come from, if any
  highlight: null,          // id of the element picked (or found), drawn highlighted
  size: [960, 640],         // rendered pixels
};

// The statistics panel (createStatistics, below), if its library loads; its insideBrush(); and
// whether a brush is being applied (its selection then keeps the brush).
let stats = null, insideBrush = null, applyingBrush = false;

// --- URL hash: ds=NAME&el=all|1,2,3&br=l0,l1,d0,d1&cam=tx,ty,tz,dist,az,el,fovy (br: a brush,
// whose elements are shown; then no el) ---
function readHash() {
  const h = new URLSearchParams(location.hash.slice(1));
  if (h.get("ds")) shared.dataset = h.get("ds");
  const br = (h.get("br") || "").split(",").map(Number);
  if (br.length === 4 && br.every(Number.isFinite)) shared.brush = { l0: br[0], l1: br[1], d0: br[2], d1: br[3] };
  const el = h.get("el");
  if (el && el !== "all") {
    const ids = el.split(",").map(Number).filter((v) => Number.isInteger(v) && v >= 0);
    if (ids.length) shared.elements = ids;
  }
  if (h.get("cam")) camera.decode(h.get("cam"));
}
let hashTimer = 0;
function currentHash() {
  const h = new URLSearchParams();
  h.set("ds", shared.dataset);
  if (shared.brush) h.set("br", [shared.brush.l0, shared.brush.l1, shared.brush.d0, shared.brush.d1].join(","));
  else h.set("el", shared.elements === "all" ? "all" : shared.elements.join(","));
  if (camera.known) h.set("cam", camera.encode());
  return `#${h.toString()}`;
}
function writeHash() {
  clearTimeout(hashTimer);
  hashTimer = setTimeout(() => history.replaceState(null, "", `${location.pathname}${location.search}${currentHash()}`), 150);
}

const statusLine = createStatusLine();
const showError = statusLine.showError;
const cellSize = () => (stats && stats.columns() ? stats.columns().cell_size : 1);
const legend = createLegend({ cellSize });
const overlay = createViewOverlay({ viewHeight: () => document.getElementById("view").clientHeight, cellSize });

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
  onState: statusLine.setConnection,
  onServerError: (field, message) => showError(message),
});
const send = (message) => stream.send(message);

// The panels call each other only from events, so a panel created later (view) can be named
// in the callbacks of one created earlier.
const settings = createSettingsPanel({
  shared, api, camera, send, showError,
  canReproject: () => view.canReproject(),
  onSceneSent: writeHash,
  fit: () => view.fit(),
});
const data = createDataPanel({
  shared, api, showError,
  onShow: () => {
    settings.sendScene();
    view.fit();
  },
  onMarks: (selection, pickedId) => {
    // A selection made otherwise (table, keys, menu) replaces the brush's.
    if (shared.brush && !applyingBrush) {
      shared.brush = null;
      if (stats) stats.setBrush(null);
    }
    if (stats) stats.mark(selection, pickedId);
  },
  onIsolate: (id) => data.showElements([id]),
  onFlyTo: (id) => focus.flyTo(id).catch((e) => showError(e.message)),
  onFind: async (text) => {
    const element = await focus.find(text);
    if (element) {
      data.showFound(element);
      highlight(element.id);
    }
  },
  onDataset: () => {
    shared.highlight = null;
    views.list();
    shared.brush = null;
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
    stats = module.createStatisticsPanel({ api, showError, onBrush: applyBrush });
  } catch (e) {
    document.getElementById("stats-summary").textContent =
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
// A brush drawn (or cleared, null): the filter boxes take its bounds, so the table lists exactly
// what the element API's filters let through, and the view shows those elements.
async function applyBrush(brush) {
  applyingBrush = true;
  try {
    const ids = brush ? brushIds(brush) : "all";
    if (brush && !ids.length) {
      showError("No element lies in the brush.");
      return;
    }
    shared.brush = brush;
    await data.setFilters(brush);
    data.showElements(ids);
  } catch (e) {
    showError(e.message);
  } finally {
    applyingBrush = false;
  }
}
const view = createLiveView({
  shared, api, camera, send, showError,
  cameraSent: statusLine.cameraSent,
  onCameraMoved: () => {
    overlay.update(camera.toJSON());
    writeHash();
  },
  sendSettings: settings.sendSettings,
  maxPixels: () => stream.config && stream.config.limits.max_pixels,
  sceneFields: settings.sceneFields,
  onPicked: (hit) => {
    data.showPicked(hit);
    highlight(hit.hit ? hit.element : null);
  },
  shortcuts: { a: () => data.showElements("all"), p: settings.save },
  reprojecting: settings.reprojecting,
});

const focus = createElementFocus({ shared, api, camera, showError, sendCamera: () => view.sendCamera() });
const views = createNamedViews({ shared, currentHash });

async function main() {
  readHash();
  await createStatistics();
  try {
    await data.loadDatasets();
    views.list();
    if (stats) {
      await stats.load(shared.dataset);
      if (shared.brush) {
        stats.setBrush(shared.brush);
        const ids = stats.columns() ? brushIds(shared.brush) : [];
        if (ids.length) shared.elements = ids;
        else shared.brush = null;
      }
      stats.mark(shared.elements);
    } else {
      shared.brush = null;
    }
    await data.setFilters(shared.brush);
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
