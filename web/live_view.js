// @ts-check
// The live view's canvas: pointer, touch, wheel and keys steer the camera, a click picks, the
// canvas follows the window, and arriving frames are drawn into it. Between frames, while the
// camera moves, the newest frame is re-projected to it (reprojection.js) in a canvas laid over
// the view. Every camera message is announced with a "camerasent" event on the view canvas,
// detail { seq }, and every drawing with a "viewdrawn" event, detail { kind: "frame" |
// "reprojected", seq (the camera message it shows), render_ms (frames) }: benchmarks time them.
// The canvas' data-settled is "true" while it shows the last frame the server sends for what was
// asked (the header's "final", after every message sent): tests and scripts wait for it.
import { sameCamera } from "./camera_math.js";
import { $ } from "./dom.js";
import { Reprojector } from "./reprojection.js";

// shared.size is the rendered size in pixels; send(message) goes to the live session;
// cameraSent(seq) is told of every camera message before it goes; onCameraMoved() follows each
// steered camera; maxPixels() is the server's limit, if known yet; sceneFields() is what a pick
// looks at and onPicked(hit) shows its answer; shortcuts maps further keys to other panels' actions;
// reprojecting() says whether the user wants the view re-projected between frames.
export function createLiveView({ shared, api, camera, send, cameraSent, onCameraMoved, sendSettings, maxPixels,
  sceneFields, onPicked, showError, shortcuts, reprojecting }) {
  const canvas = /** @type {HTMLCanvasElement} */ ($("view"));
  const ctx2d = canvas.getContext("2d");
  const overlay = $("reprojected");
  const reprojector = Reprojector.create(overlay);
  const announce = (kind, seq, more = {}) => canvas.dispatchEvent(new CustomEvent("viewdrawn", { detail: { kind, seq, ...more } }));

  // Camera messages: at most one per animation frame, each with the next sequence number.
  let seq = 0;
  function postCamera(cam) {
    seq++;
    canvas.dataset.cameraSeq = String(seq);
    cameraSent(seq);
    canvas.dispatchEvent(new CustomEvent("camerasent", { detail: { seq } }));
    send({ type: "camera", seq, camera: cam });
  }
  // While a fit is asked for, only a frame answering that camera message (or a later one)
  // brings the fitted camera: a frame of the old view can still be on its way.
  let fitSeq = 0;
  const answersFit = (frameSeq) => frameSeq >= fitSeq;
  const forgetFit = () => { fitSeq = 0; };  // a new session starts its sequence afresh
  let cameraQueued = false;
  function sendCamera(fit = false) {
    if (fit) {
      camera.known = false;  // the frame answering this message brings the fitted camera
      postCamera("fit");
      fitSeq = seq;
      return;
    }
    if (cameraQueued) return;
    cameraQueued = true;
    requestAnimationFrame(() => {
      cameraQueued = false;
      const cam = camera.toJSON();
      postCamera(cam);
      reproject(cam, seq);
      onCameraMoved();
    });
  }
  const fit = () => sendCamera(true);

  // The newest frame seen from `cam` (the camera message `camSeq`), over the view; hidden
  // when there is nothing to re-project or the view shows that camera already.
  let shown = null;  // the camera of the frame in the view
  function reproject(cam, camSeq) {
    const on = reprojector && reprojecting() && camera.known && !sameCamera(cam, shown);
    if (on && reprojector.draw(cam)) {
      overlay.hidden = false;
      announce("reprojected", camSeq);
    } else {
      overlay.hidden = true;
    }
  }

  // header: the frame's (protocol/session.md), bitmap its image.
  function draw(header, bitmap) {
    if (reprojector) reprojector.setFrame(header, bitmap);
    ctx2d.imageSmoothingEnabled = true;
    ctx2d.drawImage(bitmap, 0, 0, canvas.width, canvas.height);
    bitmap.close();
    shown = header.camera;
    canvas.dataset.frames = String(Number(canvas.dataset.frames || 0) + 1);
    // The camera may have moved on since this frame's camera was sent: show it from there.
    reproject(camera.toJSON(), seq);
    settle(header);
    announce("frame", header.seq, { render_ms: header.render_ms, width: header.width });
  }
  const canReproject = () => reprojector !== null;

  // Settled: the frame drawn is final (protocol/session.md), answers the latest camera, and came
  // after the server began afresh from the latest message sent (every message makes the next
  // frame start a new image, accumulated 1), not a frame of what was shown before still on its way.
  // The fresh start is heard from every frame that arrives (heard()), drawn or not: the stream
  // skips frames that a newer one overtook while they waited to be decoded, and a skipped fresh
  // start once left the view unsettled for good.
  let restartDue = false;
  function changed() {
    restartDue = true;
    canvas.dataset.settled = "false";
  }
  function heard(header) {
    if (header.accumulated <= 1) restartDue = false;
  }
  function settle(header) {
    heard(header);
    canvas.dataset.settled = String(!restartDue && header.final === true && header.seq === seq);
  }

  // Size: the canvas follows the window (throttled), at a device pixel ratio of at most 1.5 and
  // within the server's pixel limit.
  let resizeTimer = 0;
  function resize() {
    clearTimeout(resizeTimer);
    resizeTimer = setTimeout(() => {
      const dpr = Math.min(window.devicePixelRatio || 1, 1.5);
      let w = Math.max(16, Math.round(canvas.clientWidth * dpr));
      let h = Math.max(16, Math.round(canvas.clientHeight * dpr));
      const max = maxPixels() || 4096 * 4096;
      if (w * h > max) {
        const s = Math.sqrt(max / (w * h));
        w = Math.floor(w * s);
        h = Math.floor(h * s);
      }
      if (w === shared.size[0] && h === shared.size[1]) return;
      shared.size = [w, h];
      canvas.width = w;
      canvas.height = h;
      // Smaller where the WebGL runs in software: it shows only while moving.
      const scale = reprojector ? reprojector.softwareScale : 1;
      overlay.width = Math.ceil(w / scale);
      overlay.height = Math.ceil(h / scale);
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
  canvas.addEventListener("dblclick", fit);

  // The server picks in the rendered image, so the click is scaled from CSS to its pixels.
  async function pick(e) {
    if (!camera.known) return;
    const r = canvas.getBoundingClientRect();
    const x = ((e.clientX - r.left) / r.width) * shared.size[0];
    const y = ((e.clientY - r.top) / r.height) * shared.size[1];
    try {
      const hit = await api.pick({ ...sceneFields(), camera: camera.toJSON(), width: shared.size[0], height: shared.size[1], x, y });
      onPicked(hit);
    } catch (err) {
      showError(err.message);
    }
  }

  window.addEventListener("keydown", (e) => {
    const target = /** @type {HTMLElement} */ (e.target);
    if (target.tagName === "INPUT" || target.tagName === "SELECT") return;
    const step = 12;
    const keys = {
      ...shortcuts, f: fit,
      ArrowLeft: () => { camera.orbit(-step, 0); sendCamera(); }, ArrowRight: () => { camera.orbit(step, 0); sendCamera(); },
      ArrowUp: () => { camera.orbit(0, -step); sendCamera(); }, ArrowDown: () => { camera.orbit(0, step); sendCamera(); },
      "+": () => { camera.zoom(0.9); sendCamera(); }, "-": () => { camera.zoom(1.1); sendCamera(); },
    };
    if (keys[e.key]) {
      keys[e.key]();
      e.preventDefault();
    }
  });

  return { sendCamera, fit, draw, heard, answersFit, forgetFit, canReproject, changed };
}
