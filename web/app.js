// The page: wires the data panel, the live view, the settings and the status line to the server.
// State that a link should reopen (data set, selection, camera) lives in the URL hash.
import { Api } from "./api.js";
import { FrameStream } from "./frame_stream.js";
import { OrbitCamera } from "./orbit_camera.js";
import { createDataPanel } from "./data_panel.js";
import { createLiveView } from "./live_view.js";
import { createSettingsPanel } from "./settings_panel.js";
import { createStatusLine } from "./status_line.js";

const token = new URLSearchParams(location.search).get("token") || "";
const api = new Api(token);
const camera = new OrbitCamera();

// What more than one panel reads or changes.
const shared = {
  dataset: "",
  elements: "all",          // "all" or an array of ids
  size: [960, 640],         // rendered pixels
};

// --- URL hash: ds=NAME&el=all|1,2,3&cam=tx,ty,tz,dist,az,el,fovy ---
function readHash() {
  const h = new URLSearchParams(location.hash.slice(1));
  if (h.get("ds")) shared.dataset = h.get("ds");
  const el = h.get("el");
  if (el && el !== "all") {
    const ids = el.split(",").map(Number).filter((v) => Number.isInteger(v) && v >= 0);
    if (ids.length) shared.elements = ids;
  }
  if (h.get("cam")) camera.decode(h.get("cam"));
}
let hashTimer = 0;
function writeHash() {
  clearTimeout(hashTimer);
  hashTimer = setTimeout(() => {
    const h = new URLSearchParams();
    h.set("ds", shared.dataset);
    h.set("el", shared.elements === "all" ? "all" : shared.elements.join(","));
    if (camera.known) h.set("cam", camera.encode());
    history.replaceState(null, "", `${location.pathname}${location.search}#${h.toString()}`);
  }, 150);
}

const statusLine = createStatusLine();
const showError = statusLine.showError;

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
    view.draw(header, bitmap);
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
});
const view = createLiveView({
  shared, api, camera, send, showError,
  cameraSent: statusLine.cameraSent,
  onCameraMoved: writeHash,
  sendSettings: settings.sendSettings,
  maxPixels: () => stream.config && stream.config.limits.max_pixels,
  sceneFields: settings.sceneFields,
  onPicked: data.showPicked,
  shortcuts: { a: () => data.showElements("all"), p: settings.save },
  reprojecting: settings.reprojecting,
});

async function main() {
  readHash();
  try {
    await data.loadDatasets();
    await data.loadElements();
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
