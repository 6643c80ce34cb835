// The URL hash of a view (web/view_hash.js): what it writes reads back the same, for random views;
// a field that cannot be read is left out rather than guessed; el is left out when a brush, box
// or cut picks the elements.
import assert from "node:assert/strict";
import { test } from "node:test";

import { formatViewHash, parseViewHash } from "../../web/view_hash.js";
import { unit } from "./random_cameras.mjs";

// A random view from the tests' counter-based sequence (the same views in every run).
function randomView(seed) {
  let k = 0;
  const next = () => unit(seed, k++);
  const n = 1 + Math.floor(next() * 6);
  const choice = Math.floor(next() * 4);
  return {
    dataset: ["helix", "dns 128 δ=5", "a&b=c#d", "population"][Math.floor(next() * 4)],
    elements: choice === 0 ? "all" : Array.from({ length: n }, () => Math.floor(next() * 2 ** 40)),
    brush: choice === 1 ? { l0: next() * 10, l1: 10 + next() * 100, d0: -next(), d1: next() * 3 } : null,
    box: choice === 2 ? Array.from({ length: 6 }, () => (next() - 0.5) * 1e4).join(",") : "",
    faint: next() < 0.5,
    cut: next() < 0.5 ? "plane,0,0,1,512,0,8,0" : "",
    camera: next() < 0.8 ? "1.5,-2,3e+4,100,-2.5,0.45,45" : "",
  };
}

test("a written hash reads back as the view it was written from", () => {
  for (let i = 0; i < 500; i++) {
    const view = randomView(i);
    const selects = view.box !== "";
    const read = parseViewHash(formatViewHash({ ...view, selects }));
    assert.equal(read.dataset, view.dataset);
    assert.deepEqual(read.brush, view.brush);
    assert.deepEqual(read.box, view.box ? view.box.split(",").map(Number) : null);
    assert.equal(read.faint, view.faint);
    assert.equal(read.cut, view.cut || null);
    assert.equal(read.camera, view.camera || null);
    // The elements are written only when nothing else picks them.
    assert.deepEqual(read.elements, view.brush || selects ? "all" : view.elements);
  }
});

test("el is left out when a brush, a box or a cut picks the elements", () => {
  const base = { dataset: "d", elements: [1, 2], brush: null, box: "", selects: false, faint: false, cut: "", camera: "" };
  assert.match(formatViewHash(base), /el=1%2C2/);
  assert.doesNotMatch(formatViewHash({ ...base, brush: { l0: 1, l1: 2, d0: 0, d1: 1 } }), /el=/);
  assert.doesNotMatch(formatViewHash({ ...base, box: "0,0,0,1,1,1", selects: true }), /el=/);
  assert.doesNotMatch(formatViewHash({ ...base, cut: "slab,0,0,1,5,0,8,1", selects: true }), /el=/);
});

test("fields that cannot be read are left out, never guessed", () => {
  const v = parseViewHash("#ds=helix&br=1,2,3&bx=1,2,3,4,5,x&el=1e3,-4,7,8.5,abc&cam=");
  assert.equal(v.dataset, "helix");
  assert.equal(v.brush, null, "three numbers are no brush");
  assert.equal(v.box, null, "a box of five numbers and a letter");
  assert.deepEqual(v.elements, [7], "only decimal integers are ids");
  assert.equal(v.camera, null);
  assert.deepEqual(parseViewHash("#el=abc").elements, "all");
  assert.deepEqual(parseViewHash("").elements, "all");
  assert.equal(parseViewHash("#br=1,2,NaN,4").brush, null);
  assert.equal(parseViewHash("#br=1,2,Infinity,4").brush, null);
  assert.deepEqual(parseViewHash("#el=99999999999999999999").elements, "all", "ids beyond 2^53 cannot be told apart");
});
