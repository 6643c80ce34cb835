// Random numbers and cameras for the page's unit tests (a fixed counter-based sequence: the same
// ones in every run), and a closeness check that names the numbers.
import assert from "node:assert/strict";

// A number in [0, 1) from (seed, k): SplitMix32-like mixing of the pair.
export function unit(seed, k) {
  let h = Math.imul(seed + 1, 0x9e3779b1) ^ Math.imul(k + 1, 0x85ebca77);
  h = Math.imul(h ^ (h >>> 16), 0x7feb352d);
  h = Math.imul(h ^ (h >>> 15), 0x846ca68b);
  return ((h ^ (h >>> 16)) >>> 0) / 4294967296;
}

// A camera as protocol/camera.md has it: anywhere within ±1000, looking at a target 0.1 to 500
// away, up not along the view, fovy 5° to 120°.
export function randomCamera(seed) {
  const r = (k, lo, hi) => lo + (hi - lo) * unit(seed, k);
  const position = [r(0, -1000, 1000), r(1, -1000, 1000), r(2, -1000, 1000)];
  const d = r(3, 0.1, 500), az = r(4, -Math.PI, Math.PI), el = r(5, -1.4, 1.4);
  const target = [position[0] + d * Math.cos(el) * Math.cos(az), position[1] + d * Math.cos(el) * Math.sin(az),
    position[2] + d * Math.sin(el)];
  return { position, target, up: [r(6, -0.3, 0.3), r(7, -0.3, 0.3), 1], fovy: r(8, 5, 120) };
}

export function near(got, want, tolerance) {
  assert.ok(Math.abs(got - want) <= tolerance, `${got} is not within ${tolerance} of ${want}`);
}
