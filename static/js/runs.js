// The runs list: filters (name, kind, tag, a parameter range, order), client-side sorting
// of the loaded rows, cursor pagination, and selection for comparison. The filters live in
// the address, in the API's own query parameters (`?kind=simulation&param=k_s:100:300`),
// so reloading, going back and sharing the link keep them. In a class each run shows its
// course, team and author, and a Delete button where the caller may delete it.

import { api, el, inputNumber, link, mayDelete, num, numberText, ownerText, parseNumber, session, showError, t, tNodes, tValue } from "./common.js";

const body = document.querySelector("#runs tbody");
const table = document.getElementById("runs");
const emptyText = document.getElementById("empty");
const errorBox = document.getElementById("error");
const moreButton = document.getElementById("more");
const compareButton = document.getElementById("compare");
const selectedText = document.getElementById("selected");
let rows = [];
let cursor = null;
let who = null;
const selected = new Set();

const field = (id) => document.getElementById(id);

// The filters as the API's query: what the address holds.
function filterQuery() {
  const q = new URLSearchParams();
  const name = field("f-name").value.trim();
  const kind = field("f-kind").value;
  const tag = field("f-tag").value.trim();
  const param = field("f-param").value;
  const min = numberText(field("f-min").value);
  const max = numberText(field("f-max").value);
  if (name) q.set("name", name);
  if (kind) q.set("kind", kind);
  if (tag) q.set("tag", tag);
  if (param && (min !== "" || max !== "")) q.set("param", `${param}:${min}:${max}`);
  if (field("f-order").value !== "newest") q.set("order", field("f-order").value);
  return q;
}

// The filters from the address.
function showFilters(q) {
  field("f-name").value = q.get("name") || "";
  field("f-kind").value = q.get("kind") || "";
  field("f-tag").value = q.get("tag") || "";
  field("f-order").value = q.get("order") || "newest";
  const [param = "", min = "", max = ""] = (q.get("param") || "").split(":");
  field("f-param").value = param;
  // The bounds in the page's language (a decimal comma in pt-BR) where they are numbers.
  const typed = (text) => (Number.isFinite(parseNumber(text)) ? inputNumber(parseNumber(text)) : text);
  field("f-min").value = typed(min);
  field("f-max").value = typed(max);
}

// Whether any filter narrows the list (the order does not).
function filtering() {
  const q = filterQuery();
  q.delete("order");
  return q.size > 0;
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

function showEmpty() {
  table.hidden = rows.length === 0;
  emptyText.hidden = rows.length > 0;
  if (rows.length) return;
  if (filtering()) {
    emptyText.replaceChildren(tNodes("runs.empty.noMatch", { all: link("/", t("runs.empty.showAll")) }));
  } else {
    emptyText.replaceChildren(tNodes("runs.empty.none", { simulate: link("/simulate", t("runs.empty.simulate")), upload: link("/upload", t("runs.empty.upload")) }));
  }
}

// Deletes a run after asking; a refusal (403) is shown like any error.
async function remove(run) {
  if (!window.confirm(t("run.confirmDelete", { name: run.name }))) return;
  errorBox.hidden = true;
  try {
    await api(`/api/v1/runs/${encodeURIComponent(run.id)}`, { method: "DELETE" });
    rows = rows.filter((r) => r.id !== run.id);
    selected.delete(run.id);
    updateSelection();
    render();
  } catch (e) {
    showError(errorBox, e);
  }
}

function deleteButton(run) {
  if (!who || !mayDelete(who, run)) return null;
  const button = el("button", { type: "button", class: "delete", "aria-label": t("runs.deleteLabel", { name: run.name }), text: t("runs.delete") });
  button.addEventListener("click", () => remove(run));
  return button;
}

function render() {
  showEmpty();
  table.classList.toggle("with-owner", rows.some((run) => run.owner));
  body.replaceChildren();
  for (const run of rows) {
    const box = el("input", { type: "checkbox", "aria-label": t("runs.selectLabel", { name: run.name }), checked: selected.has(run.id) || undefined });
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
        el("td", { text: tValue("kind", run.kind) }),
        el("td", { text: tValue("status", run.status), class: `status ${run.status}` }),
        el("td", { text: run.created_at.replace("T", " ").slice(0, 19) }),
        el("td", { text: tags }),
        el("td", { text: run.params ? num(run.params.k_s) : "–" }),
        el("td", { text: num(analysed(run, "f")) }),
        el("td", { text: num(analysed(run, "zeta"), 3) }),
        el("td", { class: "owner", text: ownerText(run) }),
        el("td", {}, deleteButton(run)),
      ),
    );
  }
}

function updateSelection() {
  compareButton.disabled = selected.size < 2 || selected.size > 8;
  selectedText.textContent = selected.size ? t("runs.selected", { count: selected.size }) : "";
}

async function load(reset) {
  errorBox.hidden = true;
  const q = filterQuery();
  q.set("limit", "50");
  if (!reset && cursor) q.set("cursor", cursor);
  try {
    const [page, caller] = await Promise.all([api(`/api/v1/runs?${q}`), session().catch(() => null)]);
    who = caller;
    rows = reset ? page.runs : rows.concat(page.runs);
    cursor = page.next_cursor;
    moreButton.hidden = !cursor;
    render();
  } catch (e) {
    showError(errorBox, e);
  }
}

// A search is a new entry in the history when it changes the filters.
function search() {
  const q = filterQuery();
  const address = q.size ? `/?${q}` : "/";
  if (address !== `${location.pathname}${location.search}`) history.pushState(null, "", address);
  load(true);
}

document.getElementById("filters").addEventListener("submit", (event) => {
  event.preventDefault();
  search();
});
document.getElementById("clear").addEventListener("click", () => {
  showFilters(new URLSearchParams());
  search();
});
window.addEventListener("popstate", () => {
  showFilters(new URLSearchParams(location.search));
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
showFilters(new URLSearchParams(location.search));
load(true);
