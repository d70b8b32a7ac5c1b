// The runs list: filters (name, kind, tag, a parameter range, order), client-side sorting
// of the loaded rows, cursor pagination, and selection for comparison.

import { api, el, link, num, query, showError } from "./common.js";

const body = document.querySelector("#runs tbody");
const errorBox = document.getElementById("error");
const moreButton = document.getElementById("more");
const compareButton = document.getElementById("compare");
const selectedText = document.getElementById("selected");
let rows = [];
let cursor = null;
const selected = new Set();

function filterQuery() {
  const q = new URLSearchParams();
  const name = document.getElementById("f-name").value.trim();
  const kind = document.getElementById("f-kind").value;
  const tag = document.getElementById("f-tag").value.trim();
  const param = document.getElementById("f-param").value;
  const min = document.getElementById("f-min").value;
  const max = document.getElementById("f-max").value;
  if (name) q.set("name", name);
  if (kind) q.set("kind", kind);
  if (tag) q.append("tag", tag);
  if (param && (min !== "" || max !== "")) q.append("param", `${param}:${min}:${max}`);
  q.set("order", document.getElementById("f-order").value);
  q.set("limit", "50");
  return q;
}

function analysed(run, key) {
  const a = run.analysis && run.analysis.z_s;
  if (!a) return null;
  if (key === "f") return (a.free && a.free.natural_frequency_hz) || (a.forced && a.forced.frequency_hz) || null;
  return a.free ? a.free.damping_ratio : null;
}

function sortValue(run, key) {
  if (key === "k_s") return run.params ? run.params.k_s : null;
  if (key === "f" || key === "zeta") return analysed(run, key);
  return run[key];
}

function render() {
  body.replaceChildren();
  for (const run of rows) {
    const box = el("input", { type: "checkbox", "aria-label": `select ${run.name}`, checked: selected.has(run.id) || undefined });
    box.addEventListener("change", () => {
      if (box.checked) selected.add(run.id);
      else selected.delete(run.id);
      updateSelection();
    });
    const tags = Object.entries(run.tags || {}).map(([k, v]) => `${k}:${v}`).join(", ");
    body.append(
      el("tr", { "data-id": run.id },
        el("td", {}, box),
        el("td", {}, link(`/run?id=${encodeURIComponent(run.id)}`, run.name)),
        el("td", { text: run.kind }),
        el("td", { text: run.status, class: `status ${run.status}` }),
        el("td", { text: run.created_at.replace("T", " ").slice(0, 19) }),
        el("td", { text: tags }),
        el("td", { text: run.params ? num(run.params.k_s) : "–" }),
        el("td", { text: num(analysed(run, "f")) }),
        el("td", { text: num(analysed(run, "zeta"), 3) }),
      ),
    );
  }
}

function updateSelection() {
  compareButton.disabled = selected.size < 2 || selected.size > 8;
  selectedText.textContent = selected.size ? `${selected.size} selected (2 to 8 can be compared)` : "";
}

async function load(reset) {
  errorBox.hidden = true;
  const q = filterQuery();
  if (!reset && cursor) q.set("cursor", cursor);
  try {
    const page = await api(`/api/v1/runs?${q}`);
    rows = reset ? page.runs : rows.concat(page.runs);
    cursor = page.next_cursor;
    moreButton.hidden = !cursor;
    render();
  } catch (e) {
    showError(errorBox, e);
  }
}

document.getElementById("filters").addEventListener("submit", (event) => {
  event.preventDefault();
  load(true);
});
moreButton.addEventListener("click", () => load(false));
compareButton.addEventListener("click", () => {
  location.href = `/compare?runs=${Array.from(selected).map(encodeURIComponent).join(",")}`;
});
for (const th of document.querySelectorAll("th[data-sort]")) {
  th.addEventListener("click", () => {
    const key = th.dataset.sort;
    const direction = th.dataset.direction === "asc" ? "desc" : "asc";
    th.dataset.direction = direction;
    rows.sort((a, b) => {
      const x = sortValue(a, key);
      const y = sortValue(b, key);
      if (x === y) return 0;
      if (x === null || x === undefined) return 1;
      if (y === null || y === undefined) return -1;
      return (x < y ? -1 : 1) * (direction === "asc" ? 1 : -1);
    });
    render();
  });
}
const initial = query();
if (initial.get("name")) document.getElementById("f-name").value = initial.get("name");
load(true);
