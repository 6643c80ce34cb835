// @ts-check
// Named views: a view (its URL hash: data set, selection or brush, camera) saved under a name
// in this browser's storage, listed for the data set, each a link that reopens it.
import { $ } from "./dom.js";
const key = (dataset) => `de-views:${dataset}`;

// shared.dataset names the data set; currentHash() is the hash the page would write now.
export function createNamedViews({ shared, currentHash }) {
  const load = () => {
    try {
      const v = JSON.parse(localStorage.getItem(key(shared.dataset)) || "[]");
      return Array.isArray(v) ? v.filter((x) => x && typeof x.name === "string" && typeof x.hash === "string") : [];
    } catch {
      return [];
    }
  };
  const store = (views) => localStorage.setItem(key(shared.dataset), JSON.stringify(views));

  function list() {
    const ul = $("views");
    ul.innerHTML = "";
    for (const v of load()) {
      const li = document.createElement("li");
      const a = document.createElement("a");
      a.href = `${location.pathname}${location.search}${v.hash}`;
      a.textContent = v.name;
      a.className = "view-link";  // the same page with another hash: the page opens it in place (view_state.js)
      const del = Object.assign(document.createElement("button"), { textContent: "×", title: `forget "${v.name}"` });
      del.addEventListener("click", () => {
        store(load().filter((w) => w.name !== v.name));
        list();
      });
      li.append(a, " ", del);
      ul.append(li);
    }
  }

  function save() {
    const name = $("view-name").value.trim() || `view ${load().length + 1}`;
    store([...load().filter((v) => v.name !== name), { name, hash: currentHash() }]);
    $("view-name").value = "";
    list();
  }

  $("save-view").addEventListener("click", save);
  $("view-name").addEventListener("keydown", (e) => { if (e.key === "Enter") save(); });
  return { list };
}
