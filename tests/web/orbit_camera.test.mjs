// The camera the user steers (web/orbit_camera.js): it gives back a camera it adopted, its URL
// text reads back to the same view, orbiting stops short of the poles, panning moves the target
// in the view plane by what the pixels cover there, zooming keeps a distance.
import assert from "node:assert/strict";
import { test } from "node:test";

import { cameraBasis } from "../../web/camera_math.js";
import { OrbitCamera } from "../../web/orbit_camera.js";
import { near, randomCamera } from "./random_cameras.mjs";

const dot = (a, b) => a.reduce((s, v, i) => s + v * b[i], 0);

test("an adopted camera comes back as it was (up +z)", () => {
  for (let i = 0; i < 1000; i++) {
    const cam = { ...randomCamera(i), up: [0, 0, 1] };
    const o = new OrbitCamera();
    o.adopt(cam);
    assert.ok(o.known);
    const back = o.toJSON();
    const size = 1 + Math.hypot(...cam.position);
    back.position.forEach((v, k) => near(v, cam.position[k], 1e-9 * size));
    assert.deepEqual(back.target, cam.target);
    assert.equal(back.fovy, cam.fovy);
  }
});

test("the URL text reads back to the same view, to six digits", () => {
  for (let i = 0; i < 200; i++) {
    const o = new OrbitCamera();
    o.adopt({ ...randomCamera(i), up: [0, 0, 1] });
    const read = new OrbitCamera();
    assert.ok(read.decode(o.encode()));
    assert.ok(read.known);
    for (const key of ["distance", "azimuth", "elevation", "fovy"])
      near(read[key], o[key], 5e-6 * Math.abs(o[key]) + 1e-12);
    read.target.forEach((v, k) => near(v, o.target[k], 5e-6 * Math.abs(o.target[k]) + 1e-12));
  }
});

test("malformed URL text is refused and leaves the camera as it was", () => {
  for (const text of ["", "1,2,3", "1,2,3,4,5,6,7,8", "a,b,c,d,e,f,g", "1,2,3,4,5,6,NaN", "1,2,3,Infinity,5,6,7"]) {
    const o = new OrbitCamera();
    const before = o.encode();
    assert.equal(o.decode(text), false, text);
    assert.equal(o.encode(), before, text);
    assert.equal(o.known, false, text);
  }
});

test("orbiting stops at 89 degrees from the horizon", () => {
  const o = new OrbitCamera();
  o.orbit(0, 1e6);
  near(o.elevation, (89 * Math.PI) / 180, 1e-15);
  o.orbit(0, -1e7);
  near(o.elevation, (-89 * Math.PI) / 180, 1e-15);
});

test("panning moves the target in the view plane by what the pixels cover at its distance", () => {
  for (let i = 0; i < 200; i++) {
    const o = new OrbitCamera();
    o.adopt({ ...randomCamera(i), up: [0, 0, 1] });
    const before = o.toJSON(), viewHeight = 600;
    o.pan(0, viewHeight, viewHeight);  // a drag over the whole height
    const moved = o.target.map((v, k) => v - before.target[k]);
    const { forward, up } = cameraBasis(before);
    const span = 2 * o.distance * Math.tan((o.fovy * Math.PI) / 360);
    near(dot(moved, forward), 0, 1e-9 * span);
    near(dot(moved, up), span, 1e-9 * span);
    near(Math.hypot(...moved), span, 1e-9 * span);
  }
});

test("zooming keeps the distance positive", () => {
  const o = new OrbitCamera();
  for (let i = 0; i < 100; i++) o.zoom(1e-3);
  assert.equal(o.distance, 1e-3);
});
