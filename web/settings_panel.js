// @ts-check
// The settings panel: how the scene is drawn and encoded. It also builds the scene and settings
// messages, because every other part that talks to the server needs the same fields.
import { $ } from "./dom.js";

// shared: { dataset, elements, size, highlight (the picked element's id, or null) }; send(message) goes to the live session; onSceneSent()
// follows every scene message; fit() refits the camera; canReproject() says whether the view can
// re-project frames (WebGL 2): then frames ask for their depth section.
// extraSettings() and extraScene() add the fields other panels own (the region panel's clip and
// context).
export function createSettingsPanel({ shared, api, camera, send, onSceneSent, fit, showError, canReproject,
  extraSettings = () => ({}), extraScene = () => ({}) }) {
  const reprojecting = () => $("reproject").checked && canReproject();
  function settingsFields() {
    return {
      width: shared.size[0], height: shared.size[1],
      shadows: $("shadows").checked,
      ao_samples: Math.max(0, Math.min(16, Number($("ao").value) || 0)),
      color_by: $("color-by").value,
      highlight: shared.highlight,
      quality: Number($("quality").value),
      moving_quality: Math.min(Number($("quality").value), 60),
      depth: reprojecting(),
      ...extraSettings(),
    };
  }
  function sceneFields() {
    return { dataset: shared.dataset, elements: shared.elements, joints: $("joints").value,
      ends: $("open-ends").checked ? "open" : "closed", ...extraScene() };
  }
  function sendScene() {
    send({ type: "scene", ...sceneFields() });
    onSceneSent();
  }
  function sendSettings() {
    send({ type: "settings", ...settingsFields() });
  }

  // The saved image is sharper than the stream: more AO samples and accumulated passes.
  async function save() {
    try {
      const blob = await api.renderPng({ ...sceneFields(), camera: camera.known ? camera.toJSON() : "fit",
        width: shared.size[0], height: shared.size[1], shadows: $("shadows").checked,
        ao_samples: Math.max(4, Number($("ao").value) || 0), accumulate: 16, color_by: $("color-by").value,
        highlight: shared.highlight, ...extraSettings() });
      const a = document.createElement("a");
      a.href = URL.createObjectURL(blob);
      a.download = `${shared.dataset}.png`;
      a.click();
      setTimeout(() => URL.revokeObjectURL(a.href), 10000);
    } catch (e) {
      showError(`save image: ${e.message}`);
    }
  }

  for (const id of ["shadows", "ao", "color-by", "quality", "reproject"]) $(id).addEventListener("change", sendSettings);
  for (const id of ["joints", "open-ends"]) $(id).addEventListener("change", sendScene);
  $("fit").addEventListener("click", () => fit());
  $("save").addEventListener("click", save);

  return { settingsFields, sceneFields, sendScene, sendSettings, save, reprojecting };
}
