// @ts-check
// The camera's geometry as protocol/camera.md defines it, for the page's own drawing over the
// view (the overlay's triad, scale bar and boxes; the re-projected frame): its frame of
// reference, where a world point appears, and when two cameras are the same. No DOM: the
// node tests (tests/web/) import it as it is.
const sub = (a, b) => a.map((v, i) => v - b[i]);
export const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const unit = (a) => {
  const n = Math.hypot(...a) || 1;
  return a.map((v) => v / n);
};

// The camera's forward, right and up in the world (up re-orthogonalised).
export function cameraBasis(cam) {
  const forward = unit(sub(cam.target, cam.position));
  const right = unit(cross(forward, cam.up));
  return { forward, right, up: cross(right, forward) };
}

// Half the height and width of the image plane at distance 1 (fovy is the vertical angle).
export function halfExtent(cam, width, height) {
  const hh = Math.tan((cam.fovy * Math.PI) / 360);
  return { hh, hw: (hh * width) / height };
}

// Where a world point appears in a view of width × height pixels (x right, y down from the top
// left corner), or null behind the camera.
export function projectPoint(cam, p, width, height) {
  const { forward, right, up } = cameraBasis(cam);
  const d = sub(p, cam.position);
  const z = dot(d, forward);
  if (z <= 1e-6) return null;
  const f = height / 2 / halfExtent(cam, width, height).hh;
  return [width / 2 + (f * dot(d, right)) / z, height / 2 - (f * dot(d, up)) / z];
}

// Whether two cameras show the same view (to a millionth, as frames round them).
export function sameCamera(a, b) {
  if (!a || !b) return false;
  const near = (u, v) => u.every((x, i) => Math.abs(x - v[i]) <= 1e-6 * (1 + Math.abs(x)));
  return near(a.position, b.position) && near(a.target, b.target) && near(a.up, b.up) && Math.abs(a.fovy - b.fovy) < 1e-9;
}
