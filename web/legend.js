// The colour legend over the view: shown whenever colour encodes a quantity. Its range is what
// the frame's header reports (the shown elements' least and greatest length or Δφ), its colours
// the server's colour map (GET /api/v1/config, color_map), so it cannot drift from the image.
const $ = (id) => document.getElementById(id);

const TITLES = { length: "linear length l", scalar: "scalar difference Δφ" };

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
    const length = c.by === "length";
    const k = cellSize();
    $("legend-title").textContent = TITLES[c.by] || c.by;
    $("legend-lo").textContent = format(c.lo);
    $("legend-hi").textContent = length ? `${format(c.hi)} cells` : format(c.hi);
    $("legend-physical").textContent = length && k !== 1 ? `${format(c.lo * k)} – ${format(c.hi * k)} physical units` : "";
    box.dataset.by = c.by;
    box.dataset.lo = String(c.lo);
    box.dataset.hi = String(c.hi);
  }

  return { show };
}
