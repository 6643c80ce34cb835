// @ts-check
// The camera the user steers: an orbit around a target (azimuth and elevation about +z, a
// distance), turned into the server's camera JSON (protocol/camera.md). Drag orbits, shift- or
// right-drag pans in the view plane, the wheel zooms.
const DEG = Math.PI / 180;

export class OrbitCamera {
  constructor() {
    this.target = [0, 0, 0];
    this.distance = 100;
    this.azimuth = -2.5;    // radians about +z
    this.elevation = 0.45;  // radians above the xy plane
    this.fovy = 45;
    this.known = false;     // false until a fitted camera has been adopted
  }

  // Takes over a camera the server used (e.g. the fitted one).
  adopt(cam) {
    const d = cam.position.map((p, i) => p - cam.target[i]);
    this.distance = Math.hypot(...d) || 1;
    this.azimuth = Math.atan2(d[1], d[0]);
    this.elevation = Math.asin(Math.max(-1, Math.min(1, d[2] / this.distance)));
    this.target = [...cam.target];
    this.fovy = cam.fovy;
    this.known = true;
  }

  position() {
    const c = Math.cos(this.elevation);
    return [
      this.target[0] + this.distance * c * Math.cos(this.azimuth),
      this.target[1] + this.distance * c * Math.sin(this.azimuth),
      this.target[2] + this.distance * Math.sin(this.elevation),
    ];
  }

  toJSON() {
    return { position: this.position(), target: [...this.target], up: [0, 0, 1], fovy: this.fovy };
  }

  orbit(dx, dy) {  // pixels dragged
    this.azimuth -= dx * 0.008;
    this.elevation = Math.max(-89 * DEG, Math.min(89 * DEG, this.elevation + dy * 0.008));
  }

  zoom(factor) {
    this.distance = Math.max(1e-3, this.distance * factor);
  }

  pan(dx, dy, viewHeight) {  // pixels, moves the target in the view plane
    const scale = (2 * this.distance * Math.tan((this.fovy * DEG) / 2)) / viewHeight;
    const ca = Math.cos(this.azimuth), sa = Math.sin(this.azimuth);
    const right = [-sa, ca, 0];
    const se = Math.sin(this.elevation), ce = Math.cos(this.elevation);
    const up = [-se * ca, -se * sa, ce];
    for (let i = 0; i < 3; i++) this.target[i] += (-dx * right[i] + dy * up[i]) * scale;
  }

  // Compact text for the URL hash, and back.
  encode() {
    const r = (v) => Number(v.toPrecision(6));
    return [...this.target, this.distance, this.azimuth, this.elevation, this.fovy].map(r).join(",");
  }

  decode(text) {
    const v = text.split(",").map(Number);
    if (v.length !== 7 || v.some((x) => !Number.isFinite(x))) return false;
    [this.target[0], this.target[1], this.target[2], this.distance, this.azimuth, this.elevation, this.fovy] = v;
    this.known = true;
    return true;
  }
}
