// @ts-check
// Going to one element: "fly to" fits the camera to the element's bounding sphere (from its
// samples: the centres and the larger radius) while keeping the view's direction; the search
// box finds an element by id and flies to it.
import { ApiError } from "./api.js";

// The bounding sphere of an element's tube: centre and radius, in world units (cells).
export function elementSphere(element) {
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (const s of element.samples_data) for (let i = 0; i < 3; i++) { lo[i] = Math.min(lo[i], s.c[i]); hi[i] = Math.max(hi[i], s.c[i]); }
  const centre = lo.map((v, i) => (v + hi[i]) / 2);
  let radius = 0;
  for (const s of element.samples_data) radius = Math.max(radius, Math.hypot(...s.c.map((v, i) => v - centre[i])) + Math.max(s.r1, s.r2));
  return { centre, radius: Math.max(radius, 1e-3) };
}

// camera: the OrbitCamera; sendCamera() sends it; shared.dataset names the data set.
export function createElementFocus({ shared, api, camera, sendCamera, showError }) {
  async function flyTo(id) {
    const element = await api.element(shared.dataset, id);
    const { centre, radius } = elementSphere(element);
    camera.target = centre;
    camera.distance = (1.1 * radius) / Math.sin((camera.fovy * Math.PI) / 360);
    camera.known = true;
    sendCamera();
    return element;
  }

  // The search box: an id, then fly there (an unknown id is named in the error line).
  async function find(text) {
    const id = Number(text);
    if (!Number.isInteger(id) || id < 0) {
      showError(`"${text}" is not an element id`);
      return null;
    }
    try {
      return await flyTo(id);
    } catch (e) {
      showError(e instanceof ApiError && e.status === 404 ? `no element ${id} in ${shared.dataset}` : e.message);
      return null;
    }
  }

  return { flyTo, find };
}
