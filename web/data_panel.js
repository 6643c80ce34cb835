// @ts-check
// The data panel: the data-set menu, the element table (sort, filters, which elements are shown)
// and the details of a picked element, which come from the table's rows. A brush of the
// statistics panel sets the filters (setFilters), so the table lists what the brush holds.
import { ApiError } from "./api.js";
import { $ } from "./dom.js";

// shared: { dataset, elements }; onShow() tells the server the scene changed and refits the view;
// onMarks(elements, pickedId) tells the statistics panel what to mark; onDataset() follows a
// change of data set.
// onIsolate(id) and onFlyTo(id) are the picked element's actions, onFind(text) the search box's.
// extraQuery() adds query parameters other panels own (the region panel's box).
export function createDataPanel({ shared, api, onShow, showError, onMarks, onDataset, onIsolate, onFlyTo, onFind, extraQuery }) {
  const table = () => /** @type {HTMLTableElement} */ ($("elements"));
  let pickedId = null;
  let rows = [];  // statistics of the listed elements
  let sort = "id", order = "asc";

  async function loadDatasets() {
    const sets = await api.datasets();
    const select = $("dataset");
    select.innerHTML = "";
    for (const d of sets) {
      const o = document.createElement("option");
      o.value = d.name;
      o.textContent = d.error ? `${d.name} (unreadable)` : `${d.name} (${d.elements} element${d.elements === 1 ? "" : "s"})`;
      o.disabled = Boolean(d.error);
      select.append(o);
    }
    const usable = sets.filter((d) => !d.error);
    if (!usable.length) throw new ApiError(0, "", "the server has no readable data sets");
    if (!usable.some((d) => d.name === shared.dataset)) shared.dataset = usable[0].name;
    select.value = shared.dataset;
  }

  async function loadElements() {
    const q = { limit: 10000, sort, order, ...extraQuery() };
    const filters = { "min-length": "min_length", "max-length": "max_length",
      "min-scalar": "min_scalar_difference", "max-scalar": "max_scalar_difference" };
    for (const [id, key] of Object.entries(filters)) if ($(id).value !== "") q[key] = $(id).value;
    const page = await api.elements(shared.dataset, q);
    rows = page.elements;
    $("element-count").textContent = `${page.total} listed`;
    const body = table().tBodies[0];
    body.innerHTML = "";
    const shown = new Set(shared.elements === "all" ? [] : shared.elements);
    for (const s of page.elements) {
      const tr = document.createElement("tr");
      tr.dataset.id = s.id;
      if (shared.elements === "all" || shown.has(s.id)) tr.classList.add("shown");
      const box = document.createElement("input");
      box.type = "checkbox";
      box.checked = shown.has(s.id);
      const cells = [s.id, s.linear_length.toFixed(2), s.scalar_difference.toFixed(3), s.samples];
      const first = document.createElement("td");
      first.append(box);
      tr.append(first, ...cells.map((v) => Object.assign(document.createElement("td"), { textContent: v })));
      tr.addEventListener("click", (e) => {
        if (e.target === box) return;
        showElements([s.id]);  // a row click shows that element alone
      });
      body.append(tr);
    }
    for (const th of table().tHead.rows[0].cells) {
      th.classList.toggle("sorted", th.dataset.sort === sort);
      th.classList.toggle("asc", order === "asc");
    }
  }

  // Bounds of length and Δφ into the filter boxes (null: empty them), then the table anew.
  function setFilters(bounds) {
    const values = bounds ? { "min-length": bounds.l0, "max-length": bounds.l1, "min-scalar": bounds.d0, "max-scalar": bounds.d1 }
      : { "min-length": "", "max-length": "", "min-scalar": "", "max-scalar": "" };
    for (const [id, v] of Object.entries(values)) $(id).value = v === "" ? "" : String(v);
    return loadElements();
  }

  function showElements(selection) {
    shared.elements = selection;
    onMarks(selection, pickedId);
    for (const tr of table().tBodies[0].rows) {
      tr.classList.toggle("shown", selection === "all" || selection.includes(Number(tr.dataset.id)));
    }
    onShow();
  }

  function showPicked(hit) {
    const box = $("picked");
    box.hidden = false;
    pickedId = hit.hit ? hit.element : null;
    onMarks(shared.elements, pickedId);
    if (!hit.hit) {
      box.textContent = "nothing under the cursor";
      return;
    }
    const row = rows.find((s) => s.id === hit.element);
    box.innerHTML = "";
    const title = document.createElement("strong");
    title.id = "picked-id";
    title.textContent = `element ${hit.element}`;
    box.append(title, document.createElement("br"));
    const lines = hit.found ? ["found"] : [`sample pair ${hit.sample}–${hit.sample + 1}`, `depth ${hit.depth.toFixed(2)}`];
    const stats = row || hit.found;
    if (stats) lines.push(`linear length ${stats.linear_length.toFixed(2)}`, `Δφ ${stats.scalar_difference.toFixed(3)}`,
      `${stats.samples} samples`);
    box.append(lines.join(" · "), document.createElement("br"));
    const action = (label, tooltip, act) => {
      const b = Object.assign(document.createElement("button"), { textContent: label, title: tooltip });
      b.addEventListener("click", () => act(hit.element));
      return b;
    };
    box.append(action("Isolate", "show this element alone", onIsolate), " ",
      action("Fly to", "fit the camera to this element", onFlyTo));
  }

  // An element the search box found (its whole record): shown as if picked, marked in the plot.
  function showFound(element) {
    showPicked({ hit: true, element: element.id, sample: 0, depth: 0, found: element });
  }

  $("dataset").addEventListener("change", async () => {
    shared.dataset = $("dataset").value;
    shared.elements = "all";
    pickedId = null;
    onDataset();
    await setFilters(null).catch((e) => showError(e.message));
    onShow();
  });
  for (const th of table().tHead.rows[0].cells) {
    if (!th.dataset.sort) continue;
    th.addEventListener("click", () => {
      order = sort === th.dataset.sort && order === "asc" ? "desc" : "asc";
      sort = th.dataset.sort;
      loadElements().catch((e) => showError(e.message));
    });
  }
  for (const id of ["min-length", "max-length", "min-scalar", "max-scalar"]) {
    $(id).addEventListener("change", () => loadElements().catch((e) => showError(e.message)));
  }
  $("show-all").addEventListener("click", () => showElements("all"));
  $("find-id").addEventListener("keydown", (e) => { if (e.key === "Enter") onFind($("find-id").value.trim()); });
  $("show-selected").addEventListener("click", () => {
    const ids = [...table().tBodies[0].rows].filter((tr) => /** @type {HTMLInputElement} */ (tr.cells[0].firstChild).checked)
      .map((tr) => Number(tr.dataset.id));
    if (ids.length) showElements(ids);
  });

  return { loadDatasets, loadElements, setFilters, showElements, showPicked, showFound };
}
