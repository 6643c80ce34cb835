// The page's camera geometry (web/camera_math.js) against protocol/camera.md, worked out here
// independently on random cameras: the basis is right-handed and orthonormal, points project
// where the pinhole puts them, the frustum's edges land on the image's edges.
import assert from "node:assert/strict";
import { test } from "node:test";

import { cameraBasis, halfExtent, projectPoint, sameCamera } from "../../web/camera_math.js";
import { randomCamera, near } from "./random_cameras.mjs";

const add = (a, b) => a.map((v, i) => v + b[i]);
const scale = (a, k) => a.map((v) => v * k);
const dot = (a, b) => a.reduce((s, v, i) => s + v * b[i], 0);
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];

test("the basis is orthonormal and right-handed, forward towards the target", () => {
  for (let i = 0; i < 1000; i++) {
    const cam = randomCamera(i);
    const { forward, right, up } = cameraBasis(cam);
    for (const v of [forward, right, up]) near(dot(v, v), 1, 1e-12);
    near(dot(forward, right), 0, 1e-12);
    near(dot(forward, up), 0, 1e-12);
    near(dot(right, up), 0, 1e-12);
    cross(right, up).forEach((v, k) => near(v, -forward[k], 1e-12));  // right × up = −forward
    const toTarget = cam.target.map((v, k) => v - cam.position[k]);
    near(dot(toTarget, forward), Math.hypot(...toTarget), 1e-9 * Math.hypot(...toTarget));
    assert.ok(dot(up, cam.up) > 0, "up stays on the side of the camera's up");
  }
});

test("a point projects where the pinhole puts it, the target at the centre", () => {
  const width = 640, height = 480;
  for (let i = 0; i < 1000; i++) {
    const cam = randomCamera(i);
    const { forward, right, up } = cameraBasis(cam);
    const f = height / 2 / Math.tan((cam.fovy * Math.PI) / 360);
    const z = 0.5 + 10 * ((i * 7919) % 101) / 101, x = ((i % 13) - 6) * 0.1 * z, y = ((i % 7) - 3) * 0.1 * z;
    const p = add(cam.position, add(scale(forward, z), add(scale(right, x), scale(up, y))));
    const [px, py] = projectPoint(cam, p, width, height);
    near(px, width / 2 + (f * x) / z, 1e-6);
    near(py, height / 2 - (f * y) / z, 1e-6);
    const [tx, ty] = projectPoint(cam, cam.target, width, height);
    near(tx, width / 2, 1e-6);
    near(ty, height / 2, 1e-6);
    assert.equal(projectPoint(cam, add(cam.position, scale(forward, -z)), width, height), null, "behind the camera");
  }
});

test("the frustum's top and right edges land on the image's edges", () => {
  const cam = { position: [0, 0, 0], target: [0, 0, -5], up: [0, 1, 0], fovy: 60 };
  const { hh, hw } = halfExtent(cam, 800, 400);
  near(hh, Math.tan(Math.PI / 6), 1e-15);
  near(hw, 2 * hh, 1e-15);
  const [, top] = projectPoint(cam, [0, hh * 3, -3], 800, 400);
  const [rightEdge] = projectPoint(cam, [hw * 3, 0, -3], 800, 400);
  near(top, 0, 1e-9);
  near(rightEdge, 800, 1e-9);
});

test("cameras are the same to a millionth, not further", () => {
  const cam = randomCamera(3);
  assert.ok(sameCamera(cam, structuredClone(cam)));
  assert.ok(!sameCamera(cam, { ...cam, position: cam.position.map((v) => v + 1e-3 * (1 + Math.abs(v))) }));
  assert.ok(!sameCamera(cam, { ...cam, fovy: cam.fovy + 1e-6 }));
  assert.ok(!sameCamera(cam, null) && !sameCamera(undefined, cam));
});
