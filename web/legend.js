// @ts-check
// The colour legend over the view: shown whenever colour encodes a quantity. Its range is what
// the frame's header reports (the shown elements' least and greatest value, over elements or
// over their samples for a quantity along them), its colours
// the server's colour map (GET /api/v1/config, color_map), so it cannot drift from the image.
import { $ } from "./dom.js";

const TITLES = { length: "linear length l", scalar: "scalar difference Δφ", sigma: "scalar level σ along the element",
  eccentricity: "section eccentricity", curvature: "centre-line curvature κ" };
// Units of each quantity's range: lengths in cells, curvature per cell; the others have none.
const UNITS = { length: " cells", curvature: " / cell" };

// cellSize(): the data set's cell edge in physical units (1: lengths are in cells only).
export function createLegend({ cellSize = () => 1 }) {
  const box = $("legend");
  let stops = null;

  function setColorMap(colorMap) {
    if (colorMap === stops) return;
    stops = colorMap;
    const css = colorMap.map(([r, g, b], i) => `rgb(${r}, ${g}, ${b}) ${(100 * i) / (colorMap.length - 1)}%`);
    $("legend-bar").style.background = `linear-gradient(to right, ${css.join(", ")})`;
  }

  const format = (v) => (Math.abs(v) >= 1000 || (Math.abs(v) < 0.01 && v !== 0) ? v.toExponential(2) : v.toPrecision(3));

  // A frame's header (its color field, or none: colour by id, no legend) and the colour map.
  function show(header, colorMap) {
    if (colorMap) setColorMap(colorMap);
    const c = header.color;
    box.hidden = !c || !stops;
    if (box.hidden) return;
    const k = cellSize();
    $("legend-title").textContent = TITLES[c.by] || c.by;
    $("legend-lo").textContent = format(c.lo);
    $("legend-hi").textContent = `${format(c.hi)}${UNITS[c.by] || ""}`;
    // In physical units: a length times the cell's edge, a curvature divided by it.
    const physical = c.by === "length" ? [c.lo * k, c.hi * k, "physical units"]
      : c.by === "curvature" ? [c.lo / k, c.hi / k, "per physical unit"] : null;
    $("legend-physical").textContent = physical && k !== 1 ? `${format(physical[0])} – ${format(physical[1])} ${physical[2]}` : "";
    box.dataset.by = c.by;
    box.dataset.lo = String(c.lo);
    box.dataset.hi = String(c.hi);
  }

  return { show };
}
