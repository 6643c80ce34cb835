// @ts-check
// What the view shows over the frames to keep a user oriented: an axis triad (x, y, z as the
// camera sees them), a scale bar in cells and physical units, and wireframe boxes (the selection
// box, the data set's domain), all redrawn from the page's camera as it moves, so they follow
// the hand before the frame does.
import { cameraBasis, dot, projectPoint } from "./camera_math.js";
import { $ } from "./dom.js";

const AXES = [{ name: "x", dir: [1, 0, 0], color: "#ff6b6b" }, { name: "y", dir: [0, 1, 0], color: "#6bdc7a" },
  { name: "z", dir: [0, 0, 1], color: "#6aa7ff" }];

// The longest "nice" length (1, 2 or 5 times a power of ten) at most `most`.
export function niceLength(most) {
  const p = 10 ** Math.floor(Math.log10(most));
  return [5, 2, 1].map((k) => k * p).find((v) => v <= most) || p;
}

// The 12 edges of a box {lo, hi}, as pairs of corners.
function boxEdges(b) {
  const corner = (i) => [i & 1 ? b.hi[0] : b.lo[0], i & 2 ? b.hi[1] : b.lo[1], i & 4 ? b.hi[2] : b.lo[2]];
  const edges = [];
  for (let i = 0; i < 8; i++) for (const bit of [1, 2, 4]) if (!(i & bit)) edges.push([corner(i), corner(i | bit)]);
  return edges;
}

// viewHeight(): CSS pixels of the view; cellSize(): a cell's physical edge (1: cells only);
// boxes(): the wireframes to draw, [{ box: {lo, hi}, color, name }].
export function createViewOverlay({ viewHeight, cellSize = () => 1, boxes = () => [] }) {
  const canvas = (id) => /** @type {HTMLCanvasElement} */ ($(id));
  const triad = canvas("triad"), bar = $("scale-bar"), wires = canvas("region-overlay");
  let last = null;

  // Edges with an end behind the camera are left out (the boxes are small against the view).
  function drawBoxes(cam) {
    const w = wires.clientWidth, h = wires.clientHeight;
    if (wires.width !== w || wires.height !== h) Object.assign(wires, { width: w, height: h });
    const ctx = wires.getContext("2d");
    ctx.clearRect(0, 0, w, h);
    const drawn = [];
    for (const { box, color, name } of boxes()) {
      ctx.strokeStyle = color;
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      for (const [a, b] of boxEdges(box)) {
        const pa = projectPoint(cam, a, w, h), pb = projectPoint(cam, b, w, h);
        if (!pa || !pb) continue;
        ctx.moveTo(pa[0], pa[1]);
        ctx.lineTo(pb[0], pb[1]);
      }
      ctx.stroke();
      drawn.push(name);
    }
    wires.dataset.boxes = drawn.join(",");
  }

  function drawTriad(cam) {
    const { forward, right, up } = cameraBasis(cam);
    const ctx = triad.getContext("2d");
    const size = triad.width, c = size / 2, arm = size * 0.36;
    ctx.clearRect(0, 0, size, size);
    ctx.lineWidth = 2;
    ctx.font = `${Math.round(size * 0.14)}px system-ui, sans-serif`;
    ctx.textAlign = "center";
    ctx.textBaseline = "middle";
    // Axes pointing away from the viewer first, so the nearer ones are drawn over them.
    const projected = AXES.map((a) => ({ ...a, x: dot(a.dir, right), y: -dot(a.dir, up), depth: dot(a.dir, forward) }));
    for (const a of [...projected].sort((p, q) => q.depth - p.depth)) {
      ctx.strokeStyle = ctx.fillStyle = a.color;
      ctx.beginPath();
      ctx.moveTo(c, c);
      ctx.lineTo(c + arm * a.x, c + arm * a.y);
      ctx.stroke();
      ctx.fillText(a.name, c + (arm + size * 0.09) * a.x, c + (arm + size * 0.09) * a.y);
      triad.dataset[a.name] = `${a.x.toFixed(4)},${a.y.toFixed(4)}`;
    }
  }

  // The scale bar at the target's distance: a nice number of cells about 60 to 150 pixels long.
  function drawScale(cam) {
    const distance = Math.hypot(...cam.position.map((v, i) => v - cam.target[i]));
    const perPixel = (2 * distance * Math.tan((cam.fovy * Math.PI) / 360)) / Math.max(1, viewHeight());
    const cells = niceLength(150 * perPixel);
    const px = cells / perPixel;
    const k = cellSize();
    $("scale-line").style.width = `${px.toFixed(1)}px`;
    const physical = k !== 1 ? ` · ${Number((cells * k).toPrecision(3))} units` : "";
    $("scale-label").textContent = `${cells} cell${cells === 1 ? "" : "s"}${physical}`;
    bar.dataset.cells = String(cells);
    bar.dataset.px = px.toFixed(2);
  }

  // The camera (its JSON) the view now shows, or is about to.
  function update(cam) {
    last = cam;
    drawTriad(cam);
    drawScale(cam);
    drawBoxes(cam);
    triad.hidden = bar.hidden = false;
  }
  // The boxes changed, not the camera.
  function redraw() {
    if (last) drawBoxes(last);
  }

  return { update, redraw };
}
