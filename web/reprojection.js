// @ts-check
// Between server frames, the newest frame re-projected to the camera the user has moved to, at
// display rate (protocol/session.md, "Depth"): the frame's depth section gives every texel's
// distance along its ray, so each texel becomes a point in the world; neighbouring texels form
// a triangle mesh textured with the frame's image, drawn with WebGL 2 from the current camera
// into a canvas laid over the view. Triangles are left out where a texel shows nothing or where
// neighbours lie at very different depths (an element's silhouette against what is behind it),
// so that holes show the background instead of a smear. When WebGL 2 is missing the view stays
// plain: frames are drawn as they come.
import { cameraBasis, halfExtent } from "./camera_math.js";

// Neighbours whose distances differ by more than this share of the nearer one are not joined.
const MAX_DEPTH_STEP = 0.08;
// Where the browser has no GPU its WebGL runs on the CPU (SwiftShader, llvmpipe): the mesh then
// has at most about this many vertices (a finer depth section is pooled first, the nearest of
// each block again), and the view is drawn at a lower resolution (softwareScale).
const SOFTWARE_MAX_TEXELS = 16384;
const SOFTWARE_RENDERERS = /swiftshader|llvmpipe|softpipe|software/i;

// The depth section pooled by `f` × `f` texels (nearest hit; 0 where none of them hits).
function pooled(depth, f) {
  if (f <= 1) return depth;
  const { width: tw, height: th, values } = depth;
  const w = Math.ceil(tw / f), h = Math.ceil(th / f);
  const out = new Uint16Array(w * h);
  for (let ty = 0; ty < th; ty++)
    for (let tx = 0; tx < tw; tx++) {
      const v = values[ty * tw + tx], k = Math.floor(ty / f) * w + Math.floor(tx / f);
      if (v !== 0 && (out[k] === 0 || v < out[k])) out[k] = v;
    }
  return { ...depth, width: w, height: h, block: depth.block * f, values: out };
}

const VERTEX_SHADER = `#version 300 es
in vec3 a_pos;        // texel's world point minus the frame camera's position
in vec2 a_uv;         // where in the frame's image
uniform vec3 u_offset;  // frame camera's position minus the current camera's
uniform vec3 u_right, u_up, u_forward;
uniform vec2 u_half;    // half width and height of the image plane at distance 1
uniform vec2 u_range;   // near and far planes
out vec2 v_uv;
void main() {
  vec3 q = a_pos + u_offset;
  float x = dot(q, u_right), y = dot(q, u_up), z = dot(q, u_forward);
  float n = u_range.x, f = u_range.y;
  gl_Position = vec4(x / u_half.x, y / u_half.y, (z * (f + n) - 2.0 * f * n) / (f - n), z);
  v_uv = a_uv;
}`;
const FRAGMENT_SHADER = `#version 300 es
precision mediump float;
in vec2 v_uv;
uniform sampler2D u_image;
out vec4 colour;
void main() { colour = texture(u_image, v_uv); }`;

// The camera's frame of reference and image plane, for a width × height image.
const viewOf = (cam, width, height) => ({ position: cam.position, ...cameraBasis(cam), ...halfExtent(cam, width, height) });

function compile(gl, type, source) {
  const s = gl.createShader(type);
  gl.shaderSource(s, source);
  gl.compileShader(s);
  if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
  return s;
}

export class Reprojector {
  // null when the browser has no WebGL 2.
  static create(canvas) {
    const gl = canvas.getContext("webgl2", { alpha: false, antialias: false, depth: true });
    if (!gl) return null;
    try {
      return new Reprojector(canvas, gl);
    } catch {
      return null;
    }
  }

  constructor(canvas, gl) {
    this.canvas = canvas;
    this.gl = gl;
    const p = gl.createProgram();
    gl.attachShader(p, compile(gl, gl.VERTEX_SHADER, VERTEX_SHADER));
    gl.attachShader(p, compile(gl, gl.FRAGMENT_SHADER, FRAGMENT_SHADER));
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(p));
    this.program = p;
    this.loc = Object.fromEntries(["u_offset", "u_right", "u_up", "u_forward", "u_half", "u_range", "u_image"]
      .map((n) => [n, gl.getUniformLocation(p, n)]));
    this.vao = gl.createVertexArray();
    gl.bindVertexArray(this.vao);
    this.positions = gl.createBuffer();
    this.uvs = gl.createBuffer();
    this.indices = gl.createBuffer();
    for (const [name, buffer, size] of [["a_pos", this.positions, 3], ["a_uv", this.uvs, 2]]) {
      const at = gl.getAttribLocation(p, name);
      gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
      gl.enableVertexAttribArray(at);
      gl.vertexAttribPointer(at, size, gl.FLOAT, false, 0, 0);
    }
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, this.indices);
    this.texture = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, this.texture);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
    this.frame = null;  // { camera, width, height, count, near, far, background }
    const info = gl.getExtension("WEBGL_debug_renderer_info");
    this.software = SOFTWARE_RENDERERS.test(String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER)));
    this.maxTexels = this.software ? SOFTWARE_MAX_TEXELS : Infinity;
  }

  // How much smaller than the view the re-projected view is drawn.
  get softwareScale() {
    return this.software ? 2 : 1;
  }

  // Takes the newest frame: header (with its depth section, values decoded) and image; call
  // before the bitmap is closed. A frame without depth leaves nothing to re-project.
  setFrame(header, bitmap) {
    const depth = header.depth;
    if (!depth || !depth.values) {
      this.frame = null;
      return;
    }
    const gl = this.gl;
    const coarse = pooled(depth, Math.ceil(Math.sqrt((depth.width * depth.height) / this.maxTexels)));
    const { width: tw, height: th, values, near, far } = coarse;
    const W = header.width, H = header.height, block = coarse.block;
    const b = viewOf(header.camera, W, H);
    const scale = (far - near) / 65534;
    const distance = new Float32Array(tw * th);
    const pos = new Float32Array(3 * tw * th), uv = new Float32Array(2 * tw * th);
    let background = -1;  // a texel that shows nothing: its pixel gives the clear colour
    for (let ty = 0, k = 0; ty < th; ty++) {
      for (let tx = 0; tx < tw; tx++, k++) {
        uv[2 * k] = Math.min(block * tx + block / 2, W) / W;
        uv[2 * k + 1] = Math.min(block * ty + block / 2, H) / H;
        distance[k] = values[k] === 0 ? NaN : near + (values[k] - 1) * scale;
        if (values[k] === 0 && background < 0) background = k;
      }
    }
    // Texels that show nothing next to ones that show an element take the nearest neighbour's
    // distance, so that the mesh reaches the element's edge in the image (the texture shows
    // where it ends) rather than stopping a texel short of it.
    const grown = distance.slice();
    for (let ty = 0; ty < th; ty++) {
      for (let tx = 0; tx < tw; tx++) {
        if (!Number.isNaN(distance[ty * tw + tx])) continue;
        let d = Infinity;
        for (let j = Math.max(0, ty - 1); j <= Math.min(th - 1, ty + 1); j++)
          for (let i = Math.max(0, tx - 1); i <= Math.min(tw - 1, tx + 1); i++)
            if (distance[j * tw + i] < d) d = distance[j * tw + i];  // NaN never is
        if (d < Infinity) grown[ty * tw + tx] = d;
      }
    }
    distance.set(grown);
    // Each texel's point: its distance along the ray through its centre (protocol/camera.md).
    for (let k = 0; k < tw * th; k++) {
      if (Number.isNaN(distance[k])) continue;
      const sx = (2 * uv[2 * k] - 1) * b.hw, sy = (1 - 2 * uv[2 * k + 1]) * b.hh;
      const dir = [0, 1, 2].map((i) => b.forward[i] + sx * b.right[i] + sy * b.up[i]);
      const len = Math.hypot(...dir);
      for (let i = 0; i < 3; i++) pos[3 * k + i] = (distance[k] * dir[i]) / len;
    }
    // Two triangles per square of four texels that all show an element at similar depths.
    const joined = (a, c) => Math.abs(distance[a] - distance[c]) <= MAX_DEPTH_STEP * Math.min(distance[a], distance[c]);
    const index = new Uint32Array(6 * Math.max(0, tw - 1) * Math.max(0, th - 1));
    let n = 0;
    for (let ty = 0; ty + 1 < th; ty++) {
      for (let tx = 0; tx + 1 < tw; tx++) {
        const a = ty * tw + tx, r = a + 1, d = a + tw, dr = d + 1;
        if (joined(a, r) && joined(a, d) && joined(r, d)) {
          index[n++] = a; index[n++] = d; index[n++] = r;
        }
        if (joined(r, d) && joined(r, dr) && joined(d, dr)) {
          index[n++] = r; index[n++] = d; index[n++] = dr;
        }
      }
    }
    gl.bindVertexArray(this.vao);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.positions);
    gl.bufferData(gl.ARRAY_BUFFER, pos, gl.DYNAMIC_DRAW);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.uvs);
    gl.bufferData(gl.ARRAY_BUFFER, uv, gl.DYNAMIC_DRAW);
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, this.indices);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, index.subarray(0, n), gl.DYNAMIC_DRAW);
    gl.bindTexture(gl.TEXTURE_2D, this.texture);
    gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, false);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA, gl.RGBA, gl.UNSIGNED_BYTE, bitmap);
    this.frame = { camera: header.camera, width: W, height: H, count: n, near, far,
      background: background >= 0 ? this.pixelColour(bitmap, uv[2 * background] * W, uv[2 * background + 1] * H) : null };
  }

  // The colour of one pixel of the frame, [r, g, b] in 0..1.
  pixelColour(bitmap, x, y) {
    const c = new OffscreenCanvas(1, 1).getContext("2d");
    c.drawImage(bitmap, Math.min(Math.floor(x), bitmap.width - 1), Math.min(Math.floor(y), bitmap.height - 1), 1, 1, 0, 0, 1, 1);
    const p = c.getImageData(0, 0, 1, 1).data;
    return [p[0] / 255, p[1] / 255, p[2] / 255];
  }

  // Draws the newest frame as seen from `cam`; false if there is nothing to draw.
  draw(cam) {
    const f = this.frame;
    if (!f) return false;
    const gl = this.gl;
    gl.viewport(0, 0, this.canvas.width, this.canvas.height);
    const bg = f.background || [0, 0, 0];
    gl.clearColor(bg[0], bg[1], bg[2], 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.useProgram(this.program);
    const b = viewOf(cam, this.canvas.width, this.canvas.height);
    gl.uniform3fv(this.loc.u_offset, f.camera.position.map((v, i) => v - cam.position[i]));
    gl.uniform3fv(this.loc.u_right, b.right);
    gl.uniform3fv(this.loc.u_up, b.up);
    gl.uniform3fv(this.loc.u_forward, b.forward);
    gl.uniform2f(this.loc.u_half, b.hw, b.hh);
    // Planes around what the frame shows, seen from wherever the camera is now.
    const moved = Math.hypot(...f.camera.position.map((v, i) => v - cam.position[i]));
    gl.uniform2f(this.loc.u_range, Math.max(1e-4, 0.01 * f.near), 4 * (f.far + moved) + 1);
    gl.activeTexture(gl.TEXTURE0);
    gl.bindTexture(gl.TEXTURE_2D, this.texture);
    gl.uniform1i(this.loc.u_image, 0);
    gl.bindVertexArray(this.vao);
    gl.drawElements(gl.TRIANGLES, f.count, gl.UNSIGNED_INT, 0);
    return true;
  }
}
